"""The table and the top view shared by the robot tasks played on a table (goalkeeper, box pushing).

Paper Sect. 4.1.3 / Fig. 5: in goalkeeper and box pushing the end effector
moves over a table. Both are drawn from above: the table top (centred at the
origin, its top at z = 0) on a dark background with a small margin around
it; each task draws its objects on the table.
"""

from __future__ import annotations

from abc import abstractmethod

from tasks.robot.canvas import Canvas
from tasks.robot.configs import TableTopConfig
from tasks.robot.end_effector import EndEffectorEnv

TABLE = (205, 185, 150)
BACKGROUND = (90, 90, 90)
VIEW_MARGIN = 0.03
"""m of background shown around the table."""


class TableTopEnv(EndEffectorEnv):
    """A robot task on the table top of `config.table_half_size`, seen from above."""

    config: TableTopConfig

    def _table_xml(self, collision_bits: int) -> str:
        """The table top as a 4 cm thick MJCF box geom (contype = conaffinity = `collision_bits`)."""
        half_x, half_y = self.config.table_half_size
        return (
            f'<geom name="table" type="box" pos="0 0 -0.02" size="{half_x} {half_y} 0.02" '
            f'contype="{collision_bits}" conaffinity="{collision_bits}"/>'
        )

    def _new_canvas(self) -> Canvas:
        half_x, half_y = self.config.table_half_size
        return Canvas(
            *self.render_size,
            x_range=(-half_x - VIEW_MARGIN, half_x + VIEW_MARGIN),
            y_range=(-half_y - VIEW_MARGIN, half_y + VIEW_MARGIN),
            background=BACKGROUND,
        )

    def _draw(self, canvas: Canvas) -> None:
        canvas.rectangle((0.0, 0.0), self.config.table_half_size, TABLE)
        self._draw_on_table(canvas)

    @abstractmethod
    def _draw_on_table(self, canvas: Canvas) -> None:
        """Draw the task's objects over the table (must not change the simulation)."""
