"""The pregrasp planners (Reconfiguration, Pre-Grasp and Start-Set CHOMP) and their validation."""

from .book import ALGORITHMS, BookTask, PlanResult, book_task, plan

__all__ = ["ALGORITHMS", "BookTask", "PlanResult", "book_task", "plan"]
