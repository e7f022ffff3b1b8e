"""Robot models: a URDF (parsed by yourdfpy) plus a YAML file of groups, homes and collision data.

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
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import PregraspInputError
from ..io import Node, file_digest, load_yaml, note_read, track_reads
from . import kinematics as K
from .spheres import SPHERE_TOLERANCE, cover_in_frame, coverage_gaps

JOINT_TYPES = {"fixed": 0, "revolute": 1, "continuous": 1, "prismatic": 2}
URDF_BOUND = 100.0  # m: no link offset or collision primitive dimension beyond this


def robots_dir() -> Path:
    return Path(str(resources.files("pregrasp") / "data" / "robots"))


def shipped_robots() -> list[str]:
    return sorted(p.stem for p in robots_dir().glob("*.yaml") if (robots_dir() / f"{p.stem}.urdf").exists())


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


@dataclass(frozen=True)
class Geometry:
    """A collision primitive of a link: kind 'box' (dims = full size), 'cylinder' (radius,
    length, along z) or 'sphere' (radius,), placed at T_link_geom."""

    link: str
    kind: str
    dims: tuple
    T_link_geom: np.ndarray


@dataclass(frozen=True)
class Sphere:
    name: str
    link: str
    center: np.ndarray  # in the link frame, metres
    radius: float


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
    _chains: dict = field(default_factory=dict, compare=False, repr=False)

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
        for lk in _topological_links(self.root, self.joints)[1:]:
            j = self.joints[self.parent_joint[lk]]
            out[lk] = out[j.parent] @ j.origin @ _joint_motion(j, values.get(j.name, 0.0))
        return out

    def moved_links(self, joints) -> set[str]:
        """Links whose pose depends on any of ``joints``."""
        joints = set(joints)
        moved: set[str] = set()
        for lk in _topological_links(self.root, self.joints)[1:]:
            j = self.joints[self.parent_joint[lk]]
            if j.name in joints or j.parent in moved:
                moved.add(lk)
        return moved

    def home_positions(self) -> dict[str, float]:
        """Joint name -> home value (groups' homes; 0 for joints in no group)."""
        q = {n: 0.0 for n in self.movable_joints}
        for g in self.groups.values():
            q.update(zip(g.joints, g.home, strict=True))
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
        new = [
            (a, S0 + k)
            for k in range(len(radii))
            for a in range(S0)
            if self.sphere_links[a] not in exclude_links
            and (self.sphere_moved_by[a] != self.frame_moved_by[frame]).any()
        ]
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


# --------------------------------------------------------------------------------------------
# Loading


def load_robot(
    name_or_path: str | Path, tool: str | None = None, base: str | None = None, srdf: str | Path | None = None
) -> RobotModel:
    """Load a shipped robot by name (``wam7``, ``herb``, ``arms``), a robot YAML file, or any URDF
    by path: then the movable joints from ``base`` (default: the root) to ``tool`` form one group
    ``arm``; ``tool`` may be left out only when the movable joints form one serial chain (a tree
    names its chain's end); spheres are generated from the collision primitives; self-collision
    exclusions come from ``srdf`` (MoveIt's disable_collisions) or are computed.

    Robots are cached by the content of every file their loading read (robot YAML, URDF, sphere
    and drive files): an unchanged robot is not parsed again, a file changed in any way is."""
    p = Path(name_or_path)
    if (tool is not None or base is not None or srdf is not None) and p.suffix != ".urdf":
        raise PregraspInputError(
            p, "tool", "is given for a robot file", "tool and base only with a .urdf path"
        )
    if p.suffix in (".yaml", ".yml") and p.exists():
        return _cached(p, _load_robot_yaml)
    if p.suffix == ".urdf":
        if not p.exists():
            raise PregraspInputError(p, "<file>", "does not exist", "a path to a URDF file")
        opts = (tool, base, None if srdf is None else str(Path(srdf).resolve()))
        extra = () if srdf is None else (Path(srdf),)
        return _cached(p, lambda q: _load_plain_urdf(q, tool, base, srdf), opts, extra)
    shipped = robots_dir() / f"{name_or_path}.yaml"
    if shipped.exists():
        return _cached(shipped, _load_robot_yaml)
    raise PregraspInputError(
        name_or_path,
        "robot",
        f"unknown robot {str(name_or_path)!r}",
        "one of " + ", ".join(shipped_robots()) + ", or a path to a .urdf or robot .yaml file",
    )


_ROBOTS: dict = {}  # (resolved path, options) -> (((file, sha256), ...), RobotModel)


def _cached(path: Path, load, options=(), extra_files=()) -> RobotModel:
    key = (str(path.resolve()), options)
    hit = _ROBOTS.get(key)
    if hit is not None and all(file_digest(f) == d for f, d in hit[0]):
        return hit[1]
    with track_reads() as files:
        model = load(path)
        files.append(model.urdf_path)
        files.extend(extra_files)
    _ROBOTS[key] = (tuple((f, file_digest(f)) for f in dict.fromkeys(map(str, files))), model)
    return model


def _parse_urdf(path: Path):
    import yourdfpy
    from lxml import etree

    try:  # yourdfpy silently recovers from broken XML: insist on well-formed input first
        etree.parse(str(path), etree.XMLParser(recover=False))
    except (OSError, etree.XMLSyntaxError) as e:
        raise PregraspInputError(
            path, "<file>", f"is not a readable URDF ({e})", "a well-formed URDF robot description"
        ) from None
    try:
        urdf = yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
        )
    except Exception as e:  # yourdfpy raises lxml / value errors of many kinds
        raise PregraspInputError(
            path,
            "<file>",
            f"is not a readable URDF ({type(e).__name__}: {e})",
            "a well-formed URDF robot description",
        ) from None
    robot = urdf.robot
    if not robot.links:
        raise PregraspInputError(path, "robot", "has no links", "a URDF with at least one link")
    joints: dict[str, Joint] = {}
    for j in robot.joints:
        if j.type not in JOINT_TYPES:
            raise PregraspInputError(
                path,
                f"joint {j.name}.type",
                f"is {j.type!r}",
                "fixed, revolute, continuous or prismatic",
            )
        origin = np.eye(4) if j.origin is None else np.asarray(j.origin, float)
        axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, float)
        if j.type != "fixed" and np.linalg.norm(axis) < 1e-12:
            raise PregraspInputError(path, f"joint {j.name}.axis", "is zero", "a non-zero axis")
        axis = axis / max(np.linalg.norm(axis), 1e-12)
        lim = j.limit
        if j.type == "continuous" or lim is None or lim.lower is None or lim.upper is None:
            lo, hi = (-np.pi, np.pi) if j.type != "prismatic" else (-1.0, 1.0)
        else:
            lo, hi = float(lim.lower), float(lim.upper)
        vel = float(lim.velocity) if lim is not None and lim.velocity else 1.0
        eff = float(lim.effort) if lim is not None and lim.effort else np.inf
        if not (np.all(np.isfinite(origin)) and np.all(np.abs(origin[:3, 3]) <= URDF_BOUND)):
            raise PregraspInputError(
                path,
                f"joint {j.name}.origin",
                "is not a finite pose",
                f"xyz within {URDF_BOUND:g} m, finite rpy",
            )
        if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi and abs(lo) <= 1e3 and abs(hi) <= 1e3):
            raise PregraspInputError(
                path, f"joint {j.name}.limit", f"is [{lo:g}, {hi:g}]", "finite limits, lower <= upper"
            )
        joints[j.name] = Joint(j.name, j.type, j.parent, j.child, origin, axis, lo, hi, vel, eff)
    link_names = {lk.name for lk in robot.links}
    parent_of: dict[str, str] = {}
    for j in joints.values():
        for end in ("parent", "child"):
            if getattr(j, end) not in link_names:
                raise PregraspInputError(
                    path,
                    f"joint {j.name}.{end}",
                    f"names the link {getattr(j, end)!r}, which the URDF does not define",
                    "the name of one of its links",
                )
        if j.child in parent_of:
            raise PregraspInputError(
                path,
                f"joint {j.name}.child",
                f"makes {j.child!r} the child of a second joint ({parent_of[j.child]} is the first)",
                "a tree: every link the child of at most one joint",
            )
        parent_of[j.child] = j.name
    roots = [lk.name for lk in robot.links if lk.name not in parent_of]
    if len(roots) != 1:
        raise PregraspInputError(
            path,
            "robot",
            f"has {len(roots)} root links {roots[:5]}" + (" (its joints form a cycle)" if not roots else ""),
            "a single tree with exactly one root link",
        )
    reached = set(_topological_links(roots[0], joints))
    if reached != link_names:
        lost = sorted(link_names - reached)
        raise PregraspInputError(
            path,
            f"link {lost[0]}",
            "is not connected to the root (its joints form a cycle)",
            "a single tree with exactly one root link",
        )
    geometry = []
    for lk in robot.links:
        for c in lk.collisions:
            g = c.geometry
            T = np.eye(4) if c.origin is None else np.asarray(c.origin, float)
            if g.box is not None:
                geometry.append(Geometry(lk.name, "box", tuple(map(float, g.box.size)), T))
            elif g.cylinder is not None:
                geometry.append(
                    Geometry(lk.name, "cylinder", (float(g.cylinder.radius), float(g.cylinder.length)), T)
                )
            elif g.sphere is not None:
                geometry.append(Geometry(lk.name, "sphere", (float(g.sphere.radius),), T))
            else:  # a mesh (or anything else): no sphere cover for it yet; refuse, never ignore
                kind = "mesh" if getattr(g, "mesh", None) is not None else "unknown geometry"
                raise PregraspInputError(
                    path,
                    f"link {lk.name!r} collision",
                    f"is a {kind}: the collision model covers boxes, cylinders and spheres only",
                    "collision geometry made of box, cylinder and sphere primitives",
                )
    for g in geometry:
        if not (
            all(np.isfinite(d) and 0 < d <= URDF_BOUND for d in g.dims) and np.all(np.isfinite(g.T_link_geom))
        ):
            raise PregraspInputError(
                path,
                f"link {g.link!r} collision {g.kind}",
                f"has dimensions {list(g.dims)}",
                f"finite sizes in (0, {URDF_BOUND:g}] m at a finite origin",
            )
    parent_joint = {j.child: j.name for j in joints.values()}
    inertials = {}
    for lk in robot.links:
        if lk.inertial is not None and lk.inertial.mass:
            T = np.eye(4) if lk.inertial.origin is None else np.asarray(lk.inertial.origin, float)
            inertials[lk.name] = (float(lk.inertial.mass), T[:3, 3].copy())
    return (
        robot.name,
        roots[0],
        tuple(lk.name for lk in robot.links),
        joints,
        parent_joint,
        tuple(geometry),
        inertials,
    )


