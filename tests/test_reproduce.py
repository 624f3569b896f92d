"""boundfit reproduce: the real command (--quick), and its numbers checked independently.

* the command runs as a subprocess (python -m boundfit.cli), fast, with progress on stderr,
  and writes every file atomically (no temporary files left);
* Table 1 is recomputed from data.csv with scipy's least_squares and finite-difference
  Jacobians (not boundfit's) and agrees with table1.csv; the data themselves are recomputed
  from the seed; the claims columns follow from the numbers;
* the feasible set of the paper's interval data contains the whole tolerance box, and the
  true lengths lie in the feasible-set hull of point data for several seeds;
* Fig. 4's boxes contain C2 paths simulated here with numpy;
* the MSE table follows from the per-run CSV;
* figures are real PNGs of sensible size, not blank; report.md shows every figure and
  names the command and seed;
* bad arguments give one line on stderr and exit status 2.
"""

from __future__ import annotations

import json
import math
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares

from boundfit.cli import main
from boundfit.models import x_c
from boundfit.reproduce import Config, Noise, Scenario
from boundfit.reproduce import methods as M
from boundfit.reproduce import studies as S
from boundfit.reproduce.result_files import read_csv

SEED = 3
FIGURES = ["fig3a_mechanism.png", "fig3b_c2_path.png", "fig3c_slider_position.png",
           "fig4_c2_band.png", "fig_table1_feasible.png", "fig_table1_sensitivity.png",
           "fig_calibration.png", "fig_initial_guess.png", "fig_mse.png", "fig_c2_vs_xc.png",
           "fig_arm_calibration.png"]
TABLES = ["table1.csv", "table1.md", "table1_sensitivity.csv", "table1_sensitivity.md",
          "point_estimates.csv", "point_estimates.md", "calibration.csv", "calibration.md",
          "initial_guess.csv", "initial_guess.md", "initial_guess_summary.csv", "mse.csv",
          "mse.md", "mse_runs.csv", "data.csv", "fig4_enclosure.csv", "table1_seeds.csv",
          "table1_seeds.md", "c2_vs_xc.csv", "c2_vs_xc.md", "c2_seeds.csv", "arm_calibration.csv",
          "arm_calibration.md", "arm_prediction.csv", "arm_prediction.md", "arm_data.csv"]


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro") / "nested" / "results"       # created by the command
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "boundfit.cli", "reproduce", "--out", str(out),
                           "--quick", "--seed", str(SEED)], capture_output=True, text=True,
                          timeout=300)
    seconds = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr[-3000:]
    return {"out": out, "proc": proc, "seconds": seconds,
            "summary": json.loads((out / "summary.json").read_text())}


def floats(rows, key):
    return np.array([float(r[key]) for r in rows])


# --- the command --------------------------------------------------------------------------
def test_quick_command_runs_fast_with_progress(quick):
    # a few seconds on an idle machine; generous here for loaded CI machines
    assert quick["seconds"] < 90, quick["seconds"]
    err = quick["proc"].stderr
    assert "(1/7)" in err and "(7/7)" in err and "done in" in err
    assert "(6/7) MSE study" in err            # tests/test_faults.py waits for this line
    assert "C2 against X_C" in err and "3R arm" in err
    assert "Traceback" not in err and "Warning" not in err
    assert "report.md" in quick["proc"].stdout


def test_every_file_is_written_and_nothing_temporary_left(quick):
    out = quick["out"]
    names = {p.name for p in out.iterdir()}
    for name in FIGURES + TABLES + ["report.md", "summary.json", "feasible_interval_data.npz",
                                    "feasible_point_data.npz", "feasible_arm.npz"]:
        assert name in names, name
        assert (out / name).stat().st_size > 0, name
    assert not [n for n in names if n.endswith(".tmp") or n.startswith(".")]
    assert set(quick["summary"]["files"]) == names


def png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


@pytest.mark.parametrize("name", FIGURES)
def test_figures_are_real_non_blank_pngs(quick, name):
    path = quick["out"] / name
    w, h = png_size(path)
    assert 500 <= w <= 2500 and 300 <= h <= 1600, (w, h)
    assert path.stat().st_size > 20_000
    import matplotlib.image as mpimg
    img = mpimg.imread(path)[..., :3]
    assert img.std() > 0.05                          # not a blank canvas
    assert (img.reshape(-1, 3).round(2) != 1.0).any(axis=1).mean() > 0.05   # ink


