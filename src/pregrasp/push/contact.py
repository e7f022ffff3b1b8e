"""The pushing hand's contact with the pushed face, derived from the hand's collision geometry.

The hand pushes with its tool axis along the push direction pitched down by ``pitch``, its tool y
axis along the face (the fingers' spread), rolled about the tool axis and yawed slightly. For each
candidate orientation, the tool frame's height above the table is set so that the hand's lowest
point clears the table by ``table_clearance``, and its distance behind the face so that the fingers
press into the face by exactly ``contact_depth`` (bisection on coal's exact signed distance). An
orientation is kept when, there:

- every other hand link is at least ``clearance`` from the object and from the table;
- the fingers touch the object only on the pushed face (coal's witness points lie in its plane),
  above its lowest tenth;
- two finger groups press, one either side of the face's centre line, equally (the hand's roll and
  yaw are chosen for it): the mechanics' two contacts, spread ``2 h``.

The result is one rigid transform, T_face_tool, the same for every pushed face of the object (the
face frame: origin at the face's centre on the table, x into the object, z up), and the spread h
the mechanics use (paper Sec. V: two finger contacts at +-h). Units: m, rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from ..cache import remember, storable
from ..errors import PregraspInputError
from ..exact import coal_tf
from ..geometry import inverse
from .mechanics import SIDE_DIRECTIONS

CONTACT_DEPTH = 0.001  # m: how far the finger pads press into the face (stated; the checker allows 2 mm)
TABLE_CLEARANCE = 0.004  # m: the hand's lowest point above the table while pushing
CLEARANCE = 0.003  # m: every non-contact hand link from the object


@storable
@dataclass(frozen=True)
class PushContact:
    """Where the tool frame sits relative to a pushed face (see the module docstring)."""

    T_face_tool: np.ndarray  # (4, 4)
    pitch: float  # rad below horizontal
    halfwidth: float  # m: half the spread of the two contact groups along the face
    contact_links: tuple[str, ...]  # the hand links that touch the face
    depth: float  # m: contact depth

    def standoff(self) -> float:
        """Distance of the tool frame's origin behind the face (m)."""
        return -float(self.T_face_tool[0, 3])

    def height(self) -> float:
        return float(self.T_face_tool[2, 3])


def hand_bodies(robot, chain) -> list[tuple[str, coal.CollisionGeometry, np.ndarray]]:
    """Collision primitives rigidly attached to the tool frame (the hand: links moved by no joint
    after the last one), as (link, coal geometry, T_tool_geometry)."""
    F = chain.link_poses(chain.home)[0]
    T_tool_world = inverse(F[chain.tool_frame])
    last = chain.frame_moved_by[:, -1] & (chain.frame_moved_by.sum(axis=1) == chain.dof)
    rigid = {chain.frame_names[f] for f in np.flatnonzero(last) if chain.frame_joint[f] < 0}
    rigid.add(chain.frame_names[chain.joint_frame[-1]])  # the last joint's own link moves with the hand
    out = []
    for g in robot.geometry:
        if g.link in rigid:
            T = T_tool_world @ F[chain.frame_index(g.link)] @ g.T_link_geom
            out.append((g.link, g.shape.coal(), T))
    return out


def same_hand(robot, chain_a, chain_b, robot_b=None, tol: float = 1e-6) -> bool:
    """Whether two arms (of ``robot``, or the second of ``robot_b``) carry the same hand: the same
    collision primitives (kind, dimensions) at the same poses in their tool frames, link for link
    in the robot file's order."""
    a, b = hand_bodies(robot, chain_a), hand_bodies(robot_b or robot, chain_b)
    if len(a) != len(b):
        return False
    for (_, ga, Ta), (_, gb, Tb) in zip(a, b, strict=True):
        if type(ga) is not type(gb) or np.abs(Ta - Tb).max() > tol:
            return False
        for attr in ("halfSide", "radius", "halfLength"):
            if hasattr(ga, attr) and np.max(np.abs(np.subtract(getattr(ga, attr), getattr(gb, attr)))) > tol:
                return False
    return True


def pushing_groups(robot, arm: str) -> tuple[str, ...]:
    """The groups of ``robot`` that can push with the hand of group ``arm``: ``arm`` first, then
    every other group whose hand is the same (:func:`same_hand`; HERB's left arm)."""
    mine = robot.chain(arm)
    return (arm, *(g for g in robot.groups if g != arm and same_hand(robot, mine, robot.chain(g))))


