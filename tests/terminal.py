"""Running the command line with its stderr on a terminal (a pty), as a user sees progress."""

from __future__ import annotations

import os
import pty
import subprocess
import sys


def stderr_on_a_terminal(argv: list[str], timeout: float = 120) -> tuple[int, str]:
    """(exit status, what ``boundfit ARGV`` wrote to stderr) with stderr a pty."""
    parent, child = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "boundfit.cli", *argv],
                            stdout=subprocess.PIPE, stderr=child, text=True)
    os.close(child)
    err = b""
    while True:
        try:
            chunk = os.read(parent, 4096)
        except OSError:                     # the child closed its end
            break
        if not chunk:
            break
        err += chunk
    proc.communicate(timeout=timeout)
    os.close(parent)
    return proc.returncode, err.decode()
