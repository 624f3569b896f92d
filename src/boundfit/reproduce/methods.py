"""The estimators compared: point least squares (the paper's lsqcurvefit), the paper's
interval least squares, and the guaranteed set-membership estimate."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.optimize import least_squares

from ..estimate import Data, feasible_set
from ..expr.model import Model
from .. import interval as iv

METHODS = ("lm", "trf")


@dataclass
class Fit:
    """One run of scipy.optimize.least_squares."""

    x: np.ndarray
    cost: float           # 0.5 * sum of squared residuals
    nfev: int
    status: int
    success: bool
    message: str
    started: bool = True  # False when the residual is undefined at the initial guess

    @property
    def finite(self) -> bool:
        return bool(self.started and np.all(np.isfinite(self.x)) and np.isfinite(self.cost))


def fit(model: Model, theta: np.ndarray, y: np.ndarray, p0, method: str = "lm") -> Fit:
    """Point least squares min_p sum_k (f(theta_k, p) - y_k)^2 from the guess p0, with the
    model's exact Jacobian (scipy's defaults: ftol = xtol = gtol = 1e-8).

    "lm" is MINPACK's Levenberg-Marquardt, "trf" the trust-region reflective algorithm: the
    two algorithms of MATLAB's lsqcurvefit. A guess where the residual is undefined (the
    mechanism does not assemble) gives ``started=False`` instead of an exception.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    theta = np.asarray(theta, dtype=float)
    y = np.asarray(y, dtype=float)
    p0 = np.asarray(p0, dtype=float)

    def residual(p):
        return model(theta, *p) - y

    def jacobian(p):
        return model.gradient(theta, *p)[1]

    with np.errstate(all="ignore"):
        if not np.all(np.isfinite(residual(p0))):
            return Fit(np.full(p0.shape, np.nan), np.nan, 0, -1, False,
                       "residual undefined at the initial guess", started=False)
        try:
            r = least_squares(residual, p0, jac=jacobian, method=method)
        except (ValueError, np.linalg.LinAlgError) as exc:
            return Fit(np.full(p0.shape, np.nan), np.nan, 0, -1, False, str(exc))
    return Fit(r.x, float(r.cost), int(r.nfev), int(r.status), bool(r.success), r.message)


def confidence_interval(model: Model, theta, y, f: Fit, level: float = 0.95):
    """The usual asymptotic (Wald) interval of an OLS fit: x +- t s sqrt(diag (J'J)^-1),
    s^2 = RSS / (N - p). It assumes zero-mean, independent, homoscedastic errors."""
    theta = np.asarray(theta, dtype=float)
    n, p = theta.size, f.x.size
    with np.errstate(all="ignore"):
        J = model.gradient(theta, *f.x)[1]
        s2 = 2.0 * f.cost / max(n - p, 1)
        try:
            cov = s2 * np.linalg.inv(J.T @ J)
        except np.linalg.LinAlgError:
            return np.full(p, np.nan), np.full(p, np.nan)
    half = stats.t.ppf(0.5 + level / 2, max(n - p, 1)) * np.sqrt(np.clip(np.diag(cov), 0, None))
    return f.x - half, f.x + half


@dataclass
class IntervalFit:
    """The paper's interval least squares: fits to the lower and to the upper data."""

    lower: Fit
    upper: Fit

    @property
    def lo(self) -> np.ndarray:
        return np.minimum(self.lower.x, self.upper.x)

    @property
    def hi(self) -> np.ndarray:
        return np.maximum(self.lower.x, self.upper.x)

    @property
    def mid(self) -> np.ndarray:
        return 0.5 * (self.lo + self.hi)

    @property
    def width(self) -> np.ndarray:
        return self.hi - self.lo


