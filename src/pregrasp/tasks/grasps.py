"""A held object's grasp set: the grasps T_g (13) a task may hold its object by.

A book's hand holds its spine, the object's x axis at y = -width/2. The set is derived from the
scene's grasp (``object.grasp``, always a member), the hand's geometry and the task facts
(``grasp.spine_step``, ``grasp.turned_over``):

- **along the spine**: the grasp point moved by ``s`` along the object's x axis, every
  ``spine_step`` from the scene's grasp, wherever the grasping fingers (their collision geometry,
  in the tool frame) stay on the object and the object's centre of mass lies between them along
  the spine, so that the fingers' normal forces alone hold the object's weight without a twist in
  the grip: T_g(s) = T_g T_x(-s);
- **turned over**: the palm on the object's other face, the object turned a half turn about the y
  axis through its centre (which maps the book's box onto itself, its spine onto itself):
  T_g H T_x(-s), H = T(c) R_y(pi) T(-c) for the box's centre c (the book's frame is at its bottom
  face).
  In the goal the object is then turned over too, so that the hand places it as the scene's grasp
  would (:attr:`Grasp.T_object_goal`); only where the goal accepts that (a slot's
  ``turned_over``, default true; never a goal pose);
- **deeper out**: where a grasp's overhang band (:func:`overhang_band`) is empty (the hand needs
  more of the book over the edge than its centre of mass allows: a narrow book), the hand farther
  out from the spine along its approach axis (the tool's z), T_z(d) T_g, at the least depth d, every
  ``grasp.depth_step`` up to ``grasp.depth_max``, whose band holds an overhang and at which the
  closed hand (:func:`~pregrasp.robot.hand.close_hand`) still touches the book with every finger,
  each contact at least ``grasp.bite`` in from the spine. The palm is as near the spine as the
  band allows: a grasp whose band is not empty is not moved. The scene's grasp stays a member at
  its own depth.

A scene pins its single grasp by ``object.grasp.pinned: true``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import inverse, make_transform


def half_turn(obj) -> np.ndarray:
    """H: the half turn about the y axis through the centre of the object's parts (the middle of
    their hull points' bounding box), which maps a box onto itself."""
    pts = obj.extreme_points()
    c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    return make_transform(c) @ make_transform(rpy=(0.0, np.pi, 0.0)) @ make_transform(-c)


@dataclass(frozen=True)
class Grasp:
    """One member of a grasp set: ``index`` in the set, T_tool_object, the grasp point's offset
    ``offset`` (m) along the object's x axis from the scene's grasp, ``turned``: the palm on the
    object's other face, and ``T_object_goal``: how the object lies in its goal relative to the
    goal's pose (the half turn H with a turned grasp: the hand then places it as the scene's grasp
    would; else the identity)."""

    index: int
    T_tool_object: np.ndarray
    offset: float = 0.0
    turned: bool = False
    T_object_goal: np.ndarray = field(default_factory=lambda: np.eye(4))
    depth: float = 0.0  # m: the hand this much farther out from the spine than T_g's base grasp
    band: tuple[float, float] | None = None  # its overhang band (lo, hi), where the set computed it

    def to_dict(self) -> dict:
        return {
            "index": self.index,
            "offset_m": round(float(self.offset), 6),
            "turned_over": self.turned,
            "depth_m": round(float(self.depth), 6),
        }


@dataclass(frozen=True)
class DepthRule:
    """How far out from the spine a grasp may move (the module docstring's "deeper out"): every
    ``step`` up to ``most`` (m), each closed finger's contact at least ``bite`` (m) in from the
    spine; ``band(T_tool_object) -> (lo, hi)``: the grasp's overhang band."""

    step: float
    most: float
    bite: float
    band: object


