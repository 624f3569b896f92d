"""The computations behind every figure and table (no plotting, no files)."""

from __future__ import annotations

import math
import os
import signal
import sys
import time
from dataclasses import replace

import numpy as np

from .. import interval as iv
from ..estimate import Data
from ..models.slider_crank import (Mechanism, rod_centre, slider_position,
                                   slider_position_offset)
from .config import Config
from .methods import (METHODS, confidence_interval, contains, fit, hull_arrays, interval_fit,
                      measurement_bounds, progressive_set, set_membership)
from .scenario import STREAMS, Noise, Scenario

PARAMS = ("L1", "L2")
PARAMS4 = ("L1", "L2", "e", "theta0")


def scenario(cfg: Config) -> Scenario:
    return Scenario(mechanism=cfg.mechanism, n=cfg.n, noise=cfg.noise, seed=cfg.seed)


def nominal(mech: Mechanism) -> np.ndarray:
    return np.array([mech.L1, mech.L2], dtype=float)


# --- Table 1: the paper's interval least squares, and the feasible set of the same data ----
def claim_row(method: str, param: str, nom: float, a: float, b: float, dL: float) -> dict:
    """One line of Table 1 with the paper's two claims checked."""
    lo, hi = min(a, b), max(a, b)
    width = hi - lo
    margin = min(nom - lo, hi - nom)
    return {"method": method, "parameter": param, "nominal": nom, "fit_lower_data": a,
            "fit_upper_data": b, "estimate_lo": lo, "estimate_hi": hi,
            "midpoint": 0.5 * (lo + hi), "width": width, "two_dL": 2 * dL,
            "width_over_2dL": width / (2 * dL) if dL > 0 else math.inf,
            "nominal_inside": bool(lo <= nom <= hi), "nominal_margin": margin,
            "width_below_2dL": bool(width < 2 * dL), "width_excess": width - 2 * dL}


def table1(cfg: Config, sc: Scenario, callback=None) -> dict:
    mech = sc.mechanism
    nom = nominal(mech)
    data = sc.interval_data()
    fits = {m: interval_fit(slider_position, sc.theta, data["lo"], data["hi"], nom, m)
            for m in METHODS}
    rows = []
    for m, f in fits.items():
        for j, p in enumerate(PARAMS):
            rows.append(claim_row(m, p, nom[j], f.lower.x[j], f.upper.x[j], mech.dL))
    e_lo, e_hi = sc.noise.bounds
    t_lo, t_hi = measurement_bounds(data["lo"], e_lo, e_hi, y_hi=data["hi"])
    fs = set_membership(slider_position, sc.theta, t_lo, t_hi, mech.search_box(), cfg.eps_table,
                        callback=callback)
    hlo, hhi, _ = hull_arrays(fs, 2)
    sm_rows = []
    for j, p in enumerate(PARAMS):
        lo, hi = float(hlo[j]), float(hhi[j])
        tol = mech.tolerance_box()[p]
        sm_rows.append({"method": "feasible_set", "parameter": p, "nominal": nom[j],
                        "estimate_lo": lo, "estimate_hi": hi, "midpoint": 0.5 * (lo + hi),
                        "width": hi - lo, "two_dL": 2 * mech.dL,
                        "width_over_2dL": (hi - lo) / (2 * mech.dL),
                        "nominal_inside": bool(lo <= nom[j] <= hi),
                        "nominal_margin": min(nom[j] - lo, hi - nom[j]),
                        "width_below_2dL": bool(hi - lo < 2 * mech.dL),
                        "width_excess": hi - lo - 2 * mech.dL,
                        "tolerance_inside": bool(lo <= tol[0] and tol[1] <= hi)})
    tb = mech.tolerance_box()
    corners = [(a, b) for a in tb["L1"] for b in tb["L2"]]
    fit_points = {m: {"lower": contains(fs, f.lower.x), "upper": contains(fs, f.upper.x)}
                  for m, f in fits.items()}
    return {"data": data, "fits": fits, "rows": rows, "sm_rows": sm_rows, "feasible": fs,
            "fit_points_feasible": fit_points,
            "targets": (t_lo, t_hi),
            "corners_inside": all(contains(fs, c) for c in corners) and fs.status == "complete",
            "nominal_in_set": contains(fs, nom)}


