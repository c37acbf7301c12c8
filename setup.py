"""What pyproject.toml cannot say: the compiled engine modules, and the top-level
resources/ folder as the package polyform_gui.resources (DESIGN.md's layout).

Every ``.pyx`` under polyform_gui/ is an extension module, and ``_SHARED`` one more:
Cython's utility code (memoryviews, argument parsing, error handling), which Cython
writes once for it and the others import, instead of a copy in each (about 1 MB of C a
module: the C is 10.5 MB in all, 17 MB with the copies, and its compile about 36 s of
CPU, 56 s with them). They are compiled without ``-march=native`` and without
fast-math, with floating-point contraction off (no fused multiply-add where the source
has a multiply and an add), so that every CPU and every compiler gives the same bits for
the same seed.

The build is parallel: Cython translates the modules in worker processes where the
platform forks them, and ``build_ext`` compiles them on every core (``-j N`` says how
many). The modules are compiled without debug information (``-g0``, overriding the ``-g``
of Python's own flags; it does not change the generated code and costs a third of the
compile); ``PF_DEBUG_INFO=1`` keeps it, for a debugger.
"""

import multiprocessing
import os
from pathlib import Path

import numpy as np
from Cython.Build import cythonize
from setuptools import Extension, find_packages, setup
from setuptools.command.build_ext import build_ext

_UNIX = ["-O2", "-ffp-contract=off", "-fno-fast-math", "-fno-finite-math-only"]
if os.environ.get("PF_DEBUG_INFO") != "1":
    _UNIX.append("-g0")
# MSVC: precise floating point, no contraction (the default since VS 2022 under
# /fp:precise; said explicitly where the compiler knows the option).
_MSVC = ["/O2", "/fp:precise"]


# -O3 for the modules whose loops are most of a run: `core._linalg`'s row updates
# (``row[j] -= f * other[j]``) run in vector registers, and `core._estimation`'s hits and
# normal equations (about a third of a 7-follower trial) pair their independent
# divisions and products. Each element still sees the same operations in the same order
# (no reduction is reordered without -ffast-math, and contraction stays off), so every
# number comes out the same. A NaN's sign is the one exception: the compiler may swap
# the operands of an addition, and x86 keeps the first of two NaNs; no comparison sees
# a NaN's sign, and Python writes either as nan. The other modules stay at -O2: -O3
# would cost about 11 s more CPU to compile them for little.
_UNIX_O3 = ["-O3"]
_O3_MODULES = ("._linalg", "._estimation")


class _BuildExt(build_ext):
    def finalize_options(self) -> None:
        super().finalize_options()
        if not self.parallel:  # -j N on the command line wins
            self.parallel = os.cpu_count() or 1

    def build_extensions(self) -> None:
        msvc = self.compiler.compiler_type == "msvc"
        flags = _MSVC if msvc else _UNIX
        for ext in self.extensions:
            extra = _UNIX_O3 if ext.name.endswith(_O3_MODULES) and not msvc else []
            ext.extra_compile_args = [*flags, *extra, *ext.extra_compile_args]
        super().build_extensions()


_SHARED = "polyform_gui.core._cyutility"


def _extensions() -> list[Extension]:
    sources = sorted(Path("polyform_gui").rglob("*.pyx"))
    exts = [
        Extension(
            ".".join(p.with_suffix("").parts),
            [str(p)],
            include_dirs=[np.get_include(), str(p.parent)],  # pf_math.h beside the .pyx
            define_macros=[("NPY_NO_DEPRECATED_API", "NPY_1_7_API_VERSION")],
        )
        for p in sources
    ]
    # Cython's memoryview and other utility code, once in its own module that the others
    # import, not once in each (about 1 MB of C a module)
    exts.append(Extension(_SHARED, sources=[]))
    # Worker processes only where they are forked: a spawned one would run this script
    # again when it is run as ``python setup.py``.
    forks = multiprocessing.get_all_start_methods()[0] == "fork"
    return cythonize(
        exts,
        compiler_directives={"language_level": "3", "embedsignature": True},
        nthreads=(os.cpu_count() or 1) if forks else 0,
        quiet=True,
        shared_utility_qualified_name=_SHARED,
    )


setup(
    packages=[*find_packages(include=["polyform_gui", "polyform_gui.*"]), "polyform_gui.resources"],
    package_dir={"polyform_gui.resources": "resources"},
    ext_modules=_extensions(),
    cmdclass={"build_ext": _BuildExt},
)
