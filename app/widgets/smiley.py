"""The query window's smiley (Fig. 4), drawn with pygame primitives: a face, two eyes, a smile."""

from __future__ import annotations

import pygame

from app import theme


def draw_smiley(surface: pygame.Surface, centre: tuple[int, int], radius: int) -> pygame.Rect:
    """Draw a smiley of ``radius`` at ``centre``; the rectangle it covers."""
    cx, cy = centre
    pygame.draw.circle(surface, theme.SMILEY, centre, radius)
    pygame.draw.circle(surface, theme.SMILEY_EDGE, centre, radius, width=max(2, radius // 18))
    eye_dx, eye_dy = radius * 0.36, radius * 0.28
    eye = (max(3, int(radius * 0.12)), max(4, int(radius * 0.2)))
    for sign in (-1, 1):
        eye_rect = pygame.Rect(0, 0, eye[0] * 2, eye[1] * 2)
        eye_rect.center = (round(cx + sign * eye_dx), round(cy - eye_dy))
        pygame.draw.ellipse(surface, (40, 30, 10), eye_rect)
    mouth = pygame.Rect(0, 0, round(radius * 1.1), round(radius * 0.9))
    mouth.center = (cx, round(cy + radius * 0.12))
    pygame.draw.arc(surface, (40, 30, 10), mouth, 3.6, 5.82, max(3, radius // 12))
    return pygame.Rect(cx - radius, cy - radius, 2 * radius, 2 * radius)
