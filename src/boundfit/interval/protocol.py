"""numpy's function protocol (``__array_function__``, NEP 18) for IntervalArray.

``np.sum(x)``, ``np.dot(a, x)``, ``np.concatenate([x, y])``, ... called with an
IntervalArray among the arguments come here and run the interval function of the table
below, with numpy's signature: positional and keyword arguments as numpy takes them.
Arguments that have no interval meaning (``out``: IntervalArrays are immutable; ``dtype``;
``initial``, ``where`` of ``np.sum``) are refused unless left at numpy's default. Every
numpy function not in the table raises a TypeError that names it and the supported ones:
a silent conversion to floats would lose the enclosure. Elementwise operations are ufuncs
(``np.sin``, ``np.add``, ``np.matmul``): see :mod:`.ufuncs`.
"""

from __future__ import annotations

import inspect
from typing import Any, Callable

import numpy as np

from . import combine, linalg, summation
from .array import NO_FLOAT_VALUE, IntervalArray

_UNSET = object()        # numpy's "no value" default of keepdims, initial, where


def _refuse(name: str, **given: tuple[Any, Any]) -> None:
    """TypeError for the first argument given other than numpy's default ``(value,
    default)``."""
    for key, (value, default) in given.items():
        if value is not default and value is not _UNSET and not (
                isinstance(default, str) and value == default):
            raise TypeError(f"numpy.{name} on IntervalArray does not take {key}= "
                            "(leave it at numpy's default)")


def _sum(a, axis=None, dtype=None, out=None, keepdims=_UNSET, initial=_UNSET, where=_UNSET):
    _refuse("sum", dtype=(dtype, None), out=(out, None), initial=(initial, _UNSET),
            where=(where, _UNSET))
    return summation.sum(a, axis=axis, keepdims=False if keepdims is _UNSET else keepdims)


def _dot(a, b, out=None):
    _refuse("dot", out=(out, None))
    return linalg.dot(a, b)


def _concatenate(arrays, axis=0, out=None, *, dtype=None, casting="same_kind"):
    _refuse("concatenate", out=(out, None), dtype=(dtype, None), casting=(casting, "same_kind"))
    return combine.concatenate(arrays, axis=axis)


def _stack(arrays, axis=0, out=None, *, dtype=None, casting="same_kind"):
    _refuse("stack", out=(out, None), dtype=(dtype, None), casting=(casting, "same_kind"))
    return combine.stack(arrays, axis=axis)


def _where(condition, x=_UNSET, y=_UNSET):
    if x is _UNSET or y is _UNSET:
        raise TypeError("numpy.where on IntervalArray takes three arguments (condition, x, y); "
                        "an IntervalArray is not a condition")
    return combine.where(condition, x, y)


def _shape(a):
    return a.shape


def _ndim(a):
    return a.ndim


def _size(a, axis=None):
    return a.size if axis is None else a.shape[axis]


#: numpy function -> its IntervalArray implementation (numpy's signature).
HANDLED: dict[Callable, Callable] = {
    np.sum: _sum, np.dot: _dot, np.concatenate: _concatenate, np.stack: _stack,
    np.where: _where, np.shape: _shape, np.ndim: _ndim, np.size: _size,
}

SUPPORTED = ", ".join(f"numpy.{f.__name__}" for f in HANDLED)


def dispatch_function(func: Callable, types: Any, args: tuple, kwargs: dict) -> Any:
    """``IntervalArray.__array_function__``: the table's function, NotImplemented when an
    argument of another array type (a traced model Symbol) should handle the call, a
    TypeError naming ``func`` when it is not supported."""
    if not all(issubclass(t, (IntervalArray, np.ndarray)) for t in types):
        return NotImplemented
    implementation = HANDLED.get(func)
    if implementation is None:
        raise TypeError(f"{_name(func)} is not supported on IntervalArray ({NO_FLOAT_VALUE}); "
                        f"the supported numpy functions are {SUPPORTED}, and the ufuncs of "
                        "boundfit.interval.ufuncs (docs/interval_array.md)")
    try:
        inspect.signature(implementation).bind(*args, **kwargs)
    except TypeError as exc:            # numpy's signature, so numpy would refuse it too
        raise TypeError(f"{_name(func)}: {exc}") from None
    return implementation(*args, **kwargs)


def _name(func: Callable) -> str:
    module = getattr(func, "__module__", None) or "numpy"
    return f"{module}.{func.__name__}"
