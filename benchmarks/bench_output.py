"""Writing ``boundfit estimate``'s outputs against computing the result (issue 16).

Through the real command (``boundfit.cli.main`` in this process, into a fresh --out each
time): the slider-crank example (examples/slider_crank.csv, 40 measurements, L1 and L2) at
an eps that gives about 10^5 boxes. ``compute`` is the paving alone (``feasible_set``);
``write`` is everything the command does after it: paving.npz, the prediction band at
the data rows, paving.png, residuals.png, summary.json, and the switch of the output
folder (fsync included). For 10^6 boxes the solve is replaced by a SYNTHETIC result: the
10^5-box result with every box cut in ten along its widest side (the same set, ten times
the boxes); with 3 parameters, the 2-parameter boxes times ten slices of a third
parameter c in [-0.1, 0.1] (model + c). Each case runs ``--repeat`` interleaved rounds;
min and median are reported. Targets: write <= compute at 10^5, write <= 5 s at 10^6.

    .venv/bin/python benchmarks/bench_output.py [--repeat 3] [--eps 1.5e-6] [--markdown]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import benchlib  # noqa: E402

import boundfit.estimate  # noqa: E402
from boundfit import FeasibleSet  # noqa: E402
from boundfit.cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "examples" / "slider_crank.csv"
MODEL = "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)"


def command(out: Path, eps: str, third: bool) -> list[str]:
    return ["estimate", "--model", MODEL + (" + c" if third else ""), "--data", str(DATA),
            "--input", "theta", "--output", "x_c", "--error", "0.1", "--param", "L1=0:10",
            "--param", "L2=0:20", *(["--param", "c=-0.1:0.1"] if third else []),
            "--eps", eps, "--max-boxes", "100000000", "--out", str(out), "-q"]


def split(boxes: np.ndarray, k: int) -> np.ndarray:
    """Each (n, 2) box cut into k equal pieces along its widest side."""
    m, n = boxes.shape[:2]
    side = np.argmax(boxes[:, :, 1] - boxes[:, :, 0], axis=1)
    rows = np.arange(m)
    lo, hi = boxes[rows, side, 0], boxes[rows, side, 1]
    edges = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, k + 1)[None, :]
    edges[:, 0], edges[:, -1] = lo, hi
    out = np.repeat(boxes[:, None], k, axis=1)
    out[rows[:, None], np.arange(k)[None, :], side[:, None], 0] = edges[:, :-1]
    out[rows[:, None], np.arange(k)[None, :], side[:, None], 1] = edges[:, 1:]
    return out.reshape(-1, n, 2)


def sliced(boxes: np.ndarray, k: int, lo: float, hi: float) -> np.ndarray:
    """(M, n, 2) boxes times k slices of [lo, hi] in a new last parameter."""
    edges = np.linspace(lo, hi, k + 1)
    third = np.stack([edges[:-1], edges[1:]], axis=1)                    # (k, 2)
    out = np.concatenate([np.repeat(boxes, k, axis=0),
                          np.tile(third, (boxes.shape[0], 1))[:, None, :]], axis=1)
    return out


def synthetic(res: FeasibleSet, third: bool) -> FeasibleSet:
    if third:
        inner, boundary = (sliced(b, 10, -0.1, 0.1) for b in (res.inner, res.boundary))
        box = np.vstack([res.box, [[-0.1, 0.1]]])
        params, eps = res.params + ("c",), dict(res.eps, c=0.02)
    else:
        inner, boundary = split(res.inner, 10), split(res.boundary, 10)
        box, params, eps = res.box, res.params, res.eps
    return FeasibleSet(params, inner, boundary, res.status, box, eps, res.time, res.meta)


def run(out: Path, eps: str, result: FeasibleSet | None, third: bool = False):
    """One command into ``out``: (solve seconds, write seconds, the result, the seconds
    per file from summary.json). With ``result``, the solve returns it (with the traced
    model) instead of paving."""
    real = boundfit.estimate.feasible_set
    marks: dict[str, float] = {}

    def solve(model, *args, **kw):
        marks["start"] = time.perf_counter()
        if result is None:
            res = real(model, *args, **kw)
        else:
            res = result
            res.model = model
        marks["solved"] = time.perf_counter()
        return res

    boundfit.estimate.feasible_set = solve
    try:
        status = main(command(out, eps, third))
        end = time.perf_counter()
    finally:
        boundfit.estimate.feasible_set = real
    if status != 0:
        raise SystemExit(f"the command failed with status {status}")
    paved = FeasibleSet.load(out / "paving.npz")
    files = json.loads((out / "summary.json").read_text())["timing"]["files_s"]
    return marks["solved"] - marks["start"], end - marks["solved"], paved, files


def main_bench() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--eps", default="1.5e-6")
    ap.add_argument("--markdown", action="store_true")
    opts = ap.parse_args()
    print(f"# {benchlib.machine()}")
    print(f"# {benchlib.source_fingerprint(('io', 'paving', 'estimate'))}")
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; {opts.repeat} "
          f"interleaved rounds; eps {opts.eps}")
    times: dict[str, list[float]] = {}
    boxes: dict[str, int] = {}
    per_file: dict[str, dict[str, list[float]]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        sys.stdout.flush()
        _, _, base, _ = run(Path(tmp) / "warm", opts.eps, None)   # warm-up, and the result
        cases = {"10^5 boxes (computed), 2 params": (None, False),
                 "10^6 boxes (synthetic), 2 params": (synthetic(base, False), False),
                 "10^6 boxes (synthetic), 3 params": (synthetic(base, True), True)}
        for r in range(opts.repeat):
            for name, (result, third) in cases.items():
                solve, write, paved, files = run(Path(tmp) / f"{r}-{len(times)}", opts.eps,
                                                 result, third)
                for name_, seconds in files.items():
                    per_file.setdefault(name, {}).setdefault(name_, []).append(seconds)
                if result is None:
                    times.setdefault("compute: " + name, []).append(solve)
                times.setdefault("write: " + name, []).append(write)
                boxes[name] = paved.n_boxes
    compute = min(times["compute: 10^5 boxes (computed), 2 params"])
    rows = []
    for key, ts in times.items():
        name = key.split(": ", 1)[1]
        target = "" if key.startswith("compute") else (
            f"<= compute (min {compute:.2f} s): {'met' if min(ts) <= compute else 'MISSED'}"
            if "10^5" in name else f"<= 5 s: {'met' if min(ts) <= 5 else 'MISSED'}")
        rows.append([key, str(boxes[name]), benchlib.fmt_mm(ts), target])
    benchlib.print_table(["what", "boxes", "min / median", "target"], rows, opts.markdown)
    print()
    names = list(next(iter(per_file.values())))
    benchlib.print_table(["write, median s per file"] + names,
                         [[case] + [f"{statistics.median(f[n]):.2f}" for n in names]
                          for case, f in per_file.items()], opts.markdown)


if __name__ == "__main__":
    main_bench()
