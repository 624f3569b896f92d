"""An estimation problem from command-line options or a TOML file, checked before any work.

TOML schema (every key optional unless marked; paths are relative to the TOML file)::

    model = "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)"   # or model_file = "m.py:f"
    data = "slider_crank.csv"          # required: CSV/TSV with a header
    inputs = ["theta"]                 # input columns (model inputs), a list or one name
    output = "x_c"                     # the measured column (with error / error_column)
    error = 0.1                        # |e| <= 0.1; or [lo, hi]: e in [lo, hi]
    # error_column = "err"             # per-row bound |e_k| <= err_k
    # lo_column = "lo"; hi_column = "hi"   # interval data instead of output + error
    input_error = 0.0                  # inputs known within +-d (or a table: {theta = 1e-3})
    eps = "0.1%"                       # or 1e-3 (a width), or a table {L1 = 1e-3, L2 = "0.1%"}
    outliers = 0
    max_boxes = 1000000
    out = "results"
    global_lsq = false
    # error = "5%"; error = "0.1 + 2%"   # |e_k| <= 0.1 + 0.02 |y_k|
    # inputs = {t = "t (h)"}           # model name = column header (or ["t=t (h)"])
    # where = "state == treated"       # only these rows
    # delimiter = ";"; decimal = ","   # else the delimiter is sniffed, the mark is "."

    [params]                           # required: name = [lo, hi]
    L1 = [0, 10]
    L2 = [0, 20]

    # [const]                          # named constants of the model text (exact)
    # g = 9.81

Numbers in the file mean what they say in decimal, as on the command line: ``error = 0.1``
is the real 0.1 (TOML floats are parsed as :class:`~decimal.Decimal`), enclosed in the
tightest float interval; a search range is rounded outward. Every value must have its TOML
type: a string or a boolean where a number is expected, a float where an integer is
expected, an array or a table where a single value is expected, and unknown keys are errors.
"""

from __future__ import annotations

import hashlib
import importlib.util
import re
import tomllib
from dataclasses import dataclass, field
from decimal import MAX_EMAX, MIN_EMIN, Context, Decimal, Inexact
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import checks
from .. import interval as iv
from ..estimate.data import Data
from ..expr.graph import TracingError
from ..expr.model import Model
from ..paving.resolution import rel
from .expression import ExpressionError, check_names, parse_model, split_outputs
from .tables import (InputError, RowFilter, Table, delimiter_option, exact_number,
                     parse_where, read_cells)

DEFAULT_EPS = rel(1e-3)      # the command line's: a thousandth of each parameter's range


@dataclass
class Problem:
    """What to estimate; everything needed to echo it in summary.json."""
    data: Path
    params: dict[str, tuple[float, float]]
    inputs: list[str] = field(default_factory=list)
    model: str | None = None
    model_file: str | None = None
    output: list[str] = field(default_factory=list)   # the measured column(s), one per output
    error: Any = None                 # exact Decimal E, or (lo, hi); or {output: either}
    error_column: Any = None          # a column, or {output: column}
    lo_column: str | None = None
    hi_column: str | None = None
    input_error: Any = None           # None, exact Decimal D, or {name: D}
    eps: Any = DEFAULT_EPS            # a width, rel(f), or {param: either} (see eps_value)
    outliers: int = 0
    max_boxes: int = 10**6
    out: Path | None = None
    global_lsq: bool = False
    const: dict[str, Decimal] = field(default_factory=dict)   # named constants of --model
    where: RowFilter | None = None
    delimiter: str | None = None      # None: sniffed (see tables.sniff_delimiter)
    decimal: str = "."
    columns: dict[str, str] = field(default_factory=dict)     # model name -> header
    config: Path | None = None

    def column(self, name: str) -> str:
        """The header of the column that holds the model input or output ``name``."""
        return self.columns.get(name, name)

    def echo(self) -> dict:
        """The problem as data for summary.json (exact Decimals as they are: the JSON
        writer, io/json_text.py, writes them as numbers)."""
        d = {k: getattr(self, k) for k in KEYS}
        d["error"] = _error_echo(self.error)
        d["where"] = self.where.text if self.where else None
        d["columns"] = dict(self.columns)
        d["data"] = str(self.data.resolve())
        d["out"] = str(self.out.resolve()) if self.out else None
        d["params"] = {k: [lo, hi] for k, (lo, hi) in self.params.items()}
        d["output"] = (self.output[0] if len(self.output) == 1 else self.output) or None
        d["eps"] = _eps_echo(self.eps)
        d["config"] = str(self.config.resolve()) if self.config else None
        try:
            d["data_sha256"] = hashlib.sha256(self.data.read_bytes()).hexdigest()
        except OSError:
            d["data_sha256"] = None
        return d


# --- parsing option values ---------------------------------------------------------------
# Data numbers (error bounds, input errors, search ranges) keep their exact decimal value;
# tuning numbers (eps) are plain floats. Text comes from the command line; TOML values are
# type-checked first (_check_toml) and then go through the same functions. The text is
# parsed here (tables.exact_number); the rules are boundfit.checks'.
def number(name: str, value: Any) -> float:
    """A tuning number (not data): the nearest float."""
    return float(exact_number(name, value))


