"""Pregrasp tasks: one scene's robot, object, start set, reconfiguration model and goal.

``task_for(scene)`` builds the task of a scene's object type (:data:`TASK_TYPES`); a
:class:`TaskCache` holds tasks by the scene's content, for callers that plan one scene many times.
"""

from __future__ import annotations

import hashlib

from ..errors import PregraspInputError
from ..planners.result import StageError
from ..push.contact import pushing_groups
from ..scene.scene import Scene, check_scene, load_scene, resolve_scene_path
from .base import Realisation, Task, arms_reason
from .book import BookTask, StartSet
from .drill import DrillTask
from .facts import load_facts
from .goals import out_of_reach
from .grasps import task_grasps

TASK_TYPES = {"book": BookTask, "drill": DrillTask}  # object type -> task type


def task_for(scene: Scene, **kw) -> Task:
    """The task of a scene's object type (PregraspInputError naming object.type if there is none).

    The arm that grasps: the scene's ``robot.arm``, or, where the task facts' ``grasp.arms`` is
    "every" and that arm's task has no goal (StageError) or a start set no plan can use (its
    certified :meth:`~Task.infeasibility`), the first other arm with the same hand
    (:func:`~pregrasp.push.contact.pushing_groups`: HERB's left arm), in the robot's order, whose
    task has both; the arm starts where the scene holds it (:meth:`Scene.for_arm`). An arm whose
    goal is beyond its reach (:func:`~pregrasp.tasks.goals.out_of_reach`) is refused before its
    task is built. ``Task.arms_tried`` lists every arm considered, and why each refused one was;
    a task's infeasibility claim holds only where every other arm's refusal is certified too."""
    kind = scene.obj.kind
    if kind not in TASK_TYPES:
        raise PregraspInputError(
            scene.source, "object.type", f"is {kind!r}", "one of " + ", ".join(TASK_TYPES)
        )
    cls = TASK_TYPES[kind]
    facts = kw.pop("facts", None) or load_facts(kind)
    arms = pushing_groups(scene.robot, scene.arm) if facts.grasping_arms == "every" else (scene.arm,)
    tried: list[dict] = []
    fallback, first_error = None, None
    for arm in arms:
        s = scene.for_arm(arm)
        if arm != scene.arm:
            grasps = task_grasps(s, s.chain(), facts)
            claim = out_of_reach(s, s.chain(), grasps)
            if claim is not None:
                tried.append(_arm(arm, True, claim["reason"]))
                continue
        try:
            task = cls(s, facts=facts, **kw)
        except StageError as e:
            tried.append(_arm(arm, e.evidence is not None, e.reason))
            first_error = first_error or e
            continue
        claim = task.infeasibility()
        if claim is None:
            return _grasping_arm(task, [*tried, _arm(arm, False, "", chosen=True)])
        tried.append(_arm(arm, True, claim["reason"]))
        fallback = fallback or task
    if fallback is not None:  # its own claim, holding where every other arm's refusal is certified
        for t in tried:
            t["chosen"] = t["arm"] == fallback.scene.arm
        return _grasping_arm(fallback, tried)
    if len(tried) == 1:
        raise first_error
    reason = "no arm has a goal: " + arms_reason(tried)
    certified = all(t["certified"] for t in tried)
    raise StageError(
        first_error.stage,
        reason,
        {**first_error.evidence, "reason": reason, "arms": tried} if certified else None,
    )


def _arm(arm: str, certified: bool, reason: str, chosen: bool = False) -> dict:
    """One arm considered for the grasp: whether chosen, and for one refused, why and whether the
    refusal is a claim about the model (certified) or a search's outcome."""
    return {"arm": arm, "chosen": chosen, "certified": certified, "reason": reason}


def _grasping_arm(task: Task, tried: list[dict]) -> Task:
    """``task`` (and its views) with the arms considered (:func:`task_for`)."""
    if len(tried) > 1:
        for v in task.views:
            v.arms_tried = tried
    return task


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
