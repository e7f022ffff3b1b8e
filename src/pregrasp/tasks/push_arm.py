"""The pushing arm, planned and checked: every motion from the robot's start to the hand at the grasp.

Along a push path the hand keeps its contact (pregrasp.push.contact) with the pushed face: IK at
every path pose, seeded with the previous solution, joint steps bounded. A configuration is kept
only if the arm is clear in the sphere model (the hand itself is excepted from the table and the
object: its contact pose keeps it 4 mm above the table and pressing 1 mm into the face, which the
exact check of every push segment verifies). Where the side changes, where tracking stalls, or
where a posture would collide, the hand leaves the object: it retreats along a straight line
(back and up), moves freely to the next contact's pre-contact pose, and engages along a straight
line. The move from the robot's start to the first contact and from the last contact to the
pre-grasp pose are free moves too. Every motion is a :class:`Segment`; none is left unplanned.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..cache import remember
from ..chomp.costs import min_self_gap
from ..constants import MAX_JOINT_STEP, PUSH_SPEED
from ..planners.motion import cartesian_path, free_motion, sphere_model_clear
from ..planners.segments import Segment, check_segment
from ..planners.validate import AllowedContact, MotionChecker
from ..push.contact import hand_bodies
from ..push.field import PushPath
from ..push.field import hand_poses as contact_hand_poses
from ..push.planner import ArmFollow, FollowStatus
from ..robot.ik import solve_ik
from ..scene.collision import Box, CollisionWorld

# (back along the push direction, up) m: the ways a hand leaves a face (and comes to it), tried in
# order until the straight line is kinematically feasible and its far end is clear
RETREATS = ((0.04, 0.05), (0.0, 0.08), (0.07, 0.03), (0.02, 0.11), (0.10, 0.06))


@dataclass
class PushArmPlan:
    status: str  # a FollowStatus: "success" or the failing step
    reason: str
    segments: list = field(default_factory=list)
    failed_pose: int = -1  # path pose where it failed (for the lattice's re-plan loop)
    follow: ArmFollow | None = None

    @property
    def success(self) -> bool:
        return self.status == "success"


class PushArmContext:
    """What one pushing arm's planning needs from a book task, built once per task and arm.
    ``arm``: the robot's group that pushes (default the planning arm); another group pushes in the
    scene seen from it (:meth:`~pregrasp.scene.scene.Scene.for_arm`: every other group static,
    the planning arm at its start), checked on the whole robot by its own exact checker. An arm
    can push on the task's lattice only where its hand is the lattice's hand (the same collision
    geometry in its tool frame, as HERB's two BarrettHands): :func:`~pregrasp.push.contact.same_hand`."""

    def __init__(self, task, arm: str | None = None):
        self.task = task
        self.arm = arm or task.scene.arm
        own = self.arm == task.scene.arm
        self.group = "" if own else self.arm  # its segments' group ("": the planning arm)
        scene = task.scene.for_arm(self.arm)
        self.chain = task.free_chain if own else scene.chain()
        self.start_q = scene.start_q  # where this arm is when the plan starts (and ends its push)
        self.checker = (
            task.checker
            if own
            else MotionChecker(scene.robot, self.chain, scene.static_shapes(), scene.obj.parts, scene.q_other)
        )
        self.lattice = task.push.lattice
        self.contact = self.lattice.contact
        hand = hand_bodies(scene.robot, self.chain)
        self.hand_links = {link for link, _, _ in hand}
        self.hand_spheres = np.array(
            [i for i, lk in enumerate(self.chain.sphere_links) if lk in self.hand_links], np.int64
        )
        self.arm_spheres = np.setdiff1d(np.arange(len(self.chain.sphere_names)), self.hand_spheres)
        self.world = scene.arm_world(self.chain)  # scene + static robot, the object not included
        order = self.world.world.shape_order
        # while pushing, the hand's spheres ignore the table (the contact pose keeps it clear)
        ign = self.world.ignore.copy()
        ign[np.ix_(self.hand_spheres, [j for j, n in enumerate(order) if n == "table"])] = True
        self.push_world = dataclasses.replace(self.world, ignore=ign, windows=())
        self.part_dims = [
            (p.name, p.T_object_part, np.array(p.dims)) for p in scene.obj.parts if p.kind == "box"
        ]
        # the lattice's contact links are the planning arm's hand's: this arm's counterparts
        names = dict(
            zip(
                (link for link, _, _ in hand_bodies(scene.robot, task.free_chain)),
                (link for link, _, _ in hand),
                strict=True,
            )
        )
        self.contact_allowed = tuple(names[n] for n in self.contact.contact_links)
        # _fresh_contact's outcomes by their inputs: a push re-planned around an edge the arm
        # could not take, and the next plan of the task, mostly retrace the same contacts
        self.fresh_memo: dict = {}
        self.free_memo: dict = {}  # free_motion's, likewise (re-plans repeat approaches and transfers)
        self.track_memo: dict = {}  # track's
        self.retreat_memo: dict = {}  # the lines out of (and into) contacts (_retreat)

    def check(self, seg: Segment):
        """The exact whole-robot check of one of this arm's segments (the other groups where the
        scene seen from this arm holds them)."""
        return check_segment(self.checker, seg, self.task.T_g, self.chain.fingers)

    def object_boxes(self, T_world_object: np.ndarray) -> list[Box]:
        return [Box(f"object.{n}", T_world_object @ T, d) for n, T, d in self.part_dims]

    def world_with_object(self, T_world_object: np.ndarray):
        return self.world.with_shapes(self.object_boxes(T_world_object), self.task.scene.robot, self.chain)

    def free_motion(self, q_a: np.ndarray, q_b: np.ndarray, T_world_object: np.ndarray, seed: int):
        """This arm's free move from q_a to q_b with the object at T_world_object
        (:func:`~pregrasp.planners.motion.free_motion`). A pure function of these (its RRT's
        budget is counted in work, not time; its seed given), so remembered in ``free_memo``;
        each call gets its own copy of the motion."""
        q_a, q_b = np.asarray(q_a, float), np.asarray(q_b, float)
        return _remembered(
            self.free_memo,
            _key(q_a, q_b, T_world_object, seed),
            lambda: free_motion(self.chain, self.world_with_object(T_world_object), q_a, q_b, seed=seed),
        )

    def track(self, T_world_tool: np.ndarray, q_prev: np.ndarray, T_world_object: np.ndarray):
        """One step of the hand keeping its contact: IK of the tool at T_world_tool from the
        previous configuration (no restarts), kept where no joint moves more than MAX_JOINT_STEP
        and the posture is clear (:meth:`push_clear`) with the object at T_world_object; the
        IKResult, or None. Remembered in ``track_memo`` by its inputs (a re-planned push retraces
        its path's first steps); each call gets its own copy."""
        q_prev = np.asarray(q_prev, float)

        def step():
            r = solve_ik(self.chain, T_world_tool, seed_q=q_prev, restarts=0, max_iters=60)
            ok = r.success and np.abs(r.q - q_prev).max() <= MAX_JOINT_STEP
            return r if ok and self.push_clear(r.q, T_world_object) else None

        return _remembered(self.track_memo, _key(T_world_tool, q_prev, T_world_object), step)

    def push_clear(self, q: np.ndarray, T_world_object: np.ndarray) -> bool:
        """A push configuration is clear: in the sphere model (every sphere against the static
        world, the hand ignoring the table; the arm's, not the hand's, against the object;
        self-collision pairs), or, where that conservative model objects, in the exact whole-robot
        check with the hand's contact allowed (the judge of every segment anyway)."""
        c = self.chain.sphere_centers(q)
        d, _ = self.push_world.sphere_distances(c, self.chain.sphere_radius)
        ok = d.min() >= 0
        if ok and len(self.arm_spheres):
            ob = CollisionWorld(self.object_boxes(T_world_object))
            do, _ = ob.sphere_distances(c[:, self.arm_spheres], self.chain.sphere_radius[self.arm_spheres])
            ok = do.min() >= 0
        if ok and min_self_gap(self.chain, c, threshold=0.0)[0].min() >= 0:
            return True
        rep = self.checker.check(
            np.asarray(q, float)[None],
            object_poses=T_world_object[None],
            allowed=(
                AllowedContact(("object",), "table", 0.002),
                AllowedContact(self.contact_allowed, "object", 0.002),
            ),
        )
        return rep.ok


STANDOFF = 0.015  # m: the hand leaves (and meets) a face horizontally over this distance


@dataclass
class Entry:
    """Where a run of one side begins: the path pose the object is at, the pushing arm (an index
    into the arms followed with), the hand's configuration and tool pose in contact there, the push
    direction, and the tool's line in to it."""

    pose: int
    arm: int
    q: np.ndarray
    T_tool: np.ndarray
    push_dir: np.ndarray
    line: object  # a MotionResult (its q: out from the contact), or None: not yet computed


def _retreat(ctx: PushArmContext, q_contact: np.ndarray, T_tool: np.ndarray, push_dir: np.ndarray, T_obj):
    """:func:`_retreat_search`'s path, remembered in ``ctx.retreat_memo`` by its inputs (the fresh
    contacts' seeded restarts reach the same postures again); each call gets its own copy."""
    return _remembered(
        ctx.retreat_memo,
        _key(np.asarray(q_contact, float), T_tool, np.asarray(push_dir, float), T_obj),
        lambda: _retreat_search(ctx, q_contact, T_tool, push_dir, T_obj),
    )


def _retreat_search(
    ctx: PushArmContext, q_contact: np.ndarray, T_tool: np.ndarray, push_dir: np.ndarray, T_obj
):
    """The tool's path from a contact configuration out to a clear pre/post-contact pose: first
    straight back from the face by STANDOFF at the contact's height (a hand that slid along the
    face on its way in or out would drag the object with it: in physics, a book overhanging the
    table's edge tips), then straight to the first of RETREATS that works; where no such path
    exists (the arm cannot back off horizontally there), the straight lines of RETREATS from the
    contact itself. The path, or the reason none works."""
    world = ctx.world_with_object(T_obj)
    why = ""
    for standoff in (STANDOFF, 0.0):
        q0 = np.asarray(q_contact, float)[None]
        if standoff > 0:
            T1 = T_tool.copy()
            T1[:3, 3] -= standoff * push_dir
            off = cartesian_path(ctx.chain, q_contact, T1)
            if not off.success:
                why = f"backing off the face: {off.reason}"
                continue
            q0 = off.q
        for back, up in RETREATS:
            T = T_tool.copy()
            T[:3, 3] += -max(back, standoff) * push_dir + np.array([0.0, 0.0, up])
            line = cartesian_path(ctx.chain, q0[-1], T)
            if not line.success:
                why = line.reason
                continue
            ok, why = sphere_model_clear(ctx.chain, world, line.q[-1:])
            if not ok:
                continue
            path = np.vstack([q0, line.q[1:]])
            # the whole line on the whole robot, as its retreat (and its engage, the line
            # reversed) segment will be: a line whose end is clear may pass the other arm
            rep = ctx.checker.check(
                path,
                object_poses=np.asarray(T_obj, float)[None],
                allowed=(
                    AllowedContact(("object",), "table", 0.002),
                    AllowedContact(ctx.contact_allowed, "object", 0.002, 0.0, 0.5),
                ),
            )
            if rep.ok:
                line.q = path
                return line, ""
            why = f"the line out of contact: {rep.reason}"
    return None, why


def follow_push(ctxs, path: PushPath, rng: int = 0, order=None) -> tuple[ArmFollow, list[int], dict]:
    """IK for the hand at every path pose (module docstring), by the arms ``ctxs`` (one
    :class:`PushArmContext`, or several in order of preference). A run is one arm's: the arm keeps
    tracking while it can; a new contact (the first, a side switch, a re-placement) is taken by the
    arm of the run before it if it can, else by the first other arm that can (an arm switch).
    Returns the follow result (its ``q`` the pushing arm's configuration at every path pose), the
    path indices where a new contact starts (0, side switches, re-placements, arm switches) and,
    for every new contact i, its :class:`Entry`: the hand of arm ``Entry.arm`` on side
    ``sides[i]`` at pose i - 1 (0 for the first), where the previous run left the object (the
    step from pose i - 1 to i is this run's first). ``order``: the indices of the arms that may
    push, in order of preference (default all, in order)."""
    ctxs = list(ctxs) if isinstance(ctxs, list | tuple) else [ctxs]
    order = list(range(len(ctxs))) if order is None else list(order)
    scene = ctxs[0].task.scene
    T_obj = scene.T_world_object_batch(path.poses)
    q, cur = None, order[0]
    qs, arm_of = [], []
    starts = [0]
    entries: dict[int, Entry] = {}
    switches = set(path.switches.tolist())
    for i, T in enumerate(path.hand_poses):
        seg = int(path.segment[i])
        edge = int(path.edges[max(seg, 0)]) if len(path.edges) else -1

        def failed(status, why, i=i, edge=edge):
            return ArmFollow(status, None, tuple(starts), i, edge, why), starts, entries

        fresh = i == 0 or i in switches
        r = None
        if not fresh:
            ctx = ctxs[cur]
            r = ctx.track(T, q, T_obj[i])
            fresh = r is None
        if fresh:  # a new contact: its posture must also let the hand come in along a straight line
            e = max(i - 1, 0)  # where the contact starts: the object's pose before this step
            side = int(path.sides[i])
            T_e = T if i == 0 else contact_hand_poses(ctxs[0].lattice, path.poses[e][None], [side], scene)[0]
            d = _push_dir(path.poses[e], side, scene.table.T_world_table[:3, :3])
            why = ""
            # each arm's IK seeded with the last pushing posture, whichever arm's: on the paperback
            # (seeds 0-5) 5 plans, against 3 seeding a new arm with nothing or its own last posture
            for k in [cur, *(k for k in order if k != cur)]:
                seed_q = q if q is not None and len(q) == ctxs[k].chain.dof else None
                entry, r, why = _fresh_contact(ctxs[k], k, T_e, T, d, T_obj[e], T_obj[i], e, i, seed_q, rng)
                if entry is not None:
                    break
            if entry is None:
                return failed(FollowStatus.IK_FAILED, why)
            entries[i] = entry
            if i > 0:
                starts.append(i)
            cur = entry.arm
        q = r.q
        qs.append(q)
        arm_of.append(cur)
    done = ArmFollow(FollowStatus.SUCCESS, np.array(qs), tuple(starts[1:]), arms=np.array(arm_of, np.int64))
    return done, starts, entries


MEMO = 4096  # a context's remembered searches of each kind (the oldest forgotten first)


def _key(*parts) -> tuple:
    """A memo key: arrays by their bytes (as float), the rest as they are."""
    return tuple(np.asarray(p, float).tobytes() if isinstance(p, np.ndarray) else p for p in parts)


def _remembered(memo: dict, key: tuple, search):
    """A copy of ``search()``'s outcome (the caller's own: what it changes stays its), from
    ``memo`` when it holds ``key`` (bounded: MEMO entries)."""
    return copy.deepcopy(remember(memo, key, search, MEMO))


def _fresh_contact(ctx, k: int, T_e, T, d, T_obj_e, T_obj_i, e: int, i: int, q_prev, rng: int):
    """Arm ``ctx`` (index k) taking a new contact at path pose e (the hand at T_e, pushing along
    d) and tracking the step to pose i (T): (Entry, the IK result at i, "") or (None, None, why).
    A pure function of its arguments (the IK's restarts are seeded by ``rng + i``), so remembered
    in ``ctx.fresh_memo`` by them; each call gets its own copies of the arrays."""
    return _remembered(
        ctx.fresh_memo,
        _key(T_e, T, d, T_obj_e, T_obj_i, q_prev, k, e, i, rng),
        lambda: _fresh_contact_search(ctx, k, T_e, T, d, T_obj_e, T_obj_i, e, i, q_prev, rng),
    )


def _fresh_contact_search(ctx, k: int, T_e, T, d, T_obj_e, T_obj_i, e: int, i: int, q_prev, rng: int):
    """:func:`_fresh_contact`'s search, uncached."""
    lines: dict = {}  # each accepted posture's line in (kept for the engage)

    def accept_fresh(qq):
        if not ctx.push_clear(qq, T_obj_e):
            return False
        line = _retreat(ctx, qq, T_e, d, T_obj_e)[0]
        lines[qq.tobytes()] = line
        return line is not None

    r = solve_ik(
        ctx.chain,
        T_e,
        seed_q=q_prev,
        restarts=30,
        rng=rng + i,
        max_iters=100,
        candidates=4,
        accept=accept_fresh,
    )
    if not r.success:
        return (
            None,
            None,
            (
                f"no collision-free IK for the pushing hand at path pose {e} "
                f"(residual {r.position_error * 100:.1f} cm)"
            ),
        )
    entry = Entry(e, k, r.q, T_e, d, lines.get(r.q.tobytes()))
    if i == 0:
        return entry, r, ""
    r = ctx.track(T, r.q, T_obj_i)
    if r is None:
        return None, None, f"the hand cannot push from path pose {e} to {i} from a fresh contact"
    return entry, r, ""


def plan_push_arm(
    ctxs, path: PushPath, q_start: np.ndarray, q_end: np.ndarray, rng: int = 0, order=None
) -> PushArmPlan:
    """Every motion of the pushing arms ``ctxs`` (:func:`follow_push`) through the push, as
    segments, each labelled with its arm's group; or the first step that fails. The first arm
    goes from ``q_start`` to ``q_end`` (for a plan: the planning arm, from the robot's start to the
    pre-grasp configuration); every other arm starts and ends where the scene holds it (its
    ``start_q``). One arm moves at a time, and every arm but the moving one is where it started:
    an arm that hands the push over to another first returns to its start (a ``return`` segment),
    so that each segment's exact check (the other arms at their starts) is the whole robot's.
    ``order``: which arms may push (:func:`follow_push`)."""
    ctxs = list(ctxs) if isinstance(ctxs, list | tuple) else [ctxs]
    if not np.allclose(q_start, ctxs[0].start_q):  # the other arms' checks hold the first at its start
        ctxs, order = ctxs[:1], [0]
    follow, starts, entries = follow_push(ctxs, path, rng, order)
    if follow.status != "success":
        return PushArmPlan(follow.status, follow.reason, failed_pose=follow.failed_pose, follow=follow)
    m = _ArmMotions(ctxs, path, follow, q_start)
    bounds = starts + [len(path.poses)]
    for r, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
        failed = m.run(r, a, b, entries[a], rng)
        if failed is not None:
            return failed
    last = len(path.poses) - 1
    if m.active:  # another arm pushed last: it returns to its start before the first arm moves on
        failed = m.hand_back(m.active, last, rng + 98, last)
        if failed is not None:
            return failed
    label = "transfer" if m.moved[0] else "approach"
    failed = m.free(0, q_end, last, label, rng + 99, "move to the pre-grasp pose", last)
    return failed if failed is not None else PushArmPlan(FollowStatus.SUCCESS, "", m.segments, follow=follow)


class _ArmMotions:
    """The pushing arms' segments of one push path as :func:`plan_push_arm` builds them: where
    each arm is, which have moved, which pushed last; each step appends its segments or returns
    the failed plan."""

    def __init__(self, ctxs, path: PushPath, follow, q_start: np.ndarray):
        self.ctxs, self.path, self.follow = ctxs, path, follow
        self.scene = ctxs[0].task.scene
        self.T_obj = self.scene.T_world_object_batch(path.poses)
        self.segments: list[Segment] = []
        self.homes = [np.asarray(q_start, float), *(c.start_q for c in ctxs[1:])]
        self.at = list(self.homes)  # where each arm is
        self.moved = [False] * len(ctxs)
        self.active = None  # the arm that pushed last
        self.on_table = AllowedContact(("object",), "table", 0.002)

    def _failed(self, status, reason: str, failed_pose: int) -> PushArmPlan:
        return PushArmPlan(status, reason, failed_pose=failed_pose, follow=self.follow)

    def free(self, k: int, q_to, pose: int, label: str, seed: int, what: str, failed_pose: int):
        """A free move of arm k to q_to, the object at path pose ``pose``: None, or the failed
        plan (``what`` the move, in its reason)."""
        ctx = self.ctxs[k]
        T = self.T_obj[pose]
        move = ctx.free_motion(self.at[k], q_to, T, seed)
        if not move.success:
            return self._failed(move.status, f"{what}: {move.reason}", failed_pose)
        self.segments.append(
            Segment(
                label,
                move.q,
                "static",
                T[None],
                (self.on_table,),
                info={"planner": move.planner},
                group=ctx.group,
            )
        )
        self.at[k], self.moved[k] = np.asarray(q_to, float), True
        return None

    def hand_back(self, k: int, pose: int, seed: int, failed_pose: int):
        """Arm k, which pushed last, back to its start before another arm moves."""
        what = f"{self.ctxs[k].arm} returning to its start"
        return self.free(k, self.homes[k], pose, "return", seed, what, failed_pose)

    def run(self, r: int, a: int, b: int, en, rng: int):
        """Push run ``r`` over path poses [a, b) by the entry's arm: a hand-over first where
        another arm pushed last, the approach (or transfer) and engage, the push, the retreat."""
        path, T_obj, Q = self.path, self.T_obj, self.follow.q
        side = int(path.sides[a if a < len(path.sides) else -1])
        k, e = en.arm, en.pose
        ctx = self.ctxs[k]
        touch = AllowedContact(ctx.contact_allowed, "object", 0.002)
        if self.active is not None and self.active != k:  # the arm that pushed hands over: back to its start
            failed = self.hand_back(self.active, e, rng + 50 + r, a)
            if failed is not None:
                return failed
        # the run's contact poses: from where the object is (pose a - 1 after a previous run) to b - 1
        idx = np.arange(e, b)
        q_run = np.vstack([en.q[None], Q[a:b]]) if a > 0 else Q[idx]
        if len(idx) == 1:  # a lone contact: nothing is pushed from here
            idx, q_run = np.repeat(idx, 2), np.repeat(q_run, 2, axis=0)
        # pre-contact: back and up from the first contact of the run, reached by a straight line
        # (the one its posture was accepted with)
        line, why = (
            (en.line, "") if en.line is not None else _retreat(ctx, en.q, en.T_tool, en.push_dir, T_obj[e])
        )
        if line is None:
            return self._failed(FollowStatus.IK_FAILED, f"engaging contact at path pose {e}: {why}", a)
        engage = line.q[::-1]
        what = "transfer" if self.moved[k] else "approach"
        failed = self.free(k, engage[0], e, what, rng + r, f"{what} to path pose {e}", a)
        if failed is not None:
            return failed
        self.segments.append(
            Segment(
                "engage",
                engage,
                "static",
                T_obj[e][None],
                (self.on_table, _window(touch, 0.5, 1.0)),
                info={"side": side},
                min_duration=max(0.3, _tool_length(ctx.chain, engage) / PUSH_SPEED),
                group=ctx.group,
            )
        )
        self.segments.append(
            Segment(
                "push",
                q_run,
                "pushed",
                T_obj[idx],
                (self.on_table, touch),
                info={"side": side, "path_poses": [e, int(b - 1)], "table_poses": path.poses[idx].tolist()},
                group=ctx.group,
            )
        )
        last = b - 1
        d_last = _push_dir(path.poses[last], side, self.scene.table.T_world_table[:3, :3])
        out, why = _retreat(ctx, q_run[-1], path.hand_poses[last], d_last, T_obj[last])
        if out is None:
            return self._failed(FollowStatus.IK_FAILED, f"leaving contact at path pose {last}: {why}", last)
        self.segments.append(
            Segment(
                "retreat",
                out.q,
                "static",
                T_obj[last][None],
                (self.on_table, _window(touch, 0.0, 0.5)),
                info={"side": side},
                group=ctx.group,
            )
        )
        self.at[k], self.active = out.q[-1], k
        return None


def _tool_length(chain, q: np.ndarray) -> float:
    """How far the tool moves along a motion (m, the sum of its waypoints' steps)."""
    p = chain.tool_pose(q)[:, :3, 3]
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def _window(a: AllowedContact, first: float, last: float) -> AllowedContact:
    return AllowedContact(a.a, a.b, a.depth, first, last)


def _push_dir(pose: np.ndarray, side: int, R_world_table: np.ndarray | None = None) -> np.ndarray:
    """The push direction of ``side`` at a table pose, in world axes."""
    from ..push.mechanics import SIDE_DIRECTIONS

    d = SIDE_DIRECTIONS[side]
    c, s = np.cos(pose[2]), np.sin(pose[2])
    v = np.array([c * d[0] - s * d[1], s * d[0] + c * d[1], 0.0])
    return v if R_world_table is None else R_world_table @ v
