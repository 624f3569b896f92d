"""The figures of the reproduction: each function returns a matplotlib Figure, drawn on
a :class:`matplotlib.figure.Figure` (no pyplot, no backend chosen or switched: the
caller's matplotlib state is left alone) in this module's style, with matplotlib
imported on first use."""

from __future__ import annotations

import functools
import math

import numpy as np

from ..models.slider_crank import positions, rod_centre, slider_position
from ..paving.result import box_collection
from .studies import CLASS_LABELS, CLASSES, ESTIMATOR_SHORT, ESTIMATORS, PARAMS

INNER, BOUNDARY = "#2ca02c", "#f2c200"
COLORS = {"ols": "#1f77b4", "ilsq": "#d62728", "sm": "#2ca02c"}
STYLE = {"font.size": 9, "axes.titlesize": 10, "axes.grid": True, "grid.alpha": 0.3,
         "legend.fontsize": 8, "figure.dpi": 100}


def _styled(draw):
    """A figure function drawn in STYLE (rc_context: for its own artists only)."""
    @functools.wraps(draw)
    def styled(*args, **kwargs):
        import matplotlib
        with matplotlib.rc_context(STYLE):
            return draw(*args, **kwargs)
    return styled


def _figure(figsize, layout="constrained"):
    from matplotlib.figure import Figure
    return Figure(figsize=figsize, layout=layout)


def _subplots(nrows=1, ncols=1, figsize=None, layout="constrained", **kw):
    """(Figure, axes) as pyplot.subplots gives them, on a Figure of our own."""
    fig = _figure(figsize, layout)
    return fig, fig.subplots(nrows, ncols, **kw)


def _colormap(name: str):
    import matplotlib
    return matplotlib.colormaps[name]


def _deg(theta):
    return np.degrees(theta)


# --- Fig. 3 -------------------------------------------------------------------------------
@_styled
def fig3a(mech, angles_deg=(30, 110, 200, 300)):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle
    fig, ax = _subplots(figsize=(8.0, 3.9), layout="constrained")
    th = np.linspace(0, 2 * np.pi, 361)
    path = positions(th, mech.L1, mech.L2)
    ax.plot(*path["B"].T, ":", color="0.5", lw=1, label="path of B (crank pin)")
    ax.plot(*path["C2"].T, "--", color="#9467bd", lw=1.2, label="path of C2 (rod centre)")
    ax.axhline(0, color="0.3", lw=0.8)
    colors = _colormap("viridis")(np.linspace(0, 0.85, len(angles_deg)))
    for a, c in zip(angles_deg, colors):
        p = positions(np.radians(a), mech.L1, mech.L2)
        A, B, C, C2 = (p[k] for k in ("A", "B", "C", "C2"))
        ax.plot([A[0], B[0]], [A[1], B[1]], "-", color=c, lw=3, solid_capstyle="round")
        ax.plot([B[0], C[0]], [B[1], C[1]], "-", color=c, lw=2, solid_capstyle="round")
        ax.add_patch(Rectangle((C[0] - 9, -5), 18, 10, facecolor=c, alpha=0.35, edgecolor=c))
        ax.plot(*B, "o", color=c, ms=5)
        ax.plot(*C2, "s", color=c, ms=5)
        ax.annotate(f"θ = {a}°", B, textcoords="offset points", xytext=(4, 6 if B[1] >= 0
                                                                          else -12),
                    color=c, fontsize=8)
    ax.plot(0, 0, "ko", ms=7)
    ax.annotate("A", (0, 0), textcoords="offset points", xytext=(-12, -10))
    ax.add_patch(Rectangle((mech.L2 - mech.L1 - 12, -8.5), 2 * mech.L1 + 24, 3.5,
                           facecolor="0.85", edgecolor="0.5", hatch="///", zorder=0))
    handles = [Line2D([], [], color="k", lw=3, label=f"crank AB, L1 = {mech.L1:g} mm"),
               Line2D([], [], color="k", lw=2, label=f"rod BC, L2 = {mech.L2:g} mm"),
               Line2D([], [], marker="s", ls="", color="k", label="C2 = (B + C)/2"),
               Patch(facecolor="0.6", alpha=0.5, label="slider C on the x axis")]
    ax.legend(handles=ax.get_legend_handles_labels()[0][:0] + handles +
              ax.get_legend_handles_labels()[0], loc="upper right", ncol=2, fontsize=7.5)
    ax.set_aspect("equal")
    ax.set_xlim(-mech.L1 - 15, mech.L1 + mech.L2 + 25)
    ax.set_ylim(-mech.L1 - 12, mech.L1 + 38)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("Fig. 3a  The slider-crank at a few crank angles θ")
    return fig


@_styled
def fig3b(mech):
    from matplotlib.collections import LineCollection
    fig, ax = _subplots(figsize=(6.4, 3.6), layout="constrained")
    th = np.linspace(0, 2 * np.pi, 721)
    x, y = rod_centre(th, mech.L1, mech.L2)
    pts = np.stack([x, y], -1)
    segs = np.stack([pts[:-1], pts[1:]], 1)
    lc = LineCollection(segs, cmap="twilight", array=_deg(th[:-1]), lw=2.5)
    ax.add_collection(lc)
    cb = fig.colorbar(lc, ax=ax, pad=0.02)
    cb.set_label("crank angle θ (°)")
    for a in (0, 90, 180, 270):
        xa, ya = rod_centre(np.radians(a), mech.L1, mech.L2)
        ax.plot(xa, ya, "ko", ms=4)
        ax.annotate(f"{a}°", (xa, ya), textcoords="offset points",
                    xytext=(6, -10 if a == 270 else 4))
    i = 40
    ax.annotate("", pts[i + 6], pts[i], arrowprops=dict(arrowstyle="->", color="k"))
    ax.set_aspect("equal")
    ax.set_xlim(x.min() - 8, x.max() + 8)
    ax.set_ylim(y.min() - 6, y.max() + 6)
    ax.set_xlabel("x_C2 (mm)")
    ax.set_ylabel("y_C2 (mm)")
    ax.set_title("Fig. 3b  Closed path of the rod centre C2 over one revolution")
    return fig


