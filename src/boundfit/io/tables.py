"""Reading measurement tables with a header row, checked cell by cell.

Delimited text as real files come: comma, semicolon, tab, ``|`` or whitespace-separated
(``.dat``), sniffed from the header and the first rows or given (``--delimiter``); decimal
commas (``--decimal ,``, with another delimiter); ``#`` comment lines and blank lines
skipped; a row filter (``--where "state == treated"``, :func:`parse_where`).

A cell is decimal text and denotes that decimal real, which a double may not hold (0.1
does not): :func:`read_table` gives each column as the tightest enclosure of its exact
values, a point interval where the text is exactly a double.
"""

from __future__ import annotations

import csv
import io
import os
import re
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .. import interval as iv
from ..checks import MAX_DOUBLE, within_doubles



class InputError(ValueError):
    """Bad input from the user (a file, a column, a value, an option): exit status 2."""


@dataclass(frozen=True)
class Table:
    """The named columns of a table as exact decimal values, and the file line of each row."""
    path: Path
    values: dict[str, list[Decimal]]
    lines: list[int]

    def where(self, k: int) -> str:
        """'FILE line L' for data row k (0-based), for messages."""
        return f"{self.path} line {self.lines[k]}"


#: --delimiter names -> the delimiter (WHITESPACE: runs of spaces and tabs)
WHITESPACE = " "
DELIMITERS = {",": ",", "comma": ",", ";": ";", "semicolon": ";", "\t": "\t", "\\t": "\t",
              "tab": "\t", "|": "|", "pipe": "|", " ": WHITESPACE, "space": WHITESPACE,
              "whitespace": WHITESPACE}
_SNIFFED = ("\t", ",", ";", "|")        # in this order where they split equally well
_SAMPLE = 20                             # data lines the sniffer looks at


def delimiter_option(text: str) -> str:
    """The delimiter a --delimiter text names: , ; | tab (or \\t), whitespace (or space)."""
    key = text if text in DELIMITERS else text.strip().lower()
    if key not in DELIMITERS:
        raise InputError(f"--delimiter must be one of , ; | tab whitespace, got {text!r}")
    return DELIMITERS[key]


def _split(line: str, delimiter: str) -> list[str]:
    """One record's fields (quotes as in CSV); whitespace: runs of spaces and tabs, with
    "..." for a field that holds spaces."""
    if delimiter == WHITESPACE:
        return [m.group(2) if m.group(1) is None else m.group(1).replace('""', '"')
                for m in _WORD.finditer(line)]
    return next(csv.reader([line], delimiter=delimiter, skipinitialspace=True), [])


_WORD = re.compile(r'"((?:[^"]|"")*)"|(\S+)')


def sniff_delimiter(path: Path, lines: list[str]) -> str:
    """The delimiter of a table whose first line is the header: tab for .tsv/.tab files;
    otherwise the one of tab, comma, semicolon and | that splits the header and the first
    data lines into the same number (>= 2) of fields (the most fields where several do),
    else whitespace where runs of blanks do, else the one that splits the header most
    (comma for a one-column table)."""
    if path.suffix.lower() in (".tsv", ".tab"):
        return "\t"
    sample = lines[:_SAMPLE + 1]

    def fields(d: str) -> int:
        counts = {len(_safe_split(line, d)) for line in sample}
        return counts.pop() if len(counts) == 1 else 0
    best = max(_SNIFFED, key=lambda d: (fields(d), -_SNIFFED.index(d)))
    if fields(best) >= 2:
        return best
    if fields(WHITESPACE) >= 2:
        return WHITESPACE
    return max(_SNIFFED, key=lambda d: (len(_safe_split(lines[0], d)), -_SNIFFED.index(d)))


def _safe_split(line: str, delimiter: str) -> list[str]:
    try:
        return _split(line, delimiter)
    except csv.Error:
        return []


def _text(path: Path) -> str:
    """The file's text (UTF-8, a BOM allowed); InputError if it cannot be read."""
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InputError(f"data file not found: {path}") from None
    except IsADirectoryError:
        raise InputError(f"data file is a folder: {path}") from None
    except OSError as exc:
        raise InputError(f"cannot read data file {path}: {exc.strerror or exc}") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a text file (not UTF-8 at byte {exc.start})") from None


