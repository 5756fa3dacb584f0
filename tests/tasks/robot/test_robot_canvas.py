"""Known-answer tests of the numpy rasteriser behind the robot tasks' views."""

from __future__ import annotations

import numpy as np
import pytest

from tasks.robot.canvas import Canvas, rectangle_corners

RED, GREEN, BLUE, WHITE = (255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 255)


def _canvas() -> Canvas:
    """100 x 100 pixels showing the world square [0, 1] x [0, 1]: 100 pixels per metre."""
    return Canvas(100, 100, (0.0, 1.0), (0.0, 1.0), background=WHITE)


def test_world_to_pixel_mapping_puts_y_up() -> None:
    canvas = _canvas()
    np.testing.assert_allclose(canvas.to_pixels([0.0, 1.0]), [0.0, 0.0])
    np.testing.assert_allclose(canvas.to_pixels([1.0, 0.0]), [100.0, 100.0])
    np.testing.assert_allclose(canvas.to_pixels([0.25, 0.75]), [25.0, 25.0])


def test_circle_fills_its_disc_only() -> None:
    canvas = _canvas()
    canvas.circle((0.5, 0.5), 0.1, RED)
    image = canvas.image()
    assert tuple(image[50, 50]) == RED
    assert tuple(image[50, 41]) == RED and tuple(image[50, 58]) == RED
    assert tuple(image[50, 38]) == WHITE and tuple(image[38, 38]) == WHITE
    area = np.all(image == RED, axis=-1).sum()
    assert area == pytest.approx(np.pi * 10**2, rel=0.05)


def test_rotated_rectangle_covers_its_area() -> None:
    canvas = _canvas()
    canvas.rectangle((0.5, 0.5), (0.2, 0.1), GREEN, angle=np.pi / 2)  # now 0.2 wide, 0.4 tall
    image = canvas.image()
    mask = np.all(image == GREEN, axis=-1)
    assert mask.sum() == pytest.approx(20 * 40, rel=0.05)
    assert mask[32, 50] and not mask[50, 32]  # tall, not wide


def test_line_has_its_width_and_shapes_clip_at_the_border() -> None:
    canvas = _canvas()
    canvas.line((0.1, 0.5), (0.9, 0.5), 0.04, BLUE)
    canvas.circle((1.0, 1.0), 0.3, RED)  # mostly off the image
    canvas.circle((5.0, 5.0), 0.3, RED)  # entirely off the image
    image = canvas.image()
    column = np.all(image[:, 50] == BLUE, axis=-1)
    assert column.sum() == 4
    assert tuple(image[0, 99]) == RED


def test_outline_leaves_the_inside_empty() -> None:
    canvas = _canvas()
    canvas.outline(rectangle_corners((0.5, 0.5), (0.3, 0.3)), 0.02, BLUE)
    image = canvas.image()
    assert tuple(image[50, 50]) == WHITE
    assert tuple(image[20, 50]) == BLUE


def test_non_square_world_keeps_square_pixels() -> None:
    canvas = Canvas(200, 100, (0.0, 1.0), (0.0, 1.0))
    assert canvas.scale == 100.0
    np.testing.assert_allclose(canvas.to_pixels([0.5, 0.5]), [100.0, 50.0])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"width": 0}, "image size"),
        ({"x_range": (1.0, 0.0)}, "increasing"),
        ({"background": (0, 0, 300)}, "RGB"),
    ],
)
def test_bad_canvas_arguments_are_refused(kwargs: dict, message: str) -> None:
    arguments = {"width": 10, "height": 10, "x_range": (0.0, 1.0), "y_range": (0.0, 1.0)}
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=message):
        Canvas(**arguments)
