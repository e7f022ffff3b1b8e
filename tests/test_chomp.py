"""CHOMP: gradients against finite differences, constraints, start costs, walls, joint limits."""

import numpy as np
import pytest

from pregrasp.chomp import (
    Chomp,
    ChompOptions,
    JointStartCost,
    PlanarFieldStartCost,
    TablePlaneConstraint,
    TransportProblem,
    straight_line,
)
from pregrasp.chomp.constraints import WaypointState
from pregrasp.chomp.costs import obstacle_cost, self_collision_cost
from pregrasp.chomp.prior import SmoothnessPrior
from pregrasp.geometry import inverse, make_transform
from pregrasp.robot.ik import solve_ik
from pregrasp.scene import load_scene
from pregrasp.scene.collision import Box, CollisionWorld


@pytest.fixture(scope="module")
def book():
    s = load_scene("book_03")
    c = s.chain()
    Tg = s.obj.T_tool_object
    goal = solve_ik(c, s.goal.T_world_object @ inverse(Tg), rng=0).q
    start = solve_ik(c, s.T_world_object((-0.1, -0.315, 0.0)) @ inverse(Tg), rng=0).q
    return s, c, Tg, start, goal


def fd_gradient(f, x, h=1e-6):
    g = np.zeros_like(x)
    for idx in np.ndindex(x.shape):
        e = np.zeros_like(x)
        e[idx] = h
        g[idx] = (f(x + e) - f(x - e)) / (2 * h)
    return g


# -- prior ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("start_free", [False, True])
@pytest.mark.parametrize("acc", [0.0, 0.5])
def test_banded_solve_equals_dense_solve(start_free, acc, rng):
    pr = SmoothnessPrior.build(31, start_free, 1.0, acc)
    A = pr.M[np.ix_(pr.free, pr.free)]
    g = rng.normal(size=(len(pr.free), 7))
    np.testing.assert_allclose(pr.solve(g), np.linalg.solve(A, g), rtol=1e-9, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(A) > 0)


def test_prior_gradient_matches_finite_differences(rng):
    pr = SmoothnessPrior.build(21, True, 1.0, 0.3)
    xi = rng.normal(size=(21, 3))
    _, g = pr.value_and_gradient(xi)
    np.testing.assert_allclose(
        g, fd_gradient(lambda x: pr.value_and_gradient(x)[0], xi), rtol=1e-6, atol=1e-6
    )


def test_prior_of_straight_line_is_half_squared_displacement():
    pr = SmoothnessPrior.build(101, False)
    xi = straight_line(np.zeros(7), np.ones(7))
    assert abs(pr.value_and_gradient(xi)[0] - 0.5 * 7) < 1e-9  # closed form: 1/2 |dq|^2


# -- obstacle and self-collision costs -----------------------------------------------------------
def _sphere_terms(c, world, xi):
    fr = c.link_poses(xi)
    cen, J = c.spheres(xi, fr)
    cl, g = world.sphere_distances(cen, c.sphere_radius)
    return cen, J, cl, g


def _obstacle_setup(book, N):
    s, c, Tg, start, goal = book
    world = s.collision_world()
    mid = 0.5 * (start + goal) + np.array([0.3, 0.2, -0.2, 0.1, 0.2, -0.1, 0.1])
    t = np.linspace(0, 1, N)[:, None]
    xi = (1 - t) ** 2 * start + 2 * t * (1 - t) * mid + t**2 * goal  # a smooth curve
    return c, world, xi


