"""The model language's functions: one name for symbols, intervals and plain numbers.

``boundfit.sin(x)`` records a node when x is a traced symbol, evaluates rigorously when x is
an IntervalArray, and is ``numpy.sin`` on floats and arrays, so a model function works in
every evaluation mode (like the `uncertainties` package's umath). An exact number that a
double may not hold (a Fraction, a Decimal, an int beyond 2**53, a long double) gives the
rigorous enclosure (a 0-d IntervalArray), never a rounded float: ``sqrt(Fraction(1, 3))``
used as a model constant encloses the real square root.

The functions are made from the public records of :mod:`.operations` (one per operation);
only ``pown``, with its integer exponent, is written out here.
"""

from __future__ import annotations

import inspect
from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np

from .. import interval as iv
from .graph import Symbol, apply
from .operations import Operation, public_functions


def _is_exact_number(x: Any) -> bool:
    """A number that is not a float and that numpy would round: Fraction, Decimal, an int
    beyond 2**53, a long double."""
    if isinstance(x, (Fraction, Decimal, np.longdouble)):
        return not (isinstance(x, np.longdouble) and np.finfo(np.longdouble).nmant <= 52)
    return isinstance(x, int) and not isinstance(x, bool) and abs(x) > 2**53


def _function(op: Operation):
    """The model-language function of an operation record: a node on symbols, the
    rigorous enclosure on IntervalArrays and exact numbers, numpy on floats."""
    def func(*args: Any):
        if len(args) != op.arity:
            raise TypeError(f"{op.name}() takes {op.arity} argument"
                            f"{'s' if op.arity > 1 else ''} ({len(args)} given)")
        if any(isinstance(x, Symbol) for x in args):
            return apply(op.name, *args)
        if any(isinstance(x, iv.IntervalArray) or _is_exact_number(x) for x in args):
            return op.interval(*(iv.enclose(x) if _is_exact_number(x) else x for x in args))
        return op.point(*args)
    func.__name__ = func.__qualname__ = op.name
    func.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
        [inspect.Parameter(name, inspect.Parameter.POSITIONAL_ONLY) for name in op.arguments])
    func.__doc__ = _docstring(op)
    return func


_ARGUMENT = """Symbol, IntervalArray, float, array or exact number
    A traced model symbol (records a node), an IntervalArray (the rigorous enclosure), an
    exact number (Fraction, Decimal, big int: enclosed outward first) or floats (numpy)."""


def _docstring(op: Operation) -> str:
    names = ", ".join(op.arguments)
    arguments = "".join(f"\n{name} : {_ARGUMENT}" for name in op.arguments)
    return f"""{op.name}({names}): numpy.{op.point.__name__} in every evaluation mode.

Parameters
----------{arguments}

Returns
-------
Symbol, IntervalArray or ndarray
    A node of the model graph where an argument is a symbol; else the enclosure of the
    exact result (an IntervalArray) where an argument is an interval or an exact number;
    else numpy.{op.point.__name__}'s floats (broadcast like numpy).
"""


globals().update({op.name: _function(op) for op in public_functions()})


def pown(x: Any, n: int):
    """x**n for an integer n, defined for negative x (x**n with n integral is pown too).

    Parameters
    ----------
    x : Symbol, IntervalArray, float, array or exact number
        As for the other functions of the model language (:func:`sqrt`).
    n : int
        The exponent.

    Returns
    -------
    Symbol, IntervalArray or ndarray
        A node, the enclosure of x**n (tight: one rounding per product), or numpy's power.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> pown(iv.interval(-2, 1), 2)
    interval(0, 4)
    >>> pown(np.array([-2.0, 3.0]), 3)
    array([-8., 27.])
    """
    if isinstance(x, Symbol):
        return x ** int(n)
    if isinstance(x, iv.IntervalArray):
        return iv.pown(x, n)
    if _is_exact_number(x):
        return iv.pown(iv.enclose(x), n)
    return np.power(x, float(n))


__all__ = [op.name for op in public_functions()] + ["pown"]
