"""Push planner: mechanics closed forms, primitives inside motion cones, lattice, field, paths."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pregrasp.push.field import CostField
from pregrasp.push.lattice import PushOptions, build_lattice, build_primitives, se2_exp, se2_log
from pregrasp.push.mechanics import (
    PushModel,
    c_numeric,
    c_rectangle,
    dubins_curvature_range,
    face_contacts,
    forward_curvature_bound,
    motion_cone,
    wrench_cone,
)
from pregrasp.push.planner import PushPlanner
from shared_tasks import TASKS
from shared_tasks import scene as shared_scene


# -- mechanics --------------------------------------------------------------------------------
def test_c_closed_forms():
    assert abs(c_rectangle(1.0, 1.0) - 0.3826) < 1e-4  # a square of side s: c = 0.3826 s
    assert abs(c_rectangle(0.28, 0.21) - 0.0943) < 1e-4  # the book


@pytest.mark.parametrize("a,b", [(0.28, 0.21), (0.5, 0.1), (0.2, 0.2)])
def test_numeric_c_matches_rectangle_closed_form(a, b):
    c = c_numeric(lambda x, y: np.ones_like(x, bool), (-a / 2, a / 2, -b / 2, b / 2), n=600)
    assert abs(c - c_rectangle(a, b)) < 1e-4


def test_numeric_c_of_a_disk_is_two_thirds_radius():
    R = 0.1
    c = c_numeric(lambda x, y: x**2 + y**2 <= R**2, (-R, R, -R, R), n=800)
    assert abs(c - 2 * R / 3) < 5e-4


@given(st.floats(0.05, 0.5), st.floats(0.05, 0.5), st.floats(0.1, 1.5), st.floats(0.005, 0.2))
@settings(max_examples=60, deadline=None)
def test_two_contacts_give_r_min_c2_over_h(a, b, mu, h):
    fp = np.array([a, b])
    c = c_rectangle(a, b)
    for side in range(4):
        half_face = 0.5 * (b if side % 2 == 0 else a)
        hh = min(h, half_face)
        cone = motion_cone(wrench_cone(face_contacts(fp, side, h), mu), c)
        kmin, kmax = dubins_curvature_range(cone, side)
        assert abs(kmax - hh / c**2) < 1e-9 * max(1, hh / c**2)
        assert abs(kmin + hh / c**2) < 1e-9 * max(1, hh / c**2)


@given(st.floats(0.05, 0.5), st.floats(0.05, 0.5), st.floats(0.05, 1.5))
@settings(max_examples=40, deadline=None)
def test_single_contact_matches_zhou_mason(a, b, mu):
    fp = np.array([a, b])
    c = c_rectangle(a, b)
    cone = motion_cone(wrench_cone(face_contacts(fp, 0, 0.0), mu), c)
    r = a / 2  # contact on the line through the centroid, at the face
    assert abs(1.0 / forward_curvature_bound(cone, 0) - c**2 / (r * mu)) < 1e-9


@given(
    st.floats(0.08, 0.45),
    st.floats(0.08, 0.45),
    st.floats(0.2, 1.2),
    st.floats(0.01, 0.06),
    st.sampled_from([8, 16]),
)
@settings(max_examples=25, deadline=None)
def test_every_primitive_twist_lies_in_its_side_motion_cone(a, b, mu, h, K):
    model = PushModel.for_rectangle([a, b], mu, h)
    prims = build_primitives(model, PushOptions(headings=K))
    assert prims, "no primitive survived"
    for p in prims:
        assert model.twist_feasible(p.side, p.twist, tol=1e-7)
        if p.dk:  # arcs respect the side's minimum turning radius (for the forward motion)
            d = [np.array([1, 0]), np.array([0, 1]), np.array([-1, 0]), np.array([0, -1])][p.side]
            assert abs(p.twist[2]) / (p.twist[:2] @ d) <= 1 / model.r_min[p.side] + 1e-9


def test_se2_log_inverts_exp(rng):
    for _ in range(20):
        tw = rng.normal(size=3)
        end = se2_exp(tw, [1.0])[0]
        np.testing.assert_allclose(se2_log(*end), tw, atol=1e-9)


# -- lattice, field, paths ------------------------------------------------------------------
@pytest.fixture(scope="module")
def book01():
    s = shared_scene("book_01")
    return s, PushPlanner(s)


@pytest.fixture(scope="module")
def book03():
    s = shared_scene("book_03")
    return s, PushPlanner(s)


def _coal_clearance(s, poses):
    """Smallest coal distance of the book at table poses (M, 3) to the scene's obstacles and shelf
    boxes: an oracle independent of the lattice's rasterization."""
    import coal

    boxes = list(s.obstacles) + list(s.shelf.boxes)
    best = np.inf
    for T in s.T_world_object_batch(np.asarray(poses)):
        for p in s.obj.parts:
            Tp = T @ p.T_object_part
            for b in boxes:
                d = coal.distance(
                    coal.Box(*p.dims),
                    coal.Transform3s(Tp[:3, :3].copy(), Tp[:3, 3].copy()),
                    coal.Box(*b.size),
                    coal.Transform3s(b.T_world_box[:3, :3].copy(), b.T_world_box[:3, 3].copy()),
                    coal.DistanceRequest(),
                    coal.DistanceResult(),
                )
                best = min(best, d)
    return best


