"""Studies: a grid of runs of one case, and what each metric's accuracy costs in wall time."""
from .driver import EXECUTORS, run_study
from .spec import load_study

__all__ = ["EXECUTORS", "load_study", "run_study"]
