"""IntervalArray: an n-dimensional array of closed real intervals, stored as two float arrays.

Bare intervals of the IEEE 1788-2015 set-based flavour over binary64. An element is a
nonempty interval [lo, hi] with lo <= hi, lo < +inf, hi > -inf (unbounded ends allowed), or
the empty set, stored as lo = +inf, hi = -inf. Arrays are immutable values: operations
return new arrays; ``lo`` and ``hi`` are read-only views.
"""

from __future__ import annotations

from typing import Any, Iterator

import numpy as np

from . import rounding as rnd
from .convert import bounds as _bounds
from .convert import outward as _outward
from .printing import format_bound

INF = rnd.INF
NO_FLOAT_VALUE = ("an IntervalArray has no single float value per element; "
                  "use .lo, .hi or .mid for float arrays")


class IntervalArray:
    """An array of intervals [lo, hi] with numpy broadcasting and rigorous arithmetic.

    Every operation returns, element by element, an interval that contains the exact set
    result {x op y : x in X, y in Y} (lower bounds rounded down, upper bounds up, without
    changing the process's rounding mode). Arrays are immutable values.

    Parameters
    ----------
    lo : array_like
        The lower bounds; with ``hi`` omitted, the values of which each element is the
        tightest enclosure (a point interval where the value is a double). Numbers a double
        may not hold (ints beyond 2**53, ``Fraction``, ``Decimal``, ``np.longdouble``,
        also inside lists) are rounded outward, never to nearest: down as lower bounds, and
        to the enclosing pair of doubles when ``hi`` is omitted. Text is refused: decimal
        text such as ``"0.1"`` goes through :func:`~boundfit.interval.enclose`.
    hi : array_like, optional
        The upper bounds (exact numbers rounded up), broadcast with ``lo``. Default None:
        point intervals, or enclosures, of ``lo``.
    empty : array_like of bool, optional
        True where the element is the empty set, broadcast with the bounds; the bounds
        given there are not read (they may be NaN). Default None: no element is empty.
        :func:`~boundfit.interval.empty` makes arrays of empty sets.

    Attributes
    ----------
    lo, hi : numpy.ndarray
        The bounds, read-only float64 arrays (+inf, -inf for an empty element).
    shape, ndim, size : tuple of int, int, int
        As for the bounds' arrays.
    dtype : numpy.dtype
        float64, the type of the bounds.

    Raises
    ------
    ValueError
        A NaN bound, lo > hi, lo = +inf or hi = -inf (outside ``empty``), or shapes of
        ``lo``, ``hi`` and ``empty`` that do not broadcast together.
    TypeError
        Bounds that are not real numbers (text, booleans, objects), or an ``empty`` that
        is not booleans.

    See Also
    --------
    interval : One interval (a 0-d array).
    enclose : The enclosures of exact values, decimal text included.

    Notes
    -----
    An element is a nonempty interval [lo, hi] with lo <= hi, lo < +inf, hi > -inf
    (unbounded ends allowed) or the empty set: the bare intervals of IEEE 1788-2015's
    set-based flavour over binary64. The array takes part in numpy's protocols: the ufuncs
    of :mod:`boundfit.interval.ufuncs` (``np.sin(x)``, ``np.add(x, 1)``) and the functions
    of :mod:`boundfit.interval.protocol` (``np.sum``, ``np.dot``, ``np.concatenate``,
    ``np.stack``, ``np.where``, ``np.shape``, ...) return IntervalArrays; any other numpy
    function raises a TypeError that names it. ``repr`` is Python text that evaluates back
    to an equal array (docs/interval_array.md).

    Examples
    --------
    >>> import numpy as np
    >>> from boundfit.interval import IntervalArray
    >>> x = IntervalArray([1, 2], [3, 4])
    >>> x
    IntervalArray([1, 2], [3, 4])
    >>> x * x - x            # each occurrence of x ranges on its own: wider than the range
    IntervalArray([-2,  0], [ 8, 14])
    >>> np.sqrt(IntervalArray([1, 4], [4, 9]))
    IntervalArray([1, 2], [2, 3])
    >>> x.contains([2, 5])
    array([ True, False])

    Exact numbers enter as their enclosures, never rounded to nearest:

    >>> IntervalArray([1, 2**53 + 1])
    IntervalArray([               1, 9007199254740992],
                  [               1, 9007199254740994])
    >>> IntervalArray([0.0, 0.0], [1.0, 1.0], empty=[False, True])
    IntervalArray([            0,  float('inf')],
                  [            1, float('-inf')],
                  empty=[False, True])
    >>> IntervalArray([0.0, 1.0], [1.0, float("nan")])
    Traceback (most recent call last):
    ...
    ValueError: interval bounds must not be NaN
    """

    __slots__ = ("_lo", "_hi", "_may_be_empty")
    __array_priority__ = 100

    def __init__(self, lo: Any, hi: Any = None, *, empty: Any = None):
        if hi is None:                   # one conversion of each exact value, both sides
            lo_f, hi_f = _outward(lo, "lo")
        else:
            lo_f, hi_f = _bounds(lo, "lo", -1), _bounds(hi, "hi", +1)
        mask = None if empty is None else _empty_mask(empty)
        arrays = [lo_f, hi_f] + ([] if mask is None else [mask])
        try:
            broadcast = np.broadcast_arrays(*arrays)
        except ValueError:
            shapes = " and ".join(str(np.shape(a)) for a in arrays)
            names = "lo and hi" if mask is None else "lo, hi and empty"
            raise ValueError(f"{names} have shapes {shapes}, which do not broadcast "
                             "together") from None
        lo_f, hi_f = broadcast[0], broadcast[1]
        mask = broadcast[2] if mask is not None and broadcast[2].any() else None
        if mask is not None:                 # the bounds of empty elements are not read
            lo_f, hi_f = np.where(mask, 0.0, lo_f), np.where(mask, 0.0, hi_f)
        _check_bounds(lo_f, hi_f)
        if mask is not None:
            lo_f, hi_f = np.where(mask, INF, lo_f), np.where(mask, -INF, hi_f)
        self._init(np.array(lo_f, dtype=np.float64), np.array(hi_f, dtype=np.float64),
                   mask is not None)

    def _init(self, lo: np.ndarray, hi: np.ndarray, may_be_empty: bool) -> None:
        lo.flags.writeable = False
        hi.flags.writeable = False
        self._lo = lo
        self._hi = hi
        self._may_be_empty = may_be_empty

    @classmethod
    def _make(cls, lo: np.ndarray, hi: np.ndarray, may_be_empty: bool = True) -> "IntervalArray":
        """Wrap already-valid bounds without checks (internal)."""
        obj = cls.__new__(cls)
        obj._init(np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64), may_be_empty)
        return obj

    # --- bounds and shape ------------------------------------------------------------
    @property
    def lo(self) -> np.ndarray:
        """Lower bounds (read-only; +inf for empty elements)."""
        return self._lo

    @property
    def hi(self) -> np.ndarray:
        """Upper bounds (read-only; -inf for empty elements)."""
        return self._hi

    @property
    def shape(self) -> tuple[int, ...]:
        """The array's shape (that of ``lo`` and ``hi``)."""
        return self._lo.shape

    @property
    def dtype(self) -> np.dtype:
        """The dtype of the bounds (float64); each element is an interval of such numbers."""
        return self._lo.dtype

    @property
    def ndim(self) -> int:
        """The number of dimensions (0 for one interval)."""
        return self._lo.ndim

    @property
    def size(self) -> int:
        """The number of intervals."""
        return self._lo.size

    def __len__(self) -> int:
        if self.ndim == 0:
            raise TypeError("len() of a 0-d IntervalArray")
        return self.shape[0]

    def __iter__(self) -> Iterator["IntervalArray"]:
        if self.ndim == 0:
            raise TypeError("iteration over a 0-d IntervalArray")
        for i in range(self.shape[0]):
            yield self[i]

    def __getitem__(self, key: Any) -> "IntervalArray":
        if isinstance(key, IntervalArray):
            raise TypeError("an IntervalArray cannot be used as an index")
        return IntervalArray._make(self._lo[key], self._hi[key], self._may_be_empty)

    def reshape(self, *shape: Any) -> "IntervalArray":
        """The same intervals in another shape, as :meth:`numpy.ndarray.reshape`.

        Parameters
        ----------
        *shape : int or tuple of int
            The new shape, as one tuple or as separate ints; one dimension may be -1
            (inferred).

        Returns
        -------
        IntervalArray
            The intervals in ``shape`` (C order).

        Examples
        --------
        >>> from boundfit.interval import IntervalArray
        >>> IntervalArray([1, 2, 3, 4], [5, 6, 7, 8]).reshape(2, 2)
        IntervalArray([[1, 2],
                       [3, 4]],
                      [[5, 6],
                       [7, 8]])
        """
        return IntervalArray._make(self._lo.reshape(*shape), self._hi.reshape(*shape),
                                   self._may_be_empty)

    def ravel(self) -> "IntervalArray":
        """The intervals as a 1-d array (C order)."""
        return self.reshape(-1)

    @property
    def T(self) -> "IntervalArray":
        """The transposed array (axes reversed)."""
        return IntervalArray._make(self._lo.T, self._hi.T, self._may_be_empty)

    def copy(self) -> "IntervalArray":
        """An equal array with bounds of its own (read-only like these)."""
        return IntervalArray._make(self._lo.copy(), self._hi.copy(), self._may_be_empty)

    def sum(self, axis: Any = None, keepdims: bool = False) -> "IntervalArray":
        """The rigorous sum over ``axis``, as :func:`boundfit.interval.sum` (``np.sum``).

        Parameters
        ----------
        axis : int, tuple of int or None, optional
            The axes summed over. Default None: all of them.
        keepdims : bool, optional
            Keep the summed axes with length 1. Default False.

        Returns
        -------
        IntervalArray
            An interval per remaining element that holds sum_i x_i for every choice of
            reals x_i in the terms summed (each partial sum rounded outward).

        Examples
        --------
        >>> from boundfit.interval import IntervalArray
        >>> IntervalArray([0.1, 0.2]).sum()     # the exact sum of the two doubles, enclosed
        interval(0.3, 0.30000000000000004)
        >>> IntervalArray([[1, 2], [3, 4]], 5).sum(axis=0)
        IntervalArray([ 4,  6], [10, 10])
        """
        from .summation import sum as interval_sum
        return interval_sum(self, axis=axis, keepdims=keepdims)

    def __array__(self, *args: Any, **kwargs: Any):
        raise TypeError(NO_FLOAT_VALUE)

    # --- numeric properties (IEEE 1788 inf, sup, mid, wid, rad, mag, mig) -------------
    @property
    def is_empty(self) -> np.ndarray:
        """Booleans: True where the element is the empty set."""
        return self._lo > self._hi

    @property
    def is_entire(self) -> np.ndarray:
        """Booleans: True where the element is [-inf, inf]."""
        return (self._lo == -INF) & (self._hi == INF)

    @property
    def is_point(self) -> np.ndarray:
        """Booleans: True where the element is a single double [x, x]."""
        return self._lo == self._hi

    @property
    def mid(self) -> np.ndarray:
        """Midpoint rounded to nearest; 0 for entire, +-MAX for half-lines, NaN if empty."""
        lo, hi = self._lo, self._hi
        with np.errstate(all="ignore"):
            m = (lo + hi) * 0.5
            m = np.where(np.isfinite(m), m, lo * 0.5 + hi * 0.5)
            m = np.where(lo == -INF, np.where(hi == INF, 0.0, -rnd.MAX), m)
            m = np.where(hi == INF, np.where(lo == -INF, 0.0, rnd.MAX), m)
            m = np.where(self.is_empty, np.nan, m)
        return m

    @property
    def wid(self) -> np.ndarray:
        """Width hi - lo rounded up; NaN if empty."""
        lo, hi = np.atleast_1d(self._lo, self._hi)
        with np.errstate(all="ignore"):
            w = rnd.sub_up(hi, lo)
        return np.where(self.is_empty, np.nan, w.reshape(self.shape))

    @property
    def rad(self) -> np.ndarray:
        """Radius: the least r with [mid - r, mid + r] containing the interval; NaN if empty."""
        m, lo, hi = np.atleast_1d(self.mid, self._lo, self._hi)
        with np.errstate(all="ignore"):
            r = np.maximum(rnd.sub_up(m, lo), rnd.sub_up(hi, m))
        return np.where(self.is_empty, np.nan, r.reshape(self.shape))

    @property
    def mag(self) -> np.ndarray:
        """max ``|x|`` over the interval; NaN if empty."""
        m = np.maximum(np.abs(self._lo), np.abs(self._hi))
        return np.where(self.is_empty, np.nan, m)

    @property
    def mig(self) -> np.ndarray:
        """min ``|x|`` over the interval; NaN if empty."""
        m = np.where((self._lo <= 0) & (self._hi >= 0), 0.0,
                     np.minimum(np.abs(self._lo), np.abs(self._hi)))
        return np.where(self.is_empty, np.nan, m)

    def contains(self, points: Any) -> np.ndarray:
        """Elementwise (broadcast): is the real number in the interval.

        Parameters
        ----------
        points : array_like
            Real numbers, broadcast with the array. Exact numbers (ints of any size,
            ``Fraction``, ``Decimal``, ``np.longdouble``) are compared exactly, not as
            their nearest double; infinities are not real numbers and are in no interval.

        Returns
        -------
        numpy.ndarray of bool
            True where the number lies in the interval (never in an empty one).

        Examples
        --------
        >>> from fractions import Fraction
        >>> from boundfit.interval import IntervalArray, interval
        >>> IntervalArray([0, 1], [1, 2]).contains(1)
        array([ True,  True])
        >>> interval(2**53).contains([2**53, 2**53 + 1])   # 2**53 + 1 is not a double
        array([ True, False])
        >>> bool(interval(0, 0.3).contains(Fraction(3, 10)))   # the double 0.3 < 3/10
        False
        """
        return _setops.contains(self, points)

    # --- operators -------------------------------------------------------------------
    # An operand that outranks IntervalArray (a traced model Symbol) takes the operation.
    def __add__(self, other): return _binary(_arith.add, self, other)
    def __radd__(self, other): return _binary(_arith.add, other, self)
    def __sub__(self, other): return _binary(_arith.sub, self, other)
    def __rsub__(self, other): return _binary(_arith.sub, other, self)
    def __mul__(self, other): return _binary(_arith.mul, self, other)
    def __rmul__(self, other): return _binary(_arith.mul, other, self)
    def __truediv__(self, other): return _binary(_arith.div, self, other)
    def __rtruediv__(self, other): return _binary(_arith.div, other, self)
    def __neg__(self): return _arith.neg(self)
    def __pos__(self): return self
    def __abs__(self): return _elem.abs(self)
    def __matmul__(self, other): return _binary(_linalg.matmul, self, other)
    def __rmatmul__(self, other): return _binary(_linalg.matmul, other, self)
    def __pow__(self, exponent):
        """pown where the exponent is a number that is an integer (per element for arrays),
        pow elsewhere and for IntervalArray exponents: see :func:`elementary.power`."""
        return _binary(_elem.power, self, exponent)

    def __rpow__(self, base): return _binary(_elem.power, base, self)

    def __eq__(self, other):  # elementwise, like numpy
        return _binary(_setops.equal, self, other)

    def __ne__(self, other):
        result = _binary(_setops.equal, self, other)
        return result if result is NotImplemented else ~result

    __hash__ = None  # type: ignore[assignment]

    def __bool__(self):
        raise TypeError("the truth value of an IntervalArray is ambiguous; "
                        "use iv.subset, .contains or .is_empty")

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        from .ufuncs import dispatch_ufunc
        if any(defers_to(x) for x in inputs):
            return NotImplemented
        return dispatch_ufunc(ufunc, method, inputs, kwargs)

    def __array_function__(self, func, types, args, kwargs):
        from .protocol import dispatch_function
        return dispatch_function(func, types, args, kwargs)

    # --- pickling and copies: the bounds stay read-only, the empty flag is kept ----------
    def __reduce__(self):
        return (_restore, (self._lo, self._hi, self._may_be_empty))

    def __copy__(self) -> "IntervalArray":
        return self

    def __deepcopy__(self, memo: dict) -> "IntervalArray":
        return self.copy()

    # --- printing --------------------------------------------------------------------
    def __repr__(self) -> str:
        """Text that evaluates back to this array: ``interval(1, 2)``, ``IntervalArray([0,
        1], [1, 2])``, ``empty()`` (names from :mod:`boundfit.interval`)."""
        from .printing import repr_interval
        return repr_interval(self)

    def __str__(self) -> str:
        """Readable text: ``[1, 2]``, an aligned listing of [lo, hi] for arrays."""
        from .printing import format_array
        return format_array(self)


