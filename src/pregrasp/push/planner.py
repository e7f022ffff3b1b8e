"""Push planning for a scene: the cost field from the object's start, paths to any pose, and the
arm that follows them (with the paper's loop: an IK failure removes the offending lattice edge and
the search runs again). Failures are answers: every call returns a status and a reason."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from ..scene.scene import Scene
from .contact import pushing_groups
from .field import CostField, PushPath, validate_path
from .lattice import PushLattice, PushOptions, build_lattice


class PushStatus(StrEnum):
    """How a push request ended (equal to its string)."""

    SUCCESS = "success"
    TARGET_UNREACHABLE = "target_unreachable"
    TARGET_OFF_TABLE = "target_off_table"
    ARM_FOLLOW_FAILED = "arm_follow_failed"
    START_IN_COLLISION = "start_in_collision"  # the cost field's: no push leaves the start
    ENCLOSED = "enclosed"


class FollowStatus(StrEnum):
    """How the pushing arm's following of a path ended."""

    SUCCESS = "success"
    IK_FAILED = "ik_failed"
    JOINT_JUMP = "joint_jump"
    IN_COLLISION = "in_collision"
    NO_PATH = "no_path"


PUSH_STATUSES = tuple(s.value for s in PushStatus)


@dataclass
class ArmFollow:
    """The pushing arm along a path: one configuration per path pose, or the failing segment."""

    status: str  # a FollowStatus
    q: np.ndarray | None  # (M, D)
    replacements: tuple[int, ...] = ()  # poses where the hand leaves and is placed anew
    failed_pose: int = -1
    failed_edge: int = -1
    reason: str = ""
    arms: np.ndarray | None = None  # (M,) which pushing arm holds each pose (an index), when several


@dataclass
class PushResult:
    status: str  # a PushStatus
    reason: str
    path: PushPath | None = None
    arm: ArmFollow | None = None
    field: CostField | None = None
    replans: int = 0

    @property
    def success(self) -> bool:
        return self.status == "success"


REPLANS = 20  # default re-plans without the failing edges (a task's facts may say more)


