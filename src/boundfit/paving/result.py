"""FeasibleSet: the result of a paving, with its summaries, persistence and plot."""

from __future__ import annotations

import numbers
import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..checks import Invalid, real_number
from ..interval import convert
from ..interval.printing import format_bound
from .archive import finite_real, read_npz, write_npz
from .resolution import describe
from .result_repr import attribute_repr, in_boxes, meets_boxes, point_in_params

FORMAT_VERSION = 1
STATUSES = ("complete", "budget_exhausted", "eps_below_resolution")   # as sivia sets them
META_KEYS = ("params", "status", "eps", "time", "format_version")
MEMBERS = ("inner", "boundary", "box", "meta")
INNER_COLOR, BOUNDARY_COLOR = "#2ca02c", "#f2c200"
PLOT_MAX_RECTANGLES = 100_000        # more boxes than this are partly drawn as a raster
_PLOT_CHUNK = 1 << 16                # boxes rasterized at a time
_RASTER_MAX = 2048                   # raster cells per side, at most
_LEGEND_BEST_MAX = 2000              # legend loc="best" costs time per rectangle drawn
_PAIR_BLOCK = 1 << 20                # candidate pairs of boxes tested at a time
_MAX_SLABS = 1024                    # slabs the boxes are cut into to find those that touch


