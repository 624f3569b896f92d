"""Text for intervals and for the values that error messages show.

``str`` of an interval is readable, [1, 2] (an aligned listing for arrays); ``repr`` is
Python text that evaluates back to an equal interval, bound for bound (``interval(1, 2)``,
``IntervalArray([0, 1], [1, float('inf')])``). :func:`plain_repr` shows numpy scalars as
the numbers they are (NumPy 2 writes ``np.float64(2.0)`` where 2.0 is meant).
"""

from __future__ import annotations

from decimal import Decimal, localcontext
from fractions import Fraction
from typing import Any

import numpy as np


def format_bound(x: float) -> str:
    """Shortest round-trip text of a float (it names that exact double), 1.0 shown as 1."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def format_constant(lo: float, hi: float) -> str:
    """A constant interval as text that names it: a point as its float; the enclosure of
    one real (lo, hi adjacent doubles) as the shortest decimal strictly between them,
    whose enclosure it is (the constant 0.1 of a model text prints as 0.1); any other
    interval as [lo, hi]."""
    if lo == hi:
        return format_bound(lo)
    if np.isfinite(lo) and np.isfinite(hi) and np.nextafter(lo, np.inf) == hi:
        return _shortest_decimal_between(float(lo), float(hi))
    return format_interval(lo, hi)


def _shortest_decimal_between(lo: float, hi: float) -> str:
    """The shortest decimal d with lo < d < hi. If some k-digit decimal lies between them,
    so does the k-digit decimal nearest their midpoint; between adjacent doubles one with
    17 digits always does (the reason repr needs at most 17)."""
    low, high = Fraction(lo), Fraction(hi)
    middle = (low + high) / 2
    with localcontext(prec=60):
        mid = Decimal(middle.numerator) / Decimal(middle.denominator)
        for digits in range(1, 18):
            text = f"{mid:.{digits}g}"
            if low < Fraction(Decimal(text)) < high:
                return text
    return format_interval(lo, hi)


def format_interval(lo: float, hi: float) -> str:
    if lo > hi:
        return "[empty]"
    return f"[{format_bound(lo)}, {format_bound(hi)}]"


def format_array(x) -> str:
    """The readable listing of an array (``str``): one [lo, hi] per element."""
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


# --- evaluable text (repr) ------------------------------------------------------------------

def exact_literal(x: float) -> str:
    """Python text that evaluates to exactly the double x: its shortest round-trip repr
    (1.0 as 1, which converts exactly), -0.0 kept as -0.0, infinities as float('inf')."""
    x = float(x)
    if np.isinf(x):
        return "float('inf')" if x > 0 else "float('-inf')"
    if x == 0.0 and np.signbit(x):
        return "-0.0"
    return format_bound(x)


_CALL = "IntervalArray("


def repr_interval(x) -> str:
    """``interval(lo, hi)`` or ``empty()`` for a 0-d IntervalArray; an ``IntervalArray(lo,
    hi)`` call for arrays, with ``empty=[...]`` where some element is empty (there lo is
    +inf, hi is -inf, as stored). Arrays above numpy's print threshold are summarized with
    ``...`` as numpy's repr does, and are then not evaluable."""
    if x.ndim == 0:
        if x.lo > x.hi:
            return "empty()"
        return f"interval({exact_literal(x.lo)}, {exact_literal(x.hi)})"
    shown = (*x.lo.flat, *x.hi.flat) if x.size <= np.get_printoptions()["threshold"] else ()
    width = max((len(exact_literal(v)) for v in shown), default=0)     # one column width
    parts = [_literal_array(x.lo, width), _literal_array(x.hi, width)]
    if x.is_empty.any():
        parts.append("empty=" + np.array2string(x.is_empty, separator=", ",
                                                formatter={"bool": str},
                                                prefix=_CALL + "empty="))
    text = _CALL + ", ".join(parts) + ")"
    if "\n" in text or len(text) > np.get_printoptions()["linewidth"]:
        text = _CALL + (",\n" + " " * len(_CALL)).join(parts) + ")"     # one argument a line
    if x.size == 0 and x.ndim > 1:             # [] alone would read back as shape (0,)
        text += f".reshape{x.shape}"
    return text


def _literal_array(bounds: np.ndarray, width: int) -> str:
    """Nested-list text of a float array, each element by :func:`exact_literal` right-aligned
    to ``width``, continuation lines indented as the first argument of ``IntervalArray(``."""
    formatter: Any = {"float_kind": lambda v: exact_literal(v).rjust(width)}
    return np.array2string(bounds, separator=", ", prefix=_CALL, formatter=formatter)


def plain_repr(value: Any) -> str:
    """repr of a value for a message, with numpy scalars written as the numbers they are
    (``2.0``, not NumPy 2's ``np.float64(2.0)``), also inside tuples and lists (shapes)."""
    if isinstance(value, tuple):
        inner = ", ".join(plain_repr(v) for v in value)
        return f"({inner},)" if len(value) == 1 else f"({inner})"
    if isinstance(value, list):
        return "[" + ", ".join(plain_repr(v) for v in value) + "]"
    if isinstance(value, (np.str_, np.bytes_)):
        return repr(value.item())
    if isinstance(value, np.generic):
        return str(value)
    return repr(value)
