"""Pendulum stopping 1D and 2D (paper Sect. 4.1.3, Fig. 5): damp the swing of a ball on a rope.

A ball hangs from the end effector (see `tasks.robot.end_effector`: a
servo-driven body, not an arm model). The rope is modelled as a rigid massless
link: a zero-mass visual capsule with a hinge (1D) or a ball joint (2D) at the
end effector, and the ball (a 3 cm, 0.1 kg sphere) at its end. A real rope goes
slack when the ball is above the end effector; the rigid link does not, which
changes only the first fraction of a second after a high release. A small
pivot damping (air drag, rope losses) lets a free swing decay with a time
constant of about 100 s, far longer than an episode, so the swing must be
stopped by moving the end effector.

- ``PendulumStopping1DEnv``: the end effector moves along world x; the ball
  swings in the x-z plane. It starts at rest on the rope held taut higher than
  the end effector (100-120 degrees from hanging, either side) and is let fall
  ("the ball is placed higher than the end-effector and let fall free").
  Actions: 0 stay, 1 left, 2 right. Observation (6 floats):
  ee_x, ball_x, ball_z, ee_vx, ball_vx, ball_vz (world frame, m and m/s).
- ``PendulumStopping2DEnv``: the end effector moves in the horizontal plane;
  the ball starts on a circle ("pushed to swing in circles"): a conical
  pendulum at 20-40 degrees, at 80-100% of the circular speed (so slightly
  elliptical), in a random direction. Actions: the 9 moves of
  `PLANE_MOVES`. Observation (10 floats): ee_x, ee_y, ball_x, ball_y, ball_z,
  ee_vx, ee_vy, ball_vx, ball_vy, ball_vz.

Stopping (the paper's "threshold of minimum velocity"): the swing speed, the
speed the ball would have relative to the end effector at the bottom of its
swing, sqrt(|v_ball - v_ee|^2 + 2 g h) with h the ball's height above its
lowest point, is below `stop_speed` and so is the end effector's own speed.
The swing speed does not vanish at the turning points, unlike the ball's speed.
Reward: -decision_seconds per decision, so the return is minus the time to
stop (the paper's objective); the episode terminates when the swing is stopped
and is truncated after `episode_seconds`. Info: time, swing_speed, is_success
(stopped).

`PendulumOracle`: a rule-based expert that, at each decision, picks per axis
the move after which the swing energy (measured as if the end effector then
stood still) is smallest, predicting one decision ahead with the small-swing
pendulum equation. Moving towards the side where the ball is drains energy;
near rest it waits for the turning point and steps under the ball.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from tasks.robot.canvas import Canvas
from tasks.robot.configs import GRAVITY, Pendulum1DConfig, Pendulum2DConfig, PendulumConfig
from tasks.robot.end_effector import EndEffectorEnv, slide_joints_xml
from tasks.robot.moves import LINE_MOVES, PLANE_MOVES, Moves
from tasks.robot.oracle import RobotOracle

BACKGROUND = (245, 245, 240)
RAIL = (170, 170, 170)
WORKSPACE = (215, 215, 210)
EE_COLOR = (60, 90, 160)
ROPE = (90, 70, 50)
BALL = (200, 60, 50)
BAR_BACK = (225, 225, 225)
BAR_GOOD = (80, 170, 90)
BAR_BAD = (220, 150, 60)
MARK = (40, 40, 40)


def pendulum_observation_names(axes: tuple[str, ...]) -> tuple[str, ...]:
    """The pendulum observation: end-effector and ball positions, then their velocities.

    The end effector along its moved `axes`, the ball along those and z (world frame):
    ("x",) gives ee_x, ball_x, ball_z, ee_vx, ball_vx, ball_vz.
    """
    ball_axes = (*axes, "z")
    positions = (*(f"ee_{a}" for a in axes), *(f"ball_{a}" for a in ball_axes))
    velocities = (*(f"ee_v{a}" for a in axes), *(f"ball_v{a}" for a in ball_axes))
    return positions + velocities


def pendulum_observation_units(axes: tuple[str, ...]) -> tuple[str, ...]:
    """The units of `pendulum_observation_names(axes)`: metres, then metres per second."""
    return ("m",) * (2 * len(axes) + 1) + ("m/s",) * (2 * len(axes) + 1)


def swing_speed(relative_position: np.ndarray, relative_velocity: np.ndarray, rope_length: float) -> float:
    """The ball's speed relative to the pivot at the bottom of its swing, from energy (m/s).

    relative_position/velocity: ball minus end effector, 3-vectors (x, y, z) in the world frame.
    """
    height = rope_length + float(relative_position[2])
    return math.sqrt(max(float(relative_velocity @ relative_velocity) + 2.0 * GRAVITY * height, 0.0))


class PendulumStoppingEnv(EndEffectorEnv):
    """Common part of the 1D and 2D pendulum stopping tasks."""

    config: PendulumConfig
    joint_xml: ClassVar[str]
    """The MJCF swing joint (hinge or ball) named "swing", without its damping and closing."""
    site_sensors: ClassVar[tuple[tuple[str, str], ...]] = (
        ("pivot", "position"),
        ("pivot", "velocity"),
        ("ball", "position"),
        ("ball", "velocity"),
    )

    def _workspace_half_size(self) -> np.ndarray:
        return np.full(len(self.axes), self.config.workspace_half_width)

    def _bind_model(self) -> None:
        self._swing_qpos, self._swing_dof = self._joint_address("swing")

    def _default_geom_attributes(self) -> str:
        return 'contype="0" conaffinity="0"'

    def _bodies_xml(self) -> str:
        c = self.config
        return f"""
    <body name="end_effector" pos="0 0 {c.height}">
        {slide_joints_xml(self.axes)}
        <geom name="end_effector" type="box" size="0.04 0.04 0.02" mass="{c.end_effector_mass}"/>
        <site name="pivot"/>
        <body name="ball" pos="0 0 0">
          {self.joint_xml} damping="{c.pivot_damping}"/>
          <geom name="rope" type="capsule" fromto="0 0 0 0 0 {-c.rope_length}" size="0.003" mass="0"/>
          <geom name="ball" type="sphere" pos="0 0 {-c.rope_length}" size="{c.ball_radius}" mass="{c.ball_mass}"/>
          <site name="ball" pos="0 0 {-c.rope_length}"/>
        </body>
    </body>"""

    # --- measures ------------------------------------------------------------------------

    @property
    def ball_position(self) -> np.ndarray:
        """World position of the ball's centre (m)."""
        return self.sensor("ball_position")

    @property
    def ball_velocity(self) -> np.ndarray:
        """World velocity of the ball's centre (m/s)."""
        return self.sensor("ball_velocity")

    def swing_speed(self) -> float:
        """The ball's speed relative to the end effector at the bottom of its swing (m/s)."""
        relative_position = self.ball_position - self.sensor("pivot_position")
        relative_velocity = self.ball_velocity - self.sensor("pivot_velocity")
        return swing_speed(relative_position, relative_velocity, self.config.rope_length)

    def is_stopped(self) -> bool:
        """Whether the swing speed and the end-effector speed are both below `stop_speed`."""
        threshold = self.config.stop_speed
        return self.swing_speed() < threshold and float(np.linalg.norm(self.end_effector_velocity)) < threshold

    # --- hooks ---------------------------------------------------------------------------

    def _outcome(self) -> tuple[float, bool, dict[str, Any]]:
        stopped = self.is_stopped()
        info = self._info()
        info["is_success"] = stopped
        return -self.config.decision_seconds, stopped, info

    def _info(self) -> dict[str, Any]:
        return {"time": self.time, "swing_speed": self.swing_speed()}

    def _observation(self) -> np.ndarray:
        ball_axes = [*range(len(self.axes)), 2]  # the moved axes and z
        ball, ball_v = self.ball_position[ball_axes], self.ball_velocity[ball_axes]
        ee, ee_v = self.end_effector_position, self.end_effector_velocity
        return np.array([*ee, *ball, *ee_v, *ball_v], dtype=np.float32)

    def _draw_speed_bar(self, canvas: Canvas, left: float, bottom: float, width: float) -> None:
        """A bar showing the swing speed, with a mark at the stopping threshold (full: 4 x threshold)."""
        threshold = self.config.stop_speed
        full = 4.0 * threshold
        fraction = min(self.swing_speed() / full, 1.0)
        height = 0.03
        canvas.rectangle((left + width / 2, bottom + height / 2), (width / 2, height / 2), BAR_BACK)
        if fraction > 0:
            color = BAR_GOOD if self.swing_speed() < threshold else BAR_BAD
            bar = width * fraction
            canvas.rectangle((left + bar / 2, bottom + height / 2), (bar / 2, height / 2), color)
        mark = left + width * threshold / full
        canvas.line((mark, bottom - 0.01), (mark, bottom + height + 0.01), 0.006, MARK)


