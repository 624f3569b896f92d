"""report.md: every figure and table with two lines of interpretation, the command and seed."""

from __future__ import annotations

import math
from pathlib import Path

from ..io.output_set import atomic_write
from .report_template import REPORT


def _row(rows, **match):
    return next(r for r in rows if all(r.get(k) == v for k, v in match.items()))


def _read(out: Path, name: str) -> str:
    return (out / name).read_text()


def _iv(a, b, d=4):
    return f"[{a:.{d}f}, {b:.{d}f}]"


def claims_verdict(summary: dict) -> list[str]:
    """Sentences on the paper's two claims, from Table 1's rows."""
    lines = []
    dL = summary["config"]["dL"]
    for r in summary["table1"]:
        if r["method"] != "lm":
            continue
        p = r["parameter"]
        inside = ("holds" if r["nominal_inside"] else
                  f"**fails**: the nominal {r['nominal']:g} mm lies {-r['nominal_margin']:.4f} mm "
                  "outside")
        width = ("holds" if r["width_below_2dL"] else
                 f"**fails**: the width is {r['width']:.4f} mm = {r['width_over_2dL']:.2f} × 2ΔL, "
                 f"{r['width_excess']:.4f} mm over")
        lines.append(f"- {p}: [L̂{p[1]}] = {_iv(r['estimate_lo'], r['estimate_hi'])} mm. "
                     f"Claim 1 (nominal ∈ [L̂{p[1]}]) {inside}; claim 2 (width < 2ΔL = "
                     f"{2 * dL:g} mm) {width}.")
    same = all(_row(summary["table1"], method="trf", parameter=r["parameter"])["nominal_inside"]
               == r["nominal_inside"] and
               abs(_row(summary["table1"], method="trf", parameter=r["parameter"])["width"] -
                   r["width"]) < 1e-6 for r in summary["table1"] if r["method"] == "lm")
    lines.append("- trf gives " + ("the same intervals to 1e-6 mm (both converge to the same "
                                   "least-squares minima)." if same else
                                   "different intervals from lm: see the table."))
    return lines


