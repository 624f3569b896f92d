"""The results' shared conventions: the plain-attribute repr of ``scipy.optimize.OptimizeResult``
and the point test of ``contains``.

Both :class:`~boundfit.paving.result.FeasibleSet` and
:class:`~boundfit.estimate.global_lsq.GlobalLSQResult` print as a title line and one
``name: value`` line per attribute, the names right-aligned, a value of several lines indented
under its first (as scipy prints an ``OptimizeResult``).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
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


def point_in_params(point: Any, params: Sequence[str]) -> np.ndarray:
    """``point`` (a dict parameter -> value, or a sequence in ``params`` order) as an (n,)
    float array, checked: every parameter given once, finite real values."""
    if isinstance(point, dict):
        unknown = sorted(set(map(str, point)) - set(params))
        missing = [p for p in params if p not in point]
        if unknown or missing:
            raise ValueError(f"the point must give each of {list(params)}"
                             + (f"; unknown: {unknown}" if unknown else "")
                             + (f"; missing: {missing}" if missing else ""))
        point = [point[p] for p in params]
    try:
        p = np.asarray(point, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"the point must be numbers, one per parameter {list(params)}, "
                        f"got {plain_repr(point)}") from None
    if p.shape != (len(params),):
        raise ValueError(f"the point must have one value per parameter {list(params)}, got "
                         f"shape {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError(f"the point must be finite, got {p.tolist()}")
    return p


def in_boxes(p: np.ndarray, boxes: np.ndarray) -> bool:
    """Whether the point p lies in one of the (M, n, 2) closed boxes."""
    if not boxes.shape[0]:
        return False
    return bool(np.any(np.all((boxes[:, :, 0] <= p) & (p <= boxes[:, :, 1]), axis=1)))
