"""The prose of report.md, as a template: ``str.format_map`` fields in braces, filled by
:func:`boundfit.reproduce.report.write_report` (``s`` is summary.json's dict, so
``{s[truth][L1]:.4f}`` is the true L1; the other fields are numbers computed from it, the
tables read from their .md files, and the few sentences that depend on the results)."""

REPORT = """\
# Reproduction: *Parameter Estimation of Planar Robot Manipulator Using Interval \
Arithmetic Approach*

Everything in this folder was produced by one command:

```
{s[command]}
```

seed **{s[seed]}**, boundfit {s[boundfit_version]}, Python {s[python]}, numpy {s[numpy]}; \
{s[seconds]:.1f} s in all{quick_note}. Rerunning the command gives the same numbers (every random \
draw comes from the seed).

## The simulated experiment

| quantity | value |
|---|---|
| crank AB, nominal L1 | {L1:g} mm |
| rod BC, nominal L2 | {L2:g} mm (λ = L1/L2 = {lam:.3g}, stroke {stroke:g} mm) |
| tolerance ΔL (both links) | ±{dL:g} mm, so 2ΔL = {two_dL:g} mm |
| angles | N = {s[config][n]}, θ_k = 2πk/N over one revolution |
| measurement error | {noise_txt} |
| true lengths of the simulated part | L1* = {s[truth][L1]:.4f} mm, L2* = {s[truth][L2]:.4f} mm \
(drawn uniformly in the tolerance box) |
| a-priori box for set membership | L1 ∈ [0, {stroke:g}], L2 ∈ [0, {box_L2:g}] mm \
(no initial guess) |

The paper's own values were lost in its text; this mechanism and its units (mm) are chosen as \
explained in docs/reproduce.md: a 50/150 mm slider-crank with a ±0.5 mm general tolerance, \
measured by a sensor with a 0.5 mm one-sided error.

## Fig. 3: the mechanism and its kinematics

![Fig. 3a](fig3a_mechanism.png)

Fig. 3a draws the crank AB, the rod BC and the slider C at four crank angles, with the paths of \
the crank pin B and of the rod centre C2.
The rod is {rod_ratio:.3g} times the crank, so it always reaches the slider's axis: the assembly \
condition L2 ≥ |L1 sin θ| holds with a {margin:g} mm margin.

![Fig. 3b](fig3b_c2_path.png)

Fig. 3b: C2 = (B + C)/2 runs a closed, egg-shaped loop, {L1:g} mm high (y_C2 = L1 sin θ / 2) and \
about {stroke:g} mm long.
It is traversed once per revolution, counter-clockwise like the crank.

![Fig. 3c](fig3c_slider_position.png)

Fig. 3c: X_C(θ) (eq. 4.5) swings between {margin:g} mm (θ = 180°) and {reach:g} mm (θ = 0°).
It is not a pure cosine: the finite rod adds a second harmonic (of relative size about λ/4), \
which is what separates L1 from L2 in the fits.

## Fig. 4: the band of C2 paths and its guaranteed enclosure

![Fig. 4](fig4_c2_band.png)

Fig. 4a: boxes [x_C2] × [y_C2] from interval evaluation over {band_pieces} θ-intervals enclose \
every C2 path of a mechanism in tolerance, with noise; {inside_txt}.
Figs. 4b-c: at a given θ the natural interval evaluation of x_C2 is \
{s[fig4][width_x_natural]:.3f} mm wide on average against {s[fig4][width_x_sampled]:.3f} mm for \
the exact band of the tolerance box (the dependency effect; the centred form gives \
{s[fig4][width_x_combined]:.3f} mm).

## Table 1: the paper's interval least squares

As in the paper, the interval evaluation [X_C](θ_k) with the lengths [L ± ΔL] (eq. 4.6) plus one \
noise draw r_k per angle gives interval data S_k = [X_C]_k + r_k. Point least squares \
(`scipy.optimize.least_squares`, the two lsqcurvefit algorithms: lm = Levenberg-Marquardt, trf = \
trust region) is fitted separately to the lower bounds and to the upper bounds, starting from the \
nominal lengths; the two estimates form [L̂1], [L̂2]. The last rows are the hull of the guaranteed \
feasible set of the same data.

{table1}
**The paper's two claims** (nominal ∈ [L̂], width < 2ΔL), checked:

{claims}

Why: the lower data are the lower bounds of the interval evaluation, which lie about \
ΔL(1 + |cos θ| + λ sin²θ) below the nominal curve, not ΔL: fitting them and the upper data moves \
L2 by about ±{lm_L2[width_over_2dL]:.2f} ΔL, so [L̂2] is {L2_width_dL:.1f} ΔL wide. L1 multiplies \
cos θ, which is orthogonal to that offset over a revolution: it barely moves, and [L̂1] is \
{lm_L1[width_over_2dL]:.3f} × 2ΔL wide, far narrower than the tolerance it is meant to \
reflect.{mean_shift_note}

{fit_not_feasible}{feasible_hull}

**The claims over {claim_seeds} seeds** (the same settings, the data redrawn): a verdict from one \
seed could be luck.

{table1_seeds}
Claim 1 holds in {claim1_L1:.0f} % of the seeds for L1 and {claim1_L2:.0f} % for L2; claim 2 in \
{claim2_L1:.0f} % for L1 and {claim2_L2:.0f} % for L2 (the widths hardly depend on the draws).

![Table 1 beside the feasible sets](fig_table1_feasible.png)

Left: the feasible set of the paper's interval data (green: proved feasible, yellow: undecided \
boundary) {covers} the tolerance box (dashed); the least-squares box [L̂1] × [L̂2] is a thin \
vertical strip, too narrow in L1 and too long in L2{reaching_outside}
{point_sentence}

{point_estimates}
### The claims across tolerances

![sensitivity](fig_table1_sensitivity.png)

Claim 1 (nominal ∈ [L̂]) fails {claim1_fails_L1}, and {claim1_fails_L2} of the sweep {sweep} \
mm.{claim1_why}
Claim 2 fails for L2 at {fail2} of {n2} tolerances (width {span2} × 2ΔL) and for L1 at {fail1} \
of {n1} (width {span1} × 2ΔL): [L̂1] scales with ΔL but stays a small fraction of it, so the LSQ \
interval is not an uncertainty interval for either length.

{table1_sensitivity}
{c2_section}
## Calibration: slider offset e and encoder zero offset θ0

![calibration](fig_calibration.png)

The data come from the same lengths with a slider offset e = {cal_e[truth]:g} mm and an encoder \
zero θ0 = {theta0_deg:g}°. The 2-parameter model {two_param_verdict}
The 4-parameter feasible set ({s[calibration][four_param_boxes]} boxes, \
{s[calibration][four_param_seconds]:.1f} s, a-priori θ0 ∈ [−180°, 180°]) {cal_truth} the truth. \
It is a thin diagonal sliver in (e, θ0): both add a sin θ term to X_C (e L1/L2 and −L1 θ0), so \
only their combination is well determined: the set shows it, the interval-LSQ box (width \
{ilsq_e_width:.4f} mm in e) hides it{ilsq_misses}

{calibration}
{arm_section}
## The initial-guess study

![initial guess](fig_initial_guess.png)

(a) LM reaches the least-squares minimum from {ig2_global:.0f} % of the {ig2[guesses]} guesses \
({ig2_started:.1f} % of those where it can start); it cannot start from the {ig2[no_start]} \
guesses \
with L2 < L1 (the mechanism does not assemble, the residual is undefined) and stops elsewhere, on \
the singular edge L2 = L1 where ∂X_C/∂L2 is infinite, from {ig2[other]}.
(c) With the calibration model, {ig4[mirror]} of {ig4[guesses]} guesses end at the mirror \
solution (−L1, θ0 + π): the same motion with a negative crank, a wrong answer; {ig4[other]} \
elsewhere. (b) Set membership needs only the box and returns a set that {point_truth} \
({s[feasible_point_data][seconds]:.2f} s).

{initial_guess}
## The MSE study

![MSE](fig_mse.png)

{runs} runs per noise; each run draws true lengths in the tolerance box, N = {s[config][n]} \
measurements, and fits every estimator (LM from the nominal lengths; set membership from the \
a-priori box). Under the paper's noise 0.5·rand, OLS is biased by the noise's mean (L2 bias \
{u[ols][L2][bias]:+.3f} mm) and its 95 % interval covers L2 in {u[ols][L2][coverage_pct]:.0f} % \
of the runs; the set-membership midpoint has RMSE {u[sm][L1][rmse]:.4f} / {u[sm][L2][rmse]:.4f} \
mm (L1 / L2) against {u[ilsq][L1][rmse]:.4f} / {u[ilsq][L2][rmse]:.4f} for the interval-LSQ \
midpoint, with {u[sm][L1][coverage_pct]:.0f} % / {u[sm][L2][coverage_pct]:.0f} % coverage \
(guaranteed: the bounds hold). Lowest MSE: {best_u_L1} for L1, {best_u_L2} for L2 (bounded noise \
that reaches its bounds pins the set down faster than averaging does).
Under Gaussian noise (σ = {sigma:.3g} mm, bounds ±{k:g}σ) the lowest MSE is {best_g_L1} for L1 \
and {best_g_L2} for L2: OLS RMSE {g[ols][L1][rmse]:.4f} / {g[ols][L2][rmse]:.4f} mm against \
{g[sm][L1][rmse]:.4f} / {g[sm][L2][rmse]:.4f} for the hull midpoint; the OLS 95 % interval covers \
in {g[ols][L1][coverage_pct]:.0f} % / {g[ols][L2][coverage_pct]:.0f} % of the runs (Monte Carlo \
s.e. {g[ols][L2][coverage_se_pct]:.0f} points). The set-membership coverage is only probabilistic \
there: in {outside_runs} of {runs} runs some error left ±{k:g}σ, {g[sm][L1][empty_sets]} sets \
were empty, coverage {g[sm][L1][coverage_pct]:.0f} % / {g[sm][L2][coverage_pct]:.0f} %. The \
paper's interval LSQ covers L1 in {u[ilsq][L1][coverage_pct]:.0f} % (bounded) and \
{g[ilsq][L1][coverage_pct]:.0f} % (Gaussian) of the runs: its interval is not an uncertainty \
interval. (± values: Monte Carlo standard errors.)

{mse}
## Files

| file | content |
|---|---|
{file_rows}
| report.md | this report |
| summary.json | the key numbers, machine-readable |

## Timings

| step | seconds |
|---|---|
{timing_rows}
| **total** | {s[seconds]:.1f} |

"""
