"""Frozen settings of the MuJoCo robot tasks (no MuJoCo import: cheap to load for the task registry).

`RobotTaskConfig` holds what every task shares (decision rate, physics step,
move size, episode length, the end-effector servo), `TableTopConfig` adds the
table of the tasks seen from above; each task adds its geometry,
randomisation and success thresholds. Derived values (frame skip, episode
steps, servo gains, target pose...) are properties. Environments take a
config object and/or its fields as keyword arguments (`build_config`);
sequences given for tuple fields (e.g. lists from a JSON file) are stored as
tuples of floats, so configs stay hashable.

Single numbers are checked with the project's shared range checks
(`common.checks`: "X.field must be > 0, got ..."); tuples, (low, high) ranges
and relations between fields, which those do not cover, with the local
helpers below.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, TypeVar

from common.checks import require_in, require_positive

GRAVITY = 9.81
"""m/s^2, the models' gravity."""

SERVO_NATURAL_FREQUENCY = 40.0
"""rad/s of the critically damped end-effector servo (kp = m w^2, kv = 2 m w)."""


def _field(config: object, name: str) -> str:
    """How messages name field `name` of `config` ("GoalkeeperConfig.line_y")."""
    return f"{type(config).__name__}.{name}"


def _number(config: object, name: str) -> float:
    """Field `name` as a float, for checks that relate several fields; refuses non-numbers and infinities."""
    value = getattr(config, name)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{_field(config, name)}: expected a finite number, got {value!r}")
    return float(value)


def _require_positive(config: object, *names: str) -> None:
    """Every field in `names` is a finite number > 0 (the project's shared check)."""
    for name in names:
        require_positive(getattr(config, name), _field(config, name))


def _require_non_negative(config: object, *names: str) -> None:
    """Every field in `names` is a finite number >= 0 (the project's shared check)."""
    for name in names:
        require_in(getattr(config, name), _field(config, name), 0.0, math.inf, open_high=True)


def _require_vector(config: object, name: str, length: int, *, positive: bool = False) -> None:
    """Store field `name` as a tuple of `length` finite floats (positive ones if asked)."""
    value = getattr(config, name)
    try:
        items = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        items = ()
    if len(items) != length or not all(math.isfinite(v) and (v > 0 or not positive) for v in items):
        kind = "positive " if positive else ""
        raise ValueError(f"{_field(config, name)}: expected {length} finite {kind}numbers, got {value!r}")
    object.__setattr__(config, name, items)


def _require_range(config: object, name: str, lowest: float = -math.inf, highest: float = math.inf) -> None:
    """Field `name` is a (low, high) pair with lowest <= low <= high <= highest."""
    _require_vector(config, name, 2)
    low, high = getattr(config, name)
    if not lowest <= low <= high <= highest:
        raise ValueError(
            f"{_field(config, name)}: expected (low, high) with "
            f"{lowest:g} <= low <= high <= {highest:g}, got {(low, high)!r}"
        )


