"""The results' shared conventions: the plain-attribute repr of ``scipy.optimize.OptimizeResult``
and the point test of ``contains``.

Both :class:`~boundfit.paving.result.FeasibleSet` and
:class:`~boundfit.estimate.global_lsq.GlobalLSQResult` print as a title line and one
``name: value`` line per attribute, the names right-aligned, a value of several lines indented
under its first (as scipy prints an ``OptimizeResult``).
"""

from __future__ import annotations

import numbers
from decimal import Decimal
from typing import Any, Sequence

import numpy as np

from ..interval import convert
from ..interval.printing import plain_repr


def attribute_repr(title: str, fields: Sequence[tuple[str, str]]) -> str:
    """``title`` then one ``name: value`` line per field, names right-aligned."""
    width = max((len(name) for name, _ in fields), default=0)
    lines = [title]
    for name, value in fields:
        first, *rest = str(value).split("\n") or [""]
        lines.append(f"  {name:>{width}s}: {first}")
        lines.extend(" " * (width + 4) + line for line in rest)
    return "\n".join(lines)


def point_in_params(point: Any, params: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """``point`` (a dict parameter -> value, or a sequence in ``params`` order) as the
    (n,) float arrays (lo, hi) that enclose it: a float as it is, an exact number (an int,
    a Fraction, a Decimal) rounded outward, which a double may not hold. Checked: every
    parameter given once, finite real numbers (not booleans, not text)."""
    if isinstance(point, dict):
        unknown = sorted(set(map(str, point)) - set(params))
        missing = [p for p in params if p not in point]
        if unknown or missing:
            raise ValueError(f"the point must give each of {list(params)}"
                             + (f"; unknown: {unknown}" if unknown else "")
                             + (f"; missing: {missing}" if missing else ""))
        point = [point[p] for p in params]
    values = list(point) if isinstance(point, (list, tuple, np.ndarray)) else [point]
    if len(values) != len(params) or (isinstance(point, np.ndarray) and point.ndim != 1):
        raise ValueError(f"the point must have one value per parameter {list(params)}, got "
                         f"{plain_repr(point)}")
    if not all(isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))
               or isinstance(v, Decimal) for v in values):
        raise TypeError(f"the point must be numbers, one per parameter {list(params)}, "
                        f"got {plain_repr(point)}")
    lo = np.array([convert.exact_to_float(v, -1) for v in values])
    hi = np.array([convert.exact_to_float(v, +1) for v in values])
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        raise ValueError(f"the point must be finite, got {plain_repr(point)}")
    return lo, hi


def meets_boxes(point: tuple[np.ndarray, np.ndarray], boxes: np.ndarray) -> bool:
    """Whether the enclosure (lo, hi) of a point meets one of the (M, n, 2) closed boxes
    (False proves the exact point outside all of them)."""
    lo, hi = point
    if not boxes.shape[0]:
        return False
    return bool(np.any(np.all((boxes[:, :, 0] <= hi) & (lo <= boxes[:, :, 1]), axis=1)))


def in_boxes(point: tuple[np.ndarray, np.ndarray], boxes: np.ndarray) -> bool:
    """Whether the enclosure (lo, hi) of a point lies in one of the (M, n, 2) closed boxes
    (True proves the exact point inside one)."""
    lo, hi = point
    if not boxes.shape[0]:
        return False
    return bool(np.any(np.all((boxes[:, :, 0] <= lo) & (hi <= boxes[:, :, 1]), axis=1)))
