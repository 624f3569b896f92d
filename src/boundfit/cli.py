"""The boundfit command line."""

from __future__ import annotations

import argparse
import os
import re
import signal
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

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

Model text: numbers, the --input and --param names, pi, + - * / **, unary minus and the
functions sqrt exp log sin cos tan atan sqr abs pown(x, n); nothing is eval'd.
Writes summary.json, paving.npz, paving.png, residuals.png (and with --predict,
predictions.csv: the guaranteed band of each output at each row of that file) in --out,
all at once: after
Ctrl-C, SIGTERM, kill -9 or a full disk --out holds the previous run's complete set, never
a mixture; nothing on bad input; an input is never replaced. Exit status: 0 success (also
a proved-empty set), 2 bad input (or an --out that cannot be used), 130 Ctrl-C, 143
SIGTERM, 1 internal error. See docs/cli.md.
"""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: 'boundfit: error: ...' on stderr, exit status 2.
    ``arguments``: a function that adds this parser's arguments when it first parses (the
    reproduce presets import the reproduction code, which other commands do not need)."""

    def __init__(self, *args, arguments=None, **kwargs):
        super().__init__(*args, **kwargs)
        self._arguments = arguments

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
    from .files import OutputError
    from .reproduce import Config
    from .reproduce.runner import run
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


def _bad(command: str, message: str) -> int:
    """Bad input: one line on stderr, exit status 2."""
    sys.stderr.write(f"boundfit {command}: error: {message}\n")
    return 2


def _estimate(args: argparse.Namespace) -> int:
    from .files import OutputError, OutputSet
    from .io import output as io_out
    from .io import problem as pb
    from .io.tables import InputError

    t0 = time.perf_counter()
    try:
        prob, model, data = _estimate_problem(args)
        rows = None if args.predict is None else pb.load_inputs(args.predict, prob)
    except (InputError, ValueError, TypeError) as exc:
        return _bad("estimate", str(exc))
    try:
        with OutputSet(prob.out, files=io_out.FILES + (io_out.PREDICTIONS,),
                   inputs=_estimate_inputs(args, prob),
                       force=args.force) as staging:
            summary = _estimate_into(args, prob, model, data, rows, staging, t0)
    except (OutputError, InputError) as exc:
        return _bad("estimate", str(exc))
    except OSError as exc:                              # a full disk, a vanished folder
        return _bad("estimate", f"cannot write to --out {prob.out}: {exc.strerror or exc}")
    except Exception as exc:                            # noqa: BLE001
        if args.debug:
            raise
        sys.stderr.write(f"boundfit estimate: internal error: {type(exc).__name__}: {exc} "
                         "(rerun with --debug for the traceback)\n")
        return 1
    _print_estimate(args, summary, prob.out)
    return 0


def _estimate_problem(args: argparse.Namespace):
    """The problem, the model and the data, all checked (InputError, ValueError or
    TypeError with a message for the user otherwise)."""
    from .io import problem as pb
    from .io.tables import InputError
    values: dict = {}
    if args.config is not None:
        values.update(pb.load_config(args.config))
    cli = {"model": args.model, "model_file": args.model_file, "data": args.data,
           "output": args.output, "error": args.error, "error_column": args.error_column,
           "lo_column": args.lo_column, "hi_column": args.hi_column, "eps": args.eps,
           "outliers": args.outliers, "max_boxes": args.max_boxes, "out": args.out}
    values.update({k: v for k, v in cli.items() if v is not None})
    if args.model is not None:
        values.pop("model_file", None)
    if args.model_file is not None:
        values.pop("model", None)
    if args.input:
        values["inputs"] = args.input
    if args.input_error:
        values["input_error"] = args.input_error
    if args.param:
        values["params"] = pb.params_from_options(args.param)
    if args.global_lsq:
        values["global_lsq"] = True
    prob = pb.build_problem(values)
    model = pb.load_model(prob)
    data = pb.load_data(prob, model)
    if prob.global_lsq and data.y is None:
        raise InputError("--global-lsq needs point measurements (--output with an error "
                         "bound), not interval data (--lo-column/--hi-column)")
    return prob, model, data


def _estimate_inputs(args: argparse.Namespace, prob) -> list[str]:
    """The files a run reads: none of them may be among its outputs."""
    from .io import problem as pb
    inputs = [str(prob.data)]
    if args.predict is not None:
        inputs.append(args.predict)
    if args.config is not None:
        inputs.append(args.config)
    if prob.model_file:
        inputs.append(pb.split_model_file(prob.model_file)[0])
    return inputs