def _edge_poses(L, e, n: int = 40) -> np.ndarray:
    """Table poses (n, 3) along lattice edge ``e``'s continuous motion, its start included."""
    pr = L.primitives[L.edge_prim[e]]
    start = L.node_pose(L.edge_u[e])
    local = se2_exp(pr.twist, np.linspace(0, 1, n))
    c, sn = np.cos(start[2]), np.sin(start[2])
    return np.column_stack(
        [
            start[0] + c * local[:, 0] - sn * local[:, 1],
            start[1] + sn * local[:, 0] + c * local[:, 1],
            start[2] + local[:, 2],
        ]
    )


def test_edges_keep_the_object_clear_and_stable_over_their_whole_motion(book03):
    """Every edge is at least the stated clearance from every obstacle at every point of its
    continuous motion (intermediate headings of arcs included; coal on dense samples), and stable."""
    s, P = book03
    L = P.lattice
    rng = np.random.default_rng(0)
    arcs = np.flatnonzero([L.primitives[i].dk != 0 for i in L.edge_prim])
    for e in np.concatenate(
        [rng.choice(len(L.edge_u), 20, replace=False), rng.choice(arcs, 20, replace=False)]
    ):
        poses = _edge_poses(L, e)
        assert _coal_clearance(s, poses) >= L.options.clearance - 1e-6
        assert s.table.contains_xy(poses[:, :2], L.options.stability_margin - 1e-9).all()


def test_field_counts_the_push_from_the_exact_start(book01):
    """The source is the scene's real start pose: the field at a start connector's lattice pose is
    that connector's length, and the field's gradient is the interpolant's."""
    s, P = book01
    f, status, _ = P.cost_field()
    assert status == "success" and f.connectors
    np.testing.assert_allclose(f.start_pose, s.obj.start)
    for n, c in f.connectors.items():
        np.testing.assert_allclose(c.poses[0], s.obj.start, atol=1e-12)
        assert f.value_at_node(n) == pytest.approx(c.length)
    rng = np.random.default_rng(1)
    for _ in range(30):
        p = np.array([rng.uniform(-0.25, 0.25), rng.uniform(-0.3, 0.3), rng.uniform(0, 2 * np.pi)])
        _, g = f(*p)
        h = 1e-6
        fd = [(f(*(p + h * e))[0] - f(*(p - h * e))[0]) / (2 * h) for e in np.eye(3)]
        np.testing.assert_allclose(g, fd, rtol=1e-4, atol=1e-4)
    # periodic in theta
    assert f(0.01, 0.02, 0.3)[0] == pytest.approx(f(0.01, 0.02, 0.3 + 2 * np.pi)[0])