@dataclass(frozen=True)
class RobotTaskConfig:
    """Settings every robot task shares: decision rate, physics step, move size, episode length."""

    decision_rate_hz: float = 10.0
    """Decisions per second (people teach at this rate; 10 Hz as the authors' 0.1 s delay)."""
    timestep: float = 0.002
    """Physics step in seconds; 1 / (decision_rate_hz * timestep) must be an integer."""
    step_size: float = 0.03
    """Metres the end-effector setpoint moves per decision along each moved axis."""
    episode_seconds: float = 20.0
    """Simulated seconds before the episode is truncated."""
    end_effector_mass: float = 2.0
    """kg of the end-effector body (sets the servo gains)."""

    def __post_init__(self) -> None:
        _require_positive(self, "decision_rate_hz", "timestep", "step_size", "episode_seconds", "end_effector_mass")
        ratio = 1.0 / (self.decision_rate_hz * self.timestep)
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(
                f"{type(self).__name__}: expected 1 / (decision_rate_hz * timestep) to be an integer, "
                f"got 1 / ({self.decision_rate_hz} * {self.timestep}) = {ratio:.6g}"
            )

    @property
    def decision_seconds(self) -> float:
        """Simulated seconds per decision."""
        return 1.0 / self.decision_rate_hz

    @property
    def frame_skip(self) -> int:
        """Physics steps per decision."""
        return round(1.0 / (self.decision_rate_hz * self.timestep))

    @property
    def max_episode_steps(self) -> int:
        """Decisions per episode before truncation."""
        return round(self.episode_seconds * self.decision_rate_hz)

    @property
    def max_speed(self) -> float:
        """m/s of the end effector along one axis while a move is held."""
        return self.step_size * self.decision_rate_hz

    @property
    def servo_kp(self) -> float:
        """N/m of the position term of the end-effector servo."""
        return self.end_effector_mass * SERVO_NATURAL_FREQUENCY**2

    @property
    def servo_kv(self) -> float:
        """N s/m of the velocity term of the end-effector servo (critical damping)."""
        return 2.0 * self.end_effector_mass * SERVO_NATURAL_FREQUENCY


ConfigT = TypeVar("ConfigT", bound=RobotTaskConfig)


def build_config(config_type: type[ConfigT], config: ConfigT | None, overrides: dict[str, Any]) -> ConfigT:
    """`config` (or the defaults) with field `overrides`; unknown fields raise a TypeError naming the valid ones."""
    if config is not None and not isinstance(config, config_type):
        raise TypeError(f"expected config to be a {config_type.__name__}, got {type(config).__name__}")
    valid = {f.name for f in dataclasses.fields(config_type)}
    unknown = sorted(set(overrides) - valid)
    if unknown:
        raise TypeError(f"unknown {config_type.__name__} field(s) {unknown}; expected some of {sorted(valid)}")
    base = config if config is not None else config_type()
    return dataclasses.replace(base, **overrides) if overrides else base


@dataclass(frozen=True)
class PendulumConfig(RobotTaskConfig):
    """Settings shared by both pendulum tasks (see `tasks.robot.pendulum` for the model)."""

    episode_seconds: float = 20.0
    """Simulated seconds before truncation; the expert stops every start in under 8 s."""
    rope_length: float = 0.5
    """m from the end effector to the ball's centre (small-swing period 1.42 s)."""
    ball_radius: float = 0.03
    """m; the ball is a solid sphere, so the period is 0.14% longer than a point mass's."""
    ball_mass: float = 0.1
    """kg of the ball."""
    pivot_damping: float = 0.0005
    """N m s/rad at the pivot: a free swing decays with time constant 2 m L^2 / damping (100 s)."""
    stop_speed: float = 0.1
    """m/s below which the swing speed and the end-effector speed count as stopped."""
    height: float = 1.0
    """m above the floor of the end effector."""
    workspace_half_width: float = 0.8
    """m; the end-effector setpoint stays within +- this along each moved axis."""

    def __post_init__(self) -> None:
        super().__post_init__()
        _require_positive(
            self, "rope_length", "ball_radius", "ball_mass", "stop_speed", "height", "workspace_half_width"
        )
        _require_non_negative(self, "pivot_damping")
        if self.ball_radius >= self.rope_length:
            raise ValueError(
                f"{type(self).__name__}: expected ball_radius < rope_length, "
                f"got {self.ball_radius} >= {self.rope_length}"
            )

    @property
    def effective_length(self) -> float:
        """m of the equivalent simple pendulum of the link with a solid ball (L + 2 r^2 / (5 L))."""
        return self.rope_length + 2.0 * self.ball_radius**2 / (5.0 * self.rope_length)

    @property
    def angular_frequency(self) -> float:
        """rad/s of small swings with the end effector held still."""
        return math.sqrt(GRAVITY / self.effective_length)

    @property
    def small_swing_period(self) -> float:
        """s of one small swing with the end effector held still."""
        return 2.0 * math.pi / self.angular_frequency


