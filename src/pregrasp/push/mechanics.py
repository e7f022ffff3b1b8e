"""Quasi-static pushing mechanics (paper Sec. V, Fig. 3; docs/design.md §4).

Model and assumptions:
- quasi-static: inertia is negligible (the coasting distance v^2 / (2 mu g) is far below a cell);
- uniform support pressure over the footprint, Coulomb friction mu_table with the table;
- the limit surface is the ellipsoid (f_x/f_max)^2 + (f_y/f_max)^2 + (m/m_max)^2 = 1 with
  f_max = mu_s m g and m_max = mu_s m g c, c the mean distance of the support area from its
  centroid; an applied wrench on it moves the object with the twist along its normal,
  (v_x, v_y, omega) ~ (f_x, f_y, m / c^2) (Lee & Cutkosky 1991; Howe & Cutkosky 1996);
- the hand touches one face at point contacts (two, spread by the hand's contact width) with
  Coulomb friction mu_finger; sticking contact.

Twists and wrenches here are in the object frame: (x, y, omega) with the moment about the
footprint's centroid (the object frame's origin). The four pushed sides are indexed 0..3: the hand
presses on the face whose outward normal is -x, -y, +x, +y, pushing the object toward +x, +y, -x,
-y of its own frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..cache import storable

SIDE_DIRECTIONS = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])  # push direction d_s


def c_rectangle(a: float, b: float) -> float:
    """c = (1/A) integral |r| dA for an a x b rectangle, closed form (docs/design.md §4)."""
    p, q = a / 2.0, b / 2.0
    d = np.hypot(p, q)
    return float(
        4.0
        / (a * b)
        * (p * q * d / 3.0 + p**3 / 6.0 * np.log((q + d) / p) + q**3 / 6.0 * np.log((p + d) / q))
    )


def c_numeric(inside, bounds: tuple[float, float, float, float], n: int = 400) -> float:
    """c for any footprint given by a vectorized membership test ``inside(x, y) -> bool`` within
    bounds (xmin, xmax, ymin, ymax): midpoint quadrature on an n x n grid, about its centroid."""
    x0, x1, y0, y1 = bounds
    xs = x0 + (np.arange(n) + 0.5) * (x1 - x0) / n
    ys = y0 + (np.arange(n) + 0.5) * (y1 - y0) / n
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    m = inside(X, Y)
    if not m.any():
        raise ValueError("the footprint has no area inside the given bounds")
    cx, cy = X[m].mean(), Y[m].mean()
    return float(np.hypot(X[m] - cx, Y[m] - cy).mean())


@dataclass(frozen=True)
class Contact:
    """A point contact on the object's boundary: position p and inward unit normal n (object frame)."""

    p: np.ndarray
    n: np.ndarray


def face_contacts(footprint: np.ndarray, side: int, halfwidth: float) -> list[Contact]:
    """Two contacts at +-halfwidth (clipped to the face) on the face pushed by ``side``, for a
    rectangular footprint (lx, ly) centred at the origin; one contact if halfwidth is 0."""
    d = SIDE_DIRECTIONS[side]
    t = np.array([-d[1], d[0]])
    half_face = 0.5 * (footprint[1] if side % 2 == 0 else footprint[0])
    depth = 0.5 * (footprint[0] if side % 2 == 0 else footprint[1])
    h = min(halfwidth, half_face)
    offsets = [0.0] if h == 0 else [-h, h]
    return [Contact(-depth * d + s * t, d.copy()) for s in offsets]


def wrench_cone(contacts: list[Contact], mu: float) -> np.ndarray:
    """Generators (K, 3) of the cone of wrenches (f_x, f_y, m) the contacts can apply: the edges
    of every contact's friction cone (half-angle atan(mu)), with their moments about the origin."""
    gens = []
    for c in contacts:
        t = np.array([-c.n[1], c.n[0]])
        for s in (-1.0, 1.0):
            f = c.n + s * mu * t
            f = f / np.linalg.norm(f)
            gens.append([f[0], f[1], c.p[0] * f[1] - c.p[1] * f[0]])
    return np.array(gens)


