"""Task facts as data: how an object type is held, lifted, placed, reconfigured and optimized.

One YAML file per object type (``data/tasks/<type>.yaml``, schema in docs/tasks.md), read once
into a frozen :class:`TaskFacts`. A scene names its object's type; the task built for it reads
these facts, never constants in code. Every field error names the file and the field.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from .. import algorithms
from ..chomp import ChompOptions
from ..constants import STABILITY_MARGIN
from ..errors import PregraspInputError
from ..io import Node, load_yaml
from ..push.planner import REPLANS

START_RULES = ("table_edge", "table_plane")
MODELS = ("push", "slide")
# ChompOptions fields a facts file may set (the ones that are numbers); min_iterations may be "all"
_OPTIMIZER_FIELDS = {
    f.name for f in dataclasses.fields(ChompOptions) if f.type in ("float", "int") and f.name != "iterations"
}


@dataclass(frozen=True)
class TaskFacts:
    """One object type's task facts (docs/tasks.md). Units: m, rad (angles in the file: degrees)."""

    type: str
    source: Path
    sphere_tolerance: float
    liftoff_fraction: float
    contact_depth: float
    lifted_clearance: float
    lifts: tuple[float, ...]
    grasp_approach: tuple[float, ...]
    release: float
    spine_step: float  # m: the grasp set's points along the spine this far apart (0: the scene's only)
    turned_over: bool  # the set holds both palm orientations about the spine (where the goal accepts)
    depth_step: float  # m: a grasp whose overhang band is empty moves out from the spine this finely
    depth_max: float  # m: and at most this far (0: never)
    bite: float  # m: each closed finger's contact at least this far in from the spine there
    grasping_arms: str  # "every": the scene's arm, else another arm with its hand (task_for); "planning"
    start_rule: str
    overhang: float
    overhang_step: float  # m: S samples the overhang band this finely (0: the preferred overhang only)
    start_step: float
    stability_margin: float
    model: str
    end_tolerance: tuple[float, float]  # (m, rad)
    snap_reach: float
    replans: int  # the push planner's re-plans without the edges the pushing arm could not take
    pushing_arms: str  # "every": every arm whose hand is the planning arm's may push; "planning"
    weights: dict  # the reconfiguration model's start-cost weights (slide: beta_f, beta_d, rho)
    optimizer: dict  # ChompOptions fields; min_iterations None means every iteration
    algorithms: tuple[str, ...]

    def chomp_options(self, alpha: float, iterations: int, **overrides) -> ChompOptions:
        """The task's CHOMP settings for a run of ``iterations`` with start-cost weight alpha."""
        opts = dict(self.optimizer)
        if opts.get("min_iterations", 0) is None:
            opts["min_iterations"] = iterations
        opts.update(overrides)
        return ChompOptions(
            iterations=iterations,
            start_cost_weight=alpha,
            liftoff_fraction=self.liftoff_fraction,
            **opts,
        )


def _whole(node, key: str, default: int, bound: int) -> int:
    """A whole number in [0, bound] (PregraspInputError naming the field otherwise)."""
    v = node.number(key, default, nonnegative=True, bound=bound)
    if v != int(v):
        raise node.error(key, f"is {v:g}", f"a whole number in [0, {bound}]")
    return int(v)


def facts_dir() -> Path:
    return Path(str(resources.files("pregrasp") / "data" / "tasks"))


def load_facts(kind_or_path: str | Path) -> TaskFacts:
    """The facts of an object type (a shipped type's name, or a facts file's path)."""
    p = Path(kind_or_path)
    if p.suffix not in (".yaml", ".yml"):
        p = facts_dir() / f"{kind_or_path}.yaml"
        if not p.exists():
            known = sorted(f.stem for f in facts_dir().glob("*.yaml"))
            raise PregraspInputError(
                None,
                "object.type",
                f"is {str(kind_or_path)!r}, which has no task facts",
                "one of " + ", ".join(known),
            )
    return _parse(load_yaml(p), p)