@_styled
def fig3c(mech):
    fig, ax = _subplots(figsize=(6.4, 3.4), layout="constrained")
    th = np.linspace(0, 2 * np.pi, 721)
    ax.plot(_deg(th), slider_position(th, mech.L1, mech.L2), color="#1f77b4", lw=2,
            label="X_C(θ) = L1 cos θ + √(L2² − (L1 sin θ)²)")
    ax.axhline(mech.L1 + mech.L2, color="0.4", ls=":", lw=1)
    ax.axhline(mech.L2 - mech.L1, color="0.4", ls=":", lw=1)
    ax.annotate(f"top dead centre L2 + L1 = {mech.L1 + mech.L2:g} mm", (185, mech.L1 + mech.L2),
                textcoords="offset points", xytext=(0, -12), fontsize=8)
    ax.annotate(f"bottom dead centre L2 − L1 = {mech.L2 - mech.L1:g} mm", (5, mech.L2 - mech.L1),
                textcoords="offset points", xytext=(0, 4), fontsize=8)
    ax.set_xlim(0, 360)
    ax.set_xticks(range(0, 361, 45))
    ax.set_xlabel("crank angle θ (°)")
    ax.set_ylabel("slider position X_C (mm)")
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 0.12))
    ax.set_title(f"Fig. 3c  Slider position over one revolution (stroke {mech.stroke:g} mm)")
    return fig


# --- Fig. 4 -------------------------------------------------------------------------------
@_styled
def fig4(band: dict, mech, noise):
    from matplotlib.collections import PatchCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle
    fig = _figure(figsize=(11.5, 8.2), layout="constrained")
    gs = fig.add_gridspec(2, 2, height_ratios=[1.15, 1], width_ratios=[1.55, 1])
    ax = fig.add_subplot(gs[0, 0])
    bx, by = band["box_x"], band["box_y"]
    rects = [Rectangle((a, c), b - a, d - c) for a, b, c, d in zip(bx.lo, bx.hi, by.lo, by.hi)]
    sx, sy = band["samples"]
    nx, ny = band["nominal"]
    tag = "guaranteed" if band["guaranteed"] else f"noise bound ±{noise.k:g}σ: probabilistic"

    def draw(a, lw=0.6):
        a.add_collection(PatchCollection(rects, facecolor="#aec7e8", edgecolor="#1f77b4",
                                         lw=0.3, alpha=0.55))
        for i in range(sx.shape[0]):
            a.plot(sx[i], sy[i], "-", color="#d62728", lw=lw, alpha=0.6)
        a.plot(nx, ny, "k-", lw=0.9)

    draw(ax)
    ax.set_aspect("equal")
    ax.set_xlim(bx.lo.min() - 4, bx.hi.max() + 4)
    ax.set_ylim(by.lo.min() - 4, by.hi.max() + 4)
    ax.set_xlabel("x_C2 (mm)")
    ax.set_ylabel("y_C2 (mm)")
    ax.set_title(f"Fig. 4a  C2 paths, lengths L ± {mech.dL:g} mm and noise {noise.short}:\n"
                 f"interval boxes over {len(rects)} θ-intervals ({tag}), "
                 f"{sx.shape[0]} sample mechanisms")
    handles = [Patch(facecolor="#aec7e8", edgecolor="#1f77b4",
                     label="interval boxes [x_C2] × [y_C2]"),
               Line2D([], [], color="#d62728", lw=1, label="sample paths (lengths in "
                                                          "tolerance, noise)"),
               Line2D([], [], color="k", lw=1, label="nominal path")]
    ax.legend(handles=handles, loc="center", fontsize=7.5)
    # zoom on the top of the path (theta near 90 degrees)
    k = np.argmin(np.abs(band["theta"] - np.pi / 2))
    cx, cy = nx[k], ny[k]
    zx, zy = 3.0, 0.6
    ax.add_patch(Rectangle((cx - zx, cy - zy), 2 * zx, 2 * zy, fill=False, ec="k", lw=1))
    ax.annotate("zoom →", (cx + zx, cy + zy), textcoords="offset points", xytext=(4, 2),
                fontsize=7.5)
    ins = fig.add_subplot(gs[0, 1])
    draw(ins, lw=0.9)
    ins.set_xlim(cx - zx, cx + zx)
    ins.set_ylim(cy - zy, cy + zy)
    ins.set_xlabel("x_C2 (mm)")
    ins.set_ylabel("y_C2 (mm)")
    ins.set_title("zoom near θ = 90° (top of the path);\none box per θ-interval", fontsize=9)

    th = _deg(band["theta"])
    px, py = band["point_x"], band["point_y"]
    for j, (lo, hi, nom, smp, lab) in enumerate(((px.lo, px.hi, nx, sx, "x_C2"),
                                                 (py.lo, py.hi, ny, sy, "y_C2"))):
        a = fig.add_subplot(gs[1, j])
        a.fill_between(th, lo - nom, hi - nom, color="#aec7e8", alpha=0.8,
                       label=f"enclosure [{lab}] − nominal at each θ")
        for i in range(smp.shape[0]):
            a.plot(th, smp[i] - nom, "-", color="#d62728", lw=0.5, alpha=0.5,
                   label="sample mechanisms" if i == 0 else None)
        a.axhline(0, color="k", lw=0.8)
        a.set_xlim(0, 360)
        a.set_xticks(range(0, 361, 90))
        a.set_xlabel("crank angle θ (°)")
        a.set_ylabel(f"{lab} − nominal (mm)")
        a.set_title(f"Fig. 4{'bc'[j]}  {lab} − nominal path"
                    + (" (the noise adds e/2)" if j == 0 else " (no noise in y)"))
        a.legend(loc="upper right", fontsize=7)
    return fig


