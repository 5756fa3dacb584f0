"""Box pushing (paper Sect. 4.1.3, Fig. 5): push a box to a target pose beside a second box.

Top view of a table. The end effector (see `tasks.robot.end_effector`: a
servo-driven body, not an arm model) is a vertical capsule "finger" that moves
in the horizontal plane at box height. A fixed reference box stands on the left
of the table; the movable box (same size, 16 x 10 x 8 cm, 0.5 kg, a free body
with friction 0.4 on the table) starts at a random pose on the right: x and y
uniform in a region right of the centre, yaw uniform over all orientations.
The target pose is beside the reference box, 1 cm to its right, with the same
orientation. A plain box looks the same after a half turn, so orientations
are compared modulo 180 degrees.

Success: the box's centre within `position_tolerance` of the target and its
yaw within `yaw_tolerance` (modulo 180 degrees), checked after every
decision. Failure: 2 minutes of simulated time pass (the paper's limit;
truncation) or the box leaves the table top (termination). Reward 1 on the
success step and 0 otherwise, so the mean return is the success rate (the
paper's objective). Info: time, position_error, yaw_error, is_success,
off_table.

Actions: the 9 moves of `PLANE_MOVES` (stay and 8 directions, 2 cm per axis
per decision: 0.2 m/s). Observation (11 floats, world frame):
ee_x, ee_y, box_x, box_y, sin(box_yaw), cos(box_yaw), ee_vx, ee_vy, box_vx,
box_vy, box_yaw_rate (m, m/s, rad/s).

`BoxPushingOracle`: a rule-based pusher. It picks the box face whose push
direction points most towards the target (with hysteresis) and a contact
offset along that face proportional to the yaw error (an off-centre push
turns the box), walks around the boxes to the face along the shortest path
that keeps clear of them, then pushes through the contact point.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from tasks.robot.canvas import Canvas, rectangle_corners
from tasks.robot.configs import BoxPushingConfig, wrap_half_turn
from tasks.robot.end_effector import slide_joints_xml
from tasks.robot.moves import PLANE_MOVES, Moves
from tasks.robot.oracle import RobotOracle
from tasks.robot.table_top import TableTopEnv

REFERENCE_BOX = (130, 130, 140)
TARGET = (60, 160, 80)
BOX = (220, 140, 50)
BOX_STRIPE = (150, 85, 20)
PUSHER = (60, 90, 160)


@dataclass(frozen=True)
class BoxPose:
    """Planar pose of a box: centre (x, y) and yaw."""

    x: float
    y: float
    yaw: float


class BoxPushingEnv(TableTopEnv):
    """Box pushing: push the box to the target pose beside the reference box within 2 minutes."""

    config_type: ClassVar[type[BoxPushingConfig]] = BoxPushingConfig
    model_name: ClassVar[str | None] = "box_pushing"
    moves: ClassVar[Moves] = PLANE_MOVES
    axes: ClassVar[tuple[str, ...]] = ("x", "y")
    observation_names: ClassVar[tuple[str, ...]] = (
        "ee_x",
        "ee_y",
        "box_x",
        "box_y",
        "box_sin_yaw",
        "box_cos_yaw",
        "ee_vx",
        "ee_vy",
        "box_vx",
        "box_vy",
        "box_yaw_rate",
    )
    observation_units: ClassVar[tuple[str, ...]] = ("m",) * 4 + ("unit",) * 2 + ("m/s",) * 4 + ("rad/s",)
    site_sensors: ClassVar[tuple[tuple[str, str], ...]] = (
        ("box", "position"),
        ("box", "orientation"),
        ("box", "velocity"),
        ("box", "angular_velocity"),
    )
    config: BoxPushingConfig

    def _workspace_half_size(self) -> np.ndarray:
        return np.array(self.config.workspace_half_size)

    def _bind_model(self) -> None:
        self._box_qpos = self._joint_address("box")[0]

    def _default_geom_attributes(self) -> str:
        return f'friction="{self.config.friction} 0.005 0.0001" condim="3"'

    def _bodies_xml(self) -> str:
        c = self.config
        bx, by, bz = c.box_half_size
        rx, ry = c.reference_position
        # Collision groups: table (bit 0) meets boxes; finger (bit 1) meets boxes, not the table.
        return f"""
    <geom name="floor" type="plane" pos="0 0 -0.75" size="3 3 0.1" contype="1" conaffinity="1"/>
    {self._table_xml(1)}
    <geom name="reference_box" type="box" pos="{rx} {ry} {bz}" size="{bx} {by} {bz}" contype="3" conaffinity="3"/>
    <body name="box" pos="0 0 {bz}">
      <freejoint name="box"/>
      <geom name="box" type="box" size="{bx} {by} {bz}" mass="{c.box_mass}" contype="3" conaffinity="3"/>
      <site name="box"/>
    </body>
    <body name="end_effector" pos="0 0 {bz + 0.005}">
      {slide_joints_xml(self.axes)}
      <geom name="pusher" type="capsule" size="{c.pusher_radius} {bz - c.pusher_radius}"
            mass="{c.end_effector_mass}" contype="2" conaffinity="2"/>
    </body>"""

    # --- measures ------------------------------------------------------------------------

    @property
    def box_pose(self) -> BoxPose:
        """The movable box's planar pose."""
        x, y, _ = self.sensor("box_position")
        w, qx, qy, qz = self.sensor("box_orientation")
        yaw = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return BoxPose(float(x), float(y), yaw)

    def pose_errors(self) -> tuple[float, float]:
        """(distance of the box's centre from the target's, |yaw error| modulo pi)."""
        pose, c = self.box_pose, self.config
        tx, ty = c.target_position
        return math.hypot(pose.x - tx, pose.y - ty), abs(wrap_half_turn(pose.yaw - c.target_yaw))

    def is_at_target(self) -> bool:
        """Whether the box is within both tolerances of the target pose."""
        distance, yaw_error = self.pose_errors()
        return distance <= self.config.position_tolerance and yaw_error <= self.config.yaw_tolerance

    def is_off_table(self) -> bool:
        """Whether the box's centre has left the table top (it falls or has fallen)."""
        x, y, z = self.sensor("box_position")
        half_x, half_y = self.config.table_half_size
        return abs(x) > half_x or abs(y) > half_y or z < 0.5 * self.config.box_half_size[2]

    # --- hooks ---------------------------------------------------------------------------

    def _reset_state(self, rng: np.random.Generator) -> None:
        c = self.config
        x = float(rng.uniform(*c.start_x_range))
        y = float(rng.uniform(*c.start_y_range))
        yaw = float(rng.uniform(*c.start_yaw_range))
        q = self._box_qpos
        self.data.qpos[q : q + 3] = (x, y, c.box_half_size[2])
        self.data.qpos[q + 3 : q + 7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        self.place_end_effector(np.array(c.end_effector_start))

    def _observation(self) -> np.ndarray:
        pose = self.box_pose
        ee, ee_v = self.end_effector_position, self.end_effector_velocity
        box_v = self.sensor("box_velocity")
        yaw_rate = self.sensor("box_angular_velocity")[2]
        return np.array(
            [
                *ee,
                pose.x,
                pose.y,
                math.sin(pose.yaw),
                math.cos(pose.yaw),
                *ee_v,
                box_v[0],
                box_v[1],
                yaw_rate,
            ],
            dtype=np.float32,
        )

    def _outcome(self) -> tuple[float, bool, dict[str, Any]]:
        info = self._info()
        success = self.is_at_target()
        info["is_success"] = success
        info["off_table"] = not success and self.is_off_table()
        return (1.0 if success else 0.0), success or info["off_table"], info

    def _info(self) -> dict[str, Any]:
        distance, yaw_error = self.pose_errors()
        return {"time": self.time, "position_error": distance, "yaw_error": yaw_error}

    def _draw_on_table(self, canvas: Canvas) -> None:
        c = self.config
        half = c.box_half_size[:2]
        canvas.rectangle(c.reference_position, half, REFERENCE_BOX)
        canvas.outline(rectangle_corners(c.target_position, half, c.target_yaw), 0.006, TARGET)
        pose = self.box_pose
        canvas.rectangle((pose.x, pose.y), half, BOX, angle=pose.yaw)
        # A stripe along the long axis shows the orientation (the box is symmetric under a half turn).
        axis = np.array([math.cos(pose.yaw), math.sin(pose.yaw)]) * half[0] * 0.7
        centre = np.array([pose.x, pose.y])
        canvas.line(centre - axis, centre + axis, 0.012, BOX_STRIPE)
        canvas.circle(self.end_effector_position, c.pusher_radius, PUSHER)


# --- the expert ------------------------------------------------------------------------------

FACES: tuple[tuple[int, int], ...] = ((0, 1), (0, -1), (1, 1), (1, -1))
"""A face is (box axis, side): the finger stands on that side of the box and pushes across it."""


@dataclass(frozen=True)
class Rectangle:
    """An oriented rectangle in the plane (an obstacle for the finger's path)."""

    centre: np.ndarray
    half_size: np.ndarray
    yaw: float

    def to_local(self, point: np.ndarray) -> np.ndarray:
        """World point -> coordinates in the rectangle's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        d = np.asarray(point, dtype=np.float64) - self.centre
        return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])

    def to_world(self, local: np.ndarray) -> np.ndarray:
        """Coordinates in the rectangle's frame -> world point."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return self.centre + np.array([c * local[0] - s * local[1], s * local[0] + c * local[1]])

    def inflated(self, margin: float) -> Rectangle:
        """The rectangle grown by `margin` on every side."""
        return Rectangle(self.centre, self.half_size + margin, self.yaw)

    def contains(self, point: np.ndarray) -> bool:
        """Whether `point` lies strictly inside."""
        local = self.to_local(point)
        return bool(np.all(np.abs(local) < self.half_size))

    def escape_point(self, point: np.ndarray, clearance: float) -> np.ndarray:
        """`point` moved out through the nearest side to `clearance` beyond it."""
        local = self.to_local(point)
        axis = int(np.argmax(np.abs(local) - self.half_size))
        local[axis] = math.copysign(self.half_size[axis] + clearance, local[axis])
        return self.to_world(local)

    def corners(self) -> list[np.ndarray]:
        """The four corners, counter-clockwise."""
        return list(rectangle_corners(self.centre, self.half_size, self.yaw))

    def blocks(self, start: np.ndarray, end: np.ndarray) -> bool:
        """Whether the segment start-end passes through the rectangle's interior (slab test)."""
        a, b = self.to_local(start), self.to_local(end)
        d = b - a
        t0, t1 = 0.0, 1.0
        for axis in range(2):
            if abs(d[axis]) < 1e-12:
                if abs(a[axis]) >= self.half_size[axis]:
                    return False
                continue
            u0 = (-self.half_size[axis] - a[axis]) / d[axis]
            u1 = (self.half_size[axis] - a[axis]) / d[axis]
            t0, t1 = max(t0, min(u0, u1)), min(t1, max(u0, u1))
            if t0 >= t1:
                return False
        return True


def shortest_path_waypoint(
    start: np.ndarray,
    goal: np.ndarray,
    obstacles: list[Rectangle],
    clearance: float,
    reached: float,
) -> np.ndarray:
    """The first waypoint of the shortest path from start to goal around the obstacles.

    The obstacles (already inflated by the finger's size) block segments; the
    path's corners are the obstacles' corners pushed out by `clearance`; a
    corner within `reached` of the start counts as already visited. A start
    inside an obstacle (the finger touching a box) first backs straight out
    of it through the nearest side.
    """
    for obstacle in obstacles:
        if obstacle.contains(start):
            return obstacle.escape_point(start, clearance)
    nodes = [start, goal]
    for obstacle in obstacles:
        nodes.extend(obstacle.inflated(clearance).corners())

    def clear(i: int, j: int) -> bool:
        return not any(o.blocks(nodes[i], nodes[j]) for o in obstacles)

    distances = {0: 0.0}
    previous: dict[int, int] = {}
    queue = [(0.0, 0)]
    done: set[int] = set()
    while queue:
        dist, i = heapq.heappop(queue)
        if i in done:
            continue
        done.add(i)
        if i == 1:
            break
        for j in range(len(nodes)):
            if j in done or not clear(i, j):
                continue
            candidate = dist + float(np.linalg.norm(nodes[j] - nodes[i]))
            if candidate < distances.get(j, math.inf):
                distances[j] = candidate
                previous[j] = i
                heapq.heappush(queue, (candidate, j))
    if 1 not in previous:
        return goal  # no clear path (e.g. wedged between the boxes): head straight for the goal
    path = [1]
    while path[-1] != 0:
        path.append(previous[path[-1]])
    # The first node not already reached (the finger may stand on a corner it was sent to).
    for node in reversed(path[:-1]):
        if float(np.linalg.norm(nodes[node] - start)) > reached:
            return nodes[node]
    return goal


class BoxPushingOracle(RobotOracle[BoxPushingEnv]):
    """Rule-based expert for box pushing (see the module docstring).

    State kept between decisions: the face being pushed, whether the finger
    has reached it (approach or push phase) and the corner it is walking to;
    `reset` clears them.
    """

    env_type: ClassVar[type[BoxPushingEnv]] = BoxPushingEnv

    approach_distance: float = 0.02
    """m of free space between the finger and the face at the pre-push point."""
    push_depth: float = 0.03
    """m beyond the face that the finger aims at while pushing."""
    path_margin: float = 0.03
    """m of extra clearance kept from the boxes while walking around them."""
    steer_angle: float = math.radians(15.0)
    """rad by which the push may turn from the face normal towards the target (inside the friction cone)."""
    turn_first_angle: float = math.radians(15.0)
    """rad of yaw error above which the box is turned (on its long faces) before it is moved."""
    yaw_saturation: float = math.radians(10.0)
    """rad of yaw error at which the contact offset reaches its largest value."""
    offset_fraction: float = 0.75
    """Largest contact offset as a fraction of the face's half length."""

    def _forget(self) -> None:
        self._face: tuple[int, int] | None = None
        self._pushing = False
        self._waypoint: np.ndarray | None = None

    def _decide(self, task: BoxPushingEnv, obs: np.ndarray) -> int:
        c = task.config
        half = np.array(c.box_half_size[:2])
        box = Rectangle(obs[2:4].copy(), half, math.atan2(obs[4], obs[5]))
        reference = Rectangle(np.array(c.reference_position), half, c.target_yaw)
        to_target = np.array(c.target_position) - box.centre
        distance = float(np.linalg.norm(to_target))
        yaw_error = wrap_half_turn(box.yaw - c.target_yaw)
        if distance <= 0.5 * c.position_tolerance and abs(yaw_error) <= 0.5 * c.yaw_tolerance:
            self._pushing, self._waypoint = False, None
            return task.moves.stay

        face = self._choose_face(box, reference, to_target, distance, yaw_error, task)
        if face != self._face:
            self._face, self._pushing, self._waypoint = face, False, None
        contact_local, normal_local = self._contact(box, face, yaw_error, c.pusher_radius)
        contact = box.to_world(contact_local)
        approach = box.to_world(contact_local - self.approach_distance * normal_local)
        setpoint = task.setpoint
        if self._pushing and not self._on_face(box, obs[0:2], contact_local, normal_local):
            self._pushing = False  # slipped off the face or fell behind: walk back to it
        if not self._pushing and float(np.linalg.norm(setpoint - approach)) <= 0.75 * c.step_size:
            self._pushing, self._waypoint = True, None
        if self._pushing:
            normal = box.to_world(normal_local) - box.centre
            goal = contact + self.push_depth * _turn_towards(normal, to_target, self.steer_angle)
        else:
            keep_out = c.pusher_radius + 0.005
            obstacles = [box.inflated(keep_out), reference.inflated(keep_out)]
            goal = self._next_waypoint(setpoint, approach, obstacles, c.step_size)
        return self._move_towards(task, goal)

    def _contact(
        self, box: Rectangle, face: tuple[int, int], yaw_error: float, pusher_radius: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Where the finger's centre touches `face` (box frame) and the push direction (box frame).

        The contact is offset from the face's middle in proportion to the yaw
        error: a push along n at offset s along rot90(n) turns the box with
        torque -f s, so s has the sign of the error. In the box frame rot90(n)
        is -side * e_y for the faces across x and +side * e_x for those across y.
        """
        axis, side = face
        tangent_axis = 1 - axis
        offset_limit = self.offset_fraction * box.half_size[tangent_axis]
        offset = offset_limit * float(np.clip(yaw_error / self.yaw_saturation, -1.0, 1.0))
        tangent_sign = -side if axis == 0 else side
        contact = np.zeros(2)
        contact[axis] = side * (box.half_size[axis] + pusher_radius)
        contact[tangent_axis] = tangent_sign * offset
        normal = np.zeros(2)
        normal[axis] = -side
        return contact, normal

    def _on_face(
        self,
        box: Rectangle,
        finger: np.ndarray,
        contact_local: np.ndarray,
        normal_local: np.ndarray,
    ) -> bool:
        """Whether the finger is still at the contact point (within slack), pushing can go on."""
        offset = box.to_local(finger) - contact_local
        behind = -float(offset @ normal_local)  # distance back from the contact, away from the box
        across = float(np.linalg.norm(offset + behind * normal_local))
        return -0.01 <= behind <= self.approach_distance + 0.02 and across <= 0.02

    def _next_waypoint(
        self, setpoint: np.ndarray, approach: np.ndarray, obstacles: list[Rectangle], step: float
    ) -> np.ndarray:
        """The next point on the way to the approach point; a corner is kept until it is reached.

        Keeping the corner stops the finger from chattering on the edge of a
        box's keep-out zone, where the straight line to the approach point
        flips between blocked and clear as the 8-direction moves leave it.
        """
        reached = 0.75 * step
        waypoint = self._waypoint
        if (
            waypoint is None
            or float(np.linalg.norm(setpoint - waypoint)) <= reached
            or any(o.contains(waypoint) for o in obstacles)
        ):
            waypoint = shortest_path_waypoint(setpoint, approach, obstacles, self.path_margin, reached)
            is_final = float(np.linalg.norm(waypoint - approach)) < 1e-9
            self._waypoint = None if is_final else waypoint
        return waypoint

    def _choose_face(
        self,
        box: Rectangle,
        reference: Rectangle,
        to_target: np.ndarray,
        distance: float,
        yaw_error: float,
        task: BoxPushingEnv,
    ) -> tuple[int, int]:
        """The face to push: the one whose push direction best points at the target.

        While the yaw error exceeds `turn_first_angle`, or once the position is
        good, only the long faces are used (the longest lever for turning the
        box). Faces whose approach point is off the workspace or inside the
        reference box are left out. The current face is kept while it still
        points within about 60 degrees of the target and nearly as well as the best.
        """
        c = task.config
        long_faces_only = abs(yaw_error) > self.turn_first_angle or distance <= 0.5 * c.position_tolerance
        direction = to_target / distance if distance > 1e-9 else np.zeros(2)
        scores: dict[tuple[int, int], float] = {}
        for axis, side in FACES:
            if long_faces_only and axis != 1:
                continue
            stand = np.zeros(2)
            stand[axis] = side * (box.half_size[axis] + c.pusher_radius + self.approach_distance)
            stand_world = box.to_world(stand)
            reachable = np.all(np.abs(stand_world) <= task.workspace_high) and not reference.inflated(
                c.pusher_radius
            ).contains(stand_world)
            if not reachable:
                continue
            push = np.zeros(2)
            push[axis] = -side
            push_world = box.to_world(push) - box.centre
            scores[(axis, side)] = float(push_world @ direction)
        if not scores:
            return self._face or FACES[0]
        best = max(scores, key=scores.__getitem__)
        if self._face in scores and scores[self._face] >= max(0.5, scores[best] - 0.25):
            return self._face
        return best

    @staticmethod
    def _move_towards(task: BoxPushingEnv, goal: np.ndarray) -> int:
        """The move heading most directly at `goal`; within a step of it, the move landing closest.

        Heading by bearing (rather than by distance) keeps the 8-direction path within about a
        step of the straight line to the goal, so it does not cut the corners of the boxes.
        """
        setpoint = task.setpoint
        step = task.config.step_size
        offset = goal - setpoint
        distance = float(np.linalg.norm(offset))
        candidates = np.clip(setpoint + task.moves.array * step, task.workspace_low, task.workspace_high)
        if distance <= step:
            return int(np.argmin(np.linalg.norm(candidates - goal, axis=1)))
        directions = candidates - setpoint
        lengths = np.linalg.norm(directions, axis=1)
        cosines = np.where(lengths > 1e-12, directions @ offset / (np.maximum(lengths, 1e-12) * distance), -2.0)
        return int(np.argmax(cosines))


def _turn_towards(direction: np.ndarray, target: np.ndarray, max_angle: float) -> np.ndarray:
    """The unit vector of `direction` turned towards `target` by at most `max_angle` radians."""
    unit = direction / float(np.linalg.norm(direction))
    angle = math.atan2(unit[0] * target[1] - unit[1] * target[0], float(unit @ target))
    angle = float(np.clip(angle, -max_angle, max_angle))
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * unit[0] - s * unit[1], s * unit[0] + c * unit[1]])
