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
    eps = 1e-3
    outliers = 0
    max_boxes = 1000000
    out = "results"
    global_lsq = false

    [params]                           # required: name = [lo, hi]
    L1 = [0, 10]
    L2 = [0, 20]
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import numbers
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import interval as iv
from ..estimate.data import Data
from ..expr.graph import TracingError
from ..expr.model import Model
from .expression import ExpressionError, check_names, parse_model
from .tables import InputError, read_table

KEYS = ("model", "model_file", "data", "inputs", "output", "error", "error_column",
        "lo_column", "hi_column", "input_error", "params", "eps", "outliers", "max_boxes",
        "out", "global_lsq")


@dataclass
class Problem:
    """What to estimate; everything needed to echo it in summary.json."""
    data: Path
    params: dict[str, tuple[float, float]]
    inputs: list[str] = field(default_factory=list)
    model: str | None = None
    model_file: str | None = None
    output: str | None = None
    error: Any = None                 # float, or (lo, hi)
    error_column: str | None = None
    lo_column: str | None = None
    hi_column: str | None = None
    input_error: Any = None           # None, float, or {name: float}
    eps: float = 1e-3
    outliers: int = 0
    max_boxes: int = 10**6
    out: Path | None = None
    global_lsq: bool = False
    config: Path | None = None

    def echo(self) -> dict:
        """The problem as JSON-able data (for summary.json)."""
        d = {k: getattr(self, k) for k in KEYS}
        d["data"] = str(self.data.resolve())
        d["out"] = str(self.out.resolve()) if self.out else None
        d["params"] = {k: [lo, hi] for k, (lo, hi) in self.params.items()}
        d["error"] = list(self.error) if isinstance(self.error, tuple) else self.error
        d["config"] = str(self.config.resolve()) if self.config else None
        try:
            d["data_sha256"] = hashlib.sha256(self.data.read_bytes()).hexdigest()
        except OSError:
            d["data_sha256"] = None
        return d


# --- parsing option values ---------------------------------------------------------------
def number(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise InputError(f"{name} must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} must be a finite number, got {value!r}")
    return v


def integer(name: str, value: Any, lo: int) -> int:
    if isinstance(value, bool):
        raise InputError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, str):
        try:
            value = int(value.strip(), 10)
        except ValueError:
            raise InputError(f"{name} must be an integer, got {value!r}") from None
    if not isinstance(value, numbers.Integral):
        raise InputError(f"{name} must be an integer, got {value!r}")
    if value < lo:
        raise InputError(f"{name} must be >= {lo}, got {value}")
    return int(value)


def param_range(name: str, value: Any) -> tuple[float, float]:
    """[lo, hi] or "lo:hi" -> (lo, hi), finite, lo <= hi."""
    if isinstance(value, str):
        parts = value.split(":")
        if len(parts) != 2:
            raise InputError(f"the range of parameter {name!r} must be LO:HI, got {value!r}")
    elif isinstance(value, (list, tuple)) and len(value) == 2:
        parts = list(value)
    else:
        raise InputError(f"the range of parameter {name!r} must be [lo, hi], got {value!r}")
    lo, hi = (number(f"the range of parameter {name!r}", p) for p in parts)
    if lo > hi:
        raise InputError(f"the range of parameter {name!r} is inverted: {lo:g} > {hi:g}")
    return lo, hi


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


def error_value(value: Any) -> Any:
    """--error E (|e| <= E) or LO:HI / [lo, hi] (e in [lo, hi])."""
    if isinstance(value, str) and ":" in value:
        value = value.split(":")
        if len(value) != 2:
            raise InputError(f"--error must be E or LO:HI, got {':'.join(value)!r}")
    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise InputError(f"error must be one bound E or a pair [lo, hi], got {value!r}")
        lo, hi = (number("the error bound", v) for v in value)
        if lo > hi:
            raise InputError(f"the error bounds are inverted: {lo:g} > {hi:g}")
        return (lo, hi)
    e = number("the error bound", value)
    if e < 0:
        raise InputError(f"the error bound must be >= 0, got {e:g}")
    return e


