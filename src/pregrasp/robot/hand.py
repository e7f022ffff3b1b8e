"""A hand that closes on an object, and what its grasp needs of friction.

Closing (:func:`close_hand`): each finger's joints, from the palm out, move toward the limits the
hand closes toward (its ``closes_toward``: the BarrettHand's upper, the Panda's lower) until the
finger touches the object, the BarrettHand's breakaway: a joint stops where a link it moves
touches; where that link is the one next to the joint (the proximal link), the next joint of the
finger goes on; where it is a link further out (the distal), the finger stops. A joint that meets
its limit (less the planning margin) first stays there and the next goes on. Contact is where
coal's distance between the finger's collision shapes and the object's parts reaches zero, found
by bisection to :data:`ANGLE_TOLERANCE`: the closed fingers touch and do not press in. The
contacts are the touching shapes' corners within :data:`CONTACT_GAP` of the object (a pad flat on
a face touches at its four corners, an edge at its two ends), or a round shape's nearest point.

The grasp's quality (:func:`friction_needed`): the least friction coefficient at the closed
fingers' contacts with which they hold the object against a load (its weight and its inertia in
the transport's accelerations), each finger pressing with at most its share
(:func:`grip_weights`: the shares with which the fingers' squeeze balances, a thumb opposite two
fingers pressing with twice each one's force, as the simulator's servos do) of what its joints'
torques give at its contact (:func:`finger_forces`: the URDF's efforts over their levers): the
contacts' friction cones (a polyhedral cone of :data:`CONE_EDGES` edges inscribed in the circular
one, so the figure is an upper bound, exact within 1 / cos(pi / CONE_EDGES)) must balance the
load's force and its moment about the object's centre of mass; a linear program per coefficient,
bisected, over the convex hull of the loads. The contacts are points without torsional friction,
so the figure is conservative where a real contact is a patch.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
from scipy import sparse
from scipy.optimize import linprog, lsq_linear
from scipy.spatial import ConvexHull, QhullError

from ..cache import remember
from ..exact import coal_tf
from .model import RobotModel

ANGLE_TOLERANCE = 1e-4  # rad (m for a sliding finger): a closed finger joint this close to its contact
SCAN_STEP = 0.02  # rad: the closing scan's step before the bisection (a finger link moves < 3 mm)
SLIDE_STEP = 0.002  # m: the same for a sliding finger (a parallel gripper's)
CONTACT_GAP = 5e-4  # m: a closed finger link this close to the object is in contact with it
CONE_EDGES = 8
MU_MAX = 5.0  # a grasp that needs more than this holds by no real friction
MU_TOLERANCE = 5e-3  # the friction coefficient's bisection: the figure is this close above the least
SHORTEST_ADDED = 16  # friction_needed: loads not held at a candidate, added to its few per round
LOAD_THINNING = 8  # load_scale's first linear program takes every this-many-th load (and the hull's)
BALANCE_WEIGHT = 1e3  # the grip shares' balance against their evenness (grip_weights)


@dataclass(frozen=True)
class Contact:
    link: str
    finger: int
    point: np.ndarray  # the object's surface point, in the tool frame (m)
    normal: np.ndarray  # unit, in the tool frame: the direction the finger presses the object in


@dataclass(frozen=True)
class Closure:
    q: np.ndarray  # (J,) the hand's joints closed (HandSpec.joints order)
    contacts: tuple[Contact, ...]
    touching: tuple[bool, ...]  # per finger: whether it reached the object

    def to_dict(self) -> dict:
        return {
            "q": np.round(self.q, 6).tolist(),
            "fingers_touching": [bool(t) for t in self.touching],
            "contacts": [
                {
                    "link": c.link,
                    "finger": c.finger,
                    "point_tool": np.round(c.point, 6).tolist(),
                    "normal_tool": np.round(c.normal, 6).tolist(),
                }
                for c in self.contacts
            ],
        }


def finger_poses(robot: RobotModel, group: str, q: np.ndarray) -> dict[str, np.ndarray]:
    """T_tool_link of every link the hand's joints move, its joints at q (HandSpec.joints order):
    the hand chain's FK kernel, the arm at home (the fingers' poses in the tool frame do not depend
    on it). Its frames and the tool's pose at home are worked out once per robot and group."""
    key = ("finger_placement", group)
    if key not in robot.memo:
        g = robot.groups[group]
        chain = robot.hand_chain(group)
        frames = {lk: chain.frame_index(lk) for lk in robot.moved_links(g.hand.joints)}
        robot.memo[key] = (chain, frames, np.linalg.inv(robot.link_poses()[g.tool_frame]))
    chain, frames, T_tool_world = robot.memo[key]
    P = chain.link_poses(np.asarray(q, float)[None])[0]
    return {lk: T_tool_world @ P[f] for lk, f in frames.items()}


