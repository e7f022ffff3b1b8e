"""Robot models: the model of a robot (joints, links, collision primitives, groups) and its arm
chains' arrays. Loading (URDF, robot files, SRDF) is :mod:`.loading`; motor drives :mod:`.drives`.

``RobotModel`` is built once and never changes (Pinocchio's model/data split): per-query work
happens in the :class:`ArmChain` functions, which only read the model's arrays.

Collision spheres are generated from the URDF's collision primitives (:mod:`.spheres`) for every
link a group's joints move; a robot file may override some links with hand-written spheres, which
must cover those links' primitives (checked at load). Links no group moves (bases, torsos) need no
spheres: the planners treat them, and the other arm at its configuration, as exact obstacles.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import PregraspInputError
from ..shapes import Mesh, Shape
from . import kinematics as K
from .limits import MotionLimits

JOINT_TYPES = {"fixed": 0, "revolute": 1, "continuous": 1, "prismatic": 2}
POSITION_MARGIN = 0.02  # rad (m): the default margin planning keeps inside every joint limit
URDF_BOUND = 100.0  # m: no link offset or collision primitive dimension beyond this


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # T_parent_child at q = 0, (4, 4)
    axis: np.ndarray  # unit axis in the child frame, (3,)
    lower: float
    upper: float
    velocity: float
    effort: float

    @property
    def turns(self) -> bool:
        """A revolute or continuous joint (its value an angle); else it slides or is fixed."""
        return JOINT_TYPES[self.type] == 1


@dataclass(frozen=True)
class Geometry:
    """A collision shape of a link (:class:`pregrasp.shapes.Shape`: box, cylinder, sphere or
    mesh), placed at T_link_geom."""

    link: str
    shape: Shape
    T_link_geom: np.ndarray

    @property
    def kind(self) -> str:
        return self.shape.kind

    @property
    def dims(self) -> tuple:
        return self.shape.dims

    @property
    def mesh(self) -> Mesh | None:
        return self.shape.mesh


@dataclass(frozen=True)
class Sphere:
    name: str
    link: str
    center: np.ndarray  # in the link frame, metres
    radius: float


@dataclass(frozen=True)
class HandSpec:
    """An arm group's hand (robot file ``hand``): its fingers' joints, each finger's from the palm
    out, closing from ``open`` toward their upper (or lower) limits (:mod:`pregrasp.robot.hand`)."""

    name: str  # the plan's group of the finger joints
    fingers: tuple[tuple[str, ...], ...]
    open: np.ndarray  # (J,) the joints' values open, in :attr:`joints` order
    limits: MotionLimits | None = None
    closes_toward: str = "upper"  # the joints' limit the fingers close toward ("upper" or "lower")

    @property
    def sign(self) -> int:
        """+1 where the fingers close toward their upper limits, -1 toward their lower."""
        return 1 if self.closes_toward == "upper" else -1

    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(j for f in self.fingers for j in f)


@dataclass(frozen=True)
class GroupSpec:
    name: str
    joints: tuple[str, ...]
    tool_frame: str
    home: np.ndarray
    fingers: tuple[str, ...] = ()  # links that close on a grasped object (excepted from its checks)
    stow: np.ndarray | None = None  # where the arm waits while another arm plans (None: home)
    # the drives (see wam_drives.yaml): tau_motor = motor_from_joint @ tau_joint, |tau_motor| <= motor_limit
    motor_from_joint: np.ndarray | None = None
    motor_limit: np.ndarray | None = None
    limits: MotionLimits | None = None  # accelerations (and jerks) beyond the URDF's (robot.limits)
    hand: HandSpec | None = None  # the fingers that close on a grasped object, if they move


@dataclass(frozen=True)
class RobotModel:
    """A whole robot: its joint tree, collision geometry, spheres and named arm groups."""

    name: str
    urdf_path: Path
    root: str
    links: tuple[str, ...]
    joints: dict[str, Joint]  # by name
    parent_joint: dict[str, str]  # link -> name of the joint whose child it is
    geometry: tuple[Geometry, ...]
    spheres: tuple[Sphere, ...]
    groups: dict[str, GroupSpec]
    self_collision_exclude: frozenset
    inertials: dict = field(default_factory=dict)  # link -> (mass kg, centre of mass in the link frame)
    # joints in no group, held where the robot file says (a hand held open); the rest of them at 0
    joint_positions: dict = field(default_factory=dict)
    # where the URDF's package:// URIs resolved, as pinocchio's package_dirs (loading.package_dirs)
    package_dirs: tuple = ()
    # rad (m): planning keeps every joint this far inside its URDF limits (min(this, range / 10))
    position_margin: float = POSITION_MARGIN
    _chains: dict = field(default_factory=dict, compare=False, repr=False)
    # what is derived from the model and an input once (the pushing contact per hand and object)
    memo: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def movable_joints(self) -> list[str]:
        return [j.name for j in self.joints.values() if j.type != "fixed"]

    def excluded(self, a: str, b: str) -> bool:
        """Whether links a and b are never checked against each other: listed in the robot file,
        or joined by one joint (neighbours overlap at their joint by construction)."""
        if a == b or frozenset((a, b)) in self.self_collision_exclude:
            return True
        ja, jb = self.parent_joint.get(a), self.parent_joint.get(b)
        return (ja is not None and self.joints[ja].parent == b) or (
            jb is not None and self.joints[jb].parent == a
        )

    def link_poses(self, q: dict[str, float] | None = None, T_world_root=None) -> dict[str, np.ndarray]:
        """T_world_link of every link for joint values ``q`` (name -> value; missing joints at
        home), the root placed at ``T_world_root``."""
        values = self.home_positions()
        values.update(q or {})
        T_root = np.eye(4) if T_world_root is None else np.asarray(T_world_root, float)
        out = {self.root: T_root}
        for lk in topological_links(self.root, self.joints)[1:]:
            j = self.joints[self.parent_joint[lk]]
            out[lk] = out[j.parent] @ j.origin @ joint_motion(j, values.get(j.name, 0.0))
        return out

    def moved_links(self, joints) -> set[str]:
        """Links whose pose depends on any of ``joints``."""
        joints = set(joints)
        moved: set[str] = set()
        for lk in topological_links(self.root, self.joints)[1:]:
            j = self.joints[self.parent_joint[lk]]
            if j.name in joints or j.parent in moved:
                moved.add(lk)
        return moved

    def home_positions(self) -> dict[str, float]:
        """Joint name -> home value (groups' homes; for joints in no group the robot file's
        ``joint_positions``, else 0)."""
        q = {n: 0.0 for n in self.movable_joints}
        q.update(self.joint_positions)
        for g in self.groups.values():
            q.update(zip(g.joints, g.home, strict=True))
            if g.hand is not None:
                q.update(zip(g.hand.joints, g.hand.open, strict=True))
        return q

    def other_arms(self, planning: str, how: str = "stow") -> dict[str, float]:
        """Joint values of every group but ``planning``: at their ``stow`` configuration (out of
        the shared workspace; home where a group has none) or at ``home``."""
        q = {}
        for g in self.groups.values():
            if g.name != planning:
                values = g.stow if how == "stow" and g.stow is not None else g.home
                q.update(zip(g.joints, values, strict=True))
        return q

    def chain(self, group: str) -> ArmChain:
        """The kinematic chain of one arm group (built once, then cached)."""
        if group not in self.groups:
            raise PregraspInputError(
                self.name, "arm", f"unknown arm group {group!r}", "one of " + ", ".join(self.groups)
            )
        if group not in self._chains:
            self._chains[group] = _build_chain(self, self.groups[group])
        return self._chains[group]

    def hand_owner(self, name: str) -> str | None:
        """The arm group whose hand is named ``name`` (a plan's hand group), or None."""
        return next(
            (g.name for g in self.groups.values() if g.hand is not None and g.hand.name == name), None
        )

    def group_chain(self, name: str) -> ArmChain:
        """The chain of an arm group, or of a hand by its name (:meth:`hand_chain`)."""
        owner = self.hand_owner(name)
        return self.chain(name) if owner is None else self.hand_chain(owner)

    def hand_chain(self, group: str, arm_q=None) -> ArmChain | None:
        """The finger joints of an arm group's hand as a chain, or None without a hand: the arm
        frozen at ``arm_q`` (default home) in it, its tool frame the palm (the link the first
        finger is mounted on). Its limits time the hand's closing and opening; with the arm where
        the hand closes, its links place the fingers for the check of that motion."""
        hand = self.groups[group].hand
        if hand is None:
            return None
        palm = self.joints[hand.joints[0]].parent
        spec = GroupSpec(hand.name, hand.joints, palm, hand.open, limits=hand.limits)
        if arm_q is not None:
            values = {**self.home_positions(), **dict(zip(self.groups[group].joints, arm_q, strict=True))}
            return _build_chain(self, spec, values)
        key = f"{group}/hand"
        if key not in self._chains:
            self._chains[key] = _build_chain(self, spec)
        return self._chains[key]


@dataclass(frozen=True)
class ArmChain:
    """Arrays describing one arm group's chain, for the kernels of :mod:`kinematics`.

    Frames are the links whose pose depends on the group's joints plus their ancestors up to the
    robot root, in topological order. Movable joints outside the group are frozen at home.
    ``T_world_root`` places the robot in the world (identity until :meth:`placed` is called).
    """

    robot: str
    group: str
    joint_names: tuple[str, ...]
    frame_names: tuple[str, ...]
    frame_parent: np.ndarray  # (F,) int64, -1 for the root
    frame_origin: np.ndarray  # (F, 4, 4)
    frame_joint: np.ndarray  # (F,) int64, group joint index or -1
    frame_axis: np.ndarray  # (F, 3)
    frame_type: np.ndarray  # (F,) int64
    joint_frame: np.ndarray  # (D,) frame index of each joint's child link
    joint_axis: np.ndarray  # (D, 3)
    joint_type: np.ndarray  # (D,)
    frame_moved_by: np.ndarray  # (F, D) bool: joint d moves frame f
    sphere_names: tuple[str, ...]
    sphere_links: tuple[str, ...]
    sphere_frame: np.ndarray  # (S,) int64
    sphere_local: np.ndarray  # (S, 3)
    sphere_radius: np.ndarray  # (S,)
    sphere_moved_by: np.ndarray  # (S, D) bool
    self_pairs: np.ndarray  # (P, 2) sphere index pairs checked for self-collision
    tool_frame: int
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    home: np.ndarray
    motor_from_joint: np.ndarray  # (D, D): tau_motor = motor_from_joint @ tau_joint (identity if no drives)
    motor_limit: np.ndarray  # (D,) continuous motor torques (the joints' effort if no drives)
    fingers: tuple[str, ...] = ()  # links that close on a grasped object
    T_world_root: np.ndarray = field(default_factory=lambda: np.eye(4))
    acceleration: np.ndarray | None = None  # (D,) the group's limits (robot.limits.MotionLimits)
    jerk: np.ndarray | None = None  # (D,) where published
    limits_source: str = ""
    # derived data computed once per chain (e.g. the self-collision pair grouping); each entry
    # stores what it was derived from, so a copy that shares the dict re-derives when that differs
    memo: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def frame_index(self, name: str) -> int:
        try:
            return self.frame_names.index(name)
        except ValueError:
            raise PregraspInputError(
                self.robot,
                "frame",
                f"{name!r} is not a link of group {self.group!r}",
                "one of " + ", ".join(self.frame_names),
            ) from None

    def with_attached_spheres(
        self,
        frame: int,
        centers: np.ndarray,
        radii: np.ndarray,
        names: list[str],
        exclude_links: tuple[str, ...] = (),
    ) -> ArmChain:
        """The chain with extra spheres rigidly attached to ``frame`` (centres in that frame),
        e.g. a held object. They are checked for self-collision against every chain sphere
        except those on ``exclude_links`` (the hand holding it)."""
        centers = np.asarray(centers, float).reshape(-1, 3)
        radii = np.asarray(radii, float).reshape(-1)
        link = self.frame_names[frame]
        S0 = len(self.sphere_names)
        # the chain's spheres the attached ones are checked against: off the excluded links, and
        # moved by other joints than the frame (those move with them); pairs k-major, as listed
        partners = np.flatnonzero(
            ~np.isin(np.array(self.sphere_links, dtype=object), list(exclude_links))
            & (np.asarray(self.sphere_moved_by) != self.frame_moved_by[frame]).any(axis=1)
        )
        new = np.stack(
            [np.tile(partners, len(radii)), np.repeat(S0 + np.arange(len(radii)), len(partners))], axis=1
        )
        return dataclasses.replace(
            self,
            sphere_names=self.sphere_names + tuple(names),
            sphere_links=self.sphere_links + (link,) * len(radii),
            sphere_frame=np.concatenate([self.sphere_frame, np.full(len(radii), frame, np.int64)]),
            sphere_local=np.ascontiguousarray(np.concatenate([self.sphere_local, centers])),
            sphere_radius=np.concatenate([self.sphere_radius, radii]),
            sphere_moved_by=np.ascontiguousarray(
                np.concatenate(
                    [self.sphere_moved_by, np.repeat(self.frame_moved_by[frame][None], len(radii), 0)]
                )
            ),
            self_pairs=np.concatenate([self.self_pairs, np.array(new, np.int64).reshape(-1, 2)]),
        )

    def placed(self, T_world_root: np.ndarray) -> ArmChain:
        """The same chain with the robot's root placed at T_world_root."""
        return dataclasses.replace(self, T_world_root=np.ascontiguousarray(T_world_root, float))

    # -- kinematics ---------------------------------------------------------------------------
    def _q(self, q) -> np.ndarray:
        q = np.ascontiguousarray(q, dtype=np.float64)
        return q[None] if q.ndim == 1 else q

    @property
    def fk_arrays(self) -> tuple:
        """The arrays every forward-kinematics kernel takes after q, in their order: (T_world_root,
        frame_parent, frame_origin, frame_joint, frame_axis, frame_type)."""
        return (
            self.T_world_root,
            self.frame_parent,
            self.frame_origin,
            self.frame_joint,
            self.frame_axis,
            self.frame_type,
        )

    def link_poses(self, q) -> np.ndarray:
        """World poses of every chain frame, (N, F, 4, 4) for q of shape (N, D)."""
        q = self._q(q)
        out = np.empty((q.shape[0], len(self.frame_names), 4, 4))
        K.fk_kernel(q, *self.fk_arrays, out)
        return out

    def tool_pose(self, q) -> np.ndarray:
        """T_world_tool, (N, 4, 4)."""
        return self.link_poses(q)[:, self.tool_frame]

    def spheres(self, q, frames: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Sphere centres (N, S, 3) and positional Jacobians (N, S, 3, D), world frame."""
        q = self._q(q)
        if frames is None:
            frames = self.link_poses(q)
        N, S, D = q.shape[0], len(self.sphere_names), self.dof
        centers = np.empty((N, S, 3))
        jac = np.empty((N, S, 3, D))
        K.spheres_kernel(
            frames,
            self.sphere_frame,
            self.sphere_local,
            self.sphere_moved_by,
            self.joint_frame,
            self.joint_axis,
            self.joint_type,
            centers,
            jac,
        )
        return centers, jac

    def sphere_centers(self, q, frames: np.ndarray | None = None) -> np.ndarray:
        """Sphere centres (N, S, 3), world frame, without Jacobians."""
        q = self._q(q)
        if frames is None:
            frames = self.link_poses(q)
        out = np.empty((q.shape[0], len(self.sphere_names), 3))
        K.sphere_centers_kernel(frames, self.sphere_frame, self.sphere_local, out)
        return out

    def frame_jacobian(self, q, frame: int | None = None, frames: np.ndarray | None = None) -> np.ndarray:
        """Geometric Jacobian (N, 6, D) of a frame's origin, rows (v; omega) in world axes."""
        q = self._q(q)
        f = self.tool_frame if frame is None else frame
        if frames is None:
            frames = self.link_poses(q)
        out = np.empty((q.shape[0], 6, self.dof))
        K.frame_jacobian_kernel(
            frames,
            f,
            np.ascontiguousarray(self.frame_moved_by[f]),
            self.joint_frame,
            self.joint_axis,
            self.joint_type,
            out,
        )
        return out

    def tool_jacobian(self, q) -> np.ndarray:
        """The tool frame's 6 x D geometric Jacobian, (N, 6, D)."""
        return self.frame_jacobian(q)

    def torque_load(self, tau: np.ndarray) -> np.ndarray:
        """|tau_motor| / motor limit for joint torques ``tau`` (..., D): a lift holds when every
        entry is at most 1. Coupled joints (cable differentials) share their motors' limits."""
        return np.abs(np.asarray(tau) @ self.motor_from_joint.T) / self.motor_limit

    def within_limits(self, q, tol: float = 1e-9) -> np.ndarray:
        q = self._q(q)
        return np.all((q >= self.lower - tol) & (q <= self.upper + tol), axis=-1)


def topological_links(root: str, joints: dict[str, Joint]) -> list[str]:
    """Links from ``root`` outward, each after its parent; each link once (a cycle cannot loop)."""
    kids: dict[str, list[str]] = {}
    for j in joints.values():
        kids.setdefault(j.parent, []).append(j.child)
    order, stack, seen = [], [root], {root}
    while stack:
        lk = stack.pop(0)
        order.append(lk)
        for c in kids.get(lk, []):
            if c not in seen:
                seen.add(c)
                stack.append(c)
    return order


def _build_chain(model: RobotModel, g: GroupSpec, values: dict | None = None) -> ArmChain:
    """``values``: where the joints outside the group are frozen (default home)."""
    joints = model.joints
    order = topological_links(model.root, joints)
    home = model.home_positions() if values is None else values
    # Links moved by the group: descendants of any group joint's child.
    moved: set[str] = set()
    for lk in order:
        if lk == model.root:
            continue
        j = joints[model.parent_joint[lk]]
        if j.name in g.joints or j.parent in moved:
            moved.add(lk)
    needed = set(moved)
    for lk in list(moved):  # ancestors up to the root
        while lk != model.root:
            lk = joints[model.parent_joint[lk]].parent
            needed.add(lk)
    frames = [lk for lk in order if lk in needed]
    index = {lk: i for i, lk in enumerate(frames)}
    F, D = len(frames), len(g.joints)
    parent = np.full(F, -1, np.int64)
    origin = np.tile(np.eye(4), (F, 1, 1))
    fjoint = np.full(F, -1, np.int64)
    faxis = np.zeros((F, 3))
    ftype = np.zeros(F, np.int64)
    jframe = np.zeros(D, np.int64)
    for f, lk in enumerate(frames):
        if lk == model.root:
            continue
        j = joints[model.parent_joint[lk]]
        parent[f] = index[j.parent]
        origin[f] = j.origin
        faxis[f] = j.axis
        if j.name in g.joints:
            d = g.joints.index(j.name)
            fjoint[f], ftype[f], jframe[d] = d, JOINT_TYPES[j.type], f
        elif j.type != "fixed":  # frozen at home: fold its motion into the origin
            origin[f] = origin[f] @ joint_motion(j, home[j.name])
    moved_by = np.zeros((F, D), bool)
    for f in range(F):
        a = f
        while a >= 0:
            if fjoint[a] >= 0:
                moved_by[f, fjoint[a]] = True
            a = parent[a]
    # spheres of the links the group moves; the rest of the robot is static for this group and
    # enters planning as exact obstacles (see static_shapes)
    sph = [s for s in model.spheres if s.link in moved]
    sframe = np.array([index[s.link] for s in sph], np.int64)
    pairs = [
        (a, b)
        for a in range(len(sph))
        for b in range(a + 1, len(sph))
        if not model.excluded(sph[a].link, sph[b].link)
        and (moved_by[sframe[a]] != moved_by[sframe[b]]).any()  # relative motion is possible
    ]
    jl = [joints[n] for n in g.joints]
    lo, hi = np.array([j.lower for j in jl]), np.array([j.upper for j in jl])
    margin = np.minimum(model.position_margin, 0.1 * (hi - lo))
    limits = g.limits or MotionLimits.default(D)
    return ArmChain(
        robot=model.name,
        group=g.name,
        joint_names=g.joints,
        frame_names=tuple(frames),
        frame_parent=parent,
        frame_origin=origin,
        frame_joint=fjoint,
        frame_axis=faxis,
        frame_type=ftype,
        joint_frame=jframe,
        joint_axis=np.ascontiguousarray(faxis[jframe]),
        joint_type=np.ascontiguousarray(ftype[jframe]),
        frame_moved_by=moved_by,
        sphere_names=tuple(s.name for s in sph),
        sphere_links=tuple(s.link for s in sph),
        sphere_frame=sframe,
        sphere_local=np.array([s.center for s in sph]).reshape(-1, 3),
        sphere_radius=np.array([s.radius for s in sph]),
        sphere_moved_by=moved_by[sframe],
        self_pairs=np.array(pairs, np.int64).reshape(-1, 2),
        tool_frame=index[g.tool_frame],
        lower=lo + margin,
        upper=hi - margin,
        velocity=np.array([j.velocity for j in jl]),
        effort=np.array([j.effort for j in jl]),
        home=g.home.copy(),
        motor_from_joint=np.eye(D) if g.motor_from_joint is None else g.motor_from_joint,
        motor_limit=np.array([j.effort for j in jl]) if g.motor_limit is None else g.motor_limit,
        fingers=g.fingers,
        acceleration=limits.acceleration,
        jerk=limits.jerk,
        limits_source=limits.source,
    )


def joint_motion(j: Joint, value: float) -> np.ndarray:
    """T_parent_child's motion part: joint j moved by ``value`` (rad or m) about (along) its axis."""
    T = np.eye(4)
    if JOINT_TYPES[j.type] == 1:
        u = j.axis
        c, s = np.cos(value), np.sin(value)
        ux = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
        T[:3, :3] = c * np.eye(3) + s * ux + (1 - c) * np.outer(u, u)
    elif JOINT_TYPES[j.type] == 2:
        T[:3, 3] = j.axis * value
    return T
