"""The paper reproduced end to end: ``boundfit reproduce --out DIR``.

>>> from boundfit.reproduce import Config, run
>>> summary = run(Config.quick(), "results-quick")          # doctest: +SKIP

writes Figs. 3a-c and 4, Table 1 with the paper's claims checked, the guaranteed feasible
sets, the lengths from the rod centre C2 against X_C, the calibration, 3R-arm,
initial-guess and MSE studies, and report.md. See docs/reproduce.md.
"""

from .config import Config
from .scenario import Noise, Scenario

__all__ = ["Config", "Noise", "Scenario", "run"]


def run(cfg: "Config", out, stream=None, progress: bool = True, force: bool = False) -> dict:
    """Run the reproduction into ``out`` (created if missing, replaced as a whole when the
    run ends well); returns the summary. ``force``: write into a folder that holds files a
    reproduction did not write (they are kept)."""
    from .runner import run as _run
    return _run(cfg, out, stream=stream, progress=progress, force=force)
