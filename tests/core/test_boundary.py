"""The input boundary: TOML and YAML read like JSON, the limits, the one LIDAR check,
formation.fit, and trials that cannot be set up."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from polyform_gui.core import experiments as ex
from polyform_gui.core import scenario as sc
from polyform_gui.core.formation import FormationError, formation_goals
from polyform_gui.core.lidar import LidarSpec, lidar_problem


@pytest.mark.parametrize("suffix", [".json", ".toml", ".yaml", ".yml"])
def test_every_format_round_trips_exactly(tmp_path, suffix) -> None:
    s = sc.random_scenario(6, 150.0, np.random.default_rng(3))
    s = dataclasses.replace(s, formation=sc.FormationSpec(radius=80.0, centre=(250.0, 240.0)))
    p = tmp_path / f"s{suffix}"
    sc.save(s, p)
    assert sc.load(p) == s


def test_the_three_formats_give_the_same_message(tmp_path) -> None:
    s = sc.default_scenario()
    messages = set()
    for suffix, old, new in (
        (".json", '"step_deg": 1.0', '"step_deg": 7.0'),
        (".toml", "step_deg = 1.0", "step_deg = 7.0"),
        (".yaml", "step_deg: 1.0", "step_deg: 7.0"),
    ):
        p = tmp_path / f"s{suffix}"
        p.write_text(sc.dumps(s, sc.format_of(p)).replace(old, new))
        with pytest.raises(sc.ScenarioError) as err:
            sc.load(p)
        messages.add(str(err.value).removeprefix(str(p)))
    assert messages == {": lidar.step_deg: must divide 360 degrees (got 7.0)"}


def test_lidar_is_checked_in_one_place_with_one_message() -> None:
    spec = LidarSpec(step_deg=7.0)
    with pytest.raises(sc.ScenarioError) as direct:
        spec.validate()
    with pytest.raises(sc.ScenarioError) as via_scenario:
        sc.validate(dataclasses.replace(sc.default_scenario(), lidar=spec))
    assert str(direct.value) == str(via_scenario.value)
    assert lidar_problem(spec) == ("step_deg", 7.0, "must divide 360 degrees")
    assert lidar_problem(LidarSpec()) is None


def test_the_tick_limit_is_time_limit_over_dt() -> None:
    m = sc.MotionSpec(time_limit=100.0, dt=100.0 / sc.MAX_TICKS)
    sc.validate(dataclasses.replace(sc.default_scenario(), motion=m))  # exactly at the limit
    m = sc.MotionSpec(time_limit=100.0, dt=100.0 / (sc.MAX_TICKS + 10))
    with pytest.raises(sc.ScenarioError, match="motion.dt: gives 1e\\+05 ticks"):
        sc.validate(dataclasses.replace(sc.default_scenario(), motion=m))


def test_bools_and_numpy_values_in_code_are_typed_exactly() -> None:
    s = sc.default_scenario()
    with pytest.raises(sc.ScenarioError, match="arena.width: must be a number"):
        sc.validate(dataclasses.replace(s, arena=sc.Arena(width=True)))
    # numpy floats are numbers (what random layouts and the GUI's spin boxes give)
    sc.validate(dataclasses.replace(s, arena=sc.Arena(width=np.float64(500.0))))


def test_random_layout_in_a_wider_arena_is_drawn_there() -> None:
    base = sc.apply_overrides(sc.default_scenario(), {"arena.width": "3000"}, robots=False)
    s = sc.random_scenario(20, 2000.0, np.random.default_rng(1), base=base)
    xs = [p.x for p in s.robots]
    assert max(xs) - min(xs) > 500  # beyond the default arena's width


def test_a_square_cut_by_the_arena_blames_the_arena() -> None:
    with pytest.raises(sc.ScenarioError, match=r"^arena: \(the spread 5000 is cut"):
        sc.random_scenario(300, 5000.0, np.random.default_rng(0))


def _edge_scenario(fit: str) -> sc.Scenario:
    # The leader near the left wall: a radius-60 polygon around it leaves the arena.
    s = sc.default_scenario()
    followers = tuple(sc.Pose(100.0 + 40 * k, 400.0) for k in range(5))
    return dataclasses.replace(
        s, leader=sc.Pose(30.0, 250.0), followers=followers, formation=sc.FormationSpec(fit=fit)
    )


def test_fit_refuse_is_the_default_and_names_the_option() -> None:
    with pytest.raises(FormationError, match='formation.fit = "shift"'):
        formation_goals(_edge_scenario("refuse"))


def test_fit_shift_moves_the_polygon_just_inside() -> None:
    s = _edge_scenario("shift")
    goals = formation_goals(s)
    r = s.robot.radius
    assert goals[:, 0].min() == pytest.approx(r)  # touching the wall's limit, no further
    # The same polygon, translated: the side lengths are the regular polygon's.
    sides = np.hypot(*(goals - np.roll(goals, 1, axis=0)).T)
    assert sides == pytest.approx(np.full(5, 2 * 60.0 * math.sin(math.pi / 5)))


def test_a_trial_that_cannot_be_set_up_is_a_failed_row() -> None:
    # A spread filling the arena puts leaders near the walls: some formations leave it.
    exp = ex.make_experiment(
        {"robots": [10], "spread": [480.0], "solver": ["exact"]}, trials=6, seed=3
    )
    rows = [ex.run_trial(exp.base, c, t, exp.seed) for c, t in exp.row_keys()]
    failed = [r for r in rows if r["failure"].startswith("cannot set up")]
    assert failed, "expected at least one trial whose formation leaves the arena"
    for r in failed:
        assert r["success"] is False and "leaves the arena" in r["failure"]
        assert r["efficiency"] == 0.0 and r["completion_time"] is None
    csv_text = ex.rows_to_csv(exp, rows)
    assert len(csv_text.splitlines()) == 7


def test_a_lost_worker_is_retried() -> None:
    from concurrent.futures import Future

    from distributed.scheduler import KilledWorker

    class LosesTheFirstTask(ex.InlineExecutor):
        lost = 0

        def submit(self, fn, /, *args, **kwargs):
            if self.lost == 0:
                self.lost += 1
                fut: Future = Future()
                fut.set_exception(KilledWorker("task", "tcp://worker", None))
                return fut
            return super().submit(fn, *args, **kwargs)

    exp = ex.make_experiment({"robots": [2], "method": ["greedy"]}, trials=2, seed=1)
    executor = LosesTheFirstTask()
    rows = [r for p in ex.run_experiment(exp, executor, batch_size=1) for r in p.rows]
    assert executor.lost == 1 and sorted(r["trial"] for r in rows) == [0, 1]


def test_a_trial_error_is_not_retried() -> None:
    assert not ex.lost_worker(ZeroDivisionError())


def test_a_scenario_error_survives_pickling_whole() -> None:
    # A worker process's refusal reaches the parent through pickle; ValueError's own
    # reduce passes only the message, which ScenarioError's constructor cannot take.
    import pickle

    from polyform_gui.core.errors import ScenarioError

    with pytest.raises(ScenarioError) as caught:
        sc.validate(dataclasses.replace(sc.Scenario(), followers=()))
    back = pickle.loads(pickle.dumps(caught.value))
    assert type(back) is ScenarioError
    assert (back.path, back.value, back.reason) == ("followers", [], "needs at least 1 follower")
    assert str(back) == "followers: needs at least 1 follower (got [])"
    named = ScenarioError("lidar.step_deg", 7.0, "must divide 360 degrees", file="s.json")
    assert str(pickle.loads(pickle.dumps(named))) == str(named)