def test_report_shows_every_figure_and_table_and_the_command(quick):
    text = (quick["out"] / "report.md").read_text()
    for name in FIGURES:
        assert f"]({name})" in text, name
    for name in TABLES:
        assert name in text, name
    cmd = quick["summary"]["command"]
    assert cmd.startswith("boundfit reproduce --out ") and f"--seed {SEED}" in cmd
    assert "--quick" in cmd and cmd in text and f"seed **{SEED}**" in text
    assert "Claim 1" in text and "Claim 2" in text
    # every figure and table comes with interpretation lines (no empty sections)
    sections = text.split("\n## ")[1:]
    assert all(len(s.strip().splitlines()) >= 4 for s in sections)


# --- Table 1, recomputed independently --------------------------------------------------
def test_data_recomputed_from_the_seed(quick):
    rows = read_csv(quick["out"] / "data.csv")
    sc = Scenario(n=24, seed=SEED)
    d = sc.interval_data()
    assert np.array_equal(floats(rows, "theta"), sc.theta)
    assert np.array_equal(floats(rows, "lower_data"), d["lo"])
    assert np.array_equal(floats(rows, "upper_data"), d["hi"])
    r = floats(rows, "r")
    assert np.all((r >= 0) & (r <= 0.5))
    # the interval data bracket every mechanism in tolerance (plus its noise draw)
    th = floats(rows, "theta")
    for a in (49.5, 50.0, 50.5):
        for b in (149.5, 150.0, 150.5):
            f = a * np.cos(th) + np.sqrt(b**2 - (a * np.sin(th))**2) + r
            assert np.all(floats(rows, "lower_data") <= f + 1e-9)
            assert np.all(f <= floats(rows, "upper_data") + 1e-9)


def test_table1_recomputed_independently(quick):
    data = read_csv(quick["out"] / "data.csv")
    th = floats(data, "theta")
    table = read_csv(quick["out"] / "table1.csv")
    nominal = {"L1": 50.0, "L2": 150.0}

    def f(p, y):
        return p[0] * np.cos(th) + np.sqrt(p[1]**2 - (p[0] * np.sin(th))**2) - y

    for method in ("lm", "trf"):
        lo_fit = least_squares(f, [50.0, 150.0], args=(floats(data, "lower_data"),),
                               method=method, xtol=1e-12, ftol=1e-12, gtol=1e-12).x
        hi_fit = least_squares(f, [50.0, 150.0], args=(floats(data, "upper_data"),),
                               method=method, xtol=1e-12, ftol=1e-12, gtol=1e-12).x
        for j, p in enumerate(("L1", "L2")):
            row = next(r for r in table if r["method"] == method and r["parameter"] == p)
            assert float(row["fit_lower_data"]) == pytest.approx(lo_fit[j], abs=1e-5)
            assert float(row["fit_upper_data"]) == pytest.approx(hi_fit[j], abs=1e-5)
            lo, hi = min(lo_fit[j], hi_fit[j]), max(lo_fit[j], hi_fit[j])
            assert float(row["estimate_lo"]) == pytest.approx(lo, abs=1e-5)
            assert float(row["estimate_hi"]) == pytest.approx(hi, abs=1e-5)
            # the claims columns follow from the numbers
            nom = nominal[p]
            assert float(row["nominal"]) == nom and float(row["two_dL"]) == 1.0
            assert row["nominal_inside"] == ("true" if lo <= nom <= hi else "false")
            assert row["width_below_2dL"] == ("true" if hi - lo < 1.0 else "false")
            assert float(row["width_excess"]) == pytest.approx(hi - lo - 1.0, abs=1e-5)
            assert float(row["nominal_margin"]) == pytest.approx(min(nom - lo, hi - nom),
                                                                 abs=1e-5)
    # the paper's widths: [L2] is about 3.6 dL wide (the claim width < 2 dL fails for L2)
    l2 = next(r for r in table if r["method"] == "lm" and r["parameter"] == "L2")
    assert 1.5 < float(l2["width_over_2dL"]) < 2.1
    summary = quick["summary"]
    assert summary["claims_hold"]["width_below_2dL"] is False