def sensitivity(cfg: Config, sc: Scenario) -> list[dict]:
    """Table 1's claims for a range of tolerances, with the paper's noise and with the same
    draws shifted to zero mean (the part of the failures due to 0.5 rand's mean 0.25)."""
    r = sc.noise.sample(sc.rng("table1"), sc.n)          # the draws of Table 1
    variants = [(sc.noise.short, r)]
    if sc.noise.mean != 0:
        variants.append((f"{sc.noise.short} - {sc.noise.mean:g} (zero mean)", r - sc.noise.mean))
    rows = []
    for dL in cfg.dL_sweep:
        try:
            mech = replace(sc.mechanism, dL=float(dL))
        except ValueError:
            continue
        nom = nominal(mech)
        L1, L2 = mech.intervals(sc.theta.shape)
        X = slider_position(sc.theta, L1, L2)
        for label, rr in variants:
            S = X + rr
            f = interval_fit(slider_position, sc.theta, S.lo, S.hi, nom, "lm")
            for j, p in enumerate(PARAMS):
                row = claim_row("lm", p, nom[j], f.lower.x[j], f.upper.x[j], mech.dL)
                rows.append({"dL": float(dL), "noise": label, **row})
    return rows


def claims_over_seeds(cfg: Config, seeds) -> list[dict]:
    """Table 1's claims for many seeds (the data redrawn, everything else fixed): how often
    each holds, for each method and length."""
    per = {}
    for seed in seeds:
        sc = Scenario(mechanism=cfg.mechanism, n=cfg.n, noise=cfg.noise, seed=int(seed))
        data = sc.interval_data()
        nom = nominal(sc.mechanism)
        for m in METHODS:
            f = interval_fit(slider_position, sc.theta, data["lo"], data["hi"], nom, m)
            for j, p in enumerate(PARAMS):
                per.setdefault((m, p), []).append(
                    claim_row(m, p, nom[j], f.lower.x[j], f.upper.x[j], sc.mechanism.dL))
    rows = []
    for (m, p), rs in per.items():
        margins = np.array([r["nominal_margin"] for r in rs])
        ratios = np.array([r["width_over_2dL"] for r in rs])
        rows.append({"method": m, "parameter": p, "seeds": len(rs),
                     "first_seed": int(seeds[0]), "last_seed": int(seeds[-1]),
                     "nominal_inside_share": float(np.mean([r["nominal_inside"] for r in rs])),
                     "worst_margin": float(margins.min()),
                     "width_below_2dL_share": float(np.mean([r["width_below_2dL"] for r in rs])),
                     "width_over_2dL_min": float(ratios.min()),
                     "width_over_2dL_max": float(ratios.max())})
    return rows


# --- the point data of one manufactured mechanism -----------------------------------------
def point_estimation(cfg: Config, sc: Scenario, callback=None) -> dict:
    mech = sc.mechanism
    nom = nominal(mech)
    d = sc.point_data()
    e_lo, e_hi = sc.noise.bounds
    t_lo, t_hi = measurement_bounds(d["y"], e_lo, e_hi)
    fs = set_membership(slider_position, sc.theta, t_lo, t_hi, mech.search_box(), cfg.eps_point,
                        callback=callback)
    ols = fit(slider_position, sc.theta, d["y"], nom, "lm")
    ci = confidence_interval(slider_position, sc.theta, d["y"], ols)
    il = interval_fit(slider_position, sc.theta, d["y"] - e_hi, d["y"] - e_lo, nom, "lm")
    hlo, hhi, hmid = hull_arrays(fs, 2)
    rows = []
    for j, p in enumerate(PARAMS):
        truth = float(sc.truth[j])
        for name, est, lo, hi in (("OLS (LM), 95% CI", ols.x[j], ci[0][j], ci[1][j]),
                                  ("interval LSQ (paper), midpoint", il.mid[j], il.lo[j],
                                   il.hi[j]),
                                  ("set membership, hull midpoint", hmid[j], hlo[j], hhi[j])):
            rows.append({"parameter": p, "estimator": name, "truth": truth, "estimate": est,
                         "error": est - truth, "lo": lo, "hi": hi, "width": hi - lo,
                         "truth_inside": bool(lo <= truth <= hi)})
    return {"data": d, "targets": (t_lo, t_hi), "feasible": fs, "ols": ols, "ci": ci,
            "ilsq": il, "rows": rows, "truth_in_set": contains(fs, sc.truth)}


