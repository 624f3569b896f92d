"""``boundfit reproduce``: run every study, write every figure, table and the report."""

from __future__ import annotations

import math
import platform
import time
from pathlib import Path
from typing import TextIO

import numpy as np

from .._metadata import installed_version
from ..io.output_set import OutputSet, atomic_write
from . import armcal as A
from . import figures as F
from . import studies as S
from .config import Config
from ..io.progress import Progress
from .result_files import md_table, save_figure, write_csv, write_json
from .report import write_report

TABLE1_COLUMNS = ["method", "parameter", "nominal", "fit_lower_data", "fit_upper_data",
                  "estimate_lo", "estimate_hi", "midpoint", "width", "two_dL", "width_over_2dL",
                  "nominal_inside", "nominal_margin", "width_below_2dL", "width_excess"]
MSE_COLUMNS = ["noise", "estimator", "parameter", "runs", "valid", "bias", "mse", "mse_se", "rmse",
               "std", "coverage", "coverage_se", "mean_width", "empty_sets", "runs_within_bounds",
               "label"]
C2_COLUMNS = ["data", "label", "values", "outer_area", "inner_area", "boundary_area",
              "L1_lo", "L1_hi", "L1_width", "L2_lo", "L2_hi", "L2_width", "outer_area_over_xc",
              "L1_width_over_xc", "L2_width_over_xc", "truth_inside", "boxes", "status"]
ARM_PREDICTION_COLUMNS = ["pose", "q1_deg", "q2_deg", "q3_deg", "output", "truth", "prior_lo",
                          "prior_hi", "prior_width", "sm_lo", "sm_hi", "sm_width", "sm_inner_lo",
                          "sm_inner_hi", "sm_truth_inside", "lsq", "lsq_lo", "lsq_hi",
                          "lsq_width", "lsq_truth_inside"]
STEPS = 7


def run(cfg: Config, out, stream: TextIO | None = None, progress: bool = True,
        force: bool = False) -> dict:
    """Run the whole reproduction into the folder ``out``; returns the summary (also
    written as summary.json). The folder gets the whole set of files at once when the run
    ends well and stays as it was otherwise (see :class:`boundfit.io.output_set.OutputSet`);
    :class:`boundfit.io.output_set.OutputError` before any work if it cannot be used."""
    with OutputSet(out, force=force) as staging:
        summary = _run_into(cfg, Path(out), staging, stream, progress)
    return summary


def _run_into(cfg: Config, final: Path, out: Path, stream: TextIO | None,
              progress: bool) -> dict:
    """The whole reproduction, written into the folder ``out`` (which becomes ``final``)."""
    run = _Run(cfg, out, Progress("reproduce", stream, enabled=progress, total_steps=STEPS))
    with run.P.step("Fig. 3: the mechanism, the path of C2, X_C(θ)"):
        run.fig3()
    with run.P.step("Fig. 4: band of C2 paths and its interval enclosure"):
        band = run.fig4()
    with run.P.step("Table 1: interval least squares (lm, trf), the feasible sets, C2 against X_C"):
        t1, sens, seeds, point, c2 = run.table1()
    with run.P.step("calibration: slider offset e and θ0 (4 parameters); 3R arm (6 parameters)"):
        cal, arm, arm_seconds = run.calibration()
    with run.P.step("initial-guess study (Levenberg-Marquardt from a grid of guesses)"):
        ig = run.initial_guess(point, cal)
    with run.P.step(f"MSE study ({cfg.runs} Monte Carlo runs x 2 noises)"):
        mse = run.mse()
    with run.P.step("tables in Markdown, summary.json, report.md"):
        summary = build_summary(cfg, final, run.sc, band, t1, sens, point, cal, ig, mse,
                                run.P, run.files)
        summary["table1_seeds"] = seeds
        summary["c2_vs_xc"] = c2_summary(c2)
        summary["arm_calibration"] = A.summary(arm)
        run.markdown_tables(t1, sens, seeds, point, cal, ig, mse, c2, arm)
        run.report(summary, {"C2 against X_C (in the Table 1 step)": c2["seconds"],
                             "3R arm (in the calibration step)": arm_seconds})
    summary["seconds"] = time.perf_counter() - run.start
    run.P.note(f"wrote {len(run.files)} files to {final} in {summary['seconds']:.1f} s")
    return summary


