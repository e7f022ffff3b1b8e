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

from dataclasses import dataclass, field

import numpy as np

from ..chomp.costs import min_self_gap
from ..constants import MAX_JOINT_STEP, PUSH_SPEED
from ..planners.motion import cartesian_path, free_motion, sphere_model_clear
from ..planners.segments import Segment
from ..planners.validate import AllowedContact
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
    """What the pushing arm's planning needs from a book task, built once per task."""

    def __init__(self, task):
        self.task = task
        scene = task.scene
        self.chain = task.free_chain
        self.lattice = task.push.lattice
        self.contact = self.lattice.contact
        self.hand_links = {link for link, _, _ in hand_bodies(scene.robot, self.chain)}
        self.hand_spheres = np.array(
            [i for i, lk in enumerate(self.chain.sphere_links) if lk in self.hand_links], np.int64
        )
        self.arm_spheres = np.setdiff1d(np.arange(len(self.chain.sphere_names)), self.hand_spheres)
        self.world = scene.arm_world(self.chain)  # scene + static robot, the object not included
        order = self.world.world.shape_order
        # while pushing, the hand's spheres ignore the table (the contact pose keeps it clear)
        ign = self.world.ignore.copy()
        ign[np.ix_(self.hand_spheres, [j for j, n in enumerate(order) if n == "table"])] = True
        self.push_world = type(self.world)(self.world.world, ign, (), self.world.exact_below)
        self.part_dims = [
            (p.name, p.T_object_part, np.array(p.dims)) for p in scene.obj.parts if p.kind == "box"
        ]
        self.contact_allowed = tuple(self.contact.contact_links)

    def object_boxes(self, T_world_object: np.ndarray) -> list[Box]:
        return [Box(f"object.{n}", T_world_object @ T, d) for n, T, d in self.part_dims]

    def world_with_object(self, T_world_object: np.ndarray):
        return self.world.with_shapes(self.object_boxes(T_world_object), self.task.scene.robot, self.chain)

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
        rep = self.task.checker.check(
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
    """Where a run of one side begins: the path pose the object is at, the hand's configuration
    and tool pose in contact there, the push direction, and the tool's line in to it."""

    pose: int
    q: np.ndarray
    T_tool: np.ndarray
    push_dir: np.ndarray
    line: object  # a MotionResult (its q: out from the contact), or None: not yet computed


def _retreat(ctx: PushArmContext, q_contact: np.ndarray, T_tool: np.ndarray, push_dir: np.ndarray, T_obj):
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
            if ok:
                line.q = np.vstack([q0, line.q[1:]])
                return line, ""
    return None, why


def follow_push(ctx: PushArmContext, path: PushPath, rng: int = 0) -> tuple[ArmFollow, list[int], dict]:
    """IK for the hand at every path pose (module docstring). Returns the follow result, the path
    indices where a new contact starts (0, side switches, re-placements) and, for every new contact
    i, its :class:`Entry`: the hand on side ``sides[i]`` at pose i - 1 (0 for the first), where
    the previous run left the object (the step from pose i - 1 to i is this run's first)."""
    chain, scene = ctx.chain, ctx.task.scene
    T_obj = scene.T_world_object_batch(path.poses)
    q = None
    qs = []
    starts = [0]
    entries: dict[int, Entry] = {}
    switches = set(path.switches.tolist())
    for i, T in enumerate(path.hand_poses):
        seg = int(path.segment[i])
        edge = int(path.edges[max(seg, 0)]) if len(path.edges) else -1

        def accept(qq, i=i):
            return ctx.push_clear(qq, T_obj[i])

        def failed(status, why, i=i, edge=edge):
            return ArmFollow(status, None, tuple(starts), i, edge, why), starts, entries

        fresh = i == 0 or i in switches
        r = None
        if not fresh:
            r = solve_ik(chain, T, seed_q=q, restarts=0, rng=rng, max_iters=60)
            if not r.success or np.abs(r.q - q).max() > MAX_JOINT_STEP or not accept(r.q):
                r, fresh = None, True
        if fresh:  # a new contact: its posture must also let the hand come in along a straight line
            e = max(i - 1, 0)  # where the contact starts: the object's pose before this step
            side = int(path.sides[i])
            T_e = T if i == 0 else contact_hand_poses(ctx.lattice, path.poses[e][None], [side], scene)[0]
            d = _push_dir(path.poses[e], side, scene.table.T_world_table[:3, :3])

            lines: dict = {}  # each accepted posture's line in (kept for the engage)

            def accept_fresh(qq, e=e, T_e=T_e, d=d, lines=lines):
                if not ctx.push_clear(qq, T_obj[e]):
                    return False
                line = _retreat(ctx, qq, T_e, d, T_obj[e])[0]
                lines[qq.tobytes()] = line
                return line is not None

            r = solve_ik(
                chain,
                T_e,
                seed_q=q,
                restarts=30,
                rng=rng + i,
                max_iters=100,
                candidates=4,
                accept=accept_fresh,
            )
            if not r.success:
                return failed(
                    FollowStatus.IK_FAILED,
                    f"no collision-free IK for the pushing hand at path pose {e} "
                    f"(residual {r.position_error * 100:.1f} cm)",
                )
            entries[i] = Entry(e, r.q, T_e, d, lines.get(r.q.tobytes()))
            if i > 0:  # from the entry, the hand tracks the step to pose i
                r = solve_ik(chain, T, seed_q=r.q, restarts=0, rng=rng, max_iters=60)
                if not r.success or np.abs(r.q - entries[i].q).max() > MAX_JOINT_STEP or not accept(r.q):
                    return failed(
                        FollowStatus.IK_FAILED,
                        f"the hand cannot push from path pose {e} to {i} from a fresh contact",
                    )
                starts.append(i)
        q = r.q
        qs.append(q)
    return ArmFollow(FollowStatus.SUCCESS, np.array(qs), tuple(starts[1:])), starts, entries


def plan_push_arm(
    ctx: PushArmContext, path: PushPath, q_start: np.ndarray, q_pregrasp: np.ndarray, rng: int = 0
) -> PushArmPlan:
    """Every motion from ``q_start`` through the push to ``q_pregrasp`` (the pre-grasp
    configuration), as segments; or the first step that fails."""
    scene = ctx.task.scene
    chain = ctx.chain
    follow, starts, entries = follow_push(ctx, path, rng)
    if follow.status != "success":
        return PushArmPlan(follow.status, follow.reason, failed_pose=follow.failed_pose, follow=follow)
    Q = follow.q
    T_obj = scene.T_world_object_batch(path.poses)
    bounds = starts + [len(path.poses)]
    segments: list[Segment] = []
    q_prev = np.asarray(q_start, float)
    on_table = AllowedContact(("object",), "table", 0.002)
    touch = AllowedContact(ctx.contact_allowed, "object", 0.002)
    for r, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
        side = int(path.sides[a if a < len(path.sides) else -1])
        en = entries[a]
        e = en.pose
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
            return PushArmPlan(
                FollowStatus.IK_FAILED,
                f"engaging contact at path pose {e}: {why}",
                failed_pose=a,
                follow=follow,
            )
        engage = line.q[::-1]
        world = ctx.world_with_object(T_obj[e])
        move = free_motion(chain, world, q_prev, engage[0], seed=rng + r)
        if not move.success:
            what = "approach" if r == 0 else "transfer"
            return PushArmPlan(
                move.status, f"{what} to path pose {e}: {move.reason}", failed_pose=a, follow=follow
            )
        segments.append(
            Segment(
                "approach" if r == 0 else "transfer",
                move.q,
                "static",
                T_obj[e][None],
                (on_table,),
                info={"planner": move.planner},
            )
        )
        segments.append(
            Segment(
                "engage",
                engage,
                "static",
                T_obj[e][None],
                (on_table, _window(touch, 0.5, 1.0)),
                info={"side": side},
                min_duration=max(0.3, _tool_length(chain, engage) / PUSH_SPEED),
            )
        )
        poses = T_obj[idx]
        segments.append(
            Segment(
                "push",
                q_run,
                "pushed",
                poses,
                (on_table, touch),
                info={
                    "side": side,
                    "path_poses": [e, int(b - 1)],
                    "table_poses": path.poses[idx].tolist(),
                },
            )
        )
        last = b - 1
        d_last = _push_dir(path.poses[last], side, scene.table.T_world_table[:3, :3])
        out, why = _retreat(ctx, q_run[-1], path.hand_poses[last], d_last, T_obj[last])
        if out is None:
            return PushArmPlan(
                FollowStatus.IK_FAILED,
                f"leaving contact at path pose {last}: {why}",
                failed_pose=last,
                follow=follow,
            )
        segments.append(
            Segment(
                "retreat",
                out.q,
                "static",
                T_obj[last][None],
                (on_table, _window(touch, 0.0, 0.5)),
                info={"side": side},
            )
        )
        q_prev = out.q[-1]
    world = ctx.world_with_object(T_obj[-1])
    move = free_motion(chain, world, q_prev, q_pregrasp, seed=rng + 99)
    if not move.success:
        return PushArmPlan(
            move.status,
            f"move to the pre-grasp pose: {move.reason}",
            failed_pose=len(path.poses) - 1,
            follow=follow,
        )
    segments.append(
        Segment("transfer", move.q, "static", T_obj[-1][None], (on_table,), info={"planner": move.planner})
    )
    return PushArmPlan(FollowStatus.SUCCESS, "", segments, follow=follow)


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
