"""The pregrasp algorithms (Reconfiguration, Pre-Grasp, Start-Set CHOMP, fixed start, posture)
over a task (:mod:`pregrasp.tasks`), the whole motion as checked segments, and its validation."""

_LAZY = {
    "ALGORITHMS": ".algorithms",
    "PlanResult": ".result",
    "Stage": ".result",
    "plan": ".algorithms",
}


def __getattr__(name: str):  # lazy: the tasks import this package's modules, and it theirs
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module 'pregrasp.planners' has no attribute {name!r}")


__all__ = ["ALGORITHMS", "PlanResult", "Stage", "plan"]
