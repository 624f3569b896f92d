"""The boundfit command line."""

from __future__ import annotations

import argparse
import os
import re
import signal
import sys
import textwrap
import threading
import time
from contextlib import ExitStack, contextmanager, nullcontext
from pathlib import Path
from typing import Callable, Iterator

REPRODUCE_EPILOG = """\
examples:
  boundfit reproduce --out results              the full reproduction (under a minute)
  boundfit reproduce --out /tmp/r --quick       a few seconds: fewer angles, runs, guesses
  boundfit reproduce --out r2 --seed 7 --n 120 --runs 200
  boundfit reproduce --out rg --noise gaussian  Table 1 and Fig. 4 with Gaussian noise

Writes PNG figures (Figs. 3a-c, 4, the feasible sets, the MSE and initial-guess studies),
CSV and Markdown tables (Table 1 with the paper's claims checked, ...), summary.json and
report.md, which ties them together with the exact command and seed. --out gets the whole
set at once when the run ends well and stays as it was after Ctrl-C (exit 130), SIGTERM
(143), kill -9 or a full disk; progress goes to stderr. See docs/reproduce.md.
"""


ESTIMATE_EPILOG = """\
examples:
  boundfit estimate --model "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)" \\
      --data examples/slider_crank.csv --input theta --output x_c --error 0.1 \\
      --param L1=0:10 --param L2=0:20 --eps 1e-2 --out results
  boundfit estimate --config problem.toml                 the same, from a TOML file
  boundfit estimate ... --error 0:0.5                     errors e in [0, 0.5]
  boundfit estimate ... --error-column err                per-row bounds |e_k| <= err_k
  boundfit estimate ... --lo-column y_lo --hi-column y_hi interval data
  boundfit estimate ... --input-error 0.001 --outliers 2 --json
  boundfit estimate --model-file model.py:x_c --data d.csv ...   import a Python model
  boundfit estimate --model "(L1*cos(q1) + L2*cos(q1+q2), L1*sin(q1) + L2*sin(q1+q2))" \
      --data arm.csv --input q1,q2 --output x,y --error x=0.1 --error y=0.2 \
      --param L1=0.5:1.5 --param L2=0.3:0.9 --predict poses.csv --out arm
                          a vector model: one output column per tuple element; a row
                          holds where all of them do (--outliers counts rows)

{model_text}
Writes paving.npz (first), paving.png, residuals.png (not with --no-plots), summary.json
(the hull, the guaranteed band at each data row, the rows no parameter fits) and with
--predict predictions.csv (the guaranteed band of each output at each row of that file) in
--out, all at once (--json without --out: the summary on stdout, no file): after Ctrl-C,
SIGTERM, kill -9 or a full disk --out holds the previous run's complete set, never a
mixture; nothing on bad input; an input is never replaced. Exit status: 0 success (also
a proved-empty set, which gets a line on stderr too; 3 with --fail-if-empty), 2 bad input
(or an --out that cannot be used), 130 Ctrl-C, 143 SIGTERM, 1 internal error. See
docs/cli.md.
"""


def _estimate_epilog() -> str:
    """The estimate command's epilog, its model-text paragraph naming the functions of
    :data:`boundfit.io.expression.FUNCTIONS`."""
    return ESTIMATE_EPILOG.format(model_text=textwrap.fill(
        "Model text: numbers, the --input and --param names, pi, + - * / **, unary minus "
        f"and the functions {_function_list()}; nothing is eval'd.", width=91))


def _function_list() -> str:
    """The model text's functions as the help names them: 'sqrt exp ... pown(x, n)', the
    functions of more than one argument last, with their arguments' names."""
    from .io.expression import FUNCTIONS
    one = [name for name, (_, arity) in FUNCTIONS.items() if arity == 1]
    several = []
    for name, (function, arity) in FUNCTIONS.items():
        if arity > 1:
            names = _argument_names(function)
            if len(names) != arity:                   # *args: no names to show
                names = list("abcdefgh"[:arity])
            several.append(f"{name}({', '.join(names)})")
    return " ".join(one + several)


