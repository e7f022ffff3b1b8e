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
on the pushed face). A broad phase (:mod:`pregrasp.broad_phase`: a lower bound on every pair's
signed distance in one numba kernel, a pair far from touching skipped for as many check points as
its bound allows) leaves coal only the pairs whose bound is below their allowed depth, and, closest
bound first, those that may be the motion's closest pair (its report's ``worst``, exact within
``broad_margin``). ``check(..., exhaustive=True)`` computes every pair at every check point
instead: the reference the broad phase is tested against (same verdicts, violations and closest
distance).
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field

import coal
import numpy as np

from ..broad_phase import pair_bounds_kernel, shape_arrays
from ..constants import CONTACT_TOLERANCE, MOTION_RESOLUTION
from ..exact import coal_static, coal_tf
from ..robot.model import ArmChain, RobotModel
from ..robot.motion import checkpoints, frame_motion_bounds, point_motion_bounds

OBJECT = "object"  # the body name prefix of the object's parts


@dataclass(frozen=True)
class AllowedContact:
    """Bodies ``a`` (names, or "object" for every object part) may press into body ``b`` by at
    most ``depth`` between time fractions ``first`` and ``last`` of a motion."""

    a: tuple[str, ...]
    b: str
    depth: float
    first: float = 0.0
    last: float = 1.0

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
    resolution: float | None = None  # m: the checker's motion resolution (MotionChecker)
    tolerance: float | None = None  # m: and its contact tolerance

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