def _rows(path: Path, delimiter: str | None) -> tuple[str, list[tuple[int, list[str]]]]:
    """The delimiter (sniffed where it is None) and (file line, fields) of each record,
    blank lines and ``#`` comments skipped."""
    lines = [(no, line) for no, line in enumerate(re.split(r"\r\n|\r|\n", _text(path)), 1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{path}: the data file is empty (no header, no rows)")
    if delimiter is None:
        delimiter = sniff_delimiter(path, [line for _, line in lines])
    if delimiter == WHITESPACE:
        return delimiter, [(no, _split(line, WHITESPACE)) for no, line in lines]
    reader = csv.reader(io.StringIO("\n".join(line for _, line in lines)),
                        delimiter=delimiter, skipinitialspace=True)
    rows = []
    while True:
        first = reader.line_num            # lines consumed before this record
        try:
            row = next(reader)
        except StopIteration:
            return delimiter, rows
        except csv.Error as exc:
            raise InputError(f"{path} line {lines[first][0]}: {_csv_problem(exc)}") from None
        rows.append((lines[first][0], row))


def _csv_problem(exc: csv.Error) -> str:
    if "field larger than field limit" in str(exc):
        return (f"a field longer than {csv.field_size_limit()} characters "
                "(an unclosed quote?)")
    return f"not a valid CSV/TSV record ({exc})"


def exact_number(where: str, value: Any) -> Decimal:
    """The exact value of decimal text or of a number (not a boolean): finite, within the
    float64 range; InputError "WHERE: problem" otherwise. The one check of every data
    number read from a file or the command line."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (str, int, float, Decimal, np.integer, np.floating)):
        raise InputError(f"{where}: not a number: {value!r}")
    try:
        d = Decimal(value.strip() if isinstance(value, str) else
                    int(value) if isinstance(value, np.integer) else value)
    except InvalidOperation:
        raise InputError(f"{where}: not a number: {value!r}") from None
    if not within_doubles(d):
        shown = repr(value) if isinstance(value, str) else str(value)
        raise InputError(f"{where}: {shown} is beyond the float64 range (|x| <= "
                         f"{MAX_DOUBLE:.17g})" if d.is_finite() else
                         f"{where}: {shown} is not a finite number (NaN and infinity are "
                         "not allowed)")
    return d


_DECIMAL_COMMA = re.compile(r"^[+-]?[0-9]*,[0-9]+(?:[eE][+-]?[0-9]+)?$")


def _cell(path: Path, line: int, column: str, cell: str, decimal: str = ".") -> Decimal:
    """The exact value of one cell, written with the decimal mark ``decimal``."""
    where = f"{path} line {line}, column {column!r}"
    if not cell:
        raise InputError(f"{where}: an empty cell")
    if decimal == ",":
        if "." in cell:
            raise InputError(f"{where}: {cell!r} has a '.', but --decimal , was given (a "
                             "thousands separator? write the number without it)")
        return exact_number(where, cell.replace(",", "."))
    try:
        return exact_number(where, cell)
    except InputError as exc:
        if _DECIMAL_COMMA.match(cell):
            raise InputError(f"{exc} (a decimal comma? give --decimal ,)") from None
        raise


def read_cells(path: str | os.PathLike, columns: Sequence[str], delimiter: str | None = None,
               decimal: str = ".", where: "RowFilter | None" = None) -> Table:
    """The named columns of a table file as exact decimal values, every cell checked.

    The first non-blank, non-comment line (``#`` comments) is the header. ``delimiter``:
    ",", ";", "\\t", "|" or WHITESPACE (runs of blanks), or None to sniff it
    (:func:`sniff_delimiter`); ``decimal``: the decimal mark of the cells, "." or "," (then
    the delimiter is not a comma). ``where``: only the rows it keeps (:func:`parse_where`);
    their file lines stay the rows' names. Each named column must exist once, and each of
    its cells (in the rows kept) must be a finite decimal number within the float64 range.
    Raises :class:`InputError` naming the file, the line and the column of the first
    problem.
    """
    path = Path(path)
    if decimal not in (".", ","):
        raise InputError(f"--decimal must be . or ',', got {decimal!r}")
    used, rows = _rows(path, delimiter)
    header = [h.strip() for h in rows[0][1]]
    if decimal == "," and used == ",":
        raise InputError(f"{path}: --decimal , needs a delimiter other than the comma (give "
                         "--delimiter ; for example)")
    if len(rows) == 1:
        raise InputError(f"{path}: the data file has a header but no data rows")
    wanted = list(dict.fromkeys(list(columns) + (where.columns() if where else [])))
    for c in wanted:
        if header.count(c) > 1:
            raise InputError(f"{path}: column {c!r} appears twice in the header")
    missing = [c for c in wanted if c not in header]
    if missing:
        raise InputError(f"{path}: no column {missing[0]!r} (columns: "
                         f"{', '.join(repr(h) for h in header)})")
    index = {c: header.index(c) for c in dict.fromkeys(columns)}
    filtered = {c: header.index(c) for c in (where.columns() if where else ())}
    values: dict[str, list[Decimal]] = {c: [] for c in index}
    lines = []
    for line, row in rows[1:]:
        if len(row) != len(header):
            raise InputError(f"{path} line {line}: {len(row)} fields, the header has "
                             f"{len(header)}")
        if where is not None and not where.keeps(
                {c: row[j].strip() for c, j in filtered.items()},
                lambda c, v, line=line: _cell(path, line, c, v, decimal)):
            continue
        for c, j in index.items():
            values[c].append(_cell(path, line, c, row[j].strip(), decimal))
        lines.append(line)
    if not lines:
        raise InputError(f"{path}: --where {where.text!r} keeps none of its "
                         f"{len(rows) - 1} rows")
    return Table(path, values, lines)


def read_table(path: str | os.PathLike, columns: Sequence[str]) -> dict[str, iv.IntervalArray]:
    """The named columns of a CSV/TSV file (checked as :func:`read_cells` does), each as the
    tightest IntervalArray enclosure of its decimal values."""
    table = read_cells(path, columns)
    return {c: iv.enclose(v) for c, v in table.values.items()}


# --- --where: a row filter, parsed (never eval'd) ------------------------------------------
_COMPARE = {"==": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
            "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}
_FILTER_TOKEN = re.compile(r'\s*(?:(==|!=|<=|>=|<|>)|"((?:[^"]|"")*)"|\'([^\']*)\'|'
                           r'([^\s=!<>"\']+)|(\S))')


@dataclass(frozen=True)
class Comparison:
    """COLUMN OP VALUE: a number compares exactly with the cell's number (every operator),
    a word with the cell's text (== and != only)."""
    column: str
    op: str
    value: Decimal | str

    def holds(self, cell: str, number) -> bool:
        if isinstance(self.value, str):
            return _COMPARE[self.op](cell, self.value)
        return _COMPARE[self.op](number(self.column, cell), self.value)


@dataclass(frozen=True)
class RowFilter:
    """A parsed --where: comparisons joined by ``and`` (binding tighter) and ``or``, held as
    the alternatives, each a list of comparisons that must all hold."""
    text: str
    alternatives: tuple[tuple[Comparison, ...], ...]

    def columns(self) -> list[str]:
        """The columns the filter reads, in order of appearance."""
        return list(dict.fromkeys(c.column for alt in self.alternatives for c in alt))

    def keeps(self, cells: dict[str, str], number) -> bool:
        """Whether a row (its cells by column) passes; ``number(column, cell)`` is the exact
        value of a cell compared with a number (InputError where it is none)."""
        return any(all(c.holds(cells[c.column], number) for c in alt)
                   for alt in self.alternatives)


def parse_where(text: str) -> RowFilter:
    """``--where "state == treated and dose >= 0.5"``: comparisons COLUMN OP VALUE (OP one
    of == != < <= > >=; VALUE a number, compared exactly, or a word; a column or a word
    with blanks or operators in "..." or '...') joined by ``and`` and ``or`` (and binds
    tighter; no parentheses). Parsed by a small tokenizer, never eval'd; InputError with
    the position of anything else."""
    if not isinstance(text, str) or not text.strip():
        raise InputError("--where is empty (give COLUMN == VALUE, for example)")
    tokens = _filter_tokens(text)
    alternatives: list[tuple[Comparison, ...]] = []
    current: list[Comparison] = []
    k = 0
    while True:
        if k + 3 > len(tokens):
            raise _where_error(text, tokens, len(tokens), "expected COLUMN OP VALUE")
        (kind_c, column, col), (kind_op, op, op_col), (kind_v, value, v_col) = tokens[k:k + 3]
        if kind_c == "op" or kind_v == "op":
            raise _where_error(text, tokens, k if kind_c == "op" else k + 2,
                               "expected a column name or a value")
        if kind_op != "op":
            raise _where_error(text, tokens, k + 1, "expected one of == != < <= > >=")
        number = _filter_number(value) if kind_v == "word" else None
        if number is None and op not in ("==", "!="):
            raise _where_error(text, tokens, k + 2, f"{op} compares numbers; {value!r} is "
                               "not a number (compare words with == or !=)")
        current.append(Comparison(column, op, value if number is None else number))
        k += 3
        if k == len(tokens):
            alternatives.append(tuple(current))
            return RowFilter(text, tuple(alternatives))
        kind, joiner, _ = tokens[k]
        if kind != "word" or joiner not in ("and", "or"):
            raise _where_error(text, tokens, k, "expected 'and' or 'or'")
        if joiner == "or":
            alternatives.append(tuple(current))
            current = []
        k += 1


def _filter_tokens(text: str) -> list[tuple[str, str, int]]:
    """(kind, text, column) of each token: "op" (a comparison), "word" (bare), "quoted"."""
    tokens = []
    pos = 0
    stripped = text.rstrip()
    while pos < len(stripped):
        m = _FILTER_TOKEN.match(stripped, pos)
        col = pos + len(m.group(0)) - len(m.group(0).lstrip()) + 1
        op, dq, sq, word, other = m.groups()
        if other is not None:
            raise InputError(f"--where: unexpected {other!r} at column {col} in {text!r} "
                             "(compare with == != < <= > >=)")
        if op is not None:
            tokens.append(("op", op, col))
        elif word is not None:
            tokens.append(("word", word, col))
        else:
            tokens.append(("quoted", dq.replace('""', '"') if dq is not None else sq, col))
        pos = m.end()
    return tokens


def _filter_number(word: str) -> Decimal | None:
    """A bare word that is a finite decimal number, as its exact value (beyond the float64
    range too: the comparison is exact, 'dose < 1e999' keeps every row); None for a word."""
    try:
        d = Decimal(word)
    except InvalidOperation:
        return None
    return d if d.is_finite() else None


def _where_error(text: str, tokens: list, k: int, problem: str) -> InputError:
    where = f" at column {tokens[k][2]}" if k < len(tokens) else " at the end"
    return InputError(f"--where: {problem}{where} in {text!r}")
