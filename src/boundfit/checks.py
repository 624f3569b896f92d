"""The one set of number validators: each rule (an integer, a finite number, a range) lives
here once, for the public functions' arguments and for the numbers of the command line and
of problem files (``io/problem.py`` and the CLI parse the text, then check the number here).
Each raises :class:`Invalid`, a ``ValueError`` that names the argument (``TypeError`` for a
wrong kind of object).

Booleans are refused where a number is expected (``True`` is an ``int`` to Python, never a
count or a tolerance to a user). Numbers are compared exactly, whatever their type (int,
float, Fraction, Decimal): a Decimal just below 0 is below 0, not the double -0.0.
"""

from __future__ import annotations

import numbers
import sys
from decimal import Decimal
from typing import Any

from .interval.printing import plain_repr

#: the largest double: an exact real of at most this magnitude has a nearest double
MAX_DOUBLE = sys.float_info.max
_MAX_DECIMAL = Decimal(MAX_DOUBLE)                    # the same, exactly


class Invalid(ValueError):
    """A value that breaks a rule: "NAME must be WANT, got VALUE". ``requirement`` is the
    message without the name ("must be a positive integer, got 0"), as an argparse type
    says it."""

    def __init__(self, name: str, want: str, value: Any):
        self.requirement = f"must be {want}, got {shown(value)}"
        super().__init__(f"{name} {self.requirement}")


def shown(value: Any) -> str:
    """A value as a message shows it: a Decimal as its digits (1e-400, as typed), others by
    :func:`plain_repr`."""
    return str(value).replace("E", "e") if isinstance(value, Decimal) else plain_repr(value)


def whole_number(name: str, value: Any, low: int = 0, high: int | None = None) -> int:
    """``value`` as an int in [low, high], else :class:`Invalid` naming ``name``."""
    if (isinstance(value, bool) or not isinstance(value, numbers.Integral)
            or not _in_range(value, low, high)):
        if high is not None:
            want = f"an integer between {low} and {high}"
        else:
            want = "a positive integer" if low == 1 else f"an integer >= {low}"
        raise Invalid(name, want, value)
    return int(value)


def real_number(name: str, value: Any, low: float | None = 0.0, strict: bool = False) -> float:
    """``value`` as the nearest float, where it is a real number (int, float, Fraction or
    Decimal; not a boolean) :func:`within_doubles` that is >= low (> low when ``strict``),
    both exactly and as that float (a tolerance -1e-400 is below 0; 1e-400 is refused
    where > 0 is asked, its float is 0; any finite number where low is None); else
    :class:`Invalid` naming ``name``."""
    _check_real(name, value, low, strict, exact=False)
    return float(value)


def exact_real(name: str, value: Any, low: float = 0.0, strict: bool = False) -> Any:
    """``value`` unchanged (data keep their exact value), where it is a real number
    :func:`within_doubles` that is >= low (> low when ``strict``), compared exactly (a
    Decimal -1e-400 is below 0); else :class:`Invalid` naming ``name``."""
    _check_real(name, value, low, strict, exact=True)
    return value


def _check_real(name: str, value: Any, low: float | None, strict: bool, exact: bool) -> None:
    """The rule of a real number: its kind, within the doubles, and at least ``low``
    (None: no lower end), exactly and, unless ``exact``, also as its nearest float."""
    bound = "" if low is None else f" {'>' if strict else '>='} {low:g}"
    if (isinstance(value, bool) or not isinstance(value, (numbers.Real, Decimal))
            or not within_doubles(value)
            or not (low is None or _in_range(value, low, strict=strict))):
        raise Invalid(name, f"a finite number{bound}", value)
    if not exact and low is not None and not _in_range(float(value), low, strict=strict):
        raise Invalid(name, f"a finite number{bound} (as a double: "
                            f"{shown(value)} rounds to {float(value)!r})", value)


def within_doubles(value: numbers.Real | Decimal) -> bool:
    """Whether a real number is finite and at most the largest double in magnitude (then it
    has a nearest double): exact for ints, Fractions and Decimals; False for NaN."""
    if isinstance(value, Decimal):
        return value.is_finite() and value.copy_abs() <= _MAX_DECIMAL
    return bool(abs(value) <= MAX_DOUBLE)


def _in_range(value: Any, low: float, high: float | None = None, strict: bool = False) -> bool:
    """low <= value <= high (low < value when ``strict``; no upper end for None), exactly."""
    if isinstance(value, Decimal):            # Decimal to Decimal: no float operation
        low, high = Decimal(low), None if high is None else Decimal(high)
    above = value > low if strict else value >= low
    return bool(above and (high is None or value <= high))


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
