"""The optional C kernels of boundfit (everything else is declared in pyproject.toml).

* ``boundfit.interval._accel``: one-pass + - * / sqr sqrt and the libm widening
  (src/boundfit/interval/_accel.c);
* ``boundfit.contract._tape``: the compiled contractor and paving loop of ``feasible_set``
  and the bounds of ``global_lsq`` (src/boundfit/contract/_tape.c).

Both are built where a C compiler works. Where one does not compile (no compiler, or one that
fails), the build carries on without it, says so, and boundfit runs the equivalent numpy
kernels (same guarantees; ``boundfit --version`` says which are in use). A wheel in which
nothing was compiled is a pure-Python wheel (``py3-none-any``).
"""

from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.bdist_wheel import bdist_wheel as _bdist_wheel
from setuptools.command.build_ext import build_ext as _build_ext
from setuptools.errors import CCompilerError, ExecError, PlatformError

#: exact IEEE arithmetic: no contraction into FMAs, no errno or trap side effects
_FLAGS = ["-O3", "-ffp-contract=off", "-fno-math-errno", "-fno-trapping-math"]
_HEADER = "src/boundfit/interval/kernels.h"
_TAPE_HEADERS = [f"src/boundfit/contract/{name}.h" for name in
                 ("trig", "atan2", "tape", "tape_loops", "tape_eval", "tape_contract", "tape_pave",
                  "tape_lsq", "tape_hessian")]

EXTENSIONS = [
    Extension("boundfit.interval._accel", sources=["src/boundfit/interval/_accel.c"],
              depends=[_HEADER], extra_compile_args=_FLAGS),
    Extension("boundfit.contract._tape", sources=["src/boundfit/contract/_tape.c"],
              depends=[_HEADER, *_TAPE_HEADERS], extra_compile_args=[*_FLAGS, "-pthread"],
              extra_link_args=["-pthread"]),
]

#: what a missing or failing compiler (or linker) raises
_BUILD_ERRORS = (CCompilerError, ExecError, PlatformError)


class build_ext(_build_ext):
    """Builds each extension it can and leaves out, with a warning, one that does not
    compile (removing an older build of it, so that no stale kernel is installed)."""

    def build_extension(self, ext: Extension) -> None:
        target = Path(self.get_ext_fullpath(ext.name))
        try:
            super().build_extension(ext)
        except _BUILD_ERRORS as exc:
            target.unlink(missing_ok=True)
            self.warn(f"{ext.name} not built ({exc}); boundfit will use its numpy kernels")

    def compiled(self) -> list[str]:
        """The extensions whose built module is there."""
        return [ext.name for ext in self.extensions
                if Path(self.get_ext_fullpath(ext.name)).is_file()]


class bdist_wheel(_bdist_wheel):
    """A platform wheel holding the compiled kernels, or, where none compiled, a pure-Python
    wheel (``py3-none-any``, everything in purelib)."""

    def run(self) -> None:
        if not self.skip_build:
            self.run_command("build")
        if not self.get_finalized_command("build_ext").compiled():
            self.distribution.ext_modules = []
            self.root_is_pure = True
        super().run()


setup(ext_modules=EXTENSIONS, cmdclass={"build_ext": build_ext, "bdist_wheel": bdist_wheel})
