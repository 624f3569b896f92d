"""eps, the resolution of a paving: one width per parameter, given in one of three ways.

* a number: the same width for every parameter (in the parameters' own units);
* ``rel(f)``: relative to each parameter's search range, eps_j = f * (hi_j - lo_j), so a
  4-parameter problem whose ranges differ by orders of magnitude is paved evenly;
* a dict, parameter name -> a number or ``rel(f)``, one entry per parameter.

A box is bisected until it is no wider than eps_j in every dimension j, and then halved
once more (unless it is no wider than eps_j / 2 already) and contracted: boundary boxes end
no wider than eps_j in any dimension, most of them eps_j / 2 in at least one
(docs/feasible.md). A parameter whose range is a single point gets eps 0 from ``rel``: it
is never split.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from ..interval.printing import plain_repr


@dataclass(frozen=True)
class rel:
    """eps as a fraction of each parameter's search range: ``eps=rel(1e-3)`` is a
    thousandth of every range.

    Parameters
    ----------
    fraction : float
        f, a finite number > 0: parameter j gets eps_j = f * (hi_j - lo_j).

    Raises
    ------
    ValueError
        A fraction that is not a finite number > 0 (text included).
    """

    fraction: float

    def __post_init__(self):
        if isinstance(self.fraction, str) or not _positive_number(self.fraction):
            raise ValueError(f"rel() takes a positive fraction, got {plain_repr(self.fraction)}")

    def __repr__(self) -> str:
        return f"rel({plain_repr(self.fraction)})"


def eps_widths(eps: Any, params: Sequence[str], box: np.ndarray) -> np.ndarray:
    """The eps of each parameter, (n,) floats, from a number, ``rel(f)`` or a dict of
    those (``box``: the (n, 2) search box), with a clear error for anything else."""
    if isinstance(eps, dict):
        unknown = sorted(set(eps) - set(params), key=str)
        if unknown:
            raise ValueError(f"eps names unknown parameter(s) {unknown}; the model's "
                             f"parameters are {list(params)}")
        missing = [p for p in params if p not in eps]
        if missing:
            raise ValueError(f"eps gives no width for parameter(s) {missing} (a dict of eps "
                             f"needs one per parameter)")
        return np.array([_width(eps[p], lo, hi, f"eps[{p!r}]")
                         for p, (lo, hi) in zip(params, box)])
    return np.array([_width(eps, lo, hi, "eps") for lo, hi in box])


def describe(widths: dict[str, float]) -> str:
    """eps as a short text: one number when all are equal, else name=width pairs."""
    values = set(widths.values())
    if len(values) == 1:
        return f"{values.pop():g}"
    return ", ".join(f"{p}={w:g}" for p, w in widths.items())


def _width(value: Any, lo: float, hi: float, what: str) -> float:
    if isinstance(value, rel):
        f = value.fraction
        with np.errstate(over="ignore"):
            width = f * (hi - lo)
            if not math.isfinite(width):        # a range wider than the largest double
                width = f * hi - f * lo
        if not math.isfinite(width):
            raise ValueError(f"{what} = {plain_repr(value)} of the range [{plain_repr(lo)}, "
                             f"{plain_repr(hi)}] is wider than the largest double: give a "
                             "smaller fraction or a width")
        return float(width)
    if not _positive_number(value):
        raise ValueError(f"{what} must be a positive number or rel(fraction), got "
                     f"{plain_repr(value)}")
    return float(value)


def _positive_number(value: Any) -> bool:
    """A number > 0 and finite as a float (eps is a tuning number, not data: rounding it to
    the nearest double is harmless)."""
    if isinstance(value, (bool, rel, str)):
        return False
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        return False
    return math.isfinite(v) and v > 0