# --- Table 1 and the feasible sets --------------------------------------------------------
def _paving(ax, fs, dims=(0, 1), scale=(1.0, 1.0)):
    for boxes, color in ((fs.boundary, BOUNDARY), (fs.inner, INNER)):
        if boxes.shape[0]:
            ax.add_collection(box_collection(boxes, *dims, scale, facecolor=color,
                                             edgecolor="none"))


def _rect(ax, lo, hi, **kw):
    from matplotlib.patches import Rectangle
    ax.add_patch(Rectangle((lo[0], lo[1]), hi[0] - lo[0], hi[1] - lo[1], fill=False, **kw))


@_styled
def fig_table1(t1: dict, point: dict, mech, truth, noise):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    fig, axes = _subplots(1, 2, figsize=(11.5, 5.0), layout="constrained")
    ax = axes[0]
    fs = t1["feasible"]
    _paving(ax, fs)
    tb = mech.tolerance_box()
    _rect(ax, (tb["L1"][0], tb["L2"][0]), (tb["L1"][1], tb["L2"][1]), ec="k", ls="--", lw=1.2)
    styles = {"lm": dict(ec="#d62728", lw=2.0), "trf": dict(ec="#1f77b4", lw=1.2, ls=":")}
    for m, f in t1["fits"].items():
        _rect(ax, f.lo, f.hi, **styles[m])
    ax.plot(mech.L1, mech.L2, "k+", ms=12, mew=2)
    h = fs.hull()
    if h["L1"] is not None:
        (a0, a1), (b0, b1) = h["L1"], h["L2"]
        ax.set_xlim(a0 - 0.15 * (a1 - a0), a1 + 0.15 * (a1 - a0))
        ax.set_ylim(b0 - 0.15 * (b1 - b0), b1 + 0.35 * (b1 - b0))
    handles = [Patch(color=INNER, label="feasible set: inner (proved)"),
               Patch(color=BOUNDARY, label="feasible set: boundary (undecided)"),
               Line2D([], [], color="k", ls="--", label=f"tolerance box L ± {mech.dL:g} mm"),
               Line2D([], [], color="#d62728", lw=2, label="[L̂1] × [L̂2], LSQ method lm"),
               Line2D([], [], color="#1f77b4", ls=":", label="[L̂1] × [L̂2], LSQ method trf"),
               Line2D([], [], marker="+", color="k", ls="", ms=10, label="nominal lengths")]
    ax.legend(handles=handles, loc="upper left", fontsize=7.5, ncol=2)
    ax.set_xlabel("L1, crank (mm)")
    ax.set_ylabel("L2, rod (mm)")
    ax.set_title("(a) the paper's interval data [X_C] + r: every length in tolerance is feasible")

    ax = axes[1]
    fs = point["feasible"]
    _paving(ax, fs)
    il, ci, ols = point["ilsq"], point["ci"], point["ols"]
    _rect(ax, il.lo, il.hi, ec="#d62728", lw=2)
    _rect(ax, ci[0], ci[1], ec="#1f77b4", lw=1.2, ls="--")
    ax.plot(*ols.x, "o", color="#1f77b4", ms=5)
    ax.plot(*il.mid, "s", color="#d62728", ms=5, mfc="none")
    ax.plot(*truth, "k*", ms=12)
    pts = np.array([truth, ols.x, il.lo, il.hi, ci[0], ci[1]])
    hl = fs.hull()
    if hl["L1"] is not None:
        pts = np.vstack([pts, [hl["L1"][0], hl["L2"][0]], [hl["L1"][1], hl["L2"][1]]])
    lo, hi = pts.min(0), pts.max(0)
    pad = 0.12 * (hi - lo) + 1e-3
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + 2.5 * pad[1])
    handles = [Patch(color=INNER, label="feasible set (inner)"),
               Patch(color=BOUNDARY, label="feasible set (boundary)"),
               Line2D([], [], marker="*", color="k", ls="", ms=10, label="true lengths L*"),
               Line2D([], [], marker="o", color="#1f77b4", ls="", label="OLS estimate"),
               Line2D([], [], color="#1f77b4", ls="--", label="OLS 95% confidence box"),
               Line2D([], [], color="#d62728", lw=2, label="interval LSQ [L̂1] × [L̂2]")]
    ax.legend(handles=handles, loc="upper left", fontsize=7.5, ncol=2)
    ax.set_xlabel("L1, crank (mm)")
    ax.set_ylabel("L2, rod (mm)")
    ax.set_title(f"(b) one mechanism measured with {noise.short}: point data y = X_C(L*) + e")
    fig.suptitle("Table 1 beside the guaranteed feasible sets (set inversion with boundfit)",
                 fontsize=11)
    return fig


