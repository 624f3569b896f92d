"""A joint lower bound of S(p) = sum_k r_k(p)^2 over a box, for global_lsq.

The interval sum of squares bounds every residual r_k = y_k - f_k(p) on its own: in a box
wider than the noise each r_k can be near 0 at a different point, so along the valley of an
ill-conditioned problem (MGH17, Lanczos, Kirby2, the 4-parameter slider crank) that bound
stays far below min S until the boxes are tiny. This one bounds the residuals together.

On a box X with centre c and d = p - c, Taylor's theorem with the Lagrange remainder (f_k
twice differentiable on X, which is convex) gives, for every p in X,

    r_k(p) = a_k - grad f_k(c) . d - d^T hess f_k(xi_k) d / 2,   a_k = y_k - f_k(c),

with xi_k in X. For any real vector v, Cauchy-Schwarz gives ||r(p)|| >= v . r(p) / ||v||,
and

    v . r(p)  in  v . a - sum_j q_j [d_j] - sum_i Q_ii sqr([d_i]) / 2 - sum_{i<j} Q_ij [d_i][d_j]

with q_j = sum_k v_k df_k/dp_j (c) and Q_ij = sum_k v_k d2f_k/dp_i dp_j (X), every term an
interval computation rounded outward (a and grad f(c) at c as point intervals, the
Hessians enclosed over X, the measurements' enclosures for y). So where the lower end L of
that interval is positive, S(p) >= (L / hi ||v||)^2 on all of X. Any v is rigorous; the
one taken makes the bound tight: the residual b - A u* of the linearised problem's
box-constrained minimiser (A = mid grad f(c) scaled by the box widths, b = mid a), for
which, on a model linear in p, the bound is min over X of ||r|| itself (the optimality
conditions of the box-constrained problem). The remainder is weighted by v_k inside the
sum, so it cancels between measurements where the per-residual bound adds it up.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import interval as iv

__all__ = ["box_least_squares", "full_rows", "joint_lower_bound"]

#: doubles the numpy second-order evaluation of one call may hold, about (256 MB): the boxes
#: are taken in chunks of at most this many box x measurement x node x derivative elements
CHUNK_ELEMENTS = 2**25


def joint_lower_bound(obj: Any, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Lower bounds (B,) of S over the boxes [lo, hi] ((B, n) each) of global_lsq's
    objective ``obj`` (its graph, parameters, inputs, measurement enclosures ``y_iv``):
    the bound of the module's docstring, -inf where it does not apply (S not proved twice
    differentiable on the box, a quantity not finite, v = 0, or L <= 0). The boxes are
    bounded in chunks that keep the per-measurement arrays within CHUNK_ELEMENTS."""
    B, n = lo.shape
    per_box = 2 * obj.N * len(obj.graph.nodes) * (1 + n + n * (n + 1) // 2)
    chunk = max(1, CHUNK_ELEMENTS // max(per_box, 1))
    return np.concatenate([_bounds(obj, lo[k:k + chunk], hi[k:k + chunk])
                           for k in range(0, B, chunk)] or [np.full(0, -np.inf)])


def _bounds(obj: Any, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """:func:`joint_lower_bound` over one chunk of boxes."""
    B, n = lo.shape
    out = np.full(B, -np.inf)
    with np.errstate(all="ignore"):
        parts = _taylor_parts(obj, lo, hi)
        if parts is None:
            return out
        ok, a, grad_c, hess_x, d = parts
        v = _weights(a, grad_c, d, ok)
        ok &= np.isfinite(v).all(axis=1)        # the linearisation overflowed: no bound
        V = iv.IntervalArray(np.where(ok[:, None], v, 0.0))
        total = iv.sum(iv.mul(V, a), axis=-1)
        for g, dj in zip(grad_c, d):
            total = iv.sub(total, iv.mul(iv.sum(iv.mul(V, g), axis=-1), dj))
        for (i, j), h in hess_x.items():
            q = iv.sum(iv.mul(V, h), axis=-1)
            if i == j:
                total = iv.sub(total, iv.mul(iv.IntervalArray(0.5), iv.mul(q, iv.sqr(d[i]))))
            else:
                total = iv.sub(total, iv.mul(q, iv.mul(d[i], d[j])))
        norm = iv.sqrt(iv.sum(iv.sqr(V), axis=-1))
        ratio = iv.div(total, norm)
        good = ok & (norm.lo > 0) & np.isfinite(ratio.lo) & (ratio.lo > 0)
        square = iv.sqr(iv.IntervalArray(np.where(good, ratio.lo, 0.0)))
    return np.where(good, square.lo, out)


def _taylor_parts(obj: Any, lo: np.ndarray, hi: np.ndarray):
    """(ok, a, grad f(c), hess f(X), d) of the module's docstring over the boxes (from
    ``obj.taylor_pieces``), each measurement's quantities as IntervalArrays (B, N) (grad:
    n of them, None-free; hess: a dict (i, j) -> (B, N) for i <= j, the structurally
    nonzero ones), d the n offsets [X_j] - c_j (B,); ok (B,) where S is twice
    differentiable on the box and everything is finite. None where expr/hessian.py does not
    cover the model."""
    B, n = lo.shape
    shape = (B, obj.N)
    c = np.clip(0.5 * lo + 0.5 * hi, lo, hi)
    pieces = obj.taylor_pieces(lo, hi, c)
    if pieces is None:
        return None
    ok, _, _, hess, f_c, g_c = pieces
    a = iv.sub(obj.y_iv, full_rows(f_c, shape))
    grad_c = [full_rows(iv.IntervalArray(np.zeros(1)) if g is None else g, shape) for g in g_c]
    hess_x = {key: full_rows(h, shape) for key, h in hess.items() if h is not None}
    for x in [a, *grad_c, *hess_x.values()]:
        ok &= (np.isfinite(x.lo) & np.isfinite(x.hi)).all(axis=1)
    d = [iv.sub(iv.IntervalArray(lo[:, j], hi[:, j]), iv.IntervalArray(c[:, j]))
         for j in range(n)]
    return ok, a, grad_c, hess_x, d


def full_rows(x, shape) -> iv.IntervalArray:
    """``x`` (an interval or a number) broadcast to ``shape``, its bounds arrays of their
    own (the per-measurement rows of global_lsq's quantities)."""
    x = iv.as_interval(x)
    return iv.IntervalArray._make(np.broadcast_to(x.lo, shape).copy(),
                                  np.broadcast_to(x.hi, shape).copy())


def _weights(a, grad_c, d, ok) -> np.ndarray:
    """v (B, N) floats: b - A u, u ~ argmin ||b - A u|| over the box's scaled offsets (zero
    rows where not ``ok``). Only the tightness depends on it, never the guarantee."""
    d_lo = np.stack([x.lo for x in d], axis=1)
    d_hi = np.stack([x.hi for x in d], axis=1)
    scale = np.maximum(d_hi - d_lo, np.finfo(float).tiny)
    A = np.stack([0.5 * g.lo + 0.5 * g.hi for g in grad_c], axis=-1) * scale[:, None, :]
    b = 0.5 * a.lo + 0.5 * a.hi
    A = np.where(ok[:, None, None], A, 0.0)
    b = np.where(ok[:, None], b, 0.0)
    u = box_least_squares(A, b, d_lo / scale, d_hi / scale)
    return b - np.einsum("bkj,bj->bk", A, u)


def box_least_squares(A: np.ndarray, b: np.ndarray, u_lo: np.ndarray, u_hi: np.ndarray,
                      iterations: int | None = None) -> np.ndarray:
    """u (B, n), approximately minimising ||b - A u|| over u_lo <= u <= u_hi for every box
    of the batch (A (B, N, n), b (B, N)): a primal active-set method (Lawson and Hanson)
    from the feasible point nearest 0, vectorised over the batch, at most ``iterations``
    (default 4 n + 4) steps. Floats only: callers use u where any value is valid."""
    B, _, n = A.shape
    AtA = np.einsum("bki,bkj->bij", A, A)
    Atb = np.einsum("bki,bk->bi", A, b)
    eye = np.eye(n)
    ridge = 1e-15 * np.maximum(np.trace(AtA, axis1=1, axis2=2), 1e-300)[:, None, None] * eye
    u = np.clip(np.zeros((B, n)), u_lo, u_hi)
    free = np.ones((B, n), dtype=bool)
    rows = np.arange(B)
    for _ in range(iterations or 4 * n + 4):
        both = free[:, :, None] & free[:, None, :]
        M = np.where(both, AtA, 0.0) + np.where(free, 0.0, 1.0)[:, :, None] * eye + ridge
        rhs = np.where(free, Atb - np.einsum("bij,bj->bi", AtA, np.where(free, 0.0, u)), u)
        target = np.linalg.solve(M, rhs[..., None])[..., 0]
        step = np.where(free & np.isfinite(target), target - u, 0.0)
        room = np.where(step > 0, (u_hi - u) / np.where(step > 0, step, 1.0),
                        np.where(step < 0, (u_lo - u) / np.where(step < 0, step, 1.0), np.inf))
        room = np.where(free, np.maximum(room, 0.0), np.inf)
        block = np.argmin(room, axis=1)
        alpha = np.minimum(room[rows, block], 1.0)
        u = np.clip(u + alpha[:, None] * step, u_lo, u_hi)
        blocked = alpha < 1.0
        free[rows[blocked], block[blocked]] = False
        slope = np.einsum("bij,bj->bi", AtA, u) - Atb     # free the bound variable that most
        pull = np.where(~free & (u <= u_lo), -slope,       # wants to move inward
                        np.where(~free & (u >= u_hi), slope, 0.0))
        j = np.argmax(pull, axis=1)
        release = ~blocked & (pull[rows, j] > 0)
        free[rows[release], j[release]] = True
        if not (blocked | release).any():
            break
    return u
