"""boundfit: guaranteed parameter estimation from bounded-error data with interval analysis.

The public names are imported on first use (PEP 562), so that ``import boundfit`` and
``import boundfit.cli`` stay light: neither loads numpy, and the command line installs its
Ctrl-C and SIGTERM handling before numpy loads. ``__version__`` is read from the installed
package's metadata (``pyproject.toml`` is the one place that states it).
"""

from __future__ import annotations

import os
import sys
from importlib import import_module
from importlib.machinery import EXTENSION_SUFFIXES

TYPE_CHECKING = False
if TYPE_CHECKING:          # type checkers see the public names; at run time they load on use
    from typing import Any

    from . import interval as interval
    from .estimate import Data as Data, feasible_set as feasible_set, rel as rel
    from .estimate.global_lsq import GlobalLSQResult as GlobalLSQResult
    from .estimate.global_lsq import global_lsq as global_lsq
    from .expr import TracingError as TracingError
    from .expr.model import Model as Model, model as model
    from .paving import FeasibleSet as FeasibleSet

__version__: str            # read from the metadata on first use (module __getattr__)

_PUBLIC = {
    "interval": (".interval", None),
    "Data": (".estimate", "Data"), "feasible_set": (".estimate", "feasible_set"),
    "global_lsq": (".estimate", "global_lsq"), "GlobalLSQResult": (".estimate", "GlobalLSQResult"),
    "rel": (".estimate", "rel"),
    "FeasibleSet": (".paving", "FeasibleSet"),
    **{name: (".expr", name) for name in ("Model", "TracingError", "model")},
}
#: the public names besides the model language's functions (boundfit.sin, ...: one per
#: public operation of boundfit.expr.operations, resolved on first use like the rest)
_NAMES = ["interval", "Data", "feasible_set", "rel", "FeasibleSet", "global_lsq",
          "GlobalLSQResult", "model", "Model", "TracingError", "c_kernels"]

#: The C extensions, by module name (built at install where a C compiler exists).
_C_EXTENSIONS = ("boundfit.interval._accel", "boundfit.contract._tape")


def __getattr__(name: str) -> Any:
    if name == "__version__":
        value: Any = _installed_version()
    elif name == "__all__":
        value = _NAMES + _model_functions()
    elif name in _PUBLIC:
        module, attr = _PUBLIC[name]
        value = import_module(module, __name__)
        value = value if attr is None else getattr(value, attr)
    elif name in _model_functions():
        value = getattr(import_module(".expr.functions", __name__), name)
    else:
        raise AttributeError(f"module 'boundfit' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_NAMES) | set(_model_functions()) | {"__version__"})


def _model_functions() -> list[str]:
    """The model language's functions (this imports numpy: only on first use of one)."""
    return list(import_module(".expr.functions", __name__).__all__)


def _installed_version() -> str:
    """The version in the installed distribution's metadata (``0+unknown`` when boundfit
    runs from a source tree that was never installed)."""
    from ._metadata import installed_version
    return str(installed_version())


def c_kernels() -> str:
    """Whether boundfit computes with its C kernels.

    Returns
    -------
    str
        ``"in use"`` where both extensions (``_accel``: + - * / sqr sqrt; ``_tape``: the
        compiled contractor and paving loop) are built and load; ``"off:
        BOUNDFIT_PURE_NUMPY=1"`` where that variable forces the numpy kernels; ``"not
        built: _accel, _tape"`` (the missing ones) otherwise. The numpy kernels give the
        same guarantees, more slowly.

    Notes
    -----
    The extensions load without numpy (they do not use it), so ``boundfit --version``,
    which reports this, stays fast.
    """
    if os.environ.get("BOUNDFIT_PURE_NUMPY", "0") not in ("", "0"):
        return "off: BOUNDFIT_PURE_NUMPY=1"
    missing = [name.rsplit(".", 1)[1] for name in _C_EXTENSIONS if not _extension_loads(name)]
    return f"not built: {', '.join(missing)}" if missing else "in use"


def _extension_loads(name: str) -> bool:
    """Whether the extension module ``name`` (``boundfit.<sub>._<ext>``) is built and loads,
    found beside its source and loaded without importing its subpackage (which needs numpy)."""
    if name in sys.modules:
        return True
    from importlib.util import module_from_spec, spec_from_file_location
    folder = os.path.join(os.path.dirname(__file__), *name.split(".")[1:-1])
    for suffix in EXTENSION_SUFFIXES:
        path = os.path.join(folder, name.rsplit(".", 1)[1] + suffix)
        spec = spec_from_file_location(name, path) if os.path.isfile(path) else None
        if spec is not None and spec.loader is not None:
            try:
                spec.loader.exec_module(module_from_spec(spec))
                return True
            except ImportError:
                continue
    return False
