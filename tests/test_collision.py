"""Distance queries: exact boxes, the voxel field, and sphere / self-collision clearances."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pregrasp.geometry import make_transform
from pregrasp.scene.collision import Ball, Box, CollisionWorld, Cylinder, VoxelField, self_distances


def _random_boxes(rng, n):
    return [
        Box(
            f"b{i}",
            make_transform(rng.uniform(-0.5, 0.5, 3), rng.uniform(-np.pi, np.pi, 3)),
            rng.uniform(0.05, 0.4, 3),
        )
        for i in range(n)
    ]


def _brute_distance(box: Box, p):
    """Oracle: unsigned distance to the box surface by dense sampling of its six faces; the sign
    from whether the point is inside in the box frame."""
    h = box.size / 2
    u = np.linspace(-1, 1, 81)
    a, b = np.meshgrid(u, u, indexing="ij")
    faces = []
    for ax in range(3):
        o = [i for i in range(3) if i != ax]
        for s in (-1, 1):
            f = np.zeros((a.size, 3))
            f[:, ax] = s * h[ax]
            f[:, o[0]] = a.ravel() * h[o[0]]
            f[:, o[1]] = b.ravel() * h[o[1]]
            faces.append(f)
    F = np.concatenate(faces) @ box.T_world_box[:3, :3].T + box.T_world_box[:3, 3]
    d = np.linalg.norm(F - p, axis=1).min()
    loc = (p - box.T_world_box[:3, 3]) @ box.T_world_box[:3, :3]
    return -d if np.all(np.abs(loc) < h) else d


def test_box_distance_matches_dense_surface_sampling(rng):
    boxes = _random_boxes(rng, 4)
    world = CollisionWorld(boxes)
    pts = rng.uniform(-0.8, 0.8, (60, 3))
    d, _ = world.distance(pts)
    ref = np.array([min(_brute_distance(b, p) for b in boxes) for p in pts])
    # the sampled surface is 1/40 of a side apart: the oracle overestimates by < 0.4 cm
    np.testing.assert_allclose(d, ref, atol=6e-3)
    assert np.all(np.abs(d) <= np.abs(ref) + 1e-9)  # sampling can only overestimate |d|


def test_box_gradient_matches_finite_differences(rng):
    world = CollisionWorld(_random_boxes(rng, 10))
    pts = rng.uniform(-0.8, 0.8, (300, 3))
    d, g = world.distance(pts)
    h = 1e-6
    fd = np.stack(
        [(world.distance(pts + h * e)[0] - world.distance(pts - h * e)[0]) / (2 * h) for e in np.eye(3)],
        1,
    )
    ok = np.abs(fd - g).max(axis=1) < 1e-5
    # only points on a medial surface (equidistant to two faces or boxes) may disagree
    assert ok.mean() > 0.97
    np.testing.assert_allclose(np.linalg.norm(g, axis=1), 1.0, atol=1e-9)


def test_voxel_field_agrees_with_exact_box_to_a_voxel(rng):
    box = _random_boxes(rng, 1)[0]

    class Shape:
        def signed_distance(self, p):
            return CollisionWorld([box]).distance(p)[0]

        def bounds(self):
            return box.T_world_box[:3, 3] - 0.4, box.T_world_box[:3, 3] + 0.4

    res = 0.01
    vf = VoxelField.from_primitives([Shape()], resolution=res, padding=0.2)
    pts = box.T_world_box[:3, 3] + rng.uniform(-0.45, 0.45, (500, 3))
    dv, _ = vf.query(pts)
    de, _ = CollisionWorld([box]).distance(pts)
    assert np.abs(dv - de).max() < 1.5 * res


def test_voxel_gradient_is_the_interpolants_derivative(rng):
    cyl = Cylinder("c", make_transform((0.1, -0.2, 0.3), (0.4, 0.2, 0.0)), 0.05, 0.3)
    vf = VoxelField.from_primitives([cyl], resolution=0.01)
    pts = cyl.T_world_cyl[:3, 3] + rng.uniform(-0.25, 0.25, (200, 3))
    _, g = vf.query(pts)
    h = 1e-7
    fd = np.stack([(vf.query(pts + h * e)[0] - vf.query(pts - h * e)[0]) / (2 * h) for e in np.eye(3)], 1)
    ok = np.abs(fd - g).max(axis=1) < 1e-4
    assert ok.mean() > 0.95  # cell faces, where the interpolant has a kink, may disagree


def test_world_mixes_exact_boxes_and_voxels():
    box = Box("b", make_transform((1.0, 0, 0)), np.array([0.2, 0.2, 0.2]))
    cyl = Cylinder("c", make_transform((-1.0, 0, 0)), 0.1, 0.2)
    world = CollisionWorld([box], voxelized=[cyl], resolution=0.01)
    d, _ = world.distance(np.array([[0.8, 0, 0], [-0.8, 0, 0], [0.0, 0, 0]]))
    np.testing.assert_allclose(d[:2], [0.1, 0.1], atol=0.011)
    assert abs(d[2] - 0.9) < 0.011


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=6, max_size=6), st.floats(0.01, 0.2), st.floats(0.01, 0.2))
def test_self_distance_is_gap_between_spheres(xyz, ra, rb):
    c = np.array(xyz, float).reshape(1, 2, 3)
    d, u = self_distances(c, np.array([ra, rb]), np.array([[0, 1]]))
    gap = np.linalg.norm(c[0, 0] - c[0, 1]) - ra - rb
    assert abs(d[0, 0] - gap) < 1e-12
    if np.linalg.norm(c[0, 0] - c[0, 1]) > 1e-9:
        assert abs(np.linalg.norm(u[0, 0]) - 1) < 1e-9


def test_sphere_distances_subtract_radii(rng):
    world = CollisionWorld(_random_boxes(rng, 3))
    centers = rng.uniform(-1, 1, (4, 5, 3))
    radii = rng.uniform(0.01, 0.1, 5)
    d, g = world.sphere_distances(centers, radii)
    dp, gp = world.distance(centers.reshape(-1, 3))
    np.testing.assert_allclose(d, dp.reshape(4, 5) - radii)
    assert g.shape == (4, 5, 3)


def _coal_distance(shape, p):
    """Signed distance of point p to a shape by coal (an independent library): a tiny ball's
    distance plus its radius (coal's penetration depth inside)."""
    import coal

    if isinstance(shape, Box):
        g, T = coal.Box(*shape.size), shape.T_world_box
    elif isinstance(shape, Cylinder):
        g, T = coal.Cylinder(shape.radius, shape.length), shape.T_world_cyl
    else:
        g, T = coal.Sphere(shape.radius), make_transform(shape.center)
    r = 1e-4
    res = coal.DistanceResult()
    d = coal.distance(
        g,
        coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3])),
        coal.Sphere(r),
        coal.Transform3s(np.eye(3), np.ascontiguousarray(p, float)),
        coal.DistanceRequest(),
        res,
    )
    return d + r


