"""The algorithm protocol: a new algorithm is one class and one registry entry (docs/algorithms.md);
the registry is the one list of algorithms; nothing outside it branches on an algorithm's name."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np

from pregrasp import algorithms, cli
from pregrasp.pipeline import plan
from shared_tasks import TASKS


class FreeOnSFromTheOptimum(algorithms.Algorithm):
    """The docs' example: Start-Set CHOMP seeded at the reconfiguration optimum (free on S, no
    start cost), where the paper's Start-Set CHOMP starts from sampled poses of S."""

    name = "example_free_on_s_from_the_optimum"

    def seed(self, task, seed, start, n_waypoints):
        return algorithms.optimum_seed(task, seed, n_waypoints)

    def grasp(self, task, seed, start):  # the optimum's grasp (of the task's grasp set)
        return task.pregrasp_grasp()

    def start_problem(self, task, xi0):
        constraints, cost = task.start_set_problem(xi0, reconfigure=False)
        return True, constraints, cost


def test_a_new_algorithm_is_one_class_and_one_registry_entry(monkeypatch):
    example = FreeOnSFromTheOptimum()
    monkeypatch.setitem(algorithms.REGISTRY, example.name, example)
    task = TASKS.get("book_01")
    facts = dataclasses.replace(task.facts, algorithms=(*task.facts.algorithms, example.name))
    for view in task.views:  # the plan runs on its grasp's view (Task.view)
        monkeypatch.setattr(view, "facts", facts)
    r = plan(task, example.name, seed=0, follow_arm=False)
    assert r.status == "candidate", r.reason  # transport and push checked exactly
    assert r.costs["constraint_violation"] < 1e-4
    # its start is on S: the object where the grasp holds it is a pose of S's edges (S is sampled
    # every start-set step along them, the start slides between)
    S = task.start_set
    near = np.linalg.norm(S.poses[:, :2] - r.object_pose[:2], axis=1)
    assert near.min() <= task.facts.start_step
    assert abs(np.angle(np.exp(1j * (S.poses[near.argmin(), 2] - r.object_pose[2])))) < 1e-3
    # and it was seeded as it says: Pre-Grasp CHOMP's seed, the line from the optimum's grasp
    assert r.seed_digest and r.seed_digest == plan(task, "pregrasp", seed=0, follow_arm=False).seed_digest
    # the CLI offers it, from the registry
    choices = next(a for a in cli.build_parser()._actions if a.dest == "command").choices["plan"]
    algo = next(a for a in choices._actions if a.dest == "algorithm")
    assert example.name in algo.choices


def test_the_registry_is_the_one_list_and_the_paper_s_three_are_in_it():
    assert set(algorithms.PAPER) <= set(algorithms.names())
    assert algorithms.names() == ("reconfiguration", "pregrasp", "startset", "fixed_start", "posture")
    assert all(algorithms.get(n).name == n for n in algorithms.names())


def test_no_code_outside_the_registry_compares_an_algorithm_s_name():
    src = Path(algorithms.__file__).parent
    pattern = re.compile(r"\b(algorithm|alg)\b *(==|!=)|\b(algorithm|alg)\b in \(")
    hits = [
        f"{p.relative_to(src)}:{i}"
        for p in src.rglob("*.py")
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if pattern.search(line)
    ]
    assert hits == []


def test_the_public_api_is_declared_and_every_name_resolves():
    import pregrasp

    assert "plan" in pregrasp.__all__ and "simulate" in pregrasp.__all__ and "TaskCache" in pregrasp.__all__
    assert set(pregrasp.__all__) == {"PregraspInputError", *pregrasp._LAZY}
    for name in pregrasp.__all__:
        assert getattr(pregrasp, name) is not None, name
    assert pregrasp.plan.__module__ == "pregrasp.pipeline"
