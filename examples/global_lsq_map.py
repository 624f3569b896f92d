"""Where scipy's Levenberg-Marquardt converges on the slider crank, beside global_lsq.

Slider crank X_C(theta) = L1 cos(theta) + sqrt(L2^2 - (L1 sin(theta))^2), true L1 = 2,
L2 = 6, N = 30 angles over a full turn, noise N(0, 0.01^2). For each initial guess on a grid
over the box L1 in [0, 10], L2 in [0, 20], ``scipy.optimize.least_squares`` (method "lm",
exact Jacobian) is run as a user would run it, and the start is coloured by the outcome:

* the global minimum (S at the end within 1e-6 relative of the proven minimum);
* another point (a local minimum, a stationary point or a stalled run);
* failure: the mechanism does not assemble at the start (L1 |sin theta| > L2 for some
  angle; the residuals are NaN and scipy refuses to start) or LM runs into NaN.

``global_lsq`` needs no start: its minimiser box is drawn on the map. Run from the repository
root::

    .venv/bin/python examples/global_lsq_map.py                 # docs/figures/global_lsq_map.png
    .venv/bin/python examples/global_lsq_map.py --n 40 --out map.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from boundfit import Data
from boundfit.estimate.global_lsq import global_lsq
from boundfit.models.slider_crank import x_c

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "global_lsq_map.png"
BOX = {"L1": (0.0, 10.0), "L2": (0.0, 20.0)}
GLOBAL, OTHER, FAILED = 0, 1, 2


def problem(N: int = 30, noise: float = 0.01, seed: int = 0) -> Data:
    theta = np.linspace(0, 2 * np.pi, N, endpoint=False)
    y = x_c(theta=theta, L1=2.0, L2=6.0) + np.random.default_rng(seed).normal(0, noise, N)
    return Data(inputs={"theta": theta}, y=y, error=0.1)


def lm_outcome(data: Data, x0, target: float) -> int:
    theta = data.inputs["theta"]

    def r(p):
        return data.y - x_c(theta=theta, L1=p[0], L2=p[1])

    def J(p):
        return -x_c.gradient(theta=theta, L1=p[0], L2=p[1])[1]
    try:
        with np.errstate(all="ignore"):
            sol = least_squares(r, x0, jac=J, method="lm")
    except (ValueError, np.linalg.LinAlgError):
        return FAILED
    S = 2 * sol.cost
    if not np.isfinite(S):
        return FAILED
    return GLOBAL if S <= target * (1 + 1e-6) else OTHER


def lm_map(data: Data, target: float, n: int = 40):
    L1 = np.linspace(*BOX["L1"], n + 2)[1:-1]
    L2 = np.linspace(*BOX["L2"], n + 2)[1:-1]
    out = np.array([[lm_outcome(data, [a, b], target) for a in L1] for b in L2])
    return L1, L2, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40, help="grid of n x n initial guesses")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = ap.parse_args()
    data = problem()
    res = global_lsq(x_c, data, BOX, tol=1e-8)
    print(res)
    L1, L2, out = lm_map(data, float(res.minimum.hi), args.n)
    total = out.size
    for code, label in ((GLOBAL, "global minimum"), (OTHER, "another point"),
                        (FAILED, "failed (no assembly / NaN)")):
        k = int((out == code).sum())
        print(f"LM from {label}: {k}/{total} starts ({100 * k / total:.1f}%)")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 5), constrained_layout=True)
    cmap = ListedColormap(["#4caf50", "#ff9800", "#d32f2f"])
    dl, dh = (L1[1] - L1[0]) / 2, (L2[1] - L2[0]) / 2
    ax.imshow(out, origin="lower", cmap=cmap, vmin=0, vmax=2, aspect="auto",
              extent=(L1[0] - dl, L1[-1] + dl, L2[0] - dh, L2[-1] + dh))
    ax.plot([0, 10], [0, 10], "k--", lw=0.8)
    ax.text(6.5, 5.0, "L2 = L1", rotation=20, fontsize=8)
    ax.plot(*res.x, "w*", ms=14, mec="k")
    ax.set_xlabel("initial L1")
    ax.set_ylabel("initial L2")
    ax.set_title(f"scipy LM from {total} initial guesses")
    ax.legend(handles=[Patch(color="#4caf50", label="converges to the global minimum"),
                       Patch(color="#ff9800", label="ends elsewhere"),
                       Patch(color="#d32f2f", label="fails (does not assemble)"),
                       plt.Line2D([], [], marker="*", color="w", mec="k", ms=12, ls="",
                                  label="global_lsq, no guess")], loc="upper right",
              fontsize=8)
    hull = np.array([res.hull()[p] for p in res.params])
    bx.set_title("global_lsq: proven minimiser boxes (zoom)")
    for b in res.minimizers:
        bx.add_patch(plt.Rectangle((b[0, 0], b[1, 0]), b[0, 1] - b[0, 0], b[1, 1] - b[1, 0],
                                   fill=False, ec="C0"))
    pad = 2 * max(hull[0, 1] - hull[0, 0], hull[1, 1] - hull[1, 0])
    bx.set_xlim(hull[0, 0] - pad, hull[0, 1] + pad)
    bx.set_ylim(hull[1, 0] - pad, hull[1, 1] + pad)
    bx.plot(*res.x, "k*", ms=10)
    bx.set_xlabel("L1")
    bx.set_ylabel("L2")
    bx.ticklabel_format(useOffset=False)
    bx.xaxis.set_major_locator(plt.MaxNLocator(4))
    m = res.minimum
    bx.text(0.02, 0.02, f"min S in [{float(m.lo):.10g}, {float(m.hi):.10g}]\n"
            f"{res.n_boxes} boxes, {res.time:.2f} s, status {res.status}",
            transform=bx.transAxes, fontsize=8)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
