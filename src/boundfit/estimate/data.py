"""Bounded-error data: measurements y_k = f(t_k, p) + e_k with e_k in known bounds.

Every form is reduced to the interval each model output must lie in,
f(t_k, p) in [y_lo_k, y_hi_k]:

* ``Data(inputs, y=y, error=E)``: |e_k| <= E (scalar or one bound per measurement), so
  f in [y - E, y + E];
* ``Data(inputs, y=y, error=(e_lo, e_hi))``: e_k in [e_lo, e_hi] (the paper's 0.5*rand is
  ``error=(0.0, 0.5)``), so f in [y - e_hi, y - e_lo];
* ``Data(inputs, y_lo=..., y_hi=...)``: interval-valued measurements.

The bounds are widened outward by one ulp where y - E is not exact, so the constraint set
contains every real parameter consistent with the data. Inputs (regressors such as an angle)
are arrays, or IntervalArrays when they are known only within bounds.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import interval as iv


class Data:
    """Measurements with their error bounds, reduced to intervals [y_lo, y_hi]."""

    def __init__(self, inputs: dict[str, Any] | None = None, y: Any = None,
                 error: Any = None, y_lo: Any = None, y_hi: Any = None):
        self.inputs = {name: _input(name, v) for name, v in (inputs or {}).items()}
        if y is not None:
            if y_lo is not None or y_hi is not None:
                raise ValueError("give either y with error, or y_lo and y_hi, not both")
            if error is None:
                raise ValueError("y needs an error bound: error=E or error=(e_lo, e_hi)")
            self.y = _finite_1d("y", y)
            e_lo, e_hi = _error_bounds(error, self.y.size)
            target = iv.IntervalArray(self.y) - iv.IntervalArray(e_lo, e_hi)
            self.y_lo, self.y_hi = target.lo.copy(), target.hi.copy()
            self.error = (e_lo, e_hi)
        else:
            if y_lo is None or y_hi is None:
                raise ValueError("give y with error=..., or both y_lo and y_hi")
            if error is not None:
                raise ValueError("error applies to y; interval data y_lo, y_hi carry their own")
            self.y_lo, self.y_hi = _finite_1d("y_lo", y_lo), _finite_1d("y_hi", y_hi)
            if self.y_lo.shape != self.y_hi.shape:
                raise ValueError(f"y_lo and y_hi have different lengths "
                                 f"({self.y_lo.size} and {self.y_hi.size})")
            bad = np.flatnonzero(self.y_lo > self.y_hi)
            if bad.size:
                raise ValueError(f"y_lo > y_hi at measurement {int(bad[0])} "
                                 f"({float(self.y_lo[bad[0]])!r} > {float(self.y_hi[bad[0]])!r})")
            self.y = None
            self.error = None
        if self.y_lo.size == 0:
            raise ValueError("the data have no measurements")
        for name, value in self.inputs.items():
            n = value.shape[0] if value.ndim else 1
            if value.ndim != 1 or n != self.y_lo.size:
                raise ValueError(f"input {name!r} has {n} values for {self.y_lo.size} "
                                 f"measurements")

    @property
    def n(self) -> int:
        """The number of measurements."""
        return self.y_lo.size

    def __repr__(self) -> str:
        inputs = ", ".join(f"{k}: {'interval' if isinstance(v, iv.IntervalArray) else 'float'}"
                           for k, v in self.inputs.items())
        return f"Data(n={self.n}, inputs={{{inputs}}}, y in [{self.y_lo.min():g}, {self.y_hi.max():g}])"


def _input(name: str, value: Any):
    if isinstance(value, iv.IntervalArray):
        return value
    return _finite_1d(f"input {name!r}", value)


def _finite_1d(name: str, value: Any) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be real numbers, got {arr.dtype}")
    arr = np.atleast_1d(arr.astype(float))
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-d (one value per measurement), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"{name} has a non-finite value ({float(arr[bad[0]])!r}) at measurement "
                         f"{int(bad[0])}")
    return arr


def _error_bounds(error: Any, n: int) -> tuple[np.ndarray, np.ndarray]:
    try:
        return _error_pair(error, n)
    except ValueError as exc:
        if "broadcast" in str(exc):
            raise ValueError(f"the error bounds have {np.size(error)} values for {n} "
                             "measurements (give one bound, or one per measurement)") from None
        raise


def _error_pair(error: Any, n: int) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(error, tuple):
        if len(error) != 2:
            raise ValueError("an asymmetric error is a pair (e_lo, e_hi)")
        e_lo = np.broadcast_to(_finite("error lower bound", error[0]), (n,))
        e_hi = np.broadcast_to(_finite("error upper bound", error[1]), (n,))
        bad = np.flatnonzero(e_lo > e_hi)
        if bad.size:
            raise ValueError(f"error lower bound > upper bound at measurement {int(bad[0])}")
        return e_lo, e_hi
    e = np.broadcast_to(_finite("error", error), (n,))
    bad = np.flatnonzero(e < 0)
    if bad.size:
        raise ValueError(f"error bounds must be >= 0, got {float(e[bad[0]])!r} at measurement "
                         f"{int(bad[0])}")
    return -e, e


def _finite(name: str, value: Any) -> np.ndarray:
    arr = np.asarray(value, dtype=float) if np.asarray(value).dtype.kind in "iuf" else None
    if arr is None:
        raise TypeError(f"{name} must be a number or an array of numbers")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite")
    return arr