def _load_plain_urdf(
    path: Path, tool: str | None = None, base: str | None = None, srdf: str | Path | None = None
) -> RobotModel:
    """A URDF alone: one group ``arm`` of the movable joints from ``base`` (default: the root) to
    ``tool`` (default: the end of the chain, when the movable joints form a single chain; a tree
    must name it). Movable joints off that chain stay at 0; their links are static obstacles.
    Self-collision exclusions: the SRDF's ``disable_collisions`` pairs when ``srdf`` is given, else
    computed (:func:`computed_exclusions`)."""
    name, root, links, joints, parent_joint, geometry, inertials = _parse_urdf(path)
    movable = [j for j in joints.values() if j.type != "fixed"]
    if not movable:
        raise PregraspInputError(path, "robot", "has no movable joint", "a serial chain with joints")

    def ancestry(lk: str) -> list[str]:  # joints from the root down to lk
        out = []
        while lk in parent_joint:
            out.append(parent_joint[lk])
            lk = joints[parent_joint[lk]].parent
        return out[::-1]

    kids = {j.parent for j in joints.values()}
    leaves = [lk for lk in links if lk not in kids]
    if tool is None:
        # the leaf whose ancestry holds every movable joint: the chain's end
        ends = [lk for lk in leaves if {j.name for j in movable} <= set(ancestry(lk))]
        if not ends:
            tips = sorted(lk for lk in leaves if any(joints[j].type != "fixed" for j in ancestry(lk)))
            raise PregraspInputError(
                path,
                "tool",
                f"is not given and the URDF is a tree ({len(tips)} branches with movable joints)",
                "tool=<link> naming the chain's end, one of " + ", ".join(tips[:8]),
            )
        depth = {lk: len(ancestry(lk)) for lk in ends}
        tool = max(ends, key=lambda lk: depth[lk])
    elif tool not in links:
        raise PregraspInputError(path, "tool", f"names {tool!r}, which is not a link", "one of its links")
    chain_joints = ancestry(tool)
    if base is not None:
        if base not in links:
            raise PregraspInputError(path, "base", f"names {base!r}, which is not a link", "one of its links")
        above = ancestry(base)
        if chain_joints[: len(above)] != above or base == tool:
            raise PregraspInputError(
                path, "base", f"{base!r} is not above the tool {tool!r}", "an ancestor link of the tool"
            )
        chain_joints = chain_joints[len(above) :]
    group_joints = [joints[j] for j in chain_joints if joints[j].type != "fixed"]
    if not group_joints:
        raise PregraspInputError(path, "tool", f"{tool!r} is moved by no joint", "a link a joint moves")
    home = np.clip(
        np.zeros(len(group_joints)), [j.lower for j in group_joints], [j.upper for j in group_joints]
    )
    group = GroupSpec("arm", tuple(j.name for j in group_joints), tool, home)
    model = RobotModel(
        name, path, root, links, joints, parent_joint, geometry, (), {"arm": group}, frozenset(), inertials
    )
    exclude = srdf_exclusions(Path(srdf), set(links)) if srdf is not None else computed_exclusions(model)
    model = dataclasses.replace(model, self_collision_exclude=frozenset(exclude))
    return dataclasses.replace(model, spheres=_generated_spheres(model, SPHERE_TOLERANCE, path))


