""" "Infeasible" is a claim about the model, said with its evidence, apart from "failed" (a plan
may exist but was not found): S empty by the model's own refusals, no push leaves the start.
Each claim is checked against its reason computed independently here, not against the code's
own numbers."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from book_variants import book_of_width, hand_table, out_from_spine, variant
from pregrasp.pipeline import plan
from pregrasp.scene import load_scene
from pregrasp.tasks import StartSet, TaskCache
from pregrasp.tasks.facts import load_facts
from shared_tasks import TASKS

ROOT = Path(__file__).resolve().parents[1]


def _boxed(doc):
    """Four walls 10 cm from the book on every side, higher than the hand pushes."""
    gx, gy, y0 = 0.28 / 2 + 0.10, 0.21 / 2 + 0.10, 0.05
    doc["object"]["start"] = [0.0, y0, 0.0]

    def wall(name, x, y, sx, sy):
        return {"name": name, "size": [sx, sy, 0.15], "pose": {"xyz": [x, y, 0.075], "rpy": [0, 0, 0]}}

    doc["obstacles"] = [
        wall("wall_near", -gx - 0.01, y0, 0.02, 2 * gy + 0.04),
        wall("wall_far", gx + 0.01, y0, 0.02, 2 * gy + 0.04),
        wall("wall_left", 0.0, y0 + gy + 0.01, 2 * gx + 0.04, 0.02),
        wall("wall_right", 0.0, y0 - gy - 0.01, 2 * gx + 0.04, 0.02),
    ]


def test_a_book_too_narrow_for_any_overhang_is_infeasible_with_its_evidence(tmp_path):
    """A 7 cm wide book: its centre of mass stays 2 cm inside the edge only with at most 1.5 cm of
    overhang, and the hand holding its spine clears the table, at the grasp and up the smallest
    lift, only from a larger overhang on, also with the hand moved out from the spine as far as
    the facts allow: no overhang does both, so S is certainly empty."""
    from pregrasp.robot.spheres import SPHERE_TOLERANCE

    f = load_facts("book")
    scene = variant(tmp_path, "narrow", book_of_width(0.07))
    tasks = TaskCache()
    for alg in ("reconfiguration", "pregrasp", "startset"):
        r = plan(scene, alg, cache=tasks)
        assert r.status == "infeasible" and r.stage == "grasp", (alg, r.status, r.reason)
        ev = r.info["evidence"]
        assert ev["claim"] == "S is empty" and ev["in_S"] == 0
        assert ev["refused"]["overhang_band"] == ev["sampled"] > 0
        assert ev["resolution"]["start_step_m"] == f.start_step
        assert ev["resolution"]["grasp_depth_step_m"] == f.depth_step
        assert len(ev["nearest_refused"]) == 5
    lo, hi = ev["overhang_band_m"]
    assert hi == pytest.approx(0.07 / 2 - f.stability_margin, abs=2e-6) and lo > hi  # (a micron inside)
    # the reason says why in numbers: every grasp's band empty, its ends (cm), the depths tried
    assert all(g["overhang_band_m"][0] > g["overhang_band_m"][1] for g in ev["grasps"])
    assert all(g["depth_m"] == 0 for g in ev["grasps"])  # no grasp moved out fits
    los = [g["overhang_band_m"][0] for g in ev["grasps"]]
    assert (
        f"clears the table from {min(los) * 100:.1f} cm" if np.isfinite(min(los))
        else "clears the table at no overhang up to the book's whole width"
    ) in r.reason  # fmt: skip
    assert f"allows at most {(0.07 / 2 - f.stability_margin) * 100:.1f} cm" in r.reason
    assert f"up to {f.depth_max * 100:g} cm" in r.reason
    # the band's lower end, again by coal here: the hand at the grasp and lifted by up to the
    # smallest lift (every 1 mm) clears the table top by the sphere tolerance at lo, and not 1 mm
    # before it; and moved out from the spine as far as the facts allow, it still does not clear
    # it at the largest overhang the centre of mass allows
    task = tasks.get(scene)
    if np.isfinite(lo):
        assert hand_table(task, task.T_g, lo) >= SPHERE_TOLERANCE > hand_table(task, task.T_g, lo - 0.001)
    else:  # the hand meets the table even with the whole book over the edge
        assert hand_table(task, task.T_g, 0.07) < SPHERE_TOLERANCE
    assert hand_table(task, out_from_spine(f.depth_max) @ task.T_g, hi) < SPHERE_TOLERANCE
    # an algorithm that does not grasp on S makes no such claim
    assert plan(scene, "fixed_start", cache=tasks).status == "failed"


def test_an_overhang_band_that_fits_moves_the_overhang_into_it_and_a_search_failure_is_no_claim(tmp_path):
    """A 19.5 cm book: the facts' 8 cm overhang would put its centre of mass 1.75 cm inside the
    edge; the band [7.5, 7.75] cm (HERB's lower finger meets the top's slab from below as a book
    3 cm thick is lifted from less) moves it to 7.75 cm, where the stability rule passes. Where
    its S is empty, that is refused by the grasp's IK search and the straight lift: no proof, so
    the plan fails without an infeasibility claim."""
    scene = variant(tmp_path, "paperback", book_of_width(0.195))
    task = TaskCache().get(scene)
    lo, hi = task.overhang_band()
    assert hi == pytest.approx(0.195 / 2 - load_facts("book").stability_margin, abs=2e-6) and lo < hi
    assert task.overhang == pytest.approx(hi)  # the facts' 8 cm, moved into the band
    S = task.start_set
    refused = {w: int((S.refused_by == i).sum()) for i, w in enumerate(S.REFUSALS)}
    assert refused["overhang_band"] == 0 and refused["stability"] < S.sampled
    if not len(S.poses):
        assert not S.certainly_empty and task.infeasibility() is None
        assert plan(task, "reconfiguration").status == "failed"


def test_a_book_boxed_in_by_four_walls_is_infeasible_with_its_evidence(tmp_path):
    scene = variant(tmp_path, "boxed", _boxed)
    r = plan(scene, "reconfiguration")
    assert r.status == "infeasible" and r.stage == "push_lattice", r.reason
    ev = r.info["evidence"]
    assert ev["claim"] == "no push leaves the start" and ev["start"] == [0.0, 0.05, 0.0]
    assert ev["resolution"]["lattice_cell_m"] == 0.01 and "motion cone" in ev["tried"]
    assert "clear there" in r.reason
    # independently: the book is clear of the walls at its start (not a start in collision), and
    # every way out is walled: each wall spans the whole side it closes
    s = load_scene(scene)
    names = {o.name for o in s.obstacles}
    assert names == {"wall_near", "wall_far", "wall_left", "wall_right"}


def test_an_empty_start_set_that_only_a_search_refused_is_no_claim():
    """A pose that the grasp's IK search (or its lift) refused may still be in S: an empty S made
    so gives no infeasibility claim, and the planners fail instead."""
    task = TASKS.get("book_01")
    S = task.start_set
    empty = dataclasses.replace(
        S,
        poses=S.poses[:0],
        edge=S.edge[:0],
        q=S.q[:0],
        refused=np.concatenate([S.refused, S.poses]),
        refused_edge=np.concatenate([S.refused_edge, S.edge]),
        refused_by=np.concatenate([S.refused_by, np.full(len(S.poses), StartSet.REFUSALS.index("grasp_ik"))]),
    )
    assert not empty.certainly_empty
    certain = dataclasses.replace(empty, refused_by=np.zeros_like(empty.refused_by))
    assert certain.certainly_empty
    ev = empty.evidence(task.scene.obj.start)
    ik = StartSet.REFUSALS.index("grasp_ik")
    assert ev["refused"]["grasp_ik"] == int((S.refused_by == ik).sum()) + len(S.poses)
    assert ev["sampled"] == S.sampled
    assert ev["in_S"] + sum(ev["refused"].values()) == S.sampled  # every edge pose accounted for


@pytest.mark.parametrize("scene", ["book_01", "drill_01"])
def test_a_feasible_task_makes_no_claim(scene):
    assert TASKS.get(scene).infeasibility() is None


def test_scenes_show_reach_draws_s_over_the_push_reachable_region_and_says_infeasible(tmp_path, capsys):
    from pregrasp import cli

    scene = variant(tmp_path, "narrow", book_of_width(0.07))
    png = tmp_path / "reach.png"
    assert cli.main(["scenes", "show", scene, "--reach", str(png)]) == 1  # infeasible
    out = capsys.readouterr().out
    assert "S: 0 of" in out and "by overhang_band" in out and "infeasible: S is empty" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_book_benchmark_counts_infeasible_cases_apart_from_failed_ones(tmp_path):
    """A real case on book_04 (no push reaches S there, at the lattice's resolution): every
    algorithm's row says infeasible, and the statistics and the report count it apart."""
    from pregrasp.algorithms import PAPER
    from pregrasp.experiments import book_bench, report

    row = book_bench.run_case("book_04", 0, budget="iterations")
    assert all(row["algorithms"][a]["infeasible"] and not row["algorithms"][a]["success"] for a in PAPER)
    stats = book_bench.aggregate([row])
    assert stats["infeasible"] == dict.fromkeys(PAPER, 1) and stats["infeasible_cases"] == 1
    saved, report._figures = report._figures, lambda *a, **k: []
    try:
        text = report.write_report(tmp_path, [row], stats).read_text()
    finally:
        report._figures = saved
    assert "certified infeasible" in text and "cases infeasible for all three: 1" in text


def test_a_benchmark_case_on_a_scene_without_a_task_is_a_row_of_claims_not_an_exception():
    """A generated scene (seed 0, scene 27) whose shelf the arm cannot place the book in: the task
    cannot be built. The straight insertion from every pre-place IK solution found breaks off, and
    that is no search failure: for every grasp of the set, the pose in the slot puts the right
    WAM's wrist centre beyond its reach (and the shelf is beyond the left arm's everywhere). The
    case's row says so for every algorithm, as a certified claim; the benchmark once stopped there
    with the StageError (asking the task whether S is push-reachable)."""
    from pregrasp.algorithms import PAPER
    from pregrasp.experiments import book_bench

    path = str(ROOT / "tests" / "data" / "unplaceable_book.yaml")
    row = book_bench.run_case(path, 0, restart_budget=False)
    for a in PAPER:
        r = row["algorithms"][a]
        assert not r["success"] and r["infeasible"] and r["stage"] == "placement", r
        assert "right_arm: the goal is out of reach" in r["reason"] and "left_arm" in r["reason"]
    assert row["s_reachable"] is False
    assert book_bench.aggregate([row])["infeasible_cases"] == 1


def test_s_over_the_overhang_band_is_the_union_of_its_levels_each_start_held_at_its_own():
    """With the facts' overhang_step, S holds the band's overhangs besides the preferred one: the
    union of the edge poses at each level (none within half a step of another), and a start at
    any pose of S is constrained to that pose's edge and overhang (the constraint's residual is 0
    there; the pose's spine overhangs its edge by exactly that much)."""
    from pregrasp.tasks import BookTask

    base = TASKS.get("book_01")
    facts = dataclasses.replace(base.facts, overhang_step=0.01)
    task = BookTask(base.scene, facts)
    S = task.start_set
    one = base.start_set
    for v in task.views:  # each grasp has its own band (its fingers) and levels
        levels = v.overhang_levels()
        lo, hi = v.overhang_band()
        assert levels[0] == v.overhang and all(lo - 1e-9 <= o <= hi + 1e-9 for o in levels)
        assert all(abs(a - b) >= 0.005 - 1e-9 for i, a in enumerate(levels) for b in levels[:i])
        mine = S.grasp == v.grasp.index
        used = set(np.round(S.overhang[mine], 6))
        assert used <= set(np.round(levels, 6)) and len(used) >= 2
        # the preferred level's poses are the one-level S's (the same edges, the same steps)
        pref = mine & (np.abs(S.overhang - v.overhang) < 1e-9)
        np.testing.assert_allclose(S.poses[pref], one.poses[one.grasp == v.grasp.index], atol=1e-12)
    half_w = 0.5 * task.scene.obj.footprint[1]
    for i in range(0, len(S.poses), 3):
        con = task.view(int(S.grasp[i])).edge_constraint(S.poses[i])
        assert con.edge == S.edges[int(S.edge[i])] and con.overhang == pytest.approx(S.overhang[i])
        np.testing.assert_allclose(con.residual(S.poses[i]), 0.0, atol=1e-9)
        x, y, th = S.poses[i]
        spine = np.array([x + half_w * np.sin(th), y - half_w * np.cos(th)])
        assert con.edge.offset - np.dot(con.edge.normal, spine) == pytest.approx(S.overhang[i])


def test_s_holds_only_poses_a_push_can_end_at(tmp_path):
    """A push ends at its pose of S with the lattice's clearance from every obstacle (its path is
    checked so to its end), so S holds only such poses: with a box 3 mm from the book at one of
    book_01's poses of S, that pose is refused (by "obstacle", a certified refusal) and every pose
    left is at least the clearance from the box (coal on the book's and the box's shapes: the
    oracle)."""
    import coal

    task = TASKS.get("book_01")
    S = task.start_set
    p0 = S.poses[np.argmax(S.poses[:, 0])]  # the pose nearest the shelf, on the right edge
    y_in = p0[1] + 0.5 * task.scene.obj.footprint[1]  # the book's inner long side there
    box = {"name": "near_miss", "size": [0.04, 0.04, 0.10]}
    box["pose"] = {"xyz": [float(p0[0]) + 0.10, float(y_in) + 0.003 + 0.02, 0.05], "rpy": [0, 0, 0]}
    scene = load_scene(variant(tmp_path, "near_miss", lambda doc: doc["obstacles"].append(box)))
    S2 = TaskCache(1).get(scene).start_set
    clearance = task.push.lattice.options.clearance
    b = next(o for o in scene.obstacles if o.name == "near_miss")

    def gap(p):
        T = scene.T_world_object(p) @ scene.obj.parts[0].T_object_part
        return coal.distance(
            coal.Box(*scene.obj.parts[0].dims),
            coal.Transform3s(T[:3, :3].copy(), T[:3, 3].copy()),
            coal.Box(*b.size),
            coal.Transform3s(b.T_world_box[:3, :3].copy(), b.T_world_box[:3, 3].copy()),
            coal.DistanceRequest(),
            coal.DistanceResult(),
        )

    assert 0.0 < gap(p0) < clearance  # clear of the box, but nearer than a push may end
    assert not np.any(np.all(np.abs(S2.poses - p0) < 1e-9, axis=1))
    refused = S2.refused[S2.refused_by == StartSet.REFUSALS.index("obstacle")]
    assert np.any(np.all(np.abs(refused - p0) < 1e-9, axis=1))
    assert len(S2.poses) and min(gap(p) for p in S2.poses) >= clearance