def test_extension_is_finite_and_leads_back(book03):
    s, P = book03
    f, _, _ = P.cost_field()
    unreachable = np.argwhere(~np.isfinite(f.dist))
    assert len(unreachable)
    assert np.all(np.isfinite(f.grid))
    L = P.lattice
    ix, iy, k = unreachable[len(unreachable) // 2]
    p = L.node_pose(L.node(ix, iy, k)) + np.array([0.001, 0.001, 0.01])
    v0, g = f(*p)
    v1, _ = f(*(p - 0.003 * g / np.linalg.norm(g)))
    assert v1 < v0  # descending the extension's gradient moves toward reachable poses
    # off the grid, the field keeps growing
    assert f(0.0, -0.6, 0.0)[0] > f(0.0, -0.34, 0.0)[0]


def test_field_gradient_matches_finite_differences_inside_cells(book01):
    """The interpolated field's analytic gradient against central differences (1e-6) at random
    reachable poses inside interpolation cells (on cell faces the field has kinks)."""
    s, P = book01
    f, _, _ = P.cost_field()
    L = P.lattice
    cell = np.array([L.options.resolution, L.options.resolution, 2 * np.pi / L.K])
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(400):
        p = np.array([rng.uniform(-0.25, 0.25), rng.uniform(-0.3, 0.3), rng.uniform(-np.pi, np.pi)])
        frac = np.abs(((p - np.array([L.x0, L.y0, 0.0])) / cell + 0.5) % 1.0 - 0.5)
        if frac.min() < 1e-3 or not f.is_reachable(p):
            continue
        v, g = f(*p)
        fd = np.array([(f(*(p + 1e-6 * e))[0] - f(*(p - 1e-6 * e))[0]) / 2e-6 for e in np.eye(3)])
        np.testing.assert_allclose(g, fd, rtol=1e-4, atol=1e-6)
        checked += 1
    assert checked >= 50


def test_path_starts_at_the_exact_start_and_ends_at_the_exact_target(book01):
    """A path from the scene's start pose to a continuous target (not a lattice pose) begins and
    ends exactly there, is right in continuous terms, and keeps the hand's contact on the face."""
    from pregrasp.push.contact import face_frames
    from pregrasp.push.field import validate_path

    s, P = book01
    f, _, _ = P.cost_field()
    target = np.array([-0.047, -0.2737, 0.061])  # between lattice cells and headings
    path = f.path_to(target, s)
    assert path is not None
    np.testing.assert_allclose(path.poses[0], s.obj.start, atol=1e-12)
    np.testing.assert_allclose(path.poses[-1], target, atol=1e-12)
    assert validate_path(path, s, P.lattice)[0]
    steps = np.linalg.norm(np.diff(path.poses[:, :2], axis=0), axis=1)
    assert steps.max() < 0.02  # densely sampled
    assert set(np.unique(path.sides)) <= {0, 1, 2, 3}
    assert all(path.sides[i] != path.sides[i - 1] for i in path.switches)
    # the hand sits at the push contact on the pushed face at every pose
    T_face = s.table.T_world_table @ face_frames(s.obj.footprint, path.poses, path.sides)
    rel = np.linalg.inv(T_face) @ path.hand_poses
    np.testing.assert_allclose(rel, np.repeat(P.lattice.contact.T_face_tool[None], len(rel), 0), atol=1e-9)


def test_a_path_whose_heading_crosses_zero_turns_the_short_way(book01):
    """A push path's headings are stored in [0, 2 pi) per lattice pose, so a path turning through
    heading 0 jumps by 2 pi between two poses a fraction of a degree apart (gen_0_28's end connector:
    6.2767 -> -0.0002 rad). The continuous check and the push's times take the short way: the
    book at book_01's S pose nearest the shelf, turning 0.4 deg across 0, is clear (coal: 2.0 cm),
    and its step lasts a push step; the same pose turned the long way, a whole turn, comes
    within the push's clearance (5 mm) of the shelf's side (coal: 3.9 mm), and the check refuses
    that path."""
    from pregrasp.planners.segments import push_times
    from pregrasp.push.field import PushPath, validate_path

    s, P = book01
    x, y = -0.06, -0.325  # S's pose nearest the shelf (every shipped scene: 22 poses, x -0.27..-0.06)

    def path(thetas):
        poses = np.array([[x, y, t] for t in thetas])
        n = len(poses)
        return PushPath(
            poses,
            np.zeros(n, int),
            np.array([-1]),
            np.zeros(n, int),
            np.zeros(0, int),
            np.zeros((n, 4, 4)),
            0.0,
        )

    across = path([2 * np.pi - 0.004, 2 * np.pi - 0.002, 0.003])
    assert _coal_clearance(s, across.poses) > 0.01
    assert validate_path(across, s, P.lattice)[0]
    t = push_times(np.zeros((3, 7)), np.ones(7), across.poses)
    assert np.diff(t).max() < 0.02  # 2 s per rad of 0.005 rad: not 2 s x 2 pi
    spin = np.linspace(0.0, 2 * np.pi, 73)  # the long way, as a 2 pi jump read literally
    spun = np.column_stack([np.full(73, x), np.full(73, y), spin])
    assert _coal_clearance(s, spun) < P.lattice.options.clearance
    ok, why, _ = validate_path(path([0.0, np.pi, 2 * np.pi - 0.001]), s, P.lattice)
    assert not ok and "shelf_side" in why


def test_push_contact_touches_only_the_face_and_clears_the_table(book01):
    """At the derived contact, coal finds the contact fingers 1 mm into the face (allowed: 2 mm),
    every other hand link clear of the book and every hand link clear of the table."""
    import coal

    from pregrasp.push.contact import face_frames, hand_bodies

    s, P = book01
    c = P.lattice.contact
    assert c.depth <= 0.002 and c.contact_links
    for side in range(4):
        pose = np.array([0.0, 0.0, 0.3])
        T_tool = s.table.T_world_table @ face_frames(s.obj.footprint, pose[None], [side])[0] @ c.T_face_tool
        T_book = s.T_world_object(pose) @ s.obj.parts[0].T_object_part
        table = s.table.box()
        for link, g, Tb in hand_bodies(s.robot, s.chain()):
            T = T_tool @ Tb
            tf = coal.Transform3s(T[:3, :3].copy(), T[:3, 3].copy())
            d_book = coal.distance(
                g,
                tf,
                coal.Box(*s.obj.parts[0].dims),
                coal.Transform3s(T_book[:3, :3].copy(), T_book[:3, 3].copy()),
                coal.DistanceRequest(),
                coal.DistanceResult(),
            )
            d_table = coal.distance(
                g,
                tf,
                coal.Box(*table.size),
                coal.Transform3s(table.T_world_box[:3, :3].copy(), table.T_world_box[:3, 3].copy()),
                coal.DistanceRequest(),
                coal.DistanceResult(),
            )
            assert d_table > 0.003
            if link in c.contact_links:
                assert -0.002 <= d_book < 0
            else:
                assert d_book > 0.002


def test_arm_follows_a_reachable_push(book01):
    """The pushing arm plans use (every posture clear of the scene and the book), as `pregrasp push
    --follow` runs it."""
    s, P = book01
    task = TASKS.get("book_01")
    r = PushPlanner(s, lattice=P.lattice).plan((-0.05, -0.315, 0.0), follow=task.follow_push)
    assert r.success, r.reason
    T_obj = s.T_world_object_batch(r.path.poses)
    arms = task.pushers()  # each pose held by the arm that pushes there (the planning arm first)
    assert r.arm.arms.shape == (len(r.path.poses),)
    assert all(arms[k].push_clear(q, T) for q, T, k in zip(r.arm.q, T_obj, r.arm.arms, strict=True))
    q = r.arm.q
    assert q.shape == (len(r.path.poses), 7)
    assert s.chain().within_limits(q).all()
    jumps = np.abs(np.diff(q, axis=0)).max(axis=1)
    free = set(r.path.switches.tolist()) | set(r.arm.replacements)
    assert all(j <= 0.25 + 1e-9 for i, j in enumerate(jumps, start=1) if i not in free)
    # the hand poses are reached
    T = s.chain().tool_pose(q)
    assert np.abs(T[:, :3, 3] - r.path.hand_poses[:, :3, 3]).max() < 1e-3
    np.testing.assert_allclose(r.path.poses[-1], (-0.05, -0.315, 0.0), atol=1e-12)


def test_the_pushing_arm_remembers_its_fresh_contacts_and_answers_as_it_would_without(book01):
    """A re-planned push retraces most of its contacts: the arms' fresh contacts (and their tracking
    steps and lines in) are remembered by their inputs. Following a path again takes them from
    memory, gives what a search from scratch gives, and a caller changing what it got does not
    change what the next one gets."""
    from pregrasp.tasks.push_arm import follow_push

    s, P = book01
    path = PushPlanner(s, lattice=P.lattice).plan((-0.05, -0.315, 0.0)).path
    ctxs = TASKS.get("book_01").pushers()

    def forget():
        for c in ctxs:
            for memo in (c.fresh_memo, c.track_memo, c.retreat_memo, c.free_memo):
                memo.clear()

    forget()
    first, starts, entries = follow_push(ctxs, path)
    assert first.status == "success", first.reason
    kept = {i: en.q.copy() for i, en in entries.items()}
    searched = sum(len(c.fresh_memo) for c in ctxs)
    assert searched >= len(entries)
    for en in entries.values():
        en.q += 1.0  # what a caller does with its copy
    again, starts2, entries2 = follow_push(ctxs, path)
    assert sum(len(c.fresh_memo) for c in ctxs) == searched  # no new search
    forget()
    scratch, starts3, entries3 = follow_push(ctxs, path)
    for r, st_, ens in ((again, starts2, entries2), (scratch, starts3, entries3)):
        np.testing.assert_array_equal(r.q, first.q)
        assert st_ == starts and ens.keys() == kept.keys()
        for i, q in kept.items():
            np.testing.assert_array_equal(ens[i].q, q)


def test_the_pushing_arm_remembers_its_free_moves_and_answers_as_it_would_without():
    """A re-planned push repeats its approaches and transfers: a pushing arm's free moves are
    remembered by their inputs, equal to a move planned from scratch, each caller's its own."""
    from pregrasp.planners.motion import free_motion

    task = TASKS.get("book_01")
    ctx = task.pushers()[0]
    T_obj = task.scene.T_world_object(task.scene.obj.start)
    q_b = task.start_set.q[0]
    ctx.free_memo.clear()
    first = ctx.free_motion(ctx.start_q, q_b, T_obj, seed=3)
    assert first.success and len(ctx.free_memo) == 1
    kept = first.q.copy()
    first.q += 1.0  # what a caller does with its copy
    again = ctx.free_motion(ctx.start_q, q_b, T_obj, seed=3)
    assert len(ctx.free_memo) == 1
    scratch = free_motion(ctx.chain, ctx.world_with_object(T_obj), ctx.start_q, q_b, seed=3)
    for m in (again, scratch):
        assert (m.status, m.planner) == (first.status, first.planner)
        np.testing.assert_array_equal(m.q, kept)


# -- failures are answers --------------------------------------------------------------------
def test_target_off_table(book01):
    s, P = book01
    r = P.plan((0.0, 0.9, 0.0))
    assert r.status == "target_off_table" and "off" in r.reason


def test_unreachable_target(book03):
    s, P = book03
    f, _, _ = P.cost_field()
    L = P.lattice
    idx = np.argwhere(~np.isfinite(f.dist) & L.free_object.transpose(1, 2, 0))
    ix, iy, k = idx[0]
    r = P.plan(L.node_pose(L.node(ix, iy, k)))
    assert r.status == "target_unreachable"


def test_start_in_collision(tmp_path):
    import yaml

    from pregrasp.scene.scene import scenes_dir

    doc = yaml.safe_load((scenes_dir() / "book_03.yaml").read_text())
    doc["object"]["start"] = [0.1, 0.0295, 0.0]  # touching box_a: the nearest lattice pose overlaps it
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(doc))
    s = shared_scene(p)
    r = PushPlanner(s, arm_aware=False).plan((0.0, 0.0, 0.0))
    assert r.status == "start_in_collision"


