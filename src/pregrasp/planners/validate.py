"""Exact validation of a transport trajectory, independent of the optimizer's spheres.

The arm's URDF collision primitives (boxes, cylinders, spheres) and the held object's own parts
are placed at every waypoint and at ``substeps`` interpolated configurations in between, and their
signed distances to every scene box are computed by coal (the FCL successor). Self-collision is
checked between link primitives of links that can move relative to each other, minus the robot's
excluded link pairs. A waypoint fails when any distance is below ``-tolerance``.

Excluded contacts, by design: the held object against its support at the grasp (the first
``liftoff_fraction`` of the trajectory: the object is lifted off the table there) and against
the shelf board it is placed on (the last ``placement_fraction``).
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from ..robot.model import ArmChain, RobotModel
from ..scene.collision import Box


def _geometry(kind: str, dims) -> coal.CollisionGeometry:
    if kind == "box":
        return coal.Box(*dims)
    if kind == "cylinder":
        return coal.Cylinder(dims[0], dims[1])
    return coal.Sphere(dims[0])


def _tf(T: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


@dataclass
class Contact:
    waypoint: float  # fractional waypoint index (substeps in between)
    a: str
    b: str
    distance: float  # m, negative = penetration


@dataclass
class ValidationReport:
    ok: bool
    reason: str
    worst: Contact | None
    min_distance: float
    within_limits: bool

    def to_dict(self) -> dict:
        w = None if self.worst is None else self.worst.__dict__
        return {
            "ok": self.ok,
            "reason": self.reason,
            "worst": w,
            "min_distance": self.min_distance,
            "within_limits": self.within_limits,
        }


class TransportChecker:
    """Checks arm (+ held object) trajectories against a scene's boxes with coal."""

    def __init__(
        self,
        robot: RobotModel,
        chain: ArmChain,
        boxes: list[Box],
        held_parts=(),
        T_tool_object: np.ndarray | None = None,
        support: str | None = "table",
        placement_support: tuple[str, ...] = (),
        tolerance: float = 1e-3,
        liftoff_fraction: float = 0.1,
        placement_fraction: float = 0.1,
        substeps: int = 2,
    ):
        self.chain = chain
        self.tolerance = tolerance
        self.liftoff_fraction = liftoff_fraction
        self.placement_fraction = placement_fraction
        self.substeps = substeps
        self.support = support
        self.placement_support = set(placement_support)
        frames = set(chain.frame_names)
        self.links = []  # (name, frame index, T_link_geom, geometry)
        for g in robot.geometry:
            if g.link in frames:
                self.links.append(
                    (g.link, chain.frame_index(g.link), g.T_link_geom, _geometry(g.kind, g.dims))
                )
        self.held = []
        if T_tool_object is not None:
            for p in held_parts:
                geom = _geometry(p.kind, p.dims)
                self.held.append((f"object.{p.name}", T_tool_object @ p.T_object_part, geom))
        self.boxes = [(b.name, _tf(b.T_world_box), coal.Box(*b.size)) for b in boxes]
        moved = chain.frame_moved_by
        self.self_pairs = []
        for i, (la, fa, _, _) in enumerate(self.links):
            for j in range(i + 1, len(self.links)):
                lb, fb = self.links[j][0], self.links[j][1]
                if la == lb or frozenset((la, lb)) in robot.self_collision_exclude:
                    continue
                if not (moved[fa] != moved[fb]).any():
                    continue
                if _adjacent(robot, la, lb):
                    continue
                self.self_pairs.append((i, j))
        self._req = coal.DistanceRequest()

    def _distance(self, g1, T1, g2, T2) -> float:
        res = coal.DistanceResult()
        return coal.distance(g1, T1, g2, T2, self._req, res)

    def check(self, xi: np.ndarray) -> ValidationReport:
        """Validate a trajectory (N, D): joint limits, then every body against every box."""
        xi = np.asarray(xi, float)
        within = bool(self.chain.within_limits(xi).all())
        N = len(xi)
        s = np.linspace(0.0, 1.0, self.substeps + 1)[:-1]
        qs = np.concatenate(
            [(1 - s)[:, None] * xi[i] + s[:, None] * xi[i + 1] for i in range(N - 1)] + [xi[-1:]]
        )
        wp = np.concatenate([i + s for i in range(N - 1)] + [[N - 1.0]])
        frames = self.chain.link_poses(qs)
        worst = None
        lift = self.liftoff_fraction * (N - 1)
        place = (1 - self.placement_fraction) * (N - 1)
        for n in range(len(qs)):
            bodies = [(name, _tf(frames[n, f] @ Tg), geom) for name, f, Tg, geom in self.links]
            T_tool = frames[n, self.chain.tool_frame]
            held = [(name, _tf(T_tool @ T), geom) for name, T, geom in self.held]
            for name, T, geom in bodies + held:
                is_held = name.startswith("object.")
                for bname, bT, bgeom in self.boxes:
                    if is_held and bname == self.support and wp[n] <= lift:
                        continue
                    if is_held and bname in self.placement_support and wp[n] >= place:
                        continue
                    d = self._distance(geom, T, bgeom, bT)
                    if worst is None or d < worst.distance:
                        worst = Contact(float(wp[n]), name, bname, float(d))
            for i, j in self.self_pairs:
                d = self._distance(bodies[i][2], bodies[i][1], bodies[j][2], bodies[j][1])
                if worst is None or d < worst.distance:
                    worst = Contact(float(wp[n]), bodies[i][0], bodies[j][0], float(d))
        min_d = worst.distance if worst is not None else np.inf
        if not within:
            return ValidationReport(False, "a waypoint exceeds the joint limits", worst, min_d, within)
        if worst is not None and worst.distance < -self.tolerance:
            return ValidationReport(
                False,
                f"{worst.a} penetrates {worst.b} by {-worst.distance * 100:.1f} cm at waypoint "
                f"{worst.waypoint:.1f}",
                worst,
                min_d,
                within,
            )
        return ValidationReport(True, "", worst, min_d, within)


def _adjacent(robot: RobotModel, a: str, b: str) -> bool:
    ja, jb = robot.parent_joint.get(a), robot.parent_joint.get(b)
    return (ja is not None and robot.joints[ja].parent == b) or (
        jb is not None and robot.joints[jb].parent == a
    )
