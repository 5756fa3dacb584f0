"""Small drawing and interaction pieces the scenes are built from (pygame only here and in scenes).

- ``text``: wrapped paragraphs and aligned lines.
- ``button``: clickable, focusable buttons.
- ``scales``: the questionnaires' response widgets: boxes (SUS, acceptance) and the 21-tick TLX line.
- ``text_field``: the participant id field.
- ``smiley``: the query window's smiley, drawn with primitives.
- ``keycaps``: key legends.
- ``game_view``: the game's image scaled into its frame.
"""
