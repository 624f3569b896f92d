"""Pessimism of the natural inclusion and how subdivision shrinks it (the paper's Example 3.1).

f(x) = x**2 - 3 (x - exp(x)) on [0, 1]. Its natural inclusion is [0, 3e + 1] ~ [0, 9.16]
while the true range is [3, 3e - 2] ~ [3, 6.16]: f is increasing on [0, 1] because
f'(x) = 2x - 3 + 3 exp(x) >= 2x > 0 for x > 0 (f'(0) = 0), so its range over [a, b] is
[f(a), f(b)], with f(0) = 3 and f(1) = 3e - 2 exactly.

For m = 1, 2, 4, ..., 1024 uniform pieces of [0, 1] of width h = 1/m, this script encloses f
on all pieces at once (one vectorized ``Model.enclose`` call per m and form) in the natural,
centred (mean value) and combined (intersection) forms, and reports

* the hull of the m enclosures and its excess width over the true range [3, 3e - 2];
* the largest excess width of one piece's enclosure over f's range on that piece;
* observed convergence orders, log2 of the ratio of successive excess widths.

Run from the repository root::

    .venv/bin/python examples/inclusion_convergence.py            # tables + docs/figures/...
    .venv/bin/python examples/inclusion_convergence.py --out fig.png --markdown tables.md

The functions are importable (tests/test_example_3_1.py uses them), so the documentation
(docs/inclusion.md) and the test check the same numbers.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import mpmath
import numpy as np

from boundfit import exp, interval as iv, model

FORMS = ("natural", "centred", "combined")
DEFAULT_KS = tuple(range(11))          # m = 2**k pieces: 1, 2, 4, ..., 1024
DEFAULT_OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "inclusion_convergence.png"
PREC = 60                               # decimal digits for the exact values


@model(params=["x"])
def f(x):
    """The paper's Example 3.1 (x**2 is traced as sqr(x), the paper's square function)."""
    return x**2 - 3 * (x - exp(x))


def f_exact(x) -> mpmath.mpf:
    """f(x) in multiple precision (x a float or an mpf)."""
    with mpmath.workdps(PREC):
        x = mpmath.mpf(x)
        return x**2 - 3 * (x - mpmath.exp(x))


def true_range() -> tuple[mpmath.mpf, mpmath.mpf]:
    """The exact range of f over [0, 1]: [f(0), f(1)] = [3, 3e - 2] (f is increasing)."""
    with mpmath.workdps(PREC):
        return mpmath.mpf(3), 3 * mpmath.e - 2


def pieces(m: int) -> iv.IntervalArray:
    """m uniform sub-intervals of [0, 1] (the edges k/m are exact doubles for m = 2**k)."""
    edges = np.arange(m + 1, dtype=float) / m
    return iv.IntervalArray(edges[:-1], edges[1:])


def enclosures(m: int, form: str) -> iv.IntervalArray:
    """The enclosures of f on the m pieces, shape (m,), in one vectorized call."""
    return f.enclose(pieces(m), form=form)


def hull(enc: iv.IntervalArray) -> tuple[float, float]:
    """The interval hull of an array of enclosures."""
    return float(enc.lo.min()), float(enc.hi.max())


def _excess(lo, hi, true_lo, true_hi) -> float:
    """(hi - lo) - (true_hi - true_lo), evaluated in multiple precision."""
    with mpmath.workdps(PREC):
        return float((mpmath.mpf(hi) - mpmath.mpf(lo)) - (true_hi - true_lo))


def piece_excess(m: int, enc: iv.IntervalArray) -> np.ndarray:
    """Excess width of each piece's enclosure over f's range on that piece (>= 0)."""
    edges = np.arange(m + 1, dtype=float) / m
    with mpmath.workdps(PREC):
        fe = [f_exact(e) for e in edges]
        out = [(mpmath.mpf(hi) - mpmath.mpf(lo)) - (fe[i + 1] - fe[i])
               for i, (lo, hi) in enumerate(zip(enc.lo.tolist(), enc.hi.tolist()))]
        return np.array([float(x) for x in out])


def convergence_table(ks=DEFAULT_KS) -> list[dict]:
    """One row per m = 2**k: the hull, its width and excess, and the max per-piece excess
    for each form, with the observed orders log2(excess(m/2) / excess(m)) (None on the first
    row). Keys: m, h, and for each form F: F_lo, F_hi, F_width, F_excess, F_piece_excess,
    F_order, F_piece_order."""
    t_lo, t_hi = true_range()
    rows: list[dict] = []
    for k in ks:
        m = 2**k
        row: dict = {"m": m, "h": 1.0 / m}
        for form in FORMS:
            enc = enclosures(m, form)
            lo, hi = hull(enc)
            row[f"{form}_lo"], row[f"{form}_hi"] = lo, hi
            row[f"{form}_width"] = hi - lo
            row[f"{form}_excess"] = _excess(lo, hi, t_lo, t_hi)
            row[f"{form}_piece_excess"] = float(piece_excess(m, enc).max())
        rows.append(row)
    for prev, row in zip([None] + rows[:-1], rows):
        for form in FORMS:
            for key, order in ((f"{form}_excess", f"{form}_order"),
                               (f"{form}_piece_excess", f"{form}_piece_order")):
                row[order] = None if prev is None else _order(prev[key], row[key],
                                                              row["m"] / prev["m"])
    return rows


def _order(e_coarse: float, e_fine: float, refinement: float) -> float | None:
    if e_coarse <= 0 or e_fine <= 0:
        return None
    return math.log(e_coarse / e_fine) / math.log(refinement)


def _fmt_order(x) -> str:
    return "" if x is None else f"{x:.3f}"


def markdown_tables(rows: list[dict]) -> str:
    """Two Markdown tables: the hull over [0, 1], and the max per-piece excess."""
    t_lo, t_hi = true_range()
    out = [f"Hull of the enclosures of the m pieces of [0, 1] (true range [3, 3e-2] = "
           f"[{mpmath.nstr(t_lo, 17)}, {mpmath.nstr(t_hi, 17)}], width "
           f"{mpmath.nstr(t_hi - t_lo, 17)}); excess = hull width - true width; "
           "order = log2(excess(m/2) / excess(m)).", ""]
    head = ["m", "h"]
    for form in FORMS:
        head += [f"{form} hull", "excess", "order"]
    out.append("| " + " | ".join(head) + " |")
    out.append("|" + "---:|" * len(head))
    for r in rows:
        cells = [str(r["m"]), f"{r['h']:.3g}"]
        for form in FORMS:
            cells += [f"[{r[form + '_lo']:.6f}, {r[form + '_hi']:.6f}]",
                      f"{r[form + '_excess']:.3e}", _fmt_order(r[form + "_order"])]
        out.append("| " + " | ".join(cells) + " |")
    out += ["", "Largest excess width of one piece's enclosure over f's range on that piece; "
            "order = log2(excess(m/2) / excess(m)).", ""]
    head = ["m", "h"]
    for form in FORMS:
        head += [f"{form} max excess", "order"]
    out.append("| " + " | ".join(head) + " |")
    out.append("|" + "---:|" * len(head))
    for r in rows:
        cells = [str(r["m"]), f"{r['h']:.3g}"]
        for form in FORMS:
            cells += [f"{r[form + '_piece_excess']:.3e}", _fmt_order(r[form + "_piece_order"])]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def plot(rows: list[dict], path: Path) -> None:
    """Log-log plot of the excess widths against h, with reference slopes 1 and 2."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = np.array([r["h"] for r in rows])
    style = {"natural": dict(color="tab:red", marker="o", ms=7, lw=2),
             "centred": dict(color="tab:blue", marker="s", ms=8, lw=2.5),
             "combined": dict(color="gold", marker="^", ms=4, lw=1.2, ls="--")}
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.4), sharey=True)
    panels = (("_excess", "_order", "Hull over [0, 1]: hull width − true width (3e − 5 ≈ 3.155)"),
              ("_piece_excess", "_piece_order",
               "Worst piece [x]: width of enclosure − width of f([x])"))
    for ax, (suffix, order, title) in zip(axes, panels):
        for form in FORMS:
            e = np.array([r[form + suffix] for r in rows])
            same = form == "combined" and all(
                r["combined" + suffix] == r["centred" + suffix] for r in rows)
            label = (f"{form}{' (= centred here)' if same else ''}: "
                     f"observed order {rows[-1][form + order]:.2f}")
            ax.loglog(h, e, label=label, **style[form])
        # reference slopes, offset by a factor 2 from the finest natural and centred points
        ref = np.array([h.min(), h.max()])
        e_nat, e_cen = rows[-1]["natural" + suffix], rows[-1]["centred" + suffix]
        ax.loglog(ref, 2.0 * e_nat * (ref / h.min()), color="0.4", ls=":", lw=1.5,
                  label="reference slope 1 (∝ h)")
        ax.loglog(ref, 0.5 * e_cen * (ref / h.min())**2, color="0.4", ls="-.", lw=1.5,
                  label="reference slope 2 (∝ h²)")
        ax.set_title(title, fontsize=11)
        ax.set_xlabel("sub-interval width h = 1/m")
        ax.grid(True, which="major", alpha=0.4)
        ax.grid(True, which="minor", alpha=0.12)
        inv = lambda x: 1.0 / np.maximum(x, 1e-300)  # noqa: E731  (h <-> m = 1/h)
        top = ax.secondary_xaxis("top", functions=(inv, inv))
        top.set_xlabel("number of pieces m")
        ax.legend(loc="lower right", fontsize=8.5)
    axes[0].set_ylabel("excess width")
    fig.suptitle(f"Excess width of interval enclosures of f(x) = x² − 3(x − exp(x)) on "
                 f"[0, 1] cut into m = 1 … {rows[-1]['m']} pieces", fontsize=12)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def example_3_1() -> dict:
    """The enclosures over the whole of [0, 1] (m = 1) in the three forms."""
    X = iv.interval(0, 1)
    return {"f(X)": f(X), **{form: f.enclose(X, form=form) for form in FORMS}}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help=f"figure path (default {DEFAULT_OUT})")
    parser.add_argument("--markdown", type=Path, default=None,
                        help="also write the Markdown tables to this file")
    parser.add_argument("--kmax", type=int, default=DEFAULT_KS[-1],
                        help="largest k, for m = 2**k pieces (default 10)")
    args = parser.parse_args(argv)

    print(f"model: {f.text}")
    for name, enc in example_3_1().items():
        print(f"  {name:>8} over [0, 1]: {enc}")
    t_lo, t_hi = true_range()
    print(f"  paper natural [0, 3e+1] = [0, {mpmath.nstr(3 * mpmath.e + 1, 17)}]; "
          f"true range [3, 3e-2] = [3, {mpmath.nstr(t_hi, 17)}]")
    print()
    rows = convergence_table(range(args.kmax + 1))
    text = markdown_tables(rows)
    print(text)
    if args.markdown:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(text)
        print(f"tables written to {args.markdown}")
    plot(rows, args.out)
    print(f"figure written to {args.out}")


if __name__ == "__main__":
    main()