class _Run:
    """One reproduction's state: the configuration, the scenario, the staging folder, the
    files written so far (name -> what it holds) and the progress reporter; one method per
    step, each computing its study and writing its figures and tables."""

    def __init__(self, cfg: Config, out: Path, P: Progress):
        self.cfg, self.out, self.P = cfg, out, P
        self.start = time.perf_counter()
        self.files: dict[str, str] = {}
        self.sc = S.scenario(cfg)

    def save(self, fig, name: str, what: str) -> None:
        save_figure(fig, self.out / name)
        self.files[name] = what

    def csv(self, name: str, rows, what: str, columns=None) -> None:
        write_csv(self.out / name, rows, columns)
        self.files[name] = what

    def fig3(self) -> None:
        mech = self.sc.mechanism
        self.save(F.fig3a(mech), "fig3a_mechanism.png",
                  "Fig. 3a: the mechanism at a few crank angles")
        self.save(F.fig3b(mech), "fig3b_c2_path.png", "Fig. 3b: closed path of the rod centre C2")
        self.save(F.fig3c(mech), "fig3c_slider_position.png", "Fig. 3c: slider position X_C(θ)")

    def fig4(self) -> dict:
        band = S.c2_band(self.cfg, self.sc)
        self.save(F.fig4(band, self.sc.mechanism, self.sc.noise), "fig4_c2_band.png",
                  "Fig. 4: C2 paths under tolerance and noise, interval enclosure, sample paths")
        bx, by = band["box_x"], band["box_y"]
        self.csv("fig4_enclosure.csv",
                 [{"theta_lo": a, "theta_hi": b, "x_lo": c, "x_hi": d, "y_lo": e, "y_hi": f}
                  for a, b, c, d, e, f in zip(band["edges"][:-1], band["edges"][1:], bx.lo,
                                              bx.hi, by.lo, by.hi)],
                 "the boxes of Fig. 4 (θ-interval, x, y), in rad and mm")
        return band

    def table1(self):
        cfg, sc = self.cfg, self.sc
        t1 = S.table1(cfg, sc, callback=self.P.paving("paving"))
        sens = S.sensitivity(cfg, sc)
        seeds = S.claims_over_seeds(cfg, list(range(cfg.seed, cfg.seed + cfg.claim_seeds)))
        point = S.point_estimation(cfg, sc, callback=self.P.paving("paving"))
        self.csv("table1.csv", t1["rows"] + t1["sm_rows"],
                 "Table 1 (full precision) and the feasible set's hull",
                 TABLE1_COLUMNS + ["tolerance_inside"])
        self.csv("table1_sensitivity.csv", sens, "Table 1's claims across tolerances ΔL",
                 ["dL", "noise"] + TABLE1_COLUMNS)
        self.csv("table1_seeds.csv", seeds, f"Table 1's claims over {cfg.claim_seeds} seeds")
        self.csv("point_estimates.csv", point["rows"],
                 "estimates from the point data of one mechanism")
        self.csv("data.csv", _data_rows(sc, t1["data"], point["data"], S.c2_data(sc)),
                 "the simulated data (Table 1's lower/upper data, the point data of X_C and "
                 "of C2)")
        for fs, name, what in ((t1["feasible"], "feasible_interval_data.npz",
                                "paving of the interval data (FeasibleSet.load)"),
                               (point["feasible"], "feasible_point_data.npz",
                                "paving of the point data (FeasibleSet.load)")):
            fs.save(self.out / name)              # atomic
            self.files[name] = what
        self.save(F.fig_table1(t1, point, sc.mechanism, sc.truth, sc.noise),
                  "fig_table1_feasible.png",
                  "the feasible sets with the least-squares intervals overlaid")
        self.save(F.fig_sensitivity(sens, sc.mechanism), "fig_table1_sensitivity.png",
                  "Table 1's claims across tolerances")
        c2 = write_c2(self.out, cfg, sc, point, self.files, self.save)
        self.P.note(f"C2 against X_C ({cfg.c2_seeds} seeds): {c2['seconds']:.1f} s")
        return t1, sens, seeds, point, c2

    def calibration(self):
        cal = S.calibration(self.cfg, self.sc, callback=self.P.paving("4-d paving"))
        self.csv("calibration.csv", cal["rows"], "the 4-parameter calibration")
        self.save(F.fig_calibration(cal, self.sc.theta, self.sc.noise), "fig_calibration.png",
                  "calibration: 2-parameter misfit, 4-parameter feasible set")
        t0 = time.perf_counter()
        arm = write_arm(self.out, self.cfg, self.sc, self.files, self.save,
                        self.P.paving("6-d paving"))
        arm_seconds = time.perf_counter() - t0
        self.P.note(f"3R arm: {arm['seconds']:.1f} s paving, {arm_seconds:.1f} s in all")
        return cal, arm, arm_seconds

    def initial_guess(self, point: dict, cal: dict) -> dict:
        ig = S.initial_guess(self.cfg, self.sc, point, cal,
                             progress=lambda k, n: self.P.counter(k, n, "LM runs"))
        self.csv("initial_guess.csv", ig["rows"], "every LM run of the initial-guess study")
        self.csv("initial_guess_summary.csv", ig["summary"], "where LM converges, counted")
        self.save(F.fig_initial_guess(ig, point, cal, self.sc.mechanism, self.sc.truth),
                  "fig_initial_guess.png",
                  "map of LM convergence against the initial guess, and the set-membership "
                  "result")
        return ig

    def mse(self) -> dict:
        mse = S.mse_study(self.cfg, progress=lambda k, n: self.P.counter(k, n, "runs"))
        self.P.note(f"{mse['jobs']} worker process(es)")
        self.csv("mse.csv", mse["rows"], "the MSE table (bias, MSE, coverage, mean width)",
                 MSE_COLUMNS)
        self.csv("mse_runs.csv", mse["raw"], "every Monte Carlo run")
        self.save(F.fig_mse(mse, mse["noises"], self.cfg.n), "fig_mse.png", "the MSE study")
        return mse

    def markdown_tables(self, t1, sens, seeds, point, cal, ig, mse, c2, arm) -> None:
        write_markdown_tables(self.out, self.files, [
            ("table1.md", table1_markdown(t1), "Table 1 in Markdown"),
            ("table1_sensitivity.md", sensitivity_markdown(sens),
             "Table 1's claims across tolerances, Markdown"),
            ("point_estimates.md", point_markdown(point),
             "estimates from one mechanism's point data, Markdown"),
            ("calibration.md", calibration_markdown(cal), "the 4-parameter calibration, Markdown"),
            ("initial_guess.md", initial_guess_markdown(ig), "the initial-guess study, Markdown"),
            ("mse.md", mse_markdown(mse), "the MSE table, Markdown"),
            ("c2_vs_xc.md", c2_markdown(c2), "the C2 / X_C comparison, Markdown"),
            ("arm_calibration.md", arm_markdown(arm), "the 3R arm's parameters, Markdown"),
            ("arm_prediction.md", arm_prediction_markdown(arm),
             "the 3R arm's predictions at new poses, Markdown"),
            ("table1_seeds.md", seeds_markdown(seeds),
             f"Table 1's claims over {self.cfg.claim_seeds} seeds, Markdown")])

    def report(self, summary: dict, sub_timings: dict) -> None:
        """report.md and summary.json (the summary lists every file, both included)."""
        summary["seconds"] = time.perf_counter() - self.start
        summary["timings"] = dict(self.P.timings)
        summary["sub_timings"] = sub_timings
        write_report(self.out, self.cfg, summary, self.files)
        self.files["report.md"] = "this report"
        self.files["summary.json"] = "the key numbers, machine-readable"
        summary["files"] = dict(self.files)
        write_json(self.out / "summary.json", summary)