@dataclass
class MotionChecker:
    """Exact checks of one planning arm's motions in a scene (the robot's other joints at
    ``q_other``, default home). Build once per scene and arm; :meth:`check` each motion."""

    robot: RobotModel
    chain: ArmChain  # the planning arm, placed (without held-object spheres)
    boxes: list  # the scene's static shapes (boxes and meshes)
    object_parts: tuple = ()
    q_other: dict | None = None
    tolerance: float = CONTACT_TOLERANCE
    resolution: float = MOTION_RESOLUTION
    broad_margin: float = 0.02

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
                g.shape.coal(),
                g.T_link_geom,
            )
            if g.link in moved:
                self.moving.append(body)
                self.moving_frame.append(chain.frame_index(g.link))
            else:
                self.static.append((body, poses[g.link] @ g.T_link_geom))
        for b in self.boxes:
            geom, T = coal_static(b)
            self.static.append((_Body(b.name, "", geom, np.eye(4)), T))
        self.parts = [
            _Body(f"{OBJECT}.{p.name}", "", p.shape.coal(), p.T_object_part) for p in self.object_parts
        ]
        # moving-moving pairs that can move relative to each other and are not excluded
        mb = chain.frame_moved_by
        self_pairs = [
            (i, j)
            for i in range(len(self.moving))
            for j in range(i + 1, len(self.moving))
            if not robot.excluded(self.moving[i].link, self.moving[j].link)
            and (mb[self.moving_frame[i]] != mb[self.moving_frame[j]]).any()
        ]
        # moving-static pairs (scene boxes and the rest of the robot), minus excluded links
        static_pairs = [
            (i, j)
            for i in range(len(self.moving))
            for j, (sb, _) in enumerate(self.static)
            if not (sb.link and robot.excluded(self.moving[i].link, sb.link))
        ]
        self.bounds = point_motion_bounds(chain)
        self._req = coal.DistanceRequest()
        self._res = coal.DistanceResult()  # reused, cleared before each call (coal keeps its minimum)
        self.static_tf = [coal_tf(T) for _, T in self.static]  # they never move: built once
        self.static_T = np.ascontiguousarray(np.array([T for _, T in self.static]).reshape(-1, 4, 4))
        # every body in the broad phase's order: the moving links', the object's parts (dynamic),
        # then the static ones'
        self.n_dyn = len(self.moving) + len(self.parts)
        bodies = self.moving + self.parts + [b for b, _ in self.static]
        self.body_names = [b.name for b in bodies]
        self.body_geom = [b.geom for b in bodies]
        self.body_kind, self.body_half, self.body_radius = shape_arrays(self.body_geom)
        nm, nd = len(self.moving), self.n_dyn
        self.arm_pairs = np.array(
            [(i, nd + j) for i, j in static_pairs] + [(i, j) for i, j in self_pairs], np.int64
        ).reshape(-1, 2)
        self.arm_moving_both = np.array([False] * len(static_pairs) + [True] * len(self_pairs))
        self.part_static = np.array(
            [(nm + i, nd + j) for i in range(len(self.parts)) for j in range(len(self.static))], np.int64
        ).reshape(-1, 2)
        self.part_radius = self.body_radius[nm:nd]
        self.part_centre = np.array([p.T_local[:3, 3] for p in self.parts]).reshape(-1, 3)
        self.part_moving = np.array(
            [(nm + i, j) for i in range(len(self.parts)) for j in range(nm)], np.int64
        ).reshape(-1, 2)
        self.moving_links = np.array([b.link for b in self.moving])
        self._matches: dict = {}
        # the moving bodies rigid with the tool (the hand's): a held object keeps its distance to them
        mb = chain.frame_moved_by
        self.rigid_with_tool = np.array(
            [(mb[f] == mb[chain.tool_frame]).all() for f in self.moving_frame], bool
        )

    def with_links_at(self, T_tool_link: dict) -> MotionChecker:
        """The same checker with some links moved rigidly with the tool to other poses relative to
        it (``T_tool_link``: link -> T_tool_link; a hand's fingers closed on a held object)."""
        out = copy.copy(self)
        out.moving, out.moving_frame = list(self.moving), list(self.moving_frame)
        for i, b in enumerate(self.moving):
            if b.link in T_tool_link:  # a moving body's T_local is its shape's pose in its link
                out.moving[i] = dataclasses.replace(b, T_local=T_tool_link[b.link] @ b.T_local)
                out.moving_frame[i] = self.chain.tool_frame
        out._matches = {}
        return out

    # ------------------------------------------------------------------------------------------
    def _match(self, pattern: str) -> np.ndarray:
        """Which bodies a contact's name pattern names (a link: each of its bodies, ``link`` and
        ``link#k``; or "object": every object part)."""
        m = self._matches.get(pattern)
        if m is None:
            m = self._matches[pattern] = np.array(
                [
                    n == pattern
                    or n.startswith(pattern + "#")
                    or (pattern == OBJECT and n.startswith(OBJECT + "."))
                    for n in self.body_names
                ]
            )
        return m

    def _reach(self, T: np.ndarray) -> float:
        """How far the object's parts reach from the origin of a frame in which the object's frame
        is at T (the tool's, with T the grasp; the object's own, with T the identity)."""
        c = self.part_centre @ T[:3, :3].T + T[:3, 3]
        return float((np.linalg.norm(c, axis=1) + self.part_radius).max())

    def _pairs(self, attached, at_rest: bool, excepted) -> tuple[np.ndarray, np.ndarray]:
        """The pairs (P, 2) of body indices to check and each pair's bound on how much its distance
        changes per check step (0: not at all)."""
        res = self.resolution
        pairs = [self.arm_pairs]
        delta = [np.where(self.arm_moving_both, 2 * res, res)]
        if at_rest is not None:
            pairs.append(self.part_static)
            delta.append(np.full(len(self.part_static), 0.0 if at_rest else res))
            om = self.part_moving
            if attached is not None:  # a held object never touches the grasping fingers
                om = om[~np.isin(self.moving_links[om[:, 1]], list(excepted))]
            d = np.full(len(om), res if at_rest else 2 * res)
            if attached is not None:  # a held object and the links rigid with the tool
                d[self.rigid_with_tool[om[:, 1]]] = 0.0
            pairs.append(om)
            delta.append(d)
        return np.concatenate(pairs), np.concatenate(delta)

    def _distance(self, g1, T1, g2, T2) -> float:
        self._res.clear()
        return coal.distance(g1, coal_tf(T1), g2, coal_tf(T2), self._req, self._res)

    def check(
        self,
        xi: np.ndarray,
        *,
        attached: np.ndarray | None = None,
        object_poses: np.ndarray | None = None,
        excepted: tuple[str, ...] = (),
        allowed: tuple[AllowedContact, ...] = (),
        exhaustive: bool = False,
        thin: bool = False,
    ) -> ValidationReport:
        """Validate a motion of the planning arm, ``xi`` (N, D) waypoints linearly interpolated.

        The object, if any: held with ``attached`` = T_tool_object (its parts then never touch the
        links in ``excepted``, the grasping fingers), or at ``object_poses`` (N, 4, 4) world poses
        per waypoint (interpolated between them; one pose for an object at rest). ``allowed``
        contacts may press in by their depth.

        coal computes a pair's distance at a check point only where the broad phase
        (:mod:`pregrasp.broad_phase`) cannot clear it: where its bound is below the pair's allowed depth
        (the verdict), and, closest bound first, until no bound left is below the closest distance
        found (the report's ``worst``, exact within ``broad_margin``). ``exhaustive``: every pair at
        every check point (the reference the broad phase is tested against). ``thin``: ``xi`` is
        denser than the motion resolution (a timed motion's samples), checked at the resolution
        (:func:`~pregrasp.robot.motion.checkpoints`' thinning), not at every waypoint."""
        xi = np.atleast_2d(np.asarray(xi, float))
        within = bool(self.chain.within_limits(xi).all())
        wps, frac, T_dyn, at_rest = self._placements(xi, attached, object_poses, thin)
        pairs, delta = self._pairs(attached, at_rest, excepted)
        M = len(wps)
        lb = np.empty((M, len(pairs)))
        if exhaustive:
            lb.fill(-np.inf)
        else:
            pair_bounds_kernel(
                T_dyn, self.static_T, np.ascontiguousarray(pairs[:, 0]), np.ascontiguousarray(pairs[:, 1]),
                self.body_kind, self.body_half,
                self.body_radius, delta, float(self.broad_margin), lb,
            )  # fmt: skip
        ms, ps = np.nonzero(lb < self.broad_margin)
        pa, pb = pairs[ps, 0], pairs[ps, 1]
        limit = self._allowed_depths(allowed, pa, pb, frac[ms])
        d = self._distances(T_dyn, ms, pa, pb, lb[ms, ps], limit)
        return self._verdict(d, wps[ms], pa, pb, limit, within, M)

    def _placements(self, xi: np.ndarray, attached, object_poses, thin: bool = False):
        """The check points of a motion (:func:`checkpoints`: their fractional waypoints and time
        fractions) and every dynamic body's world pose there, (M, n_dyn, 4, 4): the moving links',
        then the object parts' (held, or at its poses interpolated; identity without an object);
        whether the object is at rest (None: no object in this motion)."""
        N = len(xi)
        L, extra = self.bounds, None
        if attached is not None and self.parts:
            reach = self._reach(attached)
            L = np.maximum(L, frame_motion_bounds(self.chain, self.chain.tool_frame, reach))
        elif object_poses is not None and self.parts and len(object_poses) > 1:
            T = np.asarray(object_poses, float).reshape(-1, 4, 4)
            reach = self._reach(np.eye(4))
            dR = np.einsum("nji,njk->nik", T[:-1, :3, :3], T[1:, :3, :3])
            ang = np.arccos(np.clip((np.trace(dR, axis1=1, axis2=2) - 1) / 2, -1, 1))
            extra = np.linalg.norm(np.diff(T[:, :3, 3], axis=0), axis=1) + ang * reach
        qs, wps = checkpoints(xi, L, self.resolution, extra, thin)
        frames = self.chain.link_poses(qs)  # (M, F, 4, 4)
        M, nm = len(qs), len(self.moving)
        T_dyn = np.empty((M, self.n_dyn, 4, 4))
        for i, (b, f) in enumerate(zip(self.moving, self.moving_frame, strict=True)):
            np.matmul(frames[:, f], b.T_local, out=T_dyn[:, i])
        at_rest = None
        if self.parts and (attached is not None or object_poses is not None):
            if attached is not None:
                T_wo, at_rest = frames[:, self.chain.tool_frame] @ attached, False
            else:
                poses = np.asarray(object_poses, float).reshape(-1, 4, 4)
                T_wo, at_rest = _interpolate_poses(poses, wps), len(poses) == 1
            for i, p in enumerate(self.parts):
                np.matmul(T_wo, p.T_local, out=T_dyn[:, nm + i])
        else:
            T_dyn[:, nm:] = np.eye(4)
        return wps, wps / max(N - 1, 1), T_dyn, at_rest

    def _allowed_depths(self, allowed, pa: np.ndarray, pb: np.ndarray, frac: np.ndarray) -> np.ndarray:
        """Each candidate pair's allowed depth: the tolerance, or the deepest allowed contact that
        covers it (its bodies, and its time fraction ``frac``)."""
        limit = np.full(len(pa), self.tolerance)
        for a in allowed:
            ma = np.logical_or.reduce([self._match(n) for n in a.a])
            mb = self._match(a.b)
            covers = (ma[pa] & mb[pb]) | (ma[pb] & mb[pa])
            covers &= (frac >= a.first - 1e-12) & (frac <= a.last + 1e-12)
            limit[covers] = np.maximum(limit[covers], a.depth)
        return limit

    def _distances(self, T_dyn, ms, pa, pb, lbv, limit) -> np.ndarray:
        """coal's distance of the candidates (check point ms, bodies pa, pb) it must decide: every
        one whose bound ``lbv`` is below its allowed depth (the verdict), then, closest bound first,
        until no bound left is below the closest distance found (the report's worst); inf where
        the bound sufficed."""
        geoms, static_tf, nd = self.body_geom, self.static_tf, self.n_dyn
        req, res = self._req, self._res

        def distance(i: int) -> float:
            m, a, b = ms[i], pa[i], pb[i]
            ta = coal_tf(T_dyn[m, a]) if a < nd else static_tf[a - nd]
            tb = coal_tf(T_dyn[m, b]) if b < nd else static_tf[b - nd]
            res.clear()
            return coal.distance(geoms[a], ta, geoms[b], tb, req, res)

        d = np.full(len(ms), np.inf)
        for i in np.flatnonzero(lbv < -limit + 1e-9):
            d[i] = distance(i)
        best = float(d.min()) if len(d) else np.inf
        for i in np.argsort(lbv, kind="stable"):
            if lbv[i] >= best - 1e-7:
                break
            if d[i] == np.inf:
                d[i] = distance(i)
                best = min(best, float(d[i]))
        return d

    def _verdict(self, d, wp, pa, pb, limit, within: bool, M: int) -> ValidationReport:
        """The report of a motion from its candidates' distances ``d`` (at fractional waypoints
        ``wp``, bodies pa, pb): the joint limits first, then every pair deeper than allowed."""
        names = self.body_names
        done = np.isfinite(d)
        n_pairs = int(done.sum())

        def contact(i) -> Contact:
            return Contact(float(wp[i]), names[pa[i]], names[pb[i]], float(d[i]))

        worst = contact(int(np.argmin(d))) if n_pairs else None
        bad = np.flatnonzero(done & (d < -self.tolerance) & (d < -limit - 1e-12))
        min_d = worst.distance if worst is not None else self.broad_margin
        if not within:
            return self._report(
                False, "a waypoint exceeds the joint limits", worst, min_d, within, None, M, n_pairs
            )
        if len(bad):
            first_bad = contact(bad[np.argmin(wp[bad])])
            failing: dict = {}
            for i in bad[np.argsort(d[bad], kind="stable")]:  # each failing pair at its deepest
                failing.setdefault((names[pa[i]], names[pb[i]]), contact(i))
            return self._report(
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
        return self._report(True, "", worst, min_d, within, None, M, n_pairs)

    def _report(self, *fields) -> ValidationReport:
        """A verdict of this checker, with the resolution and tolerance it checked at."""
        return ValidationReport(*fields, resolution=self.resolution, tolerance=self.tolerance)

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
