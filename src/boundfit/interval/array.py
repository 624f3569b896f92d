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

    ``IntervalArray(lo, hi)`` broadcasts ``lo`` and ``hi`` together; ``IntervalArray(x)``
    gives point intervals. ``empty`` (booleans, broadcast with the bounds) marks the
    elements that are the empty set; the bounds given there are not read. Raises ValueError
    for NaN, lo > hi, lo = +inf or hi = -inf elsewhere; TypeError for non-numeric data. Use
    :func:`empty` for arrays of empty sets.

    It takes part in numpy's protocols: the ufuncs of :mod:`.ufuncs` (``np.sin(x)``,
    ``np.add(x, 1)``) and the functions of :mod:`.protocol` (``np.sum``, ``np.dot``,
    ``np.concatenate``, ``np.stack``, ``np.where``, ``np.shape``, ...) return
    IntervalArrays; any other numpy function raises a TypeError that names it.
    ``repr`` is Python text that evaluates back to an equal array (docs/interval_array.md).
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
        return self._lo.shape

    @property
    def dtype(self) -> np.dtype:
        """The dtype of the bounds (float64); each element is an interval of such numbers."""
        return self._lo.dtype

    @property
    def ndim(self) -> int:
        return self._lo.ndim

    @property
    def size(self) -> int:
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
        return IntervalArray._make(self._lo.reshape(*shape), self._hi.reshape(*shape),
                                   self._may_be_empty)

    def ravel(self) -> "IntervalArray":
        return self.reshape(-1)

    @property
    def T(self) -> "IntervalArray":
        return IntervalArray._make(self._lo.T, self._hi.T, self._may_be_empty)

    def copy(self) -> "IntervalArray":
        return IntervalArray._make(self._lo.copy(), self._hi.copy(), self._may_be_empty)

    def sum(self, axis: Any = None, keepdims: bool = False) -> "IntervalArray":
        """The rigorous sum over ``axis`` (all axes by default), as :func:`.summation.sum`."""
        from .summation import sum as interval_sum
        return interval_sum(self, axis=axis, keepdims=keepdims)

    def __array__(self, *args: Any, **kwargs: Any):
        raise TypeError(NO_FLOAT_VALUE)

    # --- numeric properties (IEEE 1788 inf, sup, mid, wid, rad, mag, mig) -------------
    @property
    def is_empty(self) -> np.ndarray:
        return self._lo > self._hi

    @property
    def is_entire(self) -> np.ndarray:
        return (self._lo == -INF) & (self._hi == INF)

    @property
    def is_point(self) -> np.ndarray:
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
        """max |x| over the interval; NaN if empty."""
        m = np.maximum(np.abs(self._lo), np.abs(self._hi))
        return np.where(self.is_empty, np.nan, m)

    @property
    def mig(self) -> np.ndarray:
        """min |x| over the interval; NaN if empty."""
        m = np.where((self._lo <= 0) & (self._hi >= 0), 0.0,
                     np.minimum(np.abs(self._lo), np.abs(self._hi)))
        return np.where(self.is_empty, np.nan, m)

    def contains(self, points: Any) -> np.ndarray:
        """Elementwise (broadcast): is the real number in the interval. Exact numbers are
        compared exactly (2**53 + 1 is not in [2**53, 2**53]); infinities are not real
        numbers and are in no interval."""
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
    """An IntervalArray as it is, or numbers and arrays as point intervals."""
    if isinstance(x, IntervalArray):
        return x
    return IntervalArray(x)


def interval(lo: Any, hi: Any = None) -> IntervalArray:
    """A 0-d interval [lo, hi]; ``interval(3)`` is the point [3, 3]."""
    if np.ndim(lo) or np.ndim(hi):
        raise ValueError("interval() makes a single interval; use IntervalArray for arrays")
    return IntervalArray(lo, hi)


def empty(shape: Any = ()) -> IntervalArray:
    """An array of empty sets (lo = +inf, hi = -inf)."""
    return IntervalArray._make(np.full(shape, INF), np.full(shape, -INF), True)


def entire(shape: Any = ()) -> IntervalArray:
    """An array of [-inf, inf]."""
    return IntervalArray._make(np.full(shape, -INF), np.full(shape, INF), False)


from . import arithmetic as _arith  # noqa: E402  (operators dispatch to these modules)
from . import elementary as _elem  # noqa: E402
from . import linalg as _linalg  # noqa: E402
from . import setops as _setops  # noqa: E402
