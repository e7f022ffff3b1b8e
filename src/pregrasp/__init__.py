"""pregrasp: pregrasp manipulation as trajectory optimization (King, Klingensmith, Dellin,
Dogar, Velagapudi, Pollard, Srinivasa, RSS 2013), rebuilt: push reconfiguration, CHOMP with
start costs, and their joint planning."""

from .errors import PregraspInputError
from .robot import ArmChain, RobotModel, load_robot
from .scene import load_scene


def plan(scene, algorithm: str = "reconfiguration", alpha: float = 1.0, seed: int = 0, **kw):
    """Plan a pregrasp task: ``pregrasp.plan("book_03", algorithm="reconfiguration", alpha=1.0)``.
    Returns a :class:`pregrasp.planners.PlanResult` (see its ``status``, ``stage``, ``reason``)."""
    from .planners import plan as _plan

    return _plan(scene, algorithm=algorithm, alpha=alpha, seed=seed, **kw)


__version__ = "0.1.0"
__all__ = ["ArmChain", "PregraspInputError", "RobotModel", "load_robot", "load_scene", "plan"]