def test_claims_over_seeds_recomputed(quick):
    rows = read_csv(quick["out"] / "table1_seeds.csv")
    inside = {"L1": [], "L2": []}
    for seed in range(SEED, SEED + 10):
        d = Scenario(n=24, seed=seed).interval_data()
        th = Scenario(n=24, seed=seed).theta
        fits = [least_squares(lambda p, y=y, th=th: p[0] * np.cos(th) + np.sqrt(
            p[1]**2 - (p[0] * np.sin(th))**2) - y, [50.0, 150.0], method="lm").x
            for y in (d["lo"], d["hi"])]
        for j, p in enumerate(("L1", "L2")):
            lo, hi = sorted((fits[0][j], fits[1][j]))
            inside[p].append(lo <= (50.0, 150.0)[j] <= hi)
    for p in ("L1", "L2"):
        row = next(r for r in rows if r["method"] == "lm" and r["parameter"] == p)
        assert int(row["seeds"]) == 10 and int(row["first_seed"]) == SEED
        assert float(row["nominal_inside_share"]) == pytest.approx(np.mean(inside[p]))


def test_table1_in_process_is_identical_to_the_command(quick):
    """Determinism: the same seed gives the same Table 1 to the last bit."""
    cfg = Config.quick().with_options(seed=SEED)
    t1 = S.table1(cfg, S.scenario(cfg))
    table = read_csv(quick["out"] / "table1.csv")
    for r in t1["rows"]:
        row = next(x for x in table if x["method"] == r["method"]
                   and x["parameter"] == r["parameter"])
        assert float(row["estimate_lo"]) == r["estimate_lo"]
        assert float(row["estimate_hi"]) == r["estimate_hi"]
    other = S.scenario(cfg.with_options(seed=SEED + 1)).interval_data()
    assert not np.array_equal(other["lo"], t1["data"]["lo"])


def test_feasible_set_of_the_interval_data_contains_the_tolerance_box(quick):
    table = read_csv(quick["out"] / "table1.csv")
    fi = quick["summary"]["feasible_interval_data"]
    assert fi["status"] == "complete" and fi["tolerance_box_inside"] and fi["nominal_inside"]
    for p, (lo, hi) in (("L1", (49.5, 50.5)), ("L2", (149.5, 150.5))):
        row = next(r for r in table if r["method"] == "feasible_set" and r["parameter"] == p)
        assert float(row["estimate_lo"]) <= lo and hi <= float(row["estimate_hi"])
        assert float(row["estimate_hi"]) - float(row["estimate_lo"]) < 4.0
    from boundfit import FeasibleSet
    fs = FeasibleSet.load(quick["out"] / "feasible_interval_data.npz")
    assert fs.hull()["L1"][0] == pytest.approx(float(next(
        r for r in table if r["method"] == "feasible_set" and r["parameter"] == "L1")
        ["estimate_lo"]))


@pytest.mark.parametrize("seed", [0, 1, 2, 5, 11])
def test_true_lengths_inside_the_feasible_set_hull(seed):
    sc = Scenario(n=24, seed=seed)
    d = sc.point_data()
    lo, hi = M.measurement_bounds(d["y"], *sc.noise.bounds)
    fs = M.set_membership(x_c, sc.theta, lo, hi, sc.mechanism.search_box(), eps=0.02)
    h = fs.hull()
    assert fs.status == "complete"
    for j, p in enumerate(("L1", "L2")):
        assert h[p][0] <= sc.truth[j] <= h[p][1]
        assert h[p][1] - h[p][0] < 0.5                  # and it is informative
    assert M.contains(fs, sc.truth)
    assert np.all(np.abs(sc.truth - [50, 150]) <= 0.5)   # truth drawn in tolerance


def test_gaussian_noise_option():
    sc = Scenario(n=24, seed=4, noise=Noise("gaussian"))
    assert sc.noise.bounds == pytest.approx((-0.433, 0.433), abs=1e-3)
    assert not sc.noise.guaranteed and sc.noise.mean == 0
    e = sc.noise.sample(np.random.default_rng(0), 100_000)
    assert abs(e.mean()) < 0.003 and e.std() == pytest.approx(0.5 / math.sqrt(12), rel=0.02)
    u = Noise().sample(np.random.default_rng(0), 100_000)
    assert u.min() >= 0 and u.max() <= 0.5 and u.mean() == pytest.approx(0.25, abs=0.003)
    with pytest.raises(ValueError):
        Noise("cauchy")


