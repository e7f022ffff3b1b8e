"""The pregrasp algorithms (paper Sec. III, VI) as objects behind one protocol, registered once.

An algorithm composes the pieces a task supplies (:class:`pregrasp.tasks.Task`): where its run
starts (:meth:`Algorithm.seed`: a sampled start on S, the reconfiguration optimum, or the grasp
where the object lies) and what its start may do during the optimization
(:meth:`Algorithm.start_problem`: fixed, or free on the task's start constraint with or without
the start cost). The pipeline (:mod:`pregrasp.pipeline`) runs any of them the same way: seed,
transport, exact check, the rest of the motion.

- ``reconfiguration`` (Reconfiguration CHOMP): the free start lies on the start set's constraint
  (13)-(15) and pays the start cost alpha * u_R* (12); transport and reconfiguration are optimized
  jointly (5).
- ``pregrasp`` (Pre-Grasp CHOMP): o_tau is fixed first as the cheapest graspable pose,
  argmin u_R* over S; IK gives the start; CHOMP optimizes the transport with that fixed start.
- ``startset`` (Start-Set CHOMP): the start constraint without a start cost (u_R* = 0): the best
  transport from anywhere on S, whatever it costs to reconfigure the object there.
- ``fixed_start``: no reconfiguration: the transport from the grasp of the object where it lies.
- ``posture``: no reconfiguration, but the grasp posture free in the arm's null space (the object's
  pose fixed) under the task's start cost (the drill's u_f).

A new algorithm is a subclass and one :func:`register` call (docs/algorithms.md). Which
algorithms a task offers is a task fact (``algorithms`` in data/tasks/<type>.yaml), checked
against this registry. This module needs no task type: it calls the task's methods only.
"""

from __future__ import annotations

import numpy as np

from .errors import PregraspInputError

Seed = tuple[np.ndarray | None, str]  # (xi0 (N, D), "") or (None, why there is none)


class Algorithm:
    """The protocol: a ``name``, how a run is seeded, and the start problem of a run.
    ``one_start``: every seed gives the same start (a caller that wants distinct runs runs it
    once). ``uses_start_set``: the run grasps the object on S."""

    name: str = ""
    one_start: bool = False
    uses_start_set = False  # its start is a grasp on S: a task whose S is certainly empty, or that
    # no push reaches, is infeasible for it (Task.infeasibility)

    def seed(self, task, seed: int, start: str, n_waypoints: int) -> Seed:
        """The seed trajectory of run ``seed``: (xi0 (N, D), "") or (None, why there is none).
        ``start``: "sampled" (on S, from ``seed``) or "optimum" (the grasp at argmin u_R*, the
        reconfiguration-informed seed), for the algorithms whose start is free on S."""
        raise NotImplementedError

    def start_problem(self, task, xi0: np.ndarray) -> tuple[bool, list, object | None]:
        """(the start free?, its constraints, its start cost or None) for a run from ``xi0``."""
        raise NotImplementedError

    def grasp(self, task, seed: int, start: str) -> int:
        """The grasp (an index into ``task.grasps``) that run ``seed`` holds the object by: the
        pipeline runs the whole plan on that grasp's task (``task.view``). Default: the task's
        own (the first of its set with a goal)."""
        return task.grasp.index


# -- seeds every algorithm composes --------------------------------------------------------------
def straight_line(q0: np.ndarray, q1: np.ndarray, n: int) -> np.ndarray:
    """The paper's seed: the straight line in joint space, (n, D) (pregrasp.chomp's, imported
    where used: this module stays light for the CLI's start-up)."""
    from .chomp import straight_line as line

    return line(q0, q1, n)


def sampled_seed(task, seed: int, n_waypoints: int) -> Seed:
    """The straight line from the seed's own sampled start on S to the goal; once every start was
    used, bent (the paper's random restarts)."""
    q0 = task.start(seed)
    if q0 is None:
        return None, "could not sample a start configuration on the constraint surface"
    xi0 = straight_line(q0, task.goal_q, n_waypoints)
    return (task.bend(xi0, seed) if seed >= task.start_count() else xi0), ""


def optimum_seed(task, seed: int, n_waypoints: int) -> Seed:
    """From the grasp at the pregrasp pose argmin u_R* over S, on the seed's IK branch; once the
    branches are used up, that branch's straight line bent. The branches are those of ``task``'s
    grasp (a view's); S's own configuration there only where it holds that grasp."""
    pose, q0 = task.pregrasp_pose()
    if q0 is None:
        return None, "no graspable pose is reachable by the reconfiguration (u_R* finite, IK, clear)"
    own = task.pregrasp_grasp() == task.grasp.index
    branches = task.grasp_branches(pose) or ([q0] if own else [])
    if not branches:
        return None, f"grasp {task.grasp.index} has no clear IK at the pregrasp pose"
    xi0 = straight_line(branches[seed % len(branches)], task.goal_q, n_waypoints)
    return (task.bend(xi0, seed) if seed >= len(branches) else xi0), ""


