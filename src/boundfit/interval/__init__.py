"""Rigorous, vectorized interval arithmetic (IEEE 1788-2015 set-based flavour, binary64).

>>> from boundfit import interval as iv
>>> iv.interval(1, 2) * iv.interval(-3, 4)
[-6, 8]
"""

from .arithmetic import add, div, div_extended, mul, neg, recip, sub
from .array import IntervalArray, as_interval, concatenate, empty, entire, interval, stack
from .elementary import abs, exp, log, pow, pown, sqr, sqrt
from .linalg import matmul
from .rounding import RoundingModeError, check_rounding_mode
from .setops import disjoint, equal, hull, interior, intersect, maximum, minimum, subset
from .trig import atan, cos, sin, tan

__all__ = [
    "IntervalArray", "interval", "empty", "entire", "as_interval", "stack", "concatenate",
    "add", "sub", "mul", "div", "div_extended", "neg", "recip",
    "abs", "sqr", "sqrt", "exp", "log", "pown", "pow", "sin", "cos", "tan", "atan",
    "minimum", "maximum", "hull", "intersect", "subset", "interior", "disjoint", "equal",
    "matmul", "check_rounding_mode", "RoundingModeError",
]
