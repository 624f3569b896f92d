"""Guaranteed predictions: what the model's outputs can be, given only what the data prove.

For new inputs t_1 .. t_M and a feasible set with outer boxes O and inner boxes I:

* the OUTER band of output j at t_k holds f_j(t_k, p) for every p in the outer
  approximation (so for every parameter consistent with the data): the hull over the boxes
  B of O of the enclosure of f_j(t_k, B) (natural form met with the mean value form);
* the INNER band holds only values that some feasible p reaches: on an inner box B (every
  point feasible, f defined and continuous there) f_j(t_k, B) is an interval holding the
  values at any two points a, b of B, so it holds [min(A_hi, B_hi), max(A_lo, B_lo)] for
  enclosures A of f_j(t_k, a) and B of f_j(t_k, b) (rounded inward by construction). a and
  b are the corners of B that the gradient at its centre points down and up (any points are
  rigorous; these make the interval wide). f is continuous on B at t_k only where it is
  proved defined on the whole of B there (``defined_on``: no pole, no gap of a domain): a
  box where it is not gives no interval.

  Inner boxes where f is continuous chain by ADJACENCY in parameter space: on a connected
  union C of such closed boxes (boxes that touch, sharing at least a boundary point:
  :func:`~boundfit.paving.result.touching_pairs`) f is continuous (it is on each of the
  finitely many closed pieces), so f_j(t_k, C) is an interval; it holds each box's
  interval, hence their hull [min lo_B, max hi_B]. Chaining the inward value intervals by
  their overlap instead would break where two boxes share a face: each is rounded inward,
  and they miss each other by an ulp. The hulls of the components then chain where they
  overlap (a union of overlapping intervals of reached values is reached); the widest
  chain is the band, NaN where there are no inner boxes (and where an input is an
  interval: the value reached then depends on the unknown input).

Tolerance analysis of a calibrated arm: the outer band is where the end effector may be, the
inner band where it provably can be.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import interval as iv
from ..expr import evaluate as ev
from ..expr.model import Model
from ..paving.result import component_labels, touching_pairs

CHUNK_ELEMENTS = 1 << 17        # boxes x rows evaluated at a time


@dataclass
class Prediction:
    """Bands per input row and output: ``lo``, ``hi`` (outer, (M, m)), ``inner_lo``,
    ``inner_hi`` (inner, (M, m), NaN where none), for the outputs ``outputs``."""

    outputs: tuple[str, ...]
    lo: np.ndarray
    hi: np.ndarray
    inner_lo: np.ndarray
    inner_hi: np.ndarray

    def __repr__(self) -> str:
        rows = self.lo.shape[0]
        lines = [f"Prediction({rows} rows, outputs {', '.join(self.outputs)}: outer band "
                 f"⊇ inner band, where there is one)"]
        for k in range(min(rows, 5)):
            cells = [f"{o} in [{self.lo[k, j]:.10g}, {self.hi[k, j]:.10g}]"
                     + ("" if np.isnan(self.inner_lo[k, j]) else
                        f" ⊇ [{self.inner_lo[k, j]:.10g}, {self.inner_hi[k, j]:.10g}]")
                     for j, o in enumerate(self.outputs)]
            lines.append(f"  row {k}: " + "; ".join(cells))
        if rows > 5:
            lines.append(f"  ... {rows - 5} more rows")
        return "\n".join(lines)


def predict(model: Model, inner: np.ndarray, boundary: np.ndarray,
            inputs: dict[str, Any]) -> Prediction:
    """The outer and inner bands of every output at each row of ``inputs`` (name -> (M,)
    values, as for :class:`~boundfit.Data`), over the boxes (inner, boundary: (B, n, 2))."""
    from .data import _input
    if not isinstance(inputs, dict) or set(inputs) != set(model.inputs):
        raise ValueError(f"predict needs a dict of the model's inputs {list(model.inputs)}, "
                         f"got {sorted(inputs) if isinstance(inputs, dict) else inputs!r}")
    rows = {name: _input(name, v) for name, v in inputs.items()}    # checked as Data's are
    sizes = {v.shape[0] for v in rows.values()}
    if len(sizes) > 1:
        raise ValueError(f"predict's inputs have different numbers of rows: {sorted(sizes)}")
    M = sizes.pop() if sizes else 1
    if M == 0:
        raise ValueError("predict needs at least one row of inputs")
    outer = np.concatenate([inner, boundary])
    if not outer.shape[0]:
        raise ValueError("the feasible set is empty: there is nothing to predict")
    lo, hi = np.full((M, model.n_outputs), np.inf), np.full((M, model.n_outputs), -np.inf)
    in_lo, in_hi = np.full_like(lo, np.nan), np.full_like(hi, np.nan)
    components = _Components(inner)
    for sl in _row_chunks(M, outer.shape[0]):
        cols = {k: v[sl] for k, v in rows.items()}
        for b0 in range(0, outer.shape[0], CHUNK_ELEMENTS):
            part = outer[b0:b0 + CHUNK_ELEMENTS]
            values = _outputs(model.eval_boxes(iv.IntervalArray(part[..., 0], part[..., 1]),
                                               cols, form="combined"))
            for j, v in enumerate(values):
                lo[sl, j] = np.minimum(lo[sl, j], v.lo.min(axis=0))
                hi[sl, j] = np.maximum(hi[sl, j], v.hi.max(axis=0))
        if inner.shape[0] and not any(isinstance(v, iv.IntervalArray) for v in cols.values()):
            in_lo[sl], in_hi[sl] = components.widest_chain(
                *_inner_of_boxes(model, inner, cols, sl.stop - sl.start))
    return Prediction(model.outputs, lo, hi, in_lo, in_hi)


def _row_chunks(M: int, B: int):
    """Slices of rows such that B boxes x rows stay near CHUNK_ELEMENTS."""
    step = max(1, CHUNK_ELEMENTS // max(B, 1))
    return [slice(r, min(M, r + step)) for r in range(0, M, step)]


def _outputs(result) -> list:
    return list(result) if isinstance(result, tuple) else [result]


def _inner_of_boxes(model: Model, boxes: np.ndarray, inputs: dict, M: int):
    """(lo, hi, continuous): (m, B, M) inner intervals of f_j(t_k, B) for each box B and
    row k of the M rows of ``inputs`` (NaN where the two ends give none, or where f is not
    proved defined, hence continuous, on the whole box at t_k: a pole or a gap of the
    domain between the two ends would make the values between them unreached), and the
    (B, M) mask of where it is."""
    leaves = {k: v.reshape(1, -1) if isinstance(v, iv.IntervalArray) else np.asarray(v)[None, :]
              for k, v in inputs.items()}
    B = boxes.shape[0]
    box_leaves = dict(leaves, **{p: iv.IntervalArray(boxes[:, j:j + 1, 0], boxes[:, j:j + 1, 1])
                                 for j, p in enumerate(model.params)})
    centre = 0.5 * (boxes[..., 0] + boxes[..., 1])                     # (B, n)
    with np.errstate(all="ignore"):
        values = ev.evaluate(model.graph, box_leaves, interval=True)
        continuous = np.broadcast_to(ev.defined_on(model.graph, values), (B, M))
        _, jac = model.gradient(**leaves, **{p: centre[:, j:j + 1]
                                             for j, p in enumerate(model.params)})
    lo, hi = [], []
    for j, g in enumerate(_outputs(jac) if model.is_vector else [jac]):
        g = np.broadcast_to(np.nan_to_num(np.asarray(g, dtype=float)), (B, M, len(model.params)))
        up = np.where(g >= 0, boxes[:, None, :, 1], boxes[:, None, :, 0])
        down = np.where(g >= 0, boxes[:, None, :, 0], boxes[:, None, :, 1])
        a, b = (_outputs(model(**leaves, **{p: iv.IntervalArray(c[..., i])
                                            for i, p in enumerate(model.params)}))[j]
                for c in (down, up))
        l = np.broadcast_to(np.minimum(a.hi, b.hi), (B, M))
        h = np.broadcast_to(np.maximum(a.lo, b.lo), (B, M))
        ok = continuous & (l <= h)
        lo.append(np.where(ok, l, np.nan))
        hi.append(np.where(ok, h, np.nan))
    return np.stack(lo), np.stack(hi), continuous


class _Components:
    """The inner boxes' adjacency (:func:`~boundfit.paving.result.touching_pairs`, found
    once, on first use: not for interval inputs), and its connected components restricted
    to the boxes where f is continuous at a row (one labelling per distinct mask, kept:
    most rows share one)."""

    def __init__(self, boxes: np.ndarray):
        self.boxes = boxes
        self._pairs: tuple[np.ndarray, np.ndarray] | None = None
        self._groups: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def widest_chain(self, lo: np.ndarray, hi: np.ndarray, continuous: np.ndarray):
        """Per (output, row), the widest chain of overlapping component hulls, from (m, B,
        M) box intervals lo, hi (NaN where none) and the (B, M) mask of where f is
        continuous on each box: (M, m) lo and hi, NaN where there is none at all."""
        m, _, M = lo.shape
        band_lo, band_hi = np.full((M, m), np.nan), np.full((M, m), np.nan)
        for mask, rows in _distinct_columns(continuous):
            order, starts = self._grouping(mask)
            with np.errstate(invalid="ignore"):         # fmin/fmax of NaN only: NaN, quietly
                hull_lo = np.fmin.reduceat(lo[:, order][:, :, rows], starts, axis=1)
                hull_hi = np.fmax.reduceat(hi[:, order][:, :, rows], starts, axis=1)
            band_lo[rows], band_hi[rows] = _widest_chain(hull_lo, hull_hi)
        return band_lo, band_hi

    def _grouping(self, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(order, starts): the boxes sorted by component (of the adjacency among the boxes
        in ``mask``; each box outside it alone) and where each component starts."""
        key = mask.tobytes()
        if key not in self._groups:
            if self._pairs is None:
                self._pairs = touching_pairs(self.boxes)
            i, j = self._pairs
            keep = mask[i] & mask[j]
            labels = component_labels(self.boxes.shape[0], i[keep], j[keep])
            order = np.argsort(labels, kind="stable")
            starts = np.flatnonzero(np.r_[True, np.diff(labels[order]) != 0])
            self._groups[key] = order, starts
        return self._groups[key]


