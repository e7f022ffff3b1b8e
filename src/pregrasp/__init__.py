"""pregrasp: pregrasp manipulation as trajectory optimization (Lee, Dogar, Dragan, Srinivasa,
RSS 2013), rebuilt: push reconfiguration, CHOMP with start costs, and their joint planning."""

from .errors import PregraspInputError
from .robot import ArmChain, RobotModel, load_robot

__version__ = "0.1.0"
__all__ = ["ArmChain", "PregraspInputError", "RobotModel", "load_robot"]
