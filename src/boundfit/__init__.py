"""boundfit: guaranteed parameter estimation from bounded-error data with interval analysis."""

__version__ = "0.1.0"

from . import interval  # noqa: E402,F401
from .expr import (Model, TracingError, atan, cos, exp, log, model, pown, sin, sqr,  # noqa: E402
                   sqrt, tan)

from .estimate import Data, GlobalLSQResult, feasible_set, global_lsq  # noqa: E402
from .paving import FeasibleSet  # noqa: E402

__all__ = ["interval", "Data", "feasible_set", "FeasibleSet", "global_lsq", "GlobalLSQResult",
           "model", "Model", "TracingError", "sqrt", "exp", "log", "sin", "cos",
           "tan", "atan", "sqr", "pown"]
