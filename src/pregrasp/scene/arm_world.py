"""The world as one planning arm's collision spheres see it.

Obstacles are the scene's shapes and the rest of the robot: every link the planning group does not
move (the other arm at its configuration, the torso, the base, the arm's own base), as the exact
URDF primitives placed by forward kinematics (a mesh as its sphere cover, which contains it). A
sphere is not checked against the robot links its own link is never checked against (the robot
file's exclusions and joint neighbours). A held
object's spheres may also ignore its support during a time window (the lift-off, the placement),
where the planners check the support contact separately (see ``SupportWindow``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..robot.model import JOINT_TYPES, ArmChain, RobotModel, joint_motion
from ..robot.spheres import SPHERE_TOLERANCE
from .collision import CollisionWorld, MeshShape, placed

# m: clearances are exact below EXACT_BELOW. Above it a sphere may be given a lower bound (at least
# EXACT_BELOW): no cost looks that far (the optimizer's margins are smaller), and a lower bound is
# enough to call a sphere clear. Each link's spheres share a bounding sphere; a link whose bounding
# sphere is that far from every shape is not evaluated sphere by sphere.
EXACT_BELOW = 0.15


def link_of(shape_name: str) -> str:
    """The robot link a robot shape belongs to (shapes are named ``link`` or ``link#k``)."""
    return shape_name.split("#", 1)[0]


def robot_shapes(robot: RobotModel, links, poses: dict[str, np.ndarray]) -> list:
    """World shapes of the collision primitives of ``links``, at their poses ``poses``."""
    links = set(links)
    per_link: dict[str, list] = {}
    for g in robot.geometry:
        if g.link in links:
            per_link.setdefault(g.link, []).append(g)
    out = []
    for link, gs in per_link.items():
        for k, g in enumerate(gs):
            name = link if len(gs) == 1 else f"{link}#{k}"
            s = placed(name, g.shape, poses[link] @ g.T_link_geom)
            # a mesh: its sphere cover, which contains it (conservative); a fixed obstacle's spheres
            # cost little, so at the default tolerance, not the moving links'
            out.extend(s.balls(SPHERE_TOLERANCE) if isinstance(s, MeshShape) else [s])
    return out


def static_robot_shapes(robot: RobotModel, chain: ArmChain, q_other: dict | None = None) -> list:
    """The exact shapes of every link ``chain``'s group does not move, the robot placed at
    ``chain.T_world_root`` and its other joints at ``q_other`` (default: home)."""
    poses = robot.link_poses(q_other, chain.T_world_root)
    moved = robot.moved_links(chain.joint_names)
    return robot_shapes(robot, [lk for lk in robot.links if lk not in moved], poses)


@dataclass(frozen=True)
class SupportWindow:
    """Over the waypoints whose time fraction lies in [first, last], the spheres ``spheres`` (a
    held object) ignore the shapes ``ignore`` (its support): the object rests on it there, and the
    planner checks instead that the object's lowest points stay above the support's top minus
    ``contact_depth``."""

    spheres: np.ndarray
    first: float
    last: float
    ignore: tuple[str, ...]
    contact_depth: float = 0.002

    def rows(self, fractions: np.ndarray) -> np.ndarray:
        return np.flatnonzero((fractions >= self.first - 1e-12) & (fractions <= self.last + 1e-12))


SWEEP_EVALUATIONS = 400  # exact distances one (link, shape) pair's sweep may ask before it gives up


def apart_pairs(scene_shapes, robot: RobotModel, chain: ArmChain, q_other: dict | None = None) -> frozenset:
    """(link, shape name) pairs of the links that only the chain's first joint moves and the
    scene's shapes that they touch at no value of that joint within its limits: their spheres
    need not be checked against the shape (the sphere cover protrudes beyond the link, so near a
    shape that the link itself never reaches -- a table just under a shoulder -- every
    configuration would otherwise be in collision).

    Proved on the exact geometry (coal; a mesh as its hull) by a bisection over the joint's range:
    a cell [a, b] is clear when the distance at its middle exceeds r (b - a) / 2, where r bounds
    how fast any point of the link moves per unit of joint motion (its greatest distance from a
    revolute joint's axis; 1 for a prismatic joint). A pair is left out (checked as usual) when
    some cell's middle is within 0 of the shape, or its sweep needs more than SWEEP_EVALUATIONS
    distances."""
    from ..exact import distance

    j = robot.joints[chain.joint_names[0]]
    kind = JOINT_TYPES[j.type]
    only = robot.moved_links([j.name]) - robot.moved_links(chain.joint_names[1:])
    geoms = [g for g in robot.geometry if g.link in only]
    if not geoms or not kind:
        return frozenset()
    q = {**(q_other or {}), j.name: 0.0}
    poses = robot.link_poses(q, chain.T_world_root)
    T_joint = poses[j.parent] @ j.origin  # the joint's frame: its axis does not move with it
    u, a = T_joint[:3, :3] @ j.axis, T_joint[:3, 3]
    T_back = np.linalg.inv(T_joint)
    lo, hi = (j.lower, j.upper) if np.isfinite([j.lower, j.upper]).all() else (-np.pi, np.pi)

    def placed_at(g, v):  # the geometry's world pose with the joint at v (the others as above)
        return T_joint @ joint_motion(j, v) @ T_back @ poses[g.link] @ g.T_link_geom

    out = set()
    for link in sorted({g.link for g in geoms}):
        gs = [g for g in geoms if g.link == link]
        rate = 1.0
        if kind == 1:
            at0 = [placed_at(g, 0.0) for g in gs]
            pts = np.concatenate(
                [g.shape.hull_points() @ T[:3, :3].T + T[:3, 3] for g, T in zip(gs, at0, strict=True)]
            )
            rate = float(np.linalg.norm(np.cross(pts - a, u), axis=1).max())
        mine = [g.shape.coal() for g in gs]
        for b in scene_shapes:
            cb, Tb = b.shape.coal(), b.pose

            def gap(v, mine=mine, gs=gs, cb=cb, Tb=Tb):
                return min(distance(c, placed_at(g, v), cb, Tb) for c, g in zip(mine, gs, strict=True))

            if _never_within(gap, lo, hi, rate):
                out.add((link, b.name))
    return frozenset(out)


def _never_within(gap, lo: float, hi: float, rate: float) -> bool:
    """Whether gap(v) > 0 for every v in [lo, hi], given |gap(v) - gap(w)| <= rate |v - w|."""
    cells, asked = [(lo, hi)], 0
    while cells:
        a, b = cells.pop()
        m = 0.5 * (a + b)
        d = gap(m)
        asked += 1
        if d > rate * 0.5 * (b - a):
            continue
        if d <= 0 or asked >= SWEEP_EVALUATIONS:
            return False
        cells += [(a, m), (m, b)]
    return True


@dataclass(frozen=True)
class ArmWorld:
    """Obstacles of one planning chain's spheres, with the shapes each sphere ignores."""

    world: CollisionWorld
    ignore: np.ndarray  # (S, shapes) bool, shapes in world.shape_order
    windows: tuple[SupportWindow, ...] = ()
    exact_below: float = EXACT_BELOW
    apart: frozenset = frozenset()  # (link, scene shape) pairs that never touch (apart_pairs)

    @classmethod
    def build(cls, scene_shapes, robot: RobotModel, chain: ArmChain, q_other: dict | None = None) -> ArmWorld:
        world = CollisionWorld(list(scene_shapes) + static_robot_shapes(robot, chain, q_other))
        apart = apart_pairs(scene_shapes, robot, chain, q_other)
        return cls(world, cls._ignore(world, robot, chain, apart), apart=apart)

    @staticmethod
    def _ignore(world: CollisionWorld, robot: RobotModel, chain: ArmChain, apart=frozenset()) -> np.ndarray:
        """(S, shapes): a sphere ignores the robot shapes of links its own link is never checked
        against (the robot file's exclusions and joint neighbours), and the scene shapes its link
        never touches (``apart``: :func:`apart_pairs`)."""
        links = chain.sphere_links
        # a shape's column, kept per chain and exclusion list (a copy of the robot shares its memo)
        known = robot.memo.setdefault(("sphere_ignore", tuple(links), robot.self_collision_exclude), {})
        cols = []
        for name in world.shape_order:
            col = known.get(name)
            if col is None:
                o = link_of(name)
                col = known[name] = np.array(
                    [o in robot.links and lk in robot.links and robot.excluded(lk, o) for lk in links], bool
                ).reshape(-1)
            cols.append(col)
        ign = np.stack(cols, 1) if cols else np.zeros((len(links), 0), bool)
        if apart:
            names = world.shape_order
            for lk, shape in apart:
                rows = [i for i, x in enumerate(links) if x == lk]
                cols_ = [k for k, n in enumerate(names) if n == shape]
                ign[np.ix_(rows, cols_)] = True
        return ign

    def for_chain(self, robot: RobotModel, chain: ArmChain) -> ArmWorld:
        """The same obstacles for another chain (e.g. with a held object's spheres attached)."""
        ign = self._ignore(self.world, robot, chain, self.apart)
        return dataclasses.replace(self, ignore=ign)

    def with_shapes(self, shapes, robot: RobotModel, chain: ArmChain) -> ArmWorld:
        """The same obstacles plus ``shapes`` (e.g. the object resting on the table)."""
        world = CollisionWorld(self.world.shapes + list(shapes), self.world.voxelized, self.world.resolution)
        return dataclasses.replace(self, world=world, ignore=self._ignore(world, robot, chain, self.apart))

    def ignoring(self, spheres, names) -> ArmWorld:
        """The same obstacles with spheres ``spheres`` ignoring the shapes ``names`` everywhere."""
        ign = self.ignore.copy()
        cols = [j for j, n in enumerate(self.world.shape_order) if n in set(names)]
        ign[np.ix_(np.asarray(spheres, np.int64), cols)] = True
        return dataclasses.replace(self, ignore=ign)

    def with_windows(self, windows) -> ArmWorld:
        return dataclasses.replace(self, windows=tuple(windows))

    def sphere_distances(
        self, centers: np.ndarray, radii: np.ndarray, fractions: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Clearance sdf(centre) - r (N, S) of the chain's spheres and its gradient (N, S, 3), for
        configurations at time fractions ``fractions`` (N,) of a motion (default: N evenly spaced
        waypoints), which place the support windows. Exact below ``exact_below``; above it a
        clearance may be a lower bound (still above ``exact_below``)."""
        N, S = centers.shape[:2]
        if fractions is None:
            fractions = np.arange(N) / max(N - 1, 1)
        cut = self.exact_below + radii
        d, g = self.world.sphere_field(centers, cut, self.ignore)
        order = self.world.shape_order
        for w in self.windows:
            wp = w.rows(fractions)
            sel = np.asarray(w.spheres, np.int64)
            if not len(wp) or not len(sel):
                continue
            ign = self.ignore[sel].copy()
            ign[:, [j for j, n in enumerate(order) if n in w.ignore]] = True
            dd, gg = self.world.sphere_field(np.ascontiguousarray(centers[np.ix_(wp, sel)]), cut[sel], ign)
            d[np.ix_(wp, sel)] = dd
            g[np.ix_(wp, sel)] = gg
        return d - radii, g