def input_error_value(items: Any) -> Any:
    """--input-error D (every input) or NAME=D (repeated); TOML: a number or a table."""
    if items is None:
        return None
    if isinstance(items, dict):
        return {k: _nonneg(f"the input error of {k!r}", v) for k, v in items.items()}
    if not isinstance(items, list):
        return _nonneg("the input error", items)
    if len(items) == 1 and "=" not in str(items[0]):
        return _nonneg("--input-error", items[0])
    out = {}
    for item in items:
        name, sep, v = str(item).partition("=")
        if not sep:
            raise InputError(f"--input-error must be D, or NAME=D for each input, got {item!r}")
        if name.strip() in out:
            raise InputError(f"--input-error given twice for {name.strip()!r}")
        out[name.strip()] = _nonneg(f"the input error of {name.strip()!r}", v)
    return out


def _nonneg(name: str, value: Any) -> float:
    v = number(name, value)
    if v < 0:
        raise InputError(f"{name} must be >= 0, got {v:g}")
    return v


def load_config(path: str) -> dict:
    """A TOML problem file as option values (paths resolved against its folder)."""
    p = Path(path)
    try:
        with open(p, "rb") as f:
            cfg = tomllib.load(f)
    except FileNotFoundError:
        raise InputError(f"config file not found: {p}") from None
    except OSError as exc:
        raise InputError(f"cannot read config file {p}: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML ({exc})") from None
    unknown = sorted(set(cfg) - set(KEYS))
    if unknown:
        raise InputError(f"{p}: unknown key {unknown[0]!r} (known: {', '.join(KEYS)})")
    base = p.parent
    for key in ("data", "out"):
        if isinstance(cfg.get(key), str):
            cfg[key] = str(base / cfg[key])
    if isinstance(cfg.get("model_file"), str):
        file, sep, func = cfg["model_file"].rpartition(":")
        if sep and file:
            cfg["model_file"] = f"{base / file}:{func}"
        else:
            cfg["model_file"] = str(base / cfg["model_file"])
    if "params" in cfg:
        if not isinstance(cfg["params"], dict) or not cfg["params"]:
            raise InputError(f"{p}: [params] must be a table of name = [lo, hi]")
        cfg["params"] = {k: param_range(k, v) for k, v in cfg["params"].items()}
    if isinstance(cfg.get("inputs"), str):
        cfg["inputs"] = [cfg["inputs"]]
    for key in ("model", "model_file", "data", "output", "error_column", "lo_column",
                "hi_column", "out"):
        if key in cfg and not isinstance(cfg[key], str):
            raise InputError(f"{p}: {key} must be a string, got {cfg[key]!r}")
    if "inputs" in cfg and not (isinstance(cfg["inputs"], list)
                                and all(isinstance(x, str) for x in cfg["inputs"])):
        raise InputError(f"{p}: inputs must be a list of column names")
    if "global_lsq" in cfg and not isinstance(cfg["global_lsq"], bool):
        raise InputError(f"{p}: global_lsq must be true or false")
    cfg["config"] = p
    return cfg


def build_problem(values: dict) -> Problem:
    """A checked :class:`Problem` from option values (already merged with a config)."""
    if values.get("model") is None and values.get("model_file") is None:
        raise InputError("give the model: --model EXPRESSION or --model-file FILE.py:FUNC")
    if values.get("model") is not None and values.get("model_file") is not None:
        raise InputError("give either --model or --model-file, not both")
    if not values.get("data"):
        raise InputError("give the data: --data FILE.csv")
    if not values.get("params"):
        raise InputError("give the parameter ranges: --param NAME=LO:HI (one per parameter)")
    inputs = []
    for item in values.get("inputs") or []:
        for name in str(item).split(","):
            name = name.strip()
            if name:
                inputs.append(name)
    eps = number("--eps", values.get("eps", 1e-3) if values.get("eps") is not None else 1e-3)
    if eps <= 0:
        raise InputError(f"--eps must be > 0, got {eps:g}")
    interval_data = values.get("lo_column") is not None or values.get("hi_column") is not None
    if interval_data:
        if values.get("lo_column") is None or values.get("hi_column") is None:
            raise InputError("interval data need both --lo-column and --hi-column")
        for key, opt in (("output", "--output"), ("error", "--error"),
                         ("error_column", "--error-column")):
            if values.get(key) is not None:
                raise InputError(f"{opt} does not go with --lo-column/--hi-column "
                                 "(interval data carry their own bounds)")
    else:
        if values.get("output") is None:
            raise InputError("give the measured column: --output COLUMN (or --lo-column "
                             "and --hi-column for interval data)")
        if values.get("error") is None and values.get("error_column") is None:
            raise InputError("give the error bound: --error E, --error LO:HI or "
                             "--error-column COLUMN")
        if values.get("error") is not None and values.get("error_column") is not None:
            raise InputError("give either --error or --error-column, not both")
    prob = Problem(
        data=Path(values["data"]), params=dict(values["params"]), inputs=inputs,
        model=values.get("model"), model_file=values.get("model_file"),
        output=values.get("output"),
        error=None if values.get("error") is None else error_value(values["error"]),
        error_column=values.get("error_column"), lo_column=values.get("lo_column"),
        hi_column=values.get("hi_column"),
        input_error=input_error_value(values.get("input_error")), eps=eps,
        outliers=integer("--outliers", values.get("outliers") or 0, 0),
        max_boxes=integer("--max-boxes", values.get("max_boxes") or 10**6, 1),
        out=Path(values["out"]) if values.get("out") else None,
        global_lsq=bool(values.get("global_lsq")), config=values.get("config"))
    if prob.out is None:
        raise InputError("give the output folder: --out DIR")
    if prob.out.exists() and not prob.out.is_dir():
        raise InputError(f"--out {prob.out} exists and is not a folder")
    if isinstance(prob.input_error, dict):
        unknown = sorted(set(prob.input_error) - set(inputs))
        if unknown:
            raise InputError(f"--input-error names {unknown[0]!r}, which is not an --input")
    return prob


