"""The book task (paper Sec. VI-A): a book flat on the table, pushed to a pose where its spine
overhangs a table edge, grasped there and carried to its goal (a shelf slot, or a pose).

Reconfiguration model: planar pushing (:mod:`pregrasp.push`): u_R* is the length of the shortest
push path on the lattice (the cost field), a pose is realised by that push and the pushing arm
that follows it (:mod:`pregrasp.tasks.push_arm`). The start set S is the paper's: the spine
parallel to a table edge and overhanging it (:class:`StartSet`).
"""

from __future__ import annotations

import time
import zlib
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..cache import storable
from ..chomp import PlanarFieldStartCost
from ..chomp.constraints import TableEdge, TableEdgeConstraint, table_edges
from ..chomp.start_costs import EdgeSlideWall
from ..errors import PregraspInputError
from ..geometry import rotation_log
from ..planners.result import Stage, StageError
from ..planners.segments import Segment
from ..push.field import START_REACH, PushPath, classify_target, object_checks
from ..push.lattice import WristReach
from ..push.planner import ArmFollow, PushPlanner, PushStatus
from ..robot.ik import solve_ik
from .base import Realisation, Task, arms_reason
from .grasps import overhang_band


@storable
@dataclass
class StartSet:
    """S of (5) as the paper's book experiment defines it (Sec. VI-A): the book flat on the table, its spine
    parallel to a table edge and overhanging it by one of the task's overhangs
    (:meth:`BookTask.overhang_levels`: the band's, every ``overhang_step``), at the poses along the edges
    (every start-set step, the centre of mass at least the stability margin inside the top) where the book
    is the push's clearance from every obstacle (a push ends there) and the arm has a collision-free grasp
    from which the book can be lifted straight up: the union over the task's grasp set (:mod:`.grasps`;
    every grasp with a goal) and the edges. ``poses`` (M, 3) table frame, ``edge`` (M,) index into
    ``edges``, ``overhang`` (M,) each pose's overhang, ``grasp`` (M,) its grasp's index in the set, ``q``
    (M, D) the grasp configurations (each one the hand can come onto along its approach axis:
    :meth:`Task.approachable`); ``sampled`` counts the (edge pose, grasp) pairs tried; ``refused`` (K, 3)
    the pairs left out, ``refused_edge`` (K,) their edges, ``refused_grasp`` (K,) their grasps and
    ``refused_by`` (K,) why, an index into :data:`REFUSALS`."""

    edges: list
    poses: np.ndarray
    edge: np.ndarray
    overhang: np.ndarray
    grasp: np.ndarray
    q: np.ndarray
    sampled: int
    refused: np.ndarray
    refused_edge: np.ndarray
    refused_grasp: np.ndarray
    refused_by: np.ndarray

    # why an edge pose is not in S; the first CERTIFIED are properties of the model (the pose
    # cannot be in S at all), the rest the outcome of a search (a grasp may exist that it missed)
    REFUSALS = ("stability", "obstacle", "reach", "overhang_band", "grasp_ik", "lift", "approach")
    CERTIFIED = 4  # REFUSALS[:CERTIFIED] prove a pose is not in S

    @classmethod
    def build(cls, task) -> StartSet:
        """S over every grasp of ``task``'s set that has a goal (:attr:`Task.views`), each grasp's
        poses at its own overhang band's levels."""
        scene, f = task.scene, task.facts
        edges = table_edges(scene.table.size)
        half_w = 0.5 * scene.obj.footprint[1]
        checks = object_checks(task.push.lattice, scene)
        # a pose of S is where a push ends: at least the push's clearance from every obstacle (its
        # path is validated so, to its end: a pose nearer one is reached by no push)
        clear = task.push.lattice.options.clearance
        reach = WristReach.of(task.chain)
        out = {
            k: []
            for k in ("poses", "edge", "overhang", "grasp", "q", "refused", "refused_edge", "refused_by")
        }
        out["refused_grasp"] = []
        sampled = 0

        def refuse(p, e_i, g, why):
            out["refused"].append(p)
            out["refused_edge"].append(e_i)
            out["refused_grasp"].append(g)
            out["refused_by"].append(cls.REFUSALS.index(why))

        for view in task.views:
            gi = view.grasp.index
            tried = 0  # this grasp's edge poses so far
            lo_band, hi_band = view.overhang_band()
            for e_i, e in enumerate(edges):
                lo, hi = e.lo + f.stability_margin, e.hi - f.stability_margin
                for o in view.overhang_levels():
                    q_prev = None
                    for s_ in np.arange(lo, hi + 1e-9, f.start_step):
                        p = e.pose_at(s_, o, half_w)
                        sampled += 1
                        tried += 1
                        if lo_band > hi_band:  # no overhang lets the hand close and the book stay
                            refuse(p, e_i, gi, "overhang_band")
                            continue
                        stable = checks.stable(p[None])
                        if not stable or checks.clearance(p[None], below=clear)[0] < clear:
                            refuse(p, e_i, gi, "obstacle" if stable else "stability")
                            q_prev = None
                            continue
                        T = view.grasp_pose(p)
                        if reach is not None and not reach.necessary(T):
                            refuse(p, e_i, gi, "reach")
                            q_prev = None
                            continue
                        q, why = cls._grasp_ik(view, T, q_prev, tried)
                        if q is None:
                            refuse(p, e_i, gi, why)
                            q_prev = None
                            continue
                        out["poses"].append(p)
                        out["edge"].append(e_i)
                        out["overhang"].append(o)
                        out["grasp"].append(gi)
                        out["q"].append(q)
                        q_prev = q
        D = task.chain.dof
        i64 = np.int64
        return cls(
            edges,
            np.array(out["poses"]).reshape(-1, 3),
            np.array(out["edge"], i64),
            np.array(out["overhang"], float),
            np.array(out["grasp"], i64),
            np.array(out["q"]).reshape(-1, D),
            sampled,
            np.array(out["refused"]).reshape(-1, 3),
            np.array(out["refused_edge"], i64),
            np.array(out["refused_grasp"], i64),
            np.array(out["refused_by"], i64),
        )

    @staticmethod
    def _grasp_ik(view, T: np.ndarray, q_prev, count: int) -> tuple[np.ndarray | None, str]:
        """The grasp configuration of S at tool pose ``T`` on the goal's IK branch: IK from the
        placement's configuration and from the neighbour's along the edge (``q_prev``;
        :meth:`Task.ik_toward_goal`), or, where neither converges, from 12 random restarts (seeded
        by the grasp's own pose count ``count``: a grasp's poses are the same whatever other grasps
        the set holds), the nearest the goal of up to 4; of these the nearest the goal that lifts
        clear and onto which the hand can come along its approach axis (:meth:`Task.approachable`:
        a start the grasp's approach line cannot reach is no grasp; on generated scenes such starts
        were up to 97 % of S, and CHOMP's transports from them failed at the grasp). (None,
        "grasp_ik", "lift" or "approach") if none converges, lifts or can be approached."""
        found = view.ik_toward_goal(T, () if q_prev is None else (q_prev,))
        if not found:
            r = solve_ik(
                view.chain,
                T,
                restarts=12,
                rng=count,
                accept=partial(view.clear, fraction=0.0),
                candidates=4,
                prefer=lambda q: -float(np.linalg.norm(q - view.goal_q)),
            )
            found = [r.q] if r.success else []
        if not found:
            return None, "grasp_ik"
        lifts = [q for q in found if view.liftable(q)]
        if not lifts:
            return None, "lift"
        q = next((q for q in lifts if view.approachable(q)), None)
        return (q, "") if q is not None else (None, "approach")

    def fits(self, task) -> bool:
        """Whether a stored start set has the shapes ``task`` needs (:mod:`pregrasp.cache`)."""
        M = len(self.poses) if isinstance(self.poses, np.ndarray) else -1
        return (
            isinstance(self, StartSet)
            and np.shape(self.poses) == (M, 3)
            and np.shape(self.edge) == (M,)
            and np.shape(self.overhang) == (M,)
            and np.shape(self.grasp) == (M,)
            and np.shape(self.q) == (M, task.chain.dof)
            and all(isinstance(e, TableEdge) for e in self.edges)
            and (M == 0 or 0 <= self.edge.min() and self.edge.max() < len(self.edges))
            and np.shape(self.refused) == (len(self.refused_by), 3)
            and np.shape(self.refused_edge) == (len(self.refused_by),)
            and np.shape(self.refused_grasp) == (len(self.refused_by),)
            and set(np.unique(self.grasp).tolist()) <= {v.grasp.index for v in task.views}
            and (not len(self.refused_by) or self.refused_by.max() < len(self.REFUSALS))
        )

    def evidence(self, start, nearest: int = 5) -> dict:
        """Why S is what it is: the edge poses tried, how many each reason refused, and the
        ``nearest`` refused poses to ``start`` (table frame) with their reasons."""
        counts = {w: int((self.refused_by == i).sum()) for i, w in enumerate(self.REFUSALS)}
        d = np.hypot(*(self.refused[:, :2] - np.asarray(start)[:2]).T) if len(self.refused) else np.zeros(0)
        near = [
            {
                "pose": np.round(self.refused[i], 4).tolist(),
                "edge": self.edges[int(self.refused_edge[i])].name,
                "grasp": int(self.refused_grasp[i]),
                "refused_by": self.REFUSALS[int(self.refused_by[i])],
            }
            for i in np.argsort(d, kind="stable")[:nearest]
        ]
        return {"sampled": self.sampled, "in_S": len(self.poses), "refused": counts, "nearest_refused": near}

    @property
    def certainly_empty(self) -> bool:
        """S is empty, and every edge pose was refused by a property of the model (not by a
        search that may have missed a grasp)."""
        return not len(self.poses) and bool(np.all(self.refused_by < self.CERTIFIED))

    def held_by(self, grasp: int | None) -> np.ndarray:
        """Which of S's poses are held by grasp ``grasp`` (every one, if None), (M,) bool."""
        return np.ones(len(self.poses), bool) if grasp is None else self.grasp == grasp

    def node_mask(self, L, grasp: int | None = None) -> np.ndarray:
        """The lattice poses nearest to S's poses (those of grasp ``grasp``, if given), (nx, ny, K)."""
        mask = np.zeros(L.n_nodes, bool)
        for p in self.poses[self.held_by(grasp)]:
            n, ok = L.nearest_node(p)
            mask[n] |= ok
        return mask.reshape(L.nx, L.ny, L.K)

    def nearest(self, planar, grasp: int | None = None) -> int:
        """The pose of S (held by grasp ``grasp``, if given) nearest a planar pose (table frame; a
        quarter turn counts as 10 cm): its edge and overhang are the ones a start there is
        constrained to."""
        d = np.hypot(*(self.poses[:, :2] - np.asarray(planar)[:2]).T)
        dth = np.abs((self.poses[:, 2] - planar[2] + np.pi) % (2 * np.pi) - np.pi)
        score = np.where(self.held_by(grasp), d + 0.1 * dth / (np.pi / 2), np.inf)
        return int(np.argmin(score))

    def stretch(
        self, edge: int, overhang: float | None = None, grasp: int | None = None
    ) -> tuple[float, float]:
        """The positions along edge ``edge`` S covers (its reachable poses' extreme slides), at
        ``overhang`` (any, if None), held by grasp ``grasp`` (any, if None)."""
        e = self.edges[edge]
        on = (self.edge == edge) & self.held_by(grasp)
        if overhang is not None:
            on &= np.abs(self.overhang - overhang) < 1e-9
        s = self.poses[on, :2] @ e.tangent
        return (float(s.min()), float(s.max())) if len(s) else (e.lo, e.hi)


