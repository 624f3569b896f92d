"""The reproduction's result files (``boundfit reproduce``): CSV and Markdown tables, PNG
figures and JSON, each written atomically (:func:`boundfit.io.output_set.atomic_write`);
progress on stderr: :class:`boundfit.io.progress.Progress`. (The estimate command's files
are :mod:`boundfit.io.estimate_files`'.)"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..io.output_set import atomic_write
from ..io.json_text import to_json


def _cell(v: Any) -> Any:
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return "" if math.isnan(v) else repr(v)
    if isinstance(v, np.integer):
        return int(v)
    return v


def write_csv(path, rows: Sequence[dict], columns: Sequence[str] | None = None) -> Path:
    """Rows (dicts) as CSV; floats with full precision (repr), booleans as true/false."""
    columns = list(columns or (rows[0].keys() if rows else []))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c, "")) for c in columns])
    return atomic_write(path, buf.getvalue())


def read_csv(path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fmt(v: Any, digits: int = 4) -> str:
    """A table cell: floats to ``digits`` decimals, booleans as yes/no."""
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "**no**"
    if isinstance(v, (float, np.floating)):
        if math.isnan(v):
            return "-"
        return f"{v:.{digits}f}"
    return str(v)


def md_table(rows: Sequence[dict], columns: Sequence[tuple[str, str]], digits: int = 4) -> str:
    """A Markdown table; ``columns`` are (key, header) pairs; a key may map to a callable
    cell formatter through ``(key, header, func)``."""
    heads = [c[1] for c in columns]
    lines = ["| " + " | ".join(heads) + " |", "|" + "|".join("---" for _ in heads) + "|"]
    for r in rows:
        cells = []
        for c in columns:
            v = r.get(c[0])
            cells.append(c[2](v) if len(c) > 2 else fmt(v, digits))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def save_figure(fig, path, dpi: int = 120) -> Path:
    """Save a matplotlib Figure as PNG, atomically."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write(path, buf.getvalue())


def write_json(path, obj: Any) -> Path:
    return atomic_write(path, to_json(obj))
