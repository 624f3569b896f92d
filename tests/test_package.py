"""boundfit as a package: the pure-Python wheel built without a C compiler, installed offline
into a fresh environment; the C kernels built where a compiler exists; the version from the
metadata; ``python -m boundfit``; the library without matplotlib; what ``import boundfit``
and ``boundfit --version`` load (issues 16 and 17)."""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import textwrap
import venv
import zipfile
from importlib import metadata
from pathlib import Path

import pytest

import boundfit

ROOT = Path(__file__).resolve().parents[1]
#: what a source distribution holds: enough to build the wheel
SOURCES = ("pyproject.toml", "setup.py", "README.md", "LICENSE", "src")

#: a small problem solved end to end: y = a t + b, |e| <= 0.1, true (a, b) = (2, 1)
SOLVE = textwrap.dedent("""
    import numpy as np
    from boundfit import Data, feasible_set, model

    @model(inputs=["t"], params=["a", "b"])
    def line(t, a, b):
        return a * t + b

    t = np.linspace(0.0, 1.0, 6)
    res = feasible_set(line, Data(inputs={"t": t}, y=2.0 * t + 1.0, error=0.1),
                       box={"a": (0, 5), "b": (0, 5)}, eps=0.05)
    hull = res.hull()
    assert hull["a"][0] <= 2.0 <= hull["a"][1] and hull["b"][0] <= 1.0 <= hull["b"][1], hull
    assert hull["a"][1] - hull["a"][0] < 1.0, hull
    print("solved", res.status)
""")


def _python(code: str, env: dict[str, str] | None = None, exe: str = sys.executable,
            cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([exe, "-c", code], capture_output=True, text=True, timeout=300,
                          env=env, cwd=cwd)


def _env(**changes: str | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "BOUNDFIT_PURE_NUMPY"}
    for key, value in changes.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = value
    return env


def _copy_sources(dest: Path) -> Path:
    """The files a build needs, without built extensions and caches."""
    dest.mkdir()
    skip = shutil.ignore_patterns("*.so", "*.pyd", "__pycache__", "*.egg-info", "build")
    for name in SOURCES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=skip)
        else:
            shutil.copy2(src, dest / name)
    return dest


def _fresh_env(where: Path) -> Path:
    """A new virtual environment without pip that sees this environment's packages (numpy,
    scipy) after its own, through a .pth file: nothing is downloaded. Its python."""
    venv.EnvBuilder(with_pip=False).create(where)
    python = where / "bin" / "python"
    purelib = _python("import sysconfig; print(sysconfig.get_paths()['purelib'])",
                      exe=str(python)).stdout.strip()
    ours = [p for p in site.getsitepackages() if Path(p).is_dir()]
    Path(purelib, "_boundfit_test_deps.pth").write_text("\n".join(ours) + "\n")
    return python


def test_wheel_without_a_compiler_is_pure_and_runs(tmp_path):
    """CC=/bin/false: every compilation fails. The build still succeeds, says why, and gives
    a py3-none-any wheel without extensions, which installs offline and computes on the
    numpy kernels."""
    tree = _copy_sources(tmp_path / "tree")
    dist = tmp_path / "dist"
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-build-isolation", "--no-deps",
         "--no-index", "-v", "-w", str(dist), str(tree)],
        capture_output=True, text=True, timeout=600, env=_env(CC="/bin/false"))
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    assert "boundfit will use its numpy kernels" in build.stdout + build.stderr
    wheels = list(dist.glob("*.whl"))
    assert [w.name for w in wheels] == [f"boundfit-{boundfit.__version__}-py3-none-any.whl"]
    with zipfile.ZipFile(wheels[0]) as whl:
        names = whl.namelist()
        wheel_file = whl.read(f"boundfit-{boundfit.__version__}.dist-info/WHEEL").decode()
    assert not [n for n in names if n.endswith((".so", ".pyd"))]
    assert not [n for n in names if ".data/" in n]           # everything in purelib
    assert "Root-Is-Purelib: true" in wheel_file and "Tag: py3-none-any" in wheel_file
    assert {"boundfit/py.typed", "boundfit/__main__.py"} <= set(names)

    python = _fresh_env(tmp_path / "env")
    install = subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps",
         "--no-index", str(wheels[0])], capture_output=True, text=True, timeout=300)
    assert install.returncode == 0, install.stdout[-3000:] + install.stderr[-3000:]
    check = _python(
        "import boundfit, boundfit.contract.tape as tape, boundfit.interval.rounding as rnd\n"
        "print(boundfit.__file__, boundfit.c_kernels(), tape._tape, rnd.USE_ACCEL)\n" + SOLVE,
        env=_env(), exe=str(python), cwd=tmp_path)
    assert check.returncode == 0, check.stdout + check.stderr
    where, *state = check.stdout.splitlines()[0].split(" ", 1)
    assert Path(where).is_relative_to(tmp_path / "env")
    assert state == ["not built: _accel, _tape None False"]
    assert check.stdout.splitlines()[-1] == "solved complete"
    version = subprocess.run([str(tmp_path / "env" / "bin" / "boundfit"), "--version"],
                             capture_output=True, text=True, timeout=60, env=_env())
    assert version.stdout == (f"boundfit {boundfit.__version__} "
                              "(C kernels: not built: _accel, _tape)\n"), version.stderr