class FeasibleSet:
    """Guaranteed inner and outer approximations of a feasible parameter set.

    What :func:`~boundfit.feasible_set` returns (and :meth:`load` reads back). ``inner``
    (proved inside), ``boundary`` (undecided, no wider than eps) and ``outer`` (their
    union, which contains every feasible point) are (M, n, 2) float arrays of boxes
    [lo, hi] per parameter, in the order of ``params``.

    Parameters
    ----------
    params : sequence of str
        The parameters' names, in the order of the boxes' second axis.
    inner : array_like
        The inner boxes, (M, n, 2) numbers (an empty list for none): [lo, hi] of each
        parameter, every point proved feasible. Exact bounds that a double cannot hold
        (Fractions, Decimals, big ints) are rounded inward.
    boundary : array_like
        The boundary boxes, (M', n, 2) numbers: undecided, no wider than eps. Exact
        bounds are rounded outward.
    status : str
        How the paving ended: "complete", "budget_exhausted" or "eps_below_resolution"
        (see :attr:`message`).
    box : array_like
        The search box, (n, 2) numbers (rounded outward); it holds every box.
    eps : float or dict of str to float
        The width per parameter it was paved to: a dict, parameter -> finite width >= 0,
        one per parameter, or one number > 0 for every parameter.
    seconds : float, optional
        The paving's duration in seconds (the ``time`` attribute). Default 0.0.
    meta : dict, optional
        The run's settings and counters (:func:`~boundfit.feasible_set` lists them),
        written by :meth:`save`. Default None: empty.

    Attributes
    ----------
    params : tuple of str
        The parameters' names.
    inner, boundary, outer : numpy.ndarray
        The boxes, (M, n, 2) float arrays; ``outer`` is inner and boundary together.
    status : str
        "complete", "budget_exhausted" or "eps_below_resolution".
    success : bool
        True for status "complete" (eps reached everywhere; an empty set proved so too).
    message : str
        What the status means for this result, in words.
    is_empty : bool
        True when no box remains: the data contradict the model on the whole box (proved).
    n_boxes : int
        Inner plus boundary boxes.
    box : numpy.ndarray
        The search box, (n, 2).
    eps : dict of str to float
        The width per parameter (a number given becomes every parameter's).
    time : float
        The paving's duration in seconds.
    meta : dict
        The run's settings and counters.
    model : Model or None
        The model paved, set by :func:`~boundfit.feasible_set` (not saved: None after
        :meth:`load`).

    Raises
    ------
    ValueError
        Naming the argument: params that are not distinct non-empty names; boxes that are
        not (M, n, 2) (the search box (n, 2)) finite bounds with lo <= hi, or an inner or
        boundary box outside the search box; a status not one of the three; an eps that is
        not one finite width per parameter (>= 0) or one finite number > 0; seconds that
        are not a finite number >= 0.
    TypeError
        Bounds that are not numbers (text, booleans), a meta that is not a dict.

    Examples
    --------
    >>> from boundfit import FeasibleSet
    >>> res = FeasibleSet(["a", "b"], inner=[[[0, 1], [0, 1]]],
    ...                   boundary=[[[1, 1.5], [0, 1]], [[3, 4], [3, 4]]],
    ...                   status="complete", box=[[0, 4], [0, 4]], eps=0.5)
    >>> res
    FeasibleSet
      message: every box is proved inside (inner) or no wider than eps (boundary)
      success: True
       status: 'complete'
         hull: a in [0, 4]
               b in [0, 4]
       volume: inner 1, outer 2.5
        boxes: 1 inner + 2 boundary
          eps: 0.5
         time: 0 s
    >>> res.eps, res.n_boxes, res.outer.shape
    ({'a': 0.5, 'b': 0.5}, 3, (3, 2, 2))

    As :func:`~boundfit.feasible_set` returns it. The set is here a pentagon of area 0.4375
    with hull a in [1.55, 2.55], b in [-0.95, 1.05] (for the decimal data; the doubles
    2.1, 3.9, 6.2 move it by ulps): the inner and outer volumes bracket its area, the hull
    holds its hull (the time varies):

    >>> from boundfit import Data, feasible_set, model
    >>> @model(inputs=["t"], params=["a", "b"])
    ... def affine(t, a, b):
    ...     return a * t + b
    >>> data = Data({"t": [1.0, 2.0, 3.0]}, y=[2.1, 3.9, 6.2], error=0.5)
    >>> fit = feasible_set(affine, data, {"a": (0, 5), "b": (-2, 2)}, eps=0.2)
    >>> fit                                             # doctest: +ELLIPSIS
    FeasibleSet
      message: every box is proved inside (inner) or no wider than eps (boundary)
      success: True
       status: 'complete'
         hull: a in [1.5499999999999998, 2.5500000000000007]
               b in [-0.9500000000000006, 1.0500000000000003]
       volume: inner 0.3541, outer 0.5058
        boxes: 46 inner + 83 boundary
          eps: 0.2
         time: ... s
    """

    def __init__(self, params: Sequence[str], inner: np.ndarray, boundary: np.ndarray,
                 status: str, box: np.ndarray, eps: float | dict[str, float],
                 seconds: float = 0.0, meta: dict | None = None):
        self.params = _checked_params(params)
        n = len(self.params)
        self.inner = _checked_boxes("inner", inner, n, inward=True)
        self.boundary = _checked_boxes("boundary", boundary, n)
        self.box = _checked_boxes("box", box, n)
        _check_boxes(n, {"inner": self.inner, "boundary": self.boundary, "box": self.box})
        if not isinstance(status, str) or status not in STATUSES:
            raise Invalid("status", "one of " + ", ".join(map(repr, STATUSES)), status)
        self.status = status
        self.eps = checked_eps(eps, self.params)
        self.time = real_number("seconds", seconds)
        if meta is not None and not isinstance(meta, dict):
            raise TypeError(f"meta must be a dict or None, got {type(meta).__name__}")
        self.meta = dict(meta or {})
        self.model: Any = None          # the Model paved (set by feasible_set; not saved)

    @property
    def outer(self) -> np.ndarray:
        """The outer approximation, inner and boundary boxes together ((M, n, 2)): it
        contains every feasible point."""
        return np.concatenate([self.inner, self.boundary])

    @property
    def is_empty(self) -> bool:
        """True when no box remains: the data contradict the model on the whole box (proved)."""
        return self.inner.shape[0] == 0 and self.boundary.shape[0] == 0

    @property
    def n_boxes(self) -> int:
        """The number of boxes, inner plus boundary."""
        return self.inner.shape[0] + self.boundary.shape[0]

    @property
    def success(self) -> bool:
        """True when the paving reached eps everywhere (status "complete"); an empty set
        proved so is a success too."""
        return self.status == "complete"

    @property
    def message(self) -> str:
        """What the status means for this result, in words."""
        if self.status == "complete":
            return ("the data contradict the model on the whole box (proved)" if self.is_empty
                    else "every box is proved inside (inner) or no wider than eps (boundary)")
        if self.status == "budget_exhausted":
            limit = self.meta.get("limit") or "the budget"
            return (f"{limit} was reached: the outer approximation still holds, but its "
                    f"boundary boxes are wider than eps")
        return ("some boxes wider than eps could not be halved (eps is below the spacing of "
                "the doubles there): they are boundary, and the outer approximation still "
                "holds")

    def contains(self, point: Any) -> bool:
        """Whether ``point`` lies in the outer approximation.

        Parameters
        ----------
        point : dict or sequence of float
            Parameter name -> value (every parameter), or the values in ``params`` order:
            finite real numbers; an exact number a double cannot hold (an int beyond
            2**53, a ``Fraction``, a ``Decimal``) counts as its enclosure.

        Returns
        -------
        bool
            False proves the point inconsistent with the data; True means it is not
            excluded (it is proved consistent where :meth:`inner_contains` is True).

        Raises
        ------
        ValueError
            A point that does not give one finite value per parameter.
        TypeError
            Values that are not numbers (text, booleans).

        Examples
        --------
        >>> from boundfit import FeasibleSet
        >>> res = FeasibleSet(["a", "b"], inner=[[[0, 1], [0, 1]]], boundary=[[[1, 2], [0, 1]]],
        ...                   status="complete", box=[[0, 2], [0, 2]], eps=1)
        >>> res.contains({"a": 1.5, "b": 0.5}), res.inner_contains([1.5, 0.5])
        (True, False)
        >>> res.contains([0.5, 1.5])
        False
        """
        return meets_boxes(point_in_params(point, self.params), self.outer)

    def inner_contains(self, point: Any) -> bool:
        """Whether ``point`` lies in an inner box: proved consistent with the data.

        Parameters
        ----------
        point : dict or sequence of float
            As for :meth:`contains` (an exact number counts as its enclosure, which must
            lie in an inner box).

        Returns
        -------
        bool
            True proves the point consistent with the exact data; False says nothing (it
            may lie in a boundary box, or outside).

        Raises
        ------
        ValueError, TypeError
            As :meth:`contains`.
        """
        return in_boxes(point_in_params(point, self.params), self.inner)

    def hull(self) -> dict[str, tuple[float, float] | None]:
        """Guaranteed interval of each parameter: the hull of the outer approximation.

        Returns
        -------
        dict of str to tuple of float or None
            Parameter -> (lo, hi), which holds that parameter's value at every feasible
            point; None for every parameter when the set is empty.

        Examples
        --------
        >>> from boundfit import FeasibleSet
        >>> res = FeasibleSet(["a", "b"], inner=[[[0, 1], [0, 1]]], boundary=[[[1, 2], [0, 1]]],
        ...                   status="complete", box=[[0, 2], [0, 2]], eps=1)
        >>> res.hull()
        {'a': (0.0, 2.0), 'b': (0.0, 1.0)}
        >>> FeasibleSet(["a"], [], [], "complete", [[0, 1]], 0.1).hull()
        {'a': None}
        """
        if self.is_empty:
            return {p: None for p in self.params}
        parts = [b for b in (self.inner, self.boundary) if b.shape[0]]   # no concatenation
        lo = np.min([b[:, :, 0].min(axis=0) for b in parts], axis=0)
        hi = np.max([b[:, :, 1].max(axis=0) for b in parts], axis=0)
        return {p: (float(a), float(b)) for p, a, b in zip(self.params, lo, hi)}

    def volume(self) -> dict[str, float]:
        """Volumes (sums of the boxes' products of widths) of the approximations.

        Returns
        -------
        dict of str to float
            "inner", "boundary" and "outer" (their sum); inf where a volume exceeds the
            largest double (as for a range as wide as the doubles). Rounded to nearest:
            a measure of the paving, not a guaranteed bound.

        Examples
        --------
        >>> from boundfit import FeasibleSet
        >>> res = FeasibleSet(["a", "b"], inner=[[[0, 1], [0, 1]]], boundary=[[[1, 2], [0, 0.5]]],
        ...                   status="complete", box=[[0, 2], [0, 2]], eps=1)
        >>> res.volume()
        {'inner': 1.0, 'boundary': 0.5, 'outer': 1.5}
        """
        inner, boundary = box_volume(self.inner), box_volume(self.boundary)
        return {"inner": inner, "boundary": boundary, "outer": inner + boundary}

    def components(self) -> list[np.ndarray]:
        """Connected components of the outer approximation.

        Boxes are closed: two that touch (share a face, an edge or a corner) or overlap are
        in the same component.

        Returns
        -------
        list of numpy.ndarray
            One (M, n, 2) array of boxes per component, the one with most boxes first;
            empty for an empty set.

        Examples
        --------
        >>> from boundfit import FeasibleSet
        >>> res = FeasibleSet(["a"], inner=[[[0, 1]]], boundary=[[[1, 1.5]], [[3, 4]]],
        ...                   status="complete", box=[[0, 4]], eps=0.5)
        >>> [part.tolist() for part in res.components()]
        [[[[0.0, 1.0]], [[1.0, 1.5]]], [[[3.0, 4.0]]]]
        """
        outer = self.outer
        if outer.shape[0] == 0:
            return []
        boxes = outer[np.argsort(outer[:, 0, 0], kind="stable")]
        labels = component_labels(boxes.shape[0], *touching_pairs(boxes))
        groups = [boxes[labels == k] for k in np.unique(labels)]
        return sorted(groups, key=lambda g: -g.shape[0])

    # --- predictions -------------------------------------------------------------------
    def predict(self, inputs: dict[str, Any], model: Any = None):
        """Guaranteed bands of the model's outputs at new inputs.

        Parameters
        ----------
        inputs : dict of str to array_like
            Input name -> (M,) values (every input of the model), taken as exact as for
            :class:`~boundfit.Data`; an IntervalArray is an interval input.
        model : Model, optional
            The Model paved. Default None: the one :func:`~boundfit.feasible_set` set,
            which :meth:`load` does not restore (pass it after loading).

        Returns
        -------
        Prediction
            Per input row and output, the outer band ``lo``, ``hi``, which holds
            f(t_k, p) for every p of the outer approximation, and the inner band
            ``inner_lo``, ``inner_hi``, which holds only values that some inner point
            reaches (NaN where none); see :mod:`boundfit.estimate.predict`.

        Raises
        ------
        ValueError
            Without a model (a loaded set), a model with other parameters, inputs that
            are not the model's or not one value per row, an empty set.

        Examples
        --------
        >>> from boundfit import Data, feasible_set, model
        >>> @model(inputs=["t"], params=["p"])
        ... def line(t, p):
        ...     return p * t
        >>> data = Data({"t": [1.0, 2.0, 3.0]}, y=[2.1, 3.9, 6.2], error=0.5)
        >>> res = feasible_set(line, data, {"p": (0, 10)}, eps=1e-3)   # p in [1.9, 2.2]
        >>> band = res.predict({"t": [4.0]})
        >>> band.lo.tolist(), band.hi.tolist()
        ([[7.6]], [[8.8]])
        >>> band.inner_lo.tolist(), band.inner_hi.tolist()
        ([[7.6000000000000005]], [[8.799999999999999]])
        """
        from ..estimate.predict import predict
        model = model if model is not None else self.model
        if model is None:
            raise ValueError("this feasible set does not know its model (it was loaded from "
                             "a file): pass model=")
        if tuple(model.params) != self.params:
            raise ValueError(f"the model's parameters {list(model.params)} are not the "
                             f"feasible set's {list(self.params)}")
        return predict(model, self.inner, self.boundary, inputs)

    # --- persistence -------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Write the set to an .npz file (the boxes, with JSON metadata), atomically.

        The file is written beside ``path`` under a temporary name, then renamed: ``path``
        holds either its old content or the whole new file, never a part. The model is
        not saved.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write (replaced if it exists).

        Raises
        ------
        OSError
            When the file cannot be written (a missing folder, no permission, a full disk).

        Examples
        --------
        >>> import pathlib, tempfile
        >>> from boundfit import FeasibleSet
        >>> res = FeasibleSet(["a"], inner=[[[0, 1]]], boundary=[[[1, 1.5]]],
        ...                   status="complete", box=[[0, 2]], eps=0.5)
        >>> with tempfile.TemporaryDirectory() as folder:
        ...     path = pathlib.Path(folder) / "paving.npz"
        ...     res.save(path)
        ...     back = FeasibleSet.load(path)
        >>> back.hull() == res.hull(), back.status, back.eps
        (True, 'complete', {'a': 0.5})
        """
        path = Path(path)
        meta = dict(self.meta, params=list(self.params), status=self.status, eps=self.eps,
                    time=self.time, format_version=FORMAT_VERSION)
        write_npz(path, meta, inner=self.inner, boundary=self.boundary, box=self.box)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "FeasibleSet":
        """Read a file written by :meth:`save`, checking all of it.

        Parameters
        ----------
        path : str or os.PathLike
            The .npz file.

        Returns
        -------
        FeasibleSet
            The saved boxes, status, eps, time and metadata; ``model`` is None (pass the
            model to :meth:`predict`).

        Raises
        ------
        OSError
            ``FileNotFoundError``, ``PermissionError``, ...: the file cannot be opened.
        ValueError
            Naming the file and the problem, for any content that :meth:`save` would not
            write: not an .npz archive, truncated or corrupt compressed data, a missing or
            unexpected array, another format version, params that are not unique names
            matching the arrays, an unknown status, boxes that are not (M, n, 2) finite
            float64 with lo <= hi inside the saved search box.
        """
        with open(path, "rb") as f:                  # OSError: the file cannot be opened
            try:
                meta, arrays = read_npz(f, MEMBERS)
                params, status, seconds = _check_meta(meta)
                _check_boxes(len(params), arrays)
                eps = _eps(meta, params)
            except ValueError as exc:
                raise ValueError(f"{os.fspath(path)}: not a boundfit feasible-set file: "
                                 f"{exc}") from None
        keep = {k: v for k, v in meta.items() if k not in META_KEYS}
        return cls(params, arrays["inner"], arrays["boundary"], status, arrays["box"], eps,
                   seconds, keep)

    # --- display -----------------------------------------------------------------------
    def plot(self, ax: Any = None, dims: Sequence[str] | None = None,
             max_rectangles: int = PLOT_MAX_RECTANGLES):
        """Draw the paving projected on two parameters (a set of one parameter: its
        intervals on a line): inner green, boundary yellow.

        Up to ``max_rectangles`` boxes are drawn as rectangles (on a line: bars of height
        1, the y axis without ticks). Beyond that, the largest ``max_rectangles`` inner
        boxes stay rectangles and every other box is drawn as the cells it touches of a
        raster at the axes' pixel size, in the boundary colour: a covering, so what is drawn
        yellow or green covers the outer approximation and what is drawn green is inner.
        Memory stays bounded whatever the number of boxes. Needs matplotlib
        (``pip install 'boundfit[plot]'``).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            The axes to draw on. Default None: new axes of a new pyplot figure.
        dims : sequence of str, optional
            The two parameters on the x and y axes (a set of one parameter: that one, on
            the x axis). Default None: the first two.
        max_rectangles : int, optional
            The most boxes drawn as rectangles, an integer >= 0. Default 100 000.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.

        Raises
        ------
        ValueError
            ``dims`` that do not name two of the parameters (the one of a set of one
            parameter), a ``max_rectangles`` that is not an integer >= 0.

        Examples
        --------
        >>> from matplotlib.figure import Figure
        >>> from boundfit import FeasibleSet
        >>> res = FeasibleSet(["a", "b"], inner=[[[0, 1], [0, 1]]], boundary=[[[1, 2], [0, 1]]],
        ...                   status="complete", box=[[0, 2], [0, 2]], eps=1)
        >>> ax = res.plot(ax=Figure().subplots(), dims=["b", "a"])
        >>> ax.get_xlabel(), ax.get_ylabel()
        ('b', 'a')

        A set of one parameter is drawn on a line:

        >>> line = FeasibleSet(["p"], inner=[[[1.0, 1.5]]], boundary=[[[0.9, 1.0]], [[1.5, 1.6]]],
        ...                    status="complete", box=[[0, 2]], eps=0.1)
        >>> ax = line.plot(ax=Figure().subplots())
        >>> ax.get_xlabel(), len(ax.get_yticks())
        ('p', 0)
        """
        import matplotlib.pyplot as plt
        from matplotlib.patches import Rectangle

        dims = tuple(dims or self.params[:2])
        if len(dims) != len(self.params[:2]) or any(d not in self.params for d in dims):
            raise ValueError(f"dims must name {('one', 'two')[len(self.params[:2]) - 1]} of "
                             f"{list(self.params)}, got {list(dims)}")
        if isinstance(max_rectangles, bool) or not isinstance(max_rectangles, numbers.Integral) \
                or max_rectangles < 0:
            raise ValueError(f"max_rectangles must be an integer >= 0, got {max_rectangles!r}")
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 5) if len(dims) == 2 else (6, 2))
        inner, boundary, (a, b), extent = self._plane(dims)
        kept = _largest(inner, a, b, max_rectangles)
        if self.n_boxes <= max_rectangles:
            _draw_rectangles(ax, boundary, a, b, BOUNDARY_COLOR, "boundary")
        else:
            dropped = np.ones(inner.shape[0], dtype=bool)
            dropped[kept] = False
            _draw_covering(ax, [(boundary, None), (inner, dropped)], a, b, extent,
                           BOUNDARY_COLOR)
        _draw_rectangles(ax, inner[kept], a, b, INNER_COLOR, "inner")
        _set_limits(ax, dims, extent)
        ax.legend(handles=[Rectangle((0, 0), 1, 1, color=INNER_COLOR, label="inner"),
                           Rectangle((0, 0), 1, 1, color=BOUNDARY_COLOR, label="boundary")],
                  loc="best" if self.n_boxes <= _LEGEND_BEST_MAX else "upper right")
        return ax

    def _plane(self, dims: tuple[str, ...]):
        """(inner, boundary, (a, b), extent) to draw: the boxes, the indices of the plane's
        x and y parameters in them and the hull over x and y (None where empty). Two
        parameters: the boxes themselves. One: (M, 2, 2) boxes [lo, hi] x [0, 1]."""
        hull = self.hull()
        if len(dims) == 2:
            a, b = (self.params.index(d) for d in dims)
            return self.inner, self.boundary, (a, b), (hull[dims[0]], hull[dims[1]])
        a = self.params.index(dims[0])
        inner, boundary = (np.stack([boxes[:, a], np.broadcast_to([0.0, 1.0], boxes[:, a].shape)],
                                    axis=1) for boxes in (self.inner, self.boundary))
        return inner, boundary, (0, 1), (hull[dims[0]], (0.0, 1.0))

    def __repr__(self) -> str:
        if self.is_empty:
            hull = "empty"
        else:
            hull = "\n".join(f"{p} in [{format_bound(b[0])}, {format_bound(b[1])}]"
                              for p, b in self.hull().items() if b is not None)
        v = self.volume()
        return attribute_repr("FeasibleSet", [
            ("message", self.message), ("success", repr(self.success)),
            ("status", repr(self.status)), ("hull", hull),
            ("volume", f"inner {v['inner']:.4g}, outer {v['outer']:.4g}"),
            ("boxes", f"{self.inner.shape[0]} inner + {self.boundary.shape[0]} boundary"),
            ("eps", describe(self.eps)), ("time", f"{self.time:.3g} s")])


def touching_pairs(boxes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (i, j), i < j, of the (M, n, 2) boxes (lo <= hi) that touch or overlap.

    Boxes are closed: B_i and B_j touch where lo_i <= hi_j and lo_j <= hi_i in every
    parameter (they share a face, an edge, a corner, or more), compared exactly. The boxes
    are cut into slabs across one parameter e (a box in every slab its interval meets:
    two boxes that touch share the slab of a common point), and in each slab a sweep over
    the lower bounds of another parameter d proposes the candidates (the boxes whose
    interval there meets B_i's), which the other parameters then filter, _PAIR_BLOCK at a
    time (memory stays bounded). The time grows with the candidates.
    """
    m = boxes.shape[0]
    lo, hi = boxes[:, :, 0].T.copy(), boxes[:, :, 1].T.copy()         # (n, M)
    d = _sweep_parameter(lo, hi)
    slabs = _slabs(lo, hi, d)
    found = [_pairs_in(members, lo, hi, d) for members in slabs]
    i = np.concatenate([f[0] for f in found] + [np.zeros(0, dtype=np.intp)])
    j = np.concatenate([f[1] for f in found] + [np.zeros(0, dtype=np.intp)])
    if len(slabs) > 1:                          # a pair may share several slabs
        key = np.unique(i * m + j)
        i, j = key // m, key % m
    return i, j


