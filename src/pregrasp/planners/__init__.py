"""What the pipeline (:mod:`pregrasp.pipeline`) is built from, below the tasks: the result and its
stages (:mod:`.result`), the whole motion as checked segments (:mod:`.segments`), the exact
whole-robot checker (:mod:`.validate`), the sampled planners' fast checker (:mod:`.sphere_check`),
free motions and tool lines (:mod:`.motion`), and plan files (:mod:`.files`)."""

from .result import PlanResult, Stage

__all__ = ["PlanResult", "Stage"]