def test_enclosed_object(tmp_path):
    import yaml

    from pregrasp.scene.scene import scenes_dir

    doc = yaml.safe_load((scenes_dir() / "book_01.yaml").read_text())
    x, y = doc["object"]["start"][:2]
    walls = [
        ((x - 0.17, y), (0.03, 0.3)),
        ((x + 0.17, y), (0.03, 0.3)),
        ((x, y - 0.13), (0.4, 0.03)),
        ((x, y + 0.13), (0.4, 0.03)),
    ]
    doc["obstacles"] = [
        {"name": f"w{i}", "size": [sx, sy, 0.1], "pose": {"xyz": [cx, cy, 0.05]}}
        for i, ((cx, cy), (sx, sy)) in enumerate(walls)
    ]
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(doc))
    r = PushPlanner(shared_scene(p), arm_aware=False).plan((0.0, -0.3, 0.0))
    assert r.status == "enclosed"


def _shipped_book_scenes() -> list[str]:
    from pregrasp.scene.scene import shipped_scenes

    return [p.stem for p in shipped_scenes() if "book" in p.stem]


@pytest.mark.parametrize("name", _shipped_book_scenes())
def test_every_shipped_book_scene_gets_a_field(name):
    s = shared_scene(name)
    assert s.obj.kind == "book"
    f, status, reason = PushPlanner(s).cost_field()
    assert status == "success", (s.name, reason)
    assert isinstance(f, CostField)


