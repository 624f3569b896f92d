"""numpy ufunc protocol: np.sin(X), np.add(X, 1.0), ... dispatch to the interval functions.

Only the plain call of the ufuncs in the table is supported (no ``out=``, ``where=``, no
``reduce``/``accumulate``/``outer`` methods: ``np.sum`` is the rigorous sum, see
:mod:`.protocol`); anything else raises a TypeError naming it.
"""

from __future__ import annotations

import numpy as np


def _table():
    """The model operations' ufuncs (from their records in :mod:`boundfit.expr.operations`,
    imported on the first ufunc call) and the array operations that are not model
    operations."""
    from ..expr.operations import OPERATIONS
    from . import arithmetic as ar, elementary as el, linalg, setops

    return {
        **{u: op.interval for op in OPERATIONS.values() if not op.exponent for u in op.ufuncs},
        np.positive: lambda x: x, np.power: el.power, np.reciprocal: ar.recip,
        np.minimum: setops.minimum, np.maximum: setops.maximum, np.matmul: linalg.matmul,
    }


_TABLE: dict | None = None


def dispatch_ufunc(ufunc, method, inputs, kwargs):
    global _TABLE
    if _TABLE is None:
        _TABLE = _table()
    func = _TABLE.get(ufunc)
    if func is None or method != "__call__":
        hint = " (numpy.sum is: the rigorous sum)" if (ufunc, method) == (np.add, "reduce") else ""
        raise TypeError(f"numpy.{ufunc.__name__}"
                        + (f".{method}" if method != "__call__" else "")
                        + f" is not supported on IntervalArray{hint}; the supported ufuncs "
                        "(called elementwise, without keywords) are "
                        + ", ".join(sorted(f"numpy.{u.__name__}" for u in _TABLE)))
    if kwargs:
        raise TypeError(f"numpy.{ufunc.__name__} on IntervalArray takes no keyword "
                        f"arguments (got {', '.join(kwargs)})")
    return func(*inputs)
