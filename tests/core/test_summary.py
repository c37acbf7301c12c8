"""Per-group intervals and paired comparisons, recomputed by hand and with scipy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as st

from polyform_gui.core import summary as sm

Z = st.norm.ppf(0.975)


def _rows() -> list[dict]:
    # Two methods on the same 6 layouts (trials 0-5) at two spreads. Times by hand.
    out = []
    times = {
        ("a", 100.0): [5.0, 6.0, None, 7.0, 5.5, 6.5],
        ("b", 100.0): [6.0, 6.5, 7.0, None, None, 7.5],
        ("a", 200.0): [8.0, 8.5, 9.0, 9.5, 10.0, 7.5],
        ("b", 200.0): [9.0, 9.0, 9.5, 9.0, 11.0, 8.0],
    }
    for (m, spread), ts in times.items():
        for trial, t in enumerate(ts):
            out.append(
                {
                    "spread": spread,
                    "method": m,
                    "trial": trial,
                    "success": t is not None,
                    "completion_time": 20.0 if t is None else t,  # a failure's time is ignored
                    "efficiency": 0.0 if t is None else 50.0 / t,
                    "total_path_length": 100.0 + trial,
                }
            )
    return out


def test_group_intervals_by_hand() -> None:
    groups = sm.group_summary(_rows(), ["spread", "method"])
    assert [(g["spread"], g["method"]) for g in groups] == [
        (100.0, "a"),
        (100.0, "b"),
        (200.0, "a"),
        (200.0, "b"),
    ]
    g = groups[0]  # 5 of 6 succeeded: times 5, 6, 7, 5.5, 6.5
    p, n = 5 / 6, 6
    centre = (p + Z**2 / (2 * n)) / (1 + Z**2 / n)
    half = Z / (1 + Z**2 / n) * math.sqrt(p * (1 - p) / n + Z**2 / (4 * n * n))
    assert g["success_pct"] == pytest.approx(100 * p)
    assert g["success_low"] == pytest.approx(100 * (centre - half))
    assert g["success_high"] == pytest.approx(100 * (centre + half))
    t = np.array([5.0, 6.0, 7.0, 5.5, 6.5])
    h = st.t.ppf(0.975, 4) * t.std(ddof=1) / math.sqrt(5)
    assert g["completion_n"] == 5
    assert g["completion_time_mean"] == pytest.approx(6.0)
    assert (g["completion_time_low"], g["completion_time_high"]) == pytest.approx((6 - h, 6 + h))
    assert g["total_path_mean"] == pytest.approx(102.5)


def test_pairs_by_hand() -> None:
    pairs = sm.paired_comparisons(_rows(), ["spread", "method"], ["spread", "method"])
    assert [(p["spread"], p["method_a"], p["method_b"]) for p in pairs] == [
        (100.0, "a", "b"),
        (200.0, "a", "b"),
    ]
    p = pairs[0]
    # Spread 100: a alone solved trials 3 and 4, b alone trial 2: 2 vs 1 discordant.
    assert (p["pairs"], p["a_only"], p["b_only"]) == (6, 2, 1)
    assert p["mcnemar_p"] == pytest.approx(st.binomtest(2, 3, 0.5).pvalue)
    a, b = np.array([5.0, 6.0, 6.5]), np.array([6.0, 6.5, 7.5])  # trials 0, 1, 5
    assert p["time_pairs"] == 3
    assert p["time_diff_mean"] == pytest.approx(np.mean(a - b))
    assert p["paired_t_p"] == pytest.approx(st.ttest_rel(a, b).pvalue)
    assert p["wilcoxon_p"] == pytest.approx(st.wilcoxon(a - b).pvalue)
    q = pairs[1]
    a = np.array([8.0, 8.5, 9.0, 9.5, 10.0, 7.5])
    b = np.array([9.0, 9.0, 9.5, 9.0, 11.0, 8.0])
    assert q["mcnemar_p"] == 1.0 and q["time_pairs"] == 6
    assert q["paired_t_p"] == pytest.approx(st.ttest_rel(a, b).pvalue)
    d = a - b
    h = st.t.ppf(0.975, 5) * d.std(ddof=1) / math.sqrt(6)
    assert (q["time_diff_low"], q["time_diff_high"]) == pytest.approx((d.mean() - h, d.mean() + h))


def test_pairs_pooled_over_spreads_keep_layouts_apart() -> None:
    (p,) = sm.paired_comparisons(_rows(), ["method"], ["spread", "method"])
    # Trial 0 of spread 100 and trial 0 of spread 200 are different layouts: 12 pairs.
    assert p["pairs"] == 12 and p["time_pairs"] == 9


def test_csv_round_trip_and_formats() -> None:
    rows = _rows()
    groups = sm.group_summary(rows, ["method"])
    text = sm.as_csv(groups, ["method", *sm.GROUP_COLUMNS])
    assert text.splitlines()[0].startswith("method,trials,successes,success_pct,success_low")
    md = sm.as_markdown(sm.group_table(groups, ["method"]))
    assert md.splitlines()[1] == "|---|---|---|---|---|---|---|"
    assert "| a | 12 | " in md
    assert sm.p_text(0.0004) == "<0.001" and sm.p_text(0.0123) == "0.0123"


def test_parse_csv_refuses_what_is_not_an_experiment() -> None:
    with pytest.raises(ValueError, match="missing column"):
        sm.parse_csv("a,b\n1,2\n")
    with pytest.raises(ValueError, match="no rows"):
        sm.parse_csv("trial,success,completion_time,efficiency,total_path_length\n")


def test_failure_classes_per_group() -> None:
    # Failure texts as runs write them; each failed run is counted once, by its first
    # class in FAILURE_CLASSES' order (a deadlock that also left a follower unlocalised
    # is a deadlock; a collision beside a localisation failure is a collision).
    texts = [
        "",
        "deadlock at t = 17.60 s: F3, F4 cannot move without a contact; F3 did not arrive",
        "deadlock at t = 14.20 s: F1 cannot move without a contact; F3 was not localised",
        "F4 was not localised; 1 collision",
        "F2 was not localised",
        "F1 ended 2.31 from its vertex, believed within tolerance",
        "time limit of 120 s reached; F2 did not arrive (it ended 3.00 from its vertex)",
        "F2 did not arrive (it ended 9.00 from its vertex)",
        "cannot set up: followers: do not fit",
        "2 obstacle contacts",
        "plugin 'x' raised ValueError",
    ]
    rows = [{"method": "m", "success": s == "", "failure": s} for s in texts]
    for r in rows:
        r.update(trial=0, completion_time=1.0, efficiency=1.0, total_path_length=1.0)
    expect = [
        "", "deadlock", "deadlock", "collision", "localisation", "localisation", "timeout",
        "arrival", "setup", "collision", "other",
    ]  # fmt: skip
    assert [sm.failure_class(r) for r in rows] == expect
    (g,) = sm.group_summary(rows, ["method"])
    counts = {c: g[f"fail_{c}"] for c in ("collision", "deadlock", "timeout", "localisation")}
    assert counts == {"collision": 2, "deadlock": 2, "timeout": 1, "localisation": 2}
    assert g["fail_arrival"] == g["fail_setup"] == g["fail_other"] == 1
    assert sum(g[f"fail_{c}"] for c in ("collision", "deadlock", "timeout", "localisation",
               "arrival", "setup", "other")) == len(texts) - g["successes"]  # fmt: skip
    table = sm.group_table([g], ["method"])
    assert table[0][-1] == "failures"
    assert table[1][-1] == (
        "collision 2, deadlock 2, timeout 1, localisation 2, arrival 1, setup 1, other 1"
    )