def _empty_mask(empty: Any) -> np.ndarray:
    """The ``empty`` argument as a boolean array."""
    mask = np.asarray(empty)
    if mask.dtype != bool:
        raise TypeError(f"empty must be booleans (True where the element is the empty set), "
                        f"got dtype {mask.dtype}")
    return mask


def _check_bounds(lo: np.ndarray, hi: np.ndarray) -> None:
    """Raise ValueError unless every (lo, hi) is a nonempty interval."""
    if np.isnan(lo).any() or np.isnan(hi).any():
        raise ValueError("interval bounds must not be NaN")
    bad = lo > hi
    if bad.any():
        i = np.unravel_index(np.argmax(bad), bad.shape) if bad.ndim else ()
        raise ValueError(
            f"lo > hi at index {tuple(int(k) for k in i)}: "
            f"[{format_bound(lo[i])}, {format_bound(hi[i])}] is not an interval "
            "(use iv.empty() or empty= for the empty set)"
        )
    if (lo == INF).any() or (hi == -INF).any():
        raise ValueError("an interval's lower bound must be < +inf and its upper bound > -inf")


def defers_to(other: Any) -> bool:
    """An operand of a type with a higher ``__array_priority__`` that is not an array
    (a traced model Symbol): IntervalArray operators return NotImplemented for it, so that
    its own reflected operator records the operation."""
    return (not isinstance(other, (IntervalArray, np.ndarray, np.generic))
            and getattr(type(other), "__array_priority__", 0) > IntervalArray.__array_priority__)