def test_lattice_options_validate():
    with pytest.raises(ValueError):
        PushOptions(headings=10)
    s = shared_scene("book_01")
    L = build_lattice(s, PushOptions(headings=8))
    assert L.K == 8 and len(L.edge_u) > 0


def test_wrist_reach_never_rejects_a_pose_the_arm_reaches():
    """WristReach.necessary is necessary: every hand pose of a random configuration passes it
    (forward kinematics is the oracle: those poses have an IK solution by construction). The
    lattice's reachable() is a stricter preference and does reject some of them."""
    from pregrasp.push.lattice import WristReach

    chain = shared_scene("book_01").chain()
    reach = WristReach.of(chain)
    rng = np.random.default_rng(7)
    q = rng.uniform(chain.lower, chain.upper, (20000, chain.dof))
    T = chain.link_poses(q)[:, chain.tool_frame]
    assert reach.necessary(T).all()
    assert reach.r_lo <= reach.r_min and reach.r_hi >= reach.r_max
    assert not reach.reachable(T).all()  # the preference: 2 cm inside the sampled range
    # and it does reject: a hand beyond the arm's length
    far = T[:1].copy()
    far[0, :3, 3] = reach.shoulder + np.array([reach.r_hi + 0.5, 0.0, 0.0])
    assert not reach.necessary(far)[0]


