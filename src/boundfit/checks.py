"""The one set of argument validators of the public functions: each checks one kind of value
and raises a ``ValueError`` (``TypeError`` for a wrong kind of object) that names the argument.

Booleans are refused where a number is expected (``True`` is an ``int`` to Python, never a
count or a tolerance to a user).
"""

from __future__ import annotations

import math
import numbers
from .interval.printing import plain_repr
from typing import Any


def whole_number(name: str, value: Any, low: int = 0, high: int | None = None) -> int:
    """``value`` as an int in [low, high], else a ValueError naming ``name``."""
    ok = (not isinstance(value, bool) and isinstance(value, numbers.Integral)
          and value >= low and (high is None or value <= high))
    if not ok:
        if high is not None:
            want = f"an integer from {low} to {high}"
        else:
            want = "a positive integer" if low == 1 else f"an integer >= {low}"
        raise ValueError(f"{name} must be {want}, got {plain_repr(value)}")
    return int(value)


def real_number(name: str, value: Any, low: float = 0.0, strict: bool = False) -> float:
    """``value`` as a finite float >= low (> low when ``strict``), else a ValueError."""
    ok = not isinstance(value, bool) and isinstance(value, numbers.Real)
    try:
        v = float(value) if ok else math.nan
    except OverflowError:                   # an int or Fraction beyond the doubles
        v = math.inf
    if not (math.isfinite(v) and (v > low if strict else v >= low)):
        raise ValueError(f"{name} must be a finite number {'>' if strict else '>='} {low:g}, "
                         f"got {plain_repr(value)}")
    return v


def model_and_data(model: Any, data: Any) -> None:
    """A traced boundfit Model and a boundfit Data with the model's inputs (TypeError /
    ValueError naming what is wrong)."""
    from .estimate.data import Data
    from .expr.model import Model
    if not isinstance(model, Model):
        raise TypeError("model must be a boundfit Model (decorate the function with @model), "
                        f"got {type(model).__name__}")
    if not isinstance(data, Data):
        raise TypeError(f"data must be a boundfit.Data, got {type(data).__name__}")
    if set(data.inputs) != set(model.inputs):
        raise ValueError(f"the data's inputs {sorted(data.inputs)} differ from the model's "
                         f"{sorted(model.inputs)}")


def callback_or_none(callback: Any) -> None:
    """A callable or None (TypeError otherwise)."""
    if callback is not None and not callable(callback):
        raise TypeError(f"callback must be a function or None, got {type(callback).__name__}")
