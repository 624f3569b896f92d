"""Peak memory of a whole `boundfit estimate` run against its solve alone, and of drawing and
saving a paving of millions of boxes.

Every figure is the peak resident set size (ru_maxrss from wait4) of one fresh subprocess,
so what Python and the imports take is in each figure:

* `estimate`: the 50 000-row slider-crank case (data generated here, noise uniform in
  [-0.1, 0.1], eps 1e-7): `python -m boundfit.cli estimate ...` against a script that reads
  the same problem and calls `feasible_set` only. The target: whole run <= 2 x solve + 200 MB.
* `paving`: a paving of 3 million boxes (1-D and 2-D, inner and boundary), written with
  `FeasibleSet.save` and drawn with the command's `paving_png`: the peak RSS while doing so
  (VmHWM, reset through /proc/self/clear_refs once the paving is built, Linux) against the
  RSS of the process holding the paving.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchlib import print_table, source_fingerprint

MODEL = "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)"
TARGET_FACTOR, TARGET_EXTRA = 2.0, 200 << 20

SOLVE = """
import sys
from boundfit.estimate import feasible_set
from boundfit.io import problem as pb
data, eps = sys.argv[1], sys.argv[2]
prob = pb.build_problem({"model": sys.argv[3], "data": data, "inputs": ["theta"],
                         "output": "x_c", "error": "0.1", "eps": eps, "out": sys.argv[4],
                         "params": {"L1": (0.0, 10.0), "L2": (0.0, 20.0)}})
model = pb.load_model(prob)
res = feasible_set(model, pb.load_data(prob, model), prob.params, eps=prob.eps)
print(res.n_boxes, res.status)
"""

PAVING = """
import sys
import numpy as np
from boundfit.paving.result import FeasibleSet

def rss(field):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith(field))

n_boxes, dims = int(sys.argv[1]), int(sys.argv[2])
side = int(np.ceil(n_boxes ** (1 / dims)))
idx = np.stack(np.unravel_index(np.arange(n_boxes), (side,) * dims), axis=1).astype(float)
boxes = np.stack([idx / side, (idx + 1) / side], axis=2)        # (n_boxes, dims, 2)
ring = np.abs(idx / side - 0.5).max(axis=1) > 0.4
res = FeasibleSet([f"p{i}" for i in range(dims)], boxes[~ring], boxes[ring], "complete",
                  np.array([[0.0, 1.0]] * dims), 1.0 / side)
del idx, boxes, ring
from boundfit.io.estimate_files import paving_png
holding = rss("VmRSS")
with open("/proc/self/clear_refs", "w") as f:     # the peak so far was the building
    f.write("5")
res.save(sys.argv[3])
png = paving_png(res)
print(holding, rss("VmHWM"))
"""


def peak_rss(cmd: list[str], tmp: Path) -> tuple[int, float, str]:
    """Peak RSS in bytes, wall seconds and stdout of one subprocess (wait4's rusage)."""
    out_path, err_path = tmp / "stdout", tmp / "stderr"
    t0 = time.perf_counter()
    with open(out_path, "wb") as out, open(err_path, "wb") as err:
        pid = os.posix_spawn(cmd[0], cmd, os.environ,
                             file_actions=[(os.POSIX_SPAWN_DUP2, out.fileno(), 1),
                                           (os.POSIX_SPAWN_DUP2, err.fileno(), 2)])
        _, status, usage = os.wait4(pid, 0)
    seconds = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{cmd[:4]} failed:\n{err_path.read_text()[-2000:]}")
    return usage.ru_maxrss * 1024, seconds, out_path.read_text()


def write_data(path: Path, rows: int, seed: int = 1) -> None:
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0.0, 2 * np.pi, rows)
    x = 2 * np.cos(theta) + np.sqrt(36 - (2 * np.sin(theta)) ** 2) + rng.uniform(-0.1, 0.1,
                                                                                   rows)
    with open(path, "w") as f:
        f.write("theta,x_c\n")
        f.writelines(f"{float(t)!r},{float(v)!r}\n" for t, v in zip(theta, x))


def mb(n: float) -> str:
    return f"{n / 2**20:.0f} MB"


def estimate_rows(rows: int, eps: str, tmp: Path) -> list[list[str]]:
    data = tmp / "data.csv"
    write_data(data, rows)
    solve, t_solve, info = peak_rss([sys.executable, "-c", SOLVE, str(data), eps, MODEL,
                                     str(tmp / "unused")], tmp)
    whole, t_whole, _ = peak_rss([sys.executable, "-m", "boundfit.cli", "estimate", "--model",
                                  MODEL, "--data", str(data), "--input", "theta", "--output",
                                  "x_c", "--error", "0.1", "--param", "L1=0:10", "--param",
                                  "L2=0:20", "--eps", eps, "--out", str(tmp / "out"), "-q"],
                                 tmp)
    target = TARGET_FACTOR * solve + TARGET_EXTRA
    boxes, status = info.split()
    return [[f"estimate, {rows} rows, eps {eps} ({boxes} boxes, {status}): solve only",
             mb(solve), f"{t_solve:.1f} s", ""],
            [f"estimate, {rows} rows, eps {eps}: whole `boundfit estimate` run", mb(whole),
             f"{t_whole:.1f} s",
             f"{whole / solve:.2f}x solve; target <= {mb(target)}: "
             f"{'met' if whole <= target else 'NOT met'}"]]


def paving_rows(n_boxes: int, dims: int, tmp: Path) -> list[list[str]]:
    _, seconds, info = peak_rss([sys.executable, "-c", PAVING, str(n_boxes), str(dims),
                                 str(tmp / "p.npz")], tmp)
    holding, peak = (int(v) for v in info.split())
    arrays = n_boxes * dims * 2 * 8
    return [[f"paving, {n_boxes} boxes, {dims}-D ({mb(arrays)} of boxes): holding it",
             mb(holding), "", ""],
            [f"paving, {n_boxes} boxes, {dims}-D: peak while saving and drawing it "
             "(save, paving_png)", mb(peak), f"{seconds:.1f} s",
             f"+{mb(peak - holding)} ({(peak - holding) / n_boxes:.0f} bytes per box)"]]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=50_000)
    ap.add_argument("--eps", default="1e-7")
    ap.add_argument("--boxes", type=int, default=3_000_000)
    ap.add_argument("--part", choices=("all", "estimate", "paving"), default="all")
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    print(f"{platform.node()}, {os.cpu_count()} CPUs, "
          f"{os.sysconf('SC_PHYS_PAGES') * os.sysconf('SC_PAGE_SIZE') / 2**30:.0f} GiB, "
          f"Python {platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M %Z')}")
    print(source_fingerprint())
    rows: list[list[str]] = []
    with tempfile.TemporaryDirectory() as tmp:
        if args.part in ("all", "estimate"):
            rows += estimate_rows(args.rows, args.eps, Path(tmp))
        if args.part in ("all", "paving"):
            for dims in (2, 1):
                rows += paving_rows(args.boxes, dims, Path(tmp))
    print_table(["case", "peak RSS", "wall", "note"], rows, args.markdown)


if __name__ == "__main__":
    main()