# --- model, data ---------------------------------------------------------------------------
def load_model(prob: Problem) -> Model:
    """The model: parsed from text, or imported from a file (only when asked)."""
    params = list(prob.params)
    try:
        if prob.model is not None:
            return parse_model(prob.model, prob.inputs, params)
        return _model_from_file(prob.model_file, prob.inputs, params)
    except (ExpressionError, TracingError) as exc:
        raise InputError(f"--model: {exc}") from None


def _model_from_file(spec: str, inputs: list[str], params: list[str]) -> Model:
    file, sep, func_name = spec.rpartition(":")
    if not sep or not file or not func_name.isidentifier():
        raise InputError(f"--model-file must be FILE.py:FUNCTION, got {spec!r}")
    path = Path(file)
    if not path.is_file():
        raise InputError(f"model file not found: {path}")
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
    """The measurements as :class:`Data`, every cell checked."""
    if sorted(prob.inputs) != sorted(model.inputs):
        raise InputError(f"the model's inputs are {list(model.inputs)}, --input gave "
                         f"{prob.inputs}")
    if prob.lo_column is not None:
        value_cols = [prob.lo_column, prob.hi_column]
    else:
        value_cols = [prob.output] + ([prob.error_column] if prob.error_column else [])
    columns = list(dict.fromkeys(list(prob.inputs) + value_cols))
    table = read_table(prob.data, columns)
    n = len(next(iter(table.values())))
    inputs: dict[str, Any] = {}
    for name in prob.inputs:
        d = prob.input_error.get(name, 0.0) if isinstance(prob.input_error, dict) \
            else (prob.input_error or 0.0)
        x = table[name]
        inputs[name] = (iv.IntervalArray(x) + iv.IntervalArray(-d, d)) if d > 0 else x
    try:
        if prob.lo_column is not None:
            lo, hi = table[prob.lo_column], table[prob.hi_column]
            bad = np.flatnonzero(lo > hi)
            if bad.size:
                k = int(bad[0])
                raise InputError(f"{prob.data}: {_row(prob, k)}: {prob.lo_column} > "
                                 f"{prob.hi_column} ({lo[k]!r} > {hi[k]!r})")
            data = Data(inputs, y_lo=lo, y_hi=hi)
        else:
            if prob.error_column:
                err = table[prob.error_column]
                bad = np.flatnonzero(err < 0)
                if bad.size:
                    k = int(bad[0])
                    raise InputError(f"{prob.data}: {_row(prob, k)}: negative error bound "
                                     f"{err[k]!r} in column {prob.error_column!r}")
            else:
                err = prob.error
            data = Data(inputs, y=table[prob.output], error=err)
    except (ValueError, TypeError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{prob.data}: {exc}") from None
    if prob.outliers >= n:
        raise InputError(f"--outliers {prob.outliers} must be less than the number of "
                         f"measurements ({n})")
    return data


def _row(prob: Problem, k: int) -> str:
    from .tables import line_numbers
    try:
        return f"line {line_numbers(prob.data)[k]}"
    except (OSError, IndexError, UnicodeDecodeError):
        return f"row {k + 1}"
