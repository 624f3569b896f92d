"""report.md: every figure and table with two lines of interpretation, the command and seed."""

from __future__ import annotations

import math
from pathlib import Path

from .output import atomic_write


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
             f"bounds [{e_lo:.3g}, {e_hi:.3g}] mm; independent draws): {y['values']} values against X_C's {x['values']}. Both feasible sets "
             f"are paved over the a-priori box, then over their own hull to 1/"
             f"{cfg.c2_resolution} of it, so they are resolved alike and their areas compare "
             "(for two parameters the outer volume is an area).\n")
    if y["outer_area"] > 0 and x["outer_area"] > 0:
        better = "C2" if rt["area_ratio"] > 1 else "X_C"
        L.append(f"For seed {s['seed']}: C2's set has the area {y['outer_area']:.3g} mm² "
                 f"(inner {y['inner_area']:.3g}), X_C's {x['outer_area']:.3g} mm² (inner "
                 f"{x['inner_area']:.3g}): the area ratio X_C / C2 is {rt['area_ratio']:.3g}, "
                 f"{better}'s set is the smaller one. Hull widths: L1 {y['L1_width']:.4f} mm from C2 "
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
    s = summary
    c = s["config"]
    mech_L1, mech_L2, dL = c["L1"], c["L2"], c["dL"]
    truth = s["truth"]
    f4 = s["fig4"]
    fi, fp = s["feasible_interval_data"], s["feasible_point_data"]
    cal = s["calibration"]
    e_lo, e_hi = c["noise_bounds"]
    uniform = c["noise"] == "uniform"
    noise_txt = ("e = 0.5·rand, uniform on [0, 0.5] mm, exactly as in the paper "
                 "(bounds [0, 0.5] mm, guaranteed)" if uniform else
                 f"Gaussian (bounds ±{e_hi:.3g} mm = ±{cfg.gaussian_k:g}σ given to the "
                 "set-membership method; they hold only with high probability)")
    L = []
    w = L.append
    w("# Reproduction: *Parameter Estimation of Planar Robot Manipulator Using Interval "
      "Arithmetic Approach*\n")
    w("Everything in this folder was produced by one command:\n")
    w(f"```\n{s['command']}\n```\n")
    w(f"seed **{s['seed']}**, boundfit {s['boundfit_version']}, Python {s['python']}, numpy "
      f"{s['numpy']}; {s['seconds']:.1f} s in all"
      f"{' (the --quick preset: fewer angles, runs and guesses, coarser pavings)' if c['quick'] else ''}."
      " Rerunning the command gives the same numbers (every random draw comes from the seed).\n")
    w("## The simulated experiment\n")
    w("| quantity | value |\n|---|---|")
    w(f"| crank AB, nominal L1 | {mech_L1:g} mm |")
    w(f"| rod BC, nominal L2 | {mech_L2:g} mm (λ = L1/L2 = {mech_L1 / mech_L2:.3g}, stroke "
      f"{2 * mech_L1:g} mm) |")
    w(f"| tolerance ΔL (both links) | ±{dL:g} mm, so 2ΔL = {2 * dL:g} mm |")
    w(f"| angles | N = {c['n']}, θ_k = 2πk/N over one revolution |")
    w(f"| measurement error | {noise_txt} |")
    w(f"| true lengths of the simulated part | L1* = {truth['L1']:.4f} mm, L2* = "
      f"{truth['L2']:.4f} mm (drawn uniformly in the tolerance box) |")
    w(f"| a-priori box for set membership | L1 ∈ [0, {2 * mech_L1:g}], L2 ∈ [0, {2 * mech_L2:g}] "
      "mm (no initial guess) |\n")
    w("The paper's own values were lost in its text; this mechanism and its units (mm) are "
      "chosen as explained in docs/reproduce.md: a 50/150 mm slider-crank with a ±0.5 mm "
      "general tolerance, measured by a sensor with a 0.5 mm one-sided error.\n")

    w("## Fig. 3: the mechanism and its kinematics\n")
    w("![Fig. 3a](fig3a_mechanism.png)\n")
    w("Fig. 3a draws the crank AB, the rod BC and the slider C at four crank angles, with the "
      "paths of the crank pin B and of the rod centre C2.")
    w(f"The rod is {mech_L2 / mech_L1:.3g} times the crank, so it always reaches the slider's "
      f"axis: the assembly condition L2 ≥ |L1 sin θ| holds with a {mech_L2 - mech_L1:g} mm "
      "margin.\n")
    w("![Fig. 3b](fig3b_c2_path.png)\n")
    w(f"Fig. 3b: C2 = (B + C)/2 runs a closed, egg-shaped loop, {mech_L1:g} mm high "
      f"(y_C2 = L1 sin θ / 2) and about {2 * mech_L1:g} mm long.")
    w("It is traversed once per revolution, counter-clockwise like the crank.\n")
    w("![Fig. 3c](fig3c_slider_position.png)\n")
    w(f"Fig. 3c: X_C(θ) (eq. 4.5) swings between {mech_L2 - mech_L1:g} mm (θ = 180°) and "
      f"{mech_L2 + mech_L1:g} mm (θ = 0°).")
    w("It is not a pure cosine: the finite rod adds a second harmonic (of relative size "
      "about λ/4), which is what separates L1 from L2 in the fits.\n")

    w("## Fig. 4: the band of C2 paths and its guaranteed enclosure\n")
    w("![Fig. 4](fig4_c2_band.png)\n")
    inside_txt = (f"{100 * f4['inside_boxes']:.1f} % of the sample points lie in their box"
                  + (" (100 % is guaranteed: the boxes are rigorous interval evaluations over "
                     "θ-intervals with the lengths as intervals [L − ΔL, L + ΔL] and the noise "
                     "as [0, 0.5]/2)" if f4["guaranteed"] else
                     " (the ±kσ noise bound makes the enclosure probabilistic)"))
    w(f"Fig. 4a: boxes [x_C2] × [y_C2] from interval evaluation over {cfg.band_pieces} "
      f"θ-intervals enclose every C2 path of a mechanism in tolerance, with noise; "
      f"{inside_txt}.")
    w(f"Figs. 4b-c: at a given θ the natural interval evaluation of x_C2 is "
      f"{f4['width_x_natural']:.3f} mm wide on average against {f4['width_x_sampled']:.3f} mm for "
      f"the exact band of the tolerance box (the dependency effect; the centred form gives "
      f"{f4['width_x_combined']:.3f} mm).\n")

    w("## Table 1: the paper's interval least squares\n")
    w("As in the paper, the interval evaluation [X_C](θ_k) with the lengths [L ± ΔL] (eq. 4.6) "
      "plus one noise draw r_k per angle gives interval data S_k = [X_C]_k + r_k. Point least "
      "squares (`scipy.optimize.least_squares`, the two lsqcurvefit algorithms: lm = "
      "Levenberg-Marquardt, trf = trust region) is fitted separately to the lower bounds and to "
      "the upper bounds, starting from the nominal lengths; the two estimates form [L̂1], [L̂2]. "
      "The last rows are the hull of the guaranteed feasible set of the same data.\n")
    w(_read(out, "table1.md"))
    w("**The paper's two claims** (nominal ∈ [L̂], width < 2ΔL), checked:\n")
    L.extend(claims_verdict(s))
    w("")
    l1 = _row(s["table1"], method="lm", parameter="L1")
    l2 = _row(s["table1"], method="lm", parameter="L2")
    w(f"Why: the lower data are the lower bounds of the interval evaluation, which lie about "
      f"ΔL(1 + |cos θ| + λ sin²θ) below the nominal curve, not ΔL: fitting them and the upper "
      f"data moves L2 by about ±{l2['width_over_2dL']:.2f} ΔL, so [L̂2] is "
      f"{2 * l2['width_over_2dL']:.1f} ΔL wide. L1 multiplies cos θ, which is orthogonal to that "
      f"offset over a revolution: it barely moves, and [L̂1] is {l1['width_over_2dL']:.3f} × 2ΔL "
      "wide, far narrower than the tolerance it is meant to reflect."
      + (" The mean 0.25 mm of 0.5·rand shifts both fits up; at small ΔL it pushes the nominal "
         "L2 out of [L̂2] (table below).\n" if uniform else "\n"))
    fpf = fi.get("fit_points_feasible", {}).get("lm")
    if fpf is not None and not (fpf["lower"] and fpf["upper"]):
        bad = [k for k in ("lower", "upper") if not fpf[k]]
        w(f"Worse, the least-squares fit{'s' if len(bad) > 1 else ''} to the "
          f"{' and '.join(bad)} data {'are' if len(bad) > 1 else 'is'} **not consistent with "
          "the data at all**: the point lies outside the guaranteed feasible set (no length pair "
          "there explains every measurement within the error bounds).\n")
    hull = fi["hull"]
    if hull["L1"] is not None:
        w(f"The guaranteed feasible set of the same data has the hull L1 ∈ "
          f"{_iv(*hull['L1'])}, L2 ∈ {_iv(*hull['L2'])} mm ({fi['boxes']} boxes, {fi['status']}, "
          f"{fi['seconds']:.2f} s). "
          + ("It contains the whole tolerance box, as it must" +
             ("" if uniform else " whenever the noise stays within its ±kσ bounds") +
             ": every mechanism in tolerance explains these data, so an interval narrower than "
             "2ΔL (claim 2) cannot contain all of them. " if fi["tolerance_box_inside"] else
             "It does not contain the whole tolerance box (the noise bounds were exceeded). "))
    else:
        w("The feasible set of the same data is empty (the noise left its bounds).")
    w("")
    w(f"**The claims over {cfg.claim_seeds} seeds** (the same settings, the data redrawn): a "
      "verdict from one seed could be luck.\n")
    w(_read(out, "table1_seeds.md"))
    sl = {(r["method"], r["parameter"]): r for r in s["table1_seeds"]}
    w(f"Claim 1 holds in {100 * sl[('lm', 'L1')]['nominal_inside_share']:.0f} % of the seeds for "
      f"L1 and {100 * sl[('lm', 'L2')]['nominal_inside_share']:.0f} % for L2; claim 2 in "
      f"{100 * sl[('lm', 'L1')]['width_below_2dL_share']:.0f} % for L1 and "
      f"{100 * sl[('lm', 'L2')]['width_below_2dL_share']:.0f} % for L2 (the widths hardly depend "
      "on the draws).\n")
    w("![Table 1 beside the feasible sets](fig_table1_feasible.png)\n")
    leaves = fpf is not None and not (fpf["lower"] and fpf["upper"])
    w("Left: the feasible set of the paper's interval data (green: proved feasible, yellow: "
      "undecided boundary) " + ("covers" if fi["tolerance_box_inside"] else "does not cover") +
      " the tolerance box (dashed); the least-squares box [L̂1] × [L̂2] is a thin vertical "
      "strip, too narrow in L1 and too long in L2" +
      (", reaching outside the feasible set." if leaves else "."))
    hp = fp["hull"]
    pe = s["point_estimates"]
    ols_out = [r["parameter"] for r in pe if r["estimator"].startswith("OLS")
               and not r["truth_inside"]]
    sm_err = max(abs(r["error"]) for r in pe if r["estimator"].startswith("set"))
    ols_err = max(abs(r["error"]) for r in pe if r["estimator"].startswith("OLS"))
    if hp["L1"] is not None:
        w(f"Right: for point data of one manufactured mechanism (y = X_C(L*) + e) the feasible "
          f"set is small (L1 ∈ {_iv(*hp['L1'])}, L2 ∈ {_iv(*hp['L2'])} mm, {fp['boxes']} boxes, "
          f"{fp['seconds']:.2f} s) and {'contains' if fp['truth_inside'] else 'does **not** contain'}"
          f" the true lengths; its midpoint is within {sm_err:.4f} mm of them, OLS within "
          f"{ols_err:.4f} mm"
          + (f", and the OLS 95 % interval misses the true {' and '.join(ols_out)}"
             f"{' (the noise has a non-zero mean)' if uniform else ''}." if ols_out else
             ", and the OLS 95 % intervals contain them.") + "\n")
    else:
        w("Right: for point data of one mechanism the feasible set is empty.\n")
    w(_read(out, "point_estimates.md"))
    w("### The claims across tolerances\n")
    w("![sensitivity](fig_table1_sensitivity.png)\n")
    sens = s["sensitivity"]
    def failing(param, zero):
        return sorted({r["dL"] for r in sens if r["parameter"] == param
                       and not r["nominal_inside"] and ("zero" in r["noise"]) == zero})

    def dls(v):
        return "{" + ", ".join(f"{d:g}" for d in v) + "} mm" if v else "no ΔL"
    parts = []
    for p in ("L1", "L2"):
        f, z = failing(p, False), failing(p, True)
        txt = f"for {p} at {dls(f)}"
        if uniform:
            txt += f" (with the draws shifted to zero mean: at {dls(z)})"
        parts.append(txt)
    w(f"Claim 1 (nominal ∈ [L̂]) fails {parts[0]}, and {parts[1]} of the sweep "
      f"{{{', '.join(f'{d:g}' for d in cfg.dL_sweep)}}} mm."
      + (" For L2 the failures at small ΔL come from the mean 0.25 mm of 0.5·rand, which "
         "shifts both fits up by more than the narrow interval's half-width; for L1 the interval "
         "is so narrow (a few hundredths of ΔL) that the noise alone moves it off the nominal "
         "value." if uniform else ""))
    main = [r for r in sens if "zero" not in r["noise"]]
    r2 = [r["width_over_2dL"] for r in main if r["parameter"] == "L2"]
    r1 = [r["width_over_2dL"] for r in main if r["parameter"] == "L1"]
    fail2 = sum(not r["width_below_2dL"] for r in main if r["parameter"] == "L2")
    fail1 = sum(not r["width_below_2dL"] for r in main if r["parameter"] == "L1")
    def span(v, d):
        a, b = f"{min(v):.{d}f}", f"{max(v):.{d}f}"
        return a if a == b else f"{a}-{b}"
    w(f"Claim 2 fails for L2 at {fail2} of {len(r2)} tolerances (width {span(r2, 2)} × 2ΔL) "
      f"and for L1 at {fail1} of {len(r1)} (width {span(r1, 3)} × 2ΔL): [L̂1] scales with ΔL but stays a small fraction of it, so the LSQ "
      "interval is not an uncertainty interval for either length.\n")
    w(_read(out, "table1_sensitivity.md"))

    L.extend(c2_section(out, s, cfg))
    w("## Calibration: slider offset e and encoder zero offset θ0\n")
    w("![calibration](fig_calibration.png)\n")
    rows = {r["parameter"]: r for r in cal["rows"]}
    w(f"The data come from the same lengths with a slider offset e = {rows['e']['truth']:g} mm "
      f"and an encoder zero θ0 = {math.degrees(rows['theta0']['truth']):g}°. The 2-parameter model "
      + ("is **proved inconsistent** with them (empty feasible set), while its least-squares "
         f"fit returns lengths without complaint (RMS residual {cal['two_param_ols_rms']:.3f} mm)."
         if cal["two_param_empty"] else
         "is not proved inconsistent at this N (its feasible set is not empty)."))
    w(f"The 4-parameter feasible set ({cal['four_param_boxes']} boxes, "
      f"{cal['four_param_seconds']:.1f} s, a-priori θ0 ∈ [−180°, 180°]) "
      f"{'contains' if cal['truth_inside'] else 'does **not** contain'} the truth. It is a thin "
      "diagonal sliver in (e, θ0): both add a sin θ term to X_C (e L1/L2 and −L1 θ0), so only "
      "their combination is well determined: the set shows it, the interval-LSQ box (width "
      f"{(rows['e']['ilsq_hi'] - rows['e']['ilsq_lo']):.4f} mm in e) hides it"
      + (" and misses the true e." if not rows["e"]["ilsq_truth_inside"] else ".") + "\n")
    w(_read(out, "calibration.md"))

    L.extend(arm_section(out, s))
    w("## The initial-guess study\n")
    w("![initial guess](fig_initial_guess.png)\n")
    ig2, ig4 = s["initial_guess"]
    w(f"(a) LM reaches the least-squares minimum from {100 * ig2['global_share']:.0f} % of the "
      f"{ig2['guesses']} guesses ({100 * ig2['global_share_of_started']:.1f} % of those where it "
      f"can start); it cannot start from the {ig2['no_start']} guesses with L2 < L1 (the "
      "mechanism does not assemble, the residual is undefined) and stops elsewhere, on the "
      f"singular edge L2 = L1 where ∂X_C/∂L2 is infinite, from {ig2['other']}.")
    w(f"(c) With the calibration model, {ig4['mirror']} of {ig4['guesses']} guesses end at the "
      f"mirror solution (−L1, θ0 + π): the same motion with a negative crank, a wrong answer; "
      f"{ig4['other']} elsewhere. (b) Set membership needs only the box and returns a set that "
      + ("contains the truth" if fp["truth_inside"] else "does **not** contain the truth") +
      f" ({fp['seconds']:.2f} s).\n")
    w(_read(out, "initial_guess.md"))

    w("## The MSE study\n")
    w("![MSE](fig_mse.png)\n")
    mse = s["mse"]

    def m(noise, est, p, key):
        return _row(mse, noise=noise, estimator=est, parameter=p)[key]
    names = {"ols": "OLS", "ilsq": "the interval-LSQ midpoint", "sm": "the set-membership midpoint"}

    def best(noise, p):
        """The estimator(s) of lowest MSE (those within 2 % of the lowest are tied)."""
        mses = {e: m(noise, e, p, "mse") for e in ("ols", "ilsq", "sm")}
        low = min(mses.values())
        tied = [names[e] for e, v in mses.items() if v <= 1.02 * low]
        return tied[0] + (f" (tied with {', '.join(tied[1:])})" if len(tied) > 1 else "")
    w(f"{cfg.runs} runs per noise; each run draws true lengths in the tolerance box, N = {c['n']} "
      "measurements, and fits every estimator (LM from the nominal lengths; set membership from "
      "the a-priori box). Under the paper's noise 0.5·rand, OLS is biased by the noise's mean "
      f"(L2 bias {m('uniform', 'ols', 'L2', 'bias'):+.3f} mm) and its 95 % interval covers L2 in "
      f"{100 * m('uniform', 'ols', 'L2', 'coverage'):.0f} % of the runs; the set-membership "
      f"midpoint has RMSE {m('uniform', 'sm', 'L1', 'rmse'):.4f} / "
      f"{m('uniform', 'sm', 'L2', 'rmse'):.4f} mm (L1 / L2) against "
      f"{m('uniform', 'ilsq', 'L1', 'rmse'):.4f} / {m('uniform', 'ilsq', 'L2', 'rmse'):.4f} for "
      f"the interval-LSQ midpoint, with {100 * m('uniform', 'sm', 'L1', 'coverage'):.0f} % / "
      f"{100 * m('uniform', 'sm', 'L2', 'coverage'):.0f} % coverage (guaranteed: the bounds "
      f"hold). Lowest MSE: {best('uniform', 'L1')} for L1, {best('uniform', 'L2')} for L2 "
      "(bounded noise that reaches its bounds pins the set down faster than averaging does).")
    empties = m("gaussian", "sm", "L1", "empty_sets")
    within = m("gaussian", "sm", "L1", "runs_within_bounds")
    w(f"Under Gaussian noise (σ = {cfg.gaussian_sigma:.3g} mm, bounds ±{cfg.gaussian_k:g}σ) the "
      f"lowest MSE is {best('gaussian', 'L1')} for L1 and {best('gaussian', 'L2')} for L2: "
      f"OLS RMSE {m('gaussian', 'ols', 'L1', 'rmse'):.4f} / "
      f"{m('gaussian', 'ols', 'L2', 'rmse'):.4f} mm against "
      f"{m('gaussian', 'sm', 'L1', 'rmse'):.4f} / {m('gaussian', 'sm', 'L2', 'rmse'):.4f} for the "
      f"hull midpoint; the OLS 95 % interval covers in "
      f"{100 * m('gaussian', 'ols', 'L1', 'coverage'):.0f} % / "
      f"{100 * m('gaussian', 'ols', 'L2', 'coverage'):.0f} % of the runs (Monte Carlo s.e. "
      f"{100 * m('gaussian', 'ols', 'L2', 'coverage_se'):.0f} points). "
      f"The set-membership coverage is only probabilistic there: in "
      f"{cfg.runs - within} of {cfg.runs} runs some error left ±{cfg.gaussian_k:g}σ, {empties} "
      f"sets were empty, coverage {100 * m('gaussian', 'sm', 'L1', 'coverage'):.0f} % / "
      f"{100 * m('gaussian', 'sm', 'L2', 'coverage'):.0f} %. The paper's interval LSQ covers L1 in "
      f"{100 * m('uniform', 'ilsq', 'L1', 'coverage'):.0f} % (bounded) and "
      f"{100 * m('gaussian', 'ilsq', 'L1', 'coverage'):.0f} % (Gaussian) of the runs: its interval "
      "is not an uncertainty interval. (± values: Monte Carlo standard errors.)\n")
    w(_read(out, "mse.md"))

    w("## Files\n")
    w("| file | content |\n|---|---|")
    for name in sorted(files):
        w(f"| [{name}]({name}) | {files[name]} |")
    w("| report.md | this report |")
    w("| summary.json | the key numbers, machine-readable |\n")
    w("## Timings\n")
    w("| step | seconds |\n|---|---|")
    for k, v in s["timings"].items():
        w(f"| {k} | {v:.1f} |")
    for k, v in s.get("sub_timings", {}).items():
        w(f"| … of which {k} | {v:.1f} |")
    w(f"| **total** | {s['seconds']:.1f} |\n")
    return atomic_write(Path(out) / "report.md", "\n".join(L) + "\n")