@_styled
def fig_sensitivity(rows: list[dict], mech):
    """[L_hat] relative to the nominal value in units of dL: claim 1 holds where the band
    covers 0, claim 2 where it is narrower than the +-1 lines are apart."""
    fig, axes = _subplots(1, 2, figsize=(11, 4.3), layout="constrained")
    variants = list(dict.fromkeys(r["noise"] for r in rows))
    for ax, p in zip(axes, PARAMS):
        for v, style, color in zip(variants, ("-", "--"), ("#d62728", "#9467bd")):
            sel = [r for r in rows if r["parameter"] == p and r["noise"] == v]
            dL = np.array([r["dL"] for r in sel])
            lo = np.array([(r["estimate_lo"] - r["nominal"]) / r["dL"] for r in sel])
            hi = np.array([(r["estimate_hi"] - r["nominal"]) / r["dL"] for r in sel])
            ax.fill_between(dL, lo, hi, alpha=0.25 if style == "-" else 0.12, color=color,
                            label=f"[L̂{p[1]}], noise {v}")
            ax.plot(dL, lo, style, color=color, lw=1, marker="o", ms=3)
            ax.plot(dL, hi, style, color=color, lw=1, marker="o", ms=3)
        ax.axhspan(-1, 1, color="0.5", alpha=0.08)
        ax.axhline(1, color="k", ls=":", lw=1, label="± ΔL: the tolerance (width 2ΔL)")
        ax.axhline(-1, color="k", ls=":", lw=1)
        ax.axhline(0, color="k", lw=1, label="nominal value")
        ax.axvline(mech.dL, color="0.5", lw=0.8, ls="-.", label=f"default ΔL = {mech.dL:g} mm")
        ax.set_xscale("log")
        ax.set_xlabel("tolerance ΔL (mm)")
        ax.set_ylabel(f"(estimate − nominal {p}) / ΔL")
        ax.set_title(f"{p}: claim 1 holds where the band covers 0,\n"
                     "claim 2 where it is narrower than the dotted lines are apart")
        ax.legend(fontsize=7, loc="best")
    fig.suptitle("Table 1's claims across tolerances (LM), in units of ΔL", fontsize=11)
    return fig


# --- the MSE study ------------------------------------------------------------------------
@_styled
def fig_mse(mse: dict, noises: dict, n: int):
    from matplotlib.patches import Patch
    fig, axes = _subplots(2, 3, figsize=(12.5, 7.2), layout="constrained",
                          gridspec_kw={"width_ratios": [1, 1, 1.15]})
    truth = mse["truth"]
    for i, (name, noise) in enumerate(noises.items()):
        runs = mse["runs"]
        for j, p in enumerate(PARAMS):
            ax = axes[i, j]
            data, labels = [], []
            for est in ESTIMATORS:
                x = np.array([r[name][est][0][j] for r in runs]) - truth[:, j]
                data.append(x[np.isfinite(x)])
                row = next(r for r in mse["rows"] if r["noise"] == name and r["estimator"] == est
                           and r["parameter"] == p)
                labels.append(f"{ESTIMATOR_SHORT[est]}\nRMSE {row['rmse']:.3g}")
            bp = ax.boxplot(data, tick_labels=labels, patch_artist=True, widths=0.55,
                            showfliers=True, flierprops=dict(ms=2))
            for patch, est in zip(bp["boxes"], ESTIMATORS):
                patch.set_facecolor(COLORS[est])
                patch.set_alpha(0.45)
            ax.axhline(0, color="k", lw=0.8)
            ax.set_ylabel(f"estimate − true {p} (mm)")
            ax.set_title(f"{p}, noise {noise.short}")
            ax.tick_params(axis="x", labelsize=7.5)
        ax = axes[i, 2]
        xs = np.arange(len(ESTIMATORS))
        for j, (p, off) in enumerate(zip(PARAMS, (-0.2, 0.2))):
            cov = [next(r for r in mse["rows"] if r["noise"] == name and r["estimator"] == e
                        and r["parameter"] == p)["coverage"] for e in ESTIMATORS]
            wid = [next(r for r in mse["rows"] if r["noise"] == name and r["estimator"] == e
                        and r["parameter"] == p)["mean_width"] for e in ESTIMATORS]
            bars = ax.bar(xs + off, np.array(cov) * 100, width=0.38,
                          color=[COLORS[e] for e in ESTIMATORS], alpha=0.45 if j else 0.85,
                          edgecolor="k", hatch="" if j == 0 else "//", label=p)
            for b, w in zip(bars, wid):
                ax.annotate(f"w {w:.2g}", (b.get_x() + b.get_width() / 2, b.get_height()),
                            textcoords="offset points", xytext=(0, 2), ha="center", fontsize=6.5)
        ax.axhline(95, color="0.4", ls=":", lw=1)
        ax.set_xticks(xs)
        ax.set_xticklabels([ESTIMATOR_SHORT[e] for e in ESTIMATORS], fontsize=7.5)
        ax.set_ylim(0, 115)
        ax.set_ylabel("coverage of the true value (%)")
        ax.set_title("interval coverage (solid L1, hatched L2; w = mean width, mm)", fontsize=8.5)
        ax.legend(handles=[Patch(facecolor="0.5", edgecolor="k", label="L1"),
                           Patch(facecolor="0.8", edgecolor="k", hatch="//", label="L2")],
                  loc="center right", fontsize=7)
    fig.suptitle(f"Monte Carlo study: {len(mse['runs'])} runs per noise, N = {n} angles, true "
                 f"lengths drawn in the tolerance box (errors = estimate − truth)", fontsize=11)
    return fig


