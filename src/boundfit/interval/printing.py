"""Readable text for intervals: [1, 2] for one interval, an aligned listing for arrays."""

from __future__ import annotations

import numpy as np


def format_bound(x: float) -> str:
    """Shortest round-trip text of a float (it names that exact double), 1.0 shown as 1."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def format_interval(lo: float, hi: float) -> str:
    if lo > hi:
        return "[empty]"
    return f"[{format_bound(lo)}, {format_bound(hi)}]"


def format_array(x) -> str:
    if x.ndim == 0:
        return format_interval(x.lo, x.hi)
    flat_lo, flat_hi = x.lo.ravel(), x.hi.ravel()
    los = [("" if l > h else format_bound(l)) for l, h in zip(flat_lo, flat_hi)]
    his = [("" if l > h else format_bound(h)) for l, h in zip(flat_lo, flat_hi)]
    wl = max((len(s) for s in los), default=0)
    wh = max((len(s) for s in his), default=0)
    cells = np.empty(x.size, dtype=object)
    for i, (l, h) in enumerate(zip(los, his)):
        cells[i] = (f"[{l:>{wl}}, {h:>{wh}}]" if l else f"{'[empty]':<{wl + wh + 4}}")
    body = np.array2string(cells.reshape(x.shape), separator=", ", threshold=200,
                           formatter={"all": str}, prefix="IntervalArray(")
    return f"IntervalArray({body})"
