"""Trials per second of the fig10a preset: 1 worker, 2 workers, a Dask LocalCluster.

    python benchmarks/experiments.py [--trials 40]

The three CSVs are checked byte-identical before the speeds are printed.
"""

from __future__ import annotations

import argparse
import time

from polyform_gui.core import experiments as ex


def _run(exp: ex.Experiment, spec: str | None, workers: int) -> tuple[float, str]:
    executor, close = ex.make_executor(spec, workers)
    try:
        # Workers are started and have imported the pipeline before the clock starts, so
        # the rates compare running trials, not starting processes (a one-off second or two).
        for fut in [executor.submit(ex.warm_up) for _ in range(4 * workers)]:
            fut.result()
        start = time.perf_counter()
        rows = [r for prog in ex.run_experiment(exp, executor) for r in prog.rows]
        elapsed = time.perf_counter() - start
    finally:
        close()
    return exp.size / elapsed, ex.rows_to_csv(exp, rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=40)
    args = ap.parse_args()
    exp = ex.make_experiment(ex.PRESETS["fig10a"], trials=args.trials, seed=1)
    one, csv1 = _run(exp, None, 1)
    two, csv2 = _run(exp, "process", 2)
    assert csv2 == csv1, "2 workers gave different rows"
    line = f"fig10a, {exp.size} trials: 1 worker {one:.1f} trials/s, 2 workers {two:.1f} trials/s"
    line += f" (speed-up {two / one:.2f}x)"
    try:
        dask, csv3 = _run(exp, "dask-local", 2)
    except ex.ExperimentError as err:
        print(line + f"; Dask skipped: {err}")
        return
    assert csv3 == csv1, "Dask gave different rows"
    print(line + f", Dask LocalCluster (2 workers) {dask:.1f} trials/s; CSVs byte-identical")


if __name__ == "__main__":
    main()