def finger_span(robot, chain, T_tool_object: np.ndarray) -> tuple[float, float]:
    """The grasping fingers' extent (lo, hi) along the object's x axis (m, object frame) for the
    grasp T_tool_object: the corners of each finger body's bounding box (coal's local AABB, which
    contains it) at the robot's home posture, in the object frame."""
    from ..push.contact import hand_bodies

    T_object_tool = inverse(T_tool_object)
    xs = []
    for link, g, T_tool_g in hand_bodies(robot, chain):
        if link not in chain.fingers:
            continue
        g.computeLocalAABB()
        lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
        corners = np.array(
            [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        xs.append((T_object_tool @ T_tool_g @ corners.T)[0])
    if not xs:
        return 0.0, 0.0
    x = np.concatenate(xs)
    return float(x.min()), float(x.max())


def bites(scene, T_tool_object: np.ndarray, bite: float) -> bool:
    """Whether the scene's hand, closed onto its object held at T_tool_object, touches it with
    every finger, each contact at least ``bite`` (m) in from the spine (the object's y = -width/2)
    across the face. False for a hand without finger joints (nothing closes)."""
    from ..robot.hand import close_hand

    if scene.robot.groups[scene.arm].hand is None:
        return False
    closure = close_hand(scene.robot, scene.arm, scene.obj.parts, T_tool_object)
    if not all(closure.touching):
        return False
    T = inverse(T_tool_object)
    spine = -0.5 * float(scene.obj.footprint[1])
    return all((T[:3, :3] @ c.point + T[:3, 3])[1] - spine >= bite - 1e-9 for c in closure.contacts)


def _deeper(scene, T: np.ndarray, rule: DepthRule):
    """(T's band, (depth, T_z(depth) T, its band) or None): the least depth > 0 (module docstring)
    at which the band holds an overhang and the hand still bites, where T's own band is empty."""
    band = rule.band(T)
    if band[0] <= band[1] or rule.step <= 0:
        return band, None
    for k in range(1, int(np.floor(rule.most / rule.step + 1e-9)) + 1):
        d = round(k * rule.step, 6)
        Td = make_transform((0.0, 0.0, d)) @ T
        b = rule.band(Td)
        if b[0] <= b[1] and bites(scene, Td, rule.bite):
            return band, (d, Td, b)
    return band, None


def grasp_set(
    scene, chain, spine_step: float, turned_over: bool, depth: DepthRule | None = None
) -> list[Grasp]:
    """The object's grasps (module docstring), the scene's first. ``spine_step`` 0 keeps the
    scene's grasp point only; ``turned_over`` adds the turned grasps where the goal accepts a turned
    object; ``depth`` (None: every grasp at its base depth, no bands computed) moves a grasp whose
    band is empty farther out, where one holds."""
    obj = scene.obj
    T0 = obj.T_tool_object
    if obj.grasp_pinned or obj.kind != "book":
        return [Grasp(0, T0)]
    length = float(obj.footprint[0])
    com_x = float(obj.com[0])
    turns = [False]
    if turned_over and scene.goal.kind == "shelf_slot" and scene.shelf.turned_over:
        turns.append(True)
    offsets = [0.0]
    if spine_step > 0:
        k = int(np.floor(length / spine_step))
        offsets += [i * spine_step for i in range(-k, k + 1) if i != 0]
    H = half_turn(obj)
    out: list[Grasp] = []
    for turned in turns:
        for s in sorted(offsets, key=abs):
            T = T0 @ (H if turned else np.eye(4)) @ make_transform((-s, 0.0, 0.0))
            own = not (s or turned)  # the scene's own grasp is a member whatever its span
            if not own:
                lo, hi = finger_span(scene.robot, chain, T)
                on_book = lo >= -length / 2 - 1e-9 and hi <= length / 2 + 1e-9
                if not (on_book and lo <= com_x <= hi):
                    continue
            H_goal = H if turned else np.eye(4)
            offset = round(float(s), 6)
            if depth is None:
                out.append(Grasp(len(out), T, offset, turned, H_goal))
                continue
            band, deeper = _deeper(scene, T, depth)
            if deeper is None or own:  # the scene's own grasp stays a member at its own depth
                out.append(Grasp(len(out), T, offset, turned, H_goal, 0.0, band))
            if deeper is not None:
                d, Td, b = deeper
                out.append(Grasp(len(out), Td, offset, turned, H_goal, d, b))
    return out


STABLE_SLACK = 1e-6  # m: the band's upper end this far inside the stability margin's limit


def overhang_band(scene, chain, T_g: np.ndarray, margin: float, rise: float) -> tuple[float, float]:
    """(lo, hi): the overhangs of the spine beyond a table edge at which the book can be in S,
    held by T_g. ``lo`` from the hand: the least overhang from which on the hand holding the spine
    clears the table top by the optimizer's sphere tolerance (its spheres then clear it too), at
    the grasp and all the way up the lift ``rise``, by coal on the URDF's hand geometry every
    millimetre of both; ``hi`` from the book: its centre of mass ``margin`` (and
    :data:`STABLE_SLACK`) inside the edge. Empty
    (lo > hi) where no overhang does both."""
    import coal

    from ..chomp.constraints import table_edges
    from ..exact import coal_tf
    from ..push.contact import hand_bodies
    from ..robot.held import grasp_tool_pose
    from ..robot.spheres import SPHERE_TOLERANCE

    half_w = 0.5 * scene.obj.footprint[1]
    # a micron short of the margin: the pose at hi then passes the stability test, whose sums of
    # the edge's offset and the overhang round either way at exactly the margin
    hi = half_w - margin - STABLE_SLACK
    edge = table_edges(scene.table.size)[0]
    table = scene.table.box()
    g_table, tf_table = coal.Box(*table.size), coal_tf(table.T_world_box)
    hand = hand_bodies(scene.robot, chain)
    req = coal.DistanceRequest()
    grid = np.arange(0.0, 2 * half_w + 1e-9, 0.001)
    # the hand at the grasp and on its way up the lift (a finger that reaches under the top's slab
    # at a small overhang meets it from below as the book rises)
    rises = np.arange(0.0, rise + 1e-9, 0.001)
    # each body's bounding sphere (centre in the tool frame, radius): where its centre is farther
    # from the top's slab than the radius and the tolerance (and a millimetre for coal's own), the
    # body clears it and coal is not asked
    centres, radii = [], []
    for _, g, T_tool_g in hand:
        g.computeLocalAABB()
        centres.append(T_tool_g[:3, :3] @ np.asarray(g.aabb_center) + T_tool_g[:3, 3])
        radii.append(g.aabb_radius)
    centres, radii = np.array(centres), np.array(radii)
    T_box_world, half = inverse(table.T_world_box), 0.5 * np.asarray(table.size)
    lift = np.zeros((len(rises), 1, 3))
    lift[:, 0, 2] = rises

    def clear(o: float) -> bool:
        T = grasp_tool_pose(scene.T_world_object(edge.pose_at(0.0, o, half_w)), T_g)
        c = centres @ T[:3, :3].T + T[:3, 3] + lift  # (rises, bodies, 3), world
        q = c @ T_box_world[:3, :3].T + T_box_world[:3, 3]
        near = np.linalg.norm(np.maximum(np.abs(q) - half, 0.0), axis=-1) - radii
        for i, b in zip(*np.nonzero(near < SPHERE_TOLERANCE + 1e-3), strict=True):
            Th = T.copy()
            Th[2, 3] += rises[i]
            g, T_tool_g = hand[b][1], hand[b][2]
            d = coal.distance(g, coal_tf(Th @ T_tool_g), g_table, tf_table, req, coal.DistanceResult())
            if d < SPHERE_TOLERANCE:
                return False
        return True

    # the hand clears from just past the largest overhang at which it does not
    blocked = next((i for i in range(len(grid) - 1, -1, -1) if not clear(grid[i])), None)
    if blocked is None:
        lo = 0.0
    elif blocked + 1 < len(grid):
        lo = float(grid[blocked + 1])
    else:
        lo = np.inf
    return round(lo, 4), round(float(hi), 6)


def task_grasps(scene, chain, facts) -> list[Grasp]:
    """The grasp set of ``scene``'s arm (``chain``) under a task's ``facts``: :func:`grasp_set`
    with the facts' spine step, turned grasps and depth rule (a book's overhang band)."""
    rule = None
    if scene.obj.kind == "book":
        rule = DepthRule(
            facts.depth_step,
            facts.depth_max,
            facts.bite,
            lambda T: overhang_band(scene, chain, T, facts.stability_margin, facts.lifts[-1]),
        )
    return grasp_set(scene, chain, facts.spine_step, facts.turned_over, rule)


__all__ = [
    "DepthRule",
    "Grasp",
    "bites",
    "finger_span",
    "grasp_set",
    "half_turn",
    "overhang_band",
    "task_grasps",
]
