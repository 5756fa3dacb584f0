"""A small numpy rasteriser for the robot tasks' headless 2D views (no OpenGL, no pygame).

`Canvas` maps a rectangle of the world (metres; x to the right, y upwards on
the screen) onto an (H, W, 3) uint8 image with square pixels and draws filled
circles, convex polygons, oriented rectangles and thick lines into it. Every
shape is rasterised over its own bounding box only, so a frame of a few shapes
costs well under a millisecond at 400 x 400.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

Color = tuple[int, int, int]


def _as_color(color: Sequence[int]) -> np.ndarray:
    rgb = np.asarray(color)
    if rgb.shape != (3,) or not np.all((rgb >= 0) & (rgb <= 255)):
        raise ValueError(f"expected an RGB colour of three ints in 0..255, got {color!r}")
    return rgb.astype(np.uint8)


class Canvas:
    """An RGB image onto which world-coordinate shapes are drawn.

    width, height: image size in pixels.
    x_range, y_range: the world rectangle to show; it is scaled uniformly (square
    pixels) and centred, so a rectangle of another aspect ratio leaves margins.
    background: the fill colour of the empty image.
    """

    def __init__(
        self,
        width: int,
        height: int,
        x_range: tuple[float, float],
        y_range: tuple[float, float],
        background: Color = (255, 255, 255),
    ) -> None:
        if width <= 0 or height <= 0:
            raise ValueError(f"expected a positive image size, got {width} x {height}")
        (x0, x1), (y0, y1) = x_range, y_range
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"expected increasing world ranges, got x {x_range} and y {y_range}")
        self.width, self.height = int(width), int(height)
        self.scale = min(width / (x1 - x0), height / (y1 - y0))
        """Pixels per metre."""
        self._x_origin = (x0 + x1) / 2.0 - width / (2.0 * self.scale)
        self._y_top = (y0 + y1) / 2.0 + height / (2.0 * self.scale)
        self.pixels = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self.pixels[:] = _as_color(background)

    def to_pixels(self, points: np.ndarray | Sequence[float]) -> np.ndarray:
        """World points (..., 2) to continuous pixel coordinates (..., 2) as (column, row)."""
        p = np.asarray(points, dtype=np.float64)
        col = (p[..., 0] - self._x_origin) * self.scale
        row = (self._y_top - p[..., 1]) * self.scale
        return np.stack([col, row], axis=-1)

    def _window(self, lo: np.ndarray, hi: np.ndarray) -> tuple[slice, slice, np.ndarray, np.ndarray] | None:
        """Pixel rows/columns covering the pixel-space box [lo, hi], with their centre coordinates."""
        c0, r0 = np.maximum(np.floor(lo).astype(int), 0)
        c1 = min(int(np.ceil(hi[0])) + 1, self.width)
        r1 = min(int(np.ceil(hi[1])) + 1, self.height)
        if c0 >= c1 or r0 >= r1:
            return None
        cols = np.arange(c0, c1) + 0.5
        rows = np.arange(r0, r1) + 0.5
        return slice(r0, r1), slice(c0, c1), cols[None, :], rows[:, None]

    def circle(self, center: Sequence[float], radius: float, color: Color) -> None:
        """A filled circle of `radius` metres (at least one pixel across)."""
        c = self.to_pixels(center)
        r = max(radius * self.scale, 0.5)
        window = self._window(c - r, c + r)
        if window is None:
            return
        rs, cs, cols, rows = window
        inside = (cols - c[0]) ** 2 + (rows - c[1]) ** 2 <= r * r
        self.pixels[rs, cs][inside] = _as_color(color)

    def polygon(self, points: np.ndarray | Sequence[Sequence[float]], color: Color) -> None:
        """A filled convex polygon given by its corners (N, 2) in world coordinates."""
        corners = self.to_pixels(points)
        if corners.ndim != 2 or corners.shape[0] < 3:
            raise ValueError(f"expected at least 3 polygon corners of shape (N, 2), got {corners.shape}")
        window = self._window(corners.min(axis=0), corners.max(axis=0))
        if window is None:
            return
        rs, cs, cols, rows = window
        edges = np.roll(corners, -1, axis=0) - corners
        # Inside a convex polygon every edge cross product has the same sign (either winding).
        crosses = [e[0] * (rows - p[1]) - e[1] * (cols - p[0]) for p, e in zip(corners, edges, strict=True)]
        stacked = np.stack(np.broadcast_arrays(*crosses))
        inside = np.all(stacked >= 0, axis=0) | np.all(stacked <= 0, axis=0)
        self.pixels[rs, cs][inside] = _as_color(color)

    def rectangle(
        self,
        center: Sequence[float],
        half_sizes: Sequence[float],
        color: Color,
        angle: float = 0.0,
    ) -> None:
        """A filled rectangle with half sizes (hx, hy), rotated by `angle` radians about its centre."""
        if angle == 0.0:
            # Axis-aligned: fill the covered pixel block directly (most of a frame's area).
            (c0, r0), (c1, r1) = self.to_pixels(
                [
                    (center[0] - half_sizes[0], center[1] + half_sizes[1]),
                    (center[0] + half_sizes[0], center[1] - half_sizes[1]),
                ]
            )
            cols = slice(max(int(round(c0)), 0), max(int(round(c1)), 0))
            rows = slice(max(int(round(r0)), 0), max(int(round(r1)), 0))
            self.pixels[rows, cols] = _as_color(color)
            return
        self.polygon(rectangle_corners(center, half_sizes, angle), color)

    def line(self, start: Sequence[float], end: Sequence[float], width: float, color: Color) -> None:
        """A straight line `width` metres thick (at least one pixel) with round ends."""
        a, b = self.to_pixels(start), self.to_pixels(end)
        half = max(width * self.scale / 2.0, 0.5)
        window = self._window(np.minimum(a, b) - half, np.maximum(a, b) + half)
        if window is None:
            return
        rs, cs, cols, rows = window
        ab = b - a
        length2 = float(ab @ ab)
        t = 0.0 if length2 == 0.0 else ((cols - a[0]) * ab[0] + (rows - a[1]) * ab[1]) / length2
        t = np.clip(t, 0.0, 1.0)
        dist2 = (cols - a[0] - t * ab[0]) ** 2 + (rows - a[1] - t * ab[1]) ** 2
        self.pixels[rs, cs][dist2 <= half * half] = _as_color(color)

    def outline(self, points: np.ndarray | Sequence[Sequence[float]], width: float, color: Color) -> None:
        """The closed outline of a polygon, `width` metres thick."""
        corners = np.asarray(points, dtype=np.float64)
        for p, q in zip(corners, np.roll(corners, -1, axis=0), strict=True):
            self.line(p, q, width, color)

    def image(self) -> np.ndarray:
        """A copy of the drawn (H, W, 3) uint8 image."""
        return self.pixels.copy()


def rectangle_corners(center: Sequence[float], half_sizes: Sequence[float], angle: float = 0.0) -> np.ndarray:
    """The four corners (4, 2) of a rectangle rotated by `angle`, counter-clockwise."""
    hx, hy = half_sizes
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]], dtype=np.float64)
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s], [s, c]])
    return local @ rotation.T + np.asarray(center, dtype=np.float64)
