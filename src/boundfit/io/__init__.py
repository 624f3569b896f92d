"""Input and output for the command line: tables (CSV/TSV), TOML problems, safe model
expressions and result files.

The names below are imported on first use (PEP 562), so that a lower layer can import one
module of this package (``paving/archive.py`` writes through :mod:`.output_set`) without
loading the problem reader, which imports the estimators.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

TYPE_CHECKING = False
if TYPE_CHECKING:
    from .expression import ExpressionError as ExpressionError, parse_model as parse_model
    from .problem import (Problem as Problem, build_problem as build_problem,
                          load_config as load_config, load_data as load_data,
                          load_model as load_model)
    from .tables import InputError as InputError, read_table as read_table

_PUBLIC = {"ExpressionError": ".expression", "parse_model": ".expression",
           "Problem": ".problem", "build_problem": ".problem", "load_config": ".problem",
           "load_data": ".problem", "load_model": ".problem",
           "InputError": ".tables", "read_table": ".tables"}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    if name not in _PUBLIC:
        raise AttributeError(f"module 'boundfit.io' has no attribute {name!r}")
    value = getattr(import_module(_PUBLIC[name], __name__), name)
    globals()[name] = value
    return value