class PendulumStopping1DEnv(PendulumStoppingEnv):
    """Pendulum stopping 1D: the end effector moves along x, the ball swings in the x-z plane."""

    moves: ClassVar[Moves] = LINE_MOVES
    axes: ClassVar[tuple[str, ...]] = ("x",)
    joint_xml: ClassVar[str] = '<joint name="swing" type="hinge" axis="0 1 0"'
    observation_names: ClassVar[tuple[str, ...]] = pendulum_observation_names(axes)
    observation_units: ClassVar[tuple[str, ...]] = pendulum_observation_units(axes)
    config_type: ClassVar[type[Pendulum1DConfig]] = Pendulum1DConfig
    config: Pendulum1DConfig

    def _reset_state(self, rng: np.random.Generator) -> None:
        low, high = self.config.release_angle_range
        angle = float(rng.uniform(low, high)) * float(rng.choice([-1.0, 1.0]))
        self.place_end_effector(np.zeros(1))
        self.data.qpos[self._swing_qpos] = angle

    def _new_canvas(self) -> Canvas:
        c = self.config
        span = c.workspace_half_width + c.rope_length * 0.3
        return Canvas(
            *self.render_size,
            x_range=(-span, span),
            y_range=(c.height - 1.3 * c.rope_length, c.height + 1.3 * c.rope_length),
            background=BACKGROUND,
        )

    def _draw(self, canvas: Canvas) -> None:
        c = self.config
        half = c.workspace_half_width
        canvas.line((-half, c.height), (half, c.height), 0.012, RAIL)
        ee = np.array([self.end_effector_position[0], c.height])
        ball = self.ball_position[[0, 2]]
        canvas.line(ee, ball, 0.008, ROPE)
        canvas.rectangle(ee, (0.045, 0.025), EE_COLOR)
        canvas.circle(ball, c.ball_radius * 1.3, BALL)
        self._draw_speed_bar(canvas, -half, c.height - 1.25 * c.rope_length, 2 * half)


