"""Communication (the paper's Wi-Fi, `scenario.CommsSpec`): success, completion time and
deadlocks as the link's delay and loss grow.

Run: ``python benchmarks/comms.py [trials] [--profile polyform|paper] [--workers N]``
(default 40 trials, the polyform profile, 2 workers). Each trial is a Fig. 10 layout
(``polyform experiment``'s trial seeds, experiment seed 1): 7 followers in the random
square of side 150, least power, the same layouts for every (delay, loss) cell. Delays
0, 0.1, 0.2 and 0.5 s, losses 0, 10 and 30 %. Prints one row per cell: successes,
the mean completion time of the successful trials, and the failed trials by class
(`summary.failure_class`: deadlocks, collisions, localisation ...).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from polyform_gui.core import scenario as sc  # noqa: E402
from polyform_gui.core.experiments import trial_scenario  # noqa: E402
from polyform_gui.core.simulation import simulate  # noqa: E402
from polyform_gui.core.summary import failure_class  # noqa: E402

DELAYS = (0.0, 0.1, 0.2, 0.5)
LOSSES = (0.0, 0.1, 0.3)
CONFIG = (("robots", 7), ("spread", 150.0), ("method", "least-power"))
SEED = 1


def one(job: tuple[str, float, float, int]) -> tuple[bool, float, str]:
    profile, delay, loss, trial = job
    base = sc.apply_profile(sc.default_scenario(), profile)
    base = sc.apply_overrides(base, {"comms.delay_s": delay, "comms.loss": loss})
    s, _ = trial_scenario(base, CONFIG, trial, SEED)
    m = simulate(s).metrics
    row = {"success": m.success, "failure": m.failure}
    return m.success, m.completion_time, failure_class(row)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trials", nargs="?", type=int, default=40)
    ap.add_argument("--profile", default="polyform", choices=("polyform", "paper"))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    jobs = [(args.profile, d, p, k) for d in DELAYS for p in LOSSES for k in range(args.trials)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(one, jobs, chunksize=4))
    print(
        f"profile {args.profile}, 7 followers, spread 150, least power, {args.trials} trials"
        f" a cell ({time.perf_counter() - t0:.0f} s)"
    )
    print("| delay s | loss % | success | mean time s | deadlocks | collisions | other failures |")
    print("|---|---|---|---|---|---|---|")
    i = 0
    for d in DELAYS:
        for p in LOSSES:
            cell = results[i : i + args.trials]
            i += args.trials
            ok = [t for s, t, _ in cell if s]
            classes = Counter(c for s, _, c in cell if not s)
            rest = ", ".join(
                f"{k} {v}" for k, v in sorted(classes.items()) if k not in ("deadlock", "collision")
            )
            mean = f"{sum(ok) / len(ok):.2f}" if ok else "-"
            print(
                f"| {d:g} | {100 * p:g} | {len(ok)}/{len(cell)} | {mean} | "
                f"{classes['deadlock']} | {classes['collision']} | {rest or '-'} |"
            )


if __name__ == "__main__":
    main()