def integer(name: str, value: Any, lo: int) -> int:
    """An integer >= lo, or its decimal digits as text (:func:`checks.whole_number`'s rule)."""
    if isinstance(value, str):
        try:
            value = int(value.strip(), 10)
        except ValueError:
            pass                              # not digits: refused by the rule, as written
    return _checked(checks.whole_number, name, value, lo)


def positive(name: str, value: Any) -> float:
    """A tuning number > 0 whose nearest float is > 0 (:func:`checks.real_number`'s rule:
    1e-400 is refused, its float is 0), as that float."""
    return _checked(checks.real_number, name, exact_number(name, value), 0, True)


def _nonneg(name: str, value: Any) -> Decimal:
    """A data number >= 0, exact (:func:`checks.exact_real`'s rule)."""
    return _checked(checks.exact_real, name, exact_number(name, value), 0)


def _checked(rule: Callable[..., Any], *args: Any) -> Any:
    """``rule(*args)``, a validator of :mod:`boundfit.checks`; what it refuses an
    InputError (bad input: exit status 2)."""
    try:
        return rule(*args)
    except ValueError as exc:
        raise InputError(str(exc)) from None


def eps_spec(value: Any, name: str) -> float | rel:
    """One eps: a width (a number > 0) or, written "P%", P percent of each range."""
    if isinstance(value, str) and value.strip().endswith("%"):
        return rel(positive(name, value.strip()[:-1]) / 100)
    return positive(name, value)


def eps_value(value: Any, params: dict) -> float | rel | dict:
    """eps from the command line (the texts of the --eps options: "W", "P%", "NAME=W" or
    "NAME=P%", one default and any number of per-parameter ones) or from a config
    (:func:`eps_spec` of a value, or a table of them), for :func:`feasible_set`: one width
    or rel for all parameters, or a dict with one per parameter (the default, else
    DEFAULT_EPS, where a parameter is not named)."""
    if value is None:
        return DEFAULT_EPS
    if isinstance(value, (float, rel)):
        return value
    named, default = dict(value) if isinstance(value, dict) else {}, None
    for text in value if isinstance(value, list) else []:
        name, eq, width = str(text).partition("=")
        if not eq:
            if default is not None:
                raise InputError("give one --eps for all parameters (and NAME=EPS for some)")
            default = eps_spec(text, "--eps")
        elif name.strip() in named:
            raise InputError(f"--eps gives {name.strip()!r} twice")
        else:
            named[name.strip()] = eps_spec(width, f"--eps {name.strip()}")
    unknown = sorted(set(named) - set(params))
    if unknown:
        raise InputError(f"eps names {unknown[0]!r}, which is not a --param (the parameters "
                         f"are {', '.join(params)})")
    default = DEFAULT_EPS if default is None else default
    return {p: named.get(p, default) for p in params} if named else default


def _eps_echo(eps: Any) -> Any:
    """eps for summary.json: widths as numbers, rel(f) as "P%"."""
    if isinstance(eps, dict):
        return {k: _eps_echo(v) for k, v in eps.items()}
    return f"{eps.fraction * 100:g}%" if isinstance(eps, rel) else eps


def param_range(name: str, value: Any) -> tuple[float, float]:
    """[lo, hi] or "lo:hi" -> float (lo, hi), lo <= hi, rounded outward: the search box
    contains the box of the exact values."""
    if isinstance(value, str):
        parts = value.split(":")
        if len(parts) != 2:
            raise InputError(f"the range of parameter {name!r} must be LO:HI, got {value!r}")
    elif isinstance(value, (list, tuple)) and len(value) == 2:
        parts = list(value)
    else:
        raise InputError(f"the range of parameter {name!r} must be [lo, hi], got {value!r}")
    lo, hi = (exact_number(f"the range of parameter {name!r}", p) for p in parts)
    if lo > hi:
        raise InputError(f"the range of parameter {name!r} is inverted: {lo} > {hi}")
    box = iv.enclose([lo, hi])
    return float(box.lo[0]), float(box.hi[1])


def params_from_options(items: list[str]) -> dict[str, tuple[float, float]]:
    """--param NAME=LO:HI (repeated)."""
    out: dict[str, tuple[float, float]] = {}
    for item in items:
        name, sep, rng = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError(f"--param must be NAME=LO:HI, got {item!r}")
        if name in out:
            raise InputError(f"duplicated parameter {name!r} (--param given twice)")
        out[name] = param_range(name, rng.strip())
    return out


