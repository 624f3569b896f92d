"""The result files of ``boundfit estimate``: paving.npz, summary.json, paving.png,
residuals.png and predictions.csv, written by the command into one output set (see
:class:`boundfit.io.output_set.OutputSet`; the reproduction's files are
:mod:`boundfit.reproduce.result_files`').

Whatever the number of boxes, the work after the solve is bounded: the prediction bands
that summary.json and residuals.png show are computed over a *covering* of the outer
approximation by at most a fixed number of boxes (:class:`Bands`,
:meth:`ZOrder.covering`: hulls of neighbouring boxes, so they hold every feasible
parameter; the bands stay guaranteed, a little wider than over every box), and paving.png
draws the boxes as one collection plus a raster at the figure's resolution
(:meth:`FeasibleSet.plot`). matplotlib is imported only to draw, on
:class:`matplotlib.figure.Figure` objects (the caller's backend and pyplot state are left
alone).
"""

from __future__ import annotations

import io
import math
import os
import platform
import time
from contextlib import contextmanager
from decimal import ROUND_CEILING, ROUND_FLOOR, Context, Decimal
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

import numpy as np

from .. import interval as iv
from .._metadata import installed_version
from ..estimate.data import Data
from ..estimate.predict import Prediction, predict
from .output_set import atomic_write
from ..interval.printing import format_bound
from ..paving.resolution import describe
from ..paving.result import BOUNDARY_COLOR, INNER_COLOR, FeasibleSet, box_volume
from .progress import Progress

PLOTS = ("paving.png", "residuals.png")
FILES = ("summary.json", "paving.npz") + PLOTS
PREDICTIONS = "predictions.csv"      # written with --predict
ROW_BAND_CELLS = 1 << 20        # boxes x data rows of the band at the data rows (outer only)
CURVE_CELLS = 1 << 18           # boxes x points of the dense band of residuals.png
CURVE_POINTS = 240              # points of the dense band along an input
PAVING_MAX_RECTANGLES = 30_000  # rectangles in paving.png (the rest a raster: FeasibleSet.plot)
PAIRS_MAX_RECTANGLES = 10_000   # ... in each panel of a pairs plot
DPI = 110
WRITE_DELAY_ENV = "BOUNDFIT_TEST_WRITE_DELAY"   # tests only: seconds to wait before each file
STYLE = {"axes.formatter.useoffset": False, "font.size": 9, "axes.titlesize": 10,
         "legend.fontsize": 8}
OUTLIER_COLOR, LSQ_COLOR, DATA_COLOR = "#d62728", "#1f77b4", "k"

MEANINGS = {
    "prediction_band": (
        "per data row (line: its line in the data file; index: 0-based), lo and hi bound "
        "the model's output(s) over the outer approximation: every parameter consistent "
        "with the data gives a value in [lo, hi] (guaranteed; computed over a covering of "
        "the outer boxes by at most a fixed number of boxes, so it may be a little wider "
        "than the exact band)"),
    "inconsistent_measurements": (
        "the data rows (0-based indices; inconsistent_lines: their lines in the data file) "
        "whose measurement interval the prediction band misses: no parameter of the outer "
        "approximation fits them, so they are proved to be among the tolerated outliers "
        "(--outliers); other rows may be outliers too"),
    "touches_prior": (
        "the parameters whose hull reaches a side (lo, hi) of the search box: there the "
        "range given, not the data, bounds the parameter, and consistent values may lie "
        "beyond it"),
}


# --- what the summary says -----------------------------------------------------------------
def versions() -> dict[str, str | None]:
    """The versions of boundfit and of what it runs on (from the installed metadata)."""
    return {"boundfit": installed_version(), "python": platform.python_version(),
            "numpy": np.__version__, "scipy": installed_version("scipy"),
            "matplotlib": installed_version("matplotlib")}


def covering(boxes: np.ndarray, k: int) -> np.ndarray:
    """At most ``k`` boxes whose union holds every box of ``boxes`` ((M, n, 2)); see
    :meth:`ZOrder.covering`."""
    return ZOrder(boxes).covering(k)


