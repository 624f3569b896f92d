"""Guaranteed global least squares by batched interval branch and bound.

``global_lsq(model, data, box)`` encloses the global minimum of

    S(p) = sum_k (y_k - f(t_k, p))^2

over a parameter box, and every point where it is reached, with no initial guess. The method
(see docs/global_lsq.md):

* lower bounds: each residual r_k = y_k - f(t_k, [p]) is enclosed over a box by the combined
  (natural ∩ centred) form, squared with ``iv.sqr`` and the squares summed by a pairwise tree
  of rigorous interval additions, so S([p]) ⊇ {S(p) : p in [p]};
* upper bounds: S at the midpoint of every box whose enclosure is valid (the mean value
  form's f(c), already computed, rounded outward: the upper end bounds S(c)), and at the end
  points of ``scipy.optimize.least_squares`` (LM, exact Jacobian from ``model.gradient``)
  started from the midpoints of the most promising boxes;
* discarding: boxes whose lower bound exceeds the best upper bound, boxes where some f_k is
  defined nowhere, and boxes where a component of the interval gradient
  dS/dp_j = -2 sum_k r_k df_k/dp_j excludes 0 (monotonicity: no minimiser there except on
  the face of the initial box the gradient points away from, to which the box is reduced).
  The slope df_k/dp_j is the interval Jacobian of :func:`~boundfit.expr.evaluate.mean_value`,
  every factor of it an interval computation (the inputs t_k as point intervals): a float
  factor such as fl(t - s + u) can have the wrong sign, and the test then keeps the wrong
  face;
* contraction: with the best upper bound U, every minimiser has |y_k - f(t_k, p)| <= sqrt(U)
  for all k, a bounded-error constraint the forward-backward contractor narrows boxes with;
* bisection of the rest along the widest scaled dimension, many boxes at a time (the
  paving's rule, paving/bisection.py).

Every discarded box is proven free of global minimisers, so the boxes left when the search
stops (tolerance reached or budget exhausted) always enclose every global minimiser, and
``minimum`` = [smallest lower bound left, best upper bound] encloses the global minimum.

S is taken over the points of the box where the model is defined (the slider crank, for
instance, does not assemble everywhere); an upper bound is only taken at points where every
operation is proven to be inside its domain.
"""

from __future__ import annotations

import contextlib
import inspect
import math
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .. import checks
from .. import interval as iv
from ..contract.hc4 import contract
from ..contract.tape import compile_tape
from ..expr import evaluate as ev
from ..expr.evaluate import static_values, varying
from ..expr.hessian import hessian, supports, twice_differentiable
from ..paving.bisection import Boxes, bisect, split_axis, stack_bounds
from ..paving.sivia import default_threads
from .box import parameter_box
from .data import Data, _output_order
from .joint_bound import full_rows, joint_lower_bound
from .lsq_result import GlobalLSQResult

__all__ = ["global_lsq", "GlobalLSQResult"]

CONTRACT_SWEEPS, CONTRACT_RATIO = 3, 0.1   # the residual contraction's fixpoint
MV_FRACTION = 0.01          # boxes narrower than this (of the search box) get the mean value form
NEWTON_WIDTH = 0.05         # boxes no wider than this (scaled) get Krawczyk steps
NEWTON_STEPS = 4            # Krawczyk steps per box and iteration, at most


# --- rigorous pieces ----------------------------------------------------------------------
def stack_outputs(model, data: Data):
    """A vector model and its (N, m) data as one output per row: the model
    g(t, w, p) = sum_j w_j f_j(t, p) of the selector inputs w_0 .. w_{m-1}, and the data's
    N x m values as N m rows (row k, output j at k m + j, with w the j-th unit vector).
    g is f_j exactly in interval arithmetic too: 1 * F = F and 0 * F = [0, 0] for every
    nonempty F (IEEE 1788), in the natural and the centred forms and the derivatives; where
    some f_i is defined nowhere on a box, so is the residual of output i at that row, and g
    says so for every output of the row, which changes nothing: S is undefined there."""
    from ..expr.model import Model
    m = model.n_outputs
    order = _output_order(data.outputs, model.outputs, data.n_outputs)
    y = data.y_enclosure
    if y is None:
        raise ValueError("global_lsq needs point measurements: Data(inputs, y=...)")
    select = [f"_output_{j}" for j in range(m)]
    while set(select) & set(model.names):
        select = ["_" + s for s in select]

    def stacked(**v):
        outs = model.func(**{name: v[name] for name in model.names})
        outs = outs if isinstance(outs, (tuple, list)) else (outs,)
        total = v[select[0]] * outs[0]
        for w, out in zip(select[1:], outs[1:]):
            total = total + v[w] * out
        return total

    stacked.__name__ = f"{model.name}_stacked"
    stacked.__signature__ = inspect.Signature(    # type: ignore[attr-defined]  # PEP 362
        [inspect.Parameter(n, inspect.Parameter.KEYWORD_ONLY)
         for n in list(model.inputs) + select + list(model.params)])
    scalar = Model(stacked, list(model.inputs) + select, model.params)
    inputs = {name: _repeat_rows(v, m) for name, v in data.inputs.items()}
    unit = np.eye(m)
    inputs.update({w: np.tile(unit[j], data.n) for j, w in enumerate(select)})

    def flat(x: iv.IntervalArray) -> iv.IntervalArray:
        return iv.IntervalArray._make(x.lo[:, order].reshape(-1), x.hi[:, order].reshape(-1),
                                      False)
    error = None if data.error is None else (flat(data.error[0]), flat(data.error[1]))
    flat_data = Data(inputs, y=flat(y), error=error)
    return scalar, flat_data