def _compiler() -> str | None:
    return shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")


@pytest.mark.skipif(_compiler() is None, reason="no C compiler: the numpy kernels run")
def test_c_kernels_are_built_where_a_compiler_exists():
    """The installed boundfit has both extensions where a C compiler exists (a failed build
    would otherwise only show as skipped C tests)."""
    run = subprocess.run([sys.executable, "-m", "boundfit", "--version"], capture_output=True,
                         text=True, timeout=60, env=_env())
    assert run.returncode == 0 and run.stdout.endswith("(C kernels: in use)\n"), run


def test_c_kernels_off_by_environment():
    run = subprocess.run([sys.executable, "-m", "boundfit", "--version"], capture_output=True,
                         text=True, timeout=60, env=_env(BOUNDFIT_PURE_NUMPY="1"))
    assert run.stdout == (f"boundfit {boundfit.__version__} "
                          "(C kernels: off: BOUNDFIT_PURE_NUMPY=1)\n"), run


def test_version_comes_from_the_metadata():
    assert boundfit.__version__ == metadata.version("boundfit")
    assert "__version__" in dir(boundfit)


def test_metadata_license_and_typing_marker():
    meta = metadata.metadata("boundfit")
    assert meta["License-Expression"] == "Apache-2.0"
    assert (ROOT / "LICENSE").read_text().split()[:4] == ["Apache", "License", "Version", "2.0,"]
    requires = metadata.requires("boundfit") or []
    assert not [r for r in requires if r.startswith("matplotlib") and "extra ==" not in r]
    assert [r for r in requires if r.startswith("matplotlib") and 'extra == "plot"' in r]
    assert (Path(boundfit.__file__).parent / "py.typed").is_file()


def _loaded(code: str, prefixes=("numpy", "scipy", "matplotlib", "boundfit.reproduce")) -> list:
    """The modules under ``prefixes`` that are loaded after running ``code``."""
    probe = (code + "\nimport json, sys\nprint(json.dumps(sorted({m for m in sys.modules for p "
             f"in {list(prefixes)!r} if m == p or m.startswith(p + '.')}})))")
    run = _python(probe, env=_env())
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.splitlines()[-1])


def test_import_boundfit_loads_no_numpy():
    assert _loaded("import boundfit, boundfit.cli") == []


def test_version_command_loads_no_numpy():
    code = ("from boundfit.cli import main\ntry:\n    main(['--version'])\n"
            "except SystemExit as exc:\n    assert exc.code == 0")
    assert _loaded(code) == []


def test_estimating_loads_neither_plots_nor_the_reproduction():
    """feasible_set and global_lsq load numpy and scipy's optimisers where they need them,
    never matplotlib, scipy.sparse or the reproduction code."""
    loaded = _loaded("import boundfit\nboundfit.feasible_set, boundfit.global_lsq, "
                     "boundfit.Data, boundfit.model, boundfit.FeasibleSet")
    unwanted = [m for m in loaded if m.startswith(("matplotlib", "scipy.sparse", "scipy.stats",
                                                   "boundfit.reproduce"))]
    assert unwanted == []


def test_library_without_matplotlib():
    """With matplotlib hidden (as if not installed), boundfit imports and solves."""
    shim = "import sys\nsys.modules['matplotlib'] = None\n"
    run = _python(shim + "import boundfit.cli\n" + SOLVE, env=_env())
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[-1] == "solved complete"


def test_python_m_boundfit_runs_the_command_line():
    run = subprocess.run([sys.executable, "-m", "boundfit", "--help"], capture_output=True,
                         text=True, timeout=60, env=_env())
    assert run.returncode == 0 and run.stdout.startswith("usage: boundfit ")
    assert "--version" in run.stdout and "estimate" in run.stdout


def test_every_test_listed_as_slow_exists():
    """conftest.py marks tests slow by name: a renamed test must not drop out silently."""
    import ast

    from conftest import SLOW_FIXTURES, SLOW_TESTS
    for file, names in {**SLOW_TESTS, **SLOW_FIXTURES}.items():
        tree = ast.parse((ROOT / "tests" / file).read_text())
        defined = {node.name for node in ast.walk(tree)
                   if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))}
        assert set(names) <= defined, (file, set(names) - defined)