# --- Fig. 4 ------------------------------------------------------------------------------
def test_fig4_boxes_contain_independently_simulated_paths(quick):
    rows = read_csv(quick["out"] / "fig4_enclosure.csv")
    t_lo, t_hi = floats(rows, "theta_lo"), floats(rows, "theta_hi")
    x_lo, x_hi, y_lo, y_hi = (floats(rows, k) for k in ("x_lo", "x_hi", "y_lo", "y_hi"))
    assert t_lo[0] == 0.0 and t_hi[-1] == pytest.approx(2 * np.pi)
    assert np.all(t_hi[:-1] == t_lo[1:])
    rng = np.random.default_rng(99)
    th = rng.uniform(0, 2 * np.pi, 4000)
    k = np.clip(np.searchsorted(t_lo, th, side="right") - 1, 0, len(rows) - 1)
    for _ in range(20):
        l1, l2 = rng.uniform(49.5, 50.5), rng.uniform(149.5, 150.5)
        e = rng.uniform(0, 0.5, th.size)
        xb, yb = l1 * np.cos(th), l1 * np.sin(th)
        xc = xb + np.sqrt(l2**2 - yb**2) + e
        x2, y2 = (xb + xc) / 2, yb / 2
        assert np.all((x_lo[k] <= x2) & (x2 <= x_hi[k]) & (y_lo[k] <= y2) & (y2 <= y_hi[k]))
    assert quick["summary"]["fig4"]["inside_boxes"] == 1.0
    # boxes are not absurdly large: a few mm at most at 90 pieces
    assert np.max(x_hi - x_lo) < 6 and np.max(y_hi - y_lo) < 3


# --- the MSE study ------------------------------------------------------------------------
def test_mse_table_follows_from_the_runs(quick):
    runs = read_csv(quick["out"] / "mse_runs.csv")
    table = read_csv(quick["out"] / "mse.csv")
    assert len(runs) == 2 * 6
    for r in table:
        sel = [x for x in runs if x["noise"] == r["noise"]]
        est, p = r["estimator"], r["parameter"]
        err = floats(sel, f"{est}_{p}") - floats(sel, f"{p}_true")
        assert float(r["bias"]) == pytest.approx(err.mean(), abs=1e-12)
        assert float(r["mse"]) == pytest.approx((err**2).mean(), rel=1e-9)
        inside = ((floats(sel, f"{est}_{p}_lo") <= floats(sel, f"{p}_true"))
                  & (floats(sel, f"{p}_true") <= floats(sel, f"{est}_{p}_hi")))
        assert float(r["coverage"]) == pytest.approx(inside.mean())
    sm_uniform = [r for r in table if r["noise"] == "uniform" and r["estimator"] == "sm"]
    assert all(float(r["coverage"]) == 1.0 for r in sm_uniform)     # guaranteed
    ols_l2 = next(r for r in table if r["noise"] == "uniform" and r["estimator"] == "ols"
                  and r["parameter"] == "L2")
    assert 0.15 < float(ols_l2["bias"]) < 0.35                     # the noise mean, 0.25


def test_mse_study_is_independent_of_the_number_of_workers():
    cfg = Config.quick().with_options(seed=5, runs=3)
    a = S.mse_study(cfg.with_options(jobs=1))
    b = S.mse_study(cfg.with_options(jobs=2))
    for ra, rb in zip(a["rows"], b["rows"]):
        assert ra["mse"] == rb["mse"] and ra["coverage"] == rb["coverage"]


# --- the other studies --------------------------------------------------------------------
def test_calibration_and_initial_guess_outputs(quick):
    cal = read_csv(quick["out"] / "calibration.csv")
    assert [r["parameter"] for r in cal] == ["L1", "L2", "e", "theta0"]
    assert all(r["sm_truth_inside"] == "true" for r in cal)
    assert quick["summary"]["calibration"]["truth_inside"]
    summ = read_csv(quick["out"] / "initial_guess_summary.csv")
    for r in summ:
        counts = sum(int(r[c]) for c in S.CLASSES)
        assert counts == int(r["guesses"])
    two = summ[0]
    assert int(two["no_start"]) > 0 and int(two["global"]) > 0
    runs = read_csv(quick["out"] / "initial_guess.csv")
    for r in runs:
        if r["problem"] == "2 parameters" and r["class"] == "no_start":
            assert float(r["L2_0"]) < float(r["L1_0"])       # cannot assemble at theta = 90