def c2_section(out: Path, s: dict, cfg) -> list[str]:
    """## C2 as data: the lines of the report, from summary["c2_vs_xc"]."""
    c = s["c2_vs_xc"]
    x, y = c["rows"]
    rt, ss = c["ratios"], c["seeds"]
    e_lo, e_hi = s["config"]["noise_bounds"]
    L = ["## L1, L2 from the rod centre C2 (both coordinates of Fig. 4's positions)\n",
         "![C2 against X_C](fig_c2_vs_xc.png)\n"]
    L.append(f"Fig. 4 follows the rod centre C2; here its positions are the data. The "
             f"mechanism of the point estimates (L1* = {s['truth']['L1']:.4f}, L2* = "
             f"{s['truth']['L2']:.4f} mm) is measured at the same N = {s['config']['n']} "
             f"angles, x_C2 and y_C2 each with the error model of X_C ({cfg.noise.short}, "
             f"bounds [{e_lo:.3g}, {e_hi:.3g}] mm; independent draws): {y['values']} values "
             f"against X_C's {x['values']}. Both feasible sets "
             f"are paved over the a-priori box, then over their own hull to 1/"
             f"{cfg.c2_resolution} of it, so they are resolved alike and their areas compare "
             "(for two parameters the outer volume is an area).\n")
    if y["outer_area"] > 0 and x["outer_area"] > 0:
        better = "C2" if rt["area_ratio"] > 1 else "X_C"
        L.append(f"For seed {s['seed']}: C2's set has the area {y['outer_area']:.3g} mm² "
                 f"(inner {y['inner_area']:.3g}), X_C's {x['outer_area']:.3g} mm² (inner "
                 f"{x['inner_area']:.3g}): the area ratio X_C / C2 is {rt['area_ratio']:.3g}, "
                 f"{better}'s set is the smaller one. Hull widths: L1 {y['L1_width']:.4f} mm "
                 "from C2 "
                 f"against {x['L1_width']:.4f} mm from X_C (ratio {rt['L1_width_ratio']:.3g}),"
                 f" L2 {y['L2_width']:.4f} against {x['L2_width']:.4f} mm (ratio "
                 f"{rt['L2_width_ratio']:.3g}). Both sets "
                 + ("contain the true lengths." if c["truth_inside"] else
                    "do **not** both contain the true lengths (the noise left its bounds).")
                 + "\n")
    else:
        L.append("One of the sets is empty (the noise left its bounds), so there is no area "
                 "to compare for this seed.\n")
    L.append(_read(out, "c2_vs_xc.md"))
    r1, r2 = ss["L1_width_ratio_median"], ss["L2_width_ratio_median"]
    ra = ss["area_ratio_median"]
    overall = ("**C2** pins (L1, L2) down better, by a median factor of "
               f"{ra:.2g} in area" if ra > 1 else
               f"**X_C** pins (L1, L2) down better, by a median factor of {1 / ra:.2g} in area")
    L.append(f"One data set is one draw: a bounded-error set is as small as the few errors "
             f"nearest their bounds make it, so the comparison is repeated for "
             f"{ss['seeds']} seeds ({ss['first_seed']}-{ss['last_seed']}: new lengths and new "
             f"errors). The area ratio X_C / C2 has median {ss['area_ratio_median']:.3g} "
             f"(from {ss['area_ratio_min']:.3g} to {ss['area_ratio_max']:.3g}); C2 gives the "
             f"smaller area in {100 * ss['area_ratio_c2_better_share']:.0f} % of the seeds, "
             f"the narrower L1 in {100 * ss['L1_width_ratio_c2_better_share']:.0f} % (median "
             f"ratio {r1:.3g}) and the narrower L2 in "
             f"{100 * ss['L2_width_ratio_c2_better_share']:.0f} % (median {r2:.3g}); "
             + ("every set contains its true lengths." if ss["truth_inside_all"] else
                "not every set contains its true lengths (the noise bounds are not "
                "guaranteed).")
             + f" Over the seeds, {overall}; C2 is the better measurement of L1 "
             + ("(median width ratio above 1)" if r1 > 1 else "only in a minority of seeds")
             + ", " + ("and of L2 too." if r2 > 1 else "X_C the better one of L2.") + "\n")
    L.append("The sensitivities explain it: y_C2 = (L1/2) sin θ involves L1 alone and bounds "
             "it whatever L2 is, while x_C2 = L1 cos θ + ½√(L2² − (L1 sin θ)²) has half of "
             "X_C's sensitivity to L2 (∂x_C2/∂L2 = ½ ∂X_C/∂L2) under the same error bound"
             + ("; so C2 gains more on L1 than on L2" if r1 > r2 else
                "; here L2 gains as much as L1 nevertheless")
             + (", and X_C stays the better measurement of L2." if r2 < 1 else ".") + "\n")
    return L


