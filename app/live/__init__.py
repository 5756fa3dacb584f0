"""The live loops behind the game screens, without pygame: decisions, feedback, recording, evaluation.

- ``app.live.ticks``: app time -> decision ticks at the decision rate.
- ``app.live.feedback``: the teacher's intents -> at most one feedback value per decision.
- ``app.live.recording``: step, episode and event records into the study store.
- ``app.live.teaching``: one teaching session (agent, environment, episodes, the final evaluation).
- ``app.live.practice``: the participant plays the game themselves.
- ``app.live.evaluation``: the final policy's greedy episodes, off screen, in a worker thread.
"""