def _binary(operation, a: Any, b: Any):
    other = b if isinstance(a, IntervalArray) else a
    return NotImplemented if defers_to(other) else operation(a, b)


def _restore(lo: np.ndarray, hi: np.ndarray, may_be_empty: bool) -> IntervalArray:
    """Unpickle: bounds checked again (a pickle is outside data), then made read-only."""
    lo = np.array(lo, dtype=np.float64)
    hi = np.array(hi, dtype=np.float64)
    if lo.shape != hi.shape:
        raise ValueError(f"pickled IntervalArray has bounds of shapes {lo.shape} and {hi.shape}")
    empty = (lo == INF) & (hi == -INF)
    bad = ~empty & ~((lo <= hi) & (lo < INF) & (hi > -INF))
    if bad.any():
        raise ValueError("pickled IntervalArray holds bounds that are not intervals")
    return IntervalArray._make(lo, hi, bool(may_be_empty) or bool(empty.any()))


def as_interval(x: Any) -> IntervalArray:
    """An IntervalArray as it is, or numbers and arrays as their enclosures.

    Parameters
    ----------
    x : IntervalArray or array_like
        An IntervalArray (returned as it is), or numbers, each becoming the tightest
        interval holding it: a point where it is a double, else its two neighbouring
        doubles (``IntervalArray(x)``).

    Returns
    -------
    IntervalArray
        ``x`` itself, or the enclosures of its numbers.

    Examples
    --------
    >>> from boundfit.interval import as_interval, interval
    >>> as_interval([1.5, 2])
    IntervalArray([1.5,   2], [1.5,   2])
    >>> x = interval(0, 1)
    >>> as_interval(x) is x
    True
    """
    if isinstance(x, IntervalArray):
        return x
    return IntervalArray(x)