# --- Fig. 4: the band of C2 paths and its guaranteed enclosure -----------------------------
def c2_band(cfg: Config, sc: Scenario, dense: int = 720) -> dict:
    mech = sc.mechanism
    M = int(cfg.band_pieces)
    edges = 2.0 * np.pi * np.arange(M + 1) / M
    T = iv.IntervalArray(edges[:-1], edges[1:])
    L1, L2 = mech.intervals((M,))
    bx, by = rod_centre(T, L1, L2)
    e_lo, e_hi = sc.noise.bounds
    half = iv.interval(e_lo, e_hi) / 2            # C2 = (B + C)/2 with C measured: e / 2
    bx = bx + half
    theta = 2.0 * np.pi * np.arange(dense) / dense
    L1d, L2d = mech.intervals((dense,))
    px, py = rod_centre(theta, L1d, L2d)
    px = px + half
    cx, cy = rod_centre.enclose(theta, L1d, L2d, form="combined")
    nx, ny = rod_centre(theta, mech.L1, mech.L2)
    rng = sc.rng("fig4")
    tb = mech.tolerance_box()
    corners = [(a, b) for a in tb["L1"] for b in tb["L2"]]
    k_rand = max(int(cfg.band_samples) - len(corners), 0)
    lengths = np.array(corners + [tuple(v) for v in mech.sample(rng, k_rand)]) \
        if k_rand else np.array(corners[:cfg.band_samples])
    noise = sc.noise.sample(rng, (lengths.shape[0], dense))
    sx = np.empty((lengths.shape[0], dense))
    sy = np.empty_like(sx)
    for i, (l1, l2) in enumerate(lengths):
        x, y = rod_centre(theta, l1, l2)
        sx[i], sy[i] = x + noise[i] / 2, y
    piece = np.clip(np.searchsorted(edges, theta, side="right") - 1, 0, M - 1)
    in_box = ((bx.lo[piece] <= sx) & (sx <= bx.hi[piece]) & (by.lo[piece] <= sy)
              & (sy <= by.hi[piece]))
    in_point = (px.lo <= sx) & (sx <= px.hi) & (py.lo <= sy) & (sy <= py.hi)
    # the exact band (no noise) at each angle, from a grid of lengths incl. the corners
    g1 = np.linspace(*tb["L1"], 11)
    g2 = np.linspace(*tb["L2"], 11)
    G1, G2 = np.meshgrid(g1, g2)
    gx = rod_centre(theta[:, None], G1.ravel()[None, :], G2.ravel()[None, :])[0]
    true_w = gx.max(axis=1) - gx.min(axis=1)
    nat_w = (px.hi - px.lo) - (e_hi - e_lo) / 2
    comb_w = cx.hi - cx.lo
    return {"edges": edges, "box_x": bx, "box_y": by, "theta": theta, "point_x": px,
            "point_y": py, "nominal": (nx, ny), "lengths": lengths, "samples": (sx, sy),
            "inside_boxes": float(in_box.mean()), "inside_point": float(in_point.mean()),
            "guaranteed": sc.noise.guaranteed,
            "width_x_natural": float(nat_w.mean()), "width_x_combined": float(comb_w.mean()),
            "width_x_sampled": float(true_w.mean()),
            "box_width_x": float(np.mean(bx.hi - bx.lo)),
            "box_width_y": float(np.mean(by.hi - by.lo))}


