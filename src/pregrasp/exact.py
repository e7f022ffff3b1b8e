"""Exact geometry through coal: placed shapes as coal shapes (each :class:`pregrasp.shapes.Shape`
gives its own: a mesh its convex hull) and rigid transforms as coal transforms -- one place for
the checkers that judge plans."""

from __future__ import annotations

import coal
import numpy as np


def coal_static(s) -> tuple[coal.CollisionGeometry, np.ndarray]:
    """A placed shape (a scene's box or mesh obstacle, any of :mod:`pregrasp.scene.collision`'s
    primitives) as its coal shape (:meth:`pregrasp.shapes.Shape.coal`) and world pose."""
    return s.shape.coal(), s.pose


def coal_tf(T: np.ndarray) -> coal.Transform3s:
    """A rigid transform (4, 4) as coal's (its binding reads the strided blocks as they are)."""
    return coal.Transform3s(T[:3, :3], T[:3, 3])


def distance(a, Ta: np.ndarray, b, Tb: np.ndarray) -> float:
    """Signed distance between two coal shapes at world poses Ta, Tb (negative: penetration)."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.enable_signed_distance = True
    return float(coal.distance(a, coal_tf(Ta), b, coal_tf(Tb), req, res))
