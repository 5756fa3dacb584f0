"""Shared machinery of the MuJoCo robot tasks: a position-controlled end effector, discrete moves.

The paper's real-robot tasks (Celemin & Kober, Sect. 4.1.3, Fig. 5) run on a
KUKA iiwa 7 whose end effector is commanded in Cartesian space. Here the arm
is not modelled: the end effector is a body on one or two slide joints (world
x, and y for the planar tasks) driven by a Cartesian servo, which is what the
arm's Cartesian controller makes of it. Per axis the servo is

    force = kp (setpoint - q) + kv (commanded_velocity - q_dot)

built from two MuJoCo actuators: an ``intvelocity`` actuator (its activation
is the setpoint, integrated by MuJoCo from the commanded velocity) and a
``velocity`` actuator (velocity feed-forward and damping). The gains put the
servo at a critically damped 40 rad/s for the end effector's mass, so it tracks
a ramp with no lag and its reaction to the pendulum's pull is sub-millimetre.

An action is a discrete change of the end-effector position (Sect. 4.1.3: "the
actions are the change of position of the robot end-effector"): each decision
moves the setpoint by `step_size` metres along each axis in {-1, 0, +1},
ramped linearly over the decision interval (constant commanded velocity
step_size / decision interval) and clipped to the workspace. One-axis tasks
have 3 actions (stay, left, right); planar tasks have the 9 combinations.

Subclasses provide their config type, the workspace, the bodies of the MJCF
model (the options, servo actuators and site sensors around them are built
here), the random initial state, the observation, the outcome of a step
(reward, termination, info) and the 2D drawing.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np

from tasks.robot.canvas import Canvas
from tasks.robot.configs import GRAVITY, RobotTaskConfig, build_config
from tasks.robot.moves import Moves

SITE_SENSORS = {
    "position": "framepos",
    "orientation": "framequat",
    "velocity": "framelinvel",
    "angular_velocity": "frameangvel",
}
"""MuJoCo sensor type of each world-frame measure of a site (sensor `<site>_<measure>`)."""

OBSERVATION_BOUNDS = {"m": 3.0, "m/s": 10.0, "unit": 1.0, "rad/s": 50.0}
"""Bound of an observation entry by its unit: generous physical limits no episode reaches."""


def observation_space(units: tuple[str, ...]) -> gym.spaces.Box:
    """A float32 Box whose entry i lies within +- OBSERVATION_BOUNDS[units[i]]."""
    unknown = sorted(set(units) - set(OBSERVATION_BOUNDS))
    if unknown:
        raise ValueError(f"expected observation units among {sorted(OBSERVATION_BOUNDS)}, got {unknown}")
    high = np.array([OBSERVATION_BOUNDS[u] for u in units], dtype=np.float32)
    return gym.spaces.Box(-high, high, dtype=np.float32)


def slide_joints_xml(axes: tuple[str, ...]) -> str:
    """MJCF slide joints ee_<axis> of the end-effector body along world x and y."""
    directions = {"x": "1 0 0", "y": "0 1 0"}
    return "\n      ".join(f'<joint name="ee_{axis}" type="slide" axis="{directions[axis]}"/>' for axis in axes)


def site_sensors_xml(site_sensors: tuple[tuple[str, str], ...]) -> str:
    """MJCF <sensor> children for (site, measure) pairs, each named <site>_<measure> (see SITE_SENSORS)."""
    return "\n    ".join(
        f'<{SITE_SENSORS[measure]} name="{site}_{measure}" objtype="site" objname="{site}"/>'
        for site, measure in site_sensors
    )


def servo_actuators_xml(axes: tuple[str, ...], low: np.ndarray, high: np.ndarray, config: RobotTaskConfig) -> str:
    """MJCF <actuator> children for the end-effector servo on joints ee_<axis>."""
    lines = []
    for axis, lo, hi in zip(axes, low, high, strict=True):
        lines.append(
            f'<intvelocity name="ee_{axis}_position" joint="ee_{axis}" kp="{config.servo_kp:.6g}" '
            f'actrange="{lo:.6g} {hi:.6g}"/>'
        )
        lines.append(f'<velocity name="ee_{axis}_velocity" joint="ee_{axis}" kv="{config.servo_kv:.6g}"/>')
    return "\n    ".join(lines)


class EndEffectorEnv(gym.Env, ABC):
    """A MuJoCo task driven by discrete end-effector moves (see the module docstring).

    Subclasses set `config_type`, `moves`, `axes`, the observation names and
    units and the sensed sites, and implement the hooks `_workspace_half_size`,
    `_bodies_xml`, `_reset_state`, `_observation`, `_outcome`, `_new_canvas`
    and `_draw` (and `_bind_model`, `_default_geom_attributes` where needed).
    Constructed as ``Env(render_mode, render_size, config=None, **config_fields)``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 10}

    config_type: ClassVar[type[RobotTaskConfig]]
    """The task's frozen settings class (defaults and validation)."""
    moves: ClassVar[Moves]
    axes: ClassVar[tuple[str, ...]]
    observation_names: ClassVar[tuple[str, ...]]
    """What each observation entry is (world frame)."""
    observation_units: ClassVar[tuple[str, ...]]
    """The unit of each observation entry: "m", "m/s", "unit" (sin/cos) or "rad/s"."""
    watch_substeps: ClassVar[bool] = False
    """Call `_after_substep` after every physics step (for events shorter than a decision)."""
    model_name: ClassVar[str | None] = None
    """The MJCF model's name (None: the class name)."""
    site_sensors: ClassVar[tuple[tuple[str, str], ...]] = ()
    """(site, measure) pairs read through `sensor("<site>_<measure>")` (measures of SITE_SENSORS)."""

    def __init__(
        self,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (400, 400),
        config: RobotTaskConfig | None = None,
        **config_fields: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"expected render_mode None or one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        width, height = render_size
        if width <= 0 or height <= 0:
            raise ValueError(f"expected a positive render_size (width, height), got {render_size!r}")
        self.config = config = build_config(self.config_type, config, config_fields)
        self.render_mode = render_mode
        self.render_size = (int(width), int(height))
        self.metadata = {**self.metadata, "render_fps": config.decision_rate_hz}
        half = np.asarray(self._workspace_half_size(), dtype=np.float64)
        self.workspace_low, self.workspace_high = -half, half
        if self.workspace_low.shape != (len(self.axes),) or np.any(self.workspace_low >= self.workspace_high):
            raise ValueError(
                f"expected workspace bounds low < high of shape ({len(self.axes)},), "
                f"got {self.workspace_low} and {self.workspace_high}"
            )

        self.model = mujoco.MjModel.from_xml_string(self._build_xml())
        self.model.opt.timestep = config.timestep
        self.data = mujoco.MjData(self.model)
        self._ee_joints = [self._joint_address(f"ee_{a}") for a in self.axes]
        self._position_actuators = [self._actuator_id(f"ee_{a}_position") for a in self.axes]
        self._velocity_actuators = [self._actuator_id(f"ee_{a}_velocity") for a in self.axes]
        self._setpoint_act = [int(self.model.actuator_actadr[i]) for i in self._position_actuators]
        self._move_array = self.moves.array * config.step_size
        self._sensor_slices = {
            self.model.sensor(i).name: slice(int(adr), int(adr + dim))
            for i, (adr, dim) in enumerate(zip(self.model.sensor_adr, self.model.sensor_dim, strict=True))
        }

        self.action_space = gym.spaces.Discrete(len(self.moves.names))
        if len(self.observation_names) != len(self.observation_units):
            raise ValueError(
                f"{type(self).__name__}: expected one unit per observation entry, got "
                f"{len(self.observation_names)} names and {len(self.observation_units)} units"
            )
        self.observation_space = observation_space(self.observation_units)
        self.elapsed_steps = 0
        self._needs_reset = True
        self._bind_model()

    # --- model lookups -------------------------------------------------------------------

    def _build_xml(self) -> str:
        """The task's MJCF model: its bodies, with the options, the servo actuators and the site sensors."""
        c = self.config
        defaults = self._default_geom_attributes()
        sensors = site_sensors_xml(self.site_sensors)
        return f"""
<mujoco model="{self.model_name or type(self).__name__}">
  <option timestep="{c.timestep}" integrator="implicitfast" gravity="0 0 {-GRAVITY}"/>
  {f"<default><geom {defaults}/></default>" if defaults else ""}
  <worldbody>
    {self._bodies_xml()}
  </worldbody>
  <actuator>
    {servo_actuators_xml(self.axes, self.workspace_low, self.workspace_high, c)}
  </actuator>
  {f"<sensor>{sensors}</sensor>" if sensors else ""}
</mujoco>"""

    @abstractmethod
    def _bodies_xml(self) -> str:
        """The MJCF <worldbody> children: the end effector (joints from slide_joints_xml) and the task's objects."""

    def _default_geom_attributes(self) -> str:
        """Attributes of the model's default <geom> (none: MuJoCo's defaults)."""
        return ""

    @abstractmethod
    def _workspace_half_size(self) -> np.ndarray:
        """m, the setpoint stays within +- these along each axis (from `self.config`)."""

    def _bind_model(self) -> None:
        """Look up what the task reads in the built model and set its state before the first reset."""

    def _joint_address(self, name: str) -> tuple[int, int]:
        joint = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if joint < 0:
            raise ValueError(f"expected a joint named {name!r} in the {type(self).__name__} model")
        return int(self.model.jnt_qposadr[joint]), int(self.model.jnt_dofadr[joint])

    def _actuator_id(self, name: str) -> int:
        actuator = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        if actuator < 0:
            raise ValueError(f"expected an actuator named {name!r} in the {type(self).__name__} model")
        return actuator

    def sensor(self, name: str) -> np.ndarray:
        """A copy of the named sensor's current reading."""
        try:
            where = self._sensor_slices[name]
        except KeyError:
            raise ValueError(
                f"expected a sensor among {sorted(self._sensor_slices)} in the {type(self).__name__} model, "
                f"got {name!r}"
            ) from None
        return self.data.sensordata[where].copy()

    # --- end-effector state --------------------------------------------------------------

    @property
    def end_effector_position(self) -> np.ndarray:
        """World coordinates of the end effector along its axes (m)."""
        return np.array([self.data.qpos[q] for q, _ in self._ee_joints])

    @property
    def end_effector_velocity(self) -> np.ndarray:
        """Velocity of the end effector along its axes (m/s)."""
        return np.array([self.data.qvel[v] for _, v in self._ee_joints])

    @property
    def setpoint(self) -> np.ndarray:
        """The servo's current position setpoint along each axis (m)."""
        return np.array([self.data.act[a] for a in self._setpoint_act])

    @property
    def time(self) -> float:
        """Simulated seconds since the reset."""
        return float(self.data.time)

    def place_end_effector(self, position: np.ndarray) -> None:
        """Put the end effector and its setpoint at `position`, at rest (for `_reset_state`)."""
        position = np.clip(np.asarray(position, dtype=np.float64), self.workspace_low, self.workspace_high)
        for (q, v), a, p in zip(self._ee_joints, self._setpoint_act, position, strict=True):
            self.data.qpos[q] = p
            self.data.qvel[v] = 0.0
            self.data.act[a] = p

    # --- gymnasium API -------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        mujoco.mj_resetData(self.model, self.data)
        self._reset_state(self.np_random)
        mujoco.mj_forward(self.model, self.data)
        self.elapsed_steps = 0
        self._needs_reset = False
        return self._observation(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._needs_reset:
            raise RuntimeError(f"{type(self).__name__}.step called before reset or after the episode ended")
        if isinstance(action, bool | np.bool_) or not self.action_space.contains(action):
            raise ValueError(
                f"expected an action index in 0..{self.action_space.n - 1} "
                f"({', '.join(self.moves.names)}), got {action!r}"
            )
        self._command(int(action))
        if self.watch_substeps:
            for _ in range(self.config.frame_skip):
                mujoco.mj_step(self.model, self.data)
                self._after_substep()
        else:
            mujoco.mj_step(self.model, self.data, nstep=self.config.frame_skip)
        self._after_decision()
        # mj_step evaluates sensors before integrating; refresh them for the state just reached.
        mujoco.mj_forward(self.model, self.data)
        self.elapsed_steps += 1
        reward, terminated, info = self._outcome()
        truncated = not terminated and self.elapsed_steps >= self.config.max_episode_steps
        if terminated or truncated:
            self._needs_reset = True
        return self._observation(), reward, terminated, truncated, info

    def _command(self, action: int) -> None:
        """Ramp the setpoint to (setpoint + move) clipped to the workspace over the next decision."""
        setpoint = self.setpoint
        target = np.clip(setpoint + self._move_array[action], self.workspace_low, self.workspace_high)
        velocity = (target - setpoint) / self.config.decision_seconds
        for position_actuator, velocity_actuator, v in zip(
            self._position_actuators, self._velocity_actuators, velocity, strict=True
        ):
            self.data.ctrl[position_actuator] = v
            self.data.ctrl[velocity_actuator] = v
        self._target = target

    def _after_decision(self) -> None:
        """Snap the integrated setpoint onto the commanded target (removes round-off drift)."""
        for a, p in zip(self._setpoint_act, self._target, strict=True):
            self.data.act[a] = p

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                f'{type(self).__name__}.render called with render_mode None; pass render_mode="rgb_array" to get frames'
            )
            return None
        canvas = self._new_canvas()
        self._draw(canvas)
        return canvas.image()

    # --- task hooks ----------------------------------------------------------------------

    @abstractmethod
    def _reset_state(self, rng: np.random.Generator) -> None:
        """Set qpos, qvel and the setpoint of a new episode from `rng` (mj_forward follows)."""

    def _after_substep(self) -> None:
        """Record events after one physics step (only called when `watch_substeps` is set)."""

    @abstractmethod
    def _observation(self) -> np.ndarray:
        """The float32 observation of the current state."""

    @abstractmethod
    def _outcome(self) -> tuple[float, bool, dict[str, Any]]:
        """(reward, terminated, info) after a decision; info["is_success"] is the objective so far."""

    def _info(self) -> dict[str, Any]:
        """The info of the reset (subclasses add task measures)."""
        return {"time": self.time}

    @abstractmethod
    def _new_canvas(self) -> Canvas:
        """An empty canvas showing the task's world rectangle."""

    @abstractmethod
    def _draw(self, canvas: Canvas) -> None:
        """Draw the current state onto `canvas` (must not change the simulation)."""