class PushPlanner:
    """The push planner of one scene. The lattice depends only on the scene and is built once;
    :meth:`plan` never changes it (re-plans work on copies without the failing edges)."""

    def __init__(
        self,
        scene: Scene,
        options: PushOptions | None = None,
        lattice: PushLattice | None = None,
        arm_aware: bool = True,
        cache=None,
        arms: tuple[str, ...] | None = None,
    ):
        """``cache``: an :class:`~pregrasp.cache.ArtifactCache` holding the lattice and the cost
        field from the object's start by their content (built once per scene and options).
        ``arms``: the robot groups that may push (default: every group with the scene arm's hand,
        :func:`~pregrasp.push.contact.pushing_groups`); with ``arm_aware`` a hand placement counts
        where any of them reaches it."""
        self.scene = scene
        self.options = options or PushOptions()
        self.cache = cache
        self.arms = tuple(arms) if arms else pushing_groups(scene.robot, scene.arm)

        def chains() -> list:  # the pushing arms, placed: only where a lattice is built
            return [scene.for_arm(a).chain() for a in self.arms] if arm_aware else []

        self.lattice_key = None
        self.artifact_keys: list[str] = []  # the cache keys this planner's artefacts are stored by
        if lattice is None and cache is not None:
            self.lattice_key = _lattice_key(cache, scene, self.options, self.arms if arm_aware else ())
            lattice = cache.get_or_build(
                "lattice",
                self.lattice_key,
                lambda: build_lattice(scene, self.options, chains()),
                fits=lambda L: isinstance(L, PushLattice) and L.consistent(),
            )
            self.artifact_keys.append(self.lattice_key)
        self.lattice = lattice if lattice is not None else build_lattice(scene, self.options, chains())
        self._fields: dict = {}

    def cost_field(
        self, start=None, lattice: PushLattice | None = None, banned=()
    ) -> tuple[CostField | None, str, str]:
        """u_R* from ``start`` (default: the scene's object start pose, exactly), over ``lattice``
        (default: the planner's), with a status and reason. ``banned``: connector targets not to use."""
        start = self.scene.obj.start if start is None else np.asarray(start, float)
        L = self.lattice if lattice is None else lattice
        key = (tuple(np.round(start, 12)), id(L), len(L.removed), tuple(sorted(banned, key=str)))
        if key not in self._fields:
            if L is not self.lattice:  # a re-plan's lattice: no need to keep its fields
                self._fields = {k: v for k, v in self._fields.items() if k[1] == id(self.lattice)}
            if self.lattice_key is not None and L is self.lattice and not banned:  # the cached field
                fkey = self.cache.key("cost_field", self.lattice_key, key[0])
                if fkey not in self.artifact_keys:
                    self.artifact_keys.append(fkey)
                f = self.cache.get_or_build(
                    "cost_field",
                    fkey,
                    lambda: CostField.from_start(L, start, self.scene, banned).extended(),
                    fits=lambda f: isinstance(f, CostField) and f.fits(L),
                ).attach(L, self.scene)
            else:
                f = CostField.from_start(L, start, self.scene, banned)
            self._fields[key] = (L, f)
        f = self._fields[key][1]
        if not f.connectors:
            where = np.round(start, 3).tolist()
            if not _start_free(L, self.scene, start):
                return (
                    f,
                    PushStatus.START_IN_COLLISION,
                    f"no push leaves the start pose {where}: the object there is against an obstacle "
                    "or off the table's stable region (within the lattice's clearance)",
                )
            return (
                f,
                PushStatus.ENCLOSED,
                f"no push leaves the start pose {where}: the object is clear there, but no push of any "
                "side leaves it (enclosed, within the lattice's and the hand's clearance)",
            )
        if not f.reachable_any:
            return f, PushStatus.ENCLOSED, "no push primitive leaves the start pose: the object is enclosed"
        return f, PushStatus.SUCCESS, ""

    def plan(self, target, max_replans: int = REPLANS, follow=None, start=None) -> PushResult:
        """A push path from the object's start (or ``start``, table frame) to exactly ``target``, right in
        continuous terms (:func:`~pregrasp.push.field.validate_path`), and, given ``follow(path)
        -> ArmFollow`` (a task's pushing arm: :meth:`pregrasp.tasks.BookTask.follow_push`), the
        arm that follows it. Edges the continuous check or the arm cannot take are removed and the
        search runs again (the paper's loop)."""
        target = np.asarray(target, float)
        if not np.all(np.isfinite(target)) or target.shape != (3,):
            return PushResult(
                PushStatus.TARGET_UNREACHABLE, f"target {target.tolist()} is not a finite (x, y, theta)"
            )
        if not self.scene.table.contains_xy(target[:2]):
            return PushResult(
                PushStatus.TARGET_OFF_TABLE,
                f"target ({target[0]:.3f}, {target[1]:.3f}) m lies off the "
                f"{self.scene.table.size[0]:g} x {self.scene.table.size[1]:g} m table top",
            )
        L, banned, replans = self.lattice, set(), 0
        while True:
            field, status, reason = self.cost_field(start, lattice=L, banned=banned)
            if status != "success":
                return PushResult(status, reason, field=field, replans=replans)
            path = field.path_to(target, self.scene)
            if path is None:
                return PushResult(
                    "target_unreachable",
                    f"no push path reaches {np.round(target, 3).tolist()} (no reachable lattice pose "
                    "connects to it)",
                    field=field,
                    replans=replans,
                )
            ok, why, bad_pose = validate_path(path, self.scene, L)
            arm = None
            if ok and follow is not None:
                arm = follow(path)
                if arm.status != "success":
                    bad_pose, why = arm.failed_pose, arm.reason
            if ok and (arm is None or arm.status == "success"):
                return PushResult(PushStatus.SUCCESS, "", path, arm, field, replans)
            if replans >= max_replans:
                status = PushStatus.ARM_FOLLOW_FAILED if arm is not None else PushStatus.TARGET_UNREACHABLE
                return PushResult(
                    status, f"{why}; gave up after {replans} re-plans", path, arm, field, replans
                )
            # the paper's loop: drop the edge that failed -- and every other edge that needs the same
            # hand placement, so one re-plan does not rediscover the same failure
            seg = int(path.segment[max(bad_pose, 0)])
            edge = int(path.edges[max(seg, 0)]) if len(path.edges) else -1
            if edge < 0:  # a connector failed: a start connector is banned, an end one cannot be
                if seg <= 0 and field.start_pose is not None:
                    # the start connector failed: at its first pose the hand cannot take that side
                    # at the start at all (ban the side); later, ban the lattice pose it reaches
                    if bad_pose <= 0:
                        banned.add(("side", int(path.sides[0])))
                    else:
                        last = int(np.flatnonzero(path.segment <= 0)[-1])
                        banned.add(int(L.nearest_node(path.poses[last])[0]))
                    replans += 1
                    continue
                status = PushStatus.ARM_FOLLOW_FAILED if arm is not None else PushStatus.TARGET_UNREACHABLE
                return PushResult(status, f"{why} (on the final connector)", path, arm, field, replans)
            bad = np.union1d(L.edges_through(path.poses[bad_pose], int(path.sides[bad_pose])), [edge])
            L = L.without_edges(bad)
            replans += 1


def _lattice_key(cache, scene: Scene, options: PushOptions, arms: tuple[str, ...]) -> str:
    """The lattice's content address: the scene (robot included), the options, the arms whose
    reach shapes it (none: reach ignored), and the package's source."""
    from ..cache import code_digest

    return cache.key("lattice", scene.fingerprint(), options, list(arms), code_digest())


def _start_free(L: PushLattice, scene: Scene, start) -> bool:
    from .field import object_checks

    checks = object_checks(L, scene)
    return (
        checks.stable(np.asarray(start, float)[None])
        and checks.clearance(np.asarray(start, float)[None], below=0.0)[0] >= 0
    )
