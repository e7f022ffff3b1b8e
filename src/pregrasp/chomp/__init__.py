"""CHOMP with trajectory-wide constraints, a free start on the table constraint, and start costs."""

from .constraints import TablePlaneConstraint, TablePoseConstraint
from .optimizer import Chomp, ChompOptions, ChompResult, TransportProblem, straight_line
from .start_costs import JointStartCost, PlanarFieldStartCost

__all__ = [
    "Chomp",
    "ChompOptions",
    "ChompResult",
    "JointStartCost",
    "PlanarFieldStartCost",
    "TablePlaneConstraint",
    "TablePoseConstraint",
    "TransportProblem",
    "straight_line",
]