def interval_fit(model: Model, theta, y_lower, y_upper, p0, method: str = "lm") -> IntervalFit:
    """Point least squares applied separately to the lower-bound and to the upper-bound data;
    the two estimates form [p_hat] (section 4 of the paper, after its reference [14])."""
    return IntervalFit(fit(model, theta, y_lower, p0, method), fit(model, theta, y_upper, p0,
                                                                     method))


def measurement_bounds(y, e_lo: float, e_hi: float,
                       y_hi=None) -> tuple[np.ndarray, np.ndarray]:
    """[y - e_hi, y - e_lo]: where the model value lies when y = f + e, e in [e_lo, e_hi]
    (rounded outward). With ``y_hi``, the measurements are intervals [y, y_hi] and the
    result is [y - e_hi, y_hi - e_lo]."""
    y = np.asarray(y, dtype=float)
    meas = iv.IntervalArray(y, y if y_hi is None else np.asarray(y_hi, dtype=float))
    t = meas - iv.interval(e_lo, e_hi)
    return t.lo.copy(), t.hi.copy()


def set_membership(model: Model, theta, y_lo, y_hi, box: dict, eps: float,
                   max_boxes: int = 200_000, callback=None):
    """The guaranteed feasible set {p in box : f(theta_k, p) in [y_lo_k, y_hi_k] for all k}."""
    data = Data(inputs={"theta": np.asarray(theta, dtype=float)}, y_lo=y_lo, y_hi=y_hi)
    return feasible_set(model, data, box=box, eps=eps, max_boxes=max_boxes, callback=callback)


def hull_arrays(res, n_params: int):
    """(lo, hi, mid) arrays of a FeasibleSet's hull (NaN when empty)."""
    if res.is_empty:
        nan = np.full(n_params, np.nan)
        return nan, nan.copy(), nan.copy()
    h = res.hull()
    lo = np.array([h[p][0] for p in res.params])
    hi = np.array([h[p][1] for p in res.params])
    return lo, hi, 0.5 * (lo + hi)


def contains(res, point) -> bool:
    """Whether a point lies in some outer box of a FeasibleSet (closed boxes)."""
    outer = res.outer
    if outer.shape[0] == 0:
        return False
    p = np.asarray(point, dtype=float)
    return bool(np.any(np.all((outer[:, :, 0] <= p) & (p <= outer[:, :, 1]), axis=1)))


def progressive_set(model: Model, data: Data, box: dict, eps, passes=(),
                    max_boxes: int = 200_000, callback=None):
    """A feasible set paved in passes: first over ``box`` to ``eps``, then, for each k of
    ``passes``, over the hull of the previous pass to (hull width) / k per parameter.

    Every pass is guaranteed: the hull H_i of an outer approximation contains the feasible
    set S, so S = {p in H_i : f(t_k, p) in F_k for all k}, and the outer approximation of
    the next pass, paved over H_i, covers S again (and its inner boxes are in S). The passes
    only put the resolution where the set is: a set 1/1000 of the a-priori box wide is
    resolved to 1/k of its own size without paving the whole box that finely. Returns
    (FeasibleSet of the last pass, [per pass: eps, boxes, processed, seconds]); it stops
    early when a set is empty or a budget is exhausted.
    """
    fs = feasible_set(model, data, box=box, eps=eps, max_boxes=max_boxes, callback=callback)
    log = [_pass_info(fs)]
    for k in passes:
        if fs.is_empty or fs.status != "complete":
            break
        hull = fs.hull()
        widths = {p: (b - a) / k if b > a else fs.eps[p] for p, (a, b) in hull.items()}
        fs = feasible_set(model, data, box=hull, eps=widths, max_boxes=max_boxes,
                          callback=callback)
        log.append(_pass_info(fs))
    return fs, log


def _pass_info(fs) -> dict:
    return {"eps": dict(fs.eps), "boxes": fs.n_boxes, "inner_boxes": int(fs.inner.shape[0]),
            "processed": int(fs.meta.get("boxes_processed", 0)), "seconds": fs.time,
            "status": fs.status}
