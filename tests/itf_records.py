"""Reading ITF1788 records (test_itf1788.py, test_reverse.py): hex bounds to intervals."""

from __future__ import annotations

import numpy as np

from boundfit import interval as iv

INF = float("inf")


def bounds(value) -> tuple[float, float]:
    """(lo, hi) of an interval given in hex; the empty set (None) is (+inf, -inf)."""
    return (INF, -INF) if value is None else (float.fromhex(value[0]), float.fromhex(value[1]))


def bound_arrays(values) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.array([bounds(v) for v in values], dtype=float).reshape(-1, 2).T
    return lo, hi


def intervals(values) -> iv.IntervalArray:
    """One IntervalArray holding the given hex intervals, empty sets included."""
    lo, hi = bound_arrays(values)
    empty = lo > hi
    order = np.argsort(empty, kind="stable")            # nonempty first, then empty
    stacked = iv.concatenate([iv.IntervalArray(lo[~empty], hi[~empty]),
                              iv.empty(int(empty.sum()))])
    return stacked[np.argsort(order)]