class _HandGeometry:
    """The hand's finger shapes placed in the tool frame for finger joint values, and their
    distances to an object's parts held at T_tool_object."""

    def __init__(self, robot: RobotModel, group: str, parts, T_tool_object: np.ndarray):
        g = robot.groups[group]
        self.robot, self.group, self.hand = robot, group, g.hand
        self.moved = {j: robot.moved_links([j]) for j in g.hand.joints}
        links = set().union(*self.moved.values())
        self.shapes = [
            (geo.link, geo.shape.coal(), geo.T_link_geom) for geo in robot.geometry if geo.link in links
        ]
        self.parts = [(p.shape.coal(), coal_tf(T_tool_object @ p.T_object_part)) for p in parts]
        self._req = coal.DistanceRequest()
        self._point = coal.Sphere(1e-6)  # a corner, for its distance to the object

    def placed(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """T_tool_link of every finger link with the hand's joints at q."""
        return finger_poses(self.robot, self.group, q)

    def _near(self, q: np.ndarray, links):
        """(link, shape, T_tool_shape, part, part's transform, distance, coal's result) of every
        shape of ``links`` against every part, the hand's joints at q."""
        T = self.placed(q)
        for link, shape, T_lg in self.shapes:
            if link not in links:
                continue
            T_shape = T[link] @ T_lg
            tf = coal_tf(T_shape)
            for part, ptf in self.parts:
                res = coal.DistanceResult()
                d = float(coal.distance(shape, tf, part, ptf, self._req, res))
                yield link, shape, T_shape, part, ptf, d, res

    def distances(self, q: np.ndarray, links) -> list[tuple[float, str, coal.DistanceResult]]:
        """(distance, link, coal's result) of every shape of ``links`` to every part."""
        return [(d, link, res) for link, _, _, _, _, d, res in self._near(q, links)]

    def contacts(self, q: np.ndarray, finger_of: dict) -> list[Contact]:
        """The closed fingers' contacts with the object: of every finger shape within CONTACT_GAP
        of it, its corners (a box's eight, a mesh's hull vertices) within CONTACT_GAP of it, so
        that a pad flat on a face touches at its four corners and an edge at its two ends (a
        patch, as a point contact per corner); where no corner is that close (a round shape), the
        nearest point. Each: the object's surface point and the direction the finger presses."""
        out = []
        for link, shape, T_shape, part, ptf, d, res in self._near(q, set(finger_of)):
            if d > CONTACT_GAP:
                continue
            found = []
            for c in _corners(shape) @ T_shape[:3, :3].T + T_shape[:3, 3]:
                r = coal.DistanceResult()
                if coal.distance(self._point, coal_tf(_at(c)), part, ptf, self._req, r) <= CONTACT_GAP:
                    found.append(r)
            for r in found or [res]:
                n = np.asarray(r.normal, float)  # coal: from the finger (its corner) toward the object
                out.append(
                    Contact(link, finger_of[link], np.asarray(r.getNearestPoint2()), n / np.linalg.norm(n))
                )
        return out

    def nearest(self, q: np.ndarray, links) -> tuple[float, str]:
        d, link, _ = min(self.distances(q, links), key=lambda r: r[0])
        return d, link


def _corners(shape) -> np.ndarray:
    """A finger shape's corners in its own frame: a box's eight, a convex mesh's vertices; none for
    a round shape (its contact is its nearest point)."""
    if isinstance(shape, coal.Box):
        h = np.asarray(shape.halfSide, float)
        return np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
    if isinstance(shape, coal.ConvexBase):
        return np.asarray(shape.points(), float).reshape(-1, 3)
    return np.zeros((0, 3))


def _at(p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def close_hand(robot: RobotModel, group: str, parts, T_tool_object: np.ndarray) -> Closure:
    """The hand of ``group`` closed onto the object's ``parts`` held at T_tool_object (module
    docstring): the joints' values and the contacts."""
    geo = _HandGeometry(robot, group, parts, T_tool_object)
    hand = geo.hand
    chain = robot.hand_chain(group)
    q = hand.open.astype(float).copy()
    touching = []
    for finger in hand.fingers:
        touched = False
        for j in finger:
            k = hand.joints.index(j)
            links = geo.moved[j]
            own = robot.joints[j].child

            def gap(v, k=k, links=links):
                qq = q.copy()
                qq[k] = v
                return geo.nearest(qq, links)

            sign = hand.sign
            start = q[k]
            end = float(chain.upper[k] if sign > 0 else chain.lower[k])  # the planning margin inside
            step = SCAN_STEP if robot.joints[j].turns else SLIDE_STEP
            d, who = gap(start)
            if d <= 0.0:  # already touching where this joint starts
                touched = True
                if who != own:
                    break
                continue
            u, hit, span = 0.0, None, abs(end - start)  # u: how far it has closed
            while u < span:  # scan, then bisect the first step that reaches the object
                nxt = min(u + step, span)
                d, who = gap(start + sign * nxt)
                if d <= 0.0:
                    hit = (u, nxt)
                    break
                u = nxt
            if hit is None:
                q[k] = end
                continue
            a, b = hit
            while b - a > ANGLE_TOLERANCE:
                m = 0.5 * (a + b)
                if gap(start + sign * m)[0] > 0.0:
                    a = m
                else:
                    b = m
            q[k] = start + sign * a
            b = start + sign * b
            touched = True
            if gap(b)[1] != own:  # a link further out touched: the finger stops
                break
        touching.append(touched)
    finger_of = {robot.joints[j].child: fi for fi, f in enumerate(hand.fingers) for j in f}
    return Closure(q, tuple(geo.contacts(q, finger_of)), tuple(touching))


def grip_weights(contacts, fingers: int) -> np.ndarray:
    """Each finger's share (fingers,) of the hand's force, the largest 1, with which the closed
    fingers' pushes balance (the sum of their forces along their contacts' normals zero, within
    1 % of a finger's), the shares otherwise as even as that allows (least squares from all equal,
    non-negative): a thumb opposite two fingers presses with twice each finger's force, so that the
    squeeze pushes the object nowhere. A finger without a contact gets 0."""
    N = np.zeros((3, fingers))
    for c in contacts:
        N[:, c.finger] += c.normal
    counts = np.bincount([c.finger for c in contacts], minlength=fingers).astype(float)
    N /= np.maximum(counts, 1.0)
    touching = (counts > 0).astype(float)
    A = np.vstack([BALANCE_WEIGHT * N, np.diag(touching)])
    w = lsq_linear(A, np.concatenate([np.zeros(3), touching]), bounds=(0.0, np.inf)).x * touching
    return w / w.max() if w.max() > 0 else w


def finger_forces(robot: RobotModel, group: str, closure: Closure) -> np.ndarray:
    """The most normal force (N) each finger presses with at its contact: its turning joints'
    torques (the URDF's efforts) over their levers to the contact point (the distance from the
    joint's axis), a sliding joint's effort itself, the least over the finger's joints; 0 for a
    finger without a contact."""
    hand = robot.groups[group].hand
    T = finger_poses(robot, group, closure.q)  # T_tool_link, the joints' child links
    out = np.zeros(len(hand.fingers))
    for f, joints in enumerate(hand.fingers):
        points = [c.point for c in closure.contacts if c.finger == f]
        if not points:
            continue
        p = np.mean(points, axis=0)
        force = np.inf
        for j in joints:
            J = robot.joints[j]
            if not J.turns:  # a sliding finger presses with its effort itself
                force = min(force, J.effort)
                continue
            Tc = T[J.child]  # the joint's frame is its child link's (the motion at the origin)
            axis, origin = Tc[:3, :3] @ J.axis, Tc[:3, 3]
            lever = np.linalg.norm(np.cross(axis, p - origin))
            if lever > 1e-6:
                force = min(force, J.effort / lever)
        out[f] = force if np.isfinite(force) else 0.0
    return out


def _cone_edges(n: np.ndarray, mu: float) -> np.ndarray:
    """CONE_EDGES unit-normal-scaled edges of the polyhedral friction cone about n (inscribed)."""
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    ang = 2 * np.pi * np.arange(CONE_EDGES) / CONE_EDGES
    return n[None] + mu * (np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2)


def _balance(contacts, mu: float, tip_force, com: np.ndarray, base: np.ndarray, extra=None, each=False):
    """The linear program of the grasp's balance: contact forces within the cones of ``mu``,
    finger f's normal force at most ``tip_force[f]``, balancing every load (force, tool frame)
    applied at the centre of mass ``com``, a block of the same contacts per load. Without
    ``extra``: whether they balance every load of ``base`` (0.0, else -1.0); with it: the largest
    lam in [0, 1] with which they balance every base_j + lam extra_j (-1.0 where none does); with
    ``each`` as well, each load's own largest lam_j (an array; the blocks are independent, so
    maximizing their sum maximizes each; None where some base_j is not balanced)."""
    E = np.concatenate([_cone_edges(c.normal, mu) for c in contacts])  # (K, 3)
    P = np.repeat(np.array([c.point for c in contacts]) - com, CONE_EDGES, axis=0)
    A = np.hstack([E, np.cross(P, E)]).T  # (6, K): wrench per unit of each edge's weight (unit normal force)
    fingers = np.repeat([c.finger for c in contacts], CONE_EDGES)
    present = np.unique(fingers)
    rows = np.array([(fingers == f).astype(float) for f in present])  # normal force per finger
    cap = np.broadcast_to(np.asarray(tip_force, float), (int(fingers.max()) + 1,))[present]
    n, K = len(base), A.shape[1]
    A_eq, A_ub = sparse.block_diag([A] * n), sparse.block_diag([rows] * n)
    cost, bounds = np.zeros(n * K), [(0, None)] * (n * K)
    if extra is not None:  # lam last: A x_j + [extra_j, 0] lam(_j) = -[base_j, 0]
        cols = [np.concatenate([F, np.zeros(3)])[:, None] for F in extra]
        lam = sparse.block_diag(cols) if each else sparse.csr_matrix(np.concatenate(cols))
        m = lam.shape[1]
        A_eq = sparse.hstack([A_eq, lam])
        A_ub = sparse.hstack([A_ub, sparse.csr_matrix((n * len(present), m))])
        cost, bounds = np.append(cost, -np.ones(m)), [*bounds, *[(0.0, 1.0)] * m]
    r = linprog(
        cost,
        A_ub=A_ub,
        b_ub=np.tile(cap, n),
        A_eq=A_eq,
        b_eq=np.concatenate([np.concatenate([-F, np.zeros(3)]) for F in base]),
        bounds=bounds,
        method="highs",
    )
    if each:
        return r.x[-n:] if r.status == 0 else None
    if r.status != 0:
        return -1.0
    return 0.0 if extra is None else float(r.x[-1])


def _holds(contacts, mu: float, tip_force, com: np.ndarray, loads: np.ndarray) -> bool:
    """Whether the contacts balance every load at ``mu`` (:func:`_balance`): one linear program."""
    return _balance(contacts, mu, tip_force, com, loads) == 0.0


def _hull_indices(loads: np.ndarray) -> np.ndarray:
    """The indices of the loads whose balance implies every other's: the vertices of their convex
    hull (the wrenches the contacts can give at a coefficient are a convex set, so it holds every
    load iff it holds these); all of them where they span no volume."""
    if len(loads) < 5:
        return np.arange(len(loads))
    try:
        return ConvexHull(loads).vertices
    except QhullError:  # flat or degenerate: every load
        return np.arange(len(loads))


def _extreme(loads: np.ndarray) -> np.ndarray:
    """The loads at :func:`_hull_indices`."""
    return loads[_hull_indices(loads)]


def _least(contacts, tip_force, com: np.ndarray, loads: np.ndarray, lo: float = 0.0, hint=None) -> float:
    """The bisection: the least coefficient (within MU_TOLERANCE above it) with which the contacts
    hold every load, searched above ``lo`` (0, or one at which they are known not to); inf where
    even MU_MAX does not. With ``hint`` (a coefficient near the answer: the same grasp's need for
    a like load), the bracket is found from it outward first, in steps doubling from
    4 x MU_TOLERANCE, so that a need near the hint takes a few programs, not the dozen of a
    bisection from [lo, MU_MAX]."""
    hi = None
    if hint is not None and lo < hint < MU_MAX:
        step = 4 * MU_TOLERANCE
        if _holds(contacts, hint, tip_force, com, loads):
            hi = hint
            while True:  # down until it fails, or to lo (known to fail, or 0: asked)
                m = hi - step
                if m <= lo:
                    if lo == 0.0 and _holds(contacts, 0.0, tip_force, com, loads):
                        return 0.0
                    break
                if not _holds(contacts, m, tip_force, com, loads):
                    lo = m
                    break
                hi, step = m, 2 * step
        else:
            lo = hint
            while lo + step < MU_MAX:  # up until it holds
                if _holds(contacts, lo + step, tip_force, com, loads):
                    hi = lo + step
                    break
                lo, step = lo + step, 2 * step
    if hi is None:
        if not _holds(contacts, MU_MAX, tip_force, com, loads):
            return float("inf")
        if lo == 0.0 and _holds(contacts, 0.0, tip_force, com, loads):
            return 0.0
        hi = MU_MAX
    while hi - lo > MU_TOLERANCE:
        m = 0.5 * (lo + hi)
        if _holds(contacts, m, tip_force, com, loads):
            hi = m
        else:
            lo = m
    return hi


def holds(contacts, mu: float, tip_force, com: np.ndarray, loads: np.ndarray) -> bool:
    """Whether the contacts hold every load (K, 3) at the friction coefficient ``mu`` (the terms of
    :func:`friction_needed`): one linear program over the loads' convex hull's vertices."""
    if not contacts:
        return False
    return _holds(contacts, mu, tip_force, com, _extreme(np.atleast_2d(np.asarray(loads, float))))


def load_scale(contacts, mu: float, tip_force, com: np.ndarray, base: np.ndarray, extra: np.ndarray) -> float:
    """The largest lam in [0, 1] with which the contacts hold every load base_j + lam extra_j
    (each (K, 3); the terms of :func:`friction_needed`) at the friction coefficient ``mu``; -1
    where they do not hold even ``base``. The loads are linear in lam, so the lams at which all
    are held form an interval from 0 (a slowed motion's loads, its weight plus its inertia over
    k^2, are held for every k from sqrt(1 / lam) on), and lam is one linear program over them. It
    is solved over a few of them first (the vertices of the loads' convex hull at lam 1, and
    every LOAD_THINNING-th: a lam over fewer loads bounds it from above), and the loads at that
    lam checked all together (:func:`holds`); where some fail, their hull's vertices are added
    and it is solved again. Where every load is held as it is (lam 1: a held motion the grip
    survives as timed, the common case), one linear program over their hull says so first."""
    base, extra = np.atleast_2d(np.asarray(base, float)), np.atleast_2d(np.asarray(extra, float))
    if not contacts:
        return -1.0
    if holds(contacts, mu, tip_force, com, base + extra):
        return 1.0

    def vertices(L: np.ndarray) -> set[int]:
        return set(_hull_indices(L).tolist())

    # a weight turning with the object has one norm: every one is a vertex of its hull, so the
    # weights alone are thinned (the loads checked all together below make lam exact)
    some = vertices(base + extra) | set(range(0, len(base), LOAD_THINNING)) | {len(base) - 1}
    while True:
        idx = np.array(sorted(some))
        lam = _balance(contacts, mu, tip_force, com, base[idx], extra[idx])
        at = base + lam * extra
        if lam < 0.0 or len(idx) == len(base) or holds(contacts, mu, tip_force, com, at):
            return lam
        more = vertices(at) - some
        some |= more if more else set(range(len(base)))


_NEEDS: dict = {}  # friction_needed's of one load, by content (at most NEEDS_KEPT)
NEEDS_KEPT = 256


def friction_needed(contacts, tip_force, com: np.ndarray, loads: np.ndarray, hint=None) -> float:
    """The least friction coefficient with which the contacts hold every load (module docstring),
    within MU_TOLERANCE above it; ``tip_force``: the most normal force of each finger (N; one
    number: every finger's); ``loads`` (K, 3): the forces on the object at its centre of mass
    ``com`` (tool frame) that the fingers must balance (its weight and inertia: m (g - a)). inf
    where even MU_MAX does not (too few contacts, or a moment the fingers' forces cannot balance).
    ``hint``: a coefficient near the answer (:func:`_least`).

    The loads are independent (each its own block of the LP), so the figure is the largest of
    theirs. It is searched for the largest load alone first (small LPs; on HERB's plans the
    largest load is the one that needs the most), then every load is checked at it in one LP;
    where some other load needs more, the SHORTEST_ADDED loads that fall shortest of being held
    join it and their need is searched above, until every load holds (ur5e_book_01's transport,
    415 loads on the hull: 3 large programs, 0.77 s, where the bisection over all of them took 12,
    2.3 s). A single
    load's figure is remembered for the process by content (rounded to 1e-9: a grasp's weight at
    rest is the same load in every plan of it)."""
    loads = _extreme(np.atleast_2d(np.asarray(loads, float)))
    if not contacts:
        return float("inf")
    if len(loads) == 1:
        key = (
            np.round([np.concatenate([c.point, c.normal, [c.finger]]) for c in contacts], 9).tobytes(),
            np.round(np.atleast_1d(np.asarray(tip_force, float)), 9).tobytes(),
            np.round(com, 9).tobytes(),
            np.round(loads, 9).tobytes(),
        )
        return remember(_NEEDS, key, lambda: _least(contacts, tip_force, com, loads, hint=hint), NEEDS_KEPT)
    k = int(np.argmax(np.linalg.norm(loads, axis=1)))
    mu = friction_needed(contacts, tip_force, com, loads[k : k + 1], hint=hint)
    if not np.isfinite(mu):
        return mu  # inf for one load: inf for all
    # the need of a few loads bounds the need of all from below; where some other load is not held
    # at it, the loads that fall shortest of it (one program: how much of each is held) join the few
    # and their need is searched above it, until every load holds (a few large programs, not a
    # bisection's dozen of them)
    few = [k]
    while not _holds(contacts, mu, tip_force, com, loads):
        held = _balance(contacts, mu, tip_force, com, np.zeros_like(loads), loads, each=True)
        worst = [] if held is None else [j for j in np.argsort(held) if held[j] < 1.0 and j not in few]
        if not worst:  # the two programs disagree at their tolerances: the plain search decides
            return _least(contacts, tip_force, com, loads, lo=mu)
        few += worst[:SHORTEST_ADDED]
        mu = _least(contacts, tip_force, com, loads[few], lo=mu, hint=mu + MU_TOLERANCE)
        if not np.isfinite(mu):
            return mu
    return mu


__all__ = [
    "Closure",
    "Contact",
    "close_hand",
    "finger_forces",
    "finger_poses",
    "friction_needed",
    "grip_weights",
    "holds",
    "load_scale",
]
