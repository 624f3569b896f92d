"""``python -m boundfit``: the command line, as the ``boundfit`` script runs it."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