# --- C2 as data, against X_C ------------------------------------------------------------
def _feasible_share(pts, theta, targets):
    """Share of the points (L1, L2) whose model values lie in every target [y - 0.5, y]
    (numpy, independent of boundfit): targets name -> (model values function, y)."""
    ok = np.ones(len(pts), dtype=bool)
    for f, y in targets:
        v = f(pts[:, :1], pts[:, 1:], theta[None, :])
        ok &= np.all((y - 0.5 <= v) & (v <= y), axis=1)
    return ok.mean()


def test_c2_and_xc_sets_contain_the_truth_and_their_areas_are_right(quick):
    """Both sets contain the true lengths; the area of each, estimated by Monte Carlo over
    its hull with numpy's own constraint test, lies between its inner and outer areas (so
    the paving is not larger than needed), and the table's ratios follow from its areas."""
    rows = {r["data"]: r for r in read_csv(quick["out"] / "c2_vs_xc.csv")}
    data = read_csv(quick["out"] / "data.csv")
    th = floats(data, "theta")
    truth = quick["summary"]["truth"]
    def xc(a, b, t):
        return a * np.cos(t) + np.sqrt(b**2 - (a * np.sin(t))**2)
    def x2(a, b, t):
        return a * np.cos(t) + 0.5 * np.sqrt(b**2 - (a * np.sin(t))**2)
    def y2(a, b, t):
        return 0.5 * a * np.sin(t) + 0 * b
    targets = {"x_c": [(xc, floats(data, "y_point"))],
               "c2": [(x2, floats(data, "x_C2_point")), (y2, floats(data, "y_C2_point"))]}
    rng = np.random.default_rng(7)
    for key, r in rows.items():
        assert r["truth_inside"] == "true" and r["status"] == "complete"
        for p in ("L1", "L2"):
            assert float(r[f"{p}_lo"]) <= truth[p] <= float(r[f"{p}_hi"])
        lo = np.array([float(r["L1_lo"]), float(r["L2_lo"])])
        hi = np.array([float(r["L1_hi"]), float(r["L2_hi"])])
        pts = lo + (hi - lo) * rng.random((20_000, 2))
        share = _feasible_share(pts, th, targets[key])
        area = share * np.prod(hi - lo)
        se = np.sqrt(share * (1 - share) / len(pts)) * np.prod(hi - lo)
        inner, outer = float(r["inner_area"]), float(r["outer_area"])
        assert inner - 4 * se <= area <= outer + 4 * se, (key, inner, area, outer)
        assert (outer - inner) / outer < 0.35           # resolved: the boundary is thin
        assert float(r["outer_area"]) == pytest.approx(
            float(r["inner_area"]) + float(r["boundary_area"]), rel=1e-12)
    ratio = float(rows["x_c"]["outer_area"]) / float(rows["c2"]["outer_area"])
    assert float(rows["c2"]["outer_area_over_xc"]) == pytest.approx(1 / ratio)
    summ = quick["summary"]["c2_vs_xc"]
    assert summ["ratios"]["area_ratio"] == pytest.approx(ratio)
    assert summ["truth_inside"] and summ["seeds"]["truth_inside_all"]
    for p in ("L1", "L2"):
        assert summ["ratios"][f"{p}_width_ratio"] == pytest.approx(
            float(rows["x_c"][f"{p}_width"]) / float(rows["c2"][f"{p}_width"]))