@dataclass(frozen=True)
class Pendulum1DConfig(PendulumConfig):
    """Pendulum stopping 1D: a release from above the end effector, swinging in the x-z plane."""

    release_angle_range: tuple[float, float] = (math.radians(100.0), math.radians(120.0))
    """rad from hanging straight down at which the ball is released at rest (either side)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        _require_range(self, "release_angle_range", 0.0, math.pi - 1e-6)


@dataclass(frozen=True)
class Pendulum2DConfig(PendulumConfig):
    """Pendulum stopping 2D: a conical-pendulum start swinging in circles."""

    cone_angle_range: tuple[float, float] = (math.radians(20.0), math.radians(40.0))
    """rad between the rope and the vertical at the start."""
    circular_speed_range: tuple[float, float] = (0.8, 1.0)
    """Start speed as a fraction of the speed of a circular (conical) swing at that angle."""

    def __post_init__(self) -> None:
        super().__post_init__()
        _require_range(self, "cone_angle_range", 1e-6, math.pi / 2 - 1e-6)
        _require_range(self, "circular_speed_range", 0.0)


@dataclass(frozen=True)
class TableTopConfig(RobotTaskConfig):
    """Settings of a task on a table top seen from above (goalkeeper, box pushing)."""

    table_half_size: tuple[float, float] = (0.6, 0.4)
    """m, half extents of the table top along x and y (centred at the origin, top at z = 0)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        _require_vector(self, "table_half_size", 2, positive=True)


@dataclass(frozen=True)
class GoalkeeperConfig(TableTopConfig):
    """Geometry and randomisation of the goalkeeper task (see `tasks.robot.goalkeeper`)."""

    episode_seconds: float = 6.0
    """Simulated seconds before truncation; the slowest puck reaches the line in under 3 s."""
    table_half_size: tuple[float, float] = (0.6, 0.55)
    """m, half extents of the table top along x and y (centred at the origin, top at z = 0)."""
    line_y: float = 0.45
    """m, the y of the end effector's line (the goal line)."""
    workspace_half_width: float = 0.55
    """m; the paddle's centre stays within +- this along x."""
    paddle_half_size: tuple[float, float] = (0.06, 0.015)
    """m, half width (along the line) and half depth of the paddle."""
    object_radius: float = 0.04
    """m, radius of the puck."""
    object_mass: float = 0.2
    """kg of the puck."""
    object_damping: float = 0.004
    """N s/m of the puck's sliding resistance (speed decays by damping / mass per second)."""
    start_y: float = -0.45
    """m, the y at which the puck starts."""
    start_x_range: tuple[float, float] = (-0.4, 0.4)
    """m, range of the puck's starting x."""
    aim_x_range: tuple[float, float] = (-0.45, 0.45)
    """m, range of the x at which the puck's initial heading crosses the goal line."""
    speed_range: tuple[float, float] = (0.35, 0.55)
    """m/s, range of the puck's initial speed."""

    def __post_init__(self) -> None:
        super().__post_init__()
        _require_positive(self, "workspace_half_width", "object_radius", "object_mass")
        _require_vector(self, "paddle_half_size", 2, positive=True)
        half_x, half_y = self.table_half_size
        _require_range(self, "start_x_range", -half_x, half_x)
        _require_range(self, "aim_x_range", -half_x, half_x)
        _require_range(self, "speed_range", 1e-6)
        _require_non_negative(self, "object_damping")
        if not -half_y < _number(self, "start_y") < _number(self, "line_y") < half_y:
            raise ValueError(
                "GoalkeeperConfig: expected -table_half_size[1] < start_y < line_y < table_half_size[1], "
                f"got start_y={self.start_y}, line_y={self.line_y}, table_half_size={self.table_half_size}"
            )
        if self.workspace_half_width > half_x:
            raise ValueError(
                f"GoalkeeperConfig: expected workspace_half_width <= table half width {half_x}, "
                f"got {self.workspace_half_width}"
            )