def _fd_obstacle_error(book, N, eps=0.2):
    c, world, xi = _obstacle_setup(book, N)
    W = np.ones((N, len(c.sphere_names)))

    def f(x):
        return obstacle_cost(*_sphere_terms(c, world, x), W, eps)[0]

    _, g = obstacle_cost(*_sphere_terms(c, world, xi), W, eps)
    inner = slice(N // 4, 3 * N // 4)
    fd = np.zeros_like(xi[inner])
    for i, wp in enumerate(range(N)[inner]):
        for d in range(7):
            e = np.zeros_like(xi)
            e[wp, d] = 1e-6
            fd[i, d] = (f(xi + e) - f(xi - e)) / 2e-6
    return np.linalg.norm(g[inner] - fd) / np.linalg.norm(fd)


def test_obstacle_functional_gradient_matches_finite_differences(book):
    # The functional gradient (8) is the Euler-Lagrange derivative: it matches the discrete sum's
    # finite differences up to a discretization error that shrinks as waypoints are added.
    e51 = _fd_obstacle_error(book, 51)
    e201 = _fd_obstacle_error(book, 201)
    assert e201 < 0.1
    assert e201 < e51


def test_obstacle_cost_is_zero_beyond_margin_and_grows_inside(book):
    c, world, xi = _obstacle_setup(book, 21)
    cen, J, cl, g = _sphere_terms(c, world, xi)
    W = np.ones_like(cl)
    v_far, grad_far = obstacle_cost(cen, J, cl + 10.0, g, W, 0.1)
    assert v_far == 0.0 and not grad_far.any()
    v1, _ = obstacle_cost(cen, J, cl - 0.05, g, W, 0.1)
    v2, _ = obstacle_cost(cen, J, cl - 0.10, g, W, 0.1)
    assert 0 < v1 < v2


def test_self_collision_gradient_matches_finite_differences(book, rng):
    s, c, *_ = book
    xi = rng.uniform(c.lower, c.upper, size=(6, 7))
    eps = 0.5  # large margin: many active pairs

    def f(x):
        cen, J = c.spheres(x)
        return self_collision_cost(cen, J, c.sphere_radius, c.self_pairs, eps)[0]

    cen, J = c.spheres(xi)
    _, g = self_collision_cost(cen, J, c.sphere_radius, c.self_pairs, eps)
    np.testing.assert_allclose(g, fd_gradient(f, xi), atol=1e-6)


# -- constraint and start costs ------------------------------------------------------------------
def test_table_constraint_jacobian_matches_finite_differences(book, rng):
    s, c, Tg, start, goal = book
    con = TablePlaneConstraint(s.table.T_world_table, Tg)
    for q in [start, rng.uniform(c.lower, c.upper)]:
        h, C = con.evaluate(WaypointState(c, q, c.link_poses(q)[0]))
        Cfd = np.stack(
            [
                fd_gradient(lambda x, i=i: con.evaluate(WaypointState(c, x, c.link_poses(x)[0]))[0][i], q)
                for i in range(3)
            ]
        )
        np.testing.assert_allclose(C, Cfd, atol=1e-6)
    h0, _ = con.evaluate(WaypointState(c, start, c.link_poses(start)[0]))
    assert np.abs(h0).max() < 1e-4  # the IK start grasps a book lying on the table


def test_table_pose_constraint_pins_the_object_and_its_jacobian_is_exact(book, rng):
    """h vanishes at the object's own pose (and not elsewhere); C matches finite differences; an
    optimization under it moves only the arm's posture, never the book."""
    from pregrasp.chomp import TablePoseConstraint
    from pregrasp.robot.held import planar_object_pose

    s, c, Tg, start, goal = book
    here = tuple(planar_object_pose(c, start, Tg, s.table.T_world_table))
    con = TablePoseConstraint(s.table.T_world_table, Tg, planar=here)

    def h(x):
        return con.evaluate(WaypointState(c, x, c.link_poses(x)[0]))

    assert np.abs(h(start)[0]).max() < 1e-4
    for q in [start, rng.uniform(c.lower, c.upper)]:
        Cfd = np.stack([fd_gradient(lambda x, i=i: h(x)[0][i], q) for i in range(6)])
        np.testing.assert_allclose(h(q)[1], Cfd, atol=1e-6)
    moved = con.__class__(s.table.T_world_table, Tg, planar=(here[0] + 0.05, here[1], here[2]))
    assert moved.evaluate(WaypointState(c, start, c.link_poses(start)[0]))[0][3] == pytest.approx(
        -0.05, abs=1e-4
    )
    opts = ChompOptions(iterations=40)
    r = Chomp(TransportProblem(c, s.collision_world(), goal, True, [con]), options=opts).optimize(
        straight_line(start, goal)
    )
    assert np.abs(h(r.xi[0])[0]).max() < 1e-5
    assert np.abs(r.xi[0] - start).max() > 1e-3  # the posture did change


def _bowl(target, k):
    def field(x, y, th):
        d = np.array([x, y]) - target
        return k * d @ d, np.array([2 * k * d[0], 2 * k * d[1], 0.0]), np.diag([2 * k, 2 * k, 0.0])

    return field


def test_planar_start_cost_gradient_matches_finite_differences(book, rng):
    s, c, Tg, *_ = book

    def field(x, y, th):  # smooth, depends on all three
        v = np.sin(3 * x) * np.cos(2 * y) + 0.3 * np.sin(th)
        return v, np.array(
            [3 * np.cos(3 * x) * np.cos(2 * y), -2 * np.sin(3 * x) * np.sin(2 * y), 0.3 * np.cos(th)]
        )

    sc = PlanarFieldStartCost(field, s.table.T_world_table, Tg)
    q = rng.uniform(c.lower, c.upper)
    _, g, hess = sc.value_and_gradient(WaypointState(c, q, c.link_poses(q)[0]))
    assert hess is None
    fd = fd_gradient(lambda x: sc.value_and_gradient(WaypointState(c, x, c.link_poses(x)[0]))[0], q)
    np.testing.assert_allclose(g, fd, atol=1e-6)


def test_constraint_holds_after_convergence(book):
    s, c, Tg, start, goal = book
    con = TablePlaneConstraint(s.table.T_world_table, Tg)
    sc = PlanarFieldStartCost(_bowl(np.array([0.0, -0.3]), 10.0), s.table.T_world_table, Tg)
    r = Chomp(TransportProblem(c, s.collision_world(), goal, True, [con], sc)).optimize(
        straight_line(start, goal)
    )
    assert r.success, r.reason
    h, _ = con.evaluate(WaypointState(c, r.xi[0], c.link_poses(r.xi[0])[0]))
    assert np.abs(h).max() <= 1e-6
    assert np.allclose(r.xi[-1], goal)


def test_free_start_without_start_cost_stays_on_the_constraint(book):
    s, c, Tg, start, goal = book
    con = TablePlaneConstraint(s.table.T_world_table, Tg)
    seen = []

    def record(entry, xi):
        seen.append(np.abs(con.evaluate(WaypointState(c, xi[0], c.link_poses(xi[0])[0]))[0]).max())

    opts = ChompOptions(iterations=60, callback=record, reproject=True)
    r = Chomp(TransportProblem(c, s.collision_world(), goal, True, [con]), options=opts).optimize(
        straight_line(start, goal)
    )
    assert r.success
    moved = np.linalg.norm(r.xi[0] - start)
    assert moved > 1e-3  # the start did move ...
    assert max(seen) < 1e-4  # ... but only along the constraint set
    assert r.costs["constraint_violation"] <= 1e-6


def test_start_converges_to_bowl_minimum_without_obstacles(book):
    s, c, Tg, start, goal = book
    target = np.array([0.05, -0.25])
    sc = PlanarFieldStartCost(_bowl(target, 1000.0), s.table.T_world_table, Tg)
    con = TablePlaneConstraint(s.table.T_world_table, Tg)
    prob = TransportProblem(c, CollisionWorld([]), goal, True, [con], sc)
    r = Chomp(prob, options=ChompOptions(iterations=300)).optimize(straight_line(start, goal))
    assert r.success
    xy = sc.planar_pose(c, r.xi[0])[:2]
    assert np.linalg.norm(xy - target) < 1e-3


def test_joint_start_cost_pulls_the_start(book):
    s, c, Tg, start, goal = book
    q_star = start + 0.1

    def fn(q):
        d = q - q_star
        return 50 * d @ d, 100 * d, 100 * np.eye(7)

    prob = TransportProblem(c, CollisionWorld([]), goal, True, [], JointStartCost(fn))
    r = Chomp(prob, options=ChompOptions(iterations=200)).optimize(straight_line(start, goal))
    assert np.linalg.norm(r.xi[0] - q_star) < np.linalg.norm(start - q_star)


# -- obstacles and limits ------------------------------------------------------------------------
def test_wall_between_start_and_goal_is_avoided():
    from pregrasp import load_robot

    c = load_robot("wam7").chain("right_arm")
    q0 = np.array([-1.2, 0.6, 0.0, 1.2, 0.0, 0.4, 0.0])
    q1 = np.array([1.2, 0.6, 0.0, 1.2, 0.0, 0.4, 0.0])
    p0, p1 = c.tool_pose(q0)[0][:3, 3], c.tool_pose(q1)[0][:3, 3]
    mid = 0.5 * (p0 + p1)
    wall = Box("wall", make_transform((mid[0] + 0.05, mid[1], mid[2] - 0.1)), np.array([0.3, 0.04, 0.5]))
    world = CollisionWorld([wall])
    xi0 = straight_line(q0, q1)
    cen, _ = c.spheres(xi0)
    assert world.sphere_distances(cen, c.sphere_radius)[0].min() < 0  # the seed goes through it
    prob = TransportProblem(c, world, q1)
    prob.goal_q = q1
    xi0[0] = q0
    opts = ChompOptions(iterations=300, obstacle_weight=50.0, obstacle_eps=0.1)
    r = Chomp(prob, options=opts).optimize(xi0)
    cen, _ = c.spheres(r.xi)
    assert world.sphere_distances(cen, c.sphere_radius)[0].min() > 0


def test_joint_limits_are_never_exceeded(book):
    s, c, Tg, start, goal = book
    q_star = c.upper + 0.5  # a start cost whose minimum lies beyond the upper limits

    def fn(q):
        d = q - q_star
        return 10 * d @ d, 20 * d

    seen = []
    opts = ChompOptions(iterations=80, callback=lambda e, xi: seen.append(c.within_limits(xi).all()))
    r = Chomp(
        TransportProblem(c, CollisionWorld([]), goal, True, [], JointStartCost(fn)), options=opts
    ).optimize(straight_line(start, goal))
    assert all(seen)
    assert c.within_limits(r.xi).all()
    assert (np.abs(r.xi[0] - c.upper) < 1e-6).any()  # it did push against them


def test_result_reports_breakdown_and_log(book):
    s, c, Tg, start, goal = book
    r = Chomp(TransportProblem(c, s.collision_world(), goal), options=ChompOptions(iterations=15)).optimize(
        straight_line(start, goal)
    )
    for key in ("smoothness", "obstacle", "self_collision", "start_cost", "constraint_violation", "total"):
        assert key in r.costs
    assert len(r.log) == r.iterations and r.log[0]["iteration"] == 0
    assert r.status in ("converged", "iteration_limit")


def test_bad_initial_trajectory_is_an_answer_not_an_exception(book):
    s, c, Tg, start, goal = book
    r = Chomp(TransportProblem(c, s.collision_world(), goal)).optimize(np.full((101, 7), np.nan))
    assert r.status == "invalid_input" and not r.success


def test_time_budget_stops_early(book):
    s, c, Tg, start, goal = book
    opts = ChompOptions(iterations=100000, min_iterations=100000, tolerance=0.0, time_budget=0.05)
    r = Chomp(TransportProblem(c, s.collision_world(), goal), options=opts).optimize(
        straight_line(start, goal)
    )
    assert r.status == "time_limit" and r.elapsed < 1.0


# -- the start set S of the book experiment: the table-edge constraint -------------------------------
def test_edge_constraint_vanishes_on_S_and_its_jacobian_is_exact(rng):
    """h = 0 at every pose of S (each edge, the stated overhang, spine parallel), not off it; C
    matches finite differences, on S and at random configurations (off the table plane too)."""
    from pregrasp.chomp.constraints import TableEdgeConstraint, table_edges
    from pregrasp.geometry import inverse
    from pregrasp.robot.ik import solve_ik

    s = load_scene("book_01")
    c = s.chain()
    Tg = s.obj.T_tool_object
    half_w = 0.5 * s.obj.footprint[1]
    reached = 0
    for e in table_edges(s.table.size):
        con = TableEdgeConstraint(s.table.T_world_table, Tg, edge=e, overhang=0.08, half_width=half_w)
        p = e.pose_at(0.05, 0.08, half_w)
        np.testing.assert_allclose(con.residual(p), 0.0, atol=1e-12)
        # the spine (the object's -y face) lies 8 cm beyond the edge line, parallel to it
        spine = p[:2] + half_w * np.array([np.sin(p[2]), -np.cos(p[2])])
        assert np.asarray(e.normal) @ spine - e.offset == pytest.approx(-0.08)
        assert (
            abs(con.residual(p + [0.0, 0.0, 0.1])[1]) > 0.09
            and abs(con.residual(p + [0.01, 0.01, 0])[0]) > 1e-3
        )
        ik = solve_ik(c, s.T_world_object(p) @ inverse(Tg), restarts=20, rng=0)
        q = ik.q
        for x in [q, rng.uniform(c.lower, c.upper)]:
            h, C = con.evaluate(WaypointState(c, x, c.link_poses(x)[0]))
            Cfd = np.stack(
                [
                    fd_gradient(
                        lambda y, i=i, con=con: con.evaluate(WaypointState(c, y, c.link_poses(y)[0]))[0][i], x
                    )
                    for i in range(5)
                ]
            )
            np.testing.assert_allclose(C, Cfd, atol=1e-6)
        if ik.success:  # the arm reaches this edge: the grasp there is on S
            reached += 1
            h, _ = con.evaluate(WaypointState(c, q, c.link_poses(q)[0]))
            assert np.abs(h).max() < 1e-3  # IK precision
    assert reached >= 1


def test_the_free_start_never_leaves_S_while_optimizing():
    """With the edge constraint and reprojection, every iterate's start lies on S (|h| <= 1e-4),
    the final one to 1e-6; the start slides along the edge (the book moves), the wall keeps it on
    the edge's usable stretch."""
    from pregrasp.chomp.start_costs import EdgeSlideWall
    from shared_tasks import TASKS

    task = TASKS.get("book_01")
    S = task.start_set
    q0 = S.q[0]
    con = task.edge_constraint(S.poses[0])
    lo, hi = S.stretch(S.edges.index(con.edge))
    worst = []

    def cb(entry, xi):
        h, _ = con.evaluate(WaypointState(task.chain, xi[0], task.chain.link_poses(xi[0])[0]))
        worst.append(np.abs(h).max())

    opts = ChompOptions(
        iterations=40, reproject=True, obstacle_weight=30.0, obstacle_eps=0.1, s0=1.0, callback=cb
    )
    prob = TransportProblem(
        task.chain,
        task.world,
        task.goal_q,
        True,
        [con],
        EdgeSlideWall(con, lo, hi),
        held=task.held,
        supports=task.supports,
    )
    r = Chomp(prob, 101, opts).optimize(straight_line(q0, task.goal_q))
    assert max(worst) <= 1e-4 and r.costs["constraint_violation"] <= 1e-6
    p = task.object_pose_of(r.xi[0])
    assert lo - 0.01 <= con.slide(p) <= hi + 0.01
    np.testing.assert_allclose(con.residual(p), 0.0, atol=1e-6)
    assert task.facts.overhang == 0.08


def test_edge_slide_wall_gradient_matches_finite_differences(rng):
    from pregrasp.chomp.constraints import TableEdgeConstraint, table_edges
    from pregrasp.chomp.start_costs import EdgeSlideWall

    s = load_scene("book_01")
    c = s.chain()
    con = TableEdgeConstraint(
        s.table.T_world_table, s.obj.T_tool_object, edge=table_edges(s.table.size)[0], half_width=0.105
    )
    wall = EdgeSlideWall(con, -0.05, 0.05, weight=10.0)
    for _ in range(5):
        q = rng.uniform(c.lower, c.upper)
        v, g, _ = wall.value_and_gradient(WaypointState(c, q, c.link_poses(q)[0]))
        fd = fd_gradient(lambda x: wall.value_and_gradient(WaypointState(c, x, c.link_poses(x)[0]))[0], q)
        np.testing.assert_allclose(g, fd, atol=1e-5 * max(1.0, abs(v)))


def test_at_a_corner_the_start_keeps_its_edge_and_the_wall_stops_it_before_the_corner():
    """Corners: a start at either end of its edge's stretch of S, slid 1 cm on, keeps that edge and
    overhang (the constraint's), though a pose of S on the perpendicular edge may be as near (its
    heading differs by a quarter turn); a start slid past the end of the stretch costs the wall,
    and the wall's gradient step slides it back."""
    from pregrasp.chomp.start_costs import EdgeSlideWall
    from shared_tasks import TASKS

    task = TASKS.get("book_01")
    S = task.start_set
    half_w = 0.5 * task.scene.obj.footprint[1]
    for v in task.views:  # each grasp's own stretches (a run holds one grasp)
        mine = S.grasp == v.grasp.index
        for e_i in np.unique(S.edge[mine]):
            e = S.edges[e_i]
            for o in np.unique(S.overhang[mine & (S.edge == e_i)]):
                lo, hi = S.stretch(e_i, o, v.grasp.index)
                for s_ in (lo - 0.01, hi + 0.01):
                    con = v.edge_constraint(e.pose_at(s_, o, half_w))
                    assert con.edge == e and abs(con.overhang - o) < 1e-9
    mine = S.grasp == task.grasp.index
    e_i = int(S.edge[mine][0])
    e = S.edges[e_i]
    lo, hi = S.stretch(e_i, task.overhang, task.grasp.index)
    con = task.edge_constraint(
        S.poses[mine & (S.edge == e_i) & (np.abs(S.overhang - task.overhang) < 1e-9)][0]
    )
    wall = EdgeSlideWall(con, lo, hi)
    chain = task.chain
    tried = 0
    for s_ in (lo - 0.03, hi + 0.03, 0.5 * (lo + hi)):
        p = e.pose_at(s_, task.facts.overhang, half_w)
        ik = solve_ik(chain, task.scene.T_world_object(p) @ inverse(task.T_g), restarts=20, rng=1)
        if not ik.success:
            continue
        tried += 1
        v, g, _ = wall.value_and_gradient(WaypointState(chain, ik.q, chain.link_poses(ik.q)[0]))
        inside = lo <= s_ <= hi
        assert (v == 0.0) == inside
        if not inside:  # a small step against the gradient moves the start back toward the stretch
            q2 = ik.q - 1e-3 * g / np.linalg.norm(g)
            s2 = float(e.tangent @ task.object_pose_of(q2)[:2])
            assert abs(s2 - np.clip(s2, lo, hi)) < abs(s_ - np.clip(s_, lo, hi))
    assert tried >= 2


def test_an_extra_cost_term_is_summed_reported_and_optimized(book, rng):
    """A cost added as one function (a quadratic pull of the elbow toward 2 rad at every waypoint):
    the optimizer sums it under its name, its weighted gradient enters the total, and optimizing with
    it moves the elbow toward the target."""
    from pregrasp.chomp.optimizer import CostTerm

    s, c, Tg, start, goal = book

    def elbow(chomp, t):
        e = t.xi[:, 3] - 2.0
        G = np.zeros_like(t.xi)
        G[:, 3] = e
        return 0.5 * float(e @ e), G

    world = s.arm_world(c)
    plain = Chomp(TransportProblem(c, world, goal), 21, ChompOptions(iterations=40))
    extra = Chomp(
        TransportProblem(c, world, goal, extra_costs=[CostTerm("elbow", 0.5, elbow)]),
        21,
        ChompOptions(iterations=40),
    )
    xi = straight_line(start, goal, 21) + rng.normal(0, 0.01, (21, c.dof))
    xi[0], xi[-1] = start, goal
    cp, Gp = plain.evaluate(xi)[:2]
    ce, Ge = extra.evaluate(xi)[:2]
    e = xi[:, 3] - 2.0
    assert ce["elbow"] == pytest.approx(0.25 * e @ e) and ce["total"] == pytest.approx(
        cp["total"] + ce["elbow"]
    )
    np.testing.assert_allclose((Ge - Gp)[:, 3], 0.5 * e, atol=1e-12)
    a, b = plain.optimize(xi), extra.optimize(xi)
    assert np.abs(b.xi[1:-1, 3] - 2.0).mean() < np.abs(a.xi[1:-1, 3] - 2.0).mean()


@pytest.mark.parametrize("sign", [-1.0, 1.0])
def test_the_projection_onto_the_start_constraint_closes_with_a_joint_on_its_limit(book, sign):
    """A start on the table plane (14) with joint d exactly on its limit (the chain's limit put
    there; the trajectory rests at the start, within the limits), then moved off the plane by
    0.05 rad of another joint: the Newton projection closes the constraint to 1e-7 within the
    limits, for every d and both directions of the move, also where the unconstrained
    correction would push joint d out of its limits (the other joints then make it). With plain
    clipping at the limits, it stalled there."""
    import dataclasses

    s, c, Tg, start, _ = book
    con = TablePlaneConstraint(s.table.T_world_table, Tg)

    def h(q):
        return np.abs(con.evaluate(WaypointState(c, q, c.link_poses(q)[0]))[0]).max()

    assert h(start) < 1e-5  # the fixture's IK start lies on the plane
    pushed_out = 0
    for d in range(c.dof):
        for upper in (False, True):
            lo, hi = c.lower.copy(), c.upper.copy()
            (hi if upper else lo)[d] = start[d]
            cd = dataclasses.replace(c, lower=lo, upper=hi)
            xi = np.tile(start, (50, 1))
            e = (d + 1) % c.dof
            xi[0, e] = np.clip(xi[0, e] + sign * 0.05, lo[e], hi[e])
            chomp = Chomp(TransportProblem(cd, s.collision_world(), start, True, [con]), len(xi))
            out = chomp._reproject(xi.copy(), 1e-8, 30)
            assert cd.within_limits(out[0])[0]
            assert h(out[0]) < 1e-7, (d, upper, h(xi[0]), h(out[0]))
            # would joint d have left its limit, unheld? (one Newton step without its limit)
            wide = Chomp(TransportProblem(c, s.collision_world(), start, True, [con]), len(xi))
            one = wide._reproject(xi.copy(), 1e-12, 1)[0, d]
            pushed_out += bool(one > start[d] + 1e-6 if upper else one < start[d] - 1e-6)
    assert pushed_out >= 3  # the case the held joints are for did occur
    # the limit met at waypoints after the start (the metric spreads the start's correction over
    # them): joint d 0.02 rad inside its limit at the start and on it at waypoints 2-4
    for d in range(c.dof):
        for upper in (False, True):
            lo, hi = c.lower.copy(), c.upper.copy()
            (hi if upper else lo)[d] = start[d] + (0.02 if upper else -0.02)
            cd = dataclasses.replace(c, lower=lo, upper=hi)
            xi = np.tile(start, (50, 1))
            xi[2:5, d] = hi[d] if upper else lo[d]
            e = (d + 1) % c.dof
            xi[0, e] = np.clip(xi[0, e] + sign * 0.05, lo[e], hi[e])
            chomp = Chomp(TransportProblem(cd, s.collision_world(), start, True, [con]), len(xi))
            out = chomp._reproject(xi.copy(), 1e-8, 30)
            assert cd.within_limits(out).all()
            assert h(out[0]) < 1e-7, ("after the start", d, upper, h(xi[0]), h(out[0]))