class PendulumStopping2DEnv(PendulumStoppingEnv):
    """Pendulum stopping 2D: the end effector moves in the horizontal plane, the ball swings in circles."""

    moves: ClassVar[Moves] = PLANE_MOVES
    axes: ClassVar[tuple[str, ...]] = ("x", "y")
    joint_xml: ClassVar[str] = '<joint name="swing" type="ball"'
    observation_names: ClassVar[tuple[str, ...]] = pendulum_observation_names(axes)
    observation_units: ClassVar[tuple[str, ...]] = pendulum_observation_units(axes)
    config_type: ClassVar[type[Pendulum2DConfig]] = Pendulum2DConfig
    config: Pendulum2DConfig

    def _reset_state(self, rng: np.random.Generator) -> None:
        c = self.config
        cone = float(rng.uniform(*c.cone_angle_range))
        azimuth = float(rng.uniform(-math.pi, math.pi))
        direction = float(rng.choice([-1.0, 1.0]))
        speed_fraction = float(rng.uniform(*c.circular_speed_range))
        self.place_end_effector(np.zeros(2))
        # Rotate the hanging rope (0, 0, -1) by `cone` about the horizontal axis normal to the azimuth.
        rope = np.array(
            [
                math.sin(cone) * math.cos(azimuth),
                math.sin(cone) * math.sin(azimuth),
                -math.cos(cone),
            ]
        )
        axis = np.array([math.sin(azimuth), -math.cos(azimuth), 0.0])
        quaternion = np.array([math.cos(cone / 2), *(math.sin(cone / 2) * axis)])
        # Circular swing: g tan(cone) = v^2 / (L sin(cone)); spin about the vertical at v / (L sin(cone)).
        circular_speed = math.sqrt(GRAVITY * c.rope_length * math.sin(cone) * math.tan(cone))
        spin = direction * speed_fraction * circular_speed / (c.rope_length * math.sin(cone))
        world_omega = spin * (np.array([0.0, 0.0, 1.0]) - rope[2] * rope)
        rotation = _quaternion_matrix(quaternion)
        self.data.qpos[self._swing_qpos : self._swing_qpos + 4] = quaternion
        self.data.qvel[self._swing_dof : self._swing_dof + 3] = rotation.T @ world_omega  # local frame

    def _new_canvas(self) -> Canvas:
        span = self.config.workspace_half_width + 0.5 * self.config.rope_length
        return Canvas(*self.render_size, x_range=(-span, span), y_range=(-span, span), background=BACKGROUND)

    def _draw(self, canvas: Canvas) -> None:
        c = self.config
        half = c.workspace_half_width
        canvas.rectangle((0.0, 0.0), (half, half), WORKSPACE)
        ee = self.end_effector_position
        ball = self.ball_position[:2]
        canvas.line(ee, ball, 0.008, ROPE)
        canvas.circle(ball, c.ball_radius * 1.3, BALL)
        canvas.rectangle(ee, (0.035, 0.035), EE_COLOR)
        span = half + 0.5 * c.rope_length
        self._draw_speed_bar(canvas, -half, -span + 0.05, 2 * half)


