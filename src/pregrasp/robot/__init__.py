"""Robots: models from URDF + YAML (:mod:`.loading`), kinematics kernels, inverse kinematics."""

from .loading import load_robot, robots_dir, shipped_robots
from .model import ArmChain, RobotModel

__all__ = ["ArmChain", "RobotModel", "load_robot", "robots_dir", "shipped_robots"]