# --- the Monte Carlo MSE study ----------------------------------------------------------
ESTIMATORS = ("ols", "ilsq", "sm")
ESTIMATOR_LABELS = {"ols": "OLS (LM); interval: 95% Wald CI",
                    "ilsq": "interval LSQ (paper); point: midpoint",
                    "sm": "set membership; point: hull midpoint"}
ESTIMATOR_SHORT = {"ols": "OLS", "ilsq": "interval LSQ", "sm": "set membership"}


def mse_noises(cfg: Config) -> dict[str, Noise]:
    return {"uniform": Noise("uniform", 0.5),
            "gaussian": Noise("gaussian", sigma=cfg.gaussian_sigma, k=cfg.gaussian_k)}


def _mse_run(args) -> dict:
    """One Monte Carlo run (both noises, paired: the same true lengths)."""
    seed, i, mech, n, noises, eps = args
    rng = np.random.default_rng(np.random.SeedSequence(int(seed),
                                                       spawn_key=(STREAMS.index("mse"), i)))
    theta = 2.0 * np.pi * np.arange(n) / n
    truth = mech.sample(rng)
    nom = nominal(mech)
    f = slider_position(theta, *truth)
    out = {"truth": truth}
    for name, noise in noises.items():
        e = noise.sample(rng, n)
        y = f + e
        e_lo, e_hi = noise.bounds
        ols = fit(slider_position, theta, y, nom, "lm")
        ci = confidence_interval(slider_position, theta, y, ols)
        il = interval_fit(slider_position, theta, y - e_hi, y - e_lo, nom, "lm")
        t_lo, t_hi = measurement_bounds(y, e_lo, e_hi)
        t0 = time.perf_counter()
        fs = set_membership(slider_position, theta, t_lo, t_hi, mech.search_box(), eps,
                            max_boxes=50_000)
        dt = time.perf_counter() - t0
        hlo, hhi, hmid = hull_arrays(fs, 2)
        out[name] = {"ols": (ols.x, ci[0], ci[1]), "ilsq": (il.mid, il.lo, il.hi),
                     "sm": (hmid, hlo, hhi), "empty": fs.is_empty, "sm_seconds": dt,
                     "truth_in_set": contains(fs, truth),
                     "within_bounds": bool(np.all((e >= e_lo) & (e <= e_hi)))}
    return out


def n_jobs(cfg: Config) -> int:
    if cfg.jobs:
        return cfg.jobs
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, 8))


def mse_study(cfg: Config, progress=None) -> dict:
    noises = mse_noises(cfg)
    args = [(cfg.seed, i, cfg.mechanism, cfg.n, noises, cfg.eps_mse) for i in range(cfg.runs)]
    runs: list = [None] * cfg.runs
    jobs = min(n_jobs(cfg), cfg.runs)
    done = 0
    if jobs > 1:
        import multiprocessing as mp
        ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
        # leaving the block (also on Ctrl-C or SIGTERM) terminates the workers at once
        with _quiet_pool(ctx or mp, jobs) as pool:
            for i, result in pool.imap_unordered(_indexed_mse_run, args):
                runs[i] = result
                done += 1
                if progress:
                    progress(done, cfg.runs)
    else:
        for a in args:
            runs[a[1]] = _mse_run(a)
            done += 1
            if progress:
                progress(done, cfg.runs)
    return summarize_mse(runs, noises) | {"runs": runs, "jobs": jobs, "noises": noises}


def _indexed_mse_run(args) -> tuple[int, dict]:
    return args[1], _mse_run(args)