def _data_rows(sc, d: dict, pd: dict, cd: dict) -> list[dict]:
    """data.csv: per angle, Table 1's interval data, the point data of X_C and of C2."""
    return [{"k": k, "theta": sc.theta[k], "xc_lo": d["x_lo"][k], "xc_hi": d["x_hi"][k],
             "r": d["r"][k], "lower_data": d["lo"][k], "upper_data": d["hi"][k],
             "y_point": pd["y"][k], "e_point": pd["e"][k], "x_C2_point": cd["x"][k],
             "y_C2_point": cd["y"][k], "e_x_C2": cd["e_x"][k], "e_y_C2": cd["e_y"][k]}
            for k in range(sc.n)]


def build_summary(cfg, out, sc, band, t1, sens, point, cal, ig, mse, P, files) -> dict:
    mech = sc.mechanism
    claims = []
    for r in t1["rows"]:
        claims.append({"method": r["method"], "parameter": r["parameter"],
                       "nominal_inside": r["nominal_inside"], "nominal_margin": r["nominal_margin"],
                       "width_below_2dL": r["width_below_2dL"], "width": r["width"],
                       "width_excess": r["width_excess"]})
    fsi, fsp = t1["feasible"], point["feasible"]
    return {
        "command": cfg.command(str(out)),
        "seed": cfg.seed,
        "boundfit_version": installed_version(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "config": {"n": cfg.n, "runs": cfg.runs, "quick": cfg.quick_preset,
                   "L1": mech.L1, "L2": mech.L2, "dL": mech.dL, "noise": sc.noise.kind,
                   "noise_bounds": list(sc.noise.bounds), "eps_table": cfg.eps_table,
                   "eps_point": cfg.eps_point, "eps_mse": cfg.eps_mse,
                   "eps_calibration": cfg.eps_calibration, "grid2": cfg.grid2,
                   "grid4": cfg.grid4, "jobs": mse["jobs"], "c2_resolution": cfg.c2_resolution,
                   "c2_seeds": cfg.c2_seeds},
        "truth": {"L1": float(sc.truth[0]), "L2": float(sc.truth[1])},
        "fig4": {k: band[k] for k in ("inside_boxes", "inside_point", "guaranteed",
                                       "width_x_natural", "width_x_combined", "width_x_sampled",
                                       "box_width_x", "box_width_y")},
        "table1": t1["rows"],
        "table1_claims": claims,
        "claims_hold": {"nominal_inside": all(c["nominal_inside"] for c in claims),
                        "width_below_2dL": all(c["width_below_2dL"] for c in claims)},
        "feasible_interval_data": {"hull": fsi.hull(), "status": fsi.status,
                                   "boxes": fsi.n_boxes, "seconds": fsi.time,
                                   "tolerance_box_inside": t1["corners_inside"],
                                   "fit_points_feasible": t1["fit_points_feasible"],
                                   "nominal_inside": t1["nominal_in_set"]},
        "feasible_point_data": {"hull": fsp.hull(), "status": fsp.status, "boxes": fsp.n_boxes,
                                "seconds": fsp.time, "truth_inside": point["truth_in_set"]},
        "point_estimates": point["rows"],
        "sensitivity": sens,
        "calibration": {"rows": cal["rows"], "two_param_empty": cal["feasible2"].is_empty,
                        "four_param_status": cal["feasible4"].status,
                        "four_param_boxes": cal["feasible4"].n_boxes,
                        "four_param_seconds": cal["feasible4"].time,
                        "truth_inside": cal["truth_in_set"],
                        "two_param_ols_rms": float(np.sqrt(np.mean(cal["resid2"] ** 2)))},
        "initial_guess": ig["summary"],
        "mse": mse["rows"],
    }


def write_c2(out: Path, cfg: Config, sc, point: dict, files: dict, save) -> dict:
    """C2 against X_C: compute, write the CSVs and the figure; the results (with the
    seconds taken)."""
    t0 = time.perf_counter()
    c2 = S.c2_compare(cfg, sc, point)
    write_csv(out / "c2_vs_xc.csv", c2["rows"], C2_COLUMNS)
    files["c2_vs_xc.csv"] = "feasible sets from C2 (x, y) and from X_C: areas, hull widths"
    write_csv(out / "c2_seeds.csv", c2["seeds"])
    files["c2_seeds.csv"] = f"the C2 / X_C comparison for {cfg.c2_seeds} seeds"
    save(F.fig_c2(c2, sc.truth, sc.noise), "fig_c2_vs_xc.png",
         "the feasible sets from C2 and from X_C overlaid, and their ratios over seeds")
    c2["seconds"] = time.perf_counter() - t0
    return c2


def write_arm(out: Path, cfg: Config, sc, files: dict, save, callback=None) -> dict:
    """The 3R arm: compute, write the CSVs, the paving and the figure; the results."""
    arm = A.calibrate(cfg.arm, sc.rng("arm"), callback=callback)
    write_csv(out / "arm_calibration.csv", arm["rows"])
    files["arm_calibration.csv"] = "the 3R arm: feasible-set hull and OLS per parameter"
    write_csv(out / "arm_prediction.csv", arm["prediction"], ARM_PREDICTION_COLUMNS)
    files["arm_prediction.csv"] = "the 3R arm: guaranteed and OLS predictions at new poses"
    write_csv(out / "arm_data.csv", arm_data_rows(arm["sim"]))
    files["arm_data.csv"] = "the 3R arm's simulated poses, measurements and errors"
    arm["feasible"].save(out / "feasible_arm.npz")
    files["feasible_arm.npz"] = "paving of the 3R arm's parameters (FeasibleSet.load)"
    save(F.fig_arm(arm), "fig_arm_calibration.png",
         "the 3R arm: poses, feasible set against OLS, predictions at new poses")
    return arm


def arm_data_rows(sim: dict) -> list[dict]:
    q, y, e = sim["q"], sim["y"], sim["e"]
    return [{"k": k, "q1": q[k, 0], "q2": q[k, 1], "q3": q[k, 2], "x_measured": y[k, 0],
             "y_measured": y[k, 1], "e_x": e[k, 0], "e_y": e[k, 1]} for k in range(q.shape[0])]


def c2_summary(c2: dict) -> dict:
    return {"rows": c2["rows"], "ratios": c2["ratios"], "seeds": c2["seed_summary"],
            "truth_inside": all(r["truth_inside"] for r in c2["rows"]),
            "seconds": c2["seconds"]}


def write_markdown_tables(out, files: dict, tables: list) -> None:
    """Each (name, text, what) as a Markdown file in out, listed in files."""
    for name, text, what in tables:
        atomic_write(out / name, text)
        files[name] = what


def table1_markdown(t1) -> str:
    def inside(r):
        m = r["nominal_margin"]
        return "yes" if r["nominal_inside"] else f"**no**, outside by {-m:.4f}"

    def narrow(r):
        return ("yes" if r["width_below_2dL"] else
                f"**no**, {r['width_over_2dL']:.2f} × 2ΔL (+{r['width_excess']:.4f})")

    rows = []
    for r in t1["rows"] + t1["sm_rows"]:
        rows.append(dict(r, est=f"[{r['estimate_lo']:.4f}, {r['estimate_hi']:.4f}]",
                         inside=inside(r), narrow=narrow(r),
                         method_label={"lm": "LSQ, lm", "trf": "LSQ, trf",
                                       "feasible_set": "feasible set (guaranteed)"}[r["method"]]))
    cols = [("method_label", "method"), ("parameter", "parameter"), ("nominal", "nominal (mm)"),
            ("fit_lower_data", "fit to lower data"), ("fit_upper_data", "fit to upper data"),
            ("est", "estimate [L̂] (mm)", str), ("width", "width (mm)"), ("two_dL", "2ΔL (mm)"),
            ("inside", "nominal ∈ [L̂]?", str), ("narrow", "width < 2ΔL?", str)]
    return md_table(rows, cols)


def sensitivity_markdown(rows) -> str:
    out = []
    for r in rows:
        out.append(dict(r, est=f"[{r['estimate_lo']:.3f}, {r['estimate_hi']:.3f}]",
                        inside=("yes" if r["nominal_inside"] else
                                f"**no** ({-r['nominal_margin']:.3f} outside)"),
                        ratio=f"{r['width_over_2dL']:.2f}"))
    cols = [("dL", "ΔL (mm)"), ("noise", "noise", str), ("parameter", "parameter", str),
            ("est", "[L̂] (mm)", str), ("width", "width (mm)"), ("inside", "nominal inside?", str),
            ("ratio", "width / 2ΔL", str)]
    return md_table(out, cols, digits=3)


def seeds_markdown(rows) -> str:
    out = [dict(r, inside=f"{100 * r['nominal_inside_share']:.0f} %",
                narrow=f"{100 * r['width_below_2dL_share']:.0f} %",
                ratio=f"{r['width_over_2dL_min']:.3f} - {r['width_over_2dL_max']:.3f}",
                seeds_l=f"{r['seeds']} ({r['first_seed']}-{r['last_seed']})") for r in rows]
    cols = [("method", "method", str), ("parameter", "parameter", str),
            ("seeds_l", "seeds", str), ("inside", "claim 1 holds (nominal ∈ [L̂])", str),
            ("worst_margin", "worst margin (mm; < 0: outside)"),
            ("narrow", "claim 2 holds (width < 2ΔL)", str), ("ratio", "width / 2ΔL", str)]
    return md_table(out, cols)


def point_markdown(point) -> str:
    rows = [dict(r, interval=f"[{r['lo']:.4f}, {r['hi']:.4f}]") for r in point["rows"]]
    cols = [("parameter", "parameter", str), ("estimator", "estimator", str),
            ("truth", "true (mm)"), ("estimate", "estimate (mm)"), ("error", "error (mm)"),
            ("interval", "interval (mm)", str), ("width", "width (mm)"),
            ("truth_inside", "truth inside?")]
    return md_table(rows, cols)


def calibration_markdown(cal) -> str:
    rows = []
    for r in cal["rows"]:
        scale = 180 / math.pi if r["parameter"] == "theta0" else 1.0
        rows.append({"parameter": ("θ0 (°)" if r["parameter"] == "theta0"
                                   else f"{r['parameter']} (mm)"),
                     "truth": r["truth"] * scale, "ols2": r["ols_2param"] * scale,
                     "ols4": r["ols_4param"] * scale,
                     "ilsq": f"[{r['ilsq_lo'] * scale:.4f}, {r['ilsq_hi'] * scale:.4f}]",
                     "ilsq_in": r["ilsq_truth_inside"],
                     "sm": (f"[{r['sm_lo'] * scale:.4f}, {r['sm_hi'] * scale:.4f}]"
                            if not math.isnan(r["sm_lo"]) else "empty"),
                     "sm_in": r["sm_truth_inside"]})
    cols = [("parameter", "parameter", str), ("truth", "truth"), ("ols2", "OLS, 2-param model"),
            ("ols4", "OLS, 4-param model"), ("ilsq", "interval LSQ (4-param)", str),
            ("ilsq_in", "truth inside?"), ("sm", "feasible-set hull (4-param)", str),
            ("sm_in", "truth inside?")]
    return md_table(rows, cols)


def initial_guess_markdown(ig) -> str:
    rows = []
    for r in ig["summary"]:
        rows.append(dict(r, share=f"{100 * r['global_share']:.1f} %",
                         share_started=f"{100 * r['global_share_of_started']:.1f} %"))
    cols = [("problem", "problem", str), ("guesses", "guesses", str),
            ("global", "to the LSQ minimum", str), ("mirror", "mirror (-L1, θ0+π)", str),
            ("other", "elsewhere", str), ("no_start", "cannot start", str),
            ("failed", "failed", str), ("share", "share to minimum", str),
            ("share_started", "... of those that start", str)]
    return md_table(rows, cols)


def mse_markdown(mse) -> str:
    rows = []
    for r in mse["rows"]:
        rows.append(dict(r, est=S.ESTIMATOR_LABELS[r["estimator"]],
                         cov=(f"{100 * r['coverage']:.0f} ± {100 * r['coverage_se']:.0f} %"
                              if 0 < r["coverage"] < 1 else f"{100 * r['coverage']:.0f} %"),
                         mse_pm=f"{r['mse']:.3g} ± {r['mse_se']:.2g}",
                         noise_l={"uniform": "0.5 rand", "gaussian": "Gaussian"}[r["noise"]]))
    cols = [("noise_l", "noise", str), ("est", "estimator", str), ("parameter", "parameter", str),
            ("bias", "bias (mm)"), ("mse_pm", "MSE (mm²) ± s.e.", str),
            ("rmse", "RMSE (mm)"), ("cov", "coverage ± s.e.", str),
            ("mean_width", "mean width (mm)"),
            ("valid", "estimates", str)]
    return md_table(rows, cols)


def _g(v, d=3):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{d}g}"


