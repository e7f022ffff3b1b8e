"""Pregrasp tasks: one scene's robot, object, start set, reconfiguration model and goal.

``task_for(scene)`` builds the task of a scene's object type (:data:`TASK_TYPES`); a
:class:`TaskCache` holds tasks by the scene's content, for callers that plan one scene many times.
"""

from __future__ import annotations

import hashlib

from ..errors import PregraspInputError
from ..scene.scene import Scene, check_scene, load_scene, resolve_scene_path
from .base import Realisation, Task
from .book import BookTask, StartSet
from .drill import DrillTask

TASK_TYPES = {"book": BookTask, "drill": DrillTask}  # object type -> task type


def task_for(scene: Scene, **kw) -> Task:
    """The task of a scene's object type (PregraspInputError naming object.type if there is none)."""
    kind = scene.obj.kind
    if kind not in TASK_TYPES:
        raise PregraspInputError(
            scene.source, "object.type", f"is {kind!r}", "one of " + ", ".join(TASK_TYPES)
        )
    return TASK_TYPES[kind](scene, **kw)


class TaskCache:
    """Tasks by scene content (:meth:`Scene.fingerprint`): a Scene changed in any way, or a file
    rewritten in place, gets its own task, never a stale one. A name or path is looked up by the
    file's bytes before the file is loaded. A Scene built or modified through the API is checked
    as a loaded one is (PregraspInputError otherwise). Holds at most ``size`` tasks, the oldest
    dropped first. ``artifacts``: an :class:`~pregrasp.cache.ArtifactCache` the tasks build their
    work-done-once through (None: nothing on disk)."""

    def __init__(self, size: int = 32, artifacts=None):
        from ..robot.loading import RobotCache

        self.size = size
        self.artifacts = artifacts
        self._tasks: dict = {}
        self.robots = RobotCache()  # the scenes' robots, parsed once per content

    def __len__(self) -> int:
        return len(set(map(id, self._tasks.values())))

    def clear(self) -> None:
        self._tasks.clear()

    def get(self, scene: Scene | str) -> Task:
        if isinstance(scene, Scene):
            check_scene(scene)
            key = ("scene", scene.fingerprint())
            s = scene
        else:
            path = resolve_scene_path(scene)
            try:
                data = path.read_bytes()
            except OSError as e:
                raise PregraspInputError(
                    path, "<file>", f"cannot be read ({e.strerror})", "a scene file"
                ) from None
            key = ("file", str(path.resolve()), hashlib.sha256(data).hexdigest())
            s = None
        if key not in self._tasks:
            skey = key
            if s is None:
                s = load_scene(path, self.robots)
                skey = ("scene", s.fingerprint())
            task = self._tasks.get(skey)  # the same scene met before under its other key
            if task is None:
                while len(self) >= self.size:
                    oldest = next(iter(self._tasks.values()))
                    self._tasks = {k: v for k, v in self._tasks.items() if v is not oldest}
                task = task_for(s, artifacts=self.artifacts)
            self._tasks[key] = self._tasks[skey] = task
        return self._tasks[key]


__all__ = [
    "TASK_TYPES",
    "BookTask",
    "DrillTask",
    "Realisation",
    "StartSet",
    "Task",
    "TaskCache",
    "task_for",
]