def _quaternion_matrix(quaternion: np.ndarray) -> np.ndarray:
    """The 3 x 3 rotation matrix of a unit quaternion (w, x, y, z)."""
    w, x, y, z = quaternion
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


class PendulumOracle(RobotOracle[PendulumStoppingEnv]):
    """Rule-based expert for both pendulum tasks (see the module docstring).

    Per end-effector axis it predicts, with the small-swing equation
    r'' = -w^2 r (r: ball minus end effector, the end effector moving at the
    move's constant speed for one decision), the swing energy that would be
    left if the end effector stood still afterwards,
    E = v_ball^2 / 2 + w^2 r^2 / 2, and picks the move with the least; ties
    (within `tie_tolerance` of the best) go to staying. Axes are independent
    in the small-swing equation, so the per-axis choices combine into one move.
    Stateless apart from the task geometry it reads at `reset`.
    """

    env_type: ClassVar[type[PendulumStoppingEnv]] = PendulumStoppingEnv
    tie_tolerance: float = 1e-4
    """m^2/s^2 of predicted energy within which moving is not worth it."""

    def _decide(self, task: PendulumStoppingEnv, obs: np.ndarray) -> int:
        n_axes = len(task.axes)
        ee, _, ball, ball_v = _split_pendulum_observation(obs, n_axes)
        c = task.config
        omega = c.angular_frequency
        period = c.decision_seconds
        cos_wt, sin_wt = math.cos(omega * period), math.sin(omega * period)
        setpoint = task.setpoint
        direction = []
        for axis in range(n_axes):
            steps = np.array([0.0, -1.0, 1.0])
            targets = np.clip(
                setpoint[axis] + steps * c.step_size,
                task.workspace_low[axis],
                task.workspace_high[axis],
            )
            speeds = (targets - setpoint[axis]) / period
            r0 = ball[axis] - ee[axis]
            rdot0 = ball_v[axis] - speeds
            r_end = r0 * cos_wt + rdot0 / omega * sin_wt
            rdot_end = -r0 * omega * sin_wt + rdot0 * cos_wt
            energy = 0.5 * (rdot_end + speeds) ** 2 + 0.5 * omega**2 * r_end**2
            best = int(np.argmin(energy))
            if energy[0] <= energy[best] + self.tie_tolerance:
                best = 0
            direction.append(int(steps[best]))
        return task.moves.index(tuple(direction))


def _split_pendulum_observation(obs: np.ndarray, n_axes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(ee position, ee velocity, ball position, ball velocity) along the moved axes.

    The layout of `pendulum_observation_names`: n ee positions, n + 1 ball positions (the last is z),
    then the same velocities.
    """
    velocities = obs[2 * n_axes + 1 :]
    return obs[:n_axes], velocities[:n_axes], obs[n_axes : 2 * n_axes], velocities[n_axes : 2 * n_axes]