def wrap_half_turn(angle: float) -> float:
    """`angle` modulo pi, in [-pi/2, pi/2) (a box's yaw error, by its half-turn symmetry)."""
    return (angle + math.pi / 2) % math.pi - math.pi / 2


@dataclass(frozen=True)
class BoxPushingConfig(TableTopConfig):
    """Geometry, randomisation and success tolerances of box pushing (see `tasks.robot.box_pushing`)."""

    step_size: float = 0.02
    """Metres the setpoint moves per decision along each moved axis (0.2 m/s)."""
    episode_seconds: float = 120.0
    """Simulated seconds before the episode ends unsuccessfully (the paper's 2 minutes)."""
    table_half_size: tuple[float, float] = (0.75, 0.4)
    """m, half extents of the table top along x and y (centred at the origin, top at z = 0)."""
    box_half_size: tuple[float, float, float] = (0.08, 0.05, 0.04)
    """m, half extents of both boxes (x is the long side)."""
    box_mass: float = 0.5
    """kg of the movable box."""
    friction: float = 0.4
    """Sliding friction coefficient of every contact."""
    pusher_radius: float = 0.02
    """m, radius of the end effector's finger."""
    reference_position: tuple[float, float] = (-0.45, 0.0)
    """m, centre of the fixed reference box (yaw 0)."""
    target_gap: float = 0.01
    """m between the reference box's right face and the target pose's left face."""
    start_x_range: tuple[float, float] = (0.2, 0.45)
    """m, range of the movable box's starting x."""
    start_y_range: tuple[float, float] = (-0.15, 0.15)
    """m, range of the movable box's starting y."""
    start_yaw_range: tuple[float, float] = (-math.pi / 2, math.pi / 2)
    """rad, range of the movable box's starting yaw (the full half turn: any orientation)."""
    end_effector_start: tuple[float, float] = (0.0, -0.3)
    """m, where the finger starts each episode."""
    position_tolerance: float = 0.03
    """m, largest distance of the box's centre from the target's that counts as reached."""
    yaw_tolerance: float = math.radians(10.0)
    """rad, largest yaw error (modulo pi) that counts as reached."""

    def __post_init__(self) -> None:
        super().__post_init__()
        _require_positive(self, "box_mass", "friction", "pusher_radius", "position_tolerance", "yaw_tolerance")
        _require_non_negative(self, "target_gap")
        _require_vector(self, "box_half_size", 3, positive=True)
        _require_vector(self, "reference_position", 2)
        _require_vector(self, "end_effector_start", 2)
        half_x, half_y = self.table_half_size
        _require_range(self, "start_x_range", -half_x, half_x)
        _require_range(self, "start_y_range", -half_y, half_y)
        _require_range(self, "start_yaw_range")
        for name, (x, y) in (
            ("reference_position", self.reference_position),
            ("target_position", self.target_position),
            ("end_effector_start", self.end_effector_start),
        ):
            if not (abs(x) < half_x and abs(y) < half_y):
                raise ValueError(
                    f"BoxPushingConfig.{name}: expected a point on the table "
                    f"(|x| < {half_x}, |y| < {half_y}), got {(x, y)!r}"
                )

    @property
    def target_position(self) -> tuple[float, float]:
        """m, centre of the target pose: right beside the reference box."""
        x, y = self.reference_position
        return (x + 2.0 * self.box_half_size[0] + self.target_gap, y)

    @property
    def target_yaw(self) -> float:
        """rad, yaw of the target pose (the reference box's)."""
        return 0.0

    @property
    def workspace_half_size(self) -> tuple[float, float]:
        """m, the finger's centre stays within +- these along x and y (inside the table edge)."""
        half_x, half_y = self.table_half_size
        return (half_x - self.pusher_radius - 0.01, half_y - self.pusher_radius - 0.01)