def srdf_exclusions(path: Path, links: set) -> set[frozenset]:
    """The ``<disable_collisions link1= link2=/>`` pairs of an SRDF (MoveIt's format)."""
    from lxml import etree

    note_read(path)
    try:
        root = etree.parse(str(path), etree.XMLParser(recover=False, resolve_entities=False)).getroot()
    except (OSError, etree.XMLSyntaxError) as e:
        raise PregraspInputError(
            path, "<file>", f"is not a readable SRDF ({e})", "a well-formed SRDF"
        ) from None
    out = set()
    for i, el in enumerate(root.iter("disable_collisions")):
        a, b = el.get("link1"), el.get("link2")
        for lk in (a, b):
            if lk not in links:
                raise PregraspInputError(
                    path, f"disable_collisions[{i}]", f"names {lk!r}, not a link of the URDF", "link names"
                )
        out.add(frozenset((a, b)))
    return out


def computed_exclusions(model: RobotModel, samples: int = 64, seed: int = 0) -> set[frozenset]:
    """Link pairs whose collision geometry touches at every one of ``samples`` configurations
    (uniform in the joint limits, seeded) and at home: pairs that can never be apart, whose
    contact says nothing (MoveIt's setup assistant rule "always in collision"). Joint neighbours
    are excluded anyway (:meth:`RobotModel.excluded`)."""
    from ..exact import coal_shape, distance

    by_link: dict[str, list] = {}
    for g in model.geometry:
        by_link.setdefault(g.link, []).append((coal_shape(g.kind, g.dims), g.T_link_geom))
    names = sorted(by_link)
    pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :] if not model.excluded(a, b)]
    movable = model.movable_joints
    lo = np.array([model.joints[j].lower for j in movable])
    hi = np.array([model.joints[j].upper for j in movable])
    rng = np.random.default_rng(seed)
    configs = [model.home_positions()] + [
        dict(zip(movable, q, strict=True)) for q in rng.uniform(lo, hi, (samples, len(movable)))
    ]
    always = set(pairs)
    for q in configs:
        if not always:
            break
        T = model.link_poses(q)
        for a, b in list(always):
            touching = any(
                distance(ga, T[a] @ Ta, gb, T[b] @ Tb) <= 0.0
                for ga, Ta in by_link[a]
                for gb, Tb in by_link[b]
            )
            if not touching:
                always.discard((a, b))
    return {frozenset(p) for p in always}


