"""Scenes: one screen each, with the life cycle enter / handle(intent) / update(dt) / draw(surface) / exit.

- ``base``: the life cycle, results, buttons.
- ``setup``: the experimenter chooses or creates the participant; ``summary`` shows their order and resume point.
- ``consent``, ``instructions``, ``practice``, ``teaching``, ``questionnaire``, ``breaks``: the phases.
- ``items``: the questionnaire's item views, one per item kind.
- ``pages``: text pages and messages (the end, a withdrawal); ``overlays``: pause and close confirmation.
- ``game_layout``: the layout shared by the game screens.
"""