def arm_section(out: Path, s: dict) -> list[str]:
    """## The 3R arm: the lines of the report, from summary["arm_calibration"]."""
    a = s["arm_calibration"]
    st, ls, pr = a["setup"], a["lsq"], a["prediction"]
    deg = 180 / math.pi
    L = ["## Calibration of a 3R planar arm: link lengths and joint zero offsets\n",
         "![3R arm](fig_arm_calibration.png)\n",
         "| quantity | value |\n|---|---|",
         f"| links L1, L2, L3 (nominal) | {' / '.join(f'{v:g}' for v in st['lengths_mm'])} mm "
         f"(reach {sum(st['lengths_mm']):g} mm) |",
         f"| length tolerance | ±{st['dL_mm']:g} mm (ISO 2768-m, 120-400 mm) |",
         f"| joint zero offsets d1, d2, d3 | unknown, within ±{st['offset_bound_deg']:g}° |",
         f"| tracker error bound | ±{st['tracker_bound_mm']:g} mm per coordinate (x, y); errors "
         "drawn uniformly within it |",
         f"| poses | {st['poses']} random poses (q1 within ±{st['q1_limit_deg']:g}°, q2, q3 "
         f"within ±{st['q_limit_deg']:g}°); {st['new_poses']} new poses for the prediction |",
         "| true arm | " + ", ".join(
             f"{p} = {v:.4f} mm" if p[0] == "L" else f"{p} = {v * deg:.4f}°"
             for p, v in a["truth"].items()) + " (drawn uniformly in the a-priori box) |\n"]
    w = a["widths"]
    ratios = list(a["width_ratio"].values())
    passes = (f"1/{st['first_fraction']} of the a-priori box's widths"
              + (", then over the previous pass's hull to " + ", ".join(
                  f"1/{k}" for k in st["passes"]) + " of its widths" if st["passes"] else ""))
    L.append(f"The model is `planar_arm(3, offsets=True)`: a_i = (q1 + .. + qi) + (d1 + .. + "
             "di), x = Σ L_i cos a_i, y = Σ L_i sin a_i. The guaranteed feasible set of the six "
             f"parameters is paved from the a-priori box (the tolerances) in "
             f"{len(st['passes']) + 1} pass{'es' if st['passes'] else ''}: to "
             f"{passes} ({a['boxes']} boxes, {a['inner_boxes']} of them "
             f"proved inner, {a['seconds']:.1f} s, {a['status']}); it "
             + ("**contains the true parameters**, as it must." if a["truth_inside"] else
                "does **not** contain the true parameters.")
             + f" Its hull is {w['L1']:.4f} / {w['L2']:.4f} / {w['L3']:.4f} mm wide for the "
             f"lengths and {w['d1'] * deg:.4f} / {w['d2'] * deg:.4f} / {w['d3'] * deg:.4f}° for "
             f"the offsets, against the tolerances' {2 * st['dL_mm']:g} mm and "
             f"{2 * st['offset_bound_deg']:g}°. Those widths are upper bounds set partly by the "
             "resolution: the last pass leaves boxes up to 1/"
             f"{st['passes'][-1] if st['passes'] else st['first_fraction']} of the previous "
             "pass's hull wide.\n")
    L.append(f"Ordinary least squares (`scipy.optimize.least_squares`, Levenberg-Marquardt from "
             f"the nominal values, exact Jacobian) gives s = {ls['s']:.4f} mm (errors uniform "
             f"in ±E have σ = E/√3 = {st['tracker_bound_mm'] / math.sqrt(3):.4f} mm). Its 95 % "
             "confidence region is the **linearized** one from the Jacobian J at the estimate "
             "(cov = s²(JᵀJ)⁻¹; per parameter ± t s_j, jointly the ellipsoid "
             f"Δᵀcov⁻¹Δ ≤ 6 F(0.95; 6, {ls['dof']})): the truth lies "
             + ("inside" if ls["truth_in_region"] else "**outside**")
             + f" the joint region (Δᵀcov⁻¹Δ = {ls['truth_d2']:.2f} against {ls['crit']:.2f}) "
             f"and inside {ls['truth_in_intervals']} of the 6 per-parameter intervals. The "
             f"guaranteed intervals are {min(ratios):.2g} to {max(ratios):.2g} times as wide as "
             "OLS's. The two answer different questions: the OLS region covers the truth in 95 % "
             "of repeated experiments if the errors are independent, zero-mean and of one "
             "variance and the model is linear near the estimate; the feasible set covers it in "
             "every experiment whose errors stay within ±E, whatever their distribution, bias "
             "or correlation.\n")
    L.append(_read(out, "arm_calibration.md"))
    sm_vs = pr["sm_mean_width"] / pr["lsq_mean_width"]
    L.append(f"**Prediction at {st['new_poses']} new poses** (`FeasibleSet.predict`: the hull "
             "of the end-effector position over every box of the outer approximation, so "
             "it holds the position of every arm consistent with the data): the guaranteed "
             f"band holds the true position in {pr['sm_truth_inside']} of {pr['values']} "
             f"coordinates, {pr['sm_mean_width']:.3f} mm wide on average (at most "
             f"{pr['sm_max_width']:.3f} mm); the OLS 95 % interval (delta method, "
             f"f(q; p̂) ± t√(gᵀ cov g)) holds it in {pr['lsq_truth_inside']} of {pr['values']}, "
             f"{pr['lsq_mean_width']:.3f} mm wide, {sm_vs:.2g} times narrower. Before "
             f"calibration (the a-priori box) the end effector was known within "
             f"{pr['prior_mean_width']:.1f} mm: the calibration narrows the guaranteed band "
             f"{pr['prior_mean_width'] / pr['sm_mean_width']:.0f} times. "
             + ("No box was proved inner at this resolution, so the inner band is empty."
                if pr["inner_values"] == 0 else
                f"{pr['inner_values']} coordinates also have an inner band (positions some "
                "consistent arm provably reaches).") + "\n")
    L.append(_read(out, "arm_prediction.md"))
    return L