_PR_SET_PDEATHSIG = 1       # linux/prctl.h
_STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def _quiet_pool(mp, jobs: int):
    """A pool whose workers are born with Ctrl-C and SIGTERM blocked, so that a signal
    arriving before `_worker_init` has installed the workers' own handlers waits for them
    (a forked worker starts with its parent's handlers, which raise `Terminated`)."""
    if not hasattr(signal, "pthread_sigmask"):                  # Windows: no fork either
        return mp.Pool(jobs, initializer=_worker_init, initargs=(os.getpid(), None))
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
    try:
        return mp.Pool(jobs, initializer=_worker_init, initargs=(os.getpid(), mask))
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def _worker_init(parent: int, mask: set | None) -> None:
    """A worker of the MSE study: Ctrl-C is the parent's business (it terminates the
    pool), SIGTERM kills at once, and on Linux the worker dies with its parent, even a
    parent killed with kill -9.  The signals blocked by `_quiet_pool` are let in (the
    parent's `mask`) only once these handlers are in place."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if mask is not None:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    if sys.platform.startswith("linux"):
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:           # the parent died before prctl took effect
        os._exit(1)


def summarize_mse(runs: list, noises: dict) -> dict:
    truth = np.array([r["truth"] for r in runs])
    rows, raw = [], []
    for name in noises:
        empty = np.array([r[name]["empty"] for r in runs])
        within = np.array([r[name]["within_bounds"] for r in runs])
        for est in ESTIMATORS:
            x = np.array([r[name][est][0] for r in runs])
            lo = np.array([r[name][est][1] for r in runs])
            hi = np.array([r[name][est][2] for r in runs])
            err = x - truth
            for j, p in enumerate(PARAMS):
                ok = np.isfinite(err[:, j])
                cov = (lo[:, j] <= truth[:, j]) & (truth[:, j] <= hi[:, j])   # NaN -> False
                rows.append({
                    "noise": name, "estimator": est, "label": ESTIMATOR_LABELS[est],
                    "parameter": p, "runs": len(runs), "valid": int(ok.sum()),
                    "bias": float(err[ok, j].mean()) if ok.any() else math.nan,
                    "mse": float((err[ok, j] ** 2).mean()) if ok.any() else math.nan,
                    "rmse": float(np.sqrt((err[ok, j] ** 2).mean())) if ok.any() else math.nan,
                    "std": float(err[ok, j].std(ddof=1)) if ok.sum() > 1 else math.nan,
                    "mse_se": (float((err[ok, j] ** 2).std(ddof=1) / math.sqrt(ok.sum()))
                               if ok.sum() > 1 else math.nan),
                    "coverage": float(cov.mean()),
                    "coverage_se": float(math.sqrt(cov.mean() * (1 - cov.mean()) / len(runs))),
                    "mean_width": float(np.nanmean(hi[:, j] - lo[:, j])) if ok.any() else
                    math.nan,
                    "empty_sets": int(empty.sum()) if est == "sm" else 0,
                    "runs_within_bounds": int(within.sum())})
        for i, r in enumerate(runs):
            row = {"run": i, "noise": name, "L1_true": truth[i, 0], "L2_true": truth[i, 1],
                   "errors_within_bounds": r[name]["within_bounds"],
                   "set_empty": r[name]["empty"], "truth_in_set": r[name]["truth_in_set"],
                   "sm_seconds": r[name]["sm_seconds"]}
            for est in ESTIMATORS:
                for j, p in enumerate(PARAMS):
                    row[f"{est}_{p}"] = r[name][est][0][j]
                    row[f"{est}_{p}_lo"] = r[name][est][1][j]
                    row[f"{est}_{p}_hi"] = r[name][est][2][j]
            raw.append(row)
    return {"rows": rows, "raw": raw, "truth": truth}


# --- the 4-parameter calibration: offset slider and encoder zero ---------------------------
def calibration(cfg: Config, sc: Scenario, callback=None) -> dict:
    mech = sc.mechanism
    nom = nominal(mech)
    truth4 = np.array([sc.truth[0], sc.truth[1], cfg.calibration_e,
                       math.radians(cfg.calibration_theta0_deg)])
    rng = sc.rng("calibration")
    f = slider_position_offset(sc.theta, *truth4)
    e = sc.noise.sample(rng, sc.n)
    y = f + e
    e_lo, e_hi = sc.noise.bounds
    t_lo, t_hi = measurement_bounds(y, e_lo, e_hi)
    fs2 = set_membership(slider_position, sc.theta, t_lo, t_hi, mech.search_box(), cfg.eps_point)
    ols2 = fit(slider_position, sc.theta, y, nom, "lm")
    resid2 = slider_position(sc.theta, *ols2.x) - y
    box4 = dict(mech.search_box(), e=(-10.0, 10.0), theta0=(-math.pi, math.pi))
    fs4 = set_membership(slider_position_offset, sc.theta, t_lo, t_hi, box4, cfg.eps_calibration,
                         max_boxes=100_000, callback=callback)
    p0 = np.array([mech.L1, mech.L2, 0.0, 0.0])
    ols4 = fit(slider_position_offset, sc.theta, y, p0, "lm")
    il4 = interval_fit(slider_position_offset, sc.theta, y - e_hi, y - e_lo, p0, "lm")
    hlo, hhi, hmid = hull_arrays(fs4, 4)
    rows = []
    for j, p in enumerate(PARAMS4):
        rows.append({"parameter": p, "truth": truth4[j],
                     "ols_2param": ols2.x[j] if j < 2 else math.nan,
                     "ols_4param": ols4.x[j], "ilsq_lo": il4.lo[j], "ilsq_hi": il4.hi[j],
                     "ilsq_truth_inside": bool(il4.lo[j] <= truth4[j] <= il4.hi[j]),
                     "sm_lo": hlo[j], "sm_hi": hhi[j],
                     "sm_truth_inside": bool(hlo[j] <= truth4[j] <= hhi[j])})
    return {"truth": truth4, "y": y, "targets": (t_lo, t_hi), "feasible2": fs2, "ols2": ols2,
            "resid2": resid2, "feasible4": fs4, "ols4": ols4, "ilsq4": il4, "rows": rows,
            "box4": box4, "truth_in_set": contains(fs4, truth4)}


# --- C2 as data: both coordinates of the rod centre against X_C ------------------------
C2_SOURCES = {"x_c": "X_C: slider position", "c2": "C2: rod centre (x_C2, y_C2)"}


def c2_data(sc: Scenario) -> dict[str, np.ndarray]:
    """The rod centre of the manufactured mechanism (lengths ``truth``) measured at the
    angles theta_k, both coordinates with the noise of X_C, drawn independently:
    x_k = x_C2(theta_k; L*) + e_k, y_k = y_C2(theta_k; L*) + e'_k, with

        x_C2 = L1 cos theta + sqrt(L2^2 - (L1 sin theta)^2) / 2,   y_C2 = (L1 / 2) sin theta.
    """
    e = sc.noise.sample(sc.rng("c2"), (2, sc.n))
    fx, fy = rod_centre(sc.theta, *sc.truth)
    return {"x": fx + e[0], "y": fy + e[1], "e_x": e[0], "e_y": e[1]}


def c2_sets(cfg: Config, sc: Scenario, y_xc: np.ndarray) -> dict:
    """The feasible sets of (L1, L2) from the point data y_xc of X_C and from C2's two
    coordinates (:func:`c2_data`), each paved over the a-priori box to eps_point and then
    over its own hull to 1/c2_resolution of it (:func:`progressive_set`), so that both are
    resolved alike and their areas compare."""
    e = sc.noise.bounds
    d = c2_data(sc)
    data = {"x_c": Data({"theta": sc.theta}, y=y_xc, error=e),
            "c2": Data({"theta": sc.theta}, y={"x_C2": d["x"], "y_C2": d["y"]}, error=e)}
    models = {"x_c": slider_position, "c2": rod_centre}
    sets = {k: progressive_set(models[k], data[k], sc.mechanism.search_box(), cfg.eps_point,
                               (cfg.c2_resolution,))[0] for k in models}
    return {"sets": sets, "data": d, "values": {"x_c": sc.n, "c2": 2 * sc.n}}


def c2_row(key: str, fs, values: int, truth: np.ndarray) -> dict:
    """One data source: areas (the volumes of a 2-parameter paving) and hull widths."""
    v = fs.volume()
    lo, hi, _ = hull_arrays(fs, 2)
    row = {"data": key, "label": C2_SOURCES[key], "values": values, "outer_area": v["outer"],
           "inner_area": v["inner"], "boundary_area": v["boundary"],
           "boxes": fs.n_boxes, "status": fs.status, "truth_inside": contains(fs, truth)}
    for j, p in enumerate(PARAMS):
        row |= {f"{p}_lo": lo[j], f"{p}_hi": hi[j], f"{p}_width": hi[j] - lo[j]}
    return row


def _ratio(a: float, b: float) -> float:
    """a / b; inf for b = 0 < a, NaN for 0 / 0 or NaN (an empty set has no width)."""
    if math.isnan(a) or math.isnan(b) or (a == 0 and b == 0):
        return math.nan
    return a / b if b else math.inf


def c2_ratios(rows: list[dict]) -> dict:
    """X_C's area and widths over C2's: > 1 where C2 pins the lengths down better."""
    a, b = rows
    out = {"area_ratio": _ratio(a["outer_area"], b["outer_area"])}
    for p in PARAMS:
        out[f"{p}_width_ratio"] = _ratio(a[f"{p}_width"], b[f"{p}_width"])
    return out


def c2_compare(cfg: Config, sc: Scenario, point: dict) -> dict:
    """Fig. 4's C2 positions as data, against X_C alone: the seed's sets (the X_C data are
    those of the point estimates) and, for c2_seeds seeds, their area and width ratios."""
    main = c2_sets(cfg, sc, point["data"]["y"])
    rows = [c2_row(k, main["sets"][k], main["values"][k], sc.truth) for k in C2_SOURCES]
    ratios = c2_ratios(rows)
    base = rows[0]
    for r in rows:
        r["outer_area_over_xc"] = _ratio(r["outer_area"], base["outer_area"])
        for p in PARAMS:
            r[f"{p}_width_over_xc"] = _ratio(r[f"{p}_width"], base[f"{p}_width"])
    seeds = []
    for seed in range(cfg.seed, cfg.seed + cfg.c2_seeds):
        s2 = Scenario(mechanism=cfg.mechanism, n=cfg.n, noise=cfg.noise, seed=seed)
        got = c2_sets(cfg, s2, s2.point_data()["y"]) if seed != cfg.seed else main
        rs = [c2_row(k, got["sets"][k], got["values"][k], s2.truth) for k in C2_SOURCES]
        seeds.append({"seed": seed, "L1_true": s2.truth[0], "L2_true": s2.truth[1],
                      **{f"{r['data']}_{c}": r[c] for r in rs
                         for c in ("outer_area", "L1_width", "L2_width", "truth_inside")},
                      **c2_ratios(rs)})
    return {"rows": rows, "sets": main["sets"], "data": main["data"], "ratios": ratios,
            "seeds": seeds, "seed_summary": c2_seed_summary(seeds)}


def c2_seed_summary(seeds: list[dict]) -> dict:
    """Medians and ranges of the ratios over the seeds, and how often C2 wins."""
    out = {"seeds": len(seeds), "first_seed": seeds[0]["seed"], "last_seed": seeds[-1]["seed"],
           "truth_inside_all": all(s["x_c_truth_inside"] and s["c2_truth_inside"]
                                   for s in seeds)}
    for key in ("area_ratio", "L1_width_ratio", "L2_width_ratio"):
        v = np.array([s[key] for s in seeds])
        ok = v[~np.isnan(v)]                         # NaN: both sets empty
        out |= {f"{key}_median": float(np.median(ok)) if ok.size else math.nan,
                f"{key}_min": float(ok.min()) if ok.size else math.nan,
                f"{key}_max": float(ok.max()) if ok.size else math.nan,
                f"{key}_c2_better_share": float(np.mean(v > 1))}
    return out


# --- the initial-guess study ------------------------------------------------------------
CLASSES = ("global", "mirror", "other", "no_start", "failed")
CLASS_LABELS = {"global": "converged to the least-squares minimum",
                "mirror": "mirror solution (-L1, theta0 + pi): same motion, negative crank",
                "other": "stopped elsewhere (singular L2 = L1 |sin| edge or local minimum)",
                "no_start": "cannot start: the mechanism does not assemble at the guess",
                "failed": "failed (non-finite result)"}


def _wrap(a):
    """An angle in [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def _close(x: np.ndarray, ref: np.ndarray, scale: np.ndarray) -> bool:
    d = np.abs(x - ref)
    if x.size == 4:                      # theta0 is an angle: compare modulo 2 pi
        d[3] = abs(_wrap(x[3] - ref[3]))
    return bool(np.all(d <= scale))


def _classify(f, ref: np.ndarray, scale: np.ndarray) -> str:
    if not f.started:
        return "no_start"
    if not f.finite:
        return "failed"
    if _close(f.x, ref, scale):
        return "global"
    if ref.size == 4:
        mirror = ref.copy()
        mirror[0], mirror[3] = -ref[0], ref[3] + math.pi
        if _close(f.x, mirror, scale):
            return "mirror"
    return "other"


def initial_guess(cfg: Config, sc: Scenario, point: dict, calib: dict, progress=None) -> dict:
    mech = sc.mechanism
    box = mech.search_box()
    y = point["data"]["y"]
    ref = point["ols"].x
    g1 = np.linspace(*box["L1"], cfg.grid2)
    g2 = np.linspace(*box["L2"], cfg.grid2)
    cls2 = np.empty((cfg.grid2, cfg.grid2), dtype=object)
    rows = []
    tol2 = np.array([1e-3, 1e-3])
    total = cfg.grid2 ** 2 + cfg.grid4 ** 2
    done = 0
    for i, b in enumerate(g2):
        for j, a in enumerate(g1):
            f = fit(slider_position, sc.theta, y, [a, b], "lm")
            c = _classify(f, ref, tol2)
            cls2[i, j] = c
            rows.append({"problem": "2 parameters", "L1_0": a, "L2_0": b, "e_0": 0.0,
                         "theta0_0": 0.0, "class": c, "L1": f.x[0], "L2": f.x[1],
                         "e": math.nan, "theta0": math.nan, "cost": f.cost, "nfev": f.nfev})
            done += 1
        if progress:
            progress(done, total)
    y4 = calib["y"]
    ref4 = calib["ols4"].x
    gL = np.linspace(*box["L1"], cfg.grid4)
    gT = np.linspace(-180.0, 180.0, cfg.grid4)
    cls4 = np.empty((cfg.grid4, cfg.grid4), dtype=object)
    tol4 = np.array([1e-3, 1e-3, 1e-3, 1e-5])
    for i, t in enumerate(gT):
        for j, a in enumerate(gL):
            p0 = [a, mech.L2, 0.0, math.radians(t)]
            f = fit(slider_position_offset, sc.theta, y4, p0, "lm")
            c = _classify(f, ref4, tol4)
            cls4[i, j] = c
            rows.append({"problem": "4 parameters", "L1_0": a, "L2_0": mech.L2, "e_0": 0.0,
                         "theta0_0": math.radians(t), "class": c, "L1": f.x[0], "L2": f.x[1],
                         "e": f.x[2], "theta0": f.x[3], "cost": f.cost, "nfev": f.nfev})
            done += 1
        if progress:
            progress(done, total)
    summary = []
    for name, cls in (("2 parameters (L1, L2)", cls2), ("4 parameters (L1, L2, e, theta0)", cls4)):
        flat = list(cls.ravel())
        started = [c for c in flat if c != "no_start"]
        row = {"problem": name, "guesses": len(flat)}
        for c in CLASSES:
            row[c] = flat.count(c)
        row["global_share"] = flat.count("global") / len(flat)
        row["global_share_of_started"] = (started.count("global") / len(started)
                                          if started else math.nan)
        summary.append(row)
    return {"g1": g1, "g2": g2, "cls2": cls2, "gL": gL, "gT": gT, "cls4": cls4, "rows": rows,
            "summary": summary, "ref2": ref, "ref4": ref4}