def test_c2_data_and_seed_table(quick):
    data = read_csv(quick["out"] / "data.csv")
    th = floats(data, "theta")
    t = quick["summary"]["truth"]
    a, b = t["L1"], t["L2"]
    ex = floats(data, "x_C2_point") - (a * np.cos(th) + 0.5 * np.sqrt(b**2 - (a * np.sin(th))**2))
    ey = floats(data, "y_C2_point") - 0.5 * a * np.sin(th)
    assert np.allclose(ex, floats(data, "e_x_C2"), atol=1e-9)
    assert np.allclose(ey, floats(data, "e_y_C2"), atol=1e-9)
    for e in (ex, ey):
        assert np.all((e >= -1e-9) & (e <= 0.5 + 1e-9))    # the noise model of X_C
    seeds = read_csv(quick["out"] / "c2_seeds.csv")
    assert [int(r["seed"]) for r in seeds] == list(range(SEED, SEED + 6))
    assert all(r["x_c_truth_inside"] == "true" and r["c2_truth_inside"] == "true" for r in seeds)
    first = seeds[0]
    rows = {r["data"]: r for r in read_csv(quick["out"] / "c2_vs_xc.csv")}
    assert float(first["area_ratio"]) == pytest.approx(
        float(rows["x_c"]["outer_area"]) / float(rows["c2"]["outer_area"]))
    med = np.median(floats(seeds, "area_ratio"))
    assert quick["summary"]["c2_vs_xc"]["seeds"]["area_ratio_median"] == pytest.approx(med)


# --- the 3R arm ---------------------------------------------------------------------------
def _arm_xy(q, L, d):
    """(M, 2) end effector of the 3R arm in numpy: a_i = cumsum(q)_i + cumsum(d)_i."""
    a = np.cumsum(q, axis=-1) + np.cumsum(d, axis=-1)
    return np.stack([(L * np.cos(a)).sum(-1), (L * np.sin(a)).sum(-1)], -1)


def _arm_truth(quick):
    rows = read_csv(quick["out"] / "arm_calibration.csv")
    p = {r["parameter"]: float(r["truth"]) for r in rows}
    return rows, np.array([p["L1"], p["L2"], p["L3"]]), np.array([p["d1"], p["d2"], p["d3"]])


def test_arm_truth_inside_the_guaranteed_set(quick):
    rows, L, d = _arm_truth(quick)
    data = read_csv(quick["out"] / "arm_data.csv")
    q = np.column_stack([floats(data, k) for k in ("q1", "q2", "q3")])
    y = np.column_stack([floats(data, "x_measured"), floats(data, "y_measured")])
    E = quick["summary"]["arm_calibration"]["setup"]["tracker_bound_mm"]
    assert len(data) == 20 and E == 0.05
    assert np.all(np.abs(y - _arm_xy(q, L, d)) <= E)         # the data honour the bound
    assert all(r["sm_truth_inside"] == "true" for r in rows)
    assert quick["summary"]["arm_calibration"]["truth_inside"]
    from boundfit import FeasibleSet
    fs = FeasibleSet.load(quick["out"] / "feasible_arm.npz")
    assert fs.params == ("L1", "L2", "L3", "d1", "d2", "d3") and fs.status == "complete"
    p = np.r_[L, d]
    o = fs.outer
    assert np.any(np.all((o[:, :, 0] <= p) & (p <= o[:, :, 1]), axis=1))
    # the hull in the table is the paving's, and it is informative (well inside the prior)
    h = fs.hull()
    for r in rows:
        assert float(r["sm_lo"]) == h[r["parameter"]][0]
        assert float(r["sm_width"]) < 0.5 * (float(r["prior_hi"]) - float(r["prior_lo"]))


def test_arm_prediction_band_holds_the_true_positions(quick):
    _, L, d = _arm_truth(quick)
    pred = read_csv(quick["out"] / "arm_prediction.csv")
    assert len(pred) == 2 * 5
    from boundfit import FeasibleSet
    fs = FeasibleSet.load(quick["out"] / "feasible_arm.npz")
    rng = np.random.default_rng(3)
    o = fs.outer
    pts = o[:, :, 0] + (o[:, :, 1] - o[:, :, 0]) * rng.random(o.shape[:2])   # one per box
    for k in range(5):
        rs = [r for r in pred if int(r["pose"]) == k]
        q = np.radians([float(rs[0][f"q{i}_deg"]) for i in (1, 2, 3)])
        true = _arm_xy(q[None, :], L, d)[0]
        inside = _arm_xy(q[None, :], pts[:, :3], pts[:, 3:])    # a point of every box
        for j, r in enumerate(rs):
            lo, hi = float(r["sm_lo"]), float(r["sm_hi"])
            assert r["output"] == "xy"[j] and float(r["truth"]) == pytest.approx(true[j], abs=1e-9)
            assert lo <= true[j] <= hi and r["sm_truth_inside"] == "true"
            assert np.all((lo <= inside[:, j]) & (inside[:, j] <= hi))
            assert float(r["prior_lo"]) <= lo and hi <= float(r["prior_hi"])
            assert float(r["lsq_lo"]) < float(r["lsq_hi"])
    s = quick["summary"]["arm_calibration"]["prediction"]
    assert s["sm_truth_inside"] == s["values"] == 10


