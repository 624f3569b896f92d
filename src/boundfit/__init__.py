"""boundfit: guaranteed parameter estimation from bounded-error data with interval analysis."""

__version__ = "0.1.0"

from . import interval  # noqa: E402,F401
from .expr import (Model, TracingError, atan, cos, exp, log, model, pown, sin, sqr,  # noqa: E402
                   sqrt, tan)

__all__ = ["interval", "model", "Model", "TracingError", "sqrt", "exp", "log", "sin", "cos",
           "tan", "atan", "sqr", "pown"]
