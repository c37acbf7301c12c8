"""The engine's fixed-order linear algebra (`core._linalg`) against LAPACK through scipy,
side by side in one run, at the sizes of the joint filter's normal matrices (3 unknowns a
follower: 7, 33, 50 and 100 followers).

    python benchmarks/linalg.py [--sizes 21,99,150,300] [--calls 50] [--repeat 5]

For each size, one symmetric positive definite matrix; the Cholesky factor (``cholesky``
against ``scipy.linalg.cholesky``) and the inverse from the factor (``factor_inverse``
against ``scipy.linalg.lapack.dpotri`` with the other triangle mirrored), each timed by
the fastest of ``--repeat`` passes of ``--calls`` calls, through the Python functions
(their argument checks and copies included), OpenBLAS held to one thread
(``OPENBLAS_NUM_THREADS=1`` unless the environment sets it). GFLOP/s counts n^3 / 3 for
the factor and 2 n^3 / 3 for the inverse. The largest difference from LAPACK's answer,
relative to its largest entry, is printed too: both are backward stable, so it is a few
units in the last place times the condition number.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.linalg as sl  # noqa: E402
from scipy.linalg import lapack  # noqa: E402

from polyform_gui.core import _linalg  # noqa: E402


def _best(fn, arg: np.ndarray, calls: int, repeat: int) -> float:  # noqa: ANN001
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn(arg)
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


def _lapack_factor(a: np.ndarray) -> np.ndarray:
    return sl.cholesky(a, lower=False)


def _lapack_inverse(u: np.ndarray) -> np.ndarray:
    inv, info = lapack.dpotri(u, lower=0)
    assert info == 0
    return np.triu(inv) + np.triu(inv, 1).T


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="21,99,150,300")
    ap.add_argument("--calls", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(
        f"{'n':>4} {'step':>8} {'ours ms':>8} {'LAPACK ms':>9} {'ratio':>6} {'ours GF/s':>9}"
        f" {'max rel diff':>12}"
    )
    for n in (int(v) for v in args.sizes.split(",")):
        g = np.random.default_rng(n)
        b = g.normal(size=(n, n))
        a = b @ b.T / n + np.eye(n)
        a = 0.5 * (a + a.T)
        u_ours, info = _linalg.cholesky(a)
        assert info == 0
        u_lapack = sl.cholesky(a, lower=False)
        inv_ours, info = _linalg.factor_inverse(u_ours)
        assert info == 0
        inv_lapack = _lapack_inverse(u_lapack)
        rows = [
            (
                "factor",
                _best(_linalg.cholesky, a, args.calls, args.repeat),
                _best(_lapack_factor, a, args.calls, args.repeat),
                n**3 / 3,
                np.abs(u_ours - u_lapack).max() / np.abs(u_lapack).max(),
            ),
            (
                "inverse",
                _best(_linalg.factor_inverse, u_ours, args.calls, args.repeat),
                _best(_lapack_inverse, u_lapack, args.calls, args.repeat),
                2 * n**3 / 3,
                np.abs(inv_ours - inv_lapack).max() / np.abs(inv_lapack).max(),
            ),
        ]
        for step, ours, theirs, flops, diff in rows:
            print(
                f"{n:>4} {step:>8} {1e3 * ours:8.3f} {1e3 * theirs:9.3f} {ours / theirs:5.2f}x"
                f" {flops / ours / 1e9:9.1f} {diff:12.1e}"
            )


if __name__ == "__main__":
    main()
