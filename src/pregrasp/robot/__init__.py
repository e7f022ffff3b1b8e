"""Robots: models from URDF + YAML, kinematics kernels, inverse kinematics."""

from .model import ArmChain, RobotModel, load_robot, shipped_robots

__all__ = ["ArmChain", "RobotModel", "load_robot", "shipped_robots"]