def _argument_names(function: Callable) -> list[str]:
    """The names of a function's positional parameters ([] where it has no signature)."""
    import inspect
    try:
        parameters = inspect.signature(function).parameters.values()
    except (TypeError, ValueError):                   # a builtin without a signature
        return []
    return [p.name for p in parameters
            if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: 'boundfit: error: ...' on stderr, exit status 2.
    ``arguments``: a function that adds this parser's arguments when it first parses (the
    reproduce presets import the reproduction code, which other commands do not need).
    ``epilog`` may be a function, called when the help is first shown (the estimate
    command's lists the model functions, whose module imports numpy)."""

    def __init__(self, *args, arguments=None, **kwargs):
        super().__init__(*args, **kwargs)
        self._arguments = arguments

    def format_help(self) -> str:
        if callable(self.epilog):
            self.epilog = self.epilog()
        return super().format_help()

    def parse_known_args(self, args=None, namespace=None):
        if self._arguments is not None:
            add, self._arguments = self._arguments, None
            add(self)
        return super().parse_known_args(args, namespace)

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _demo(args: argparse.Namespace) -> int:
    from .demo import run
    run(sys.stdout)
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from .io.output_set import OutputError
    from .reproduce import Config
    from .reproduce.runner import run
    if not _has_matplotlib():
        return _bad("reproduce", f"the reproduction draws the paper's figures with matplotlib, "
                    f"which is not installed: {PLOT_INSTALL}")
    base = Config.quick() if args.quick else Config.default()
    try:
        cfg = base.with_options(seed=args.seed, n=args.n, runs=args.runs, noise=args.noise,
                                jobs=args.jobs)
    except ValueError as exc:
        return _bad("reproduce", str(exc))
    try:
        summary = run(cfg, args.out, progress=not args.quiet, force=args.force)
    except OutputError as exc:
        return _bad("reproduce", str(exc))
    except OSError as exc:                              # a full disk, a vanished folder
        return _bad("reproduce", f"cannot write to --out {args.out}: {exc.strerror or exc}")
    out = Path(args.out)
    print(f"wrote {len(summary['files'])} files to {out} in {summary['seconds']:.1f} s; "
          f"see {out / 'report.md'}")
    return 0


PLOT_INSTALL = "pip install 'boundfit[plot]'"


def _has_matplotlib() -> bool:
    """Whether matplotlib can be imported (the plots need it; the rest does not)."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def _bad(command: str, message: str) -> int:
    """Bad input: one line on stderr, exit status 2."""
    sys.stderr.write(f"boundfit {command}: error: {message}\n")
    return 2


def _estimate(args: argparse.Namespace) -> int:
    from .io import estimate_files as io_out
    from .io import problem as pb
    from .io.tables import InputError

    t0 = time.perf_counter()
    try:
        prob, model, data = _estimate_problem(args)
        rows = None if args.predict is None else pb.load_inputs(args.predict, prob)
    except (InputError, ValueError, TypeError) as exc:
        return _bad("estimate", str(exc))
    if prob.out is None and rows is not None:
        return _bad("estimate", "--predict writes predictions.csv: give the output folder "
                    "--out DIR")
    if prob.out is not None and not args.no_plots and not _has_matplotlib():
        return _bad("estimate", f"paving.png and residuals.png need matplotlib, which is not "
                    f"installed: {PLOT_INSTALL}, or give --no-plots")
    summary = _solve_and_write(
        "estimate", args, prob, io_out.FILES + (io_out.PREDICTIONS,),
        lambda staging, client: _estimate_into(args, prob, model, data, rows, staging, t0,
                                               client))
    if isinstance(summary, int):
        return summary
    _print_estimate(args, summary, prob.out)
    if not summary["consistent"]:
        sys.stderr.write("boundfit estimate: the feasible set is EMPTY: no parameter in the "
                         "given ranges is consistent with the data (proved)\n")
        return 3 if args.fail_if_empty else 0
    return 0


def _solve_and_write(command: str, args: argparse.Namespace, prob, files: tuple,
                     run: Callable) -> dict | int:
    """``run(staging, client)`` inside the Dask cluster of --scheduler / --local-workers
    (client None: in process) and the output set of --out (staging None: nothing written);
    its summary, or the exit status of a failure after its one line on stderr (2: bad input,
    an unusable --out or cluster, a full disk; 1: an internal error)."""
    from .io.output_set import OutputError, OutputSet
    from .io.tables import InputError
    try:
        with _cluster(args) as client, \
                (nullcontext() if prob.out is None else
                 OutputSet(prob.out, files=files, inputs=_estimate_inputs(args, prob),
                           force=args.force)) as staging:
            return run(staging, client)
    except (OutputError, InputError, ClusterError) as exc:
        return _bad(command, str(exc))
    except OSError as exc:                              # a full disk, a vanished folder
        return _bad(command, f"cannot write to --out {prob.out}: {exc.strerror or exc}")
    except Exception as exc:                            # noqa: BLE001
        if args.debug:
            raise
        sys.stderr.write(f"boundfit {command}: internal error: {type(exc).__name__}: {exc} "
                         "(rerun with --debug for the traceback)\n")
        return 1


def _estimate_problem(args: argparse.Namespace):
    """The problem, the model and the data, all checked (InputError, ValueError or
    TypeError with a message for the user otherwise)."""
    from .io import problem as pb
    from .io.tables import InputError
    values = _problem_values(args, {"eps": args.eps, "outliers": args.outliers,
                                    "max_boxes": args.max_boxes,
                                    "global_lsq": True if args.global_lsq else None})
    prob = pb.build_problem(values, need_out=not args.json)
    model, data = _model_and_data(prob)
    if prob.global_lsq and data.y is None:
        raise InputError("--global-lsq needs point measurements (--output), not interval "
                         "data (--lo-column/--hi-column)")
    return prob, model, data


def _problem_values(args: argparse.Namespace, solver: dict) -> dict:
    """The problem's option values: the --config file's, overridden by the command line's
    (``solver``: the command's own options among them; see
    :func:`boundfit.io.problem.merge_options`)."""
    from .io.problem import merge_options
    return merge_options(args.config, {
        "model": args.model, "model_file": args.model_file, "data": args.data,
        "inputs": args.input, "output": args.output, "error": args.error,
        "error_column": args.error_column, "lo_column": args.lo_column,
        "hi_column": args.hi_column, "input_error": args.input_error, "const": args.const,
        "params": args.param, "out": args.out, "where": args.where,
        "delimiter": args.delimiter, "decimal": args.decimal, **solver})


def _model_and_data(prob):
    """The model and the data of a problem; a parameter the model does not use is an
    error here, before any work."""
    from .estimate.box import parameter_box
    from .io import problem as pb
    from .io.tables import InputError
    model = pb.load_model(prob)
    try:
        parameter_box(model, prob.params)
    except ValueError as exc:
        raise InputError(f"--param: {exc}") from None
    return model, pb.load_data(prob, model)


def _estimate_inputs(args: argparse.Namespace, prob) -> list[str]:
    """The files a run reads: none of them may be among its outputs."""
    from .io import problem as pb
    inputs = [str(prob.data)]
    if getattr(args, "predict", None) is not None:         # lsq has no --predict
        inputs.append(args.predict)
    if args.config is not None:
        inputs.append(args.config)
    if prob.model_file:
        inputs.append(pb.split_model_file(prob.model_file)[0])
    return inputs


def _estimate_into(args: argparse.Namespace, prob, model, data, rows,
                   staging: Path | None, t0: float, client=None) -> dict:
    """Solve, then write every output into the folder ``staging`` (None: --json alone,
    nothing written), the solve's result paving.npz first (with ``rows``, the inputs of
    --predict, predictions.csv; with --no-plots no PNG); the summary. ``client``: the
    Dask cluster of --scheduler / --local-workers (None: in process)."""
    from .estimate import feasible_set, global_lsq
    from .io import estimate_files as io_out
    from .io.json_text import to_json
    from .io.progress import Progress
    from .io.tables import InputError
    progress = Progress("estimate", enabled=sys.stderr.isatty() and not args.quiet, live=True)
    try:
        try:
            res = feasible_set(model, data, prob.params, eps=prob.eps, outliers=prob.outliers,
                               max_boxes=prob.max_boxes, max_memory=args.max_memory,
                               callback=progress.paving(), client=client)
        except (ValueError, TypeError) as exc:
            raise InputError(str(exc)) from exc
        if prob.global_lsq:
            progress.show("global least squares")
            lsq = global_lsq(model, data, prob.params, callback=progress.least_squares(),
                             client=client)
        predicting = rows is not None and not res.is_empty
        names = [] if staging is None else (
            ["paving.npz"] + [io_out.PREDICTIONS] * predicting
            + list(io_out.PLOTS) * (not args.no_plots) + ["summary.json"])
        out = io_out.Writer(staging, names, progress)
        if staging is not None:
            out.write("paving.npz", save=res.save)
        progress.show("the prediction band at the data rows")
        bands = io_out.Bands(res)
        band = bands.at_rows(data)
        summary = io_out.summary(res, prob.echo(), data, band, data.lines,
                                 ["boundfit", "estimate"] + list(args.argv or []), names)
        if rows is not None:
            summary["predictions"] = "none: the feasible set is empty" if not predicting else {
                "file": io_out.PREDICTIONS, "rows": len(rows.table.lines),
                "source": str(Path(args.predict).resolve())}
        if predicting:
            out.write(io_out.PREDICTIONS,
                      lambda: io_out.predictions_csv(res.predict(rows.inputs), rows))
        best = None
        if prob.global_lsq:
            summary["global_lsq"] = _global_lsq_summary(lsq)
            best = summary["global_lsq"]["x"] or None
        if "paving.png" in names:
            labels = tuple(prob.output) or (f"[{prob.lo_column}, {prob.hi_column}]",)
            out.write("paving.png", lambda: io_out.paving_png(res))
            out.write("residuals.png", lambda: io_out.residuals_png(res, data, band, labels,
                                                                     best, bands))
        summary["timing"].update(total_s=time.perf_counter() - t0, files_s=dict(out.seconds))
        if staging is not None:
            out.write("summary.json", lambda: to_json(summary))
    finally:
        progress.done()
    return summary


def _print_estimate(args: argparse.Namespace, summary: dict, out: Path) -> None:
    from .io import estimate_files as io_out
    from .io.json_text import to_json
    if args.json:
        sys.stdout.write(to_json(summary))
        return
    print(io_out.table(summary))
    if "global_lsq" in summary:
        g = summary["global_lsq"]
        print(f"global least squares ({g['status']}): min sum of squares in "
              f"[{g['minimum'][0]:.10g}, {g['minimum'][1]:.10g}] at "
              + ", ".join(f"{k} = {v:.10g}" for k, v in g["x"].items()))
    if out is not None:
        print(f"wrote {len(summary['files'])} files to {out}")


def _global_lsq_summary(res) -> dict:
    """The global least-squares result for summary.json."""
    hull = res.hull()                    # None per parameter when nothing was found
    return {"status": res.status,
            "minimum": [float(res.minimum.lo), float(res.minimum.hi)],
            "x": {p: float(v) for p, v in zip(res.params, res.x)} if res.x is not None else {},
            "minimizers_hull": ({p: list(b) for p, b in hull.items()}
                                if len(res.minimizers) else None),
            "n_minimizer_boxes": len(res.minimizers), "n_boxes": res.n_boxes,
            "time_s": res.time}


def _int(name: str, lo: int, hi: int):
    """The argparse type of an integer option in [lo, hi] (checks.whole_number's rule)."""
    def parse(text: str) -> int:
        try:
            value: int | str = int(text, 10)
        except ValueError:
            value = text                      # not digits: refused by the rule, as written
        return _checked_argument("whole_number", name, value, lo, hi)
    return parse


def _checked_argument(rule: str, *args):
    """``checks.<rule>(*args)``, a validator of boundfit.checks (imported when an option
    is parsed: it imports numpy); what it refuses an argparse error ('argument --n: must
    be an integer between 8 and 100000, got 5')."""
    from . import checks
    try:
        return getattr(checks, rule)(*args)
    except checks.Invalid as exc:
        raise argparse.ArgumentTypeError(exc.requirement) from None


_SIZE = re.compile(r"^\s*([0-9]+(?:\.[0-9]*)?|\.[0-9]+)\s*([kmgt]?)(?:i?b)?\s*$", re.I)
_UNITS = {"": 1, "k": 1 << 10, "m": 1 << 20, "g": 1 << 30, "t": 1 << 40}


def _byte_size(text: str) -> int:
    """'512M', '4G', '1.5g', '4GiB', '1048576' -> bytes (K, M, G, T: powers of 1024)."""
    m = _SIZE.match(text)
    if m is None:
        raise argparse.ArgumentTypeError(
            f"must be a size in bytes such as 512M, 4G or 1048576, got {text!r}")
    size = float(m.group(1)) * _UNITS[m.group(2).lower()]
    if not size < 2.0**63:
        raise argparse.ArgumentTypeError(f"is larger than any memory ({text!r})")
    size = int(size)
    if size <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text!r}")
    return size