@dataclass(frozen=True)
class RelativeError:
    """|e_k| <= absolute + relative * |y_k|: ``--error 5%`` (relative 0.05), ``--error
    "0.1 + 2%"``; both exact decimals (``relative`` is P/100 of the text's P)."""
    absolute: Decimal
    relative: Decimal
    text: str

    def bounds(self, y: list[Decimal]) -> iv.IntervalArray:
        """Enclosures of the bound of each measurement: the exact decimal E + P/100 |y_k|
        rounded outward once, where 60 digits hold it exactly (as an error column of the
        exact bounds would give), else the outward interval arithmetic of the terms'
        enclosures (a cell such as 1e-999999999 next to E = 0.1: its exact sum has a
        billion digits)."""
        ctx = Context(prec=60, Emax=MAX_EMAX, Emin=MIN_EMIN, traps=[])
        exact: list[Decimal | None] = []
        for v in y:
            ctx.clear_flags()
            b = ctx.add(self.absolute, ctx.multiply(self.relative, ctx.abs(v)))
            exact.append(None if ctx.flags[Inexact] else b)
        enc = iv.enclose([Decimal(0) if b is None else b for b in exact])
        rows = [k for k, b in enumerate(exact) if b is None]
        if rows:
            term = iv.mul(iv.enclose(self.relative), iv.abs(iv.enclose([y[k] for k in rows])))
            loose = iv.add(iv.enclose(self.absolute), term)
            lo, hi = enc.lo.copy(), enc.hi.copy()
            lo[rows], hi[rows] = loose.lo, loose.hi
            enc = iv.IntervalArray(lo, hi)
        return enc


def _relative_error(name: str, text: str) -> RelativeError:
    """"P%", "E + P%" or "P% + E" as a RelativeError (each part >= 0, exact)."""
    parts = [part.strip() for part in text.split("+")]
    relative = [q[:-1] for q in parts if q.endswith("%")]
    absolute = [q for q in parts if not q.endswith("%")]
    if len(relative) != 1 or len(absolute) > 1 or len(parts) > 2:
        raise InputError(f"{name} must be E, LO:HI, P% or E + P% (absolute plus relative "
                         f"to |y|), got {text!r}")
    return RelativeError(_nonneg(name, absolute[0]) if absolute else Decimal(0),
                         _nonneg(name, relative[0].strip()).scaleb(-2), text.strip())


def _error_echo(error: Any) -> Any:
    """An error bound for summary.json: a RelativeError as its text."""
    if isinstance(error, dict):
        return {k: _error_echo(v) for k, v in error.items()}
    return error.text if isinstance(error, RelativeError) else error


def error_value(value: Any, name: str = "the error bound"
                ) -> Decimal | tuple[Decimal, Decimal] | RelativeError:
    """--error E (|e| <= E), LO:HI / [lo, hi] (e in [lo, hi]), P% or "E + P%" (|e_k| <=
    E + P/100 |y_k|), as exact values."""
    if isinstance(value, RelativeError):            # a config's, converted already
        return value
    if isinstance(value, str) and "%" in value:
        return _relative_error(name, value)
    if isinstance(value, str) and ":" in value:
        value = value.split(":")
        if len(value) != 2:
            raise InputError(f"--error must be E or LO:HI, got {':'.join(value)!r}")
    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise InputError(f"{name} must be one bound E or a pair [lo, hi], got {value!r}")
        lo, hi = (exact_number(name, v) for v in value)
        if lo > hi:
            raise InputError(f"the error bounds are inverted: {lo} > {hi}")
        return (lo, hi)
    return _nonneg(name, value)


def input_error_value(items: Any, name: str = "the input error") -> Any:
    """--input-error D (every input) or NAME=D (repeated); TOML: a number or a table.
    None, an exact D, or {input name: D}."""
    if items is None:
        return None
    if isinstance(items, dict):
        return {k: _nonneg(f"{name} of {k!r}", v) for k, v in items.items()}
    if not isinstance(items, list):
        return _nonneg(name, items)
    if len(items) == 1 and "=" not in str(items[0]):
        return _nonneg("--input-error", items[0])
    out = {}
    for item in items:
        key, sep, v = str(item).partition("=")
        if not sep:
            raise InputError(f"--input-error must be D, or NAME=D for each input, got {item!r}")
        if key.strip() in out:
            raise InputError(f"--input-error given twice for {key.strip()!r}")
        out[key.strip()] = _nonneg(f"the input error of {key.strip()!r}", v)
    return out


def const_value(items: Any) -> dict[str, Decimal]:
    """--const NAME=VALUE (repeated) or a TOML table: named constants of the model text,
    each the exact decimal it spells (``g=9.81`` is the real 9.81, enclosed outward)."""
    if items is None:
        return {}
    pairs = (list(items.items()) if isinstance(items, dict) else
             [str(item).partition("=")[::2] for item in items if "=" in str(item)])
    if not isinstance(items, dict) and len(pairs) != len(items):
        bad = next(item for item in items if "=" not in str(item))
        raise InputError(f"--const must be NAME=VALUE, got {bad!r}")
    out: dict[str, Decimal] = {}
    for key, value in pairs:
        key = str(key).strip()
        if key in out:
            raise InputError(f"--const gives {key!r} twice")
        out[key] = exact_number(f"the constant {key!r}", value)
    return out


# --- TOML ------------------------------------------------------------------------------
def _is_number(v: Any) -> bool:
    return isinstance(v, (int, Decimal)) and not isinstance(v, bool)


