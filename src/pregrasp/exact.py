"""Exact geometry through coal: the collision shapes (box, cylinder, sphere; a mesh as its convex
hull, :mod:`pregrasp.shapes`) as coal shapes and rigid transforms as coal transforms -- one place
for the checkers that judge plans."""

from __future__ import annotations

import coal
import numpy as np

from .shapes import mesh_coal


def coal_shape(kind: str, dims) -> coal.CollisionGeometry:
    """A primitive: 'box' (full sizes), 'cylinder' (radius, length along z) or 'sphere' (radius,)."""
    if kind == "box":
        return coal.Box(*map(float, dims))
    if kind == "cylinder":
        return coal.Cylinder(float(dims[0]), float(dims[1]))
    if kind == "sphere":
        return coal.Sphere(float(dims[0]))
    raise ValueError(f"unknown primitive {kind!r}")


def coal_geometry(g) -> coal.CollisionGeometry:
    """A robot link's collision shape (a :class:`pregrasp.robot.model.Geometry`) as coal's."""
    if g.kind == "mesh":
        return mesh_coal(g.mesh)
    return coal_shape(g.kind, g.dims)


def coal_static(s) -> tuple[coal.CollisionGeometry, np.ndarray]:
    """A scene's static shape (a box or a :class:`~pregrasp.scene.collision.MeshShape`) as a coal
    shape and its world pose."""
    if hasattr(s, "mesh"):
        return mesh_coal(s.mesh), np.asarray(s.T_world_mesh, float)
    return coal.Box(*map(float, s.size)), np.asarray(s.T_world_box, float)


def coal_tf(T: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def distance(a, Ta: np.ndarray, b, Tb: np.ndarray) -> float:
    """Signed distance between two coal shapes at world poses Ta, Tb (negative: penetration)."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.enable_signed_distance = True
    return float(coal.distance(a, coal_tf(Ta), b, coal_tf(Tb), req, res))