def interval(lo: Any, hi: Any = None) -> IntervalArray:
    """One interval [lo, hi], as a 0-d IntervalArray.

    Parameters
    ----------
    lo : number
        The lower bound, rounded down where a double cannot hold it (an int beyond 2**53,
        a ``Fraction``, a ``Decimal``, an ``np.longdouble``); -inf for an unbounded one.
        With ``hi`` omitted: the value enclosed (see ``hi``).
    hi : number, optional
        The upper bound, rounded up where a double cannot hold it; +inf for an unbounded
        one. Default None: the tightest interval holding ``lo``, the point [lo, lo] where
        ``lo`` is a double.

    Returns
    -------
    IntervalArray
        A 0-d array: the interval, which contains the exact [lo, hi].

    Raises
    ------
    ValueError
        For an array argument (use :class:`IntervalArray`), lo > hi (use
        :func:`~boundfit.interval.empty` for the empty set), a NaN bound, lo = +inf or
        hi = -inf.
    TypeError
        For bounds that are not numbers; decimal text goes through
        :func:`~boundfit.interval.enclose`.

    Examples
    --------
    >>> from fractions import Fraction
    >>> from boundfit.interval import interval
    >>> interval(1, 2) * interval(-3, 4)
    interval(-6, 8)
    >>> interval(3)
    interval(3, 3)
    >>> interval(Fraction(1, 3))           # the two doubles around 1/3
    interval(0.3333333333333333, 0.33333333333333337)
    >>> interval(0, float("inf"))
    interval(0, float('inf'))
    >>> interval([1, 2])
    Traceback (most recent call last):
    ...
    ValueError: interval() makes a single interval; use IntervalArray for arrays
    """
    if np.ndim(lo) or np.ndim(hi):
        raise ValueError("interval() makes a single interval; use IntervalArray for arrays")
    return IntervalArray(lo, hi)