class BookTask(Task):
    """The book task of one scene (module docstring): the push planner and its cost field u_R*,
    the start set S, and the shared parts of :class:`~pregrasp.tasks.base.Task`."""

    kind = "book"
    start_rule = "table_edge"
    model = "push"

    def __init__(self, scene, facts=None, goal_seed: int = 0, artifacts=None):
        if scene.obj.kind != "book":
            raise PregraspInputError(
                scene.source, "object.type", f"is {scene.obj.kind!r}", "a book for the book task"
            )
        self._memo: dict = {}  # shared by the views: the pregrasp pose, the pushing arms' contexts
        self._band = None  # overhang_band, computed on first use (S's build uses it)
        self._claim: list = []  # infeasibility, once computed: [evidence or None]
        super().__init__(scene, facts, goal_seed, artifacts)

    def build_reconfiguration(self) -> None:
        t0 = time.perf_counter()
        self.push = PushPlanner(self.scene, cache=self.artifacts, arms=self.pushing_groups())
        t1 = time.perf_counter()
        self.field, status, reason = self.push.cost_field()
        self.timings["lattice_s"] = t1 - t0
        self.timings["cost_field_s"] = time.perf_counter() - t1
        if status != "success":
            evidence = None
            if status == PushStatus.ENCLOSED:  # a claim about the model: no push leaves the start
                evidence = {
                    "claim": "no push leaves the start",
                    "stage": str(Stage.PUSH_LATTICE),
                    "reason": reason,
                    "resolution": {**self._lattice_resolution(), "connector_reach_m": START_REACH},
                    "start": np.round(self.scene.obj.start, 4).tolist(),
                    "tried": "on each of the 4 sides, a constant-twist push to every free lattice pose "
                    "ahead within connector_reach_m: none is in the side's motion cone with the book and "
                    "the hand clear",
                }
            raise StageError(Stage.PUSH_LATTICE, reason, evidence)

    def _hold(self, grasp) -> None:
        super()._hold(grasp)
        self._band = None  # the overhang band is the grasp's (its fingers)

    def build_start_set(self) -> None:
        # S of (5), the paper's start set: edge poses with a clear, liftable grasp (StartSet); work
        # done once per scene, facts and code where the task has an artefact cache
        if self.artifacts is not None and self.push.lattice_key is not None:
            key = self.artifacts.key("start_set", self.push.lattice_key, self.facts)
            self.start_set = self.artifacts.get_or_build(
                "start_set", key, lambda: StartSet.build(self), fits=lambda s: StartSet.fits(s, self)
            )
            self.artifact_keys = [*self.push.artifact_keys, key]
        else:
            self.start_set = StartSet.build(self)
        # S's lattice poses of any grasp (the infeasibility claim's) and of each view's own: a run
        # holds one grasp, its start cost counts only the poses of S a push reaches that this grasp
        # holds; elsewhere its extension pulls the start back toward them (the full field still
        # gives the push paths)
        self.graspable_any = self.start_set.node_mask(self.push.lattice)
        for v in self.views:
            v.start_set, v.graspable_any = self.start_set, self.graspable_any
            v.graspable = self.start_set.node_mask(self.push.lattice, v.grasp.index)
            v.start_field = self.field.restricted(v.graspable)

    # -- the start -------------------------------------------------------------------------------
    def edge_constraint(self, planar) -> TableEdgeConstraint:
        """The start-set constraint (TableEdgeConstraint) on the edge and at the overhang of the
        pose of S nearest a start pose (:meth:`StartSet.nearest`)."""
        S = self.start_set
        i = S.nearest(planar, self.grasp.index)
        return TableEdgeConstraint(
            self.scene.table.T_world_table,
            self.T_g,
            edge=S.edges[int(S.edge[i])],
            overhang=float(S.overhang[i]),
            half_width=0.5 * self.scene.obj.footprint[1],
        )

    def start_set_problem(self, xi0: np.ndarray, reconfigure: bool):
        # the start on S: the edge and overhang of the seed's start, its stretch held by a wall
        # (both are fixed within a run: crossing a corner would turn the book a quarter turn at once)
        con = self.edge_constraint(self.object_pose_of(xi0[0]))
        lo, hi = self.start_set.stretch(self.start_set.edges.index(con.edge), con.overhang, self.grasp.index)
        field = (
            PlanarFieldStartCost(self.start_field.with_curvature, self.scene.table.T_world_table, self.T_g)
            if reconfigure
            else None
        )
        return [con], EdgeSlideWall(con, lo, hi, base=field)

    def start(self, seed: int) -> np.ndarray | None:
        """A start configuration sampled uniformly on S (in arc length over its reachable parts:
        the poses along the table's edges with a clear, liftable grasp, every start-set step), with
        that grasp: seeds take S's poses in one random order per scene, each pose first with its
        grasp nearest the goal (:meth:`seed_order`), each (pose, grasp) once before any repeats (a
        repeated one's seed is bent: :func:`pregrasp.algorithms.sampled_seed`)."""
        i = self.start_index(seed)
        return None if i is None else self.start_set.q[i]

    def start_index(self, seed: int) -> int | None:
        """The index in S of the pose run ``seed`` starts from (:meth:`start`), None if S is empty:
        :meth:`seed_order`'s ``seed``-th, cycling."""
        order = self.seed_order()
        return None if not len(order) else int(order[seed % len(order)])

    def goal_distance(self) -> np.ndarray:
        """(M,): each start configuration of S's joint-space distance to its own grasp's goal
        configuration (the placement's IK branch: a start near it need not cross the shoulder or
        the elbow to get there). Remembered."""
        if "goal_distance" not in self._memo:
            S, goal = self.start_set, {v.grasp.index: v.goal_q for v in self.views}
            self._memo["goal_distance"] = np.array(
                [float(np.linalg.norm(q - goal[int(g)])) for q, g in zip(S.q, S.grasp, strict=True)]
            )
        return self._memo["goal_distance"]

    def turned(self) -> np.ndarray:
        """(M,) bool: whether each start of S holds the book turned over, which ranks the grasps of
        one pose of S before their goal distance (plain first). A turned grasp's transport must turn the
        book a half turn about its spine on the way to the slot; measured, its transports cost
        more (book_01: 8.2 against 5.8) and CHOMP's fail more often (the book benchmark at
        0cd95fd, where the grasp nearest its goal came first and was turned on every shelf scene:
        Pre-Grasp 47 % against 56 %), so it is taken after the plain ones. (Every start of S can
        be approached: :meth:`StartSet.build`.)"""
        return np.array([self.view(int(g)).grasp.turned for g in self.start_set.grasp], bool)

    def seed_order(self) -> np.ndarray:
        """S's indices in the order the seeds take them: its distinct poses in one random order per
        scene, first each with the grasp whose start lies nearest its goal (:meth:`goal_distance`:
        the goal's IK branch first), then each with the next nearest, and so on; every (pose,
        grasp) of S once before any repeats. Where a pose has several grasps, those that hold the
        book as the goal does, not turned over, come first (:meth:`turned`). Remembered."""
        if "seed_order" not in self._memo:
            S = self.start_set
            if not len(S.q):
                self._memo["seed_order"] = np.zeros(0, np.int64)
                return self._memo["seed_order"]
            # the distinct poses numbered in S's order (one grasp: S's own order, as before the set)
            _, first, pose_of = np.unique(
                np.round(S.poses, 6), axis=0, return_index=True, return_inverse=True
            )
            rank = np.empty(len(first), np.int64)
            rank[np.argsort(first, kind="stable")] = np.arange(len(first))
            pose_of = rank[pose_of.reshape(-1)]
            d = self.goal_distance()
            turned = self.turned()
            per_pose = [
                sorted(np.flatnonzero(pose_of == k), key=lambda i: (turned[i], d[i]))
                for k in range(pose_of.max() + 1)
            ]
            perm = np.random.default_rng(zlib.crc32(self.scene.name.encode())).permutation(len(per_pose))
            depth = max(len(x) for x in per_pose)
            order = [per_pose[k][r] for r in range(depth) for k in perm if r < len(per_pose[k])]
            self._memo["seed_order"] = np.array(order, np.int64)
        return self._memo["seed_order"]

    def start_grasp(self, seed: int) -> int:
        i = self.start_index(seed)
        return self.grasp.index if i is None else int(self.start_set.grasp[i])

    def pregrasp_grasp(self) -> int:
        i = self.pregrasp_index()
        return self.grasp.index if i is None else int(self.start_set.grasp[i])

    def pregrasp_index(self) -> int | None:
        """The index in S of the Pre-Grasp pose (:meth:`pregrasp_pose`), None if no push reaches S."""
        self.pregrasp_pose()
        return self._memo["pregrasp_index"]

    def start_count(self) -> int:
        return len(self.start_set.q)

    def pregrasp_pose(self):
        """argmin u_R* over S (5): the poses of S (every grasp's) in increasing u_R* (the field's
        value; among the grasps of one pose, as :meth:`seed_order` ranks them), the
        first a push reaches exactly; its grasp configuration (of the grasp :meth:`pregrasp_grasp`
        names). Remembered, for every view."""
        if "pregrasp_index" not in self._memo:
            S = self.start_set
            self._memo["pregrasp_index"] = None
            u = np.array([self.field(*p)[0] if self.field.is_reachable(p) else np.inf for p in S.poses])
            # by u_R*, then (a pose several grasps hold) as seed_order ranks its grasps
            if len(self.views) > 1:
                ranked = np.lexsort((self.goal_distance(), self.turned(), u))
            else:
                ranked = np.argsort(u, kind="stable")
            for i in ranked:
                if not np.isfinite(u[i]):
                    break
                if self.push_to(S.poses[i]).success:
                    self._memo["pregrasp_index"] = int(i)
                    break
        i = self._memo["pregrasp_index"]
        return (None, None) if i is None else (self.start_set.poses[i], self.start_set.q[i])

    @property
    def overhang(self) -> float:
        """The preferred overhang of the spine beyond the edge: the facts' overhang, moved into the
        band (:meth:`overhang_band`) where it lies outside it (a narrow book holds less overhang)."""
        lo, hi = self.overhang_band()
        return float(np.clip(self.facts.overhang, lo, hi)) if lo <= hi else float(self.facts.overhang)

    def overhang_levels(self) -> list[float]:
        """The overhangs S holds: the preferred one (:attr:`overhang`) first, then the band's every
        facts' ``overhang_step`` from its low end, but those within half a step of the preferred
        (none where the step is 0 or the band empty)."""
        lo, hi = self.overhang_band()
        step = self.facts.overhang_step
        levels = [self.overhang]
        if step > 0 and lo <= hi:
            levels += [
                round(float(o), 6)
                for o in np.arange(lo, hi + 1e-9, step)
                if abs(o - self.overhang) >= step / 2
            ]
        return levels

    def overhang_band(self) -> tuple[float, float]:
        """(lo, hi): the overhangs at which the book can be in S, held by this task's grasp
        (:func:`~pregrasp.tasks.grasps.overhang_band`: ``lo`` from the hand clearing the table at
        the grasp and up the smallest lift, ``hi`` from the book's centre of mass the stability
        margin inside the edge); the grasp set's where it computed it. Remembered."""
        if self._band is None:
            band = self.grasp.band
            if band is None:
                f = self.facts
                band = overhang_band(self.scene, self.free_chain, self.T_g, f.stability_margin, f.lifts[-1])
            self._band = (float(band[0]), float(band[1]))
        return self._band

    def _lattice_resolution(self) -> dict:
        """The resolution a claim about the push lattice holds at."""
        opts = self.push.lattice.options
        return {
            "lattice_cell_m": opts.resolution,
            "lattice_heading_rad": 2 * np.pi / opts.headings,
            "lattice_clearance_m": opts.clearance,  # the pushed book keeps this far from obstacles
        }

    def infeasibility(self) -> dict | None:
        """The evidence that no plan grasping the book on S exists in this task's model, at the
        resolution it holds at (S's step along the edges, the lattice's cell and heading steps), or
        None where there is none (a plan may then exist even when none is found):

        - "S is empty": every edge pose was refused by a property of the model (stability, an
          obstacle or the shelf, the arm's reach: :attr:`StartSet.certainly_empty`); a pose that
          only the grasp's IK search or its lift refused is no proof, and then there is no claim.
        - "no push reaches S": no pose of S has a push-reachable lattice pose (the single-source
          search over the whole lattice is exhaustive at its resolution); the push-reachable
          region is given.

        Where other arms were considered for the grasp (:attr:`Task.arms_tried`), the claim holds
        only when each one's refusal is certified too (then ``arms`` lists them); else None.

        Computed once per task (every plan of it asks)."""
        if not self._claim:
            self._claim.append(self._infeasibility())
        claim = self._claim[0]
        others = [a for a in self.arms_tried if a["arm"] != self.scene.arm]
        if claim is None or not others:
            return claim
        if not all(a["certified"] for a in others):
            return None
        return {**claim, "reason": f"{claim['reason']}; {arms_reason(others)}", "arms": self.arms_tried}

    def _infeasibility(self) -> dict | None:
        S, L = self.start_set, self.push.lattice
        resolution = {
            "start_step_m": self.facts.start_step,
            "grasp_depth_step_m": self.facts.depth_step,  # the grasps moved out from the spine
            **self._lattice_resolution(),
        }
        if not len(S.poses):
            if not S.certainly_empty:
                return None
            ev = S.evidence(self.scene.obj.start)
            ev["overhang_band_m"] = list(self.overhang_band())
            ev["grasps"] = [
                {**v.grasp.to_dict(), "overhang_band_m": list(v.overhang_band())} for v in self.views
            ]
            ev["grasps_without_goal"] = list(self.grasp_refused)
            why = ", ".join(f"{n} by {w}" for w, n in ev["refused"].items() if n)
            bands = [g["overhang_band_m"] for g in ev["grasps"]]
            if all(lo > hi for lo, hi in bands):  # the reason says why: the hand against the book
                lo, hi = min(b[0] for b in bands), max(b[1] for b in bands)
                f = self.facts
                clears = (
                    f"from {lo * 100:.1f} cm of overhang on"
                    if np.isfinite(lo)
                    else "at no overhang up to the book's whole width"
                )
                why += (
                    f"; no grasp's overhang band holds a pose: the hand clears the table {clears}, "
                    f"and the centre of mass "
                    f"{f.stability_margin * 100:g} cm inside the edge allows at most "
                    f"{hi * 100:.1f} cm"
                )
                if f.depth_step > 0 and f.depth_max > 0:
                    why += (
                        f", and no grasp moved out from the spine (every {f.depth_step * 100:g} cm "
                        f"up to {f.depth_max * 100:g} cm) has a band that holds one with every "
                        f"finger at least {f.bite * 100:g} cm onto the book"
                    )
            return {
                "claim": "S is empty",
                "stage": str(Stage.GRASP),
                "reason": f"S is empty: every one of the {S.sampled} edge poses (every "
                f"{self.facts.start_step * 100:g} cm along the table's edges, for each of the "
                f"{len(self.views)} grasps of the set) was refused ({why})",
                "resolution": resolution,
                **ev,
            }
        reach = np.isfinite(self.field.dist)
        if (reach & self.graspable_any).any():
            return None
        xy = L.node_pose(np.flatnonzero(reach.reshape(-1)))[:, :2]
        gap = float(np.min(np.linalg.norm(S.poses[:, None, :2] - xy[None], axis=2))) if len(xy) else None
        return {
            "claim": "no push reaches S",
            "stage": str(Stage.PUSH_LATTICE),
            "reason": f"no push reaches S: none of its {len(S.poses)} poses has a push-reachable lattice "
            f"pose ({len(xy)} lattice poses are push-reachable from the start"
            + (f", the nearest {gap * 100:.1f} cm from S)" if gap is not None else ")"),
            "resolution": resolution,
            "S_poses": len(S.poses),
            "push_reachable_poses": int(reach.sum()),
            "push_reachable_xy_bounds": np.round([*xy.min(0), *xy.max(0)], 4).tolist() if len(xy) else None,
            "nearest_gap_m": gap,
        }

    # -- the reconfiguration: a push ---------------------------------------------------------------
    def push_to(self, pose, follow=None):
        """The push from the book's start pose to exactly ``pose`` (a PushResult)."""
        return self.push.plan(np.asarray(pose, float), self.facts.replans, follow=follow)

    def reconfiguration(self, pose):
        """(u_R* (m), push path): the push path that ends exactly at ``pose`` and its length;
        (inf, None) if none does."""
        r = self.push_to(pose)
        return (r.path.cost, r.path) if r.success else (np.inf, None)

    def unreachable(self, pose) -> tuple[Stage, str, dict]:
        """Why no push reaches ``pose`` (stage, reason, failure)."""
        pr = self.push_to(pose)
        why = classify_target(self.push.lattice, self.scene, pose)
        return (
            Stage.PUSH_LATTICE,
            f"no push reaches o_tau = {np.round(pose, 3).tolist()} ({why}): {pr.reason}; "
            "and no nearby graspable lattice pose works",
            {"segment": "push", "target": why},
        )

    def snap_candidates(self, pose) -> list:
        """The graspable lattice poses a push reaches nearest to ``pose`` (at most the facts' snap
        reach and one heading away), nearest first (at most 6)."""
        L = self.push.lattice
        res_, dth = L.options.resolution, 2 * np.pi / L.K
        w = int(np.ceil(self.facts.snap_reach / res_))
        ix0, iy0 = int(round((pose[0] - L.x0) / res_)), int(round((pose[1] - L.y0) / res_))
        kf = pose[2] / dth
        cands = []
        for ix in range(max(0, ix0 - w), min(L.nx, ix0 + w + 1)):
            for iy in range(max(0, iy0 - w), min(L.ny, iy0 + w + 1)):
                for k in {int(np.floor(kf)) % L.K, int(np.ceil(kf)) % L.K}:
                    if self.graspable[ix, iy, k] and np.isfinite(self.field.dist[ix, iy, k]):
                        p = L.node_pose(int(L.node(ix, iy, k)))
                        gap = np.hypot(*(p[:2] - pose[:2])) + 0.1 * abs(
                            (p[2] - pose[2] + np.pi) % (2 * np.pi) - np.pi
                        )
                        cands.append((gap, tuple(p)))
        return [np.array(p) for _, p in sorted(cands)[:6]]

    def pushing_groups(self) -> tuple[str, ...]:
        """The robot groups that may push: the planning arm first, then, as the facts'
        ``pushing_arms`` allow, every other group of the robot whose hand is the planning arm's
        (:func:`~pregrasp.push.contact.pushing_groups`: HERB's left arm). The push lattice counts
        a hand placement any of them reaches."""
        from ..push.contact import pushing_groups

        if self.facts.pushing_arms != "every":
            return (self.scene.arm,)
        return pushing_groups(self.scene.robot, self.scene.arm)

    def pushers(self) -> list:
        """The pushing arms' planning contexts (:class:`~pregrasp.tasks.push_arm.PushArmContext`),
        in :meth:`pushing_groups`' order. Built on first use."""
        if "pushers" not in self._memo:
            from .push_arm import PushArmContext

            self._memo["pushers"] = [PushArmContext(self, g) for g in self.pushing_groups()]
        return self._memo["pushers"]

    def groups(self) -> dict:
        return {**{c.group: (c.chain, c.start_q) for c in self.pushers()}, **self.hand_group()}

    def push_arm(self):
        """The planning arm's pushing context (built on first use)."""
        return self.pushers()[0]

    def check_group(self, seg: Segment):
        """A pushing arm's segment by its own arm's checker; a segment that holds the book by this
        task's grasp (the pushing arms' contexts are the views' shared ones)."""
        if seg.object_mode != "held" and (self.hand is None or seg.group != self.hand.name):
            for c in self.pushers():
                if c.group == seg.group:
                    return c.check(seg)
        return self.check(seg)

    def push_end_matches(self, push_end, q_grasp: np.ndarray) -> tuple[bool, float, float]:
        """Whether the push's last pose (table frame) is where the grasp at q_grasp holds the book
        (forward kinematics: FK(q) T_g), within the facts' end tolerance; (ok, m, rad)."""
        T_held = self.free_chain.tool_pose(q_grasp)[0] @ self.T_g
        T_end = self.scene.T_world_object(push_end)
        dp = float(np.linalg.norm(T_held[:3, 3] - T_end[:3, 3]))
        da = float(np.linalg.norm(rotation_log(T_end[:3, :3].T @ T_held[:3, :3])))
        tol = self.facts.end_tolerance
        return dp <= tol[0] and da <= tol[1], dp, da

    def follow_push(self, path: PushPath, rng: int = 0) -> ArmFollow:
        """The pushing arms' IK along a push path, every posture clear of the scene and the book
        (:func:`pregrasp.tasks.push_arm.follow_push`: the follow plans use, without the transfers
        between runs): the planning arm, or where it cannot, another (:meth:`pushers`)."""
        from .push_arm import follow_push

        return follow_push(self.pushers(), path, rng)[0]

    def push_with_arm(self, pose, q_start, q_pregrasp, rng: int = 0, start=None, arms=None):
        """The push from the book's start pose (or ``start``, table frame) to exactly ``pose`` and
        the pushing arms that follow it, the first from ``q_start`` to ``q_pregrasp``, every arm
        segment checked exactly by its own arm's checker (the push re-planned where no arm can
        follow): (PushResult, PushArmPlan or None, failure dict). Each pushing arm alone is tried
        first (:meth:`pushers`' order), then the push shared between them, an arm handing over
        where the one before cannot go on; where none can, the first arm's failure re-plans the
        push (the lattice's loop), so that every path the first arm alone is given is tried.
        ``arms``: the groups that may push, the first the one that moves from ``q_start`` to
        ``q_pregrasp`` (default every pusher, the planning arm first)."""
        from .push_arm import plan_push_arm

        ctxs = self.pushers()
        if arms is not None:
            by_name = {c.arm: c for c in ctxs}
            ctxs = [by_name[a] for a in arms if a in by_name]
        by_group = {c.group: c for c in ctxs}
        tries = [[k] for k in range(len(ctxs))] + ([list(range(len(ctxs)))] if len(ctxs) > 1 else [])
        box: dict = {}

        def attempt(path: PushPath, order) -> tuple:
            plan_ = plan_push_arm(ctxs, path, q_start, q_pregrasp, rng=rng, order=order)
            failure = {"segment": "push"}
            if plan_.success:  # exact checks of every pushing-arm segment
                for seg in plan_.segments:
                    rep = by_group[seg.group].check(seg)
                    if not rep.ok:
                        a = seg.info.get("path_poses", [len(path.poses) - 1])[0]
                        plan_.status, plan_.reason = "in_collision", f"{seg.label}: {rep.reason}"
                        plan_.failed_pose = int(a)
                        failure = {"segment": seg.label, **(rep.violation.to_dict() if rep.violation else {})}
                        break
            return plan_, failure

        def follow(path: PushPath) -> ArmFollow:
            first = None
            for order in tries:
                plan_, failure = attempt(path, order)
                if plan_.success:
                    box["plan"], box["failure"] = plan_, failure
                    return plan_.follow
                # the first arm's own failure re-plans the push: the paths tried are the ones the
                # first arm alone would be given, each of which another arm may also follow
                first = first or (plan_, failure)
            box["plan"], box["failure"] = first
            plan_ = first[0]
            return ArmFollow(plan_.status, None, (), max(plan_.failed_pose, 0), -1, plan_.reason)

        pr = self.push.plan(np.asarray(pose, float), self.facts.replans, follow=follow, start=start)
        return pr, box.get("plan"), box.get("failure", {"segment": "push"})

    def realise(self, pose, xi: np.ndarray, res) -> Realisation:
        """The grasp approach onto the spine at o_tau (ending at xi[0]) and, before it, the pushing
        arm following a push to exactly o_tau (re-planned where the arm cannot follow), every
        segment checked exactly."""
        grasp, why, failure = self.grasp_segment(xi[0], pose)
        if grasp is None:
            return Realisation(stage=Stage.GRASP, reason=why, failure=failure)
        pr, arm, failure = self.push_with_arm(pose, self.scene.start_q, grasp.q[0], rng=res.seed)
        if not pr.success or arm is None or not arm.success:
            why = pr.reason if arm is None or arm.success else arm.reason
            if arm is not None and not arm.success and pr.replans:  # the last path an arm followed
                why += f"; the push planner gave up after {pr.replans} re-plans without the failing edges"
            return Realisation(
                path=pr.path,
                stage=Stage.ARM_FOLLOW,
                reason=f"pushing arm: {why}",
                failure=failure,
            )
        ok, dp, da = self.push_end_matches(pr.path.poses[-1], xi[0])
        if not ok:
            return Realisation(
                path=pr.path,
                stage=Stage.VALIDATION,
                reason=f"the push ends {dp * 1000:.1f} mm and {np.degrees(da):.2f} deg from the grasp's "
                "object pose",
                failure={"segment": "push"},
            )
        # the push the arm follows may differ from the first one found (re-plans): its length counts
        return Realisation(
            [*arm.segments, grasp], float(pr.path.cost), pr.path, extra={"arm_q": arm.follow.q}
        )