class _Version(argparse.Action):
    """--version: the version and which kernels run, looked up only when asked."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        from . import __version__, c_kernels
        sys.stdout.write(f"boundfit {__version__} (C kernels: {c_kernels()})\n")
        parser.exit(0)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="boundfit",
        description="Guaranteed parameter estimation from bounded-error data.",
        epilog="examples:\n  boundfit demo\n  boundfit reproduce --out results\n"
               "  boundfit estimate --model \"a*exp(-b*t)\" --data d.csv --input t "
               "--output y \\\n      --error 0.1 --param a=0:10 --param b=0:5 --out r\n"
               "  boundfit estimate --config problem.toml",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action=_Version,
                        help="show the version and whether the C kernels are in use, and exit")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    demo = sub.add_parser("demo", help="a short tour of rigorous interval arithmetic",
                          description="Print a short tour of boundfit's interval arithmetic.")
    demo.set_defaults(func=_demo)
    rep = sub.add_parser(
        "reproduce", help="reproduce the paper: slider-crank, Figs. 3-4, Table 1, MSE study",
        description="Reproduce the paper end to end (the planar slider-crank): Figs. 3-4, "
                    "Table 1 with its claims checked, the guaranteed feasible sets, the "
                    "calibration, initial-guess and Monte Carlo MSE studies, and report.md.",
        epilog=REPRODUCE_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
        arguments=_reproduce_arguments)
    rep.set_defaults(func=_reproduce)
    _estimate_parser(sub)
    _lsq_parser(sub)
    return parser


def _reproduce_arguments(rep: argparse.ArgumentParser) -> None:
    from .reproduce.config import N_RANGE, RUNS_RANGE, SEED_RANGE, Config
    full, quick = Config.default(), Config.quick()
    rep.add_argument("--out", required=True, metavar="DIR",
                     help="output folder (created if missing; replaced as a whole when the "
                          "run ends well, untouched otherwise)")
    rep.add_argument("--quick", action="store_true",
                     help=f"a few seconds instead of under a minute: N={quick.n} angles, "
                          f"{quick.runs} runs, coarse grids and pavings (for tests)")
    rep.add_argument("--seed", type=_int("--seed", *SEED_RANGE), default=None, metavar="S",
                     help="random seed of every simulated quantity (default 1)")
    rep.add_argument("--n", type=_int("--n", *N_RANGE), default=None, metavar="N",
                     help=f"number of crank angles over one revolution, {N_RANGE[0]}-"
                          f"{N_RANGE[1]} (default {full.n}; --quick: {quick.n})")
    rep.add_argument("--runs", type=_int("--runs", *RUNS_RANGE), default=None, metavar="R",
                     help=f"Monte Carlo runs of the MSE study, per noise (default "
                          f"{full.runs}; --quick: {quick.runs})")
    rep.add_argument("--noise", choices=("uniform", "gaussian"), default=None,
                     help="measurement noise of Table 1, Fig. 4 and the feasible sets: the "
                          "paper's 0.5*rand (uniform, default) or Gaussian (sigma = 0.144 mm, "
                          "bounds +-3 sigma); the MSE study always runs both")
    rep.add_argument("--jobs", type=_int("--jobs", 0, 256), default=None, metavar="J",
                     help="worker processes for the MSE study (default 0: one per CPU, at "
                          "most 8); results do not depend on it")
    rep.add_argument("--force", action="store_true",
                     help="write into a folder that holds files boundfit did not write "
                          "(they are kept)")
    rep.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")


def _problem_arguments(g) -> None:
    """The options that say what the problem is (estimate and lsq)."""
    g.add_argument("--config", metavar="FILE.toml",
                   help="read the problem from a TOML file (options given here override it)")
    g.add_argument("--model", metavar="EXPR", help="the model as an expression of the inputs "
                   "and parameters, e.g. \"a*exp(-b*t)\"")
    g.add_argument("--model-file", metavar="FILE.py:FUNC",
                   help="import FUNC from a Python file (a @model or a plain function); "
                        "runs that file's code")
    g.add_argument("--const", action="append", metavar="NAME=VALUE",
                   help="a named constant of the --model text, its exact decimal value "
                        "(repeat it), e.g. g=9.81")
    g.add_argument("--data", metavar="FILE", help="a table with a header row: comma, "
                   "semicolon, tab or whitespace separated (sniffed), # comments skipped")
    g.add_argument("--delimiter", metavar="D", help="the data's delimiter instead of the "
                   "sniffed one: , ; | tab whitespace")
    g.add_argument("--decimal", metavar="MARK", help="the cells' decimal mark: . (default) "
                   "or , (with a delimiter other than the comma)")
    g.add_argument("--where", metavar="FILTER", help="only the rows where FILTER holds: "
                   "COLUMN OP VALUE (OP: == != < <= > >=; a number or a word), joined by "
                   "and/or, e.g. \"state == treated\"")
    g.add_argument("--input", action="append", metavar="NAME|NAME=COLUMN",
                   help="a model input (repeat, or comma-separated); NAME=COLUMN for a "
                        "column headed otherwise, e.g. t=\"t (h)\"")
    g.add_argument("--output", action="append", metavar="NAME|NAME=COLUMN",
                   help="the measured column y; for a tuple model one per output, in "
                        "order (repeat, or comma-separated); NAME=COLUMN as for --input")
    g.add_argument("--error", action="append", metavar="E|LO:HI|P%|E+P%|OUTPUT=...",
                   help="error bound: |e| <= E, e in [LO, HI] (y = f + e), |e_k| <= "
                        "P%% of |y_k|, or E + P%% of |y_k|; OUTPUT=... for one output "
                        "(repeat it)")
    g.add_argument("--error-column", action="append", metavar="COLUMN|OUTPUT=COLUMN",
                   help="per-row bound |e_k| <= COLUMN (OUTPUT=COLUMN for one output)")
    g.add_argument("--lo-column", metavar="COLUMN", help="interval data: lower bounds")
    g.add_argument("--hi-column", metavar="COLUMN", help="interval data: upper bounds")
    g.add_argument("--input-error", action="append", metavar="D|NAME=D",
                   help="inputs known within +-D (all inputs, or NAME=D per input)")
    g.add_argument("--param", action="append", metavar="NAME=LO:HI",
                   help="a parameter and its search range (one per parameter)")


def _estimate_parser(sub) -> None:
    est = sub.add_parser(
        "estimate", help="guaranteed estimate from your own data (CSV/TSV) and model",
        description="The guaranteed set of parameters consistent with bounded-error "
                    "measurements: a CSV/TSV table, a model (safe expression text or a "
                    "Python file) and a range per parameter.",
        epilog=_estimate_epilog, formatter_class=argparse.RawDescriptionHelpFormatter)
    _problem_arguments(est.add_argument_group("problem"))
    s = est.add_argument_group("solver")
    s.add_argument("--eps", action="append", metavar="EPS|P%|NAME=EPS",
                   help="boxes narrower than this stay undecided: a width, P%% of each "
                        "parameter's range, or NAME=EPS / NAME=P%% for one parameter "
                        "(repeat it; default 0.1%%)")
    s.add_argument("--outliers", metavar="Q", help="tolerate up to Q wrong measurements "
                   "(default 0)")
    s.add_argument("--max-boxes", metavar="M", help="bound on the work (default 1000000)")
    s.add_argument("--max-memory", type=_byte_size, default=None, metavar="BYTES",
                   help="stop with status budget_exhausted before the paving needs more "
                        "memory than this: a byte count, or with a unit K, M, G, T "
                        "(powers of 1024), e.g. 512M, 4G (default: half the machine's RAM)")
    s.add_argument("--global-lsq", action="store_true",
                   help="also the guaranteed global least-squares minimum and its "
                        "minimisers (point data only), in summary.json")
    _cluster_arguments(est.add_argument_group("cluster (docs/distributed.md)"))
    o = est.add_argument_group("output")
    o.add_argument("--out", metavar="DIR", help="output folder (created if missing; replaced "
                   "as a whole when the run ends well, untouched otherwise)")
    o.add_argument("--force", action="store_true", help="write into a folder that holds "
                   "files boundfit did not write (they are kept)")
    o.add_argument("--predict", metavar="FILE", help="a CSV/TSV table of inputs: write "
                   "predictions.csv, each output's guaranteed band at each of its rows")
    o.add_argument("--json", action="store_true", help="print summary.json on stdout "
                   "(without --out: only that, no file written)")
    o.add_argument("--no-plots", action="store_true",
                   help="no paving.png, residuals.png (the other files as usual)")
    o.add_argument("--fail-if-empty", action="store_true",
                   help="exit status 3 when the feasible set is proved empty (default 0)")
    o.add_argument("-q", "--quiet", action="store_true",
                   help="no progress on stderr (shown only on a terminal)")
    o.add_argument("--debug", action="store_true", help="tracebacks for internal errors")
    est.set_defaults(func=_estimate)


LSQ_EPILOG = """\
examples:
  boundfit lsq --model "a*exp(-b*t)" --data d.csv --input t --output y \\
      --param a=0:10 --param b=0:5                     print the guaranteed minimum
  boundfit lsq --config problem.toml --rtol 1e-10 --out fit   also write fit/summary.json