def test_exact_cylinders_and_balls_match_coal_outside_and_the_closed_form_inside(rng):
    """Outside, the exact cylinder and ball distances agree with coal's to 1e-6; inside (where
    coal's EPA depth for curved shapes is only approximate) with the closed form min over faces."""
    cyl = Cylinder("c", make_transform((0.1, -0.2, 0.3), (0.4, 0.2, 0.1)), 0.05, 0.3)
    ball = Ball("s", np.array([0.5, 0.1, -0.2]), 0.08)
    for shape, c in ((cyl, cyl.T_world_cyl[:3, 3]), (ball, ball.center)):
        world = CollisionWorld([shape])
        pts = c + rng.uniform(-0.12, 0.12, (400, 3))
        d, _ = world.distance(pts)
        ref = np.array([_coal_distance(shape, p) for p in pts])
        out = ref > 1e-3
        np.testing.assert_allclose(d[out], ref[out], atol=1e-6)
        np.testing.assert_allclose(d[~out], shape.signed_distance(pts[~out]), atol=1e-12)
        assert (~out).sum() > 5  # some points inside


def test_exact_shape_gradients_match_finite_differences(rng):
    cyl = Cylinder("c", make_transform((0.1, -0.2, 0.3), (0.4, 0.2, 0.1)), 0.05, 0.3)
    world = CollisionWorld([cyl, Ball("s", np.array([0.5, 0.1, -0.2]), 0.08), *_random_boxes(rng, 2)])
    pts = rng.uniform(-0.6, 0.8, (400, 3))
    _, g = world.distance(pts)
    h = 1e-7
    fd = np.stack(
        [(world.distance(pts + h * e)[0] - world.distance(pts - h * e)[0]) / (2 * h) for e in np.eye(3)], 1
    )
    ok = np.abs(fd - g).max(axis=1) < 1e-5
    assert ok.mean() > 0.98  # medial surfaces (equidistant faces / shapes) have kinks


