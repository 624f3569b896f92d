"""Pavings: SIVIA with contractors, and FeasibleSet results (inner/boundary/outer boxes)."""

from .result import FeasibleSet
from .numpy_constraints import relaxed_hull
from .sivia import MemoryModel, PavingRun, default_max_memory, sivia

__all__ = ["FeasibleSet", "PavingRun", "sivia", "relaxed_hull", "MemoryModel", "default_max_memory"]