def _sweep_parameter(lo: np.ndarray, hi: np.ndarray) -> int:
    """The parameter whose sweep proposes the fewest candidates ((n, M) bounds)."""
    return int(np.argmin([_sweep_counts(lo[d], hi[d])[1].sum() for d in range(lo.shape[0])]))


def _sweep_counts(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(order, counts): the intervals sorted by lower bound, and for each (in that order)
    the number of later ones whose lower bound is at most its upper bound."""
    order = np.argsort(lo, kind="stable")
    ends = np.searchsorted(lo[order], hi[order], side="right")
    return order, np.maximum(ends - np.arange(lo.size) - 1, 0)


def _slabs(lo: np.ndarray, hi: np.ndarray, d: int) -> list[np.ndarray]:
    """The boxes (indices) of each slab across the parameter e != d with the most median
    box widths in its extent: slabs as wide as that median (at most _MAX_SLABS), each box
    in every slab its [lo, hi] meets. One slab of all where there is no such e."""
    n, m = lo.shape
    if n == 1 or m < 2:
        return [np.arange(m)]
    extent = hi.max(axis=1) - lo.min(axis=1)
    width = np.median(hi - lo, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        slabs = np.where((width > 0) & (extent > 0), extent / width, 1.0)
    slabs[d] = 0.0
    e = int(np.argmax(slabs))
    count = int(min(_MAX_SLABS, slabs[e]))
    if count <= 1:
        return [np.arange(m)]
    origin, step = lo[e].min(), extent[e] / count
    first, last = (np.clip(np.floor((v - origin) / step), 0, count - 1).astype(np.intp)
                   for v in (lo[e], hi[e]))
    spans = last - first + 1
    box = np.repeat(np.arange(m), spans)
    slab = (np.repeat(first, spans) + np.arange(box.size)
            - np.repeat(np.cumsum(spans) - spans, spans))
    order = np.argsort(slab, kind="stable")
    return np.split(box[order], np.cumsum(np.bincount(slab, minlength=count))[:-1])


def _pairs_in(members: np.ndarray, lo: np.ndarray, hi: np.ndarray,
              d: int) -> tuple[np.ndarray, np.ndarray]:
    """The touching pairs among the boxes ``members`` (indices into the (n, M) bounds):
    a sweep over parameter d, the other parameters filtering its candidates."""
    order, counts = _sweep_counts(lo[d, members], hi[d, members])
    order = members[order]
    total = np.cumsum(counts)
    found_i, found_j = [np.zeros(0, dtype=np.intp)], [np.zeros(0, dtype=np.intp)]
    start = 0
    while start < order.size:
        done = int(total[start - 1]) if start else 0
        stop = max(start + 1, int(np.searchsorted(total, done + _PAIR_BLOCK, side="right")))
        c = counts[start:stop]
        k = np.repeat(np.arange(start, stop), c)
        i, j = order[k], order[k + 1 + np.arange(k.size) - np.repeat(np.cumsum(c) - c, c)]
        for e in range(lo.shape[0]):            # in d they meet: lo_i <= lo_j <= hi_i
            if e != d:
                meet = (lo[e, i] <= hi[e, j]) & (lo[e, j] <= hi[e, i])
                i, j = i[meet], j[meet]
        found_i.append(np.minimum(i, j))
        found_j.append(np.maximum(i, j))
        start = stop
    return np.concatenate(found_i), np.concatenate(found_j)


def component_labels(m: int, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """The connected component (0, 1, ...) of each of m nodes, linked by the pairs (i, j)."""
    from scipy.sparse import coo_matrix     # on first use: scipy.sparse takes 0.2 s to load
    from scipy.sparse.csgraph import connected_components
    graph = coo_matrix((np.ones(i.size), (i, j)), shape=(m, m))
    return connected_components(graph, directed=False)[1]


def box_volume(boxes: np.ndarray) -> float:
    """The summed volume (product of widths) of (M, n, 2) boxes, inf where it exceeds the
    largest double (no overflow warning: inf is the answer)."""
    if not boxes.size:
        return 0.0
    with np.errstate(over="ignore"):
        return float(np.prod(boxes[:, :, 1] - boxes[:, :, 0], axis=1).sum())


# --- reading and checking a saved file ------------------------------------------------------
def _check_meta(meta: dict) -> tuple[list[str], str, float]:
    """(params, status, seconds) from checked metadata (eps: :func:`_eps`)."""
    missing = [k for k in META_KEYS if k not in meta]
    if missing:
        raise ValueError(f"meta has no {missing[0]!r}")
    version = meta["format_version"]
    if version != FORMAT_VERSION or not isinstance(version, int) or isinstance(version, bool):
        raise ValueError(f"format version {version!r} (this boundfit reads {FORMAT_VERSION})")
    params = meta["params"]
    if (not isinstance(params, list) or not params
            or not all(isinstance(p, str) and p for p in params)):
        raise ValueError(f"params must be a non-empty list of names, got {params!r}")
    if len(set(params)) != len(params):
        raise ValueError(f"params has a repeated name: {params!r}")
    if meta["status"] not in STATUSES:
        raise ValueError(f"status {meta['status']!r} is not one of {list(STATUSES)}")
    return params, meta["status"], finite_real(meta, "time", 0.0, True)


def _eps(meta: dict, params: list[str]) -> dict[str, float]:
    """eps from metadata (see :func:`checked_eps`)."""
    return checked_eps(meta["eps"], params)


def _checked_params(params: Any) -> tuple[str, ...]:
    """The parameters' names: a sequence (not one str) of distinct non-empty strings."""
    names = () if isinstance(params, (str, bytes)) else tuple(params)
    if (not names or not all(isinstance(p, str) and p for p in names)
            or len(set(names)) != len(names)):
        raise Invalid("params", "a sequence of distinct non-empty names", params)
    return names


def _checked_boxes(name: str, value: Any, n: int, inward: bool = False) -> np.ndarray:
    """Boxes (the last axis [lo, hi]) as float64: exact bounds (big ints, Fractions,
    Decimals) rounded outward, or with ``inward`` (inner boxes) inward, so that every point
    of the stored box lies in the exact one; doubles are kept as they are (no copy). No
    boxes (an empty list) is (0, n, 2); shapes and values: :func:`_check_boxes`."""
    try:
        down, up = convert.outward(value, name)
    except ValueError:                          # a ragged nesting of lists
        shape = f"({n}, 2)" if name == "box" else f"(M, {n}, 2)"
        raise ValueError(f"{name} must be an {shape} array of numbers") from None
    if down.size == 0 and name != "box":
        return down.reshape(0, n, 2)
    if np.array_equal(down, up, equal_nan=True) or down.ndim == 0 or down.shape[-1] != 2:
        return down                             # doubles, or a shape _check_boxes refuses
    lo, hi = (up, down) if inward else (down, up)
    return np.stack([lo[..., 0], hi[..., 1]], axis=-1)


def checked_eps(eps: Any, params: Sequence[str]) -> dict[str, float]:
    """eps as a FeasibleSet holds it, checked: a dict of one finite width >= 0 per
    parameter, or one finite number > 0 for all (as files written before eps per
    parameter hold it)."""
    if not isinstance(eps, dict):
        return dict.fromkeys(params, finite_real({"eps": eps}, "eps", 0.0, False))
    if set(eps) != set(params):
        raise ValueError(f"eps names {sorted(map(str, eps))}, not the params {list(params)}")
    return {p: finite_real(eps, p, 0.0, True) for p in params}


def _check_boxes(n: int, arrays: dict[str, np.ndarray]) -> None:
    """(M, n, 2) finite float64 boxes with lo <= hi, inside the (n, 2) search box."""
    box = arrays["box"]
    for name, arr in arrays.items():
        if arr.dtype != np.float64:
            raise ValueError(f"{name} has dtype {arr.dtype}, not float64")
        shape_ok = arr.shape == (n, 2) if name == "box" else (arr.ndim == 3
                                                              and arr.shape[1:] == (n, 2))
        if not shape_ok:
            want = f"({n}, 2)" if name == "box" else f"(M, {n}, 2)"
            raise ValueError(f"{name} has shape {arr.shape}, not {want} for {n} params")
        if not np.isfinite(arr).all():
            raise ValueError(f"{name} holds NaN or infinite bounds")
        if (arr[..., 0] > arr[..., 1]).any():
            raise ValueError(f"{name} holds an inverted interval (lo > hi)")
    for name in ("inner", "boundary"):
        arr = arrays[name]
        if ((arr[..., 0] < box[:, 0]) | (arr[..., 1] > box[:, 1])).any():
            raise ValueError(f"{name} holds a box outside the search box")


# --- drawing ------------------------------------------------------------------------------
def _largest(boxes: np.ndarray, a: int, b: int, k: int) -> np.ndarray:
    """Indices of the (at most) k boxes with the largest projection on dims a, b."""
    m = boxes.shape[0]
    if k >= m:
        return np.arange(m)
    if k <= 0:
        return np.arange(0)
    area = (boxes[:, a, 1] - boxes[:, a, 0]) * (boxes[:, b, 1] - boxes[:, b, 0])
    return np.argpartition(area, m - k)[m - k:]


def box_collection(boxes: np.ndarray, a: int, b: int,
                   scale: tuple[float, float] = (1.0, 1.0), **kw: Any):
    """The (M, n, 2) boxes projected on dims a, b (times ``scale``) as one matplotlib
    PolyCollection of rectangles (``kw``: its properties), built with numpy: much faster
    to draw than one Rectangle per box. The one helper for drawing boxes (FeasibleSet.plot,
    the reproduction's figures)."""
    from matplotlib.collections import PolyCollection
    x, y = boxes[:, a] * scale[0], boxes[:, b] * scale[1]
    verts = np.empty((boxes.shape[0], 4, 2))
    verts[:, :, 0] = x[:, [0, 1, 1, 0]]
    verts[:, :, 1] = y[:, [0, 0, 1, 1]]
    # The stubs ask for a Sequence; an (M, 4, 2) array is matplotlib's fast path
    # (PolyCollection.set_verts: no per-polygon conversion), hence the ignore.
    return PolyCollection(verts, **kw)  # type: ignore[arg-type]


def _draw_rectangles(ax: Any, boxes: np.ndarray, a: int, b: int, color: str,
                     label: str) -> None:
    """The boxes' projections as one PolyCollection (one rectangle each)."""
    ax.add_collection(box_collection(boxes, a, b, facecolor=color, edgecolor="none",
                                     label=label, zorder=2))


def _draw_covering(ax: Any, sources: list[tuple[np.ndarray, np.ndarray | None]], a: int,
                   b: int, extent: tuple[tuple[float, float], tuple[float, float]],
                   color: str) -> None:
    """Every raster cell that a box touches, in one image (sources: boxes and a mask)."""
    from matplotlib.colors import to_rgba
    width, height = _raster_shape(ax)
    (x0, x1), (y0, y1) = extent
    dx, dy = (x1 - x0) / width or 1e-9, (y1 - y0) / height or 1e-9
    marks = np.zeros((height + 1, width + 1), dtype=np.int64)     # 2-D difference array
    for boxes, mask in sources:
        for start in range(0, boxes.shape[0], _PLOT_CHUNK):
            chunk = boxes[start:start + _PLOT_CHUNK]
            if mask is not None:
                chunk = chunk[mask[start:start + _PLOT_CHUNK]]
            i0, i1 = _cells(chunk[:, a], x0, dx, width)
            j0, j1 = _cells(chunk[:, b], y0, dy, height)
            stride = width + 1                  # the corners' flat indices: +1 up, -1 down
            up = np.concatenate([j0 * stride + i0, (j1 + 1) * stride + i1 + 1])
            down = np.concatenate([j0 * stride + i1 + 1, (j1 + 1) * stride + i0])
            marks += (np.bincount(up, minlength=marks.size)           # np.add.at: 4x slower
                      - np.bincount(down, minlength=marks.size)).reshape(marks.shape)
    np.cumsum(marks, axis=0, out=marks)
    np.cumsum(marks, axis=1, out=marks)
    image = np.zeros((height, width, 4), dtype=np.uint8)
    image[marks[:height, :width] > 0] = np.round(np.array(to_rgba(color)) * 255)
    ax.imshow(image, extent=(x0, x0 + width * dx, y0, y0 + height * dy), origin="lower",
              interpolation="nearest", aspect="auto", zorder=1)


def _set_limits(ax: Any, dims: tuple[str, ...], extent: tuple) -> None:
    """Limits 10 % beyond the hull ``extent`` (None: an empty set, left as they are) and
    the labels; on a line (one of ``dims``), y in [0, 1] without ticks."""
    if extent[0] is not None:
        for (lo, hi), set_lim in zip(extent[:len(dims)], (ax.set_xlim, ax.set_ylim)):
            pad = 0.1 * (hi - lo) or 1e-9
            set_lim(lo - pad, hi + pad)
    ax.set_xlabel(dims[0])
    if len(dims) == 2:
        ax.set_ylabel(dims[1])
    else:
        ax.set_ylim(0.0, 1.0)
        ax.set_yticks([])


def _cells(bounds: np.ndarray, origin: float, step: float, count: int):
    """First and last raster cell each [lo, hi] touches (clipped to the raster)."""
    lo = np.clip(np.floor((bounds[:, 0] - origin) / step), 0, count - 1).astype(np.intp)
    hi = np.clip(np.floor((bounds[:, 1] - origin) / step), 0, count - 1).astype(np.intp)
    return lo, hi


def _raster_shape(ax: Any) -> tuple[int, int]:
    """Raster cells: twice the axes' size in pixels, within [64, _RASTER_MAX]."""
    bbox = ax.get_window_extent()
    width, height = (int(min(_RASTER_MAX, max(64, 2 * round(v))))
                     for v in (bbox.width, bbox.height))
    return width, height
