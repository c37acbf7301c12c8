"""The same scenario and seed give the same bytes whichever code paths the CPU offers.

Three libraries pick code by the CPU they run on. numpy dispatches sin, cos, arctan2,
hypot, sums and products to vectorised loops of its own (AVX2 with FMA3, AVX-512);
OpenBLAS, behind numpy's and scipy's linear algebra, picks a kernel per CPU family
(``OPENBLAS_CORETYPE``) and splits large products between threads; glibc's sin, cos,
atan2 and asin take FMA code where the CPU has FMA and AVX2 (``GLIBC_TUNABLES`` can
hide them). Each can change the last bits of a result. The engine decides with none of
them: its transcendental functions are its own (``pf_math.h``, through `core.libm` and
the compiled modules), and the linear algebra is `core._linalg`'s fixed-order loops. So
a sweep and a run report written with numpy's vector paths switched off
(``NPY_DISABLE_CPU_FEATURES``), with another OpenBLAS kernel or another thread count,
or with glibc's FMA code hidden, must be the bytes of one written with none of these
set. A variant whose instructions the CPU lacks is skipped (OpenBLAS would
stop at an illegal instruction), so the test runs, with fewer variants, anywhere.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest

#: numpy's dispatched features above its x86-64 baseline (``np.show_runtime()``'s
#: names): AVX-512 alone, then AVX2 and FMA3 (``X86_V3``) as well.
AVX512_OFF = "X86_V4 AVX512_ICL AVX512_SPR"
AVX2_FMA3_AVX512_OFF = "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"

#: glibc's CPU features hidden from its own dispatch: its FMA and AVX2 code for sin,
#: cos, atan2 and asin (both spellings of the names, older and newer glibc).
GLIBC_NO_FMA = "glibc.cpu.hwcaps=-AVX2_Usable,-FMA_Usable,-AVX2,-FMA"

#: The variables this test sets, cleared from the environment of every run.
_VARS = ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE", "OPENBLAS_NUM_THREADS", "GLIBC_TUNABLES")

#: (name, environment, the CPU flags it needs on x86-64, as /proc/cpuinfo names them:
#: SSE3 is "pni")
VARIANTS: list[tuple[str, dict[str, str], tuple[str, ...]]] = [
    ("numpy-avx512-off", {"NPY_DISABLE_CPU_FEATURES": AVX512_OFF}, ()),
    ("numpy-avx2-fma3-avx512-off", {"NPY_DISABLE_CPU_FEATURES": AVX2_FMA3_AVX512_OFF}, ()),
    ("openblas-prescott", {"OPENBLAS_CORETYPE": "Prescott"}, ("pni",)),
    ("openblas-sandybridge", {"OPENBLAS_CORETYPE": "Sandybridge"}, ("avx",)),
    ("openblas-haswell", {"OPENBLAS_CORETYPE": "Haswell"}, ("avx2", "fma")),
    ("openblas-skylakex", {"OPENBLAS_CORETYPE": "SkylakeX"}, ("avx512f", "avx512bw")),
    ("openblas-2-threads", {"OPENBLAS_NUM_THREADS": "2"}, ()),
    ("glibc-without-fma-avx2", {"GLIBC_TUNABLES": GLIBC_NO_FMA}, ()),
    (
        "all-off-prescott-2-threads",
        {
            "NPY_DISABLE_CPU_FEATURES": AVX2_FMA3_AVX512_OFF,
            "OPENBLAS_CORETYPE": "Prescott",
            "OPENBLAS_NUM_THREADS": "2",
            "GLIBC_TUNABLES": GLIBC_NO_FMA,
        },
        ("pni",),
    ),
]

#: The reference: one OpenBLAS thread, numpy and OpenBLAS choosing by the CPU.
REFERENCE = {"OPENBLAS_NUM_THREADS": "1"}


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


def _runnable(needs: tuple[str, ...], env: dict[str, str]) -> str | None:
    """Why the variant cannot run here, or None."""
    x86 = platform.machine().lower() in ("x86_64", "amd64")
    if not x86 and ("OPENBLAS_CORETYPE" in env or "NPY_DISABLE_CPU_FEATURES" in env):
        return "x86-64 kernels and features"
    if "GLIBC_TUNABLES" in env and platform.libc_ver()[0] != "glibc":
        return "glibc's tunables"
    if needs:
        missing = [f for f in needs if f not in _cpu_flags()]
        if missing:
            return f"the CPU lacks {' '.join(missing)}"
    return None


#: Runs each command line given (a JSON list of argument lists) through the command
#: line's main, in one process, and stops at the first that fails: the variables above are
#: read when numpy and OpenBLAS load, so one process per environment is enough.
_COMMANDS = """
import json, sys
from polyform_gui.cli import main
for args in json.loads(sys.argv[1]):
    code = main(args)
    if code:
        sys.exit(f"{args[0]} exited {code}")
