"""Scenario files written as TOML by tomli-w read back to the same scenario."""

from __future__ import annotations

import tomllib

import pytest

from polyform_gui import api
from polyform_gui.core import scenario as sc


def _without_none(node):
    if isinstance(node, dict):
        return {k: _without_none(v) for k, v in node.items() if v is not None}
    if isinstance(node, list):
        return [_without_none(v) for v in node]
    return node


def _cases() -> list[sc.Scenario]:
    out = [api.sample(p.stem) for _, p in api.sample_scenarios()]
    out.append(api.random_scenario(30, spread=300, seed=9))
    weird = 'quote " backslash \\ tab \t unicode é ✓ """'
    out.append(
        api.make_scenario(
            (250.0, 250.0, -0.0),
            [(1e-300 + 100.0, 200.5, 3.141592653589793), (300.0, 200.0, -2.5)],
            name=weird,
            seed=2**63 - 1,
            **{"formation.radius": 60.0, "formation.centre": [240.0, 255.5]},
        )
    )
    return out


@pytest.mark.parametrize("s", _cases(), ids=lambda s: s.name[:20] or "unnamed")
def test_toml_round_trips(s, tmp_path) -> None:
    text = sc.dumps(s, "toml")
    # what a TOML parser reads is the scenario's JSON form, less its None fields
    assert tomllib.loads(text) == _without_none(sc.to_dict(s))
    assert sc.loads(text, "toml") == s
    path = tmp_path / "s.toml"
    api.save_scenario(s, path)
    assert api.load_scenario(path) == s and path.read_text(encoding="utf-8") == text


def test_toml_has_tables_per_part() -> None:
    text = sc.dumps(api.sample("obstacles"), "toml")
    assert "\n[lidar]\n" in text and "\n[robot.odometry_noise]\n" in text
    assert 'format = "polyform-scenario"' in text.splitlines()[0]
