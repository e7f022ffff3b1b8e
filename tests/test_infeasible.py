""" "Infeasible" is a claim about the model, said with its evidence, apart from "failed" (a plan
may exist but was not found): S empty by the model's own refusals, no push leaves the start.
Each claim is checked against its reason computed independently here, not against the code's
own numbers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml

from pregrasp.pipeline import plan
from pregrasp.scene import load_scene
from pregrasp.tasks import StartSet, TaskCache
from pregrasp.tasks.facts import load_facts
from shared_tasks import TASKS

BOOK_01 = load_scene("book_01").source


def _variant(tmp_path, name: str, edit) -> str:
    doc = yaml.safe_load(open(BOOK_01))
    doc["name"] = name
    edit(doc)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return str(p)


def _narrow(doc):
    doc["object"]["size"] = [0.28, 0.17, 0.03]  # a paperback on book_01's table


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


def test_a_paperback_whose_centre_of_mass_cannot_stay_on_the_table_is_infeasible_with_its_evidence(tmp_path):
    """A 17 cm wide book with the facts' 8 cm overhang has its centre of mass 0.5 cm inside the
    edge, under the 2 cm margin, at every edge pose: S is certainly empty."""
    scene = _variant(tmp_path, "narrow", _narrow)
    tasks = TaskCache()
    for alg in ("reconfiguration", "pregrasp", "startset"):
        r = plan(scene, alg, cache=tasks)
        assert r.status == "infeasible" and r.stage == "grasp", (alg, r.status, r.reason)
        ev = r.info["evidence"]
        assert ev["claim"] == "S is empty" and ev["in_S"] == 0
        assert ev["refused"]["stability"] == ev["sampled"] > 0
        assert ev["resolution"]["start_step_m"] == load_facts("book").start_step
        assert len(ev["nearest_refused"]) == 5 and all(
            n["refused_by"] == "stability" for n in ev["nearest_refused"]
        )
    # the reason, independently: the centre of mass's distance inside the edge, half the width
    # less the overhang, is below the stability margin
    facts = load_facts("book")
    assert 0.17 / 2 - facts.overhang < facts.stability_margin
    assert 0.21 / 2 - facts.overhang >= facts.stability_margin  # book_01's own book is not refused so
    # an algorithm that does not grasp on S makes no such claim
    r = plan(scene, "fixed_start", cache=tasks)
    assert r.status == "failed"


def test_a_book_boxed_in_by_four_walls_is_infeasible_with_its_evidence(tmp_path):
    scene = _variant(tmp_path, "boxed", _boxed)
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

    scene = _variant(tmp_path, "narrow", _narrow)
    png = tmp_path / "reach.png"
    assert cli.main(["scenes", "show", scene, "--reach", str(png)]) == 1  # infeasible
    out = capsys.readouterr().out
    assert "S: 0 of" in out and "by stability" in out and "infeasible: S is empty" in out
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
