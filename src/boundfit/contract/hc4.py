"""Forward-backward contraction (HC4-revise) of boxes against f(t_k, p) in [y_k].

For every box and every measurement at once (arrays of shape (B, N)):

1. forward: evaluate every node of the model's graph in interval arithmetic;
2. intersect each output node with its target interval [y_k];
3. backward: from the outputs to the leaves, narrow each node's arguments with the reverse
   rule of its operation (z = x + y gives x in z - y, z = x * y gives x in mul_rev(y, z, x),
   z = sqrt(x) gives x in sqrt_rev(z, x), ...), intersecting with what they were.

Every rule keeps every point of the constraint's solution set (the reverse operations are
rigorous), so a contraction never removes a feasible point. The N per-measurement results
for a parameter are then intersected (or q-relaxed intersected, to tolerate outliers) into
the box's new bounds; iterating to a fixpoint narrows further.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from .. import interval as iv
from ..expr.evaluate import evaluate, mean_value, varying
from ..expr.graph import Graph
from ..expr.operations import OPERATIONS
from ..expr.model import Model, as_boxes


def hc4_revise(graph: Graph, leaves: dict[str, Any], targets: Sequence[Any],
               known: dict[int, Any] | None = None,
               values: list | None = None) -> tuple[dict, np.ndarray]:
    """One forward-backward sweep.

    ``leaves``: name -> value (IntervalArray or floats), broadcasting together (e.g. params
    (B, 1), inputs (1, N)); ``targets``: one interval (array) per output; ``known``: the
    precomputed values of box-independent nodes (:func:`static_values`). Returns the
    narrowed interval leaves (broadcast to the full (B, N) shape) and the mask of
    (box, measurement) pairs proved infeasible. Nodes that depend on no interval leaf are
    not narrowed (nothing of theirs could be contracted). ``values``: the natural values
    of all nodes for these leaves, if already computed (the list is narrowed in place).
    """
    if values is None:
        values = evaluate(graph, leaves, interval=True, known=known)
    live = varying(graph, leaves)
    shape = np.broadcast_shapes(*(np.shape(v.lo) if isinstance(v, iv.IntervalArray) else np.shape(v)
                                  for v in values), *(iv.as_interval(t).shape for t in targets))
    infeasible = np.zeros(shape, dtype=bool)
    for out, target in zip(graph.outputs, targets):
        values[out] = iv.intersect(values[out], target)
        infeasible |= values[out].is_empty
    for i in range(len(graph.nodes) - 1, -1, -1):
        node = graph.nodes[i]
        if not node.args or not live[i]:
            continue
        # the operation's reverse rule (its record in boundfit.expr.operations)
        narrowed = OPERATIONS[node.op].reverse(values[i], tuple(values[a] for a in node.args),
                                               node.attr)
        for a, new in zip(node.args, narrowed):
            if live[a]:
                values[a] = new
                infeasible |= new.is_empty
    narrowed = {}
    for k, node in enumerate(graph.nodes):
        if node.op in ("input", "param") and isinstance(leaves[node.attr], iv.IntervalArray):
            v = iv.as_interval(values[k])
            lo = np.where(infeasible, np.inf, np.broadcast_to(v.lo, shape))
            hi = np.where(infeasible, -np.inf, np.broadcast_to(v.hi, shape))
            narrowed[node.attr] = iv.IntervalArray._make(lo, hi)
    return narrowed, infeasible


def mean_value_revise(graph: Graph, leaves: dict[str, Any], wrt: Sequence[str],
                      targets: Sequence[Any], known: dict[int, Any] | None = None) -> dict:
    """Contraction with the mean value form (a centred-form contractor).

    With f(p) in f(c) + sum_i J_i (p_i - c_i) and f(p) in [y]:
    J_j (p_j - c_j) in [y] - f(c) - sum_{i != j} J_i (p_i - c_i), so p_j - c_j lies in the
    reverse product (mul_rev) of that by J_j. Narrows where the mean value theorem applies
    (else leaves the box as it is); empty where the natural enclosure misses the target.
    Returns the narrowed ``wrt`` leaves, (B, N) each.

    Only the centre c is a float (a point of the box, exact as it is): f(c), the interval
    Jacobian J over the box and every step above are interval computations, with float
    inputs as point intervals (:func:`~boundfit.expr.evaluate.mean_value`). A float J would
    be fatal here: J = fl(1 - 2**-60) - 1 = 0 where the true slope is -2**-60 makes the
    step the empty set whenever [y] misses f(c), though the box holds feasible points.
    """
    boxes = {w: iv.as_interval(leaves[w]) for w in wrt}
    values = evaluate(graph, dict(leaves, **boxes), interval=True, known=known)
    mv = mean_value(graph, leaves, wrt, values)
    narrowed = dict(boxes)
    for value, partials, target in zip(mv.f_c, mv.jac, targets):
        offsets = {w: boxes[w] - mv.mids[w] for w in wrt}
        terms = {w: d * offsets[w] for w, d in zip(wrt, partials) if d is not None}
        for w, d in zip(wrt, partials):
            if d is None:
                continue
            rest = value
            for other, term in terms.items():
                if other != w:
                    rest = rest + term
            step = iv.mul_rev(d, iv.as_interval(target) - rest, offsets[w])
            new = iv.intersect(narrowed[w], step + mv.mids[w])
            shape = np.broadcast_shapes(new.shape, np.shape(mv.valid), narrowed[w].shape)
            keep = np.broadcast_to(mv.valid, shape)
            old = narrowed[w]
            narrowed[w] = iv.IntervalArray._make(
                np.where(keep, np.broadcast_to(new.lo, shape), np.broadcast_to(old.lo, shape)),
                np.where(keep, np.broadcast_to(new.hi, shape), np.broadcast_to(old.hi, shape)))
    full = np.broadcast_shapes(*(iv.as_interval(v).shape for v in mv.f_c),
                               *(iv.as_interval(t).shape for t in targets),
                               *(n.shape for n in narrowed.values()))
    # where the natural enclosure already misses a target, no point of the box qualifies
    miss = np.zeros(full, dtype=bool)
    for out, target in zip(graph.outputs, targets):
        miss |= np.broadcast_to(iv.intersect(values[out], target).is_empty, full)
    return {w: iv.IntervalArray._make(np.where(miss, np.inf, np.broadcast_to(n.lo, full)),
                                      np.where(miss, -np.inf, np.broadcast_to(n.hi, full)))
            for w, n in narrowed.items()}


def intersect_over(x: iv.IntervalArray, axis: int = -1) -> iv.IntervalArray:
    """The intersection of the intervals along an axis (empty if any is empty; entire
    along an axis of length 0: no constraint)."""
    lo = x.lo.max(axis=axis, initial=-np.inf)
    hi = x.hi.min(axis=axis, initial=np.inf)
    empty = (lo > hi) | x.is_empty.any(axis=axis)
    return iv.IntervalArray._make(np.where(empty, np.inf, lo), np.where(empty, -np.inf, hi))


@dataclass
class Contraction:
    """Result of :func:`contract`: narrowed boxes, and narrowed interval inputs."""

    boxes: iv.IntervalArray          # (B, n); empty rows are proved infeasible
    inputs: dict                     # name -> (B, N) narrowed interval inputs
    iterations: int

    @property
    def infeasible(self) -> np.ndarray:
        return self.boxes.is_empty.any(axis=1)


def contract(model: Model, boxes: Any, inputs: dict[str, Any], y_lo: Any, y_hi: Any,
             max_iter: int = 10, ratio: float = 0.01) -> Contraction:
    """Contract B boxes against all N measurements y_k in [y_lo_k, y_hi_k] (one output).

    Repeats HC4 sweeps (each using the boxes of the previous one) until no parameter width
    shrinks by more than ``ratio`` (relative) or ``max_iter`` sweeps.
    For vector models pass y_lo/y_hi as sequences, one (N,) array per output.
    """
    box = as_boxes(boxes, len(model.params))
    targets = _targets(model, y_lo, y_hi)
    leaves = model.box_leaves(box, inputs)
    narrowed_inputs: dict = {}
    iterations = 0
    for _ in range(max_iter):
        iterations += 1
        narrowed, _ = hc4_revise(model.graph, leaves, targets)
        cols = [iv.intersect(box[:, j], intersect_over(narrowed[p], axis=1)) if p in narrowed
                else box[:, j]
                for j, p in enumerate(model.params)]
        new_box = iv.stack(cols, axis=1)
        dead = new_box.is_empty.any(axis=1)
        new_box = iv.IntervalArray._make(np.where(dead[:, None], np.inf, new_box.lo),
                                         np.where(dead[:, None], -np.inf, new_box.hi))
        narrowed_inputs = {n: narrowed[n] for n in model.inputs if n in narrowed}
        shrink = _relative_shrink(box, new_box)
        box = new_box
        leaves = dict(leaves, **narrowed_inputs,
                      **{p: box[:, j:j + 1] for j, p in enumerate(model.params)})
        if shrink < ratio:
            break
    return Contraction(box, narrowed_inputs, iterations)


def _targets(model: Model, y_lo, y_hi) -> list:
    if model.is_vector:
        return [iv.IntervalArray(np.asarray(lo, float).reshape(1, -1),
                                 np.asarray(hi, float).reshape(1, -1))
                for lo, hi in zip(y_lo, y_hi)]
    return [iv.IntervalArray(np.asarray(y_lo, float).reshape(1, -1),
                             np.asarray(y_hi, float).reshape(1, -1))]


def _relative_shrink(old: iv.IntervalArray, new: iv.IntervalArray) -> float:
    """The largest relative width reduction over all live boxes and parameters."""
    with np.errstate(all="ignore"):
        w_old, w_new = old.hi - old.lo, new.hi - new.lo
        live = ~new.is_empty & (w_old > 0) & np.isfinite(w_old)
        if not live.any():
            return 0.0
        return float(np.max(np.where(live, 1 - w_new / w_old, 0.0)))