def write_report(out: Path, cfg, summary: dict, files: dict) -> Path:
    """report.md: :data:`~boundfit.reproduce.report_template.REPORT` filled from the summary,
    the tables written beside it and the run's configuration."""
    out = Path(out)
    text = REPORT.format_map(_fields(out, cfg, summary, files))
    return atomic_write(out / "report.md", text)


def _fields(out: Path, cfg, s: dict, files: dict) -> dict:
    """Every field of the template but ``s`` itself: numbers derived from the summary, the
    tables, and the sentences that depend on the results."""
    c = s["config"]
    L1, L2, dL = c["L1"], c["L2"], c["dL"]
    uniform = c["noise"] == "uniform"
    tables = {name: _read(out, f"{name}.md") for name in
              ("table1", "table1_seeds", "point_estimates", "table1_sensitivity",
               "calibration", "initial_guess", "mse")}
    ig2, ig4 = s["initial_guess"]
    return {"s": s, **tables, "L1": L1, "L2": L2, "dL": dL, "lam": L1 / L2, "stroke": 2 * L1,
            "two_dL": 2 * dL, "box_L2": 2 * L2, "rod_ratio": L2 / L1, "margin": L2 - L1,
            "reach": L2 + L1, "band_pieces": cfg.band_pieces, "claim_seeds": cfg.claim_seeds,
            "quick_note": (" (the --quick preset: fewer angles, runs and guesses, coarser "
                           "pavings)" if c["quick"] else ""),
            "noise_txt": _noise_text(cfg, c, uniform), "inside_txt": _inside_text(s["fig4"]),
            "claims": "\n".join(claims_verdict(s)),
            **_table1_fields(s, uniform), **_sensitivity_fields(cfg, s, uniform),
            "c2_section": "\n".join(c2_section(out, s, cfg)),
            **_calibration_fields(s["calibration"]),
            "arm_section": "\n".join(arm_section(out, s)),
            "ig2": ig2, "ig4": ig4, "ig2_global": 100 * ig2["global_share"],
            "ig2_started": 100 * ig2["global_share_of_started"],
            "point_truth": ("contains the truth" if s["feasible_point_data"]["truth_inside"]
                            else "does **not** contain the truth"),
            **_mse_fields(cfg, s["mse"]),
            "file_rows": "\n".join(f"| [{name}]({name}) | {files[name]} |"
                                   for name in sorted(files)),
            "timing_rows": "\n".join([f"| {k} | {v:.1f} |" for k, v in s["timings"].items()]
                                     + [f"| … of which {k} | {v:.1f} |"
                                        for k, v in s.get("sub_timings", {}).items()])}


def _noise_text(cfg, c: dict, uniform: bool) -> str:
    if uniform:
        return ("e = 0.5·rand, uniform on [0, 0.5] mm, exactly as in the paper (bounds [0, 0.5] "
                "mm, guaranteed)")
    return (f"Gaussian (bounds ±{c['noise_bounds'][1]:.3g} mm = ±{cfg.gaussian_k:g}σ given to "
            "the set-membership method; they hold only with high probability)")


def _inside_text(f4: dict) -> str:
    return (f"{100 * f4['inside_boxes']:.1f} % of the sample points lie in their box"
            + (" (100 % is guaranteed: the boxes are rigorous interval evaluations over "
               "θ-intervals with the lengths as intervals [L − ΔL, L + ΔL] and the noise as "
               "[0, 0.5]/2)" if f4["guaranteed"] else
               " (the ±kσ noise bound makes the enclosure probabilistic)"))