def _repeat_rows(v, m: int):
    if isinstance(v, iv.IntervalArray):
        return iv.IntervalArray._make(np.repeat(v.lo, m), np.repeat(v.hi, m), False)
    return np.repeat(np.asarray(v), m)


class _Objective:
    """S over boxes, vectorized over boxes x measurements."""

    def __init__(self, model, data: Data, threads: int = 1):
        if model.n_outputs != 1:
            raise ValueError("global_lsq needs a scalar model (one output per measurement)")
        y_iv = data.y_enclosure
        if y_iv is None:
            raise ValueError("global_lsq needs point measurements: Data(inputs, y=...)")
        self.model = model
        self.graph = model.graph
        self.params = model.params
        self.inputs = data.inputs
        self.y = np.asarray(data.y, dtype=float)           # for the local solver only
        self.N = self.y.size
        self.y_iv = y_iv.reshape(1, -1)                    # holds the exact measurements
        self.point_inputs = {k: (v.mid if isinstance(v, iv.IntervalArray) else np.asarray(v))
                             for k, v in data.inputs.items()}
        self.data = data
        leaves = model.box_leaves(iv.IntervalArray(np.zeros((1, len(self.params)))), data.inputs)
        self.static = static_values(model.graph, leaves)   # the nodes no box changes
        self.tape = compile_tape(model, leaves, self.static, self.N)
        self.use_tape = True            # the bounds over boxes in C (tests compare both paths)
        self.threads = threads          # of the C calls: the boxes do not depend on it
        self.second_order = supports(model.graph)
        self.static_smooth = _static_smooth(model.graph, leaves)

    def contract(self, lo: np.ndarray, hi: np.ndarray, best_ub: float, mv_width: np.ndarray):
        """Boxes contracted against |y_k - f(t_k, p)| <= sqrt(best_ub) for every k (a
        global minimiser has S(p) <= best_ub, so each of its residuals is that small): the
        compiled contractor (HC4 and the mean value form to a fixpoint, as feasible_set's),
        or the numpy HC4 sweeps where the model does not compile. Returns (lo, hi, alive)."""
        radius = float(iv.sqrt(iv.interval(best_ub)).hi)
        target = self.data.y_enclosure + iv.interval(-radius, radius)
        if self.tape is None:
            res = contract(self.model, iv.IntervalArray(lo, hi), self.inputs, target.lo,
                           target.hi, max_iter=2)
            return res.boxes.lo, res.boxes.hi, ~res.infeasible
        c_lo, c_hi = self.tape.contract(lo, hi, target.lo.reshape(1, 1, -1),
                                        target.hi.reshape(1, 1, -1), self.N, False,
                                        CONTRACT_SWEEPS, CONTRACT_RATIO, mv_width,
                                        threads=self.threads)
        return c_lo, c_hi, ~(c_lo > c_hi).any(axis=1)

    def boxes(self, lo: np.ndarray, hi: np.ndarray) -> dict:
        """For B boxes (lo, hi of shape (B, n)): lower bound of S (B,), an upper bound of S
        at the midpoint (inf where not proven), the midpoints, the interval gradient of S
        as (lo, hi) (B, n) (None where the mean value theorem does not apply), and whether
        S is defined somewhere in each box."""
        if self.tape is not None and self.use_tape:
            res = self.tape.lsq_bounds(lo, hi, self.y_iv.lo.ravel(), self.y_iv.hi.ravel(),
                                       self.threads)
            mid = iv.IntervalArray(lo, hi).mid
            res["mid"] = np.where(np.isfinite(mid), mid, 0.0)
            return res
        B, n = lo.shape
        shape = (B, self.N)
        leaves = self.model.box_leaves(iv.IntervalArray(lo, hi), self.inputs)
        with np.errstate(all="ignore"):
            mv = ev.mean_value(self.graph, leaves, self.params)
            k = self.graph.outputs[0]
            natural = full_rows(mv.box_values[k], shape)
            valid = np.broadcast_to(mv.valid, shape)
            centred = mv.f_c[0]
            jac = mv.jac[0]
            for w, d in zip(self.params, jac):
                if d is not None:
                    centred = centred + d * (mv.boxes[w] - mv.mids[w])
            centred = full_rows(centred, shape)
            # the centred form only where the mean value theorem applies
            comb = iv.intersect(natural, iv.IntervalArray._make(
                np.where(valid, centred.lo, -np.inf), np.where(valid, centred.hi, np.inf)))
            r = iv.sub(self.y_iv, comb)                     # residual enclosures (B, N)
            s_box = iv.sum(iv.sqr(r), axis=-1)
            defined = ~np.any(natural.is_empty, axis=1) & ~s_box.is_empty
            lb = np.where(defined, s_box.lo, np.inf)
            all_valid = valid.all(axis=1) & defined
            # S at the midpoints: f_c is a rigorous point-interval evaluation at mids, an
            # upper bound where f is proved defined there (the mean value theorem need not
            # hold: sqrt(a t) at t = 0)
            defined_c = np.broadcast_to(ev.defined_on(self.graph, mv.centre_values),
                                        shape).all(axis=1)
            r_c = iv.sub(self.y_iv, full_rows(mv.f_c[0], shape))
            s_c = iv.sum(iv.sqr(r_c), axis=-1)
            ok_c = defined_c & ~s_c.is_empty & np.isfinite(s_c.hi)
            ub = np.where(ok_c, s_c.hi, np.inf)
            # interval gradient of S / (-2): sum_k r_k J_kj
            g_lo = np.full((B, n), -np.inf)
            g_hi = np.full((B, n), np.inf)
            for j, d in enumerate(jac):
                if d is None:
                    g_lo[:, j] = g_hi[:, j] = 0.0
                    continue
                g = iv.sum(iv.mul(r, full_rows(d, shape)), axis=-1)
                good = all_valid & ~g.is_empty
                g_lo[:, j] = np.where(good, g.lo, -np.inf)
                g_hi[:, j] = np.where(good, g.hi, np.inf)
        mids = np.stack([np.broadcast_to(mv.mids[w], (B, 1))[:, 0] for w in self.params],
                        axis=1)
        return {"lb": lb, "ub": ub, "mid": mids, "g_lo": g_lo, "g_hi": g_hi,
                "defined": defined, "valid": all_valid}

    def second_order_numpy(self, lo: np.ndarray, hi: np.ndarray, c: np.ndarray):
        """The Krawczyk step's interval quantities over the boxes (lo, hi) with centres c,
        (B, n) each, by the numpy second-order AD of expr/hessian.py: (ok, S(c), g(c), H),
        ok (B,) where S is proved twice differentiable on the box, S(c) = sum_k
        sqr(r_k(c)), g(c) = -sum_k r_k(c) grad f_k(c) (n IntervalArrays (B,)) and H the
        n x n lists of IntervalArrays (B,) enclosing sum_k (grad f_k grad f_k^T - r_k
        hess f_k) over the box; None where hessian() does not cover the model."""
        B, n = lo.shape
        pieces = self.taylor_pieces(lo, hi, c)
        if pieces is None:
            return None
        ok, f, grad, hess, fc, gc = pieces
        shape = (B, self.N)
        r = iv.sub(self.y_iv, full_rows(f, shape))
        d = [None if g is None else full_rows(g, shape) for g in grad]
        H: list[list[Any]] = [[None] * n for _ in range(n)]
        for i in range(n):
            for j in range(i, n):
                term = None
                if d[i] is not None and d[j] is not None:
                    term = iv.mul(d[i], d[j])
                h = hess.get((i, j))
                if h is not None:
                    rh = iv.mul(r, full_rows(h, shape))
                    term = iv.neg(rh) if term is None else iv.sub(term, rh)
                H[i][j] = H[j][i] = (iv.sum(term, axis=-1) if term is not None
                                     else iv.IntervalArray(np.zeros(B)))
        rc = iv.sub(self.y_iv, full_rows(fc, shape))
        g_c = [iv.IntervalArray(np.zeros(B)) if p is None else
               iv.neg(iv.sum(iv.mul(rc, full_rows(p, shape)), axis=-1)) for p in gc]
        return ok, iv.sum(iv.sqr(rc), axis=-1), g_c, H

    def taylor_pieces(self, lo: np.ndarray, hi: np.ndarray, c: np.ndarray):
        """Each measurement's pieces of second-order Taylor forms about the centres c over
        the boxes [lo, hi] ((B, n) each), by the numpy second-order AD of expr/hessian.py:
        (ok, f, grad f, hess f over the box, f(c), grad f(c) with c as point intervals) as
        hessian() and ev.gradient give them (broadcastable to (B, N); None for a structural
        zero), ok (B,) where every f_k is proved twice differentiable on the box; None where
        hessian() does not cover the model. The Krawczyk step's numpy path and the joint
        lower bound (estimate/joint_bound.py) are built on them."""
        leaves = self.model.box_leaves(iv.IntervalArray(lo, hi), self.inputs)
        values = ev.evaluate(self.graph, leaves, interval=True, known=self.static)
        out = hessian(self.graph, leaves, self.params, values)
        if out is None:
            return None
        (f,), (grad,), (hess,) = out
        ok = np.broadcast_to(twice_differentiable(self.graph, values),
                             (lo.shape[0], self.N)).all(axis=1)
        c_leaves = self.model.box_leaves(iv.IntervalArray(c, c), self.inputs)
        (fc,), (gc,) = ev.gradient(self.graph, c_leaves, self.params, interval=True,
                                   values=ev.evaluate(self.graph, c_leaves, interval=True,
                                                      known=self.static))
        return ok, f, grad, hess, fc, gc

    def second_order_c(self, lo: np.ndarray, hi: np.ndarray, c: np.ndarray):
        """:meth:`second_order_numpy` over the compiled tape (contract/tape_hessian.h: the
        same rules in the same order); ok also asks the box-independent nodes to be twice
        differentiable (``static_smooth``), as twice_differentiable does."""
        n, tape = lo.shape[1], self.tape
        if tape is None:
            return None
        res = tape.lsq_hessian(lo, hi, c, self.y_iv.lo.ravel(), self.y_iv.hi.ravel(),
                               self.threads)
        h_lo, h_hi = res["h_lo"], res["h_hi"]
        H = [[iv.IntervalArray._make(h_lo[:, i, j], h_hi[:, i, j]) for j in range(n)]
             for i in range(n)]
        g_c = [iv.IntervalArray._make(res["g_lo"][:, j], res["g_hi"][:, j]) for j in range(n)]
        s_c = iv.IntervalArray._make(res["s_lo"], res["s_hi"])
        return res["ok"] & self.static_smooth, s_c, g_c, H

    def at_point(self, x: np.ndarray) -> float:
        """A rigorous upper bound of S(x) (inf where x is not proven inside the domain)."""
        x = np.asarray(x, dtype=float).reshape(1, -1)
        return float(self.boxes(x, x)["ub"][0])

    # point arithmetic for the local solver
    def residual(self, p: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            value, _ = self.model.gradient(**self.point_inputs,
                                           **dict(zip(self.params, p)))
        r = self.y - np.broadcast_to(value, self.y.shape)
        return np.where(np.isfinite(r), r, 1e150)

    def jacobian(self, p: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            _, jac = self.model.gradient(**self.point_inputs, **dict(zip(self.params, p)))
        J = -np.broadcast_to(jac, (self.N, len(self.params)))
        return np.where(np.isfinite(J), J, 0.0)


def _static_smooth(graph, leaves: dict) -> bool:
    """Whether the nodes no box changes are twice differentiable at every measurement
    (twice_differentiable's conditions on them: sqrt of a data column at 0 fails it). The
    compiled tape checks only the live nodes (those become data rows there): with every
    live node's value replaced by the point 1, twice_differentiable asks the static nodes
    what it asks them on any box, and of a live node at most what the tape asks (a divisor
    held by a data row excludes 0), so this mask and the tape's flags together are its
    flags."""
    live = varying(graph, leaves)
    one = iv.interval(1.0)
    with np.errstate(all="ignore"):
        values = ev.evaluate(graph, leaves, interval=True)
        smooth = twice_differentiable(graph, [one if live[i] else v
                                              for i, v in enumerate(values)])
    return bool(np.all(smooth))


def _local(obj: _Objective, x0: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """LM from x0; the end point clipped into [lo, hi], or None on failure."""
    from scipy.optimize import least_squares
    method = "lm" if obj.N >= len(x0) else "trf"
    try:
        with np.errstate(all="ignore"):
            sol = least_squares(obj.residual, x0, jac=obj.jacobian, method=method,
                                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
    except (ValueError, np.linalg.LinAlgError, FloatingPointError):
        return None
    x = np.clip(sol.x, lo, hi)
    return x if np.all(np.isfinite(x)) else None


# --- the search -----------------------------------------------------------------------------
def _residual_contraction(obj: "_Objective", lo, hi, lb, best_ub: float, mv_width):
    """Contract boxes with the first-order bound on the residuals (:meth:`_Objective.contract`).

    A global minimiser p has S(p) <= best_ub, so every residual |y_k - f(t_k, p)| is at most
    sqrt(best_ub): a bounded-error constraint on f, which the contractor narrows boxes
    against. What it cuts holds no global minimiser; lb stays a lower bound.
    """
    lo, hi, alive = obj.contract(lo, hi, best_ub, mv_width)
    return lo[alive], hi[alive], lb[alive]


def _krawczyk(obj: "_Objective", lo: np.ndarray, hi: np.ndarray):
    """One Krawczyk step on grad S = 0 over boxes strictly inside the search box.

    With g(p) = grad S(p) / 2 = -sum_k r_k(p) grad f_k(p) (r_k = y_k - f_k), its Jacobian
    H(X) = sum_k (grad f_k grad f_k^T - r_k hess f_k) enclosed over the box X (second-order
    interval AD: over the compiled tape, contract/tape_hessian.h, where the model has one,
    else expr/hessian.py; the same rules in the same order), the centre c and
    Y ~ mid(H)^-1 (any float matrix):

        K(X) = c - Y g(c) + (I - Y H(X)) (X - c)

    holds every zero of g in X, so X & K(X) does too, and a box where it is empty holds no
    stationary point, hence (inside the search box) no minimiser; K(X) inside the interior
    of X proves that X holds exactly one. Every quantity is an interval computation (g(c)
    with c as a point interval). Returns (lo, hi, alive, unique); boxes where S is not
    proved twice differentiable or Y does not exist are returned as they are."""
    B, n = lo.shape
    keep = (lo.copy(), hi.copy(), np.ones(B, dtype=bool), np.zeros(B, dtype=bool),
            np.full(B, -np.inf))
    c = np.clip(0.5 * (lo + hi), lo, hi)
    with np.errstate(all="ignore"):
        second = (obj.second_order_c(lo, hi, c) if obj.tape is not None and obj.use_tape
                  else obj.second_order_numpy(lo, hi, c))
        if second is None:
            return keep
        ok, s_c, g_c, H = second
        mid = np.stack([np.stack([0.5 * (H[i][j].lo + H[i][j].hi) for j in range(n)], axis=-1)
                        for i in range(n)], axis=-2)                     # (B, n, n)
        finite = np.isfinite(mid).all(axis=(1, 2))
        mid = np.where(finite[:, None, None], mid, np.eye(n))
        try:
            Y = np.linalg.inv(mid)
        except np.linalg.LinAlgError:
            Y = np.stack([np.linalg.pinv(m) for m in mid])
        ok &= finite & np.isfinite(Y).all(axis=(1, 2))
        ok &= np.all([np.isfinite(g.lo) & np.isfinite(g.hi) for g in g_c], axis=0)
        offset = [iv.sub(iv.IntervalArray(lo[:, j], hi[:, j]), iv.IntervalArray(c[:, j]))
                  for j in range(n)]
        k_lo, k_hi = np.empty((B, n)), np.empty((B, n))
        for i in range(n):
            total = iv.IntervalArray(c[:, i])
            for l in range(n):
                total = iv.sub(total, iv.mul(iv.IntervalArray(Y[:, i, l]), g_c[l]))
            for j in range(n):
                m_ij = iv.IntervalArray(np.full(B, 1.0 if i == j else 0.0))
                for l in range(n):
                    m_ij = iv.sub(m_ij, iv.mul(iv.IntervalArray(Y[:, i, l]), H[l][j]))
                total = iv.add(total, iv.mul(m_ij, offset[j]))
            k_lo[:, i], k_hi[:, i] = total.lo, total.hi
        ok &= np.isfinite(k_lo).all(axis=1) & np.isfinite(k_hi).all(axis=1)
    new_lo = np.where(ok[:, None], np.maximum(lo, k_lo), lo)
    new_hi = np.where(ok[:, None], np.minimum(hi, k_hi), hi)
    alive = np.asarray(~(new_lo > new_hi).any(axis=1))
    unique = ok & (k_lo > lo).all(axis=1) & (k_hi < hi).all(axis=1)
    with np.errstate(all="ignore"):
        lb = _taylor_lower_bound(s_c, g_c, H, c,
                                 np.where(alive[:, None], new_lo, lo),
                                 np.where(alive[:, None], new_hi, hi))
    lb = np.where(ok & alive, lb, -np.inf)
    return new_lo, new_hi, alive, unique, lb


def _taylor_lower_bound(s_c, g_c, H, c, lo, hi) -> np.ndarray:
    """A lower bound of S over the boxes [lo, hi] (inside the boxes H was enclosed over)
    from the second-order Taylor form about c, with g = grad S / 2 and H = hess S / 2:
    S(p) = S(c) + 2 g(c).d + d^T H(xi) d, d = p - c, xi in the box, so
    S([p]) is in S(c) + 2 sum_i g_i d_i + sum_i H_ii d_i^2 + 2 sum_{i<j} H_ij d_i d_j, every
    term an interval (d_i^2 with sqr, so it is >= 0). Second order in the box width: it
    beats the first-order bound of the residual enclosures on small boxes near a minimum."""
    n = lo.shape[1]
    d = [iv.sub(iv.IntervalArray(lo[:, j], hi[:, j]), iv.IntervalArray(c[:, j]))
         for j in range(n)]
    total = s_c
    for i in range(n):
        total = iv.add(total, iv.mul(iv.IntervalArray(2.0), iv.mul(g_c[i], d[i])))
        total = iv.add(total, iv.mul(H[i][i], iv.sqr(d[i])))
        for j in range(i + 1, n):
            total = iv.add(total, iv.mul(iv.IntervalArray(2.0), iv.mul(H[i][j],
                                                                      iv.mul(d[i], d[j]))))
    return np.where(total.is_empty | ~np.isfinite(total.lo), -np.inf, total.lo)


def _newton(obj: "_Objective", lo, hi, lb, lo0, hi0, scale):
    """Krawczyk steps (:func:`_krawczyk`) on the narrow boxes strictly inside the search
    box (a minimiser on its face need not be a stationary point), repeated while they
    shrink; boxes proved free of stationary points are dropped."""
    inside = (lo > lo0).all(axis=1) & (hi < hi0).all(axis=1)
    narrow = ((hi * 0.5 - lo * 0.5) / scale).max(axis=1, initial=0.0) <= NEWTON_WIDTH
    pick = np.flatnonzero(inside & narrow)
    if not pick.size:
        return lo, hi, lb
    lo, hi = lo.copy(), hi.copy()
    alive = np.ones(lo.shape[0], dtype=bool)
    rows = pick
    lb = lb.copy()
    for _ in range(NEWTON_STEPS):
        old_w = (hi[rows] - lo[rows]).max(axis=1)
        n_lo, n_hi, ok, _, t_lb = _krawczyk(obj, lo[rows], hi[rows])
        lo[rows], hi[rows] = n_lo, n_hi
        lb[rows] = np.maximum(lb[rows], t_lb)     # the second-order bound, where it holds
        alive[rows] &= ok
        new_w = np.where(ok, (n_hi - n_lo).max(axis=1), 0.0)
        rows = rows[ok & (new_w < 0.5 * old_w)]
        if not rows.size:
            break
    return lo[alive], hi[alive], lb[alive]


@dataclass
class _Setup:
    """What every iteration of a search uses and none changes: the objective, the search
    box (outward, and the exact range's doubles inward, with whether it holds any), the
    scale of each dimension, the mean value width, the tolerances, the batch and the LM
    runs per iteration. A distributed search ships it to the workers once."""

    obj: "_Objective"
    lo0: np.ndarray
    hi0: np.ndarray
    lo_in: np.ndarray
    hi_in: np.ndarray
    has_points: bool
    scale: np.ndarray
    mv_width: np.ndarray
    tol: float
    rtol: float
    xtol: float
    batch: int
    n_local: int

    @classmethod
    def of(cls, obj: "_Objective", box0: np.ndarray, box_in: np.ndarray, tol: float,
           rtol: float, xtol: float, batch: int, n_local: int) -> "_Setup":
        """The setup for the search box ``box0`` ((n, 2), outward) and the exact range's
        doubles ``box_in`` (inward; empty where the range holds none)."""
        lo0, hi0 = box0[:, 0], box0[:, 1]
        lo_in, hi_in = box_in[:, 0], box_in[:, 1]
        # half widths: hi - lo overflows for a box such as [-1e308, 1e308]; a range one
        # subnormal wide has a half width of 0 in doubles: the least positive double then
        scale = np.where(hi0 > lo0, np.maximum(hi0 * 0.5 - lo0 * 0.5, 5e-324), 1.0)
        return cls(obj, lo0, hi0, lo_in, hi_in, bool((lo_in <= hi_in).all()), scale,
                   MV_FRACTION * 2 * scale, float(tol), float(rtol), float(xtol), batch,
                   n_local)


def _no_boxes(n: int):
    return np.empty((0, n)), np.empty((0, n)), np.empty(0)


class _Search:
    """A branch and bound's frontier and what it has proved so far.

    The frontier ``f`` = (lo, hi, lb): the live boxes, (M, n) bounds each, with a lower
    bound of S over each; the finished boxes ``d`` (no wider than xtol, or that cannot be
    halved), likewise; the best upper bound of the minimum ``best_ub`` and the point
    ``best_x`` where it was proved; the end points of the LM runs, and the counters.
    :meth:`step` is one iteration: take the live boxes of smallest lower bound, bound S
    over them, discard those proved free of global minimisers, narrow the others, and
    finish or halve them (paving/bisection.py); :meth:`prune` drops every box whose lower
    bound exceeds the best upper bound. A distributed search runs steps on part of the
    boxes in each task (distributed/lsq.py)."""

    def __init__(self, cfg: _Setup, f, d, best_ub: float = math.inf, best_x=None,
                 local_ends: list | None = None, max_local: int = 0):
        self.cfg, self.f, self.d = cfg, f, d
        self.best_ub, self.best_x = best_ub, best_x
        self.local_ends = list(local_ends or [])
        self.max_local = max_local      # LM runs this search may still start
        self.n_boxes = self.n_iter = self.n_loc = 0

    def offer(self, x, value):      # x lies in the exact range's doubles (both callers)
        if value < self.best_ub:
            self.best_ub, self.best_x = float(value), np.array(x, dtype=float)

    def low(self) -> float:
        """The smallest lower bound of the boxes held."""
        return min(self.f[2].min(initial=np.inf), self.d[2].min(initial=np.inf))

    def converged(self, low: float) -> bool:
        """Whether best upper bound - ``low`` is within the tolerances."""
        ub = self.best_ub
        return bool(np.isfinite(ub) and ub - low <= max(self.cfg.tol, self.cfg.rtol * abs(ub)))

    def state(self) -> dict:
        """The callback's dict."""
        return {"iteration": self.n_iter, "n_boxes": self.n_boxes,
                "n_live": self.f[0].shape[0] + self.d[0].shape[0], "lower": self.low(),
                "upper": self.best_ub, "x": self.best_x}

    def run(self, max_boxes: int, callback: Callable | None, seconds: float = 0.0,
            others_low: float = math.inf) -> str:
        """Iterate until no live box is left, the enclosure is within the tolerances (the
        lower bound also taken over ``others_low``, boxes held elsewhere), ``max_boxes``
        boxes were evaluated ("budget_exhausted"), the callback returns true ("stopped"),
        or (``seconds`` > 0) that long has passed after one iteration at least ("paused":
        the boxes left are live). Returns the status, "complete" otherwise."""
        start = time.perf_counter()
        while self.f[0].shape[0]:
            if seconds and self.n_iter and time.perf_counter() - start >= seconds:
                return "paused"
            self.n_iter += 1
            if self.n_boxes >= max_boxes:
                return "budget_exhausted"
            self.step(max_boxes - self.n_boxes)
            if callback is not None and callback(self.state()):
                return "stopped"
            if self.converged(min(self.low(), others_low)):
                break
        return "complete"

    def step(self, room: int):
        """One iteration on the (at most batch, at most ``room``) live boxes of smallest
        lower bound. Each box's lower bound is the best of three: the one it inherited
        (its parent's, a bound over a box holding it), the interval sum of squares
        (:meth:`_Objective.boxes`) and, where S is twice differentiable on it, the joint
        bound of the residuals (estimate/joint_bound.py)."""
        lo, hi, inherited = self._take(min(self.cfg.batch, room))
        res = self.cfg.obj.boxes(lo, hi)
        res["lb"] = np.maximum(res["lb"], inherited)
        if self.cfg.obj.second_order:
            res["lb"] = np.maximum(res["lb"], joint_lower_bound(self.cfg.obj, lo, hi))
        self.n_boxes += lo.shape[0]
        self.offer_midpoints(res)
        self._local_runs(lo, hi, res)
        lo, hi, lb = self._discard(lo, hi, res)
        lo, hi, lb = self._narrow(lo, hi, lb)
        self._finish_or_halve(lo, hi, lb)
        self.prune()

    def prune(self):
        """Drop the boxes whose lower bound exceeds the best upper bound."""
        k = self.f[2] <= self.best_ub
        self.f = tuple(a[k] for a in self.f)
        k = self.d[2] <= self.best_ub
        self.d = tuple(a[k] for a in self.d)

    def offer_midpoints(self, res: dict):
        """Offer the least upper bound of S at the midpoints of boxes bounded by
        :meth:`_Objective.boxes` (``res``), among those in the exact range."""
        cfg, mid = self.cfg, res["mid"]
        ub_in = np.where(np.all((cfg.lo_in <= mid) & (mid <= cfg.hi_in), axis=1), res["ub"],
                         np.inf)
        i = int(np.argmin(ub_in))
        if np.isfinite(ub_in[i]):
            self.offer(mid[i], ub_in[i])

    def boxes_left(self, max_boxes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every box held, live then finished, as (lo, hi, lb); where the batch and the
        budget (``max_boxes`` evaluations) leave room, bounded once more as they are now
        (narrowed since they were bounded), S at their midpoints offered."""
        lo, hi, lb = (np.concatenate([a, b]) for a, b in zip(self.f, self.d))
        if 0 < lo.shape[0] <= min(self.cfg.batch, max_boxes - self.n_boxes):
            res = self.cfg.obj.boxes(lo, hi)
            self.n_boxes += lo.shape[0]
            lb = np.maximum(lb, res["lb"])
            self.offer_midpoints(res)
        return lo, hi, lb

    def _take(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Remove the k live boxes of smallest lower bound (of equal ones, the first) from
        the frontier: their (lo, hi, lower bound)."""
        f_lo, f_hi, f_lb = self.f
        order = np.argsort(f_lb, kind="stable")
        take, rest = order[:k], order[k:]
        self.f = (f_lo[rest], f_hi[rest], f_lb[rest])
        return f_lo[take], f_hi[take], f_lb[take]

    def _discard(self, lo, hi, res: dict):
        """The boxes (lo, hi) not proved free of global minimisers, with their lower bounds
        (``res``: their :meth:`_Objective.boxes`): those with a lower bound above the best
        upper bound, or where S is defined nowhere, go; where dS/dp_j = -2 g_j excludes 0
        (monotonicity), minimisers lie only on the face of the initial box that S
        decreases towards: a box that does not touch it goes, one that does is reduced to
        it (the exact range's face lies between its inward and outward rounded bounds)."""
        cfg, lb = self.cfg, res["lb"]
        keep = (lb <= self.best_ub) & res["defined"]
        dec_up = res["g_lo"] > 0       # dS/dp_j < 0: S decreases as p_j grows -> upper face
        dec_down = res["g_hi"] < 0     # dS/dp_j > 0 -> lower face
        keep &= ~np.any((dec_up & ~(hi >= cfg.hi0)) | (dec_down & ~(lo <= cfg.lo0)), axis=1)
        lo = np.where(dec_up, np.maximum(lo, np.minimum(cfg.hi_in, cfg.hi0)), lo)
        hi = np.where(dec_down, np.minimum(hi, np.maximum(cfg.lo_in, cfg.lo0)), hi)
        return lo[keep], hi[keep], lb[keep]

    def _narrow(self, lo, hi, lb):
        """The boxes contracted against the residual bound the best upper bound gives, then
        (where S is twice differentiable) narrowed by Krawczyk steps, with their lower
        bounds (raised by the second-order bound where it holds)."""
        cfg, obj = self.cfg, self.cfg.obj
        if np.isfinite(self.best_ub) and lo.shape[0]:
            lo, hi, lb = _residual_contraction(obj, lo, hi, lb, self.best_ub, cfg.mv_width)
        if obj.second_order and lo.shape[0]:
            lo, hi, lb = _newton(obj, lo, hi, lb, cfg.lo0, cfg.hi0, cfg.scale)
        return lo, hi, lb

    def _finish_or_halve(self, lo, hi, lb):
        """The boxes no wider than xtol (scaled), or that cannot be halved, to the finished
        ones; the others halved (paving/bisection.py) into the frontier, both halves with
        their box's lower bound."""
        cfg = self.cfg
        done = ((hi * 0.5 - lo * 0.5) / cfg.scale).max(axis=1, initial=0.0) <= cfg.xtol
        done |= split_axis(lo, hi, cfg.scale, 0.0)[0] < 0
        self.d = tuple(np.concatenate([a, b[done]]) for a, b in zip(self.d, (lo, hi, lb)))
        halves, _ = bisect(Boxes(lo[~done], hi[~done]), cfg.scale, 0.0)
        f_lo, f_hi, f_lb = self.f
        self.f = (np.concatenate([f_lo, halves.lo]), np.concatenate([f_hi, halves.hi]),
                  np.concatenate([f_lb, lb[~done], lb[~done]]))

    def _local_runs(self, lo, hi, res):
        """LM runs from the most promising boxes of an iteration."""
        cfg, obj = self.cfg, self.cfg.obj
        lb = res["lb"]
        if self.n_loc >= self.max_local or not cfg.has_points:
            return
        started = 0
        for b in np.argsort(lb, kind="stable"):
            if started >= cfg.n_local or self.n_loc >= self.max_local or not np.isfinite(lb[b]):
                break
            if not np.isfinite(res["ub"][b]):     # start only where S is proven defined
                continue
            # a box near an earlier end point lies in an explored basin, unless its
            # midpoint already beats the best point (correctness never depends on this)
            reach = max(2.0 * float(((hi[b] * 0.5 - lo[b] * 0.5) / cfg.scale).max()), 0.01)
            if res["ub"][b] >= self.best_ub and any(
                    np.max(np.abs(res["mid"][b] * 0.5 - e * 0.5) / cfg.scale) <= reach
                    for e in self.local_ends):
                continue
            self.n_loc += 1
            started += 1
            x = _local(obj, res["mid"][b], cfg.lo_in, cfg.hi_in)
            if x is None:
                continue
            self.local_ends.append(x)
            self.offer(x, obj.at_point(x))


def _cluster_client(client: Any):
    """A context giving the connected Client for ``client`` (None: a null context)."""
    if client is None:
        return contextlib.nullcontext(None)
    from ..distributed import client_for
    return client_for(client)


def global_lsq(model, data: Data, box: dict, tol: float = 0.0, rtol: float = 1e-8,
               xtol: float = 1e-8, max_boxes: int = 200_000,
               callback: Callable | None = None, batch: int = 2048,
               n_local: int = 3, max_local: int = 60, threads: int | None = None,
               client: Any = None) -> GlobalLSQResult:
    """Enclose the global minimum of S(p) = sum_k (y_k - f(t_k, p))^2 over ``box``, and
    every point where it is reached.

    A batched interval branch and bound (the module's docstring, docs/global_lsq.md): no
    initial guess; every box it discards is proved free of global minimisers, so the
    boxes left always hold every global minimiser, and the minimum lies in
    [smallest lower bound left, best upper bound], whichever way the search stops.

    Parameters
    ----------
    model : Model
        The traced model (:func:`~boundfit.model`); its inputs must be the data's inputs.
        For m outputs, S sums the squares of all N x m residuals (:func:`stack_outputs`).
    data : Data
        The measurements, point values y (an error bound, if given, is not used).
    box : dict of str to tuple of float
        Parameter name -> (lo, hi): the search range of every parameter, finite. Exact
        bounds (ints of any size, ``Fraction``, ``Decimal``, decimal text) are rounded
        outward for the search; upper bounds of the minimum are taken at points of the
        exact range only.
    tol : float, optional
        Absolute tolerance: the search is complete once best upper bound - smallest lower
        bound <= max(``tol``, ``rtol`` * best upper bound). Default 0.
    rtol : float, optional
        Relative tolerance (see ``tol``; one of the two must be positive). Default 1e-8.
    xtol : float, optional
        Boxes no wider than ``xtol`` times the search box in every dimension (or that
        cannot be halved) are final: a search whose boxes are all final is complete too.
        Positive. Default 1e-8.
    max_boxes : int, optional
        The budget of box evaluations, a positive integer; the status is
        "budget_exhausted" when it is spent. Default 200000.
    callback : callable, optional
        ``callback(state)`` once per iteration, ``state`` a dict ("iteration", "n_boxes",
        "n_live", "lower", "upper", "x"); a true return value stops the search (status
        "stopped"). Default None.
    batch : int, optional
        Boxes evaluated per vectorized pass, a positive integer. Default 2048.
    n_local : int, optional
        Local Levenberg-Marquardt runs per iteration, from the midpoints of the boxes with
        the smallest lower bounds that contain no earlier end point. Default 3.
    max_local : int, optional
        Local runs in all. Default 60.
    threads : int, optional
        The threads among which the compiled tape's bounds, Hessians and contractions of
        each batch share its boxes, a positive integer (None: the cores this process may
        run on). Each box's result is its own, so the search, its boxes and its counters
        are the same whatever the number. On a cluster, each task's (None: the worker
        machine's cores shared among the task threads of its workers).
    client : dask.distributed.Client or str, optional
        A Client, or a scheduler address, to run the search on that cluster
        (docs/distributed.md): tasks of boxes searched for a bounded time each, every task
        pruning with the best upper bound found so far; a search that ends within its
        first LOCAL_SECONDS stays in process. The guarantee is the same; the boxes and
        counters depend on the order in which tasks finish. Default None: in process.

    Returns
    -------
    GlobalLSQResult
        ``minimum`` (an interval enclosing min S), ``minimizers`` (boxes whose union holds
        every global minimiser), ``x`` and ``fun`` (the best point found, S(x) <= fun),
        ``status`` ("complete", "budget_exhausted", "stopped", "no_upper_bound" where no
        point of the exact ranges could be evaluated (a range holding no double), or
        "empty" where the model is defined nowhere in the box), ``success``, ``message``
        and the counters.

    Examples
    --------
    >>> import numpy as np
    >>> from boundfit import Data, global_lsq, model
    >>> @model(inputs=["t"], params=["a", "b"])
    ... def line(t, a, b):
    ...     return a * t + b
    >>> t = np.array([0.0, 1.0, 2.0, 3.0])
    >>> res = global_lsq(line, Data({"t": t}, y=[1.1, 2.9, 5.1, 6.9]), {"a": (-5, 5),
    ...                                                                  "b": (-5, 5)})
    >>> res.status, res.success
    ('complete', True)

    The least-squares line through these points is a = 1.96, b = 1.06, where S = 0.032
    (residuals 0.04, -0.12, 0.12, -0.04): the minimum's enclosure and the minimiser boxes
    hold them.

    >>> lo, hi = float(res.minimum.lo), float(res.minimum.hi)
    >>> bool(lo <= 0.032 <= hi and hi - lo <= 1e-8 * hi)
    True
    >>> res.contains({"a": 1.96, "b": 1.06}), res.contains({"a": 2.0, "b": 1.0})
    (True, False)
    """
    t0 = time.perf_counter()
    checks.model_and_data(model, data)
    params = model.params
    if model.is_vector:
        model, data = stack_outputs(model, data)
    # box_in, the exact range's doubles: upper bounds of the minimum come from points in it
    # only (a point of the outward box outside the exact range may lie below the minimum)
    box0, box_in = parameter_box(model, box)
    tol, rtol = checks.real_number("tol", tol), checks.real_number("rtol", rtol)
    xtol = checks.real_number("xtol", xtol, strict=True)
    if not (tol > 0 or rtol > 0):
        raise ValueError("give a positive tol or rtol")
    max_boxes = checks.whole_number("max_boxes", max_boxes, 1)
    batch = checks.whole_number("batch", batch, 1)
    n_local = checks.whole_number("n_local", n_local, 0)
    max_local = checks.whole_number("max_local", max_local, 0)
    checks.callback_or_none(callback)
    if threads is not None:
        threads = checks.whole_number("threads", threads, 1)
    cfg = _Setup.of(_Objective(model, data, default_threads() if threads is None else threads),
                    box0, box_in, tol, rtol, xtol, batch, n_local)
    search = _Search(cfg, (cfg.lo0[None].copy(), cfg.hi0[None].copy(), np.array([-np.inf])),
                     _no_boxes(len(params)), max_local=max_local)
    status, dist = _search_in_process_or_on(client, search, max_boxes, callback, threads)
    lo, hi, lb = search.boxes_left(max_boxes)
    if lo.shape[0] == 0:
        minimum, status = iv.empty(()), "empty"
    else:
        if status == "complete" and not math.isfinite(search.best_ub):
            status = "no_upper_bound"
        minimum = iv.IntervalArray(np.float64(max(0.0, float(lb.min()))),
                                   np.float64(search.best_ub))
    return GlobalLSQResult(minimum=minimum, minimizers=stack_bounds(lo, hi), x=search.best_x,
                           fx=search.best_ub, status=status, n_boxes=search.n_boxes,
                           n_iter=search.n_iter, n_local=search.n_loc,
                           time=time.perf_counter() - t0, params=params, box=box0,
                           tol=cfg.tol, rtol=cfg.rtol, distributed=dist)


def _search_in_process_or_on(client: Any, search: _Search, max_boxes: int,
                             callback: Callable | None,
                             task_threads: int | None) -> tuple[str, dict | None]:
    """Run the search in process (``client`` None) or on the cluster of ``client``
    (distributed/lsq.py; ``task_threads`` the C calls' threads in each task, None: the
    worker machine's share): its status, and how a cluster run went (Stats as a dict)."""
    with _cluster_client(client) as dask_client:
        if dask_client is None:
            return search.run(max_boxes, callback), None
        from ..distributed.lsq import distributed_search
        return distributed_search(dask_client, search, max_boxes, callback, task_threads)
