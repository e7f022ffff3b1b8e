"""pregrasp: pregrasp manipulation as trajectory optimization (King, Klingensmith, Dellin,
Dogar, Velagapudi, Pollard, Srinivasa, RSS 2013), rebuilt: push reconfiguration, CHOMP with
start costs, and their joint planning."""

from .errors import PregraspInputError

_LAZY = {  # imported on first use, so that `import pregrasp` (and the CLI's start-up) stays light
    "ArmChain": ".robot",
    "RobotModel": ".robot",
    "load_robot": ".robot",
    "load_scene": ".scene",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module 'pregrasp' has no attribute {name!r}")


def plan(scene, algorithm: str = "reconfiguration", alpha: float = 1.0, seed: int = 0, **kw):
    """Plan a pregrasp task: ``pregrasp.plan("book_03", algorithm="reconfiguration", alpha=1.0)``.
    Returns a :class:`pregrasp.planners.PlanResult` (see its ``status``, ``stage``, ``reason``)."""
    from .planners import plan as _plan

    return _plan(scene, algorithm=algorithm, alpha=alpha, seed=seed, **kw)


__version__ = "0.1.0"
__all__ = ["ArmChain", "PregraspInputError", "RobotModel", "load_robot", "load_scene", "plan"]