The guaranteed global minimum of S(p) = sum_k (y_k - f(t_k, p))^2 over the ranges (interval
branch and bound, no initial guess): an enclosure of min S, the best point found and the
hull of the boxes that hold every global minimiser. Least squares needs no error bound
(--error, if given, is not used). Writes summary.json and lsq.npz in --out, all at once, as
estimate does; without --out nothing is written. See docs/cli.md.
"""


def _lsq_parser(sub) -> None:
    lsq = sub.add_parser(
        "lsq", help="guaranteed global least squares (no error bound needed)",
        description="The guaranteed global minimum of the sum of squared residuals and "
                    "the boxes holding its minimisers, from a table, a model and a range "
                    "per parameter.",
        epilog=LSQ_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    _problem_arguments(lsq.add_argument_group("problem"))
    s = lsq.add_argument_group("solver")
    s.add_argument("--tol", type=_real("--tol", 0.0), default=0.0, metavar="T",
                   help="stop when the enclosure of the minimum is at most T wide "
                        "(default 0: only --rtol)")
    s.add_argument("--rtol", type=_real("--rtol", 0.0), default=1e-8, metavar="R",
                   help="... or at most R times the minimum (default 1e-8)")
    s.add_argument("--max-boxes", type=_int("--max-boxes", 1, 10**12), default=200_000,
                   metavar="M", help="budget of box evaluations (default 200000)")
    _cluster_arguments(lsq.add_argument_group("cluster (docs/distributed.md)"))
    o = lsq.add_argument_group("output")
    o.add_argument("--out", metavar="DIR", help="write summary.json and lsq.npz here "
                   "(replaced as a whole when the run ends well); nothing written without")
    o.add_argument("--force", action="store_true", help="write into a folder that holds "
                   "files boundfit did not write (they are kept)")
    o.add_argument("--json", action="store_true", help="print summary.json on stdout")
    o.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    o.add_argument("--debug", action="store_true", help="tracebacks for internal errors")
    lsq.set_defaults(func=_lsq)


def _cluster_arguments(g) -> None:
    """--scheduler / --local-workers: run the solve on a Dask cluster."""
    c = g.add_mutually_exclusive_group()
    c.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on the Dask cluster of this scheduler (e.g. tcp://host:8786, "
                        "as 'dask scheduler' prints it; needs boundfit[dask])")
    c.add_argument("--local-workers", type=_int("--local-workers", 1, 1024), metavar="N",
                   help="run on a Dask LocalCluster of N worker processes started for the "
                        "call (to try it on one machine)")


class ClusterError(Exception):
    """--scheduler / --local-workers cannot be used: no dask, or no scheduler there."""


@contextmanager
def _cluster(args: argparse.Namespace) -> Iterator:
    """The Dask client of --scheduler / --local-workers (None: neither given), closed on
    leaving; ClusterError when dask is missing or the scheduler does not answer."""
    if args.scheduler is None and args.local_workers is None:
        yield None
        return
    from .distributed import SchedulerUnreachable, cluster
    with ExitStack() as stack:
        try:
            client = stack.enter_context(cluster(args.scheduler, args.local_workers))
        except (ImportError, SchedulerUnreachable) as exc:
            raise ClusterError(str(exc)) from None
        except (ValueError, TypeError) as exc:     # not an address: "tcp://host", "x"
            raise ClusterError(f"--scheduler: {exc}") from None
        yield client


def _real(name: str, lo: float):
    """The argparse type of a finite number option >= lo (checks.real_number's rule)."""
    def parse(text: str) -> float:
        from decimal import Decimal, InvalidOperation
        try:
            value = Decimal(text.strip())        # exact: -1e-400 is below 0
        except InvalidOperation:
            raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
        return _checked_argument("real_number", name, value, lo)
    return parse


LSQ_FILES = ("summary.json", "lsq.npz")


def _lsq(args: argparse.Namespace) -> int:
    """boundfit lsq: solve, write --out (if given), print."""
    from .io import problem as pb
    from .io.tables import InputError
    t0 = time.perf_counter()
    try:
        prob = pb.build_problem(_problem_values(args, {}), need_bounds=False, need_out=False)
        model, data = _model_and_data(prob)
        if data.y is None:
            raise InputError("boundfit lsq needs point measurements (--output), not "
                             "interval data (--lo-column/--hi-column)")
    except (InputError, ValueError, TypeError) as exc:
        return _bad("lsq", str(exc))
    summary = _solve_and_write(
        "lsq", args, prob, LSQ_FILES,
        lambda staging, client: _lsq_into(args, prob, model, data, staging, t0, client))
    if isinstance(summary, int):
        return summary
    _print_lsq(args, summary, prob.out)
    return 0


def _lsq_into(args: argparse.Namespace, prob, model, data, staging: Path | None,
              t0: float, client=None) -> dict:
    """Solve; write lsq.npz and summary.json into ``staging`` (None: nothing); the
    summary."""
    from .estimate import global_lsq
    from .io.output_set import atomic_write
    from .io.json_text import to_json
    from .io.estimate_files import versions
    from .io.progress import Progress
    from .io.tables import InputError
    progress = Progress("lsq", enabled=sys.stderr.isatty() and not args.quiet, live=True)
    try:
        res = global_lsq(model, data, prob.params, tol=args.tol, rtol=args.rtol,
                         max_boxes=args.max_boxes, callback=progress.least_squares(),
                         client=client)
    except (ValueError, TypeError) as exc:
        raise InputError(str(exc)) from exc
    finally:
        progress.done()
    summary = {"command": ["boundfit"] + list(args.argv or []), "versions": versions(),
               "n_measurements": data.n, "message": res.message, "tol": args.tol,
               "rtol": args.rtol, "max_boxes": args.max_boxes, **_global_lsq_summary(res),
               "problem": prob.echo(), "files": list(LSQ_FILES) if staging else []}
    if staging is not None:
        res.save(staging / "lsq.npz")
    summary["total_s"] = time.perf_counter() - t0
    if staging is not None:
        atomic_write(staging / "summary.json", to_json(summary))
    return summary


def _print_lsq(args: argparse.Namespace, summary: dict, out: Path | None) -> None:
    from .io.json_text import to_json
    if args.json:
        sys.stdout.write(to_json(summary))
        return
    lo, hi = summary["minimum"]
    n = len(summary["problem"]["params"])
    print(f"boundfit lsq: {summary['n_measurements']} measurements, {n} parameter"
          f"{'s' * (n > 1)}\nstatus: {summary['status']} in {summary['time_s']:.2f} s "
          f"({summary['n_boxes']} boxes): {summary['message']}")
    print(f"minimum sum of squares in [{_number(lo)}, {_number(hi)}]")
    hull = summary["minimizers_hull"] or {}
    w = max(9, *(len(p) for p in summary["problem"]["params"]))
    print(f"{'parameter':<{w}}  {'best point':>22}  {'minimisers: lower':>22}  "
          f"{'upper':>22}")
    for p in summary["problem"]["params"]:
        best = summary["x"].get(p)
        h = hull.get(p) or (None, None)
        print(f"{p:<{w}}  {_number(best):>22}  {_number(h[0]):>22}  {_number(h[1]):>22}")
    if out is not None:
        print(f"wrote {len(summary['files'])} files to {out}")


def _number(x: float | None) -> str:
    """A float as the shortest text that names it; '-' for none."""
    from .interval.printing import format_bound
    return "-" if x is None else format_bound(x)


_NUMBER = re.compile(r"^-[0-9.]")


def _join_negative_values(argv: list[str]) -> list[str]:
    """'--eps -1e-3' -> '--eps=-1e-3': argparse would take -1e-3 for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if (a.startswith("--") and "=" not in a and i + 1 < len(argv)
                and _NUMBER.match(argv[i + 1])):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, so that it ends as after Ctrl-C."""


def _terminate(signum, frame) -> None:
    raise Terminated()


@contextmanager
def _sigterm_raises() -> Iterator[None]:
    """SIGTERM raises :class:`Terminated` inside the block (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _stdout_gone() -> None:
    """After a closed pipe on stdout: no more writes to it, not even at exit (as the
    Python documentation advises for SIGPIPE)."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; the exit status: 0 success, 2 bad input, 1 internal error,
    130 after Ctrl-C (SIGINT), 143 after SIGTERM."""
    with _sigterm_raises():
        try:
            argv = list(sys.argv[1:] if argv is None else argv)
            if argv and argv[0] == "estimate":
                argv = _join_negative_values(argv)
            for stream in (sys.stdout, sys.stderr):
                if hasattr(stream, "reconfigure"):     # file names that cannot be encoded
                    stream.reconfigure(errors="backslashreplace")
            args = build_parser().parse_args(argv)
            args.argv = argv[1:] if argv and argv[0] == "estimate" else argv
            status = args.func(args)
            sys.stdout.flush()
            return status
        except KeyboardInterrupt as exc:
            command = f"boundfit {argv[0]}" if argv and argv[0] in _COMMANDS else "boundfit"
            sys.stderr.write(f"{command}: interrupted\n")
            return 143 if isinstance(exc, Terminated) else 130
        except BrokenPipeError:
            _stdout_gone()
            return 0


_COMMANDS = ("demo", "reproduce", "estimate", "lsq")


if __name__ == "__main__":
    raise SystemExit(main())