def _table1_fields(s: dict, uniform: bool) -> dict:
    """Table 1's sentences: why the claims fail, the feasible set beside the fits, the
    point estimates."""
    fi, fp = s["feasible_interval_data"], s["feasible_point_data"]
    lm_L1 = _row(s["table1"], method="lm", parameter="L1")
    lm_L2 = _row(s["table1"], method="lm", parameter="L2")
    fpf = fi.get("fit_points_feasible", {}).get("lm")
    leaves = fpf is not None and not (fpf["lower"] and fpf["upper"])
    fit_not_feasible = ""
    if leaves:
        bad = [k for k in ("lower", "upper") if not fpf[k]]
        fit_not_feasible = (
            f"Worse, the least-squares fit{'s' if len(bad) > 1 else ''} to the "
            f"{' and '.join(bad)} data {'are' if len(bad) > 1 else 'is'} **not consistent with "
            "the data at all**: the point lies outside the guaranteed feasible set (no length "
            "pair there explains every measurement within the error bounds).\n\n")
    seeds = {(r["method"], r["parameter"]): r for r in s["table1_seeds"]}
    return {"lm_L1": lm_L1, "lm_L2": lm_L2, "L2_width_dL": 2 * lm_L2["width_over_2dL"],
            "mean_shift_note": (" The mean 0.25 mm of 0.5·rand shifts both fits up; at small "
                                "ΔL it pushes the nominal L2 out of [L̂2] (table below)."
                                if uniform else ""),
            "fit_not_feasible": fit_not_feasible,
            "feasible_hull": _feasible_hull_text(fi, uniform),
            "claim1_L1": 100 * seeds[("lm", "L1")]["nominal_inside_share"],
            "claim1_L2": 100 * seeds[("lm", "L2")]["nominal_inside_share"],
            "claim2_L1": 100 * seeds[("lm", "L1")]["width_below_2dL_share"],
            "claim2_L2": 100 * seeds[("lm", "L2")]["width_below_2dL_share"],
            "covers": "covers" if fi["tolerance_box_inside"] else "does not cover",
            "reaching_outside": ", reaching outside the feasible set." if leaves else ".",
            "point_sentence": _point_sentence(s, fp, uniform)}


def _feasible_hull_text(fi: dict, uniform: bool) -> str:
    hull = fi["hull"]
    if hull["L1"] is None:
        return "The feasible set of the same data is empty (the noise left its bounds)."
    text = (f"The guaranteed feasible set of the same data has the hull L1 ∈ {_iv(*hull['L1'])}, "
            f"L2 ∈ {_iv(*hull['L2'])} mm ({fi['boxes']} boxes, {fi['status']}, "
            f"{fi['seconds']:.2f} s). ")
    if fi["tolerance_box_inside"]:
        return text + ("It contains the whole tolerance box, as it must"
                       + ("" if uniform else " whenever the noise stays within its ±kσ bounds")
                       + ": every mechanism in tolerance explains these data, so an interval "
                         "narrower than 2ΔL (claim 2) cannot contain all of them. ")
    return text + ("It does not contain the whole tolerance box (the noise bounds were "
                   "exceeded). ")


def _point_sentence(s: dict, fp: dict, uniform: bool) -> str:
    hp, pe = fp["hull"], s["point_estimates"]
    if hp["L1"] is None:
        return "Right: for point data of one mechanism the feasible set is empty."
    ols_out = [r["parameter"] for r in pe if r["estimator"].startswith("OLS")
               and not r["truth_inside"]]
    sm_err = max(abs(r["error"]) for r in pe if r["estimator"].startswith("set"))
    ols_err = max(abs(r["error"]) for r in pe if r["estimator"].startswith("OLS"))
    return (f"Right: for point data of one manufactured mechanism (y = X_C(L*) + e) the feasible "
            f"set is small (L1 ∈ {_iv(*hp['L1'])}, L2 ∈ {_iv(*hp['L2'])} mm, {fp['boxes']} "
            f"boxes, {fp['seconds']:.2f} s) and "
            f"{'contains' if fp['truth_inside'] else 'does **not** contain'} the true lengths; "
            f"its midpoint is within {sm_err:.4f} mm of them, OLS within {ols_err:.4f} mm"
            + (f", and the OLS 95 % interval misses the true {' and '.join(ols_out)}"
               f"{' (the noise has a non-zero mean)' if uniform else ''}." if ols_out else
               ", and the OLS 95 % intervals contain them."))