def test_a_failed_arm_follow_removes_the_edges_through_that_hand_placement_and_replans(book01):
    """The paper's loop, forced: the arm 'fails' at the first lattice edge's first pose on the first
    attempt; the planner drops every edge through that hand placement and finds another path."""
    from pregrasp.push.planner import ArmFollow

    s, P = book01
    target = (-0.05, -0.315, 0.0)
    calls = []

    def follow(path):
        calls.append(path)
        if len(calls) == 1:
            i = int(np.flatnonzero(path.segment >= 1)[0])  # the first pose of the first lattice edge
            return ArmFollow("ik_failed", None, failed_pose=i, reason="forced failure")
        return ArmFollow("success", np.zeros((len(path.poses), 7)))

    r = PushPlanner(s, lattice=P.lattice).plan(target, follow=follow)
    assert r.success and r.replans == 1 and len(calls) == 2
    first, second = calls
    i = int(np.flatnonzero(first.segment >= 1)[0])
    banned = P.lattice.edges_through(first.poses[i], int(first.sides[i]))
    assert int(first.edges[first.segment[i]]) in banned  # the failing edge is among them
    assert not np.isin(second.edges[second.edges >= 0], banned).any()
    np.testing.assert_allclose(second.poses[-1], target, atol=1e-9)


def test_the_lattice_s_fft_correlation_counts_shared_cells_as_a_direct_correlation_does(rng):
    """The lattice's occupancy test (an FFT correlation in single precision, thresholded at 0.5)
    against scipy's direct correlation, for random occupancy grids and footprint kernels, sparse
    and dense: the same cells hit."""
    from scipy.signal import correlate2d

    from pregrasp.push.lattice import _correlator

    nx, ny, P = 60, 70, 20
    for density in (0.01, 0.3, 0.9):
        occ = rng.random((nx + 2 * P, ny + 2 * P)) < density
        hits = _correlator(occ, P, nx, ny)
        for kd in (0.02, 0.5, 1.0):
            ker = rng.random((2 * P + 1, 2 * P + 1)) < kd
            want = correlate2d(occ.astype(int), ker.astype(int), mode="valid") > 0
            np.testing.assert_array_equal(hits(ker), want)


