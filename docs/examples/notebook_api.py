"""The notebook API in one script: python docs/examples/notebook_api.py [OUTPUT_FOLDER]

Loads a bundled sample, builds and randomises scenarios, simulates them, draws a run,
sweeps two methods over seeded trials, writes the CSV and reads it back as a DataFrame,
and draws the publication figure; matplotlib only, no Qt. The test suite runs this file
(tests/test_api.py) and so does the wheel test, from an installed wheel outside the
repository.
"""

from __future__ import annotations

import sys
from pathlib import Path

from polyform_gui import api

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)

# Scenarios: a bundled sample, one made from poses, one drawn at random.
occlusion = api.sample("occlusion")
triangle = api.make_scenario(
    (250, 250), [(200, 200), (310, 210, 1.57), (250, 320)], **{"lidar.step_deg": 2}
)
crowd = api.random_scenario(6, spread=150, seed=4)
api.save_scenario(crowd, out / "crowd.json")
assert api.load_scenario(out / "crowd.json") == crowd

# One run; its tables as DataFrames.
run = api.simulate(triangle, method="minimum-time")
print(run)  # one line: method, followers, outcome, completion time
frames = run.to_frames()
traj = frames["trajectory"]
print(f"triangle: success={run.metrics.success}, {len(traj)} trajectory rows")
print(frames["followers"][["robot", "goal_index", "path_length", "arrival_time"]])
assert (traj.t == 0.95).any()  # times are exact ticks of motion.dt
api.plot_run(run, time=1.0).figure.savefig(out / "triangle.png", dpi=100)

# A sweep of two methods on the same layouts, written as the command line writes it
# (on one worker process per core; no main guard needed).
df = api.sweep(
    {"followers": [3, 4], "method": ["least-power", "minimum-time"]},
    trials=3,
    seed=1,
    progress=True,
    out=out / "sweep.csv",
)
print(df.groupby(["robots", "method"])["completion_time"].mean())
again = api.read_experiment(out / "sweep.csv")
assert again.equals(df) and again["failure"].dtype == "string"

# The figure of the sweep, for print.
api.plot_experiment(again, title="two methods").savefig(out / "sweep.pdf")
print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.pdf'}")
