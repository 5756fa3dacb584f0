"""The live sessions behind the game screens, without pygame: the teaching loop paced, practice, the game.

- ``session.live.teaching``: ``LiveSession``, the one teaching loop (``session.TeachingSession``)
  paced by the frame loop: decision ticks, pauses between episodes, background updates,
  the final evaluation off screen.
- ``session.live.plan``: a teaching session's plan from plain settings (``live_teaching_plan``,
  ``LiveTeachingSettings``), as the app and the benchmarks build it.
- ``session.live.practice``: the participant plays the game themselves.
- ``session.live.game``: the environment a person sees, rendered for the screen.

The frame loop that drives them, the window and the keys are the app's; the loop, the teachers,
the recorders and the evaluation live in ``session``.
"""