def _topological_links(root: str, joints: dict[str, Joint]) -> list[str]:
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


def _load_robot_yaml(path: Path) -> RobotModel:
    doc = load_yaml(path)
    doc.unknown_keys({"name", "urdf", "srdf", "spheres", "sphere_models", "groups", "self_collision_exclude"})
    urdf_path = (path.parent / doc.string("urdf")).resolve()
    if not urdf_path.exists():
        raise doc.error(
            "urdf",
            f"names {urdf_path}, which does not exist",
            "a URDF path relative to the robot file",
        )
    name, root, links, joints, parent_joint, geometry, inertials = _parse_urdf(urdf_path)
    link_set = set(links)
    overrides: list[tuple[Path, Sphere]] = []
    exclude: set[frozenset] = set()
    for sm in doc.nodes("sphere_models", []):
        sm.unknown_keys({"file", "prefix"})
        prefix = sm.string("prefix", "")
        sfile = path.parent / sm.string("file")
        sdoc = load_yaml(sfile)
        sdoc.unknown_keys({"spheres", "self_collision_exclude"})
        for s in sdoc.nodes("spheres", []):
            s.unknown_keys({"name", "link", "center", "radius"})
            link = prefix + s.string("link")
            if link not in link_set:
                raise s.error(
                    "link", f"{link!r} is not a link of {urdf_path.name}", "a link name of the URDF"
                )
            sph = Sphere(
                prefix + s.string("name", s.string("link")),
                link,
                np.array(s.vector("center", 3)),
                s.number("radius", positive=True),
            )
            overrides.append((sfile, sph))
        exclude |= _pairs(sdoc, "self_collision_exclude", prefix, link_set, urdf_path)
    exclude |= _pairs(doc, "self_collision_exclude", "", link_set, urdf_path)
    if doc.has("srdf"):  # MoveIt's disable_collisions pairs
        srdf_path = path.parent / doc.string("srdf")
        if not srdf_path.exists():
            raise doc.error(
                "srdf", f"names {srdf_path}, which does not exist", "an SRDF path relative to the robot file"
            )
        exclude |= srdf_exclusions(srdf_path, link_set)
    sn = doc.mapping("spheres", optional=True)
    sn.unknown_keys({"tolerance"})
    tolerance = sn.number("tolerance", SPHERE_TOLERANCE, positive=True)
    groups = {}
    gnodes = doc.mapping("groups")
    for gname in gnodes.data:
        gn = gnodes.mapping(gname)
        gn.unknown_keys({"joints", "tool_frame", "fingers", "drives", "home", "stow"})
        jn = gn.raw("joints")
        if not isinstance(jn, list) or not jn:
            raise gn.error("joints", f"is {jn!r}", "a non-empty list of joint names")
        for j in jn:
            if j not in joints or joints[j].type == "fixed":
                raise gn.error(
                    "joints",
                    f"{j!r} is not a movable joint of {urdf_path.name}",
                    "movable joint names",
                )
        tool = gn.string("tool_frame")
        if tool not in link_set:
            raise gn.error("tool_frame", f"{tool!r} is not a link of {urdf_path.name}", "a link name")
        home = np.array(gn.vector("home", len(jn)))
        stow = np.array(gn.vector("stow", len(jn))) if gn.has("stow") else None
        for key, values in (("home", home), ("stow", stow)):
            for i, j in enumerate(jn if values is not None else []):
                if not joints[j].lower - 1e-9 <= values[i] <= joints[j].upper + 1e-9:
                    raise gn.error(
                        f"{key}[{i}]",
                        f"is {values[i]:g}, outside {j}'s limits [{joints[j].lower:g}, {joints[j].upper:g}]",
                        "a value within the joint limits",
                    )
        fingers = tuple(gn.raw("fingers", []))
        for f in fingers:
            if f not in link_set:
                raise gn.error("fingers", f"{f!r} is not a link of {urdf_path.name}", "link names")
        groups[gname] = GroupSpec(gname, tuple(jn), tool, home, fingers, stow, *_drives(gn, path, len(jn)))
    model = RobotModel(
        doc.string("name", name),
        urdf_path,
        root,
        links,
        joints,
        parent_joint,
        geometry,
        (),
        groups,
        frozenset(exclude),
        inertials,
    )
    spheres = _generated_spheres(model, tolerance, path)
    if overrides:
        spheres = _apply_overrides(model, spheres, overrides)
    return dataclasses.replace(model, spheres=tuple(spheres))


