"""The result of :func:`~boundfit.estimate.global_lsq.global_lsq`: the enclosure of the global
least-squares minimum and the boxes holding every minimiser, with their file format."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import interval as iv
from ..paving.archive import finite_real, read_npz, write_npz
from ..paving.result_repr import attribute_repr, meets_boxes, point_in_params

RESULT_FORMAT = "boundfit.global_lsq/1"
MESSAGES = {"complete": "the global minimum and every minimiser are enclosed to the tolerance",
            "budget_exhausted": "max_boxes was reached: the enclosures hold, but are wider "
                                "than the tolerance",
            "stopped": "the callback stopped the search: the enclosures hold, but are wider "
                       "than the tolerance",
            "empty": "the model is defined nowhere in the box",
            "no_upper_bound": "S could not be bounded above at any point of the exact ranges "
                              "(a range holds no double, e.g. the single number 1/3): the "
                              "lower bound of the minimum holds, its upper bound is unknown"}


@dataclass
class GlobalLSQResult:
    """What :func:`~boundfit.global_lsq` proved, in the style of
    ``scipy.optimize.OptimizeResult``: ``fun`` (= ``fx``), ``nit`` (= ``n_iter``), ``nfev``
    (= ``n_boxes``), ``success`` (status "complete") and ``message`` (for a complete search
    whose boxes all reached ``xtol`` before the minimum's enclosure reached ``tol``/``rtol``,
    it says so: ``tol_reached``); :meth:`hull`, :meth:`contains`, :meth:`save`,
    :meth:`load`.

    Parameters
    ----------
    minimum : IntervalArray
        0-d, enclosing min S over the box (empty for status "empty").
    minimizers : ndarray
        (M, n, 2) boxes (rows: parameters in ``params`` order, columns lo, hi) whose union
        holds every global minimiser.
    x : ndarray or None
        The best point found (None where none was proved).
    fx : float
        An upper bound of S(x) computed in interval arithmetic (S(x) <= fx; x is where the
        best upper bound was proved, and need not lie in a minimiser box).
    status : str
        "complete" (tolerance reached), "budget_exhausted" (``max_boxes`` reached: the
        enclosures still hold, only looser), "stopped" (the callback asked to stop) or
        "empty" (the model is defined nowhere in the box).
    n_boxes : int
        Box evaluations.
    n_iter : int
        Iterations.
    n_local : int
        Local (LM) runs.
    time : float
        Seconds the search took.
    params : tuple of str, optional
        The parameter names, in the order of the boxes' rows. Default ().
    box : ndarray, optional
        The search box, (n, 2) (rounded outward). Default None.
    tol, rtol : float, optional
        The tolerances the search was given (for ``message``). Default 0.
    distributed : dict, optional
        How a run on a cluster went (distributed/lsq.py's Stats). Default None.
    """

    minimum: iv.IntervalArray
    minimizers: np.ndarray
    x: np.ndarray | None
    fx: float
    status: str
    n_boxes: int
    n_iter: int
    n_local: int
    time: float
    params: tuple = ()
    box: np.ndarray | None = field(default=None, repr=False)
    tol: float = 0.0
    rtol: float = 0.0
    distributed: dict | None = field(default=None, repr=False)   # a cluster run's Stats

    def __post_init__(self):
        n = len(self.params)
        self.minimizers = np.asarray(self.minimizers, dtype=float).reshape(-1, n, 2)

    fun = property(lambda self: self.fx, doc="An upper bound of S(x) (as fx).")
    nit = property(lambda self: self.n_iter, doc="Iterations (as n_iter).")
    nfev = property(lambda self: self.n_boxes, doc="Box evaluations (as n_boxes).")

    @property
    def success(self) -> bool:
        return self.status == "complete"

    @property
    def tol_reached(self) -> bool:
        """Whether the enclosure of the minimum is as narrow as tol and rtol asked (a
        complete search can also end with every box left narrower than xtol and a wider
        enclosure)."""
        lo, hi = float(self.minimum.lo), float(self.minimum.hi)
        return bool(math.isfinite(hi) and hi - lo <= max(self.tol, self.rtol * abs(hi)))

    @property
    def message(self) -> str:
        if self.status != "complete" or bool(self.minimum.is_empty) or self.tol_reached:
            return MESSAGES[self.status]
        lo, hi = float(self.minimum.lo), float(self.minimum.hi)
        return (f"every box left is narrower than xtol; the enclosure of the minimum, "
                f"[{lo:.17g}, {hi:.17g}] (relative width {(hi - lo) / abs(hi):.2g}), is "
                f"wider than tol/rtol asked: the lower bound is first order in the box "
                f"width")

    def hull(self) -> dict[str, tuple[float, float] | None]:
        """The hull of the minimiser boxes per parameter, as :meth:`FeasibleSet.hull
        <boundfit.paving.result.FeasibleSet.hull>` gives it (None for every parameter when
        there are none)."""
        if not len(self.minimizers):
            return {p: None for p in self.params}
        arr = self.minimizers
        return {p: (float(lo), float(hi)) for p, lo, hi in
                zip(self.params, arr[:, :, 0].min(axis=0), arr[:, :, 1].max(axis=0))}

    def contains(self, point: Any) -> bool:
        """Whether ``point`` (a dict parameter -> value, or a sequence in ``params`` order)
        lies in one of the minimiser boxes: False proves it is not a global minimiser."""
        return meets_boxes(point_in_params(point, self.params), self.minimizers)

    # --- persistence -------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Write an .npz (minimiser boxes, search box, best point) with JSON metadata;
        atomically (a temporary file, then a rename)."""
        hi = float(self.minimum.hi)
        meta = {"format": RESULT_FORMAT, "params": list(self.params), "status": self.status,
                "minimum": [float(self.minimum.lo), hi if math.isfinite(hi) else None]
                if not bool(self.minimum.is_empty) else None,
                "fx": self.fx if math.isfinite(self.fx) else None, "n_boxes": self.n_boxes,
                "n_iter": self.n_iter, "n_local": self.n_local, "time": self.time,
                "tol": self.tol, "rtol": self.rtol}
        n = len(self.params)
        write_npz(path, meta, minimizers=self.minimizers,
                  box=np.asarray(self.box, dtype=float).reshape(n, 2),
                  x=np.full(n, np.nan) if self.x is None else np.asarray(self.x, dtype=float))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "GlobalLSQResult":
        """Read a file written by :meth:`save`, checking all of it: ``OSError`` when it
        cannot be opened, ``ValueError`` naming the file and the problem for anything
        :meth:`save` would not write."""
        with open(path, "rb") as f:
            try:
                return cls._from(*read_npz(f, ("minimizers", "box", "x", "meta")))
            except KeyError as exc:
                raise ValueError(f"{os.fspath(path)}: not a boundfit global_lsq file: meta "
                                 f"has no {exc}") from None
            except (ValueError, TypeError) as exc:
                raise ValueError(f"{os.fspath(path)}: not a boundfit global_lsq file: "
                                 f"{exc}") from None

    @classmethod
    def _from(cls, meta: dict, arrays: dict) -> "GlobalLSQResult":
        if meta.get("format") != RESULT_FORMAT:
            raise ValueError(f"format {meta.get('format')!r}, not {RESULT_FORMAT!r}")
        params = meta["params"]
        if (not isinstance(params, list) or not params or len(set(params)) != len(params)
                or not all(isinstance(p, str) and p for p in params)):
            raise ValueError(f"params must be distinct names, got {params!r}")
        n = len(params)
        if meta["status"] not in MESSAGES:
            raise ValueError(f"status {meta['status']!r} is not one of {list(MESSAGES)}")
        box, mins, x = arrays["box"], arrays["minimizers"], arrays["x"]
        for name, arr, shape in (("box", box, (n, 2)), ("x", x, (n,))):
            if arr.dtype != np.float64 or arr.shape != shape:
                raise ValueError(f"{name} must be float64 of shape {shape}")
        if mins.dtype != np.float64 or mins.ndim != 3 or mins.shape[1:] != (n, 2):
            raise ValueError(f"minimizers must be float64 of shape (M, {n}, 2)")
        if not (np.isfinite(box).all() and np.isfinite(mins).all()):
            raise ValueError("the boxes hold NaN or infinite bounds")
        if (box[:, 0] > box[:, 1]).any() or (mins[..., 0] > mins[..., 1]).any():
            raise ValueError("a box holds an inverted interval (lo > hi)")
        if ((mins[..., 0] < box[:, 0]) | (mins[..., 1] > box[:, 1])).any():
            raise ValueError("a minimiser box lies outside the search box")
        empty = meta["status"] == "empty"
        if (meta["minimum"] is None) != empty or (empty and len(mins)):
            raise ValueError("an empty result has no minimum and no minimiser boxes, and only "
                             "an empty one")
        fx = math.inf if meta["fx"] is None else finite_real(meta, "fx", 0.0, True)
        if empty:
            minimum = iv.empty(())
        else:
            bounds = meta["minimum"]
            if not isinstance(bounds, list) or len(bounds) != 2:
                raise ValueError(f"minimum must be [lo, hi], got {bounds!r}")
            lo = finite_real({"minimum": bounds[0]}, "minimum", 0.0, True)
            hi = math.inf if bounds[1] is None else \
                finite_real({"minimum": bounds[1]}, "minimum", lo, True)
            if hi != fx:
                raise ValueError(f"fx {fx!r} is not the minimum's upper bound {hi!r}")
            minimum = iv.IntervalArray(np.float64(lo), np.float64(hi))
        nan = np.isnan(x)
        if nan.any() and not nan.all():
            raise ValueError("x is partly NaN")
        if not nan.any() and not (np.isfinite(x).all() and (box[:, 0] <= x).all()
                                  and (x <= box[:, 1]).all()):
            raise ValueError("x is not a point of the search box")
        n_boxes, n_iter, n_local = (_count(meta, k) for k in ("n_boxes", "n_iter", "n_local"))
        return cls(minimum, mins, None if nan.all() else x, fx, meta["status"],
                   n_boxes, n_iter, n_local, finite_real(meta, "time", 0.0, True),
                   tuple(params), box,
                   finite_real(meta, "tol", 0.0, True), finite_real(meta, "rtol", 0.0, True))

    def __repr__(self) -> str:
        m = self.minimum
        hull = "\n".join(f"{p} in [{b[0]:.12g}, {b[1]:.12g}]" for p, b in self.hull().items()
                         if b is not None) or "none"
        fields = [("message", self.message), ("success", repr(self.success)),
                  ("status", repr(self.status)),
                  ("minimum", "empty" if bool(m.is_empty) else
                   f"[{float(m.lo):.17g}, {float(m.hi):.17g}]"),
                  ("fun", f"{self.fun:.17g}"),
                  ("x", "none" if self.x is None else
                   ", ".join(f"{p}={v:.12g}" for p, v in zip(self.params, self.x))),
                  ("minimizers", f"{len(self.minimizers)} box(es)"),
                  ("hull", hull),
                  ("nit", str(self.nit)), ("nfev", str(self.nfev)),
                  ("n_local", str(self.n_local)), ("time", f"{self.time:.3f} s")]
        return attribute_repr("GlobalLSQResult", fields)


def _count(meta: dict, key: str) -> int:
    """meta[key], checked: a whole number of boxes or runs (0 to 2**63)."""
    v = meta[key]
    if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < 2**63:
        raise ValueError(f"{key} must be a whole number >= 0, got {v!r}")
    return v