def _support_z(geom: coal.CollisionGeometry, T: np.ndarray) -> float:
    """Lowest world z of a primitive placed at T."""
    if isinstance(geom, coal.Box):
        h = np.asarray(geom.halfSide)
        return float(T[2, 3] - np.abs(T[2, :3]) @ h)
    if isinstance(geom, coal.Cylinder):
        a = T[:3, 2]
        r, hl = geom.radius, geom.halfLength
        return float(T[2, 3] - abs(a[2]) * hl - r * np.sqrt(max(0.0, 1 - a[2] ** 2)))
    if isinstance(geom, coal.Sphere):
        return float(T[2, 3] - geom.radius)
    pts = np.asarray(geom.points())  # a mesh's hull
    return float(np.min(pts @ T[2, :3] + T[2, 3]))


def _orientation(pitch: float, roll: float, yaw: float) -> np.ndarray:
    """Tool axes in the face frame: z along +x pitched down, y along the face, then rolled about
    the tool z axis and yawed about the vertical."""
    zt = np.array([np.cos(pitch), 0.0, -np.sin(pitch)])
    yt = np.array([0.0, 1.0, 0.0])
    R = np.column_stack([np.cross(yt, zt), yt, zt])
    c, s = np.cos(roll), np.sin(roll)
    R = R @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ R


_CONTACTS: dict = {}  # push_contact's, by content (at most CONTACTS_KEPT)
CONTACTS_KEPT = 64


def push_contact(robot, chain, obj) -> PushContact:
    """:func:`derive_push_contact` for a scene's arm and object, remembered for the process by
    content: the hand's collision geometry in the tool frame, the fingers and the object's parts
    (an edited object or hand is derived anew; every scene of one robot and book shares one)."""
    links = {link for link, _, _ in hand_bodies(robot, chain)}
    F = chain.link_poses(chain.home)[0]
    T_tool_world = inverse(F[chain.tool_frame])
    key = (
        tuple(
            (
                g.link,
                g.kind if g.mesh is None else str(g.mesh.file),
                tuple(np.round(g.dims, 9)),
                np.round(T_tool_world @ F[chain.frame_index(g.link)] @ g.T_link_geom, 9).tobytes(),
            )
            for g in robot.geometry
            if g.link in links
        ),
        tuple(chain.fingers),
        tuple(
            (p.kind, tuple(np.round(p.dims, 9)), np.round(p.T_object_part, 9).tobytes()) for p in obj.parts
        ),
    )
    return remember(
        _CONTACTS, key, lambda: derive_push_contact(robot, chain, obj, chain.fingers), CONTACTS_KEPT
    )


