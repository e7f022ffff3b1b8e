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
  ``turned_over``, default true; never a goal pose).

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

    def to_dict(self) -> dict:
        return {"index": self.index, "offset_m": round(float(self.offset), 6), "turned_over": self.turned}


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


def grasp_set(scene, chain, spine_step: float, turned_over: bool) -> list[Grasp]:
    """The object's grasps (module docstring), the scene's first. ``spine_step`` 0 keeps the
    scene's grasp point only; ``turned_over`` adds the turned grasps where the goal accepts a turned
    object."""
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
            if s or turned:  # the scene's own grasp is a member whatever its span
                lo, hi = finger_span(scene.robot, chain, T)
                on_book = lo >= -length / 2 - 1e-9 and hi <= length / 2 + 1e-9
                if not (on_book and lo <= com_x <= hi):
                    continue
            out.append(Grasp(len(out), T, round(float(s), 6), turned, H if turned else np.eye(4)))
    return out


__all__ = ["Grasp", "finger_span", "grasp_set", "half_turn"]