def empty(shape: Any = ()) -> IntervalArray:
    """An array of empty sets (lo = +inf, hi = -inf).

    Parameters
    ----------
    shape : int or tuple of int, optional
        The array's shape. Default (): one empty set.

    Returns
    -------
    IntervalArray
        Every element the empty set.

    Examples
    --------
    >>> from boundfit.interval import empty, interval
    >>> empty()
    empty()
    >>> bool(empty().is_empty), bool(interval(0, 1).is_empty)
    (True, False)
    """
    return IntervalArray._make(np.full(shape, INF), np.full(shape, -INF), True)


def entire(shape: Any = ()) -> IntervalArray:
    """An array of [-inf, inf], the whole real line.

    Parameters
    ----------
    shape : int or tuple of int, optional
        The array's shape. Default (): one interval.

    Returns
    -------
    IntervalArray
        Every element [-inf, inf].

    Examples
    --------
    >>> from boundfit.interval import entire
    >>> entire()
    interval(float('-inf'), float('inf'))
    """
    return IntervalArray._make(np.full(shape, -INF), np.full(shape, INF), False)


from . import arithmetic as _arith  # noqa: E402  (operators dispatch to these modules)
from . import elementary as _elem  # noqa: E402
from . import linalg as _linalg  # noqa: E402
from . import setops as _setops  # noqa: E402
