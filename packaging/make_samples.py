"""Write the sample scenarios in ``resources/scenarios/``.

    python packaging/make_samples.py          # write the files, then check every one runs
    python packaging/make_samples.py --check  # only check the committed files

Every sample is made by the core's own functions and written with `scenario.save`, so the
files can be regenerated after a format change. The check simulates each sample with every
method and fails loudly when a sample stops doing what it is there to show.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from polyform_gui.core import scenario as sc
from polyform_gui.core.simulation import simulate

FOLDER = Path(__file__).resolve().parent.parent / "resources" / "scenarios"

# random_scenario seeds, chosen so that every method's run succeeds (checked below).
SEVEN_SEED = 4
CROWDED_SEED = 3
CROWDED_FOLLOWERS = 9
CROWDED_SPREAD = 120.0

# In the occlusion sample, follower 2 stands right behind follower 1 as the leader sees it.
OCCLUDED = 2


def paper_five() -> sc.Scenario:
    """The paper's five-follower case, placed by hand around a leader at the arena's centre.

    Written out here rather than taken from `scenario.default_scenario()`, so the sample
    stays put when the app's built-in scenario changes.
    """
    p, deg = sc.Pose, math.radians
    return sc.validate(
        sc.Scenario(
            leader=p(250.0, 250.0, 0.0),
            followers=(
                p(170.0, 330.0, deg(-30.0)),
                p(340.0, 310.0, deg(-160.0)),
                p(320.0, 160.0, deg(95.0)),
                p(190.0, 180.0, deg(45.0)),
                p(260.0, 355.0, deg(-100.0)),
            ),
            name="Paper: five followers",
        )
    )


def paper_seven() -> sc.Scenario:
    """Seven followers at random around a leader in a 200-unit square (the paper's Fig. 9)."""
    s = sc.random_scenario(7, 200.0, np.random.default_rng(SEVEN_SEED))
    return replace(s, name="Paper: seven followers")


def occlusion() -> sc.Scenario:
    """A follower the leader cannot see, placed through another follower's scan."""
    p = sc.Pose
    return sc.validate(
        sc.Scenario(
            leader=p(250.0, 250.0, 0.0),
            followers=(
                p(300.0, 250.0, math.radians(90.0)),  # the screen
                p(355.0, 250.0, math.radians(180.0)),  # hidden behind follower 1
                p(320.0, 330.0, math.radians(-60.0)),
                p(190.0, 300.0, math.radians(20.0)),
                p(200.0, 180.0, math.radians(60.0)),
            ),
            name="Occlusion: follower 2 hidden behind follower 1",
        )
    )


def crowded() -> sc.Scenario:
    """Nine followers packed in a 120-unit square: waits under supervision (Step 4)."""
    rng = np.random.default_rng(CROWDED_SEED)
    s = sc.random_scenario(CROWDED_FOLLOWERS, CROWDED_SPREAD, rng)
    return replace(s, name="Crowded: nine followers in a 120-unit square")


#: The ``points`` sample's vertices: a five-pointed arrow, relative to the leader.
ARROW = ((70.0, 0.0), (20.0, 50.0), (20.0, -50.0), (-40.0, 50.0), (-40.0, -50.0))


def shape(name: str) -> Callable[[], sc.Scenario]:
    """The paper's five followers forming ``name`` instead of the polygon."""

    def make() -> sc.Scenario:
        s = paper_five()
        spec = replace(s.formation, shape=name, points=ARROW if name == "points" else None)
        title = f"Shape: {name}" + (" (an arrow)" if name == "points" else "")
        return sc.validate(replace(s, formation=spec, name=title))

    make.__doc__ = f"The paper's five followers in the {name} shape."
    return make


def obstacles() -> sc.Scenario:
    """The paper's five followers spread wide, with two circles, a polygon and a segment
    standing between them and the formation: every route goes round something."""
    p, deg = sc.Pose, math.radians
    return sc.validate(
        sc.Scenario(
            leader=p(250.0, 250.0, 0.0),
            followers=(
                p(100.0, 400.0, deg(-45.0)),
                p(400.0, 410.0, deg(-135.0)),
                p(420.0, 110.0, deg(135.0)),
                p(90.0, 120.0, deg(30.0)),
                p(250.0, 445.0, deg(-90.0)),
            ),
            obstacles=(
                sc.CircleObstacle(165.0, 335.0, 20.0),
                sc.CircleObstacle(345.0, 165.0, 15.0),
                sc.PolygonObstacle(
                    ((320.0, 330.0), (370.0, 340.0), (355.0, 380.0), (315.0, 365.0))
                ),
                sc.SegmentObstacle((120.0, 190.0), (185.0, 140.0)),
            ),
            name="Obstacles: two circles, a polygon and a segment",
        )
    )


SHAPE_SAMPLES = ("circle", "line", "column", "wedge", "grid", "points")

SAMPLES: dict[str, Callable[[], sc.Scenario]] = {
    "paper-five-followers.json": paper_five,
    "paper-seven-followers.json": paper_seven,
    "occlusion.json": occlusion,
    "crowded.json": crowded,
    "obstacles.json": obstacles,
    **{f"shape-{name}.json": shape(name) for name in SHAPE_SAMPLES},
}


def check(path: Path) -> list[str]:
    """What is wrong with the sample at ``path`` (empty when nothing is)."""
    s = sc.load(path)
    problems = []
    for method in sc.METHODS:
        run = simulate(s, method)
        if not run.metrics.success:
            problems.append(f"{path.name}: {method} failed: {run.metrics.failure}")
        print(
            f"  {path.name:28} {method:17} success={run.metrics.success} "
            f"localised={run.localization.n_localised}/{s.n_followers} waits={run.metrics.waits}"
        )
        if path.name == "occlusion.json":
            est = run.localization.estimates[OCCLUDED - 1]
            if est is None or est.how != "relay":
                problems.append(f"{path.name}: follower {OCCLUDED} is not placed by relay")
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--check", action="store_true", help="only check the existing files")
    args = parser.parse_args(argv)
    FOLDER.mkdir(parents=True, exist_ok=True)
    if not args.check:
        for name, make in SAMPLES.items():
            sc.save(make(), FOLDER / name)
            # save() writes through mkstemp, which leaves the file private (0600).
            (FOLDER / name).chmod(0o644)
            print(f"wrote {name}")
    problems = []
    for name in SAMPLES:
        problems += check(FOLDER / name)
    for line in problems:
        print(line, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