"""


def _polyform(commands: list[list[str]], env_extra: dict[str, str]) -> None:
    env = {k: v for k, v in os.environ.items() if k not in _VARS}
    env.update(env_extra)
    done = subprocess.run(
        [sys.executable, "-c", _COMMANDS, json.dumps(commands)],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]


def _outputs(env: dict[str, str], folder: Path) -> dict[str, bytes]:
    """The bytes of a small sweep (7 and 10 followers, both methods, two spreads) and of
    a 12-follower run report and trajectory with obstacles in each localisation mode."""
    folder.mkdir(parents=True, exist_ok=True)
    sweep = folder / "sweep.csv"
    commands = [
        [
            "experiment", "--robots", "7,10", "--spread", "150,200",
            "--method", "least-power,minimum-time", "--trials", "2", "--seed", "5",
            "--executor", "inline", "--quiet", "--out", str(sweep),
        ]
    ]  # fmt: skip
    modes = ("cooperative", "leader")
    for mode in modes:
        run = folder / f"run-{mode}"
        commands.append(
            [
                "run", "--random", "12", "--spread", "200", "--seed", "11",
                "--set", f"localization.mode={mode}", "--obstacles", "2",
                "--json", str(run.with_suffix(".json")),
                "--trajectory", str(run.with_suffix(".csv")),
            ]
        )  # fmt: skip
    _polyform(commands, env)
    out = {"sweep": sweep.read_bytes()}
    for mode in modes:
        run = folder / f"run-{mode}"
        out[f"{mode} report"] = run.with_suffix(".json").read_bytes()
        out[f"{mode} trajectory"] = run.with_suffix(".csv").read_bytes()
    return out


@cache
def _reference(folder: str) -> dict[str, bytes]:
    return _outputs(REFERENCE, Path(folder))


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> dict[str, bytes]:
    out = _reference(str(tmp_path_factory.mktemp("reference")))
    assert out["sweep"].count(b"\n") == 1 + 2 * 2 * 2 * 2  # the header and every row
    return out


# One worker runs every variant (make test: --dist loadgroup), so the reference is run once.
@pytest.mark.slow
@pytest.mark.xdist_group("determinism")
@pytest.mark.parametrize(("name", "env", "needs"), VARIANTS, ids=[v[0] for v in VARIANTS])
def test_a_sweep_and_run_reports_give_the_same_bytes_on_every_code_path(
    tmp_path: Path,
    reference: dict[str, bytes],
    name: str,
    env: dict[str, str],
    needs: tuple[str, ...],
) -> None:
    why = _runnable(needs, env)
    if why is not None:
        pytest.skip(f"{name}: {why}")
    got = _outputs({**REFERENCE, **env}, tmp_path)
    differ = [k for k in reference if got[k] != reference[k]]
    assert not differ, f"{name}: {', '.join(differ)} differ from the reference run's bytes"