def c2_markdown(c2) -> str:
    rows = [dict(r, l1=f"[{r['L1_lo']:.4f}, {r['L1_hi']:.4f}]",
                 l2=f"[{r['L2_lo']:.4f}, {r['L2_hi']:.4f}]") for r in c2["rows"]]
    cols = [("label", "data", str), ("values", "values", str),
            ("outer_area", "outer area (mm²)", _g), ("inner_area", "inner area (mm²)", _g),
            ("l1", "L1 hull (mm)", str), ("L1_width", "L1 width (mm)", _g),
            ("l2", "L2 hull (mm)", str), ("L2_width", "L2 width (mm)", _g),
            ("outer_area_over_xc", "area / X_C's", _g), ("truth_inside", "truth inside?")]
    s = c2["seed_summary"]
    seeds = []
    for key, what in (("area_ratio", "outer area"), ("L1_width_ratio", "L1 hull width"),
                      ("L2_width_ratio", "L2 hull width")):
        seeds.append({"what": what, "median": s[f"{key}_median"], "min": s[f"{key}_min"],
                      "max": s[f"{key}_max"],
                      "share": f"{100 * s[f'{key}_c2_better_share']:.0f} %"})
    scols = [("what", "X_C's / C2's", str), ("median", "median", _g), ("min", "min", _g),
             ("max", "max", _g), ("share", "seeds where C2 is smaller", str)]
    return (md_table(rows, cols) + f"\nOver seeds {s['first_seed']}-{s['last_seed']} "
            f"({s['seeds']} mechanisms and data sets):\n\n" + md_table(seeds, scols))


