"""The simulator's physics parameters, read from data/sim/physics.yaml (each documented there)."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..io import load_yaml


@dataclass(frozen=True)
class PhysicsParams:
    timestep: float
    integrator: str
    cone: str
    solver: str
    iterations: int
    impratio: float
    contact_solref: tuple[float, float]
    hand_solref: tuple[float, float]
    support_grid: tuple[int, int]
    support_radius: float
    hand_friction: float | None
    table_friction: float | None
    weld_solref: tuple[float, float]
    finger_kp: tuple[float, float]  # the fingers' position servos while the hand grasps: N m/rad, N/m
    finger_grip: float  # the servos' force at the planned contact, as a fraction of their caps
    finger_min_share: float  # the least share of the grip's gain and cap a finger's servos get
    finger_armature: tuple[float, float]  # kg m^2: grasping, and rigid (at rest open, or pushing)
    contact_margin: float
    unexpected_depth: float
    check_every: int
    goal_tolerance: tuple[float, float]  # m, rad

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def physics_file() -> Path:
    return Path(str(resources.files("pregrasp") / "data" / "sim" / "physics.yaml"))


def load_physics(path: str | Path | None = None) -> PhysicsParams:
    """The physics parameters of ``path`` (default: the shipped file); errors name the field."""
    doc = load_yaml(path or physics_file())
    keys = set(PhysicsParams.__dataclass_fields__)
    doc.unknown_keys(keys)
    grid = doc.vector("support_grid", 2, positive=True, bound=50)
    tol = doc.mapping("goal_tolerance")
    tol.unknown_keys({"distance", "angle_deg"})
    hf, tf = doc.raw("hand_friction", None), doc.raw("table_friction", None)
    return PhysicsParams(
        timestep=doc.number("timestep", positive=True, bound=0.05, unit="s"),
        integrator=doc.string("integrator", choices=("Euler", "implicit", "implicitfast", "RK4")),
        cone=doc.string("cone", choices=("elliptic", "pyramidal")),
        solver=doc.string("solver", choices=("Newton", "CG", "PGS")),
        iterations=int(doc.number("iterations", positive=True, bound=1000)),
        impratio=doc.number("impratio", positive=True, bound=100),
        contact_solref=tuple(doc.vector("contact_solref", 2, positive=True, bound=10)),
        hand_solref=tuple(doc.vector("hand_solref", 2, positive=True, bound=10)),
        support_grid=(int(grid[0]), int(grid[1])),
        support_radius=doc.number("support_radius", positive=True, bound=0.01, unit="m"),
        hand_friction=None if hf is None else doc.number("hand_friction", positive=True, bound=10),
        table_friction=None if tf is None else doc.number("table_friction", positive=True, bound=10),
        weld_solref=tuple(doc.vector("weld_solref", 2, positive=True, bound=10)),
        finger_kp=tuple(doc.vector("finger_kp", 2, positive=True, bound=1e6)),
        finger_grip=doc.number("finger_grip", positive=True, bound=1.0),
        finger_min_share=doc.number("finger_min_share", positive=True, bound=1.0),
        finger_armature=tuple(doc.vector("finger_armature", 2, positive=True, bound=1e3)),
        contact_margin=doc.number("contact_margin", nonnegative=True, bound=0.01, unit="m"),
        unexpected_depth=doc.number("unexpected_depth", nonnegative=True, bound=0.05, unit="m"),
        check_every=int(doc.number("check_every", positive=True, bound=1000)),
        goal_tolerance=(
            tol.number("distance", positive=True, bound=1.0, unit="m"),
            float(np.radians(tol.number("angle_deg", positive=True, bound=180.0, unit="deg"))),
        ),
    )