def _parse(doc: Node, path: Path) -> TaskFacts:
    doc.unknown_keys(
        {"type", "held_object", "liftoff", "grasp", "start_set", "reconfiguration", "optimizer", "algorithms"}
    )
    held = doc.mapping("held_object")
    held.unknown_keys({"sphere_tolerance"})
    lo = doc.mapping("liftoff")
    lo.unknown_keys({"fraction", "contact_depth", "lifted_clearance", "lifts"})
    fraction = lo.number("fraction", positive=True, bound=1.0)
    gr = doc.mapping("grasp")
    gr.unknown_keys(
        {"approach", "release", "spine_step", "turned_over", "depth_step", "depth_max", "bite", "arms"}
    )
    ss = doc.mapping("start_set")
    ss.unknown_keys({"rule", "overhang", "overhang_step", "step", "stability_margin"})
    rc = doc.mapping("reconfiguration")
    rc.unknown_keys({"model", "weights", "end_tolerance", "snap_reach", "replans", "pushing_arms"})
    et = rc.mapping("end_tolerance")
    et.unknown_keys({"distance", "angle_deg"})
    w = rc.mapping("weights", optional=True)
    weights = {k: w.number(k, nonnegative=True) for k in w.data}
    op = doc.mapping("optimizer")
    op.unknown_keys(_OPTIMIZER_FIELDS)
    optimizer = {}
    for k in op.data:
        if k == "min_iterations" and op.raw(k) == "all":
            optimizer[k] = None
        elif k in ("min_iterations", "window"):
            optimizer[k] = int(op.number(k, nonnegative=True, bound=1e5))
        else:
            optimizer[k] = op.number(k, nonnegative=True)
    algos = doc.raw("algorithms")
    if not isinstance(algos, list) or not algos or any(a not in algorithms.REGISTRY for a in algos):
        raise doc.error("algorithms", f"is {algos!r}", "a list of: " + ", ".join(algorithms.names()))
    return TaskFacts(
        type=doc.string("type"),
        source=path,
        sphere_tolerance=held.number("sphere_tolerance", positive=True, bound=0.1, unit="m"),
        liftoff_fraction=fraction,
        contact_depth=lo.number("contact_depth", nonnegative=True, bound=0.05, unit="m"),
        lifted_clearance=lo.number("lifted_clearance", nonnegative=True, bound=0.1, unit="m"),
        lifts=tuple(lo.vector("lifts", None, positive=True, bound=0.5, unit="m")),
        grasp_approach=tuple(gr.vector("approach", None, positive=True, bound=0.5, unit="m")),
        release=gr.number("release", positive=True, bound=0.5, unit="m"),
        spine_step=gr.number("spine_step", 0.0, nonnegative=True, bound=0.5, unit="m"),
        turned_over=gr.boolean("turned_over", False),
        depth_step=gr.number("depth_step", 0.0, nonnegative=True, bound=0.1, unit="m"),
        depth_max=gr.number("depth_max", 0.0, nonnegative=True, bound=0.2, unit="m"),
        bite=gr.number("bite", 0.0, nonnegative=True, bound=0.2, unit="m"),
        grasping_arms=gr.string("arms", "planning", choices=("every", "planning")),
        start_rule=ss.string("rule", choices=START_RULES),
        overhang=ss.number("overhang", nonnegative=True, bound=0.5, unit="m"),
        overhang_step=ss.number("overhang_step", 0.0, nonnegative=True, bound=0.5, unit="m"),
        start_step=ss.number("step", positive=True, bound=0.5, unit="m"),
        stability_margin=ss.number(
            "stability_margin", STABILITY_MARGIN, nonnegative=True, bound=0.5, unit="m"
        ),
        model=rc.string("model", choices=MODELS),
        end_tolerance=(
            et.number("distance", positive=True, bound=0.1, unit="m"),
            float(np.radians(et.number("angle_deg", positive=True, bound=90.0, unit="deg"))),
        ),
        snap_reach=rc.number("snap_reach", nonnegative=True, bound=0.5, unit="m"),
        replans=_whole(rc, "replans", REPLANS, 1000),
        pushing_arms=rc.string("pushing_arms", "planning", choices=("every", "planning")),
        weights=weights,
        optimizer=optimizer,
        algorithms=tuple(algos),
    )
