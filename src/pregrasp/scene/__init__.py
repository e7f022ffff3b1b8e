"""Scenes (YAML data) and the collision world built from them."""

from .collision import Ball, Box, CollisionWorld, Cylinder, VoxelField, self_distances
from .scene import Scene, check_scene, load_scene, shipped_scenes

__all__ = [
    "Ball",
    "Box",
    "CollisionWorld",
    "Cylinder",
    "Scene",
    "VoxelField",
    "check_scene",
    "load_scene",
    "self_distances",
    "shipped_scenes",
]
