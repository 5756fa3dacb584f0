"""Goalkeeper (paper Sect. 4.1.3, Fig. 5): move along a line to intercept an object coming at it.

Top view of a table: the end effector (see `tasks.robot.end_effector`: a
servo-driven body, not an arm model) carries a flat paddle and moves along
world x on the goal line y = `line_y` near the top edge. An object (a puck)
starts at the bottom edge at a random x and slides towards the line in a
random direction (the paper's "random position and orientation"): its
heading is set by aiming at a random point of the line, so every start is
reachable, and its speed is random. The puck slides on planar slide joints
(x, y) with a little damping (it loses about 2% of its speed per second), so it
needs no table friction model; only the paddle and the puck collide.

Success: the paddle touches the puck (checked after every physics step)
before the puck's centre crosses the goal line; failure (a goal): the centre
crosses the line first. Both terminate the episode; reward 1 for a success and
0 otherwise, so the mean return is the success rate (the paper's objective).
Info: time, intercepted, goal, is_success.

Actions: 0 stay, 1 left, 2 right (3 cm per decision: 0.3 m/s).
Observation (6 floats, world frame, m and m/s):
ee_x, object_x, object_y, ee_vx, object_vx, object_vy.

`GoalkeeperOracle`: predict where the puck meets the paddle's face by
straight-line extrapolation and move the setpoint towards that point.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from tasks.robot.canvas import Canvas
from tasks.robot.configs import GoalkeeperConfig
from tasks.robot.end_effector import slide_joints_xml
from tasks.robot.moves import LINE_MOVES, Moves
from tasks.robot.oracle import RobotOracle
from tasks.robot.table_top import TableTopEnv

GOAL_AREA = (235, 210, 200)
LINE = (200, 60, 50)
PADDLE = (60, 90, 160)
PUCK = (40, 140, 70)
HEADING = (20, 60, 30)


class GoalkeeperEnv(TableTopEnv):
    """Goalkeeper: intercept a sliding puck with a paddle moving along the goal line."""

    config_type: ClassVar[type[GoalkeeperConfig]] = GoalkeeperConfig
    model_name: ClassVar[str | None] = "goalkeeper"
    moves: ClassVar[Moves] = LINE_MOVES
    axes: ClassVar[tuple[str, ...]] = ("x",)
    watch_substeps: ClassVar[bool] = True
    observation_names: ClassVar[tuple[str, ...]] = (
        "ee_x",
        "object_x",
        "object_y",
        "ee_vx",
        "object_vx",
        "object_vy",
    )
    observation_units: ClassVar[tuple[str, ...]] = ("m",) * 3 + ("m/s",) * 3
    config: GoalkeeperConfig

    def _workspace_half_size(self) -> np.ndarray:
        return np.array([self.config.workspace_half_width])

    def _bind_model(self) -> None:
        self._object_x = self._joint_address("object_x")
        self._object_y = self._joint_address("object_y")
        self._paddle_geom = self.model.geom("paddle").id
        self._object_geom = self.model.geom("object").id
        self._pair = sorted((self._paddle_geom, self._object_geom))
        self.intercepted = False
        self.goal = False

    def _bodies_xml(self) -> str:
        c = self.config
        height = 0.03
        paddle_x, paddle_y = c.paddle_half_size
        return f"""
    {self._table_xml(0)}
    <body name="end_effector" pos="0 {c.line_y} {height}">
      {slide_joints_xml(self.axes)}
      <geom name="paddle" type="box" size="{paddle_x} {paddle_y} 0.03" mass="{c.end_effector_mass}"/>
    </body>
    <body name="object" pos="0 0 {height}">
      <joint name="object_x" type="slide" axis="1 0 0" damping="{c.object_damping}"/>
      <joint name="object_y" type="slide" axis="0 1 0" damping="{c.object_damping}"/>
      <geom name="object" type="cylinder" size="{c.object_radius} 0.02" mass="{c.object_mass}"/>
    </body>"""

    @property
    def object_position(self) -> np.ndarray:
        """World (x, y) of the puck's centre (m)."""
        return np.array([self.data.qpos[self._object_x[0]], self.data.qpos[self._object_y[0]]])

    @property
    def object_velocity(self) -> np.ndarray:
        """World (vx, vy) of the puck (m/s)."""
        return np.array([self.data.qvel[self._object_x[1]], self.data.qvel[self._object_y[1]]])

    def _reset_state(self, rng: np.random.Generator) -> None:
        c = self.config
        start_x = float(rng.uniform(*c.start_x_range))
        aim_x = float(rng.uniform(*c.aim_x_range))
        speed = float(rng.uniform(*c.speed_range))
        heading = math.atan2(aim_x - start_x, c.line_y - c.start_y)  # from +y, towards +x
        self.place_end_effector(np.zeros(1))
        self.data.qpos[self._object_x[0]] = start_x
        self.data.qpos[self._object_y[0]] = c.start_y
        self.data.qvel[self._object_x[1]] = speed * math.sin(heading)
        self.data.qvel[self._object_y[1]] = speed * math.cos(heading)
        self.intercepted = False
        self.goal = False

    def _after_substep(self) -> None:
        if self.intercepted or self.goal:
            return
        ncon = self.data.ncon
        if ncon:
            pairs = self.data.contact.geom[:ncon]
            if np.any((pairs.min(axis=1) == self._pair[0]) & (pairs.max(axis=1) == self._pair[1])):
                self.intercepted = True
                return
        if self.data.qpos[self._object_y[0]] > self.config.line_y:
            self.goal = True

    def _observation(self) -> np.ndarray:
        ee, ee_v = self.end_effector_position, self.end_effector_velocity
        obj, obj_v = self.object_position, self.object_velocity
        return np.array([ee[0], obj[0], obj[1], ee_v[0], obj_v[0], obj_v[1]], dtype=np.float32)

    def _outcome(self) -> tuple[float, bool, dict[str, Any]]:
        info = self._info()
        info["is_success"] = self.intercepted
        return (1.0 if self.intercepted else 0.0), self.intercepted or self.goal, info

    def _info(self) -> dict[str, Any]:
        return {"time": self.time, "intercepted": self.intercepted, "goal": self.goal}

    def _draw_on_table(self, canvas: Canvas) -> None:
        c = self.config
        half_x, half_y = c.table_half_size
        goal_depth = (half_y - c.line_y) / 2
        canvas.rectangle((0.0, c.line_y + goal_depth), (half_x, goal_depth), GOAL_AREA)
        canvas.line((-half_x, c.line_y), (half_x, c.line_y), 0.006, LINE)
        obj, obj_v = self.object_position, self.object_velocity
        speed = float(np.linalg.norm(obj_v))
        if speed > 1e-6:
            tip = obj + obj_v / speed * (c.object_radius + 0.05)
            canvas.line(obj, tip, 0.012, HEADING)
        canvas.circle(obj, c.object_radius, PUCK)
        canvas.rectangle((self.end_effector_position[0], c.line_y), c.paddle_half_size, PADDLE)


class GoalkeeperOracle(RobotOracle[GoalkeeperEnv]):
    """Rule-based expert: move towards where the puck will meet the paddle's face.

    The meeting point is the straight-line extrapolation of the puck's motion
    to y = line_y - paddle half depth - puck radius. The setpoint moves when it
    is more than half a step from that point; a puck moving away (after a hit)
    or already past the face means stay. Stateless.
    """

    env_type: ClassVar[type[GoalkeeperEnv]] = GoalkeeperEnv

    def _decide(self, task: GoalkeeperEnv, obs: np.ndarray) -> int:
        _, object_x, object_y, _, object_vx, object_vy = obs
        c = task.config
        face_y = c.line_y - c.paddle_half_size[1] - c.object_radius
        if object_vy <= 1e-6 or object_y >= face_y:
            return task.moves.stay
        meet_x = object_x + object_vx * (face_y - object_y) / object_vy
        goal = float(np.clip(meet_x, task.workspace_low[0], task.workspace_high[0]))
        error = goal - float(task.setpoint[0])
        if abs(error) <= c.step_size / 2:
            return task.moves.stay
        return task.moves.index((1,) if error > 0 else (-1,))
