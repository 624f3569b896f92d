"""Input and output for the command line: tables (CSV/TSV), TOML problems, safe model
expressions and result files."""

from .expression import ExpressionError, parse_model
from .problem import Problem, build_problem, load_config, load_data, load_model
from .tables import InputError, read_table

__all__ = ["ExpressionError", "InputError", "Problem", "build_problem", "load_config",
           "load_data", "load_model", "parse_model", "read_table"]