def test_the_exact_footprint_test_is_conservative_against_coal(rng):
    """The lattice's exact test behind its cell correlation (_sat_blocked): random convex polygons
    at random poses against random obstacle polygons; wherever it says clear, coal's distance
    between the extruded polygons exceeds the grow distance, and it says blocked wherever they
    overlap. Its gap from the edges' supports, turned and shifted with the polygon, is the gap
    from the placed vertices (to rounding)."""
    import coal
    from scipy.spatial import ConvexHull

    from pregrasp.push.lattice import (
        _edge_supports,
        _obstacles,
        _packed,
        _sat_blocked,
        _sat_gap,
        _sat_gap_vertices,
    )

    def poly(c, r, n):
        p = c + rng.uniform(-r, r, (n, 2))
        return p[ConvexHull(p).vertices]

    def convex(p):
        pts = coal.StdVec_Vec3s()
        pts.extend([np.array([x, y, z]) for z in (0.0, 1.0) for x, y in p])
        return coal.Convex.convexHull(pts, False, "")

    grow, tf = 0.01, coal.Transform3s()
    said_clear = said_blocked = 0
    for _ in range(300):
        obj, obst = poly(np.zeros(2), 0.1, 6), poly(rng.uniform(-0.3, 0.3, 2), 0.1, 5)
        sample = np.array([[rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-np.pi, np.pi)]])
        node, th0 = rng.uniform(-0.1, 0.1, (1, 2)), rng.uniform(-np.pi, np.pi)
        packed = _packed([obj])
        hit = _sat_blocked(node, *packed, *_edge_supports(*packed), sample, th0, *_obstacles([obst]), grow)[0]
        # the polygon where the kernel puts it, for coal
        th = th0 + sample[0, 2]
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        R0 = np.array([[np.cos(th0), -np.sin(th0)], [np.sin(th0), np.cos(th0)]])
        placed = obj @ R.T + node[0] + R0 @ sample[0, :2]
        d = coal.distance(convex(placed), tf, convex(obst), tf, coal.DistanceRequest(), coal.DistanceResult())
        A, B = _packed([placed]), _packed([obst])
        gap = _sat_gap(
            A[0][0],
            len(placed),
            *(a[0] for a in _edge_supports(*A)),
            B[0][0],
            len(obst),
            *(b[0] for b in _edge_supports(*B)),
        )
        assert abs(gap - _sat_gap_vertices(placed, len(placed), obst, len(obst))) < 1e-12
        if not hit:
            assert d > grow - 1e-9
            said_clear += 1
        else:
            said_blocked += 1
        if d <= 0:
            assert hit
    assert said_clear > 30 and said_blocked > 30  # both answers were exercised


def test_a_book_passes_a_gap_only_its_rasterized_footprint_would_not():
    """book_04's walls leave a 23.5 cm gap for the 21 cm book: the cells both would touch close it
    (up to a cell of padding on each), the exact test behind them does not. The book gets through,
    and every edge through the gap keeps the stated clearance (coal on dense samples)."""
    s = shared_scene("book_04")
    P = PushPlanner(s, arm_aware=False)
    L = P.lattice
    f, status, _ = P.cost_field()
    assert status == "success"
    reach = np.isfinite(f.dist.reshape(-1))
    poses = L.node_pose(np.flatnonzero(reach))
    assert poses[:, 1].min() < -0.2  # past the walls (table y -0.13 to -0.07)
    in_gap = np.flatnonzero(
        np.isin(L.edge_u, np.flatnonzero(reach))
        & (np.abs(L.node_pose(L.edge_u)[:, 1] + 0.1) < 0.03)
        & (np.abs(np.cos(L.node_pose(L.edge_u)[:, 2])) < 0.2)
    )
    assert len(in_gap) > 0
    for e in np.random.default_rng(0).choice(in_gap, min(15, len(in_gap)), replace=False):
        assert _coal_clearance(s, _edge_poses(L, e)) >= L.options.clearance - 1e-6