def motion_cone(wrenches: np.ndarray, c: float) -> np.ndarray:
    """Generators (K, 3) of the cone of object twists (v_x, v_y, omega): each wrench mapped
    through the normal of the ellipsoidal limit surface, (f_x, f_y, m) -> (f_x, f_y, m / c^2)."""
    return wrenches * np.array([1.0, 1.0, 1.0 / c**2])


def in_cone(generators: np.ndarray, v: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether v is a non-negative combination of the 3-D cone's generators (K, 3).

    Exact for cones with at most 4 generators in the plane-spanning cases that arise here: solved
    as a small non-negative least-squares problem."""
    from scipy.optimize import nnls

    lam, res = nnls(generators.T, v)
    return bool(res <= tol * max(1.0, np.linalg.norm(v)))


def dubins_curvature_range(cone: np.ndarray, side: int) -> tuple[float, float]:
    """Range [k_min, k_max] of omega / v for twists v d_s + omega (no sideways velocity) inside the
    motion cone: the paper's Fig. 3(d) subset, which makes the pushed object a Dubins car.

    The plane {sideways = 0} cuts the cone in a 2-D cone spanned by the generators lying on it
    and by the crossings of generator pairs of opposite sideways sign."""
    d = SIDE_DIRECTIONS[side]
    t = np.array([-d[1], d[0]])
    fwd = cone[:, :2] @ d
    side_v = cone[:, :2] @ t
    om = cone[:, 2]
    ratios = []
    for i in range(len(cone)):
        if abs(side_v[i]) < 1e-12 and fwd[i] > 1e-12:
            ratios.append(om[i] / fwd[i])
        for j in range(i + 1, len(cone)):
            if side_v[i] * side_v[j] < 0:
                a, b = abs(side_v[j]), abs(side_v[i])  # a g_i + b g_j has zero sideways part
                f = a * fwd[i] + b * fwd[j]
                if f > 1e-12:
                    ratios.append((a * om[i] + b * om[j]) / f)
    if not ratios:
        return 0.0, 0.0
    return float(min(ratios)), float(max(ratios))


def forward_curvature_bound(cone: np.ndarray, side: int) -> float:
    """Largest |omega| per unit forward speed over the whole motion cone (sideways motion allowed)."""
    d = SIDE_DIRECTIONS[side]
    fwd = cone[:, :2] @ d
    ok = fwd > 1e-12
    return float(np.max(np.abs(cone[ok, 2]) / fwd[ok])) if ok.any() else 0.0


@storable
@dataclass(frozen=True)
class PushModel:
    """Per-side pushing limits of one object: its motion cones and minimum turning radii."""

    footprint: np.ndarray  # (lx, ly), m
    c: float  # m
    mu_finger: float
    contact_halfwidth: float  # m
    cones: tuple[np.ndarray, ...]  # per side, (K, 3) twist generators
    curvature: np.ndarray  # (4, 2): [k_min, k_max] of omega / v per side, 1/m
    r_min: np.ndarray  # (4,) minimum turning radius per side, m (inf: cannot turn)

    @classmethod
    def for_rectangle(cls, footprint, mu_finger: float, contact_halfwidth: float = 0.04) -> PushModel:
        footprint = np.asarray(footprint, float)
        c = c_rectangle(*footprint)
        cones, curv = [], []
        for s in range(4):
            cone = motion_cone(wrench_cone(face_contacts(footprint, s, contact_halfwidth), mu_finger), c)
            cones.append(cone)
            curv.append(dubins_curvature_range(cone, s))
        curv = np.array(curv)
        kmax = np.minimum(np.abs(curv[:, 0]), np.abs(curv[:, 1]))  # symmetric turns both ways
        r_min = np.where(kmax > 1e-12, 1.0 / np.maximum(kmax, 1e-12), np.inf)
        return cls(footprint, c, mu_finger, contact_halfwidth, tuple(cones), curv, r_min)

    def twist_feasible(self, side: int, twist: np.ndarray, tol: float = 1e-9) -> bool:
        """Whether an object twist (v_x, v_y, omega) lies in the side's motion cone."""
        return in_cone(self.cones[side], np.asarray(twist, float), tol)
