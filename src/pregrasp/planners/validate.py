"""Exact validation of motions, independent of the optimizer's spheres: the whole robot and the object.

Bodies are the URDF's collision primitives of every robot link (the planning arm's links moved by
its joints; every other link, the other arm at its configuration, the torso and the base, where
they stand) and the object's parts. At every check point of a motion (no point moves more than
``resolution``, 1 cm, between consecutive ones: :mod:`pregrasp.robot.motion`) coal computes the
signed distance of every pair that can touch:

- every robot link against every scene box;
- robot links against each other where they can move relative to each other, minus the robot's
  excluded pairs (its file's list and joint neighbours);
- the object against every scene box and every robot link: held (attached to the tool), it moves
  with the hand and only the grasping fingers are excepted; resting on the table or pushed, it is
  where the motion says.

A pair fails when it penetrates deeper than ``tolerance`` (0.1 mm, numerical), unless an allowed
contact covers it: named bodies that may press into each other by at most a stated depth over a
stated part of the motion (the object on its support at lift-off and placement, the pushing fingers
on the pushed face). A broad phase (bounding spheres, vectorized over all check points) leaves coal
only the pairs that come within ``broad_margin`` of touching.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import coal
import numpy as np

from ..exact import coal_shape, coal_tf
from ..robot.model import ArmChain, RobotModel
from ..robot.motion import checkpoints, frame_motion_bounds, point_motion_bounds
from ..scene.collision import Box

TOLERANCE = 1e-4  # m: penetration below this is numerical noise, not contact
RESOLUTION = 0.01  # m: the most any point moves between check points
OBJECT = "object"  # the body name prefix of the object's parts


def _bound_radius(kind: str, dims) -> float:
    if kind == "box":
        return 0.5 * float(np.linalg.norm(dims))
    if kind == "cylinder":
        return float(np.hypot(dims[0], dims[1] / 2))
    return float(dims[0])


@dataclass(frozen=True)
class AllowedContact:
    """Bodies ``a`` (names, or "object" for every object part) may press into body ``b`` by at
    most ``depth`` between time fractions ``first`` and ``last`` of a motion."""

    a: tuple[str, ...]
    b: str
    depth: float
    first: float = 0.0
    last: float = 1.0

    def covers(self, x: str, y: str, frac: float) -> bool:
        if not (self.first - 1e-12 <= frac <= self.last + 1e-12):
            return False

        def match(name, pattern):
            return name == pattern or (pattern == OBJECT and name.startswith(OBJECT + "."))

        return (any(match(x, a) for a in self.a) and match(y, self.b)) or (
            any(match(y, a) for a in self.a) and match(x, self.b)
        )

    def to_dict(self) -> dict:
        return {
            "a": list(self.a),
            "b": self.b,
            "max_depth_m": self.depth,
            "first": self.first,
            "last": self.last,
        }


@dataclass
class Contact:
    waypoint: float  # fractional waypoint index of the motion
    a: str
    b: str
    distance: float  # m, negative = penetration

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class ValidationReport:
    """A motion's verdict. ``worst`` is the closest pair seen (exact when within the broad-phase
    margin); ``violation`` the first pair that failed, in the motion's order."""

    ok: bool
    reason: str
    worst: Contact | None
    min_distance: float
    within_limits: bool
    violation: Contact | None = None
    checkpoints: int = 0
    pairs_checked: int = 0
    violations: list = field(default_factory=list)  # every failing pair, at its deepest

    def to_dict(self) -> dict:
        return {
            "ok": self.ok,
            "reason": self.reason,
            "worst": None if self.worst is None else self.worst.to_dict(),
            "violation": None if self.violation is None else self.violation.to_dict(),
            "violations": [v.to_dict() for v in self.violations],
            "min_distance": None if not np.isfinite(self.min_distance) else float(self.min_distance),
            "within_limits": self.within_limits,
            "checkpoints": self.checkpoints,
        }


@dataclass
class _Body:
    name: str
    link: str  # robot link ("" for scene boxes and the object)
    geom: coal.CollisionGeometry
    T_local: np.ndarray  # pose in its link / tool / object frame
    radius: float  # bounding sphere radius about T_local's origin


