"""pregrasp: pregrasp manipulation as trajectory optimization (King, Klingensmith, Dellin,
Dogar, Velagapudi, Pollard, Srinivasa, RSS 2013), rebuilt: push reconfiguration, CHOMP with
start costs, and their joint planning.

The public API is ``__all__`` (README "Library"); every other module and name is private by
convention and may change. ``plan → check → simulate``::

    import pregrasp

    tasks = pregrasp.TaskCache()                  # tasks built once per scene content
    task = tasks.get("book_01")                   # robot, scene, start set S, push lattice
    r = pregrasp.plan(task, "reconfiguration", alpha=1.0, seed=0)
    assert all(task.check(s).ok for s in r.segments)   # every segment, whole robot, exactly
    pregrasp.write_plan(r, "plan.json", scene=task.scene)
    report = pregrasp.simulate("plan.json")       # MuJoCo
"""

from .errors import PregraspInputError

# imported on first use, so that `import pregrasp` (and the CLI's start-up) stays light
_LAZY = {
    "Algorithm": ".algorithms",
    "ArmChain": ".robot",
    "ArtifactCache": ".cache",
    "BookTask": ".tasks",
    "DrillTask": ".tasks",
    "PlanResult": ".planners.result",
    "PlanStatus": ".planners.result",
    "RobotModel": ".robot",
    "Scene": ".scene",
    "Stage": ".planners.result",
    "Task": ".tasks",
    "TaskCache": ".tasks",
    "algorithms": ".algorithms",
    "complete": ".pipeline",
    "load_robot": ".robot",
    "load_scene": ".scene",
    "plan": ".pipeline",
    "read_plan": ".planners.files",
    "register_algorithm": ".algorithms",
    "simulate": ".sim.run",
    "task_for": ".tasks",
    "write_plan": ".planners.files",
}
_RENAMED = {"register_algorithm": "register"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        module = importlib.import_module(_LAZY[name], __name__)
        return module if name == "algorithms" else getattr(module, _RENAMED.get(name, name))
    raise AttributeError(f"module 'pregrasp' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)  # every name of __all__ is here or in _LAZY (tests/test_algorithms.py)


__version__ = "0.1.0"
__all__ = [
    "Algorithm",
    "ArmChain",
    "ArtifactCache",
    "BookTask",
    "DrillTask",
    "PlanResult",
    "PlanStatus",
    "PregraspInputError",
    "RobotModel",
    "Scene",
    "Stage",
    "Task",
    "TaskCache",
    "algorithms",
    "complete",
    "load_robot",
    "load_scene",
    "plan",
    "read_plan",
    "register_algorithm",
    "simulate",
    "task_for",
    "write_plan",
]