# --- the initial-guess study --------------------------------------------------------------
CLASS_COLORS = {"global": "#2ca02c", "mirror": "#17becf", "other": "#ff7f0e",
                "no_start": "#7f7f7f", "failed": "#d62728"}


def _class_map(ax, cls, xs, ys):
    from matplotlib.colors import ListedColormap
    codes = np.vectorize(CLASSES.index)(cls).astype(float)
    cmap = ListedColormap([CLASS_COLORS[c] for c in CLASSES])
    dx = (xs[1] - xs[0]) / 2 if len(xs) > 1 else 0.5
    dy = (ys[1] - ys[0]) / 2 if len(ys) > 1 else 0.5
    ax.imshow(codes, origin="lower", cmap=cmap, vmin=-0.5, vmax=len(CLASSES) - 0.5,
              extent=(xs[0] - dx, xs[-1] + dx, ys[0] - dy, ys[-1] + dy), aspect="auto",
              interpolation="nearest")


@_styled
def fig_initial_guess(ig: dict, point: dict, calib: dict, mech, truth):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle
    fig, axes = _subplots(1, 3, figsize=(13.5, 5.4), layout="constrained")
    ax = axes[0]
    _class_map(ax, ig["cls2"], ig["g1"], ig["g2"])
    top = mech.search_box()["L1"][1]
    ax.plot([0, top], [0, top], "w--", lw=1)
    ax.annotate("L2 = L1: below it the rod\ncannot reach the slider", (0.55 * top, 0.2 * top),
                color="w", fontsize=7.5)
    ax.plot(*truth, "k*", ms=11)
    ax.set_xlabel("initial L1 (mm)")
    ax.set_ylabel("initial L2 (mm)")
    ax.set_title(f"(a) LM from a {len(ig['g1'])}×{len(ig['g2'])} grid of guesses,\n"
                 "model X_C(θ; L1, L2)")

    ax = axes[1]
    fs = point["feasible"]
    box = mech.search_box()
    ax.add_patch(Rectangle((box["L1"][0], box["L2"][0]), box["L1"][1] - box["L1"][0],
                           box["L2"][1] - box["L2"][0], fill=False, ec="k", lw=1.5))
    h = fs.hull()
    if h["L1"] is not None:
        (a0, a1), (b0, b1) = h["L1"], h["L2"]
        ax.add_patch(Rectangle((a0, b0), a1 - a0, b1 - b0, color=INNER))
        ax.plot(0.5 * (a0 + a1), 0.5 * (b0 + b1), "o", ms=9, mfc="none", mec="#d62728", mew=1.5)
        ax.annotate("the feasible set\n(too small to see here)", (0.5 * (a0 + a1), 0.5 * (b0 + b1)),
                    textcoords="offset points", xytext=(12, -40), fontsize=7.5,
                    arrowprops=dict(arrowstyle="->", color="#d62728"))
        ins = ax.inset_axes([0.14, 0.56, 0.52, 0.34])
        _paving(ins, fs)
        ins.plot(*truth, "k*", ms=9)
        ins.set_xlim(a0 - 0.2 * (a1 - a0), a1 + 0.2 * (a1 - a0))
        ins.set_ylim(b0 - 0.2 * (b1 - b0), b1 + 0.2 * (b1 - b0))
        ins.tick_params(labelsize=6)
        ins.ticklabel_format(useOffset=False)
        ins.text(0.02, 0.97, f"zoom: the feasible set ({fs.n_boxes} boxes)", fontsize=7,
                 transform=ins.transAxes, va="top")
        ax.indicate_inset_zoom(ins, edgecolor="0.3")
    ax.set_xlim(box["L1"][0] - 5, box["L1"][1] + 5)
    ax.set_ylim(box["L2"][0] - 10, box["L2"][1] + 10)
    ax.set_xlabel("L1 (mm)")
    ax.set_ylabel("L2 (mm)")
    ax.set_title(f"(b) set membership on the same box: no guess,\n"
                 f"{fs.time:.2f} s, the set contains the truth" if point["truth_in_set"] else
                 "(b) set membership on the same box: no guess")

    ax = axes[2]
    _class_map(ax, ig["cls4"], ig["gL"], ig["gT"])
    ax.plot(truth[0], math.degrees(calib["truth"][3]), "k*", ms=11)
    ax.set_xlabel("initial L1 (mm)")
    ax.set_ylabel("initial θ0 (°)")
    ax.set_title(f"(c) LM, calibration model X_C(θ; L1, L2, e, θ0)\n"
                 f"from L2 = {mech.L2:g} mm, e = 0 and a grid of (L1, θ0)")
    used = set(ig["cls2"].ravel()) | set(ig["cls4"].ravel())
    fig.legend(handles=[Patch(color=CLASS_COLORS[c], label=CLASS_LABELS[c]) for c in CLASSES
                        if c in used] +
               [Line2D([], [], marker="*", color="k", ls="", label="true values")],
               loc="outside lower center", ncol=3, fontsize=7.5)
    return fig