@dataclass
class MotionChecker:
    """Exact checks of one planning arm's motions in a scene (the robot's other joints at
    ``q_other``, default home). Build once per scene and arm; :meth:`check` each motion."""

    robot: RobotModel
    chain: ArmChain  # the planning arm, placed (without held-object spheres)
    boxes: list[Box]  # the scene's static boxes
    object_parts: tuple = ()
    q_other: dict | None = None
    tolerance: float = TOLERANCE
    resolution: float = RESOLUTION
    broad_margin: float = 0.02
    _built: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        robot, chain = self.robot, self.chain
        moved = robot.moved_links(chain.joint_names)
        poses = robot.link_poses(self.q_other, chain.T_world_root)
        self.moving: list[_Body] = []
        self.moving_frame: list[int] = []
        self.static: list[tuple[_Body, np.ndarray]] = []  # (body, T_world_body)
        per_link: dict[str, int] = {}
        for g in robot.geometry:
            k = per_link.get(g.link, 0)
            per_link[g.link] = k + 1
            body = _Body(
                f"{g.link}#{k}" if k else g.link,
                g.link,
                coal_shape(g.kind, g.dims),
                g.T_link_geom,
                _bound_radius(g.kind, g.dims),
            )
            if g.link in moved:
                self.moving.append(body)
                self.moving_frame.append(chain.frame_index(g.link))
            else:
                self.static.append((body, poses[g.link] @ g.T_link_geom))
        for b in self.boxes:
            self.static.append(
                (
                    _Body(b.name, "", coal.Box(*b.size), np.eye(4), 0.5 * float(np.linalg.norm(b.size))),
                    b.T_world_box,
                )
            )
        self.parts = [
            _Body(
                f"{OBJECT}.{p.name}",
                "",
                coal_shape(p.kind, p.dims),
                p.T_object_part,
                _bound_radius(p.kind, p.dims),
            )
            for p in self.object_parts
        ]
        # moving-moving pairs that can move relative to each other and are not excluded
        mb = chain.frame_moved_by
        self.self_pairs = [
            (i, j)
            for i in range(len(self.moving))
            for j in range(i + 1, len(self.moving))
            if not robot.excluded(self.moving[i].link, self.moving[j].link)
            and (mb[self.moving_frame[i]] != mb[self.moving_frame[j]]).any()
        ]
        # moving-static pairs (scene boxes and the rest of the robot), minus excluded links
        self.static_pairs = [
            (i, j)
            for i in range(len(self.moving))
            for j, (sb, _) in enumerate(self.static)
            if not (sb.link and robot.excluded(self.moving[i].link, sb.link))
        ]
        self.bounds = point_motion_bounds(chain)
        self._req = coal.DistanceRequest()
        # the static boxes' half extents (inf for another shape: only its bounding sphere bounds it)
        self.static_half = np.array(
            [
                np.asarray(b.geom.halfSide, float) if isinstance(b.geom, coal.Box) else np.full(3, np.inf)
                for b, _ in self.static
            ]
        ).reshape(-1, 3)
        self.static_T = np.array([T for _, T in self.static]).reshape(-1, 4, 4)
        self.static_radius = np.array([b.radius for b, _ in self.static])
        self.static_tf = [coal_tf(T) for _, T in self.static]  # they never move: built once
        # the moving bodies rigid with the tool (the hand's): a held object keeps its distance to them
        mb = chain.frame_moved_by
        self.rigid_with_tool = np.array(
            [(mb[f] == mb[chain.tool_frame]).all() for f in self.moving_frame], bool
        )

    # ------------------------------------------------------------------------------------------
    def _static_bound(self, c: np.ndarray, r: np.ndarray, T_sta: np.ndarray, J: np.ndarray) -> np.ndarray:
        """Lower bounds (M, P) on the distance between bodies of bounding radius r (P,) centred at c
        (M, P, 3) and static bodies J (P,): the larger of the two spheres' gap and, for a static
        box, the gap between the sphere and the box itself (its centre's distance to the box: a
        table or a shelf board is far from its own bounding sphere's surface). The box's bound is
        computed only where the spheres' gap does not already clear the broad margin."""
        t = T_sta[J, :3, 3]
        r_sta = self.static_radius[J]
        out = np.linalg.norm(c - t, axis=-1) - r - r_sta
        m, k = np.nonzero(out < self.broad_margin)
        if len(m):
            R = T_sta[J[k], :3, :3]
            local = np.einsum("nji,nj->ni", R, c[m, k] - t[k])
            h = self.static_half[J[k]]
            box = np.linalg.norm(local - np.clip(local, -h, h), axis=-1) - r[k]
            out[m, k] = np.maximum(out[m, k], box)
        return out

    def _distance(self, g1, T1, g2, T2) -> float:
        res = coal.DistanceResult()
        return coal.distance(g1, coal_tf(T1), g2, coal_tf(T2), self._req, res)

    def check(
        self,
        xi: np.ndarray,
        *,
        attached: np.ndarray | None = None,
        object_poses: np.ndarray | None = None,
        excepted: tuple[str, ...] = (),
        allowed: tuple[AllowedContact, ...] = (),
    ) -> ValidationReport:
        """Validate a motion of the planning arm, ``xi`` (N, D) waypoints linearly interpolated.

        The object, if any: held with ``attached`` = T_tool_object (its parts then never touch the
        links in ``excepted``, the grasping fingers), or at ``object_poses`` (N, 4, 4) world poses
        per waypoint (interpolated between them; one pose for an object at rest). ``allowed``
        contacts may press in by their depth."""
        xi = np.atleast_2d(np.asarray(xi, float))
        N = len(xi)
        within = bool(self.chain.within_limits(xi).all())
        L, extra = self.bounds, None
        if attached is not None and self.parts:
            reach = max(np.linalg.norm((attached @ p.T_local)[:3, 3]) + p.radius for p in self.parts)
            L = np.maximum(L, frame_motion_bounds(self.chain, self.chain.tool_frame, reach))
        elif object_poses is not None and self.parts and len(object_poses) > 1:
            T = np.asarray(object_poses, float).reshape(-1, 4, 4)
            reach = max(np.linalg.norm(p.T_local[:3, 3]) + p.radius for p in self.parts)
            dR = np.einsum("nji,njk->nik", T[:-1, :3, :3], T[1:, :3, :3])
            ang = np.arccos(np.clip((np.trace(dR, axis1=1, axis2=2) - 1) / 2, -1, 1))
            extra = np.linalg.norm(np.diff(T[:, :3, 3], axis=0), axis=1) + ang * reach
        qs, wps = checkpoints(xi, L, self.resolution, extra)
        frac = wps / max(N - 1, 1)
        frames = self.chain.link_poses(qs)  # (M, F, 4, 4)
        M = len(qs)
        # world poses of the moving links' bodies and of the object's parts, per check point
        T_mov = np.stack(
            [frames[:, f] @ b.T_local for b, f in zip(self.moving, self.moving_frame, strict=True)], 1
        )
        T_obj = None
        if self.parts and (attached is not None or object_poses is not None):
            if attached is not None:
                T_wo = frames[:, self.chain.tool_frame] @ attached
            else:
                T_wo = _interpolate_poses(np.asarray(object_poses, float).reshape(-1, 4, 4), wps)
            T_obj = np.stack([T_wo @ p.T_local for p in self.parts], 1)  # (M, P, 4, 4)
        T_sta = self.static_T

        # candidate pairs (kind, I, J, lower bounds): "ms" moving-static, "mm" moving-moving,
        # "os" object-static, "om" object-moving
        c_mov, r_mov = T_mov[..., :3, 3], np.array([b.radius for b in self.moving])
        cand = []
        if self.static_pairs:
            I, J = np.array(self.static_pairs).T
            lb = self._static_bound(c_mov[:, I], r_mov[I], T_sta, J)
            cand.append(("ms", I, J, lb))
        if self.self_pairs:
            I, J = np.array(self.self_pairs).T
            lb = np.linalg.norm(c_mov[:, I] - c_mov[:, J], axis=-1) - r_mov[I] - r_mov[J]
            cand.append(("mm", I, J, lb))
        if T_obj is not None:
            c_obj, r_obj = T_obj[..., :3, 3], np.array([p.radius for p in self.parts])
            I, J = np.meshgrid(np.arange(len(self.parts)), np.arange(len(self.static)), indexing="ij")
            I, J = I.ravel(), J.ravel()
            lb = self._static_bound(c_obj[:, I], r_obj[I], T_sta, J)
            if attached is None and len(np.asarray(object_poses).reshape(-1, 4, 4)) == 1:
                lb[1:] = np.inf  # an object at rest keeps its distance to the static world: once
            cand.append(("os", I, J, lb))
            om = [
                (i, j)
                for i in range(len(self.parts))
                for j, b in enumerate(self.moving)
                if not (attached is not None and b.link in excepted)
            ]
            if om:
                I, J = np.array(om).T
                lb = np.linalg.norm(c_obj[:, I] - c_mov[:, J], axis=-1) - r_obj[I] - r_mov[J]
                if attached is not None:  # a held object and the links rigid with the tool: once
                    lb[1:, self.rigid_with_tool[J]] = np.inf
                cand.append(("om", I, J, lb))

        # each body's coal transform built once per check point (a pair's narrow phase used to
        # build both of its transforms anew: as much time as coal's distance itself)
        tfs: dict = {}
        static_tf = self.static_tf

        def body(kind, side, idx, m):
            if kind[side] == "s":
                b, _ = self.static[idx]
                return b.name, b.geom, static_tf[idx]
            key = (kind[side], idx, m)
            tf = tfs.get(key)
            if kind[side] == "m":
                b = self.moving[idx]
                if tf is None:
                    tf = tfs[key] = coal_tf(T_mov[m, idx])
                return b.name, b.geom, tf
            b = self.parts[idx]
            if tf is None:
                tf = tfs[key] = coal_tf(T_obj[m, idx])
            return b.name, b.geom, tf

        req = self._req
        worst, first_bad, n_pairs, failing = None, None, 0, {}
        for kind, I, J, lb in cand:
            for m, k in zip(*np.nonzero(lb < self.broad_margin), strict=True):
                na, ga, Ta = body(kind, 0, I[k], m)
                nb, gb, Tb = body(kind, 1, J[k], m)
                d = coal.distance(ga, Ta, gb, Tb, req, coal.DistanceResult())
                n_pairs += 1
                c = Contact(float(wps[m]), na, nb, float(d))
                if worst is None or d < worst.distance:
                    worst = c
                if d < -self.tolerance:
                    limit = max(
                        (a.depth for a in allowed if a.covers(na, nb, frac[m])), default=self.tolerance
                    )
                    if d < -limit - 1e-12:
                        if first_bad is None or wps[m] < first_bad.waypoint:
                            first_bad = c
                        key = (na, nb)
                        if key not in failing or d < failing[key].distance:
                            failing[key] = c
        min_d = worst.distance if worst is not None else self.broad_margin
        if not within:
            return ValidationReport(
                False, "a waypoint exceeds the joint limits", worst, min_d, within, None, M, n_pairs
            )
        if first_bad is not None:
            return ValidationReport(
                False,
                f"{first_bad.a} penetrates {first_bad.b} by {-first_bad.distance * 1000:.1f} mm at waypoint "
                f"{first_bad.waypoint:.1f}",
                worst,
                min_d,
                within,
                first_bad,
                M,
                n_pairs,
                sorted(failing.values(), key=lambda c: c.distance),
            )
        return ValidationReport(True, "", worst, min_d, within, None, M, n_pairs)

    def object_clearance(self, T_world_object: np.ndarray, ignore: tuple[str, ...] = ()) -> Contact | None:
        """The closest (or deepest) pair of the object at rest at ``T_world_object`` and the scene's
        static bodies (boxes and the static robot), ignoring bodies named in ``ignore``."""
        worst = None
        for p in self.parts:
            T = T_world_object @ p.T_local
            for sb, Ts in self.static:
                if sb.name in ignore:
                    continue
                d = self._distance(p.geom, T, sb.geom, Ts)
                if worst is None or d < worst.distance:
                    worst = Contact(0.0, p.name, sb.name, float(d))
        return worst


def _interpolate_poses(T: np.ndarray, wps: np.ndarray) -> np.ndarray:
    """Poses at fractional waypoint indices: translations linearly, rotations about the relative
    axis (exact for the planar motions of a pushed object)."""
    from scipy.spatial.transform import Rotation, Slerp

    if len(T) == 1:
        return np.repeat(T, len(wps), axis=0)
    idx = np.arange(len(T), dtype=float)
    slerp = Slerp(idx, Rotation.from_matrix(T[:, :3, :3]))
    out = np.tile(np.eye(4), (len(wps), 1, 1))
    w = np.clip(wps, 0, len(T) - 1)
    out[:, :3, :3] = slerp(w).as_matrix()
    for a in range(3):
        out[:, a, 3] = np.interp(w, idx, T[:, a, 3])
    return out