class ZOrder:
    """Boxes ((M, n, 2)) sorted once in the Z order of their centres, for coverings of
    any size."""

    def __init__(self, boxes: np.ndarray):
        self.boxes = boxes
        self._sorted: tuple[np.ndarray, np.ndarray, int] | None = None

    def covering(self, k: int) -> np.ndarray:
        """At most ``k`` boxes whose union holds every box: the boxes themselves when M
        <= k, else one hull per cell of the finest grid of 2^L cells per axis over the
        centres' hull that has at most k cells holding a centre (the hull of the boxes
        centred in that cell: no wider than the cell plus one box, so no box far away
        widens it). The Z order serves every L: each prefix of a Morton code is the code
        of a coarser cell. The hulls are exact (min and max of the bounds), so anything
        that holds over the covering holds over the boxes."""
        m, n = self.boxes.shape[:2]
        if m <= k:
            return self.boxes
        boxes, code, bits = self._z_sorted()
        starts = np.zeros(1, dtype=np.intp)                     # L = 0: one cell
        for level in range(1, bits + 1):
            cell = code >> np.uint64(n * (bits - level))
            finer = np.flatnonzero(np.r_[True, cell[1:] != cell[:-1]])
            if finer.size > k:
                break
            starts = finer
        return np.stack([np.minimum.reduceat(boxes[:, :, 0], starts, axis=0),
                         np.maximum.reduceat(boxes[:, :, 1], starts, axis=0)], axis=2)

    def _z_sorted(self) -> tuple[np.ndarray, np.ndarray, int]:
        if self._sorted is None:
            code, bits = _z_order(0.5 * (self.boxes[:, :, 0] + self.boxes[:, :, 1]))
            order = np.argsort(code, kind="stable")
            self._sorted = (self.boxes[order], code[order], bits)
        return self._sorted