def _arm_unit(r):
    """(scale, unit) for a parameter row: lengths in mm, offsets shown in degrees."""
    return (1.0, "mm") if r["unit"] == "mm" else (180 / math.pi, "°")


def arm_markdown(arm) -> str:
    rows = []
    for r in arm["rows"]:
        k, u = _arm_unit(r)
        d = 3 if u == "mm" else 4
        rows.append({"p": f"{r['parameter']} ({u})", "truth": f"{r['truth'] * k:.{d + 1}f}",
                     "prior": f"[{r['prior_lo'] * k:.{d - 2}f}, {r['prior_hi'] * k:.{d - 2}f}]",
                     "sm": f"[{r['sm_lo'] * k:.{d + 1}f}, {r['sm_hi'] * k:.{d + 1}f}]",
                     "smw": f"{r['sm_width'] * k:.{d + 1}f}", "sm_in": r["sm_truth_inside"],
                     "lsq": f"{r['lsq'] * k:.{d + 1}f}",
                     "ci": f"[{r['lsq_lo'] * k:.{d + 1}f}, {r['lsq_hi'] * k:.{d + 1}f}]",
                     "ciw": f"{r['lsq_width'] * k:.{d + 1}f}", "ci_in": r["lsq_truth_inside"],
                     "ratio": f"{r['width_ratio']:.2f}"})
    cols = [("p", "parameter", str), ("truth", "truth", str), ("prior", "a-priori box", str),
            ("sm", "feasible-set hull", str), ("smw", "width", str),
            ("sm_in", "truth inside?"), ("lsq", "OLS", str),
            ("ci", "OLS 95 % interval (linearized)", str), ("ciw", "width", str),
            ("ci_in", "truth inside?"), ("ratio", "width set / OLS", str)]
    return md_table(rows, cols)


def arm_prediction_markdown(arm) -> str:
    rows = []
    for r in arm["prediction"]:
        rows.append(dict(r, q=f"({r['q1_deg']:.0f}, {r['q2_deg']:.0f}, {r['q3_deg']:.0f})",
                         sm=(f"[{r['sm_lo']:.3f}, {r['sm_hi']:.3f}]" if "sm_lo" in r
                             else "empty set"),
                         ci=f"[{r['lsq_lo']:.3f}, {r['lsq_hi']:.3f}]"))
    cols = [("pose", "pose", str), ("q", "q1, q2, q3 (°)", str), ("output", "", str),
            ("truth", "true (mm)"), ("sm", "guaranteed band (mm)", str),
            ("sm_width", "width"), ("sm_truth_inside", "truth inside?"),
            ("ci", "OLS 95 % interval (mm)", str), ("lsq_width", "width"),
            ("lsq_truth_inside", "truth inside?"), ("prior_width", "a-priori width")]
    return md_table(rows, cols, digits=3)
