"""The boundfit command line."""

from __future__ import annotations

import argparse
import sys

from . import __version__


def _demo(args: argparse.Namespace) -> int:
    from .demo import run
    run(sys.stdout)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="boundfit",
        description="Guaranteed parameter estimation from bounded-error data.",
        epilog="example:  boundfit demo",
    )
    parser.add_argument("--version", action="version", version=f"boundfit {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="a short tour of rigorous interval arithmetic",
                          description="Print a short tour of boundfit's interval arithmetic.")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
