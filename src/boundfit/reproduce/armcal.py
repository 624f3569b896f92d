"""The calibration of a 3R planar arm: link lengths and joint zero offsets from tracked
end-effector positions, guaranteed (feasible set) beside ordinary least squares.

The arm is :func:`boundfit.models.planar_arm` (3 joints, offsets): with encoder readings
q_i, link lengths L_i and joint zero offsets d_i,

    a_i = (q_1 + ... + q_i) + (d_1 + ... + d_i),   x = sum_i L_i cos a_i,   y = sum_i L_i sin a_i.

A manufactured arm (lengths anywhere in their tolerance, offsets anywhere in their a-priori
bound) is driven to N random poses and its end effector is measured by a tracker whose
error is bounded per coordinate: |x_k - x(q_k; p*)| <= E, |y_k - y(q_k; p*)| <= E. From
these data alone (no initial guess):

* the guaranteed feasible set of p = (L1, L2, L3, d1, d2, d3), paved in passes
  (:func:`~boundfit.reproduce.methods.progressive_set`), and its guaranteed prediction band
  of the end effector at new poses (:meth:`boundfit.FeasibleSet.predict`);
* ordinary least squares (``scipy.optimize.least_squares``, Levenberg-Marquardt, from the
  nominal values) with its LINEARIZED 95 % confidence region from the Jacobian J at the
  estimate: cov = s^2 (J'J)^-1, s^2 = RSS / (2N - 6); per parameter p_hat_j +- t s_j, jointly
  the ellipsoid (p - p_hat)' cov^-1 (p - p_hat) <= 6 F(0.95; 6, 2N - 6), and at a new pose
  f(q; p_hat) +- t sqrt(g' cov g), g = df/dp (the delta method). These assume zero-mean,
  independent errors of one variance and a model linear near p_hat; the set assumes only the
  bound E.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.optimize import least_squares

from .. import interval as iv
from ..estimate import Data
from ..models.arm import planar_arm
from .methods import contains, hull_arrays, progressive_set
from ..interval.printing import plain_repr

ARM = planar_arm(3, offsets=True)       # params L1 L2 L3 d1 d2 d3; inputs q1 q2 q3; x, y
LEVEL = 0.95


@dataclass(frozen=True)
class Arm:
    """The 3R arm, its tolerances, the tracker and the calibration experiment (mm, degrees).

    Defaults (docs/reproduce.md says why): links 300/250/150 mm (a 700 mm reach, as a small
    educational or collaborative arm), ISO 2768-m tolerance +-0.5 mm on each length, joint
    zero offsets within +-1 degree, a laser tracker with a 0.05 mm bound per coordinate,
    30 poses with q1 in +-150 degrees and q2, q3 in +-115 degrees, 8 new poses.
    """

    lengths: tuple = (300.0, 250.0, 150.0)
    dL: float = 0.5                  # length tolerance (mm)
    offset_deg: float = 1.0          # a-priori bound of each zero offset (degrees)
    tracker: float = 0.05            # tracker error bound per coordinate (mm)
    poses: int = 30                  # calibration poses
    new_poses: int = 8               # poses of the prediction
    q1_limit_deg: float = 150.0
    q_limit_deg: float = 115.0       # joints 2 and 3
    first_fraction: int = 8          # pass 1: the a-priori box paved to 1/8 of its widths
    passes: tuple = (4, 4)           # then the hull, twice, to 1/4 of its widths

    def __post_init__(self):
        if len(self.lengths) != 3 or not all(v > 0 for v in self.lengths):
            raise ValueError(f"Arm.lengths must be 3 positive lengths, got "
                             f"{plain_repr(self.lengths)}")
        for name in ("dL", "offset_deg", "tracker"):
            if not getattr(self, name) > 0:
                raise ValueError(f"Arm.{name} must be positive")
        if self.poses < 4 or self.new_poses < 1:
            raise ValueError("the arm study needs >= 4 poses (2N > 6 for least squares) "
                             "and >= 1 new pose")

    @classmethod
    def quick(cls) -> "Arm":
        return cls(poses=20, new_poses=5, passes=(4,))

    @property
    def params(self) -> tuple[str, ...]:
        return ARM.params

    def nominal(self) -> np.ndarray:
        """(L1, L2, L3, d1, d2, d3) as designed: the lengths and zero offsets."""
        return np.r_[np.asarray(self.lengths, dtype=float), np.zeros(3)]

    def prior_box(self) -> dict[str, tuple[float, float]]:
        """What is known before calibration: lengths in tolerance, offsets in +-offset_deg."""
        d = math.radians(self.offset_deg)
        box = {f"L{i + 1}": (L - self.dL, L + self.dL) for i, L in enumerate(self.lengths)}
        return box | {f"d{i + 1}": (-d, d) for i in range(3)}

    def sample_truth(self, rng: np.random.Generator) -> np.ndarray:
        """A manufactured arm: every parameter uniform in the a-priori box."""
        lo, hi = np.array(list(self.prior_box().values())).T
        return lo + (hi - lo) * rng.random(6)

    def sample_poses(self, rng: np.random.Generator, m: int) -> np.ndarray:
        """(m, 3) joint readings (radians), uniform within the joint limits."""
        lim = np.radians([self.q1_limit_deg, self.q_limit_deg, self.q_limit_deg])
        return rng.uniform(-lim, lim, (m, 3))


def joints(q: np.ndarray) -> dict[str, np.ndarray]:
    return {f"q{i + 1}": q[:, i] for i in range(3)}


def position(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(M, 2) end-effector positions at the poses q for the parameters p (floats)."""
    x, y = ARM(**joints(q), **dict(zip(ARM.params, p)))
    return np.column_stack([x, y])