# --- the calibration study ----------------------------------------------------------------
@_styled
def fig_calibration(cal: dict, theta, noise):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    fig, axes = _subplots(1, 3, figsize=(13.5, 4.5), layout="constrained")
    ax = axes[0]
    e_lo, e_hi = noise.bounds
    r = -cal["resid2"]
    ax.plot(np.degrees(theta), r, "o-", ms=3, lw=0.8, color="#1f77b4",
            label="y − X_C(θ; L̂1, L̂2), 2-parameter OLS")
    mid = 0.5 * (r.max() + r.min())
    half = 0.5 * (e_hi - e_lo)
    ax.axhspan(mid - half, mid + half, color="#2ca02c", alpha=0.15,
               label=f"a band as wide as the error bounds ({e_hi - e_lo:.3g} mm)")
    ax.annotate(f"residual spread {r.max() - r.min():.3f} mm > {e_hi - e_lo:.3g} mm", (5, r.max()),
                textcoords="offset points", xytext=(0, 4), fontsize=7.5)
    span = r.max() - r.min()
    ax.set_ylim(r.min() - 0.08 * span, r.max() + 0.6 * span)
    ax.set_xlim(0, 360)
    ax.set_xticks(range(0, 361, 90))
    ax.set_xlabel("crank angle θ (°)")
    ax.set_ylabel("residual (mm)")
    verdict = "proved empty" if cal["feasible2"].is_empty else "not empty"
    ax.set_title(f"(a) 2-parameter model: feasible set {verdict}", fontsize=9.5)
    ax.legend(fontsize=7, loc="upper right")
    fs = cal["feasible4"]
    t = cal["truth"]
    o = cal["ols4"].x
    il = cal["ilsq4"]
    for ax, dims, scale, lab in ((axes[1], (0, 1), (1, 1), ("L1 (mm)", "L2 (mm)")),
                                 (axes[2], (2, 3), (1, 180 / math.pi), ("e (mm)", "θ0 (°)"))):
        _paving(ax, fs, dims, scale)
        a, b = dims
        ax.plot(t[a] * scale[0], t[b] * scale[1], "k*", ms=12, label="truth")
        ax.plot(o[a] * scale[0], o[b] * scale[1], "o", color="#1f77b4", label="OLS (4 parameters)")
        _rect(ax, (il.lo[a] * scale[0], il.lo[b] * scale[1]),
              (il.hi[a] * scale[0], il.hi[b] * scale[1]), ec="#d62728", lw=1.5)
        h = fs.hull()
        names = fs.params
        if h[names[a]] is not None:
            pts = np.array([[h[names[a]][0] * scale[0], h[names[b]][0] * scale[1]],
                            [h[names[a]][1] * scale[0], h[names[b]][1] * scale[1]],
                            [o[a] * scale[0], o[b] * scale[1]],
                            [il.lo[a] * scale[0], il.lo[b] * scale[1]],
                            [il.hi[a] * scale[0], il.hi[b] * scale[1]]])
            lo, hi = pts.min(0), pts.max(0)
            pad = 0.1 * (hi - lo) + 1e-6
            ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
            ax.set_ylim(lo[1] - pad[1], hi[1] + 3 * pad[1])
        ax.set_xlabel(lab[0])
        ax.set_ylabel(lab[1])
        ax.legend(handles=[Patch(color=INNER, label="feasible set, inner"),
                           Patch(color=BOUNDARY, label="feasible set, boundary"),
                           Line2D([], [], color="#d62728", lw=1.5, label="interval LSQ box"),
                           Line2D([], [], marker="o", color="#1f77b4", ls="", label="OLS"),
                           Line2D([], [], marker="*", color="k", ls="", label="truth")],
                  fontsize=7, loc="upper left", ncol=3)
    axes[1].set_title("(b) 4-parameter feasible set, projected on (L1, L2)", fontsize=9.5)
    axes[2].set_title("(c) ... and on (e, θ0)", fontsize=9.5)
    return fig


# --- C2 as data ---------------------------------------------------------------------------
C2_COLORS = {"x_c": ("#1f77b4", "#aec7e8"), "c2": ("#d62728", "#ff9896")}   # inner, boundary


def _paving_in(ax, fs, colors, alpha=0.6, dims=(0, 1), scale=(1.0, 1.0)):
    """A paving in two colours of its own (inner, boundary), translucent for overlays."""
    for boxes, color in ((fs.boundary, colors[1]), (fs.inner, colors[0])):
        if boxes.shape[0]:
            ax.add_collection(box_collection(boxes, *dims, scale, facecolor=color, edgecolor="none",
                                     alpha=alpha))


