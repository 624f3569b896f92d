"""boundfit: guaranteed parameter estimation from bounded-error data with interval analysis."""

__version__ = "0.1.0"

from . import interval  # noqa: E402,F401