def _is_pair(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 2 and all(_is_number(x) for x in v)


def _is_eps(v: Any) -> bool:
    return _is_number(v) or (isinstance(v, str) and v.strip().endswith("%"))


def _is_table_of(v: Any, check) -> bool:
    return isinstance(v, dict) and all(check(x) for x in v.values())


def _is_names(v: Any) -> bool:
    return (isinstance(v, str) or _is_table_of(v, lambda x: isinstance(x, str))
            or (isinstance(v, list) and all(isinstance(x, str) for x in v)))


def _is_error(v: Any) -> bool:
    return _is_number(v) or _is_pair(v) or (isinstance(v, str) and "%" in v)


TOML_TYPES = {
    "model": ("a string", lambda v: isinstance(v, str)),
    "model_file": ("a string FILE.py:FUNCTION", lambda v: isinstance(v, str)),
    "data": ("a string (a file name)", lambda v: isinstance(v, str)),
    "inputs": ('a column name or a list of column names ("t", or "t=t (h)" for a model '
               'name), or a table of name = column', _is_names),
    "output": ('a column name or a list of column names (one per model output; "y", or '
               '"y=OD (nm)" for a model name), or a table of name = column', _is_names),
    "error": ('a number E, a pair [lo, hi] of numbers, a relative bound "P%" or "E + P%", '
              'or a table of output = any of them',
              lambda v: _is_error(v) or _is_table_of(v, _is_error)),
    "error_column": ("a column name, or a table of output = column name",
                     lambda v: isinstance(v, str) or _is_table_of(v, lambda x: isinstance(x, str))),
    "lo_column": ("a string (a column name)", lambda v: isinstance(v, str)),
    "hi_column": ("a string (a column name)", lambda v: isinstance(v, str)),
    "input_error": ("a number or a table of input = number",
                    lambda v: _is_number(v) or _is_table_of(v, _is_number)),
    "params": ("a table of name = [lo, hi] (numbers)",
               lambda v: _is_table_of(v, _is_pair) and bool(v)),
    "eps": ('a number, a percentage such as "0.1%", or a table of parameter = either',
            lambda v: _is_eps(v) or _is_table_of(v, _is_eps)),
    "outliers": ("an integer", lambda v: isinstance(v, int) and not isinstance(v, bool)),
    "max_boxes": ("an integer", lambda v: isinstance(v, int) and not isinstance(v, bool)),
    "out": ("a string (a folder name)", lambda v: isinstance(v, str)),
    "global_lsq": ("true or false", lambda v: isinstance(v, bool)),
    "const": ("a table of name = number (constants of the model text)",
              lambda v: _is_table_of(v, _is_number)),
    "where": ('a string such as "state == treated"', lambda v: isinstance(v, str)),
    "delimiter": ('a string: ",", ";", "tab", "|" or "whitespace"',
                  lambda v: isinstance(v, str)),
    "decimal": ('"." or ","', lambda v: isinstance(v, str)),
}
KEYS = tuple(TOML_TYPES)


def _toml_kind(v: Any) -> str:
    """How a TOML value reads, for messages."""
    if isinstance(v, bool):
        return f"{str(v).lower()} (a boolean)"
    if isinstance(v, str):
        return f"{v!r} (a string)"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return f"an array of {len(v)}"
    if isinstance(v, (int, Decimal)):
        return f"{v} (a number)"
    return f"{v} (a {type(v).__name__})"


def _read_toml(p: Path) -> dict:
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise InputError(f"config file not found: {p}") from None
    except OSError as exc:
        raise InputError(f"cannot read config file {p}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not a text file (not UTF-8 at byte {exc.start})") from None
    try:
        return tomllib.loads(text, parse_float=Decimal)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML ({exc})") from None


def _check_toml(p: Path, cfg: dict) -> None:
    """Unknown keys and values of the wrong TOML type (a boolean, a string or a table where a
    number is expected, ...) are refused."""
    unknown = sorted(set(cfg) - set(KEYS))
    if unknown:
        raise InputError(f"{p}: unknown key {unknown[0]!r} (known: {', '.join(KEYS)})")
    for key, value in cfg.items():
        what, ok = TOML_TYPES[key]
        if not ok(value):
            raise InputError(f"{p}: {key} must be {what}, got {_toml_kind(value)}")


def load_config(path: str) -> dict:
    """A TOML problem file as checked option values (paths resolved against its folder).

    Numbers keep their exact decimal value (floats are parsed as Decimal), so 0.1 in the file
    means the real 0.1, as on the command line."""
    p = Path(path)
    cfg = _read_toml(p)
    _check_toml(p, cfg)
    base = p.parent
    for key in ("data", "out"):
        if key in cfg:
            cfg[key] = str(base / cfg[key])
    if "model_file" in cfg:
        file, func = split_model_file(cfg["model_file"])
        cfg["model_file"] = f"{base / file}:{func}" if func else str(base / file)
    if isinstance(cfg.get("inputs"), str):
        cfg["inputs"] = [cfg["inputs"]]
    try:
        _convert_numbers(cfg)
    except InputError as exc:
        raise InputError(f"{p}: {exc}") from None
    cfg["config"] = p
    return cfg


def _convert_numbers(cfg: dict) -> None:
    """The TOML numbers through the same checks as the command line's."""
    if "params" in cfg:
        cfg["params"] = {k: param_range(k, v) for k, v in cfg["params"].items()}
    if "error" in cfg:
        e = cfg["error"]
        cfg["error"] = ({k: error_value(v, f"error.{k}") for k, v in e.items()}
                        if isinstance(e, dict) else error_value(e, "error"))
    if "input_error" in cfg:
        cfg["input_error"] = input_error_value(cfg["input_error"], "input_error")
    if "eps" in cfg:
        eps = cfg["eps"]
        cfg["eps"] = ({k: eps_spec(v, f"eps.{k}") for k, v in eps.items()}
                      if isinstance(eps, dict) else eps_spec(eps, "eps"))
    if "const" in cfg:
        cfg["const"] = const_value(cfg["const"])
    if "outliers" in cfg:
        cfg["outliers"] = integer("outliers", cfg["outliers"], 0)
    if "max_boxes" in cfg:
        cfg["max_boxes"] = integer("max_boxes", cfg["max_boxes"], 1)


# --- the command line over a problem file -------------------------------------------------
_BOUNDS = ("error", "error_column", "lo_column", "hi_column")
#: a problem key given on the command line -> the file's keys it replaces besides itself: the
#: other spelling of the model; every other way of bounding the measurements (interval data
#: carry their bounds in lo/hi columns, without an output column, so those two exclude the
#: file's output and the output its lo/hi columns)
ALTERNATIVES = {"model": ("model_file",), "model_file": ("model",),
                "error": _BOUNDS, "error_column": _BOUNDS,
                "lo_column": (*_BOUNDS, "output"), "hi_column": (*_BOUNDS, "output"),
                "output": ("lo_column", "hi_column")}


def merge_options(config: str | None, options: dict[str, Any]) -> dict:
    """The option values of a problem, for :func:`build_problem`: the values of the TOML
    file ``config`` (None: no file), each replaced by the command line's where it gives one.

    ``options`` maps problem keys (:data:`KEYS`) to the command line's values, None for an
    option not given; ``params`` and ``const`` as their options' texts (``["L1=0:10"]``,
    ``["g=9.81"]``), converted here. Where both give a value, the command line wins:

    - its value replaces the file's whole value: ``--param`` the whole ``[params]`` table,
      ``--error`` every error bound, ``--input`` the inputs (lists replace, never extend);
    - a value replaces the file's alternatives to it too (:data:`ALTERNATIVES`): ``--model``
      the file's ``model_file`` and ``--model-file`` its ``model``; any of ``--error``,
      ``--error-column``, ``--lo-column``, ``--hi-column`` every bound of the file's (the
      command line then says how the measurements are bounded), the lo/hi columns also the
      file's ``output``, and ``--output`` the file's lo/hi columns; what the command line
      gives together stays together, for :func:`build_problem` to check;
    - a value only the file gives stays (its paths resolved against the file's folder, see
      :func:`load_config`).
    """
    unknown = sorted(set(options) - set(KEYS))
    if unknown:
        raise ValueError(f"merge_options: unknown problem key {unknown[0]!r} (known: "
                         f"{', '.join(KEYS)})")
    values: dict = {} if config is None else load_config(config)
    given = {k: v for k, v in options.items() if v is not None}
    for key in given:
        for replaced in ALTERNATIVES.get(key, ()):
            values.pop(replaced, None)
    values.update(given)
    if "const" in given:
        values["const"] = const_value(given["const"])
    if "params" in given:
        values["params"] = params_from_options(given["params"])
    return values


def build_problem(values: dict, need_bounds: bool = True, need_out: bool = True) -> Problem:
    """A checked :class:`Problem` from option values (already merged with a config).
    ``need_bounds``: the measurements must carry error bounds (a feasible set); without,
    point data may have none (``boundfit lsq``). ``need_out``: --out must be given."""
    _check_given(values)
    inputs, input_columns = _names(values.get("inputs"), "--input")
    outputs, output_columns = _names(values.get("output"), "--output")
    if len(set(outputs)) != len(outputs):
        raise InputError(f"--output names a column twice: {outputs}")
    interval_data = values.get("lo_column") is not None or values.get("hi_column") is not None
    _check_measurements(values, outputs, interval_data)
    error, error_column = _errors_per_output(values.get("error"), values.get("error_column"),
                                             outputs, interval_data, need_bounds)
    prob = Problem(
        data=Path(values["data"]), params=dict(values["params"]), inputs=inputs,
        model=values.get("model"), model_file=values.get("model_file"),
        output=outputs, error=error, error_column=error_column,
        lo_column=_column_option(values.get("lo_column")),
        hi_column=_column_option(values.get("hi_column")),
        input_error=input_error_value(values.get("input_error")),
        eps=eps_value(values.get("eps"), values["params"]),
        outliers=integer("--outliers", _given(values, "outliers", 0), 0),
        max_boxes=integer("--max-boxes", _given(values, "max_boxes", 10**6), 1),
        out=Path(values["out"]) if values.get("out") else None,
        global_lsq=bool(values.get("global_lsq")), const=const_value(values.get("const")),
        where=parse_where(values["where"]) if values.get("where") is not None else None,
        delimiter=(delimiter_option(values["delimiter"])
                   if values.get("delimiter") is not None else None),
        decimal=_decimal(values.get("decimal")),
        columns={**input_columns, **output_columns}, config=values.get("config"))
    _check_out(prob, need_out)
    _check_format(prob)
    if isinstance(prob.input_error, dict):
        unknown = sorted(set(prob.input_error) - set(inputs))
        if unknown:
            raise InputError(f"--input-error names {unknown[0]!r}, which is not an --input")
    return prob


def _check_given(values: dict) -> None:
    """The model, the data and the parameter ranges are given."""
    if values.get("model") is None and values.get("model_file") is None:
        raise InputError("give the model: --model EXPRESSION or --model-file FILE.py:FUNC")
    if values.get("model") is not None and values.get("model_file") is not None:
        raise InputError("give either --model or --model-file, not both")
    if values.get("const") and values.get("model") is None:
        raise InputError("--const names constants of --model text (a --model-file model "
                         "has its own)")
    if not values.get("data"):
        raise InputError("give the data: --data FILE.csv")
    if not values.get("params"):
        raise InputError("give the parameter ranges: --param NAME=LO:HI (one per parameter)")


def _check_measurements(values: dict, outputs: list[str], interval_data: bool) -> None:
    """Point data (--output) or interval data (--lo-column and --hi-column), not both."""
    if not interval_data:
        if not outputs:
            raise InputError("give the measured column: --output COLUMN (or --lo-column "
                             "and --hi-column for interval data)")
        return
    if values.get("lo_column") is None or values.get("hi_column") is None:
        raise InputError("interval data need both --lo-column and --hi-column")
    for key, opt in (("output", "--output"), ("error", "--error"),
                     ("error_column", "--error-column")):
        if values.get(key) is not None:
            raise InputError(f"{opt} does not go with --lo-column/--hi-column "
                             "(interval data carry their own bounds)")


def _check_out(prob: Problem, need_out: bool) -> None:
    """--out given (where needed) and usable as a folder."""
    if prob.out is None:
        if need_out:
            raise InputError("give the output folder: --out DIR")
        return
    try:
        not_a_folder = prob.out.exists() and not prob.out.is_dir()
    except OSError as exc:                   # a name too long, a symlink loop, ...
        raise InputError(f"cannot use --out {prob.out}: {exc.strerror or exc}") from None
    if not_a_folder:
        raise InputError(f"--out {prob.out} exists and is not a folder")


def _check_format(prob: Problem) -> None:
    """A decimal comma needs another delimiter; a model name maps to one column."""
    if prob.decimal == "," and prob.delimiter == ",":
        raise InputError("--decimal , needs a delimiter other than the comma (--delimiter ;)")
    names = list(prob.inputs) + list(prob.output)
    if len(set(names)) != len(names):
        twice = next(n for n in names if names.count(n) > 1)
        raise InputError(f"{twice!r} is named both as an --input and an --output")


def _decimal(value: Any) -> str:
    """--decimal: "." (the default) or ","."""
    if value is None or value == ".":
        return "."
    if value == ",":
        return ","
    raise InputError(f"--decimal must be . or ',' (the decimal mark of the cells), got "
                     f"{value!r}")


def _column_option(value: Any) -> str | None:
    return None if value is None else column_name(str(value))


def _names(value: Any, option: str) -> tuple[list[str], dict[str, str]]:
    """Model names and the columns that hold them, from "a,b", "t=t (h)", ["a", "b,c"],
    a TOML table {t = "t (h)"}, or None: (names, {name: column} where they differ). A
    part NAME=COLUMN maps the model name to the column of that header ("..." or '...'
    around a header with commas or an '=')."""
    if isinstance(value, dict):
        parts = [f"{k}={_quoted(v)}" for k, v in value.items()]
    else:
        parts = [p for item in ([value] if isinstance(value, str) else list(value or []))
                 for p in _split_commas(str(item))]
    names, columns = [], {}
    for part in parts:
        name, eq, column = part.partition("=")
        name = name.strip()
        if not name or (eq and not column.strip()):
            raise InputError(f"{option} {part.strip()!r}: give NAME or NAME=COLUMN")
        names.append(name)
        if eq and column_name(column) != name:
            columns[name] = column_name(column)
    return names, columns


_PART = re.compile(r'(?:[^,"\']|"[^"]*"|\'[^\']*\')+')


def _split_commas(text: str) -> list[str]:
    """The comma-separated parts of a text, commas inside quotes kept."""
    return [m.group(0) for m in _PART.finditer(text) if m.group(0).strip()]


def _quoted(header: str) -> str:
    return f'"{header}"' if ("," in header or "=" in header) else header


def column_name(text: str) -> str:
    """A header as given: blanks around it dropped, one pair of quotes around it removed."""
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "\"'":
        return text[1:-1]
    return text


def _named(items: Any, what: str, parse) -> tuple[Any, dict]:
    """--error / --error-column values: (the one for every output or None, {output:
    value}); from the command line a list of "VALUE" or "NAME=VALUE", from a config a
    value or a table."""
    if items is None:
        return None, {}
    if isinstance(items, dict):
        return None, {str(k): parse(v) for k, v in items.items()}
    if not isinstance(items, list):
        return parse(items), {}
    every, named = None, {}
    for item in items:
        name, sep, value = str(item).partition("=")
        if sep and not name.strip():
            raise InputError(f"{what} {item!r}: give VALUE or OUTPUT=VALUE")
        if sep:
            if name.strip() in named:
                raise InputError(f"{what} gives output {name.strip()!r} twice")
            named[name.strip()] = parse(value.strip())
        elif every is not None:
            raise InputError(f"{what} is given twice for every output; name the output "
                             f"(OUTPUT=VALUE) to give one bound per output")
        else:
            every = parse(item)
    return every, named


def _errors_per_output(error: Any, column: Any, outputs: list[str], interval_data: bool,
                       need_bounds: bool = True) -> tuple[Any, Any]:
    """(error, error_column) checked against the outputs: each output gets exactly one of
    an error bound and an error column (named, or the one for every output); one output
    keeps the plain values, several get {output: value} dicts. Without ``need_bounds``
    the outputs may have none (then every output has none: (None, None))."""
    e_all, e_named = _named(error, "--error", error_value)
    c_all, c_named = _named(column, "--error-column", column_name)
    if interval_data:
        return None, None
    for name in list(e_named) + list(c_named):
        if name not in outputs:
            raise InputError(f"an error is given for {name!r}, which is not an --output "
                             f"(the outputs: {', '.join(outputs)})")
    if e_all is not None and c_all is not None:
        raise InputError("give either --error or --error-column, not both")
    errors, columns = {}, {}
    for name in outputs:
        if name in e_named and name in c_named:
            raise InputError(f"output {name!r} has both --error and --error-column")
        if name in e_named or (name not in c_named and e_all is not None):
            errors[name] = e_named.get(name, e_all)
        elif name in c_named or c_all is not None:
            columns[name] = c_named.get(name, c_all)
        elif not (need_bounds or e_named or c_named):
            continue
        else:
            raise InputError(f"give the error bound of output {name!r}: --error E, --error "
                             f"LO:HI, --error-column COLUMN (or OUTPUT=... for one output)"
                             if len(outputs) > 1 else
                             "give the error bound: --error E, --error LO:HI, --error P%, "
                             "--error 'E + P%' or --error-column COLUMN (boundfit lsq "
                             "fits least squares without one)")
    if len(outputs) == 1:
        return errors.get(outputs[0]), columns.get(outputs[0])
    return errors or None, columns or None


def _given(values: dict, key: str, default: Any) -> Any:
    """values[key], or the default where it is absent or None (0 and false are values)."""
    value = values.get(key)
    return default if value is None else value


# --- model, data ---------------------------------------------------------------------------
def load_model(prob: Problem) -> Model:
    """The model: parsed from text, or imported from a file (only when asked)."""
    params = list(prob.params)
    try:
        if prob.model is not None:
            several = len(split_outputs(prob.model)) == len(prob.output) > 1
            return parse_model(prob.model, prob.inputs, params,
                               outputs=prob.output if several else None,
                               constants=prob.const)
        return _model_from_file(prob.model_file, prob.inputs, params)
    except (ExpressionError, TracingError) as exc:
        raise InputError(f"--model: {exc}") from None


def split_model_file(spec: str) -> tuple[str, str]:
    """FILE.py:FUNCTION as (FILE.py, FUNCTION); (spec, "") without both parts."""
    file, sep, func = spec.rpartition(":")
    return (file, func) if sep and file else (spec, "")


def _model_from_file(spec: str, inputs: list[str], params: list[str]) -> Model:
    file, func_name = split_model_file(spec)
    if not func_name.isidentifier():
        raise InputError(f"--model-file must be FILE.py:FUNCTION, got {spec!r}")
    path = Path(file)
    try:
        found, regular = path.exists(), path.is_file()
    except OSError as exc:                   # a name too long, a symlink loop, ...
        raise InputError(f"cannot read model file {path}: {exc.strerror or exc}") from None
    if not regular:
        raise InputError(f"model file {path} is not a regular file" if found else
                         f"model file not found: {path}")
    mod_name = f"_boundfit_user_model_{abs(hash(str(path.resolve())))}"
    loader = importlib.util.spec_from_file_location(mod_name, path)
    if loader is None or loader.loader is None:
        raise InputError(f"cannot import model file {path} (not a Python file?)")
    module = importlib.util.module_from_spec(loader)
    try:
        loader.loader.exec_module(module)
    except Exception as exc:                 # the user's code: report, do not crash
        raise InputError(f"cannot import model file {path}: {type(exc).__name__}: "
                         f"{exc}") from None
    obj = getattr(module, func_name, None)
    if obj is None:
        raise InputError(f"model file {path} defines no {func_name!r}")
    if isinstance(obj, Model):
        if sorted(obj.params) != sorted(params):
            raise InputError(f"the model {func_name!r} has parameters {list(obj.params)}; "
                             f"give a --param range for each (got {params})")
        if inputs and sorted(inputs) != sorted(obj.inputs):
            raise InputError(f"the model {func_name!r} has inputs {list(obj.inputs)}, "
                             f"not {inputs}")
        prob_inputs = list(obj.inputs)
        inputs[:] = prob_inputs
        return obj
    if not callable(obj):
        raise InputError(f"{func_name!r} in {path} is not a function")
    check_names(inputs, params)
    try:
        return Model(obj, inputs, params)
    except ValueError as exc:
        raise InputError(f"--model-file: {exc} (name them with --input and --param)") from None


def load_data(prob: Problem, model: Model) -> Data:
    """The measurements as :class:`Data`, every cell checked.

    Each cell is decimal text standing for that real: the measured values, error bounds and
    interval data go to :class:`Data` as their tightest enclosures, and an input column as an
    IntervalArray the true input lies in (widened by the input error). A column whose every
    cell is exactly a double stays a float array.
    """
    if sorted(prob.inputs) != sorted(model.inputs):
        raise InputError(f"the model's inputs are {list(model.inputs)}, --input gave "
                         f"{prob.inputs}")
    if prob.lo_column is not None:
        value_cols = [prob.lo_column, prob.hi_column]
    else:
        columns = prob.error_column.values() if isinstance(prob.error_column, dict) else \
            [prob.error_column] if prob.error_column else []
        value_cols = [prob.column(o) for o in prob.output] + list(columns)
    if prob.lo_column is None and len(prob.output) != model.n_outputs:
        raise InputError(f"the model has {model.n_outputs} output(s) ({', '.join(model.outputs)})"
                         f" but --output gives {len(prob.output)} column(s) "
                         f"({', '.join(prob.output)})")
    table = read_cells(prob.data, list(dict.fromkeys(
        [prob.column(i) for i in prob.inputs] + value_cols)), prob.delimiter, prob.decimal,
        prob.where)
    inputs = {name: _input_column(table, prob.column(name), _input_error(prob, name))
              for name in prob.inputs}
    try:
        if prob.lo_column is not None:
            data = Data(inputs, y_lo=_interval_bound(table, prob.lo_column, prob.hi_column),
                        y_hi=_column(table, prob.hi_column))
        elif len(prob.output) == 1:
            col = prob.column(prob.output[0])
            data = Data(inputs, y=_column(table, col),
                        error=_error(table, prob.error, prob.error_column, col))
        else:                   # the columns of the model's outputs: by name, else in order
            named = lambda d: d.get(name) if isinstance(d, dict) else None  # noqa: E731
            y, error = {}, {}
            names = (model.outputs if set(prob.output) == set(model.outputs)
                     else prob.output)
            for out, name in zip(model.outputs, names):
                y[out] = _column(table, prob.column(name))
                error[out] = _error(table, named(prob.error), named(prob.error_column),
                                    prob.column(name))
            data = Data(inputs, y=y, error=error)
    except (ValueError, TypeError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{prob.data}: {exc}") from None
    data.lines = list(table.lines)
    if prob.outliers >= len(table.lines):
        raise InputError(f"--outliers {prob.outliers} must be less than the number of "
                         f"measurements ({len(table.lines)})")
    return data


@dataclass
class InputRows:
    """Rows of inputs to predict at (``boundfit estimate --predict``): the table read and
    the inputs as :class:`Data` takes them (with the input errors of the problem)."""
    table: Table
    inputs: dict


def load_inputs(path: str, prob: Problem) -> InputRows:
    """The model's input columns of a CSV/TSV table, every cell checked."""
    table = read_cells(path, [prob.column(i) for i in prob.inputs], prob.delimiter,
                       prob.decimal)
    return InputRows(table, {name: _input_column(table, prob.column(name),
                                                 _input_error(prob, name))
                             for name in prob.inputs})


def _column(table: Table, name: str) -> iv.IntervalArray | np.ndarray:
    """The enclosure of a column's exact values."""
    return _plain(iv.enclose(table.values[name]))


def _input_error(prob: Problem, name: str) -> Decimal:
    if isinstance(prob.input_error, dict):
        return prob.input_error.get(name, Decimal(0))
    return prob.input_error or Decimal(0)


def _input_column(table: Table, name: str, d: Decimal) -> iv.IntervalArray | np.ndarray:
    """The interval each true input lies in: |t - x| <= d around the exact x."""
    x = _column(table, name)
    if d == 0:
        return x
    radius = iv.enclose([d]).hi[0]
    return iv.as_interval(x) + iv.IntervalArray(-radius, radius)


def _interval_bound(table: Table, lo: str, hi: str) -> iv.IntervalArray | np.ndarray:
    """The lower-bound column of interval data, after an exact check lo <= hi per row."""
    for k, (a, b) in enumerate(zip(table.values[lo], table.values[hi])):
        if a > b:
            raise InputError(f"{table.where(k)}: {lo} > {hi} ({a} > {b})")
    return _column(table, lo)


def _error(table: Table, error: Any, column: str | None, y_column: str) -> Any:
    """One output's error bounds for Data: enclosures of the exact E, (e_lo, e_hi), of
    E + P/100 |y_k| computed exactly from the cells of ``y_column``, or the column; None
    where there are none (least squares alone)."""
    if isinstance(error, RelativeError):
        return _plain(error.bounds(table.values[y_column]))
    if error is None and not column:
        return None
    if column:
        for k, e in enumerate(table.values[column]):
            if e < 0:
                raise InputError(f"{table.where(k)}: negative error bound {e} in column "
                                 f"{column!r}")
        return _column(table, column)
    if isinstance(error, tuple):
        pair = iv.enclose(list(error))
        return (_plain(pair[0]), _plain(pair[1]))
    return _plain(iv.enclose([error])[0])


def _plain(enc: iv.IntervalArray) -> iv.IntervalArray | np.ndarray:
    """An enclosure as it is, or its float values where every element is a point (exact)."""
    return enc.lo.copy() if np.all(enc.is_point) else enc