def test_world_without_drops_named_shapes():
    a = Box("a", make_transform((1.0, 0, 0)), np.array([0.2, 0.2, 0.2]))
    b = Ball("b", np.array([-1.0, 0, 0]), 0.1)
    w = CollisionWorld([a, b])
    p = np.array([[-0.8, 0.0, 0.0]])
    assert abs(w.distance(p)[0][0] - 0.1) < 1e-12
    assert abs(w.without(["b"]).distance(p)[0][0] - 1.7) < 1e-12
    assert w.without(["nope"]) is w


@pytest.mark.parametrize("kinds", [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)])
def test_the_broad_phase_bound_never_exceeds_coal_s_signed_distance(kinds, rng):
    """The exact checker's pair bound (pregrasp.broad_phase) against coal's signed distance, for
    random boxes, cylinders and spheres at random poses, apart and overlapping: never above it
    (1e-9: coal's own rounding), equal to it for sphere-sphere and sphere-box pairs and for two
    overlapping boxes (the separating axis theorem's penetration depth), and -inf where a pair with
    a cylinder may overlap (coal decides those)."""
    import coal
    from scipy.spatial.transform import Rotation

    from pregrasp.broad_phase import pair_bound, shape_arrays
    from pregrasp.exact import coal_tf

    def geom(k, d):
        return coal.Box(*d) if k == 0 else coal.Cylinder(d[0], d[1]) if k == 1 else coal.Sphere(d[0])

    exact = set(kinds) <= {0, 2} and kinds != (0, 0)
    overlapping = 0
    for _ in range(300):
        ga, gb = (geom(k, rng.uniform(0.01, 0.3, 3)) for k in kinds)
        kind, half, rad = shape_arrays([ga, gb])
        Ta, Tb = np.eye(4), np.eye(4)
        for T in (Ta, Tb):
            T[:3, :3] = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
        Tb[:3, 3] = rng.uniform(-0.3, 0.3, 3)
        lb = pair_bound(Ta, kind[0], half[0], rad[0], Tb, kind[1], half[1], rad[1], np.inf)
        d = coal.distance(ga, coal_tf(Ta), gb, coal_tf(Tb), coal.DistanceRequest(), coal.DistanceResult())
        assert lb <= d + 1e-9
        overlapping += d < 0
        if exact or (kinds == (0, 0) and d < 0):
            assert lb == pytest.approx(d, abs=1e-9)
        if 1 in kinds and d < 0:
            assert lb == -np.inf
    assert 30 < overlapping < 270  # both regimes were tried


