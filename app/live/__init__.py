"""The live sessions behind the game screens, without pygame: the teaching loop paced, practice, the game.

- ``app.live.teaching``: ``LiveSession``, the one teaching loop (``session.TeachingSession``)
  paced by the frame loop: decision ticks, pauses between episodes, background updates,
  the final evaluation off screen.
- ``app.live.practice``: the participant plays the game themselves.
- ``app.live.game``: the environment a person sees, rendered for the screen.

The loop, the teachers, the recorders and the evaluation live in ``session``.
"""