def derive_push_contact(
    robot,
    chain,
    obj,
    fingers: tuple[str, ...],
    pitches=None,
    rolls=None,
    depth: float = CONTACT_DEPTH,
    table_clearance: float = TABLE_CLEARANCE,
    clearance: float = CLEARANCE,
) -> PushContact:
    """The push contact of a hand on an object's faces (module docstring): over a grid of pitch and
    roll, with the yaw that makes the two finger groups (either side of the face's centre line)
    press equally, the pose with both contacts in the middle part of the face (not at its top
    edge) and the widest spread; where no roll about the tool's z within 0.4 rad works, the same
    about a quarter turn (a gripper closing along the tool's x, as the UR5's of example-robot-data).
    Raises PregraspInputError naming the robot when none works."""
    pitches = np.linspace(0.1, 1.0, 10) if pitches is None else pitches
    base = np.linspace(-0.4, 0.4, 9)
    roll_sets = [base, np.pi / 2 + base] if rolls is None else [rolls]  # a quarter turn: plates along x
    bodies = hand_bodies(robot, chain)
    contacts = [(link, g, Tb) for link, g, Tb in bodies if link in set(fingers)]
    if not contacts:
        raise PregraspInputError(
            robot.name, f"{chain.group} fingers", "are not links of the hand", "finger links"
        )
    height = max(p.T_object_part[2, 3] + (p.dims[2] / 2 if p.kind == "box" else p.dims[0]) for p in obj.parts)
    face = coal.Box(0.2, 0.6, height)  # the object behind the face plane x = 0 (x into the object)
    T_face = np.eye(4)
    T_face[:3, 3] = (0.1, 0.0, height / 2)
    table = coal.Box(1.0, 1.0, 0.1)
    T_table = np.eye(4)
    T_table[2, 3] = -0.05
    req = coal.DistanceRequest()
    tf_face, tf_table = coal_tf(T_face), coal_tf(T_table)

    def dist(g, T, other, tf_other, res=None):
        return coal.distance(
            g, coal_tf(T), other, tf_other, req, res if res is not None else coal.DistanceResult()
        )

    def place(R):
        """T_face_tool with axes R, its lowest point table_clearance above the table, pushed so the
        contact fingers press ``depth`` into the face; None if they cannot reach it."""
        T = np.eye(4)
        T[:3, :3] = R
        T[2, 3] = table_clearance - min(_support_z(g, T @ Tb) for _, g, Tb in bodies)

        def deepest(x):
            T[0, 3] = x
            return min(dist(g, T @ Tb, face, tf_face) for _, g, Tb in contacts)

        lo, hi = -0.4, 0.1
        if not (deepest(lo) > -depth > deepest(hi)):
            return None
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if deepest(mid) > -depth else (lo, mid)
        T[0, 3] = 0.5 * (lo + hi)
        return T

    def groups(T):
        """(distance, witness) of the nearest contact finger on each side (-y, +y) of the face."""
        out = {}
        for _, g, Tb in contacts:
            res = coal.DistanceResult()
            d = dist(g, T @ Tb, face, tf_face, res)
            w = np.asarray(res.getNearestPoint2())
            side = 1 if (T @ Tb)[1, 3] > 0 else 0
            if side not in out or d < out[side][0]:
                out[side] = (d, w)
        return out

    best = None
    for rolls in roll_sets:  # the second only where the first finds nothing
        for pitch in pitches:
            for roll in rolls:
                yaw, T = 0.0, None
                for _ in range(8):  # yaw the hand until both sides press equally
                    T = place(_orientation(pitch, roll, yaw))
                    if T is None:
                        break
                    g = groups(T)
                    if len(g) < 2:
                        T = None
                        break
                    (d0, w0), (d1, w1) = g[0], g[1]
                    spread = w1[1] - w0[1]
                    if spread <= 0.02:
                        T = None
                        break
                    if abs(d1 - d0) < 1e-4:
                        break
                    # a small yaw (about +z) moves the +y side back by y * yaw: turn toward the far side
                    yaw -= float(np.clip((d1 - d0) / spread, -0.05, 0.05))
                if T is None:
                    continue
                g = groups(T)
                (d0, w0), (d1, w1) = g[0], g[1]
                ok = max(d0, d1) < -0.5 * depth  # both sides press
                for w in (w0, w1):  # on the face, in its middle part (not at its top edge)
                    ok &= abs(w[0]) < 2e-3 and 0.1 * height <= w[2] <= height + 1e-3
                touching = []
                for link, gg, Tb in bodies:
                    if dist(gg, T @ Tb, table, tf_table) < table_clearance - 1e-4:
                        ok = False
                    d = dist(gg, T @ Tb, face, tf_face)
                    if d < 0.5 * clearance:
                        if link not in {c[0] for c in contacts}:
                            ok = False
                        touching.append(link)
                    elif d < clearance and link not in {c[0] for c in contacts}:
                        ok = False
                if not ok:
                    continue
                h = float(min(-w0[1], w1[1]))
                centred = abs(0.5 * (w0[2] + w1[2]) - 0.5 * height)
                key = (round(h, 3), -centred)
                if best is None or key > best[0]:
                    best = (key, PushContact(T.copy(), float(pitch), h, tuple(sorted(set(touching))), depth))
        if best is not None:
            break
    if best is None:
        raise PregraspInputError(
            robot.name,
            f"{chain.group} hand",
            "finds no pose at which two of its fingers push an object face either side of its centre",
            "a hand whose fingers can reach below its palm",
        )
    return best[1]


def face_frames(footprint, poses: np.ndarray, sides: np.ndarray) -> np.ndarray:
    """T_table_face (M, 4, 4) of the pushed faces: origin at the centre of the face on the table,
    x along the push direction (into the object), z up."""
    poses = np.atleast_2d(poses)
    sides = np.asarray(sides).reshape(-1)
    d = SIDE_DIRECTIONS[sides]
    depth = 0.5 * np.where(sides % 2 == 0, footprint[0], footprint[1])
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    dw = np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], 1)
    T = np.tile(np.eye(4), (len(poses), 1, 1))
    T[:, :2, 0] = dw
    T[:, :2, 1] = np.stack([-dw[:, 1], dw[:, 0]], 1)
    T[:, :2, 3] = poses[:, :2] - dw * depth[:, None]
    return T


def push_hand_frames(contact, poses: np.ndarray, sides: np.ndarray, obj) -> np.ndarray:
    """T_table_tool of the pushing hand for object poses (M, 3) and sides (M,): the hand's push
    contact (:class:`PushContact`) on the pushed face's frame."""
    return face_frames(obj.footprint, poses, sides) @ contact.T_face_tool