def _generated_spheres(model: RobotModel, tolerance: float, source: Path) -> tuple[Sphere, ...]:
    """Spheres covering the collision primitives of every link some group moves (module doc)."""
    moved: set[str] = set()
    for g in model.groups.values():
        moved |= model.moved_links(g.joints)
    out: list[Sphere] = []
    count: dict[str, int] = {}
    for g in model.geometry:
        if g.link not in moved:
            continue
        try:
            cover = cover_in_frame(g.kind, g.dims, g.T_link_geom, tolerance)
        except ValueError as e:
            raise PregraspInputError(
                source,
                f"spheres.tolerance (link {g.link})",
                f"is {tolerance:g} m: {e}",
                "a larger tolerance or smaller collision primitives",
            ) from None
        for c, r in zip(cover.centers, cover.radii, strict=True):
            k = count.get(g.link, 0)
            count[g.link] = k + 1
            out.append(Sphere(f"{g.link}_{k}", g.link, c, float(r)))
    return tuple(out)


def _apply_overrides(model: RobotModel, generated, overrides) -> list[Sphere]:
    """Hand-written spheres replace the generated ones of their links, if they cover them."""
    links = {s.link for _, s in overrides}
    hand = [s for _, s in overrides]
    gaps = coverage_gaps([g for g in model.geometry if g.link in links], hand)
    if gaps:
        gap = gaps[0]
        source = next(f for f, s in overrides if s.link == gap.link)
        raise PregraspInputError(
            source,
            f"spheres (link {gap.link})",
            f"leave a point of the link's collision geometry {gap.gap * 1000:.1f} mm outside every "
            f"sphere (at {np.round(gap.point, 3).tolist()} in the link frame)",
            "spheres that contain every point of the link's URDF collision primitives "
            "(or no override: generated spheres always do)",
        )
    return [s for s in generated if s.link not in links] + hand


