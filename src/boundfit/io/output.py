"""The results of ``boundfit estimate``: summary.json, paving.npz, paving.png,
residuals.png (written by the command into one output set, see :class:`files.OutputSet`);
every post-solve computation works in chunks of bounded size."""

from __future__ import annotations

import io
import platform

import numpy as np

from .. import interval as iv
from ..estimate.data import Data
from ..expr.model import Model
from ..interval.printing import format_bound
from ..paving.resolution import describe
from ..paving.result import BOUNDARY_COLOR, INNER_COLOR, FeasibleSet

FILES = ("summary.json", "paving.npz", "paving.png", "residuals.png")
PREDICTIONS = "predictions.csv"      # written with --predict
BAND_CHUNK_BYTES = 64 << 20      # working memory of one eval_boxes call in the residual band


def versions() -> dict[str, str]:
    import matplotlib
    import scipy
    from .. import __version__
    return {"boundfit": __version__, "python": platform.python_version(),
            "numpy": np.__version__, "scipy": scipy.__version__,
            "matplotlib": matplotlib.__version__}


def band(model: Model, data: Data, res: FeasibleSet) -> tuple[np.ndarray, np.ndarray] | None:
    """Per measurement, the hull of the model outputs over the outer boxes ((N,) lo and hi,
    (N, m) for m outputs; None if empty); in chunks of boxes and rows of about
    BAND_CHUNK_BYTES working memory each."""
    if res.is_empty:
        return None
    shape = (data.n,) if model.n_outputs == 1 else (data.n, model.n_outputs)
    lo = np.full(shape, np.inf)
    hi = np.full(shape, -np.inf)
    cells = _band_cells(model)
    n_rows = min(data.n, cells)
    n_boxes = max(1, cells // n_rows)
    for r0 in range(0, data.n, n_rows):
        rows = slice(r0, r0 + n_rows)
        inputs = {name: v[rows] for name, v in data.inputs.items()}
        for boxes in (res.inner, res.boundary):      # not res.outer: no copy of them all
            for b0 in range(0, boxes.shape[0], n_boxes):
                y = model.eval_boxes(boxes[b0:b0 + n_boxes], inputs, form="natural")
                for j, yj in enumerate(y if model.is_vector else [y]):
                    _widen(lo[rows].reshape(-1, model.n_outputs)[:, j],
                           hi[rows].reshape(-1, model.n_outputs)[:, j], yj)
    return lo, hi


def _widen(lo: np.ndarray, hi: np.ndarray, y) -> None:
    """lo, hi (views of some rows) widened in place to the hull of y ((boxes, rows)
    enclosures) over the boxes, NaN bounds skipped."""
    with np.errstate(invalid="ignore"):
        np.fmin(lo, np.min(np.where(np.isnan(y.lo), np.inf, y.lo), axis=0), out=lo)
        np.fmax(hi, np.max(np.where(np.isnan(y.hi), -np.inf, y.hi), axis=0), out=hi)


def _band_cells(model: Model) -> int:
    """Values (box x row) per eval_boxes call for about BAND_CHUNK_BYTES of working memory:
    at most one (boxes, rows) interval array (16 bytes a value) per node of the model, and
    two temporaries (measured: about 100 bytes a value for the 12-node slider-crank)."""
    return max(1, BAND_CHUNK_BYTES // (16 * (len(model.graph.nodes) + 2)))


def summary(res: FeasibleSet, problem: dict, data: Data, seconds: float,
            band_lohi: tuple[np.ndarray, np.ndarray] | None, argv: list[str]) -> dict:
    hull = res.hull()
    vol = res.volume()
    box_vol = float(np.prod(res.box[:, 1] - res.box[:, 0]))
    if res.is_empty:
        message = ("EMPTY: no parameter in the given ranges is consistent with the data "
                   "(proved); check the model, the error bounds and the ranges, or allow "
                   "outliers (--outliers)")
    elif res.status == "budget_exhausted":
        budget = ("memory budget (--max-memory)" if res.meta.get("limit") == "max_memory"
                  else "box budget (--max-boxes)")
        message = (f"the {budget} was reached: the hull and the outer approximation are "
                   "still guaranteed, but coarser than eps")
    elif res.status == "eps_below_resolution":
        message = (f"eps is below the spacing of the doubles in {res.meta.get('unsplittable')} "
                   "box(es), which cannot be halved: they are boundary, wider than eps; the "
                   "hull and the outer approximation are still guaranteed")
    else:
        message = "complete: every box is proved inside, or undecided and no wider than eps"
    out = {
        "status": res.status, "empty": bool(res.is_empty), "message": message,
        "params": list(res.params),
        "eps": dict(res.eps),
        "hull": {p: (None if h is None else [h[0], h[1]]) for p, h in hull.items()},
        "volume": dict(vol, box=box_vol),
        "boxes": {"inner": int(res.inner.shape[0]), "boundary": int(res.boundary.shape[0]),
                  "outer": int(res.n_boxes)},
        "n_measurements": int(data.n),
        "outputs": res.meta.get("outputs", ["y"]),
        "inconsistent_measurements": None,
        "timing": {"paving_s": res.time, "total_s": seconds},
        "versions": versions(),
        "problem": problem,
        "model_text": res.meta.get("model"),
        "command": argv,
        "files": list(FILES),
    }
    if band_lohi is not None:
        lo, hi = band_lohi
        miss = (hi < data.y_lo) | (lo > data.y_hi)
        miss = miss if miss.ndim == 1 else miss.any(axis=1)      # a row: any of its outputs
        out["inconsistent_measurements"] = [int(k) for k in np.flatnonzero(miss)]
    return out


def predictions_csv(pred, rows) -> bytes:
    """predictions.csv: each row of the --predict table (its input cells as written), then
    per output its outer band (OUTPUT_lo, OUTPUT_hi: every parameter of the outer
    approximation gives a value inside) and inner band (OUTPUT_inner_lo, OUTPUT_inner_hi:
    values some inner point reaches; empty where none), as shortest round-trip doubles."""
    inputs = list(rows.table.values)
    header = inputs + [f"{o}_{part}" for o in pred.outputs
                       for part in ("lo", "hi", "inner_lo", "inner_hi")]
    lines = [",".join(header)]
    for k in range(len(rows.table.lines)):
        cells = [str(rows.table.values[name][k]) for name in inputs]
        for j in range(len(pred.outputs)):
            for v in (pred.lo[k, j], pred.hi[k, j], pred.inner_lo[k, j], pred.inner_hi[k, j]):
                cells.append("" if np.isnan(v) else repr(float(v)))
        lines.append(",".join(cells))
    return ("\n".join(lines) + "\n").encode()


def table(s: dict) -> str:
    """The human-readable result for stdout."""
    p = s["problem"]
    lines = [f"boundfit estimate: {s['n_measurements']} measurements, "
             f"{len(s['params'])} parameter{'s' if len(s['params']) != 1 else ''}, "
             f"eps {describe(s['eps'])}, outliers {p['outliers']}"]
    lines.append(f"status: {s['status']} in {s['timing']['paving_s']:.2f} s "
                 f"({s['boxes']['inner']} inner + {s['boxes']['boundary']} boundary boxes)")
    if s["empty"]:
        lines.append(s["message"])
        return "\n".join(lines)
    w = max(9, *(len(n) for n in s["params"]))
    lines.append(f"{'parameter':<{w}}  {'lower bound':>22}  {'upper bound':>22}  "
                 f"{'width':>10}")
    for name in s["params"]:
        lo, hi = s["hull"][name]
        lines.append(f"{name:<{w}}  {format_bound(lo):>22}  {format_bound(hi):>22}  "
                     f"{hi - lo:>10.3g}")
    v = s["volume"]
    lines.append(f"volume: inner {v['inner']:.4g}, outer {v['outer']:.4g} "
                 f"(of the search box {v['box']:.4g})")
    if s["status"] != "complete":
        lines.append("note: " + s["message"])
    return "\n".join(lines)


def _png(fig) -> bytes:
    import matplotlib.pyplot as plt
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def paving_png(res: FeasibleSet) -> bytes:
    """The paving: one panel for n = 2, a line for n = 1, a pairs plot for n > 2."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(res.params)
    if res.is_empty:
        fig, ax = plt.subplots(figsize=(5, 3))
        ax.text(0.5, 0.5, "feasible set: EMPTY (proved)", ha="center", va="center")
        ax.set_axis_off()
        return _png(fig)
    if n == 1:
        fig, ax = plt.subplots(figsize=(7, 2.2))
        for boxes, color in ((res.boundary, BOUNDARY_COLOR), (res.inner, INNER_COLOR)):
            spans = _merged(boxes[:, 0, 0], boxes[:, 0, 1])
            ax.broken_barh(list(zip(spans[0], spans[1] - spans[0])), (0, 1), color=color,
                           lw=0)
        ax.set_xlabel(res.params[0])
        ax.set_ylim(0, 1)
        ax.set_yticks([])
        lo, hi = res.hull()[res.params[0]]
        pad = 0.1 * (hi - lo) or 1e-9
        ax.set_xlim(lo - pad, hi + pad)
        ax.set_title("feasible set: inner (green), boundary (yellow)")
        return _png(fig)
    if n == 2:
        fig, ax = plt.subplots(figsize=(6, 5))
        res.plot(ax)
        ax.set_title("feasible set")
        return _png(fig)
    fig, axes = plt.subplots(n - 1, n - 1, figsize=(3.2 * (n - 1), 3.0 * (n - 1)),
                             squeeze=False)
    for i in range(1, n):
        for j in range(n - 1):
            ax = axes[i - 1, j]
            if j >= i:
                ax.set_axis_off()
                continue
            res.plot(ax, dims=(res.params[j], res.params[i]))
            if ax.get_legend() is not None and not (i == 1 and j == 0):
                ax.get_legend().remove()
    fig.suptitle("feasible set: 2-D projections")
    return _png(fig)


def _merged(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The union of the intervals [lo_i, hi_i] as disjoint sorted intervals (what a plot
    draws, one patch per piece instead of one per box)."""
    if lo.size == 0:
        return lo, hi
    order = np.argsort(lo, kind="stable")
    lo, hi = lo[order], np.maximum.accumulate(hi[order])
    starts = np.flatnonzero(np.r_[True, lo[1:] > hi[:-1]])
    ends = np.r_[starts[1:] - 1, lo.size - 1]
    return lo[starts], hi[ends]


def residuals_png(data: Data, band_lohi, inputs: tuple[str, ...],
                  labels: tuple[str, ...] = ("output",)) -> bytes:
    """The measurement intervals and the band of model outputs over the feasible set: one
    panel per output (``labels``: their names)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if len(inputs) == 1:
        x = data.inputs[inputs[0]]
        x = x.mid if isinstance(x, iv.IntervalArray) else np.asarray(x)
        xlabel = inputs[0]
    else:
        x = np.arange(data.n)
        xlabel = "measurement"
    order = np.argsort(x, kind="stable")
    by_row = len(inputs) != 1          # no axis to draw a band along: residuals per row
    m = len(labels)
    fig, axes = plt.subplots(m, 1, figsize=(7, 4 if m == 1 else 2.8 * m), squeeze=False,
                             sharex=True)
    y_lo, y_hi = data.y_lo.reshape(data.n, -1), data.y_hi.reshape(data.n, -1)
    for j, (ax, label) in enumerate(zip(axes[:, 0], labels)):
        lo_j, hi_j = y_lo[:, j], y_hi[:, j]
        lo = hi = None
        if band_lohi is not None:
            lo, hi = (b.reshape(data.n, -1)[:, j] for b in band_lohi)
        centre = 0.5 * (lo + hi) if by_row and lo is not None else np.zeros(data.n)
        mid = 0.5 * (lo_j + hi_j)
        ax.errorbar(x[order], (mid - centre)[order],
                    yerr=[(mid - lo_j)[order], (hi_j - mid)[order]],
                    fmt="none", ecolor="k", elinewidth=1, capsize=2, label="measurement bounds")
        if lo is not None and by_row:
            ax.errorbar(x, np.zeros(data.n), yerr=[centre - lo, hi - centre], fmt="none",
                        ecolor="#2ca02c", elinewidth=5, alpha=0.5,
                        label="model over the feasible set")
        elif lo is not None:
            ax.fill_between(x[order], lo[order], hi[order], color="#2ca02c", alpha=0.35,
                            step=None, label="model over the feasible set")
        ax.set_ylabel(f"{label} - model (centre of its band)" if by_row and lo is not None
                      else label)
        if j == 0:
            ax.set_title("data and the band of model outputs over the feasible set"
                         if band_lohi is not None else
                         "data (the feasible set is empty: no band)")
            ax.legend(loc="best")
    axes[-1, 0].set_xlabel(xlabel)
    return _png(fig)
