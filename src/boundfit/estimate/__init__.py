"""The estimation front door: bounded-error data and guaranteed feasible sets."""

from .data import Data
from .feasible import feasible_set

__all__ = ["Data", "feasible_set"]