@_styled
def fig_c2(c2: dict, truth, noise):
    """(a) the feasible sets of X_C and of C2 overlaid; (b) their widths over the seeds."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    fig, axes = _subplots(1, 2, figsize=(12.0, 5.0), layout="constrained",
                          gridspec_kw={"width_ratios": [1.2, 1]})
    ax = axes[0]
    rows = {r["data"]: r for r in c2["rows"]}
    pts = [truth]
    handles = []
    for key in ("x_c", "c2"):
        fs, r = c2["sets"][key], rows[key]
        _paving_in(ax, fs, C2_COLORS[key], alpha=0.55)
        if not fs.is_empty:
            lo = (r["L1_lo"], r["L2_lo"])
            hi = (r["L1_hi"], r["L2_hi"])
            _rect(ax, lo, hi, ec=C2_COLORS[key][0], ls="--", lw=1)
            pts += [lo, hi]
        handles.append(Patch(color=C2_COLORS[key][0], alpha=0.7,
                             label=f"{r['label']}, {r['values']} values: area "
                                   f"{r['outer_area']:.3g} mm² (inner {r['inner_area']:.3g})"))
    ax.plot(*truth, "k*", ms=13, zorder=5)
    pts = np.array(pts)
    lo, hi = pts.min(0), pts.max(0)
    pad = 0.1 * (hi - lo) + 1e-4
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + 4 * pad[1])
    ax.ticklabel_format(useOffset=False)
    handles += [Line2D([], [], color="0.3", ls="--", label="hulls (dashed)"),
                Line2D([], [], marker="*", color="k", ls="", ms=10, label="true lengths L*")]
    ax.legend(handles=handles, loc="upper left", fontsize=7.5)
    ax.set_xlabel("L1, crank (mm)")
    ax.set_ylabel("L2, rod (mm)")
    ax.set_title(f"(a) one mechanism, noise {noise.short} on every value: the feasible sets\n"
                 "(dark: inner, proved; light: boundary)")
    ax = axes[1]
    seeds = c2["seeds"]
    r1 = np.array([s["L1_width_ratio"] for s in seeds])
    r2 = np.array([s["L2_width_ratio"] for s in seeds])
    ra = np.array([s["area_ratio"] for s in seeds])
    for win, color, label in ((ra > 1, C2_COLORS["c2"][0], "C2's area is the smaller"),
                              (~(ra > 1), C2_COLORS["x_c"][0], "X_C's area is the smaller")):
        ax.scatter(r1[win], r2[win], color=color, s=28, edgecolor="k", lw=0.4,
                   label=f"{label} ({int(win.sum())} seeds)")
    ax.plot(r1[0], r2[0], "o", ms=12, mfc="none", mec="k", label=f"seed {seeds[0]['seed']} "
            "(panel a)")
    ax.axvline(1, color="k", lw=0.8)
    ax.axhline(1, color="k", lw=0.8)
    _log_ratio_axes(ax, np.r_[r1, r2])
    s = c2["seed_summary"]
    ax.set_xlabel("L1 width ratio, X_C / C2 (> 1: C2 pins L1 down better)")
    ax.set_ylabel("L2 width ratio, X_C / C2 (> 1: C2 better)")
    ax.set_title(f"(b) {s['seeds']} seeds: median area ratio X_C / C2 "
                 f"{s['area_ratio_median']:.2g}\n(widths: L1 {s['L1_width_ratio_median']:.2g}"
                 f", L2 {s['L2_width_ratio_median']:.2g} times)")
    ax.legend(loc="lower right", fontsize=7.5)
    fig.suptitle("L1, L2 from the rod centre C2 (both coordinates, Fig. 4's positions) against "
                 "the slider position X_C alone", fontsize=11)
    return fig


def _log_ratio_axes(ax, values):
    """Log axes with ticks 0.1, 0.2, 0.5, 1, 2, 5, ... over the range of ``values``."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v > 0)]
    lo, hi = (min(v.min(), 0.8), max(v.max(), 1.25)) if v.size else (0.5, 2.0)
    ticks = [m * 10.0**e for e in range(-4, 5) for m in (1, 2, 5)]
    for axis, setter in ((ax.xaxis, ax.set_xscale), (ax.yaxis, ax.set_yscale)):
        setter("log")
        axis.set_major_locator(FixedLocator(ticks))
        axis.set_minor_locator(NullLocator())
        axis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    ax.set_xlim(lo / 1.3, hi * 1.3)
    ax.set_ylim(lo / 1.3, hi * 1.3)


# --- the 3R arm calibration ---------------------------------------------------------------
def _ellipse(ax, centre, cov, crit, scale=(1.0, 1.0), **kw):
    """The boundary of {p : (p - c)' cov^-1 (p - c) <= crit} in two dimensions (the shadow
    of the joint region on these two parameters: the 2 x 2 block of cov, the same crit)."""
    t = np.linspace(0, 2 * np.pi, 200)
    L = np.linalg.cholesky(cov)
    pts = centre[:, None] + math.sqrt(crit) * L @ np.vstack([np.cos(t), np.sin(t)])
    ax.plot(pts[0] * scale[0], pts[1] * scale[1], **kw)


def _draw_arm(ax, q, p, **kw):
    a = np.cumsum(q) + np.cumsum(p[3:])
    xs = np.r_[0, np.cumsum(p[:3] * np.cos(a))]
    ys = np.r_[0, np.cumsum(p[:3] * np.sin(a))]
    ax.plot(xs, ys, "-o", ms=3, **kw)
    return xs[-1], ys[-1]