def test_arm_least_squares_recomputed(quick):
    """OLS and its linearized 95 % intervals, recomputed with scipy's finite differences."""
    from scipy import stats
    rows, L, d = _arm_truth(quick)
    data = read_csv(quick["out"] / "arm_data.csv")
    q = np.column_stack([floats(data, k) for k in ("q1", "q2", "q3")])
    y = np.column_stack([floats(data, "x_measured"), floats(data, "y_measured")])

    def res(p):
        return (_arm_xy(q, p[:3], p[3:]) - y).T.ravel()
    r = least_squares(res, [300, 250, 150, 0, 0, 0], method="lm", xtol=1e-12, ftol=1e-12)
    J = r.jac
    dof = 2 * len(data) - 6
    cov = (r.fun @ r.fun / dof) * np.linalg.inv(J.T @ J)
    half = stats.t.ppf(0.975, dof) * np.sqrt(np.diag(cov))
    for j, row in enumerate(rows):
        assert float(row["lsq"]) == pytest.approx(r.x[j], abs=1e-6)
        assert float(row["lsq_width"]) == pytest.approx(2 * half[j], rel=1e-3)
        inside = abs(r.x[j] - float(row["truth"])) <= half[j]
        assert row["lsq_truth_inside"] == ("true" if inside else "false")
        assert float(row["width_ratio"]) == pytest.approx(
            float(row["sm_width"]) / float(row["lsq_width"]))
    delta = r.x - np.r_[L, d]
    d2 = delta @ np.linalg.solve(cov, delta)
    ls = quick["summary"]["arm_calibration"]["lsq"]
    assert ls["truth_d2"] == pytest.approx(d2, rel=1e-3)
    assert ls["truth_in_region"] == bool(d2 <= 6 * stats.f.ppf(0.95, 6, dof))


def test_report_has_the_new_sections(quick):
    text = (quick["out"] / "report.md").read_text()
    assert "## L1, L2 from the rod centre C2" in text
    assert "## Calibration of a 3R planar arm" in text
    c2 = quick["summary"]["c2_vs_xc"]["ratios"]
    assert f"the area ratio X_C / C2 is {c2['area_ratio']:.3g}" in text
    arm = quick["summary"]["arm_calibration"]
    assert "linearized" in text and "contains the true parameters" in text
    assert f"{arm['prediction']['sm_mean_width']:.3f} mm wide on average" in text


# --- the command line ---------------------------------------------------------------------
@pytest.mark.parametrize("argv", [
    ["reproduce", "--out", "x", "--n", "2"],
    ["reproduce", "--out", "x", "--n", "abc"],
    ["reproduce", "--out", "x", "--runs", "0"],
    ["reproduce", "--out", "x", "--seed", "-1"],
    ["reproduce", "--out", "x", "--noise", "cauchy"],
    ["reproduce", "--quick"],
    ["reproduce", "--out", "x", "--bogus"],
    ["nonsense"],
])
def test_bad_arguments_exit_2_with_one_line(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "error" in err, err
    assert not (tmp_path / "x").exists()


def test_out_that_is_a_file_is_refused(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    assert main(["reproduce", "--out", str(f), "--quick"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "not a folder" in err


def test_bad_argument_through_the_real_command():
    proc = subprocess.run([sys.executable, "-m", "boundfit.cli", "reproduce", "--out", "x",
                           "--n", "1"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1
    assert "argument --n: must be an integer between 8 and" in proc.stderr


def test_help_and_demo(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "examples:" in out and "--quick" in out and "--seed" in out and "--runs" in out
    assert main(["demo"]) == 0
    assert "Example 3.1" in capsys.readouterr().out


def test_config_validation():
    with pytest.raises(ValueError):
        Config().with_options(n=3)
    with pytest.raises(ValueError):
        Config().with_options(runs=True)
    cfg = Config.quick().with_options(seed=9, n=30)
    assert cfg.command("out dir") == ("boundfit reproduce --out 'out dir' --quick --seed 9 "
                                      "--n 30 --runs 6")