def _z_order(points: np.ndarray) -> tuple[np.ndarray, int]:
    """Morton codes of (M, n) points and their bits per axis b: the points' cells of a
    2^b grid per axis over their hull (b enough to tell M points apart), the bits of the
    n cell indices interleaved, most significant first."""
    m, n = points.shape
    bits = max(1, min(63 // n, int(np.ceil(np.log2(max(m, 2)) / n)) + 2))
    lo, span = points.min(axis=0), np.ptp(points, axis=0)
    scale = np.where(span > 0, (2**bits - 1) / np.where(span > 0, span, 1.0), 0.0)
    cells = ((points - lo) * scale).astype(np.uint64)
    spread = _spread(n)
    code = np.zeros(m, dtype=np.uint64)
    for start in range(0, bits, 8):                 # a byte of each cell index at a time
        for d in range(n):
            byte = (cells[:, d] >> np.uint64(start)) & np.uint64(255)
            code |= spread[byte] << np.uint64(start * n + d)
    return code, bits


def _spread(n: int) -> np.ndarray:
    """The 256 bytes with their bits spread n apart (bit i at bit i*n), as uint64."""
    v = np.arange(256, dtype=np.uint64)
    return sum(((v >> np.uint64(i)) & np.uint64(1)) << np.uint64(i * n) for i in range(8))


def _largest(boxes: np.ndarray, k: int) -> np.ndarray:
    """The (at most) k boxes of largest volume."""
    if boxes.shape[0] <= k:
        return boxes
    volume = np.prod(boxes[:, :, 1] - boxes[:, :, 0], axis=1)
    return boxes[np.argpartition(volume, boxes.shape[0] - k)[boxes.shape[0] - k:]]


class Bands:
    """Guaranteed bands of the outputs of ``res`` (a FeasibleSet with its model) at
    bounded cost: predicted over a covering of its outer boxes (hulls of neighbouring
    boxes, one Z-order sort for all of them)."""

    def __init__(self, res: FeasibleSet):
        self.res = res
        self.outer = ZOrder(np.concatenate([res.inner, res.boundary]))

    def predict(self, inputs: dict, rows: int, cells: int, inner: bool) -> Prediction:
        """:meth:`FeasibleSet.predict` at ``inputs`` (``rows`` rows) over about ``cells``
        boxes x rows: as boundary boxes a covering of res's outer boxes, as inner boxes,
        with ``inner``, res's largest inner boxes (a third as many: they cost three times
        as much). Its outer band holds res's outer band; its inner band holds only values
        that res's inner points reach (any inner box of res is proved inside)."""
        res = self.res
        k = max(1, cells // max(rows, 1))
        kept = _largest(res.inner, k // 3) if inner else res.inner[:0]
        sub = FeasibleSet(res.params, kept, self.outer.covering(k), res.status, res.box,
                          res.eps, res.time)
        sub.model = res.model
        return sub.predict(inputs)

    def at_rows(self, data: Data) -> Prediction | None:
        """The outer band at the data rows (None if the set is empty), over a covering
        of at most ROW_BAND_CELLS / N boxes."""
        if self.res.is_empty:
            return None
        pred = self.predict(data.inputs, data.n, ROW_BAND_CELLS, inner=False)
        if pred.lo.shape[0] != data.n:          # a model without inputs: one row for all
            pred = Prediction(pred.outputs, *(np.broadcast_to(a, (data.n, a.shape[1])) for a in
                                              (pred.lo, pred.hi, pred.inner_lo, pred.inner_hi)))
        return pred


def _measured(data: Data) -> tuple[np.ndarray, np.ndarray]:
    """The (N, m) outer bounds of the measurements."""
    return data.y_lo.reshape(data.n, -1), data.y_hi.reshape(data.n, -1)


def inconsistent_rows(data: Data, band: Prediction | None) -> np.ndarray | None:
    """The 0-based rows whose measurement interval the band misses (any of its outputs)."""
    if band is None:
        return None
    y_lo, y_hi = _measured(data)
    return np.flatnonzero(((band.hi < y_lo) | (band.lo > y_hi)).any(axis=1))


def _message(res: FeasibleSet) -> str:
    if res.is_empty:
        return ("EMPTY: no parameter in the given ranges is consistent with the data "
                "(proved); check the model, the error bounds and the ranges, or allow "
                "outliers (--outliers)")
    if res.status == "budget_exhausted":
        budget = ("memory budget (--max-memory)" if res.meta.get("limit") == "max_memory"
                  else "box budget (--max-boxes)")
        return (f"the {budget} was reached: the hull and the outer approximation are "
                "still guaranteed, but coarser than eps")
    if res.status == "eps_below_resolution":
        return (f"eps is below the spacing of the doubles in {res.meta.get('unsplittable')} "
                "box(es), which cannot be halved: they are boundary, wider than eps; the "
                "hull and the outer approximation are still guaranteed")
    return "complete: every box is proved inside, or undecided and no wider than eps"


def summary(res: FeasibleSet, problem: dict, data: Data, band: Prediction | None,
            lines: Sequence[int], argv: list[str], files: Sequence[str]) -> dict:
    """summary.json (``lines``: the data file's line of each data row; ``files``: what
    the run writes)."""
    from ..estimate.box import touches_prior
    hull = res.hull()
    miss = inconsistent_rows(data, band)
    return {
        "status": res.status, "empty": bool(res.is_empty), "consistent": not res.is_empty,
        "message": _message(res),
        "params": list(res.params),
        "eps": dict(res.eps),
        "hull": {p: (None if h is None else [h[0], h[1]]) for p, h in hull.items()},
        "touches_prior": touches_prior(hull, {p: tuple(b) for p, b in
                                              zip(res.params, res.box.tolist())}),
        "volume": dict(res.volume(), box=box_volume(res.box[None])),
        "boxes": {"inner": int(res.inner.shape[0]), "boundary": int(res.boundary.shape[0]),
                  "outer": int(res.n_boxes)},
        "n_measurements": int(data.n),
        "outputs": res.meta.get("outputs", ["y"]),
        "inconsistent_measurements": None if miss is None else [int(k) for k in miss],
        "inconsistent_lines": None if miss is None else [int(lines[k]) for k in miss],
        "prediction_band": _band_rows(band, lines),
        "meanings": MEANINGS,
        "timing": {"paving_s": res.time, "total_s": None},
        "versions": versions(),
        "problem": problem,
        "model_text": res.meta.get("model"),
        "command": argv,
        "files": list(files),
    }


def _band_rows(band: Prediction | None, lines: Sequence[int]) -> list[dict] | None:
    """Per data row: its file line, its 0-based index, lo and hi (lists for m outputs)."""
    if band is None:
        return None
    vector = band.lo.shape[1] > 1
    return [{"line": int(line), "index": k,
             "lo": band.lo[k].tolist() if vector else float(band.lo[k, 0]),
             "hi": band.hi[k].tolist() if vector else float(band.hi[k, 0])}
            for k, line in enumerate(lines)]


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
    touched = s["touches_prior"]
    for name in s["params"]:
        lo, hi = s["hull"][name]
        mark = f"  reaches the search range's {' and '.join(touched[name])} end" \
            if name in touched else ""
        lines.append(f"{name:<{w}}  {format_bound(lo):>22}  {format_bound(hi):>22}  "
                     f"{hi - lo:>10.3g}{mark}")
    v = s["volume"]
    lines.append(f"volume: inner {v['inner']:.4g}, outer {v['outer']:.4g} "
                 f"(of the search box {v['box']:.4g})")
    if touched:
        lines.append(f"note: the range given, not the data, bounds {', '.join(touched)} "
                     "where the hull reaches it: consistent values may lie beyond")
    if s["inconsistent_lines"]:
        lines.append("rows no feasible parameter fits (proved outliers), at data lines "
                     + ", ".join(map(str, s["inconsistent_lines"])))
    if s["status"] != "complete":
        lines.append("note: " + s["message"])
    return "\n".join(lines)


def predictions_csv(pred: Prediction, rows) -> bytes:
    """predictions.csv: each row of the --predict table (its input cells as written), then
    per output its outer band (OUTPUT_lo, OUTPUT_hi: every parameter of the outer
    approximation gives a value inside) and inner band (OUTPUT_inner_lo, OUTPUT_inner_hi:
    values some inner point reaches; empty where none), each bound as the shortest decimal
    that is a bound too (:func:`_bound_text`, :func:`_band_texts`)."""
    inputs = list(rows.table.values)
    header = inputs + [f"{o}_{part}" for o in pred.outputs
                       for part in ("lo", "hi", "inner_lo", "inner_hi")]
    lines = [",".join(header)]
    for k in range(len(rows.table.lines)):
        cells = [str(rows.table.values[name][k]) for name in inputs]
        for j in range(len(pred.outputs)):
            cells += _band_texts(pred.lo[k, j], pred.hi[k, j], inner=False)
            cells += _band_texts(pred.inner_lo[k, j], pred.inner_hi[k, j], inner=True)
        lines.append(",".join(cells))
    return ("\n".join(lines) + "\n").encode()


def _band_texts(lo: float, hi: float, inner: bool) -> list[str]:
    """The cells of a band [lo, hi] (both NaN: none, two empty cells): an outer band's
    ends rounded outward, an inner band's inward (:func:`_bound_text`). Where the inner
    ends' texts would cross (a point band [x, x] whose x has no short decimal: 0.1 is
    '0.10000000000000001' up and '0.1' down), both are written as their exact decimal
    expansions, which read back as the same doubles and keep lo <= hi."""
    if np.isnan(lo):
        return ["", ""]
    lo, hi = float(lo), float(hi)
    texts = [_bound_text(lo, up=inner), _bound_text(hi, up=not inner)]
    if inner and math.isfinite(lo) and math.isfinite(hi) and \
            Decimal(texts[0]) > Decimal(texts[1]):
        texts = [str(Decimal(lo)), str(Decimal(hi))]
    return texts


#: exact decimal arithmetic for :func:`_bound_text`, whatever the caller's decimal context
#: (a double's exact expansion has at most 767 significant digits)
_EXACT = Context(prec=800, Emin=-10**6, Emax=10**6)


def _bound_text(x: float, up: bool) -> str:
    """The double x as the shortest decimal text that reads back as x (as a double) and, as
    an exact decimal, is still an upper (up) or lower bound of it: x's digits rounded
    outward, to as few significant digits as keep it x (the exact expansion at worst)."""
    if not math.isfinite(x) or x == 0:
        return repr(x)
    exact = Decimal(x)
    rounding = ROUND_CEILING if up else ROUND_FLOOR
    digits = len(repr(abs(x)).split("e")[0].replace(".", "").lstrip("0"))
    while True:
        quantum = Decimal(1).scaleb(exact.adjusted() - digits + 1, context=_EXACT)
        text = str(exact.quantize(quantum, rounding=rounding, context=_EXACT))
        if float(text) == x:
            return text
        digits += 1


# --- writing the files -------------------------------------------------------------------
class Writer:
    """Writes a run's files into ``folder`` one by one, in the order given, each
    atomically, with a progress line ('writing NAME (k/n)'); ``names``: all it will write
    (for the count)."""

    def __init__(self, folder: Path, names: Sequence[str], progress: Progress):
        self.folder = folder
        self.names = list(names)
        self.progress = progress
        self.seconds: dict[str, float] = {}     # name -> seconds it took
        self.delay = _test_delay()

    def write(self, name: str, make: Callable[[], bytes | str] | None = None,
              save: Callable[[Path], Any] | None = None) -> None:
        """Write ``name``: the bytes (or text) ``make()`` returns, or whatever
        ``save(path)`` writes (atomically) at the path."""
        self.progress.show(f"writing {name} ({self.names.index(name) + 1}/{len(self.names)})")
        if self.delay:
            time.sleep(self.delay)
        start = time.perf_counter()
        path = self.folder / name
        if save is not None:
            save(path)
        else:
            atomic_write(path, make())
        self.seconds[name] = time.perf_counter() - start


def _test_delay() -> float:
    """Seconds to wait before each file (environment BOUNDFIT_TEST_WRITE_DELAY; tests use
    it to interrupt a run while it writes; nothing else changes)."""
    try:
        return max(0.0, float(os.environ.get(WRITE_DELAY_ENV, "0")))
    except ValueError:
        return 0.0


# --- drawing --------------------------------------------------------------------------
@contextmanager
def _style() -> Iterator[None]:
    """The look of the figures (no offset tick labels), for the drawing inside only."""
    import matplotlib
    with matplotlib.rc_context(STYLE):
        yield


def _figure(rows: int, cols: int, size: tuple[float, float], **kw):
    """A Figure (not pyplot's: no backend chosen, no global state) and its axes grid."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.subplots(rows, cols, squeeze=False, **kw)


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return buf.getvalue()


def _legend_below(fig, handles: list, ncols: int = 2) -> None:
    """One legend for the figure, under the axes: it never covers what they show."""
    fig.legend(handles=handles, loc="outside lower center", ncols=min(ncols, len(handles)),
               frameon=False)


def _swatch(color: str, label: str, alpha: float = 1.0):
    from matplotlib.patches import Patch
    return Patch(facecolor=color, alpha=alpha, label=label)


def paving_png(res: FeasibleSet) -> bytes:
    """The paving: a line for n = 1, one panel for n = 2, every pair of parameters for
    n > 2 (the 2-D projections), inner green and boundary yellow; the legend below."""
    with _style():
        return _png(_paving_figure(res))


def _paving_figure(res: FeasibleSet):
    n = len(res.params)
    if res.is_empty:
        fig, axes = _figure(1, 1, (5, 3))
        axes[0, 0].text(0.5, 0.5, "feasible set: EMPTY (proved)", ha="center", va="center")
        axes[0, 0].set_axis_off()
        return fig
    if n <= 2:                       # one parameter: its intervals on a line
        fig, axes = _figure(1, 1, (7, 2.4) if n == 1 else (6, 5.4))
        res.plot(axes[0, 0], max_rectangles=PAVING_MAX_RECTANGLES)
        _lean(axes[0, 0])
    else:
        fig, axes = _figure(n - 1, n - 1, (3.2 * (n - 1), 3.0 * (n - 1) + 0.4))
        _draw_pairs(axes, res)
    fig.suptitle("feasible set" if n <= 2 else "feasible set: 2-D projections")
    _legend_below(fig, [_swatch(INNER_COLOR, "inner: proved consistent"),
                        _swatch(BOUNDARY_COLOR, "boundary: undecided, no wider than eps")])
    return fig


def _draw_pairs(axes, res: FeasibleSet) -> None:
    """Panel (i, j), j < i: the projection on (params[j], params[i])."""
    n = len(res.params)
    for i in range(1, n):
        for j in range(n - 1):
            ax = axes[i - 1, j]
            if j >= i:
                ax.set_axis_off()
                continue
            res.plot(ax, dims=(res.params[j], res.params[i]),
                     max_rectangles=PAIRS_MAX_RECTANGLES)
            _lean(ax)


def _lean(ax) -> None:
    """After FeasibleSet.plot: its legend goes (the figure's is below the axes), and the
    layout ignores the boxes drawn (their extents are within the axes' limits anyway;
    measuring 10^4 paths costs time)."""
    ax.get_legend().remove()
    for artist in ax.collections + ax.images:
        artist.set_in_layout(False)


def residuals_png(res: FeasibleSet, data: Data, band: Prediction | None,
                  labels: Sequence[str], lsq: dict[str, float] | None = None,
                  bands: Bands | None = None) -> bytes:
    """The data and what the feasible set says about them, per output (``labels``: their
    names): the measurements as points with their error bars (input error bars too), the
    rows no feasible parameter fits marked, the guaranteed band of the model over the
    feasible set (outer: every feasible parameter's value lies in it; inner, darker:
    values some proved-consistent parameter reaches) and the least-squares fit ``lsq``
    (parameter -> value) where computed.

    One input: the band evaluated densely along it, in two panels: the values, and the
    residuals (everything less the centre of the band, at the scale of the errors).
    Several inputs (the others vary from row to row, so there is no curve): the
    residuals at the data rows, one panel per input. An empty set: the data alone.
    ``band``: the band at the data rows (:meth:`Bands.at_rows`); ``bands``: res's
    (made here if not given)."""
    with _style():
        return _png(_residuals_figure(bands or Bands(res), data, band, labels, lsq))


def _residuals_figure(bands: Bands, data, band, labels, lsq):
    res = bands.res
    names = list(data.inputs) or ["row"]
    dense = len(data.inputs) == 1 and band is not None
    m = len(labels)
    panels = 2 if dense else 1
    cols = 1 if dense else len(names)
    fig, axes = _figure(m * panels, cols, (6.5 * min(cols, 2), 2.9 * m * panels + 0.7))
    miss = inconsistent_rows(data, band)
    handles: dict[str, Any] = {}
    for c, name in enumerate(names):
        x_lo, x_hi = _input_bounds(data, name)
        view = (_dense_view(bands, name, x_lo, x_hi, lsq) if dense else
                _row_view(res, data, band, x_lo, x_hi, lsq))
        for j, label in enumerate(labels):
            centre = None if view is None else 0.5 * (view["lo"][:, j] + view["hi"][:, j])
            if dense:
                _panel(axes[2 * j, c], data, view, j, x_lo, x_hi, miss, handles, None)
                axes[2 * j, c].set_ylabel(label)
            ax = axes[panels * j + panels - 1, c]
            _panel(ax, data, view, j, x_lo, x_hi, miss, handles, centre)
            ax.set_ylabel(label if view is None else f"{label} − centre of the band")
            ax.set_xlabel(name if name in data.inputs else "data row (0-based)")
    fig.suptitle(_residuals_title(res, data, band))
    _legend_below(fig, list(handles.values()))
    return fig


def _residuals_title(res: FeasibleSet, data: Data, band) -> str:
    if band is None:
        return "the data (the feasible set is empty: no band)"
    if len(data.inputs) == 1:
        return "the data and the guaranteed band of the model over the feasible set"
    return ("residuals at the data rows: the data and the guaranteed band\n"
            "of the model over the feasible set, less the band's centre")


def _input_bounds(data: Data, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(N,) lower and upper bounds of an input (the row index for 'row')."""
    if name not in data.inputs:
        k = np.arange(data.n, dtype=float)
        return k, k
    v = data.inputs[name]
    if isinstance(v, iv.IntervalArray):
        return np.broadcast_to(v.lo, (data.n,)), np.broadcast_to(v.hi, (data.n,))
    v = np.broadcast_to(np.asarray(v, dtype=float), (data.n,))
    return v, v


def _dense_view(bands: Bands, name: str, x_lo: np.ndarray, x_hi: np.ndarray,
                lsq: dict[str, float] | None) -> dict:
    """The bands (and the least-squares fit) at CURVE_POINTS points spanning the data (not
    beyond: the model need not be defined there)."""
    lo, hi = float(np.min(x_lo)), float(np.max(x_hi))
    t = np.linspace(lo, hi, CURVE_POINTS) if hi > lo else np.array([lo])
    pred = bands.predict({name: t}, t.size, CURVE_CELLS, inner=True)
    return _view(t, pred, _fit(bands.res, lsq, {name: t}), dense=True)


def _row_view(res: FeasibleSet, data: Data, band: Prediction | None, x_lo, x_hi,
              lsq: dict[str, float] | None) -> dict | None:
    """The band (and the least-squares fit) at the data rows."""
    if band is None:
        return None
    return _view(0.5 * (x_lo + x_hi), band, _fit(res, lsq, data.inputs), dense=False)


def _view(t: np.ndarray, pred: Prediction, fit: np.ndarray | None, dense: bool) -> dict:
    return {"t": t, "lo": pred.lo, "hi": pred.hi, "inner_lo": pred.inner_lo,
            "inner_hi": pred.inner_hi, "fit": fit, "dense": dense}


def _fit(res: FeasibleSet, lsq: dict[str, float] | None, inputs: dict) -> np.ndarray | None:
    """The model at the least-squares parameters (the midpoints of its enclosures)."""
    if not lsq:
        return None
    point = np.array([[[lsq[p], lsq[p]] for p in res.params]])
    pred = predict(res.model, point[:0], point, inputs)
    return 0.5 * (pred.lo + pred.hi)


def _panel(ax, data: Data, view: dict | None, j: int, x_lo, x_hi, miss, handles: dict,
           centre: np.ndarray | None) -> None:
    """One panel for output j: the band and the fit of ``view`` and the data, less
    ``centre`` (the band's centre at view's points; None: the values themselves)."""
    x = 0.5 * (x_lo + x_hi)
    shift = np.zeros(data.n)
    if view is not None:
        c = np.zeros(view["t"].size) if centre is None else centre
        _draw_band(ax, view, j, c, handles)
        if centre is not None:
            shift = np.interp(x, view["t"], centre) if view["dense"] else centre
    _draw_data(ax, data, x, x_lo, x_hi, j, shift, miss, handles)


def _draw_band(ax, view: dict, j: int, c: np.ndarray, handles: dict) -> None:
    t, lo, hi = view["t"], view["lo"][:, j] - c, view["hi"][:, j] - c
    inner_lo, inner_hi = view["inner_lo"][:, j] - c, view["inner_hi"][:, j] - c
    handles.setdefault("outer", _swatch(INNER_COLOR, "the model over the feasible set "
                                        "(guaranteed)", 0.3 if view["dense"] else 0.45))
    if view["dense"]:
        ax.fill_between(t, lo, hi, color=INNER_COLOR, alpha=0.3, lw=0, zorder=3)
        if not np.isnan(inner_lo).all():
            ax.fill_between(t, inner_lo, inner_hi, color=INNER_COLOR, alpha=0.7, lw=0,
                            zorder=3)
            handles["inner"] = _swatch(INNER_COLOR, "reached by proved-consistent "
                                       "parameters", 0.7)
    else:
        ax.vlines(t, lo, hi, color=INNER_COLOR, alpha=0.45, lw=5, zorder=3)
    if view["fit"] is not None:
        (handles["lsq"],) = ax.plot(t, view["fit"][:, j] - c, "-" if view["dense"] else "o",
                                    lw=1.2, ms=3, color=LSQ_COLOR,
                                    label="least-squares fit (--global-lsq)")


def _draw_data(ax, data: Data, x, x_lo, x_hi, j: int, shift, miss, handles: dict) -> None:
    """The measurements as points, their bounds as bars (one collection each, whatever the
    number of rows: pyplot's errorbar takes seconds for 10^4 rows; fainter when there are
    many, under the band)."""
    y_lo, y_hi = (b[:, j] - shift for b in _measured(data))
    y = 0.5 * (y_lo + y_hi)
    from matplotlib.collections import LineCollection
    bars = [np.stack([np.stack([x, y_lo], -1), np.stack([x, y_hi], -1)], axis=1)]
    if not np.array_equal(x_lo, x_hi):
        bars.append(np.stack([np.stack([x_lo, y], -1), np.stack([x_hi, y], -1)], axis=1))
    ax.add_collection(LineCollection(np.concatenate(bars), colors=DATA_COLOR, lw=0.8,
                                     alpha=min(1.0, max(0.05, 300 / data.n))))
    (handles["data"],) = ax.plot(x, y, "o", ms=2.5 if data.n <= 1000 else 1.0, zorder=2.5,
                                 color=DATA_COLOR, label="measurements and their error bounds")
    if miss is not None and miss.size:
        (handles["miss"],) = ax.plot(x[miss], y[miss], "x", ms=7, mew=1.5,
                                     color=OUTLIER_COLOR,
                                     label="rows no feasible parameter fits (outliers)")
