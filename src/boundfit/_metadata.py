"""Versions from the installed distributions' metadata: the one place that reads them (the
package's ``__version__``, the version written into saved files and summaries)."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

UNKNOWN = "0+unknown"           # boundfit run from a source tree that was never installed


def installed_version(name: str = "boundfit") -> str | None:
    """The version of the installed distribution ``name``; for boundfit itself
    :data:`UNKNOWN` when it was never installed, for others None when absent."""
    try:
        return version(name)
    except PackageNotFoundError:
        return UNKNOWN if name == "boundfit" else None
