"""The one progress reporter of the commands (``estimate``, ``reproduce``): what the program
is doing, on stderr.

Two ways to show it, one text for each event:

* lines (``live=False``): one line per event, each prefixed ``[boundfit COMMAND  T s]``
  (``reproduce``: its steps, counters and notes, kept in logs);
* a live line (``live=True``): one line rewritten in place (``estimate`` on a terminal:
  the paving's counters, then the file being written), ended by :meth:`Progress.done`.

``enabled=False`` shows nothing (``--quiet``, or no terminal), and costs nothing.
"""

from __future__ import annotations

import sys
import time
from typing import Callable, TextIO

PAVING_EVERY_S = 2.0            # a line of paving counters at most this often (lines mode)


def paving_text(info: dict) -> str:
    """The counters that the paving reports to its ``callback`` (see
    :func:`boundfit.paving.sivia.sivia`), in words."""
    return (f"{info['processed']} boxes processed, {info['inner']} inner, "
            f"{info['boundary']} boundary, {info['frontier']} to do")


class Progress:
    """Progress of one command on ``stream`` (default stderr).

    ``step(name)`` (a context manager) reports a numbered step of ``total_steps`` and its
    duration, kept in ``timings``; ``counter``, ``note`` and ``show`` report within a
    step; ``paving(what)`` is a callback for the paving's counters.
    """

    def __init__(self, command: str, stream: TextIO | None = None, enabled: bool = True,
                 live: bool = False, total_steps: int = 0):
        self.command = command
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.live = live
        self.total = total_steps
        self.step_no = 0
        self.t0 = time.perf_counter()
        self.timings: dict[str, float] = {}
        self._name: str | None = None
        self._start = 0.0
        self._shown = 0                 # characters of the live line now on the terminal

    # -- showing -------------------------------------------------------------------------
    def show(self, text: str) -> None:
        """Report ``text``: the live line becomes it, or a line is written."""
        if not self.enabled:
            return
        seconds = time.perf_counter() - self.t0
        if self.live:
            line = f"  {text}  ({seconds:.1f} s)"
            self.stream.write("\r" + line + " " * max(0, self._shown - len(line)))
            self._shown = len(line)
        else:
            self.stream.write(f"[boundfit {self.command} {seconds:6.1f} s] {text}\n")
        self.stream.flush()

    def note(self, text: str) -> None:
        """A remark within a step (indented in lines mode)."""
        self.show(text if self.live else "    " + text)

    def done(self) -> None:
        """End the live line (a newline), so that what follows starts on a line of its own."""
        if self.enabled and self.live and self._shown:
            self.stream.write("\n")
            self.stream.flush()
            self._shown = 0

    # -- steps and counters --------------------------------------------------------------
    def step(self, name: str) -> "Progress":
        """``with progress.step(name):`` reports '(k/n) name ...' and, when the block ends
        without an exception, '(k/n) name: done in T s'."""
        self.step_no += 1
        self._name = name
        self.show(f"({self.step_no}/{self.total}) {name} ...")
        self._start = time.perf_counter()
        return self

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, exc_type, *_) -> bool:
        seconds = time.perf_counter() - self._start
        self.timings[self._name] = seconds
        if exc_type is None:
            self.show(f"({self.step_no}/{self.total}) {self._name}: done in {seconds:.1f} s")
        return False

    def counter(self, done: int, total: int, what: str) -> None:
        """Report ``done`` of ``total`` (at about every 10 %)."""
        if total <= 0:
            return
        tick = max(1, total // 10)
        if done == total or done % tick == 0:
            self.note(f"{what}: {done}/{total}")

    def least_squares(self) -> Callable[[dict], None]:
        """A ``callback`` for :func:`boundfit.global_lsq`: its counters and the enclosure of
        the minimum, on every iteration (it never asks to stop)."""
        def report(state: dict) -> None:
            self.note(f"global least squares: {state['n_boxes']} boxes, {state['n_live']} "
                      f"live, minimum in [{state['lower']:.6g}, {state['upper']:.6g}]")
        return report

    def paving(self, what: str = "paving") -> Callable[[dict], None]:
        """A ``callback`` for :func:`boundfit.feasible_set`: the paving's counters, live on
        every call, or a line at most every PAVING_EVERY_S seconds."""
        last = [0.0]

        def report(info: dict) -> None:
            if self.live or info["seconds"] - last[0] >= PAVING_EVERY_S:
                last[0] = info["seconds"]
                self.note(f"{what}: {paving_text(info)}")
        return report
