"""Arrays of intervals built from others: concatenate, stack, where (numpy's shape rules).

Each works on the bounds with the numpy function of the same name; no arithmetic, so no
rounding. Numbers and float arrays among the operands are point intervals (exact values
enclosed outward). A result may hold empty elements wherever an operand may.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

from .array import IntervalArray, as_interval


def concatenate(arrays: Sequence[Any], axis: int | None = 0) -> IntervalArray:
    """The arrays joined along an existing axis, as ``np.concatenate`` joins the bounds.

    Parameters
    ----------
    arrays : sequence of IntervalArray or array_like
        At least one array, at least 1-d, of equal shapes but along ``axis``; numbers and
        float arrays among them are point intervals (exact values enclosed outward).
    axis : int or None, optional
        The axis joined along (default 0); None flattens each array first.

    Returns
    -------
    IntervalArray
        The joined array (no arithmetic, so no rounding); empty elements stay empty.

    Raises
    ------
    ValueError
        For no arrays, 0-d arrays or shapes that do not fit (numpy's message).
    TypeError
        If ``arrays`` is not a sequence.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.concatenate([iv.IntervalArray([0, 3], [1, 4]), [5]])
    IntervalArray([0, 3, 5], [1, 4, 5])
    """
    items = _operands(arrays, "concatenate")
    if axis is None:
        items, axis = [x.ravel() for x in items], 0
    return _join(np.concatenate, items, axis, "concatenate")


def stack(arrays: Sequence[Any], axis: int = 0) -> IntervalArray:
    """The arrays, all of one shape, joined along a new axis, as ``np.stack`` joins the
    bounds.

    Parameters
    ----------
    arrays : sequence of IntervalArray or array_like
        At least one array, all of one shape; numbers and float arrays among them are point
        intervals (exact values enclosed outward).
    axis : int, optional
        The position of the new axis in the result (default 0).

    Returns
    -------
    IntervalArray
        The stacked array (no arithmetic, so no rounding); empty elements stay empty.

    Raises
    ------
    ValueError
        For no arrays or shapes that differ (numpy's message).
    TypeError
        If ``arrays`` is not a sequence.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.stack([iv.IntervalArray([0, 3], [1, 4]), [5, 6]], axis=1)
    IntervalArray([[0, 5],
                   [3, 6]],
                  [[1, 5],
                   [4, 6]])
    """
    return _join(np.stack, _operands(arrays, "stack"), axis, "stack")


def where(condition: Any, x: Any, y: Any) -> IntervalArray:
    """Elementwise ``x`` where ``condition`` is true, else ``y``, all three broadcast.

    Parameters
    ----------
    condition : array_like of bool
        Booleans. An IntervalArray has no truth value: use ``.is_empty``,
        ``.contains(...)`` or the predicates of :mod:`.setops` (:func:`subset`, ...).
    x, y : IntervalArray or array_like
        The choices (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward).

    Returns
    -------
    IntervalArray
        The selected intervals (no rounding), of the broadcast shape.

    Raises
    ------
    TypeError
        If ``condition`` is an IntervalArray or not booleans.
    ValueError
        If the shapes do not broadcast together.

    Examples
    --------
    >>> import numpy as np
    >>> from boundfit import interval as iv
    >>> x = iv.IntervalArray([-1, 2], [1, 3])
    >>> iv.where(x.contains(0), iv.interval(0), x)
    IntervalArray([0, 2], [0, 3])
    """
    if isinstance(condition, IntervalArray):
        raise TypeError("where: the condition is an IntervalArray, which has no truth value; "
                        "use booleans such as x.is_empty, x.contains(p) or iv.subset(x, y)")
    mask = np.asarray(condition)
    if mask.dtype != bool:
        raise TypeError(f"where: the condition must be booleans, got dtype {mask.dtype}")
    x, y = as_interval(x), as_interval(y)
    try:
        shape = np.broadcast_shapes(mask.shape, x.shape, y.shape)
    except ValueError:
        raise ValueError(f"where: shapes {mask.shape}, {x.shape} and {y.shape} do not "
                         "broadcast together") from None
    lo = np.where(mask, x.lo, y.lo).reshape(shape)
    hi = np.where(mask, x.hi, y.hi).reshape(shape)
    return IntervalArray._make(lo, hi, x._may_be_empty or y._may_be_empty)


def _operands(arrays: Sequence[Any], name: str) -> list[IntervalArray]:
    if isinstance(arrays, (str, bytes)) or not hasattr(arrays, "__iter__"):
        raise TypeError(f"{name}: expected a sequence of arrays, got {type(arrays).__name__}")
    items = [as_interval(a) for a in arrays]
    if not items:
        raise ValueError(f"{name}: need at least one array")
    return items


def _join(join: Callable, items: list[IntervalArray], axis: int, name: str) -> IntervalArray:
    try:
        lo = join([x.lo for x in items], axis=axis)
        hi = join([x.hi for x in items], axis=axis)
    except (ValueError, TypeError) as exc:    # shapes or axis (numpy's clear message)
        raise type(exc)(f"{name}: {exc}") from None
    return IntervalArray._make(lo, hi, any(x._may_be_empty for x in items))