@_styled
def fig_arm(res: dict):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch
    fig, axes = _subplots(2, 2, figsize=(12.0, 9.6), layout="constrained")
    sim, fs, fit, arm = res["sim"], res["feasible"], res["lsq"], res["arm"]
    truth = sim["truth"]
    ax = axes[0, 0]
    colors = _colormap("viridis")(np.linspace(0, 0.85, sim["q_new"].shape[0]))
    for k, (q, c) in enumerate(zip(sim["q_new"], colors)):
        x, y = _draw_arm(ax, q, truth, color=c, lw=1.6)
        ax.annotate(str(k), (x, y), textcoords="offset points", xytext=(4, 4), color=c,
                    fontsize=8)
    ax.plot(*sim["y"].T, ".", color="0.35", ms=4, label=f"{arm.poses} measured positions "
            f"(tracker ±{arm.tracker:g} mm)")
    ax.plot(0, 0, "ks", ms=8)
    reach = sum(arm.lengths)
    ax.add_patch(Circle((0, 0), reach, fill=False, ls=":", ec="0.5"))
    ax.set_aspect("equal")
    ax.set_xlim(-reach * 1.05, reach * 1.05)
    ax.set_ylim(-reach * 1.05, reach * 1.3)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.legend(handles=[Line2D([], [], color=colors[0], marker="o", ms=3,
                              label=f"the arm at the {sim['q_new'].shape[0]} new poses "
                                    "(numbered)")] + ax.get_legend_handles_labels()[0],
              loc="upper left", fontsize=7.5)
    ax.set_title(f"(a) 3R arm {'/'.join(f'{v:g}' for v in arm.lengths)} mm: calibration "
                 "poses and new poses", fontsize=9.5)
    deg = 180 / math.pi
    for ax, dims, scale, labels in ((axes[0, 1], (0, 1), (1.0, 1.0), ("L1 (mm)", "L2 (mm)")),
                                    (axes[1, 0], (3, 4), (deg, deg), ("d1 (°)", "d2 (°)"))):
        a, b = dims
        _paving(ax, fs, dims, scale)
        idx = np.array(dims)
        _ellipse(ax, fit["x"][idx], fit["cov"][np.ix_(idx, idx)], fit["crit"], scale,
                 color="#1f77b4", lw=1.4)
        _rect(ax, (fit["lo"][a] * scale[0], fit["lo"][b] * scale[1]),
              (fit["hi"][a] * scale[0], fit["hi"][b] * scale[1]), ec="#1f77b4", ls="--", lw=1)
        ax.plot(fit["x"][a] * scale[0], fit["x"][b] * scale[1], "o", color="#1f77b4", ms=4)
        ax.plot(truth[a] * scale[0], truth[b] * scale[1], "k*", ms=12)
        h = fs.hull()
        if h[fs.params[a]] is not None:
            xa, xb = h[fs.params[a]], h[fs.params[b]]
            w = (xa[1] - xa[0]) * scale[0], (xb[1] - xb[0]) * scale[1]
            ax.set_xlim(xa[0] * scale[0] - 0.15 * w[0], xa[1] * scale[0] + 0.15 * w[0])
            ax.set_ylim(xb[0] * scale[1] - 0.15 * w[1], xb[1] * scale[1] + 0.55 * w[1])
        ax.ticklabel_format(useOffset=False)
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
        ax.legend(handles=[Patch(color=BOUNDARY, label=f"feasible set, projected "
                                                       f"({fs.n_boxes} boxes)"),
                           Patch(color=INNER, label="inner boxes"),
                           Line2D([], [], color="#1f77b4", lw=1.4,
                                  label="OLS 95 % region (linearized), its shadow"),
                           Line2D([], [], color="#1f77b4", ls="--",
                                  label="OLS 95 % intervals"),
                           Line2D([], [], marker="*", color="k", ls="", label="truth")],
                  loc="upper left", fontsize=7, ncol=2)
    axes[0, 1].set_title("(b) 6-parameter feasible set projected on (L1, L2)", fontsize=9.5)
    axes[1, 0].set_title("(c) ... and on the zero offsets (d1, d2)", fontsize=9.5)
    ax = axes[1, 1]
    rows = res["prediction"]
    xs = np.arange(len(rows) // 2)
    for out, off, band, ols in (("x", -0.18, INNER, "#1f77b4"), ("y", 0.18, "#98df8a",
                                                                 "#6baed6")):
        sel = [r for r in rows if r["output"] == out]
        t = np.array([r["truth"] for r in sel])
        if "sm_lo" in sel[0]:
            lo = np.array([r["sm_lo"] for r in sel]) - t
            hi = np.array([r["sm_hi"] for r in sel]) - t
            ax.vlines(xs + off, lo, hi, color=band, lw=5, label=f"{out}: guaranteed band − truth")
        lo, hi = np.array([r["lsq_lo"] for r in sel]) - t, np.array([r["lsq_hi"] for r in sel]) - t
        ax.vlines(xs + off, lo, hi, color=ols, lw=2, label=f"{out}: OLS 95 % interval − truth")
    ax.axhline(0, color="k", lw=0.8)
    y0, y1 = ax.get_ylim()
    ax.set_ylim(y0, y1 + 0.45 * (y1 - y0))          # room for the legend
    ax.set_xticks(xs)
    ax.set_xlabel("new pose (x left, y right)")
    ax.set_ylabel("position − true position (mm)")
    p = summary_prediction(rows)
    ax.set_title(f"(d) prediction at new poses: mean width {p[0]:.3f} mm guaranteed,\n"
                 f"{p[1]:.3f} mm OLS 95 % (before calibration: {p[2]:.1f} mm)", fontsize=9.5)
    ax.legend(loc="upper right", fontsize=7, ncol=2)
    fig.suptitle(f"3R arm calibration: lengths and joint zero offsets from {arm.poses} tracked "
                 f"positions; guaranteed set (yellow/green) against OLS (blue)", fontsize=11)
    return fig


def summary_prediction(rows):
    """Mean widths of the guaranteed band, the OLS interval and the a-priori band."""
    return (float(np.mean([r.get("sm_width", np.nan) for r in rows])),
            float(np.mean([r["lsq_width"] for r in rows])),
            float(np.mean([r["prior_width"] for r in rows])))
