"""Reading measurement tables: CSV or TSV with a header row, checked cell by cell."""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path
from typing import Sequence

import numpy as np


class InputError(ValueError):
    """Bad input from the user (a file, a column, a value, an option): exit status 2."""


def _delimiter(path: Path, header: str) -> str:
    suffix = path.suffix.lower()
    if suffix in (".tsv", ".tab"):
        return "\t"
    if suffix == ".csv":
        return ","
    if "\t" in header and "," not in header:
        return "\t"
    if ";" in header and "," not in header:
        return ";"
    return ","


def read_table(path: str | os.PathLike, columns: Sequence[str]) -> dict[str, np.ndarray]:
    """The named columns of a CSV/TSV file as float arrays.

    The first non-blank, non-comment line (``#`` comments) is the header. Each named column
    must exist, and each of its cells must be a finite number. TSV is chosen for ``.tsv``/
    ``.tab`` files, or when the header has tabs and no commas. Raises :class:`InputError`
    naming the file, the line and the column of the first problem.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InputError(f"data file not found: {path}") from None
    except IsADirectoryError:
        raise InputError(f"data file is a folder: {path}") from None
    except OSError as exc:
        raise InputError(f"cannot read data file {path}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a text file (not UTF-8 at byte {exc.start})") from None
    lines = [(no, line) for no, line in enumerate(text.splitlines(), 1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{path}: the data file is empty (no header, no rows)")
    delim = _delimiter(path, lines[0][1])
    rows = list(csv.reader(io.StringIO("\n".join(line for _, line in lines)),
                           delimiter=delim, skipinitialspace=True))
    header = [h.strip() for h in rows[0]]
    if len(rows) == 1:
        raise InputError(f"{path}: the data file has a header but no data rows")
    seen: set[str] = set()
    for h in header:
        if h in columns and h in seen:
            raise InputError(f"{path}: column {h!r} appears twice in the header")
        seen.add(h)
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(f"{path}: no column {missing[0]!r} (columns: "
                         f"{', '.join(repr(h) for h in header)})")
    index = {c: header.index(c) for c in columns}
    out = {c: np.empty(len(rows) - 1) for c in columns}
    for k, (row, (line_no, _)) in enumerate(zip(rows[1:], lines[1:])):
        if len(row) != len(header):
            raise InputError(f"{path} line {line_no}: {len(row)} fields, the header has "
                             f"{len(header)}")
        for c, j in index.items():
            cell = row[j].strip()
            try:
                v = float(cell)
            except ValueError:
                what = "an empty cell" if not cell else f"not a number: {cell!r}"
                raise InputError(f"{path} line {line_no}, column {c!r}: {what}") from None
            if not math.isfinite(v):
                raise InputError(f"{path} line {line_no}, column {c!r}: {cell!r} is not a "
                                 "finite number (NaN and infinity are not allowed)")
            out[c][k] = v
    return out


def line_numbers(path: str | os.PathLike) -> list[int]:
    """The file line of each data row (for messages about row k)."""
    text = Path(path).read_bytes().decode("utf-8-sig")
    lines = [no for no, line in enumerate(text.splitlines(), 1)
             if line.strip() and not line.lstrip().startswith("#")]
    return lines[1:]
