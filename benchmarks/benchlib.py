"""What the benchmark scripts share: best-of-n timing, and the tables (plain text, or
Markdown for BENCHMARKS.md)."""

from __future__ import annotations

import time


def best_time(fn, repeat: int) -> float:
    """Best wall time of ``fn()`` over ``repeat`` calls, after one warm-up call."""
    fn()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def fmt_ratio(v: float | None) -> str:
    if v is None:
        return "n/a"
    return f"{v:.0f}x" if v >= 100 else f"{v:.1f}x" if v >= 10 else f"{v:.2f}x"


def print_table(headers: list[str], rows: list[list[str]], markdown: bool) -> None:
    """A table with a left-aligned first column and right-aligned numbers."""
    if markdown:
        print("| " + " | ".join(headers) + " |")
        print("|" + "|".join("---" if i == 0 else "---:" for i in range(len(headers))) + "|")
        for r in rows:
            print("| " + " | ".join(r) + " |")
        return
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h)
              for i, h in enumerate(headers)]

    def cells(values):
        return "  ".join(v.ljust(w) if i == 0 else v.rjust(w)
                         for i, (v, w) in enumerate(zip(values, widths)))
    line = cells(headers)
    print(line)
    print("-" * len(line))
    for r in rows:
        print(cells(r))