def _distinct_columns(mask: np.ndarray):
    """(column, the indices of the columns equal to it) for each distinct column of a
    (B, M) bool array (hashed as bytes: np.unique's axis= is 100x slower)."""
    packed = np.ascontiguousarray(np.packbits(mask, axis=0).T)          # (M, ceil(B / 8))
    keys = packed.view(np.dtype((np.void, packed.shape[1]))).ravel()
    _, first, which, counts = np.unique(keys, return_index=True, return_inverse=True,
                                        return_counts=True)
    groups = np.split(np.argsort(which.reshape(-1), kind="stable"), np.cumsum(counts)[:-1])
    return [(mask[:, k], rows) for k, rows in zip(first, groups)]


def _widest_chain(lo: np.ndarray, hi: np.ndarray):
    """Per (output, row), the widest union of overlapping intervals ((m, B, M) lo and hi,
    NaN where none): (M, m) lo and hi, NaN where there is none at all."""
    m, B, M = lo.shape
    lo_k = np.where(np.isnan(lo), np.inf, lo)
    order = np.argsort(lo_k, axis=1, kind="stable")
    lo_s = np.take_along_axis(lo_k, order, axis=1)
    hi_s = np.take_along_axis(np.where(np.isnan(hi), -np.inf, hi), order, axis=1)
    reach = np.maximum.accumulate(hi_s, axis=1)
    starts = np.ones(lo_s.shape, dtype=bool)
    starts[:, 1:] = lo_s[:, 1:] > reach[:, :-1]
    first = np.maximum.accumulate(np.where(starts, np.arange(B)[None, :, None], 0), axis=1)
    chain_lo = np.take_along_axis(lo_s, first, axis=1)
    with np.errstate(invalid="ignore"):
        width = np.where(np.isfinite(lo_s), reach - chain_lo, -np.inf)
    best = np.argmax(width, axis=1)[:, None, :]
    some = np.isfinite(np.take_along_axis(width, best, axis=1))[:, 0]
    b_lo = np.where(some, np.take_along_axis(chain_lo, best, axis=1)[:, 0], np.nan)
    b_hi = np.where(some, np.take_along_axis(reach, best, axis=1)[:, 0], np.nan)
    return b_lo.T, b_hi.T
