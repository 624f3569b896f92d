"""Bounded-error data: measurements y_k = f(t_k, p) + e_k with e_k in known bounds.

Every form is reduced to the interval each model output must lie in, f(t_k, p) in F_k:

* ``Data(inputs, y=y, error=E)``: |e_k| <= E_k (scalar or one bound per measurement), so
  F_k = [y_k - E_k, y_k + E_k];
* ``Data(inputs, y=y, error=(e_lo, e_hi))``: e_k in [e_lo_k, e_hi_k] (the paper's 0.5*rand
  is ``error=(0.0, 0.5)``), so F_k = [y_k - e_hi_k, y_k - e_lo_k];
* ``Data(inputs, y_lo=..., y_hi=...)``: interval-valued measurements, F_k = [y_lo_k, y_hi_k];
* ``Data(inputs, y=y)``: point measurements without an error bound, for least squares
  (:func:`~boundfit.estimate.global_lsq.global_lsq` needs none); there is no F_k, so
  :func:`~boundfit.estimate.feasible.feasible_set` refuses them (``has_error_bound`` is
  False, the targets below are None).

Every number (y, E, e_lo, e_hi, y_lo, y_hi, inputs) is taken as the EXACT real it denotes:
a float, an int of any size, a ``Fraction``, a ``Decimal``, an ``np.longdouble``, or an
``IntervalArray`` enclosing an exact value that a double cannot hold (``iv.enclose(["0.1"])``
for decimal text: the exact value is some unknown point of the interval). Since F_k is in
general not a pair of doubles, it is kept twice, rounded in opposite directions:

* the OUTER target [y_lo_k, y_hi_k] holds every f consistent with the data for some value
  in each given enclosure (bounds rounded outward): the outer approximation uses it, so it
  keeps every parameter consistent with the data;
* the INNER target [inner_lo_k, inner_hi_k] holds only f consistent with the data for every
  value in each given enclosure (bounds rounded inward): the inner approximation uses it, so
  an inner point is consistent with the exact data. Where no double is provably consistent
  the inner target is empty (inner_lo_k > inner_hi_k): no point passes the inner test for
  that measurement.

With y in [Y_lo, Y_hi], e_lo in [a_lo, a_hi] and e_hi in [b_lo, b_hi] (a symmetric bound E in
[E_lo, E_hi] is e_lo = -E, e_hi = E):

    outer: [down(Y_lo - b_hi), up(Y_hi - a_lo)]      inner: [up(Y_hi - b_lo), down(Y_lo - a_hi)]

and for interval data y_lo in [c_lo, c_hi], y_hi in [d_lo, d_hi]: outer [c_lo, d_hi], inner
[c_hi, d_lo]. A number that is a double has a point enclosure, so both targets coincide where
y - E is exact.

Vector measurements (a model with m outputs, e.g. the (x, y) of an arm's end effector):
``y`` is an (N, m) array, or a dict output name -> (N,) values; ``error`` is a scalar, one
bound per output ((m,), or a dict name -> bound or (N,) bounds), an (N, m) array, or a pair
(e_lo, e_hi) of those (numpy broadcasting against (N, m)); ``y_lo``/``y_hi`` likewise. Row k
is one measurement: its m values are taken at the same inputs, and a parameter is consistent
with it where every output meets its target (``outliers=q`` counts rows). The targets are
then (N, m) arrays; ``outputs`` holds the names (a dict's keys) or None (by position).

Inputs (regressors such as an angle) given as floats stay float arrays; an input with a value
that a double cannot hold becomes the IntervalArray of its enclosures; an input given as an
IntervalArray is an interval input (the true input lies in it): outer boxes keep every
parameter consistent for some input in it, inner boxes hold parameters consistent for every
input in it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import interval as iv
from ..interval import convert
from ..interval import rounding as rnd


class Data:
    """Measurements with their error bounds, reduced to outer and inner targets.

    Measurement k says f(t_k, p) lies in a target F_k: [y_k - E_k, y_k + E_k] for a
    symmetric bound, [y_k - e_hi_k, y_k - e_lo_k] for an error in [e_lo_k, e_hi_k],
    [y_lo_k, y_hi_k] for interval data. Every number is taken as the exact real it denotes,
    so F_k is kept twice: the outer target (rounded outward, used by the outer
    approximation) holds F_k, the inner target (rounded inward, used by the inner one) lies
    in it (see :mod:`boundfit.estimate.data` for the formulas).

    Every number (of ``y``, ``error``, ``y_lo``, ``y_hi``, ``inputs``) may be a float, an
    int of any size, a ``Fraction``, a ``Decimal``, an ``np.longdouble``, or an
    IntervalArray enclosing an exact value (``iv.enclose(["0.1"])`` for decimal text):
    outer targets use the far end of each enclosure, inner targets the near end (for a
    symmetric E in [E_lo, E_hi]: E_hi outer, E_lo inner).

    Parameters
    ----------
    inputs : dict of str to array_like, optional
        Input name -> one value per measurement ((N,) numbers), the model's regressors
        (an angle, a time). Values that are doubles stay a float array; one that a double
        cannot hold makes the input the IntervalArray of its enclosures; an
        :class:`~boundfit.interval.IntervalArray` is an interval input (errors in
        variables: the true input lies somewhere in it). Default None: no inputs.
    y : array_like or dict, optional
        The measurements: (N,) numbers; for a model with m outputs an (N, m) array, or a
        dict output name -> (N,) values (row k holds the m values taken at input row k).
        Give it with ``error``, or alone (no error bound: least squares only).
    error : number, array_like, dict or tuple, optional
        The bound of y - f, in the units of ``y``: a number E >= 0 or one per measurement
        ((N,)) for ``|e_k| <= E_k``; a pair ``(e_lo, e_hi)`` of those for e_k in
        [e_lo_k, e_hi_k] (``(0.0, 0.5)``: y overstates f by up to 0.5). For vector data,
        also one per output ((m,), or a dict name -> bound or (N,) bounds), (N, m) or
        (N, 1), in each form. Default None: no bound, which
        :func:`~boundfit.global_lsq` accepts and :func:`~boundfit.feasible_set` refuses.
    y_lo, y_hi : array_like or dict, optional
        Interval-valued measurements, F_k = [y_lo_k, y_hi_k], in the shapes of ``y``;
        both, in place of ``y`` and ``error``.

    Attributes
    ----------
    y_lo, y_hi : numpy.ndarray or None
        The outer targets, (N,) floats ((N, m) for vector data) rounded outward; None for
        data without an error bound.
    inner_lo, inner_hi : numpy.ndarray or None
        The inner targets, rounded inward (inner_lo > inner_hi where no double is provably
        consistent); None for data without an error bound.
    inputs : dict
        Input name -> (N,) floats or IntervalArray.
    y : numpy.ndarray or None
        The measurements where they are doubles, else the midpoint of their enclosure;
        None for interval data.
    y_enclosure : IntervalArray or None
        Holds the exact y; None for interval data.
    error : tuple of IntervalArray or None
        (e_lo, e_hi), holding the exact bounds of y - f; None for interval data and data
        without an error bound.
    outputs : tuple of str or None
        The output names of dict data (matched with the model's ``outputs``); None where
        the outputs are by position.
    lines : list of int or None
        The file line of each row where the data were read from a table file (as
        ``boundfit estimate`` reads them); else None.

    Raises
    ------
    ValueError
        Both ``y`` and ``y_lo``/``y_hi``, or neither; ``error`` with interval data; no
        measurements; an input or bound with another number of values than there are
        measurements; a negative symmetric bound, e_lo > e_hi or y_lo > y_hi; a NaN or
        infinite value; outputs that do not match between ``y``, ``error``, ``y_lo`` and
        ``y_hi``.
    TypeError
        Values that are not real numbers (text included: decimal text goes through
        :func:`~boundfit.interval.enclose`).

    Examples
    --------
    >>> from boundfit import Data
    >>> data = Data({"t": [1.0, 2.0, 3.0]}, y=[2.1, 3.9, 6.2], error=0.5)
    >>> data
    Data(n=3, inputs={t: float}, y in [1.6, 6.7])
    >>> data.y_lo.tolist(), data.y_hi.tolist()
    ([1.6, 3.4, 5.7], [2.6, 4.4, 6.7])

    An error in [0, 0.5] (y overstates f by up to 0.5), and interval data:

    >>> Data({"t": [1.0, 2.0]}, y=[1.0, 2.0], error=(0.0, 0.5)).y_lo.tolist()
    [0.5, 1.5]
    >>> Data({"t": [1.0, 2.0]}, y_lo=[0.9, 1.8], y_hi=[1.1, 2.2])
    Data(n=2, inputs={t: float}, y in [0.9, 2.2])

    Exact values: y = 1/10 and E = 1/20 give F = [1/20, 3/20], which no pair of doubles
    is. The outer target holds it and the inner target lies in it:

    >>> from fractions import Fraction
    >>> exact = Data({"t": [1.0]}, y=[Fraction(1, 10)], error=Fraction(1, 20))
    >>> exact.y_lo.tolist(), exact.inner_lo.tolist()
    ([0.04999999999999999], [0.05000000000000001])
    >>> Fraction(exact.y_lo[0]) < Fraction(1, 20) < Fraction(exact.inner_lo[0])
    True

    Vector data (two outputs named by a dict, an error bound per output), and point data
    for least squares alone:

    >>> xy = Data({"t": [0.0, 1.0]}, y={"x": [1.0, 2.0], "y": [0.5, 0.0]},
    ...           error={"x": 0.1, "y": 0.2})
    >>> xy
    Data(n=2, outputs=2, inputs={t: float}, y in [-0.2, 2.1])
    >>> xy.outputs, xy.y_lo.shape
    (('x', 'y'), (2, 2))
    >>> Data({"t": [1.0, 2.0]}, y=[1.0, 2.0]).has_error_bound
    False
    """

    y: np.ndarray | None
    y_enclosure: iv.IntervalArray | None
    error: tuple[iv.IntervalArray, iv.IntervalArray] | None
    y_lo: np.ndarray | None
    y_hi: np.ndarray | None
    inner_lo: np.ndarray | None
    inner_hi: np.ndarray | None

    def __init__(self, inputs: dict[str, Any] | None = None, y: Any = None,
                 error: Any = None, y_lo: Any = None, y_hi: Any = None):
        self.inputs = {name: _input(name, v) for name, v in (inputs or {}).items()}
        self.lines: list[int] | None = None     # each row's line in its file, if read from one
        self.outputs, columns = _vector_columns(y, error, y_lo, y_hi)
        if columns is not None:
            self._stack([_column_data(inputs, label, c) for label, c in columns])
            return
        if y is not None:
            if y_lo is not None or y_hi is not None:
                raise ValueError("give either y with error, or y_lo and y_hi, not both")
            self.y_enclosure = _enclosure("y", y)
            self.y = self.y_enclosure.mid
            if error is None:               # least squares needs no bound; feasible sets do
                self.error = self.y_lo = self.y_hi = self.inner_lo = self.inner_hi = None
            else:
                self.error = _error_bounds(error, self.y_enclosure.size)
                self._targets_from_errors(self.y_enclosure, *self.error)
        else:
            if y_lo is None or y_hi is None:
                raise ValueError("give y with error=..., or both y_lo and y_hi")
            if error is not None:
                raise ValueError("error applies to y; interval data y_lo, y_hi carry their own")
            self.y = self.y_enclosure = self.error = None
            self._targets_from_intervals(_enclosure("y_lo", y_lo), _enclosure("y_hi", y_hi))
        if self.n == 0:
            raise ValueError("the data have no measurements")
        for name, value in self.inputs.items():
            n = value.shape[0] if value.ndim else 1
            if value.ndim != 1 or n != self.n:
                raise ValueError(f"input {name!r} has {n} values for {self.n} measurements")

    def _targets_from_errors(self, y: iv.IntervalArray, e_lo: iv.IntervalArray,
                             e_hi: iv.IntervalArray) -> None:
        """F = y - [e_lo, e_hi]: outer [down(Y_lo - b_hi), up(Y_hi - a_lo)], inner
        [up(Y_hi - b_lo), down(Y_lo - a_hi)]."""
        self.y_lo = rnd.add_down(y.lo, -e_hi.hi)
        self.y_hi = rnd.add_up(y.hi, -e_lo.lo)
        self.inner_lo = rnd.add_up(y.hi, -e_hi.lo)
        self.inner_hi = rnd.add_down(y.lo, -e_lo.hi)

    def _targets_from_intervals(self, y_lo: iv.IntervalArray, y_hi: iv.IntervalArray) -> None:
        """F = [y_lo, y_hi]: outer [c_lo, d_hi], inner [c_hi, d_lo]."""
        if y_lo.shape != y_hi.shape:
            raise ValueError(f"y_lo and y_hi have different lengths "
                             f"({y_lo.size} and {y_hi.size})")
        bad = np.flatnonzero(y_lo.lo > y_hi.hi)
        if bad.size:
            raise ValueError(f"y_lo > y_hi at measurement {int(bad[0])} "
                             f"({float(y_lo.lo[bad[0]])!r} > {float(y_hi.hi[bad[0]])!r})")
        self.y_lo, self.y_hi = y_lo.lo.copy(), y_hi.hi.copy()
        self.inner_lo, self.inner_hi = y_lo.hi.copy(), y_hi.lo.copy()

    def _stack(self, columns: list["Data"]) -> None:
        """The (N, m) targets of a vector measurement from its m one-output columns (one
        column: (N,) targets, as for 1-d data)."""
        if len(columns) == 1:
            for name in ("y_lo", "y_hi", "inner_lo", "inner_hi", "y", "y_enclosure", "error"):
                setattr(self, name, getattr(columns[0], name))
            return
        bounded = [c.has_error_bound for c in columns]
        if any(bounded) and not all(bounded):
            missing = bounded.index(False)
            raise ValueError(f"no error bound for {self._label(missing)} (give every output "
                             "one, or none for least squares alone)")
        for name in ("y_lo", "y_hi", "inner_lo", "inner_hi"):
            setattr(self, name, np.stack([getattr(c, name) for c in columns], axis=1)
                    if bounded[0] else None)
        if columns[0].y is None:
            self.y = self.y_enclosure = self.error = None
            return
        # From here every column has y (all or none were given y), and error bounds where
        # the first has them (mixed bounds raised above): the filters drop nothing.
        self.y = np.stack([c.y for c in columns if c.y is not None], axis=1)
        self.y_enclosure = iv.stack([c.y_enclosure for c in columns], axis=1)
        errors = [c.error for c in columns if c.error is not None]
        self.error = ((iv.stack([e[0] for e in errors], axis=1),
                       iv.stack([e[1] for e in errors], axis=1))
                      if bounded[0] else None)

    def _label(self, j: int) -> str:
        return f"output {self.outputs[j]!r}" if self.outputs else f"output {j}"

    @property
    def has_error_bound(self) -> bool:
        """Whether the data bound each output (error bounds or interval data): False for
        ``Data(inputs, y)``, point measurements for least squares alone."""
        return self.y_lo is not None

    @property
    def _values(self):
        """The targets, or for data without error bounds the measurements' enclosure."""
        return self.y_lo if self.y_lo is not None else self.y_enclosure

    @property
    def n(self) -> int:
        """The number of measurements (rows)."""
        return self._values.shape[0]

    @property
    def n_outputs(self) -> int:
        """The values per measurement: 1, or m for vector measurements."""
        return 1 if self._values.ndim == 1 else self._values.shape[1]

    def output_targets(self, names: tuple[str, ...]) -> tuple[np.ndarray, ...]:
        """(y_lo, y_hi, inner_lo, inner_hi) as (m, N) arrays, columns in the order of the
        model outputs ``names`` (matched by name where the data have names). Data without
        error bounds have none: ValueError."""
        if not self.has_error_bound:
            raise ValueError("the data have no error bound (Data(inputs, y) without error=): "
                             "a feasible set needs one, error=E or error=(e_lo, e_hi) (least "
                             "squares, global_lsq, does not)")
        order = _output_order(self.outputs, names, self.n_outputs)
        return tuple(np.asarray(getattr(self, a)).reshape(self.n, -1)[:, order].T.copy()
                     for a in ("y_lo", "y_hi", "inner_lo", "inner_hi"))

    def __repr__(self) -> str:
        inputs = ", ".join(f"{k}: {'interval' if isinstance(v, iv.IntervalArray) else 'float'}"
                           for k, v in self.inputs.items())
        outs = f", outputs={self.n_outputs}" if self.n_outputs > 1 else ""
        if self.y_lo is not None and self.y_hi is not None:
            return (f"Data(n={self.n}{outs}, inputs={{{inputs}}}, y in [{self.y_lo.min():g}, "
                    f"{self.y_hi.max():g}])")
        y = self._values                # no error bound: the measurements' enclosure
        return (f"Data(n={self.n}{outs}, inputs={{{inputs}}}, y in "
                f"[{y.lo.min():g}, {y.hi.max():g}], no error bound)")


def _input(name: str, value: Any):
    """An input as (N,) floats where every value is a double, else as its enclosures."""
    if isinstance(value, iv.IntervalArray):     # checked as the numbers are: 1-d, finite
        return _enclosure(f"input {name!r}", value)
    x = _enclosure(f"input {name!r}", value)
    return x.lo.copy() if np.array_equal(x.lo, x.hi) else x


def _enclosure(name: str, value: Any, not_finite: str | None = None) -> iv.IntervalArray:
    """The 1-d IntervalArray holding each exact value (a point where it is a double),
    with a clear error for anything that is not finite real numbers (for a NaN, an
    infinity or a value beyond the float range: ``not_finite`` where given, else a
    message naming the value and its measurement)."""
    if isinstance(value, iv.IntervalArray):
        lo, hi = value.lo, value.hi
        if value.is_empty.any():
            raise ValueError(f"{name} has an empty interval at measurement "
                             f"{int(np.flatnonzero(value.is_empty.ravel())[0])}")
    else:
        lo, hi = convert.outward(value, name)
    lo, hi = np.atleast_1d(lo), np.atleast_1d(hi)
    if lo.ndim != 1:
        raise ValueError(f"{name} must be 1-d (one value per measurement), got shape {lo.shape}")
    _check_finite(name, lo, hi, not_finite)
    return iv.IntervalArray._make(lo, hi, False)


def _check_finite(name: str, lo: np.ndarray, hi: np.ndarray, message: str | None) -> None:
    """ValueError (``message``, else one naming the first bad value) where a bound is NaN
    or infinite: a NaN or infinite value, or one beyond the float range (one finite end)."""
    bad = np.flatnonzero(~(np.isfinite(lo) & np.isfinite(hi)))
    if not bad.size:
        return
    k = int(bad[0])
    if message is not None:
        raise ValueError(message)
    if np.isfinite(lo[k]) or np.isfinite(hi[k]):
        raise ValueError(f"{name} has a value beyond the float range at measurement {k}")
    raise ValueError(f"{name} has a non-finite value ({float(lo[k])!r}) at measurement {k}")


def _error_bounds(error: Any, n: int) -> tuple[iv.IntervalArray, iv.IntervalArray]:
    """(e_lo, e_hi): IntervalArrays of n enclosures of the bounds of y - f."""
    if isinstance(error, tuple):
        if len(error) != 2:
            raise ValueError("an asymmetric error is a pair (e_lo, e_hi)")
        e_lo = _broadcast(_enclosure_of_bound("error lower bound", error[0]), n)
        e_hi = _broadcast(_enclosure_of_bound("error upper bound", error[1]), n)
        bad = np.flatnonzero(e_lo.lo > e_hi.hi)
        if bad.size:
            raise ValueError(f"error lower bound > upper bound at measurement {int(bad[0])}")
        return e_lo, e_hi
    e = _broadcast(_enclosure_of_bound("error", error), n)
    bad = np.flatnonzero(e.lo < 0)
    if bad.size:
        raise ValueError(f"error bounds must be >= 0, got {float(e.lo[bad[0]])!r} at "
                         f"measurement {int(bad[0])}")
    return iv.IntervalArray._make(-e.hi, -e.lo, False), e


def _enclosure_of_bound(name: str, value: Any) -> iv.IntervalArray:
    """An error bound: a number or one per measurement, finite."""
    try:
        return _enclosure(name, value, not_finite=f"{name} must be finite")
    except TypeError:
        raise TypeError(f"{name} must be a number or an array of numbers") from None


def _broadcast(x: iv.IntervalArray, n: int) -> iv.IntervalArray:
    if x.size not in (1, n):
        raise ValueError(f"the error bounds have {x.size} values for {n} measurements "
                         "(give one bound, or one per measurement)")
    return iv.IntervalArray._make(np.broadcast_to(x.lo, (n,)), np.broadcast_to(x.hi, (n,)),
                                  False)


# --- vector measurements: one column per output ------------------------------------------

def _vector_columns(y, error, y_lo, y_hi) -> tuple[tuple[str, ...] | None,
                                                   list[tuple[str, dict[str, Any]]] | None]:
    """(output names or None, (label, keyword arguments) of each output's column) for
    vector data; (None, None) for one value per measurement."""
    main = y if y is not None else y_lo
    if _width(main) is None and not isinstance(main, dict):
        return None, None                    # one value per measurement: Data's own checks
    if y is not None and (y_lo is not None or y_hi is not None):
        raise ValueError("give either y with error, or y_lo and y_hi, not both")
    if y is None and error is not None:
        raise ValueError("error applies to y; interval data y_lo, y_hi carry their own")
    if isinstance(main, dict):
        if not all(isinstance(k, str) and k for k in main):
            raise ValueError(f"the outputs of a dict y must be named by non-empty strings, "
                             f"got {list(main)}")
        names = tuple(main)
        if not names:
            raise ValueError("y has no outputs (an empty dict)")
        if y_hi is not None and y is None and (not isinstance(y_hi, dict)
                                               or set(y_hi) != set(names)):
            raise ValueError(f"y_lo and y_hi must name the same outputs ({list(names)})")
        m = len(names)
    else:
        width = _width(main)
        if not width:                        # 0 (None returned above)
            raise ValueError("y has no outputs (an array with 0 columns)")
        m = width
        names = None
    labels = names or tuple(f"output {j}" for j in range(m))
    columns = []
    for j, label in enumerate(labels):
        if y is not None:
            columns.append((label, {"y": _column(y, j, label, m, names, "y"),
                                    "error": _error_column(error, j, label, m, names)}))
        else:
            columns.append((label, {"y_lo": _column(y_lo, j, label, m, names, "y_lo"),
                                    "y_hi": _column(y_hi, j, label, m, names, "y_hi")}))
    return names, columns


def _column_data(inputs, label: str, kwargs: dict) -> "Data":
    """One output's column as one-output Data; its errors name the output."""
    try:
        return Data(inputs, **kwargs)
    except (ValueError, TypeError) as exc:
        if str(exc).startswith("input "):        # about the inputs, not this output
            raise
        where = label if label.startswith("output ") else f"output {label!r}"
        raise type(exc)(f"{where}: {exc}") from None


def _width(value) -> int | None:
    """m for an (N, m) array of numbers, None for a 1-d one."""
    if value is None:
        return None
    if isinstance(value, iv.IntervalArray):
        return value.shape[1] if value.ndim == 2 else None
    arr = np.asarray(value, dtype=object)
    return arr.shape[1] if arr.ndim == 2 else None


def _column(value, j: int, label: str, m: int, names, what: str):
    """Output j's (N,) values of an (N, m) array or a dict."""
    if isinstance(value, dict):
        if names is None or set(value) != set(names):
            raise ValueError(f"{what} must name the outputs {list(names or ())}")
        col = value[names[j]]
        shape = col.shape if isinstance(col, iv.IntervalArray) else np.shape(
            np.asarray(col, dtype=object))
        if len(shape) != 1:
            raise ValueError(f"{what}[{names[j]!r}] must be 1-d (one value per measurement), "
                             f"got shape {shape}")
        return col
    if names is not None:
        raise ValueError(f"{what} is an array but the outputs are named: give a dict")
    if isinstance(value, iv.IntervalArray):
        if value.ndim != 2 or value.shape[1] != m:
            raise ValueError(f"{what} must have shape (N, {m}), got {value.shape}")
        return value[:, j]
    arr = np.asarray(value, dtype=object)
    if arr.ndim != 2 or arr.shape[1] != m:
        raise ValueError(f"{what} must have shape (N, {m}) (one column per output), got "
                         f"{arr.shape}")
    col = arr[:, j]
    return col.astype(float) if np.asarray(value).dtype.kind == "f" else list(col)


def _error_column(error, j: int, label: str, m: int, names):
    """Output j's error bound(s): a scalar, per output ((m,) or a dict), (N, m), (N, 1), or
    a pair (e_lo, e_hi) of those."""
    if error is None:
        return None
    if isinstance(error, tuple):
        if len(error) != 2:
            raise ValueError("an asymmetric error is a pair (e_lo, e_hi)")
        return tuple(_error_column(e, j, label, m, names) for e in error)
    if isinstance(error, dict):
        known = set(names or ())
        unknown = [str(k) for k in error if str(k) not in known]
        if unknown:
            raise ValueError(f"error given for {unknown[0]!r}, which is not an output "
                             f"(the outputs: {sorted(known) or 'unnamed'})")
        missing = [n for n in names if n not in map(str, error)]
        if missing:
            raise ValueError(f"no error bound for output {missing[0]!r}")
        return {str(k): v for k, v in error.items()}[names[j]]
    if isinstance(error, iv.IntervalArray):
        if error.ndim == 0 or error.size == 1:
            return error.reshape(-1)
        if error.ndim == 1 and error.size == m:
            return error[j:j + 1]
        if error.ndim == 2 and error.shape[1] in (1, m):
            return error[:, j if error.shape[1] == m else 0]
        raise ValueError(f"the error bounds have shape {error.shape}; for {m} outputs give "
                         f"a scalar, ({m},), (N, {m}) or (N, 1)")
    arr = np.asarray(error, dtype=object)
    if arr.ndim == 0:
        return error
    if arr.ndim == 1 and arr.size == m:
        return arr[j]
    if arr.ndim == 2 and arr.shape[1] in (1, m):
        col = arr[:, j if arr.shape[1] == m else 0]
        return col.astype(float) if np.asarray(error).dtype.kind == "f" else list(col)
    raise ValueError(f"the error bounds have shape {arr.shape}; for {m} outputs give a "
                     f"scalar, one per output ({m},), (N, {m}) or (N, 1)")


def _output_order(data_names, model_names: tuple[str, ...], m: int) -> list[int]:
    """The data's column of each model output."""
    if len(model_names) != m:
        raise ValueError(f"the model has {len(model_names)} output(s) "
                         f"({', '.join(model_names)}) but the data have {m} value(s) per "
                         f"measurement")
    if data_names is None:
        return list(range(m))
    if set(data_names) != set(model_names):
        raise ValueError(f"the data's outputs {list(data_names)} differ from the model's "
                         f"{list(model_names)}")
    return [list(data_names).index(n) for n in model_names]