def _sensitivity_fields(cfg, s: dict, uniform: bool) -> dict:
    """The claims across tolerances: where each fails."""
    sens = s["sensitivity"]

    def failing(param, zero):
        return sorted({r["dL"] for r in sens if r["parameter"] == param
                       and not r["nominal_inside"] and ("zero" in r["noise"]) == zero})

    def dls(v):
        return "{" + ", ".join(f"{d:g}" for d in v) + "} mm" if v else "no ΔL"

    def fails(p):
        txt = f"for {p} at {dls(failing(p, False))}"
        return txt + (f" (with the draws shifted to zero mean: at {dls(failing(p, True))})"
                      if uniform else "")

    def span(v, d):
        a, b = f"{min(v):.{d}f}", f"{max(v):.{d}f}"
        return a if a == b else f"{a}-{b}"
    main = [r for r in sens if "zero" not in r["noise"]]
    rows = {p: [r for r in main if r["parameter"] == p] for p in ("L1", "L2")}
    ratios = {p: [r["width_over_2dL"] for r in rows[p]] for p in rows}
    return {"claim1_fails_L1": fails("L1"), "claim1_fails_L2": fails("L2"),
            "sweep": "{" + ", ".join(f"{d:g}" for d in cfg.dL_sweep) + "}",
            "claim1_why": (" For L2 the failures at small ΔL come from the mean 0.25 mm of "
                           "0.5·rand, which shifts both fits up by more than the narrow "
                           "interval's half-width; for L1 the interval is so narrow (a few "
                           "hundredths of ΔL) that the noise alone moves it off the nominal "
                           "value." if uniform else ""),
            "fail1": sum(not r["width_below_2dL"] for r in rows["L1"]),
            "fail2": sum(not r["width_below_2dL"] for r in rows["L2"]),
            "n1": len(ratios["L1"]), "n2": len(ratios["L2"]),
            "span1": span(ratios["L1"], 3), "span2": span(ratios["L2"], 2)}


def _calibration_fields(cal: dict) -> dict:
    rows = {r["parameter"]: r for r in cal["rows"]}
    if cal["two_param_empty"]:
        verdict = ("is **proved inconsistent** with them (empty feasible set), while its "
                   "least-squares fit returns lengths without complaint (RMS residual "
                   f"{cal['two_param_ols_rms']:.3f} mm).")
    else:
        verdict = "is not proved inconsistent at this N (its feasible set is not empty)."
    return {"cal_e": rows["e"], "theta0_deg": math.degrees(rows["theta0"]["truth"]),
            "two_param_verdict": verdict,
            "cal_truth": "contains" if cal["truth_inside"] else "does **not** contain",
            "ilsq_e_width": rows["e"]["ilsq_hi"] - rows["e"]["ilsq_lo"],
            "ilsq_misses": " and misses the true e." if not rows["e"]["ilsq_truth_inside"]
            else "."}


def _mse_fields(cfg, mse: list) -> dict:
    """The MSE study: rows by noise -> estimator -> parameter (coverages also in %), and
    the estimator(s) of lowest MSE."""
    table: dict = {}
    for r in mse:
        row = dict(r, coverage_pct=100 * r["coverage"],
                   coverage_se_pct=100 * r.get("coverage_se", 0.0))
        table.setdefault(r["noise"], {}).setdefault(r["estimator"], {})[r["parameter"]] = row
    names = {"ols": "OLS", "ilsq": "the interval-LSQ midpoint",
             "sm": "the set-membership midpoint"}

    def best(noise, p):
        """The estimator(s) of lowest MSE (those within 2 % of the lowest are tied)."""
        mses = {e: table[noise][e][p]["mse"] for e in ("ols", "ilsq", "sm")}
        low = min(mses.values())
        tied = [names[e] for e, v in mses.items() if v <= 1.02 * low]
        return tied[0] + (f" (tied with {', '.join(tied[1:])})" if len(tied) > 1 else "")
    g = table["gaussian"]
    return {"u": table["uniform"], "g": g, "runs": cfg.runs, "sigma": cfg.gaussian_sigma,
            "k": cfg.gaussian_k, "outside_runs": cfg.runs - g["sm"]["L1"]["runs_within_bounds"],
            **{f"best_{n[0]}_{p}": best(n, p) for n in ("uniform", "gaussian")
               for p in ("L1", "L2")}}