def rest_seed(task, seed: int, n_waypoints: int) -> Seed:
    """From the grasp of the object where it lies (bent for seed > 0)."""
    q0 = task.rest_grasp()
    if q0 is None:
        return None, "the object cannot be grasped where it lies (no collision-free grasp IK)"
    xi0 = straight_line(q0, task.goal_q, n_waypoints)
    return (task.bend(xi0, seed) if seed > 0 else xi0), ""


FIXED = (False, [], None)  # the start stays where the seed put it


# -- the paper's algorithms ----------------------------------------------------------------------
class _OnStartSet(Algorithm):
    """Free on S: a sampled start (or the optimum's), the task's start constraint, and with
    ``reconfigure`` the start cost u_R*."""

    reconfigure = True
    uses_start_set = True

    def seed(self, task, seed, start, n_waypoints):
        return (optimum_seed if start == "optimum" else sampled_seed)(task, seed, n_waypoints)

    def grasp(self, task, seed, start):  # the grasp of the seed's pose of S
        return task.pregrasp_grasp() if start == "optimum" else task.start_grasp(seed)

    def start_problem(self, task, xi0):
        constraints, cost = task.start_set_problem(xi0, self.reconfigure)
        return True, constraints, cost


class Reconfiguration(_OnStartSet):
    """Reconfiguration CHOMP: the start free on S under the start cost alpha * u_R*, eq. (5), (12)."""

    name = "reconfiguration"


class StartSet(_OnStartSet):
    """Start-Set CHOMP: the start free on S, u_R* = 0."""

    name = "startset"
    reconfigure = False


class _FixedStart(Algorithm):
    """The start stays where ``seeds`` put it."""

    seeds = None  # (task, seed, n_waypoints) -> Seed

    def seed(self, task, seed, start, n_waypoints):
        return type(self).seeds(task, seed, n_waypoints)

    def start_problem(self, task, xi0):
        return FIXED


class PreGrasp(_FixedStart):
    """Pre-Grasp CHOMP: o_tau fixed first at argmin u_R* over S, the start its grasp."""

    name = "pregrasp"
    one_start = True
    uses_start_set = True
    seeds = staticmethod(optimum_seed)

    def grasp(self, task, seed, start):
        return task.pregrasp_grasp()


class FixedStart(_FixedStart):
    """No reconfiguration: the transport from the grasp where the object lies."""

    name = "fixed_start"
    seeds = staticmethod(rest_seed)


class Posture(Algorithm):
    """The object where it lies, the grasp posture free under the task's posture cost."""

    name = "posture"

    def seed(self, task, seed, start, n_waypoints):
        return rest_seed(task, seed, n_waypoints)

    def start_problem(self, task, xi0):
        constraints, cost = task.posture_problem()
        return True, constraints, cost


# -- the registry ---------------------------------------------------------------------------------
REGISTRY: dict[str, Algorithm] = {}


def register(algorithm: Algorithm) -> Algorithm:
    """Add an algorithm (an instance) under its name; a name is registered once."""
    if not algorithm.name or algorithm.name in REGISTRY:
        raise ValueError(f"an algorithm needs a new name, not {algorithm.name!r}")
    REGISTRY[algorithm.name] = algorithm
    return algorithm


for _a in (Reconfiguration(), PreGrasp(), StartSet(), FixedStart(), Posture()):
    register(_a)

PAPER = ("reconfiguration", "pregrasp", "startset")  # the paper's three, compared in Sec. VI-A


def names() -> tuple[str, ...]:
    """Every registered algorithm's name, in registration order."""
    return tuple(REGISTRY)


def get(name: str) -> Algorithm:
    """The algorithm called ``name`` (PregraspInputError naming the registered ones otherwise)."""
    if name not in REGISTRY:
        raise PregraspInputError(None, "algorithm", f"is {name!r}", "one of " + ", ".join(REGISTRY))
    return REGISTRY[name]


__all__ = [
    "PAPER",
    "REGISTRY",
    "Algorithm",
    "FixedStart",
    "Posture",
    "PreGrasp",
    "Reconfiguration",
    "StartSet",
    "get",
    "names",
    "optimum_seed",
    "register",
    "rest_seed",
    "sampled_seed",
]
