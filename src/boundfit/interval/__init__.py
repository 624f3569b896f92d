"""Rigorous, vectorized interval arithmetic (IEEE 1788-2015 set-based flavour, binary64).

>>> from boundfit import interval as iv
>>> x = iv.interval(1, 2) * iv.interval(-3, 4)
>>> x
interval(-6, 8)
>>> print(x)
[-6, 8]
>>> import numpy as np
>>> np.sum(iv.IntervalArray([0.1, 0.2]))       # the exact sum of the doubles, enclosed
interval(0.3, 0.30000000000000004)

IntervalArray takes part in numpy's ufunc and function protocols (np.sin, np.sum, np.dot,
np.concatenate, np.where, ...): docs/interval_array.md.
"""

from .atan2 import atan2, atan2_rev
from .arithmetic import add, div, div_extended, mul, neg, recip, sub
from .array import IntervalArray, as_interval, empty, entire, interval
from .combine import concatenate, stack, where
from .convert import enclose
from .elementary import abs, exp, log, pow, pown, sqr, sqrt
from .hyperbolic import cosh, cosh_rev, sinh, sinh_rev, tanh, tanh_rev
from .linalg import dot, matmul
from .reverse import (abs_rev, atan_rev, cos_rev, exp_rev, log_rev, mul_rev, mul_rev_to_pair,
                      pow_rev1, pow_rev2, pown_rev, sin_rev, sqr_rev, sqrt_rev, tan_rev)
from .rounding import RoundingModeError, check_rounding_mode
from .setops import disjoint, equal, hull, interior, intersect, maximum, minimum, subset
from .summation import sum
from .trig import atan, cos, sin, tan

__all__ = [
    "IntervalArray", "interval", "empty", "entire", "as_interval", "stack", "concatenate", "where",
    "enclose", "sum", "dot",
    "add", "sub", "mul", "div", "div_extended", "neg", "recip",
    "abs", "sqr", "sqrt", "exp", "log", "pown", "pow", "sin", "cos", "tan", "atan",
    "atan2", "sinh", "cosh", "tanh",
    "minimum", "maximum", "hull", "intersect", "subset", "interior", "disjoint", "equal",
    "matmul", "check_rounding_mode", "RoundingModeError",
    "sqr_rev", "abs_rev", "pown_rev", "sqrt_rev", "exp_rev", "log_rev", "atan_rev", "sin_rev",
    "cos_rev", "tan_rev", "mul_rev", "mul_rev_to_pair", "pow_rev1", "pow_rev2",
    "atan2_rev", "sinh_rev", "cosh_rev", "tanh_rev",
]