def test_the_broad_phase_skips_a_pair_only_as_far_as_its_bound_allows(rng):
    """pair_bounds_kernel along a motion: a pair evaluated at one check point is skipped for the next
    j only while bound - j * delta stays above the margin; every value it fills is a lower bound on
    the true distance at that point when no body moves more than delta per step."""
    import coal

    from pregrasp.broad_phase import pair_bounds_kernel, shape_arrays
    from pregrasp.exact import coal_tf

    geoms = [coal.Box(0.1, 0.2, 0.05), coal.Cylinder(0.04, 0.3), coal.Box(0.5, 0.5, 0.02)]
    kind, half, rad = shape_arrays(geoms)
    M, delta, margin = 200, 0.01, 0.02
    T_dyn = np.tile(np.eye(4), (M, 2, 1, 1))
    # two bodies on random walks of at most delta / 2 per step each (relative motion <= delta)
    for b in range(2):
        step = rng.normal(size=(M, 3))
        step *= (0.5 * delta * rng.uniform(0.2, 1.0, M) / np.linalg.norm(step, axis=1))[:, None]
        T_dyn[:, b, :3, 3] = np.cumsum(step, axis=0) + [0.3 * b, 0.0, 0.25]
    T_sta = np.eye(4)[None].copy()
    pa, pb = np.array([0, 1, 0]), np.array([2, 2, 1])
    out = np.empty((M, 3))
    deltas = np.array([delta / 2, delta / 2, delta])
    pair_bounds_kernel(T_dyn, T_sta, pa, pb, kind, half, rad, deltas, margin, out)
    skipped = 0
    for m in range(M):
        for p in range(3):
            T = [T_dyn[m, i] if i < 2 else T_sta[0] for i in (pa[p], pb[p])]
            d = coal.distance(
                geoms[pa[p]], coal_tf(T[0]), geoms[pb[p]], coal_tf(T[1]), coal.DistanceRequest(),
                coal.DistanceResult(),
            )  # fmt: skip
            assert out[m, p] <= d + 1e-9
            skipped += m > 0 and out[m, p] >= margin and abs(out[m - 1, p] - deltas[p] - out[m, p]) < 1e-12
    assert skipped > 50  # the bodies were far enough apart for a bound to cover later points


def test_a_box_world_s_distance_is_the_culling_kernel_s_and_held_at_its_cap(rng):
    """A world of boxes only answers through the box-major kernel: the same distances and
    gradients as the general kernel (which culls shapes by chunks of points), exact below the cap
    and the cap itself (gradient +z) beyond it, for random worlds, points and caps."""
    from pregrasp.scene.collision import shapes_sdf_kernel

    for _ in range(20):
        boxes = [
            Box(
                f"b{i}",
                make_transform(rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3)),
                rng.uniform(0.05, 0.5, 3),
            )
            for i in range(int(rng.integers(1, 12)))
        ]
        world = CollisionWorld(boxes)
        pts = rng.uniform(-1.5, 1.5, (500, 3))
        cap = float(np.quantile(world.distance(pts)[0], rng.uniform(0.2, 0.8)))  # points on both sides
        d, g = world.distance(pts, cap)
        d_ref, g_ref = np.empty(len(pts)), np.empty((len(pts), 3))
        shapes_sdf_kernel(pts, 8, cap, world._kind, world._aR, world._at, world._ah, d_ref, g_ref)
        np.testing.assert_allclose(d, d_ref, atol=1e-12)
        np.testing.assert_allclose(g, g_ref, atol=1e-12)
        assert (d <= cap).all() and (d == cap).any() and (d < cap).any()
        np.testing.assert_array_equal(g[d == cap], np.tile([0.0, 0.0, 1.0], ((d == cap).sum(), 1)))


def _link_gap_by_pinocchio(scene, link, joint, values, box):
    """Oracle: coal's signed distance from ``link``'s URDF collision geometry (pinocchio's FK, the
    scene's other joints at its start) to a placed box, for each value of ``joint``."""
    import coal

    from pin_oracle import StartGeometry

    g = StartGeometry(scene)
    mine = [k for k in range(len(g.geom.geometryObjects)) if g.link_of(k) == link]
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    Tb = coal.Transform3s(box.T_world_box[:3, :3], box.T_world_box[:3, 3])
    out = []
    for v in values:
        g.set(joint, v)
        g.place()
        gaps = []
        for k in mine:
            T = g.T_world(k)
            tf = coal.Transform3s(T[:3, :3], T[:3, 3])
            shape = g.geom.geometryObjects[k].geometry
            gaps.append(coal.distance(shape, tf, coal.Box(*box.size), Tb, req, coal.DistanceResult()))
        out.append(min(gaps))
    return np.array(out)


