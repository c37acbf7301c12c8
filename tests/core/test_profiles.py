"""Profiles: plain tables of field values, applied like --set, shown in docs/profiles.md."""

from __future__ import annotations

from pathlib import Path

from polyform_gui.core import profiles as P
from polyform_gui.core import scenario as S
from polyform_gui.core.experiments import make_experiment, trial_scenario

PAGE = Path(__file__).resolve().parents[2] / "docs" / "profiles.md"


def _get(s: object, dotted: str) -> object:
    for key in dotted.split("."):
        s = getattr(s, key)
    return s


def test_profiles_own_the_same_fields_and_polyform_is_the_default() -> None:
    fields = [set(p.fields) for p in P.PROFILES.values()]
    assert all(f == fields[0] for f in fields)
    base = S.Scenario()
    for dotted, value in P.PROFILES["polyform"].fields.items():
        assert _get(base, dotted) == value
    assert base.profile == P.DEFAULT


def test_apply_profile_sets_every_field_and_switches_back() -> None:
    s = S.apply_overrides(S.default_scenario(), {"lidar.noise_frac": 0.05, "estimator": "paper"})
    paper = S.apply_profile(s, "paper")
    assert (paper.profile, paper.estimator, paper.lidar.noise_frac) == ("paper", "paper", 0.0)
    back = S.apply_profile(paper, "polyform")
    assert (back.estimator, back.lidar.noise_frac) == ("fit", 0.01)
    assert back.followers == s.followers and back.lidar.step_deg == s.lidar.step_deg
    # A saved profile scenario loads back the same.
    assert S.loads(S.dumps(paper)) == paper


def test_profile_can_be_swept_and_trials_keep_it() -> None:
    exp = make_experiment({"robots": [3], "profile": ["polyform", "paper"]}, trials=1)
    configs = exp.configurations()
    s, _ = trial_scenario(exp.base, configs[1], 0, exp.seed)
    assert (s.profile, s.estimator, s.lidar.noise_frac) == ("paper", "paper", 0.0)
    base = S.apply_profile(S.default_scenario(), "paper")
    exp = make_experiment({"robots": [3]}, trials=1, base=base)
    s, _ = trial_scenario(exp.base, exp.configurations()[0], 0, exp.seed)
    assert s.estimator == "paper" and s.lidar.noise_frac == 0.0


def test_settings_line_names_what_the_tables_need() -> None:
    line = P.settings_line("paper")
    for word in ("`paper`", "estimator paper", "range noise 0.0", "goal tolerance 2.0", "guidance"):
        assert word in line
    assert "estimator swept" in P.settings_line("paper", ["robots", "estimator"])


def test_the_manual_shows_the_profile_table() -> None:
    assert P.markdown_table() in PAGE.read_text(encoding="utf-8")