def jacobian(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(2M, 6): d(x_1..x_M, y_1..y_M)/dp, exact (forward-mode AD of the model)."""
    _, jac = ARM.gradient(**joints(q), **dict(zip(ARM.params, p)))
    return np.vstack([np.asarray(j, dtype=float) for j in jac])


def simulate(arm: Arm, rng: np.random.Generator) -> dict:
    """The experiment: truth, poses, tracker errors (uniform in +-E), measurements, and the
    new poses with the true positions there."""
    truth = arm.sample_truth(rng)
    q = arm.sample_poses(rng, arm.poses)
    e = arm.tracker * rng.uniform(-1.0, 1.0, (arm.poses, 2))
    q_new = arm.sample_poses(rng, arm.new_poses)
    return {"truth": truth, "q": q, "e": e, "y": position(q, truth) + e, "q_new": q_new,
            "y_new": position(q_new, truth)}


def guaranteed(arm: Arm, sim: dict, callback=None):
    """The feasible set from the a-priori box, in passes; (FeasibleSet, pass log)."""
    data = Data(joints(sim["q"]), y={"x": sim["y"][:, 0], "y": sim["y"][:, 1]},
                error=arm.tracker)
    box = arm.prior_box()
    eps = {p: (b - a) / arm.first_fraction for p, (a, b) in box.items()}
    return progressive_set(ARM, data, box, eps, arm.passes, callback=callback)


def lsq(arm: Arm, sim: dict, level: float = LEVEL) -> dict:
    """OLS from the nominal values and its linearized confidence region (module docstring)."""
    q, y = sim["q"], sim["y"]

    def residual(p):
        return (position(q, p) - y).T.ravel()          # x residuals, then y residuals

    r = least_squares(residual, arm.nominal(), jac=lambda p: jacobian(q, p), method="lm")
    J = jacobian(q, r.x)
    dof = 2 * arm.poses - 6
    s2 = float(r.fun @ r.fun) / dof
    cov = s2 * np.linalg.inv(J.T @ J)
    t = float(stats.t.ppf(0.5 + level / 2, dof))
    half = t * np.sqrt(np.diag(cov))
    crit = 6 * float(stats.f.ppf(level, 6, dof))
    delta = r.x - sim["truth"]
    d2 = float(delta @ np.linalg.solve(cov, delta))
    return {"x": r.x, "cov": cov, "lo": r.x - half, "hi": r.x + half, "s": math.sqrt(s2),
            "dof": dof, "t": t, "crit": crit, "truth_d2": d2, "truth_in_region": d2 <= crit,
            "nfev": int(r.nfev), "success": bool(r.success)}


def lsq_band(fit: dict, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centre, lo, hi), (M, 2) each: f(q; p_hat) +- t sqrt(g' cov g) per coordinate."""
    c = position(q, fit["x"])
    G = jacobian(q, fit["x"]).reshape(2, q.shape[0], 6)
    sd = np.sqrt(np.einsum("kmi,ij,kmj->km", G, fit["cov"], G)).T
    return c, c - fit["t"] * sd, c + fit["t"] * sd


def prior_band(arm: Arm, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi), (M, 2): an enclosure of the end effector over the whole a-priori box (what
    is known before calibration), combined natural and centred forms."""
    m = q.shape[0]
    params = {p: iv.IntervalArray(np.full(m, a), np.full(m, b))
              for p, (a, b) in arm.prior_box().items()}
    X, Y = ARM.enclose(**joints(q), **params, form="combined")
    return np.column_stack([X.lo, Y.lo]), np.column_stack([X.hi, Y.hi])


def calibrate(arm: Arm, rng: np.random.Generator, callback=None) -> dict:
    """The whole study: data, feasible set, OLS, and both predictions at the new poses."""
    sim = simulate(arm, rng)
    fs, log = guaranteed(arm, sim, callback)
    fit = lsq(arm, sim)
    band = fs.predict(joints(sim["q_new"])) if not fs.is_empty else None
    centre, l_lo, l_hi = lsq_band(fit, sim["q_new"])
    p_lo, p_hi = prior_band(arm, sim["q_new"])
    out = {"arm": arm, "sim": sim, "feasible": fs, "passes": log, "lsq": fit, "band": band,
           "lsq_band": (centre, l_lo, l_hi), "prior_band": (p_lo, p_hi),
           "truth_in_set": contains(fs, sim["truth"]),
           "seconds": sum(p["seconds"] for p in log)}
    out["rows"] = parameter_rows(out)
    out["prediction"] = prediction_rows(out)
    return out


def parameter_rows(res: dict) -> list[dict]:
    """Per parameter: truth, a-priori box, the set's hull, OLS and its 95 % interval."""
    arm, fs, fit, truth = res["arm"], res["feasible"], res["lsq"], res["sim"]["truth"]
    lo, hi, _ = hull_arrays(fs, 6)
    rows = []
    for j, (p, (a, b)) in enumerate(arm.prior_box().items()):
        rows.append({"parameter": p, "unit": "mm" if p[0] == "L" else "rad",
                     "nominal": arm.nominal()[j], "truth": truth[j], "prior_lo": a,
                     "prior_hi": b, "sm_lo": lo[j], "sm_hi": hi[j], "sm_width": hi[j] - lo[j],
                     "sm_truth_inside": bool(lo[j] <= truth[j] <= hi[j]),
                     "lsq": fit["x"][j], "lsq_error": fit["x"][j] - truth[j],
                     "lsq_lo": fit["lo"][j], "lsq_hi": fit["hi"][j],
                     "lsq_width": fit["hi"][j] - fit["lo"][j],
                     "lsq_truth_inside": bool(fit["lo"][j] <= truth[j] <= fit["hi"][j]),
                     "width_ratio": (hi[j] - lo[j]) / (fit["hi"][j] - fit["lo"][j])})
    return rows


def prediction_rows(res: dict) -> list[dict]:
    """Per new pose and coordinate: the true position, the a-priori band, the guaranteed
    band (outer; inner where one is proved) and the OLS 95 % interval."""
    sim, band = res["sim"], res["band"]
    centre, l_lo, l_hi = res["lsq_band"]
    p_lo, p_hi = res["prior_band"]
    rows = []
    for k in range(sim["q_new"].shape[0]):
        for j, out in enumerate(("x", "y")):
            t = sim["y_new"][k, j]
            row = {"pose": k, **{f"q{i + 1}_deg": math.degrees(sim["q_new"][k, i])
                                 for i in range(3)},
                   "output": out, "truth": t, "prior_lo": p_lo[k, j], "prior_hi": p_hi[k, j],
                   "prior_width": p_hi[k, j] - p_lo[k, j], "lsq": centre[k, j],
                   "lsq_lo": l_lo[k, j], "lsq_hi": l_hi[k, j],
                   "lsq_width": l_hi[k, j] - l_lo[k, j],
                   "lsq_truth_inside": bool(l_lo[k, j] <= t <= l_hi[k, j])}
            if band is not None:
                lo, hi = band.lo[k, j], band.hi[k, j]
                row |= {"sm_lo": lo, "sm_hi": hi, "sm_width": hi - lo,
                        "sm_inner_lo": band.inner_lo[k, j], "sm_inner_hi": band.inner_hi[k, j],
                        "sm_truth_inside": bool(lo <= t <= hi)}
            rows.append(row)
    return rows


def summary(res: dict) -> dict:
    """The key numbers of the study (summary.json)."""
    arm, fs, fit = res["arm"], res["feasible"], res["lsq"]
    rows, pred = res["rows"], res["prediction"]
    sm_w = np.array([r.get("sm_width", math.nan) for r in pred])
    lsq_w = np.array([r["lsq_width"] for r in pred])
    return {
        "setup": {"lengths_mm": list(arm.lengths), "dL_mm": arm.dL,
                  "offset_bound_deg": arm.offset_deg, "tracker_bound_mm": arm.tracker,
                  "poses": arm.poses, "new_poses": arm.new_poses,
                  "q1_limit_deg": arm.q1_limit_deg, "q_limit_deg": arm.q_limit_deg,
                  "first_fraction": arm.first_fraction, "passes": list(arm.passes)},
        "truth": dict(zip(arm.params, map(float, res["sim"]["truth"]))),
        "status": fs.status, "boxes": fs.n_boxes, "inner_boxes": int(fs.inner.shape[0]),
        "seconds": res["seconds"], "pass_log": res["passes"],
        "truth_inside": res["truth_in_set"],
        "hull": fs.hull(), "widths": {r["parameter"]: r["sm_width"] for r in rows},
        "lsq": {"estimate": dict(zip(arm.params, map(float, fit["x"]))),
                "widths": {r["parameter"]: r["lsq_width"] for r in rows},
                "s": fit["s"], "dof": fit["dof"], "level": LEVEL,
                "truth_d2": fit["truth_d2"], "crit": fit["crit"],
                "truth_in_region": bool(fit["truth_in_region"]),
                "truth_in_intervals": sum(r["lsq_truth_inside"] for r in rows)},
        "width_ratio": {r["parameter"]: r["width_ratio"] for r in rows},
        "prediction": {"values": len(pred),
                       "sm_truth_inside": sum(bool(r.get("sm_truth_inside")) for r in pred),
                       "lsq_truth_inside": sum(r["lsq_truth_inside"] for r in pred),
                       "sm_mean_width": float(np.mean(sm_w)),
                       "sm_max_width": float(np.max(sm_w)),
                       "lsq_mean_width": float(np.mean(lsq_w)),
                       "prior_mean_width": float(np.mean([r["prior_width"] for r in pred])),
                       "inner_values": int(sum(np.isfinite(r.get("sm_inner_lo", math.nan))
                                               for r in pred))},
    }