def _high_table_scene(tmp_path):
    """book_01 with the table raised to 0.835 m, yawed, 0.87 m out (a generated scene's): the
    top passes about 2 cm under HERB's right shoulder, closer than its sphere cover reaches."""
    import yaml

    from pregrasp.scene.scene import load_scene, scenes_dir

    doc = yaml.safe_load((scenes_dir() / "book_01.yaml").read_text())
    doc["table"].update(center=[0.8678, -0.05], height=0.8347, yaw=-0.2049)
    doc["obstacles"] = []
    p = tmp_path / "high_table.yaml"
    p.write_text(yaml.safe_dump(doc))
    return load_scene(p)


def test_a_link_that_never_reaches_a_shape_ignores_it_and_the_proof_holds_by_pinocchio(tmp_path):
    """Under a table 2 cm below HERB's right shoulder, the shoulder's spheres reach into the table
    at the start (their cover protrudes), so every configuration would be in collision in the
    optimizer's model. apart_pairs proves the shoulder link (moved by joint 1 only) never touches
    the table over joint 1's whole range, and the arm's world then ignores the pair: the start is
    clear. The proof is checked by pinocchio and coal at 2001 values of joint 1, and a box put
    where the shoulder's geometry sweeps at another joint 1 value is not claimed apart."""
    from pregrasp.scene.arm_world import apart_pairs
    from pregrasp.scene.collision import Box

    s = _high_table_scene(tmp_path)
    chain = s.chain()
    j1, link = chain.joint_names[0], "right_wam1"
    table = s.table.box()
    assert (link, "table") in apart_pairs(s.static_shapes(), s.robot, chain, s.q_other)
    lo, hi = s.robot.joints[j1].lower, s.robot.joints[j1].upper
    gaps = _link_gap_by_pinocchio(s, link, j1, np.linspace(lo, hi, 2001), table)
    assert 0 < gaps.min() < 0.03
    # the shoulder's spheres alone: into the table at the start, so the pair's ignoring matters
    c, _ = chain.spheres(s.start_q)
    rows = [i for i, lk in enumerate(chain.sphere_links) if lk == link]
    d = table.signed_distance(c[0, rows]) - chain.sphere_radius[rows]
    assert d.min() < 0
    world = s.arm_world(chain)
    dist, _ = world.sphere_distances(c, chain.sphere_radius)
    assert dist.min() > 0
    # a box where the shoulder's geometry is with joint 1 turned 1 rad from its start
    q = s.start_q.copy()
    q[0] = q[0] + 1.0 if q[0] + 1.0 < hi else q[0] - 1.0
    centre = chain.link_poses(q)[0, chain.frame_index(link), :3, 3]
    box = Box("in_the_sweep", np.block([[np.eye(3), centre[:, None]], [np.zeros(3), 1.0]]), np.full(3, 0.05))
    assert _link_gap_by_pinocchio(s, link, j1, [q[0]], box)[0] < 0
    assert (link, "in_the_sweep") not in apart_pairs([*s.static_shapes(), box], s.robot, chain, s.q_other)


def test_attached_spheres_pair_with_every_sphere_that_moves_apart_from_them_but_the_hand_s():
    """A held object's spheres are checked against each chain sphere that is not on the holding
    hand's links and that a joint moves the tool frame does not (the rest move with them), each
    attached sphere against every such one."""
    from pregrasp import load_robot

    c = load_robot("herb").chain("right_arm")
    S0, f = len(c.sphere_names), c.tool_frame
    hand = tuple(c.fingers)
    rng = np.random.default_rng(3)
    held = c.with_attached_spheres(
        f, rng.normal(size=(4, 3)), np.full(4, 0.02), [f"o{i}" for i in range(4)], hand
    )
    got = {tuple(p) for p in held.self_pairs[len(c.self_pairs) :].tolist()}
    apart = [
        a
        for a in range(S0)
        if c.sphere_links[a] not in hand
        and any(c.sphere_moved_by[a][j] != c.frame_moved_by[f][j] for j in range(c.dof))
    ]
    assert got == {(a, S0 + k) for k in range(4) for a in apart}
    assert len(got) == len(held.self_pairs) - len(c.self_pairs)  # no pair twice
    assert 0 < len(apart) < S0  # the hand's and the wrist-fixed spheres are left out
