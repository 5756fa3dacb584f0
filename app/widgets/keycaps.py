"""Key legends: key names drawn as key caps next to what they do.

``legend_rows`` builds the rows of a legend from the task's key map (keys of
the same action on one row) and the feedback bindings, so the legend always
shows the keys that really work.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import pygame

from app import theme
from app.settings import KeyBindings
from app.theme import FontBook
from app.widgets.text import draw_line
from study_protocol import texts


def key_label(name: str) -> str:
    """How a pygame key name is printed on a key cap."""
    return texts.KEY_CAPS.get(name, name.upper() if len(name) == 1 else name.title())


def draw_keycap(
    surface: pygame.Surface,
    fonts: FontBook,
    name: str,
    topleft: tuple[int, int],
    size: int = 36,
    *,
    active: bool = False,
) -> pygame.Rect:
    """One key cap; the rectangle it covers."""
    label = key_label(name)
    width = keycap_width(fonts, name, size)
    rect = pygame.Rect(topleft[0], topleft[1], width, size)
    pygame.draw.rect(surface, theme.ACCENT_DARK if active else theme.KEYCAP, rect, border_radius=7)
    pygame.draw.rect(surface, theme.KEYCAP_EDGE, rect, width=2, border_radius=7)
    draw_line(surface, fonts, label, rect.center, theme.SMALL, theme.TEXT, bold=True, anchor="center")
    return rect


def action_rows(
    key_map: Mapping[str, int], action_names: Sequence[str], *, keypad: bool = False
) -> list[tuple[tuple[str, ...], str]]:
    """(keys, "action name") per action in action order; keypad keys ("[4]") left out unless asked."""
    rows = []
    for action, name in enumerate(action_names):
        keys = tuple(k for k, a in key_map.items() if a == action and (keypad or not k.startswith("[")))
        if keys:
            rows.append((keys, name))
    return rows


def feedback_rows(keys: KeyBindings) -> list[tuple[tuple[str, ...], str]]:
    """(keys, meaning) of reward, punish, hold and "I don't know"."""
    return [
        ((keys.reward,), texts.LEGEND_REWARD),
        ((keys.punish,), texts.LEGEND_PUNISH),
        ((keys.hold,), texts.LEGEND_HOLD),
        ((keys.unsure,), texts.LEGEND_UNSURE),
    ]


def keycap_width(fonts: FontBook, name: str, size: int = 36) -> int:
    """Width of the key cap of ``name``."""
    return max(size, fonts.width(key_label(name), theme.SMALL, bold=True) + 18)


def draw_legend(
    surface: pygame.Surface,
    fonts: FontBook,
    rows: Sequence[tuple[tuple[str, ...], str]],
    topleft: tuple[int, int],
    *,
    row_height: int = 44,
    key_size: int = 34,
    active: frozenset[str] = frozenset(),
) -> int:
    """Rows of key caps and their meaning (meanings aligned in one column); the y below the last row."""
    x0, y = topleft
    keys_width = max((sum(keycap_width(fonts, k, key_size) + 6 for k in keys) for keys, _ in rows), default=0)
    for keys, meaning in rows:
        x = x0
        for key in keys:
            rect = draw_keycap(surface, fonts, key, (x, y), key_size, active=key in active)
            x = rect.right + 6
        draw_line(
            surface,
            fonts,
            meaning,
            (x0 + keys_width + 12, y + key_size // 2),
            theme.SMALL,
            theme.TEXT,
            anchor="midleft",
        )
        y += row_height
    return y