def _drives(group: Node, path: Path, dof: int):
    """A group's ``drives`` file (see wam_drives.yaml): (motor_from_joint, motor_limit), or Nones."""
    if group.raw("drives", None) is None:
        return None, None
    ddoc = load_yaml(path.parent / group.string("drives"))
    ddoc.unknown_keys({"motor_continuous_torque", "joint_to_motor"})
    limit = np.array(ddoc.vector("motor_continuous_torque", dof))
    if (limit <= 0).any():
        raise ddoc.error("motor_continuous_torque", f"has {limit.min():g}", "positive torques (N m)")
    rows = ddoc.raw("joint_to_motor")
    if not (
        isinstance(rows, list)
        and len(rows) == dof
        and all(isinstance(r, list) and len(r) == dof for r in rows)
    ):
        raise ddoc.error("joint_to_motor", "is not a square matrix", f"{dof} rows of {dof} numbers")
    M = np.array(rows, float)
    if abs(np.linalg.det(M)) < 1e-9:
        raise ddoc.error("joint_to_motor", "is singular", "an invertible transmission matrix")
    return np.linalg.inv(M.T), limit


def _pairs(doc: Node, key: str, prefix: str, links: set, urdf: Path) -> set[frozenset]:
    out = set()
    for i, pair in enumerate(doc.raw(key, [])):
        if not (isinstance(pair, list) and len(pair) == 2):
            raise doc.error(f"{key}[{i}]", f"is {pair!r}", "a pair [link_a, link_b]")
        a, b = prefix + pair[0], prefix + pair[1]
        for lk in (a, b):
            if lk not in links:
                raise doc.error(f"{key}[{i}]", f"{lk!r} is not a link of {urdf.name}", "link names")
        out.add(frozenset((a, b)))
    return out


def _build_chain(model: RobotModel, g: GroupSpec) -> ArmChain:
    joints = model.joints
    order = _topological_links(model.root, joints)
    home = model.home_positions()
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
            origin[f] = origin[f] @ _joint_motion(j, home[j.name])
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
        lower=np.array([j.lower for j in jl]),
        upper=np.array([j.upper for j in jl]),
        velocity=np.array([j.velocity for j in jl]),
        effort=np.array([j.effort for j in jl]),
        home=g.home.copy(),
        motor_from_joint=np.eye(D) if g.motor_from_joint is None else g.motor_from_joint,
        motor_limit=np.array([j.effort for j in jl]) if g.motor_limit is None else g.motor_limit,
        fingers=g.fingers,
    )


def _joint_motion(j: Joint, value: float) -> np.ndarray:
    T = np.eye(4)
    if JOINT_TYPES[j.type] == 1:
        u = j.axis
        c, s = np.cos(value), np.sin(value)
        ux = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
        T[:3, :3] = c * np.eye(3) + s * ux + (1 - c) * np.outer(u, u)
    elif JOINT_TYPES[j.type] == 2:
        T[:3, 3] = j.axis * value
    return T