def _estimate_into(args: argparse.Namespace, prob, model, data, rows, staging: Path,
                   t0: float) -> dict:
    """Solve, and write every output into the folder ``staging`` (with ``rows``, the inputs
    of --predict, predictions.csv); the summary."""
    from .estimate import feasible_set
    from .files import atomic_write
    from .io import output as io_out
    from .io.tables import InputError
    progress = _Progress(enabled=sys.stderr.isatty() and not args.quiet)
    try:
        res = feasible_set(model, data, prob.params, eps=prob.eps, outliers=prob.outliers,
                           max_boxes=prob.max_boxes, max_memory=args.max_memory,
                           callback=progress)
    except (ValueError, TypeError) as exc:
        raise InputError(str(exc)) from exc
    finally:
        progress.done()
    res.save(staging / "paving.npz")
    band = io_out.band(model, data, res)
    atomic_write(staging / "paving.png", io_out.paving_png(res))
    labels = tuple(prob.output) or (f"[{prob.lo_column}, {prob.hi_column}]",)
    atomic_write(staging / "residuals.png",
                 io_out.residuals_png(data, band, model.inputs, labels))
    summary = io_out.summary(res, prob.echo(), data, 0.0, band,
                             ["boundfit", "estimate"] + list(args.argv or []))
    if rows is not None and res.is_empty:
        summary["predictions"] = "none: the feasible set is empty"
    elif rows is not None:
        atomic_write(staging / io_out.PREDICTIONS,
                     io_out.predictions_csv(res.predict(rows.inputs), rows))
        summary["files"].append(io_out.PREDICTIONS)
        summary["predictions"] = {"file": io_out.PREDICTIONS, "rows": len(rows.table.lines),
                                  "source": str(Path(args.predict).resolve())}
    if prob.global_lsq:
        from .estimate import global_lsq
        summary["global_lsq"] = _global_lsq_summary(global_lsq(model, data, prob.params))
    summary["timing"]["total_s"] = time.perf_counter() - t0
    from .io.json_text import to_json
    atomic_write(staging / "summary.json", to_json(summary))
    return summary


def _print_estimate(args: argparse.Namespace, summary: dict, out: Path) -> None:
    from .io import output as io_out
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


class _Progress:
    """A one-line progress counter on stderr (only on a terminal)."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.shown = False

    def __call__(self, info: dict) -> None:
        if self.enabled:
            sys.stderr.write(f"\r  paving: {info['processed']} boxes processed, "
                             f"{info['inner']} inner, {info['boundary']} boundary, "
                             f"{info['frontier']} to do  ({info['seconds']:.1f} s) ")
            sys.stderr.flush()
            self.shown = True

    def done(self) -> None:
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()
            self.shown = False


def _int(name: str, lo: int, hi: int):
    def parse(text: str) -> int:
        try:
            v = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"must be between {lo} and {hi}, got {v}")
        return v
    return parse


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


def _estimate_parser(sub) -> None:
    est = sub.add_parser(
        "estimate", help="guaranteed estimate from your own data (CSV/TSV) and model",
        description="The guaranteed set of parameters consistent with bounded-error "
                    "measurements: a CSV/TSV table, a model (safe expression text or a "
                    "Python file) and a range per parameter.",
        epilog=ESTIMATE_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = est.add_argument_group("problem")
    g.add_argument("--config", metavar="FILE.toml",
                   help="read the problem from a TOML file (options given here override it)")
    g.add_argument("--model", metavar="EXPR", help="the model as an expression of the inputs "
                   "and parameters, e.g. \"a*exp(-b*t)\"")
    g.add_argument("--model-file", metavar="FILE.py:FUNC",
                   help="import FUNC from a Python file (a @model or a plain function); "
                        "runs that file's code")
    g.add_argument("--data", metavar="FILE", help="CSV or TSV table with a header row")
    g.add_argument("--input", action="append", metavar="COLUMN",
                   help="a model input column (repeat, or comma-separated)")
    g.add_argument("--output", action="append", metavar="COLUMN",
                   help="the measured column y; for a tuple model one per output, in "
                        "order (repeat, or comma-separated)")
    g.add_argument("--error", action="append", metavar="E|LO:HI|OUTPUT=E",
                   help="error bound: |e| <= E, or e in [LO, HI] (y = f + e); OUTPUT=... "
                        "for one output (repeat it)")
    g.add_argument("--error-column", action="append", metavar="COLUMN|OUTPUT=COLUMN",
                   help="per-row bound |e_k| <= COLUMN (OUTPUT=COLUMN for one output)")
    g.add_argument("--lo-column", metavar="COLUMN", help="interval data: lower bounds")
    g.add_argument("--hi-column", metavar="COLUMN", help="interval data: upper bounds")
    g.add_argument("--input-error", action="append", metavar="D|NAME=D",
                   help="inputs known within +-D (all inputs, or NAME=D per input)")
    g.add_argument("--param", action="append", metavar="NAME=LO:HI",
                   help="a parameter and its search range (one per parameter)")
    s = est.add_argument_group("solver")
    s.add_argument("--eps", action="append", metavar="EPS|P%%|NAME=EPS",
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
    o = est.add_argument_group("output")
    o.add_argument("--out", metavar="DIR", help="output folder (created if missing; replaced "
                   "as a whole when the run ends well, untouched otherwise)")
    o.add_argument("--force", action="store_true", help="write into a folder that holds "
                   "files boundfit did not write (they are kept)")
    o.add_argument("--predict", metavar="FILE", help="a CSV/TSV table of inputs: write "
                   "predictions.csv, each output's guaranteed band at each of its rows")
    o.add_argument("--json", action="store_true", help="print summary.json on stdout")
    o.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    o.add_argument("--debug", action="store_true", help="tracebacks for internal errors")
    est.set_defaults(func=_estimate)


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


_COMMANDS = ("demo", "reproduce", "estimate")


if __name__ == "__main__":
    raise SystemExit(main())
