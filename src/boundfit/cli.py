"""The boundfit command line."""

from __future__ import annotations

import argparse
import sys

from . import __version__

REPRODUCE_EPILOG = """\
examples:
  boundfit reproduce --out results              the full reproduction (under a minute)
  boundfit reproduce --out /tmp/r --quick       a few seconds: fewer angles, runs, guesses
  boundfit reproduce --out r2 --seed 7 --n 120 --runs 200
  boundfit reproduce --out rg --noise gaussian  Table 1 and Fig. 4 with Gaussian noise

Writes PNG figures (Figs. 3a-c, 4, the feasible sets, the MSE and initial-guess studies),
CSV and Markdown tables (Table 1 with the paper's claims checked, ...), summary.json and
report.md, which ties them together with the exact command and seed. Every file is written
atomically; progress goes to stderr. See docs/reproduce.md.
"""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: 'boundfit: error: ...' on stderr, exit status 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _demo(args: argparse.Namespace) -> int:
    from .demo import run
    run(sys.stdout)
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from .reproduce import Config
    from .reproduce.runner import prepare_out, run
    base = Config.quick() if args.quick else Config.default()
    try:
        cfg = base.with_options(seed=args.seed, n=args.n, runs=args.runs, noise=args.noise,
                                jobs=args.jobs)
    except ValueError as exc:
        return _fail(args, str(exc))
    try:
        out = prepare_out(args.out)
    except OSError as exc:
        return _fail(args, f"cannot use --out {args.out}: {exc.strerror or exc}")
    summary = run(cfg, out, progress=not args.quiet)
    print(f"wrote {len(summary['files'])} files to {out} in {summary['seconds']:.1f} s; "
          f"see {out / 'report.md'}")
    return 0


def _fail(args, message: str) -> int:
    sys.stderr.write(f"boundfit reproduce: error: {message}\n")
    return 2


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


def build_parser() -> argparse.ArgumentParser:
    from .reproduce.config import N_RANGE, RUNS_RANGE, SEED_RANGE
    parser = _Parser(
        prog="boundfit",
        description="Guaranteed parameter estimation from bounded-error data.",
        epilog="examples:\n  boundfit demo\n  boundfit reproduce --out results",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"boundfit {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    demo = sub.add_parser("demo", help="a short tour of rigorous interval arithmetic",
                          description="Print a short tour of boundfit's interval arithmetic.")
    demo.set_defaults(func=_demo)
    rep = sub.add_parser(
        "reproduce", help="reproduce the paper: slider-crank, Figs. 3-4, Table 1, MSE study",
        description="Reproduce the paper end to end (the planar slider-crank): Figs. 3-4, "
                    "Table 1 with its claims checked, the guaranteed feasible sets, the "
                    "calibration, initial-guess and Monte Carlo MSE studies, and report.md.",
        epilog=REPRODUCE_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    rep.add_argument("--out", required=True, metavar="DIR",
                     help="output folder (created if missing; files in it are replaced)")
    rep.add_argument("--quick", action="store_true",
                     help="a few seconds instead of under a minute: N=24 angles, 8 runs, "
                          "coarse grids and pavings (for tests)")
    rep.add_argument("--seed", type=_int("--seed", *SEED_RANGE), default=None, metavar="S",
                     help="random seed of every simulated quantity (default 1)")
    rep.add_argument("--n", type=_int("--n", *N_RANGE), default=None, metavar="N",
                     help=f"number of crank angles over one revolution, {N_RANGE[0]}-"
                          f"{N_RANGE[1]} (default 72; --quick: 24)")
    rep.add_argument("--runs", type=_int("--runs", *RUNS_RANGE), default=None, metavar="R",
                     help="Monte Carlo runs of the MSE study, per noise (default 100; "
                          "--quick: 8)")
    rep.add_argument("--noise", choices=("uniform", "gaussian"), default=None,
                     help="measurement noise of Table 1, Fig. 4 and the feasible sets: the "
                          "paper's 0.5*rand (uniform, default) or Gaussian (sigma = 0.144 mm, "
                          "bounds +-3 sigma); the MSE study always runs both")
    rep.add_argument("--jobs", type=_int("--jobs", 0, 256), default=None, metavar="J",
                     help="worker processes for the MSE study (default 0: one per CPU, at "
                          "most 8); results do not depend on it")
    rep.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    rep.set_defaults(func=_reproduce)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
