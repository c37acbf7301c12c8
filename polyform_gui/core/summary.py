"""Summaries of an experiment's rows: per-group intervals and paired method comparisons.

`group_summary` gives, per group of configuration values: the trials, the success rate
with its Wilson 95 % interval, the completion time of the successful trials with its
Student-t 95 % interval, efficiency and total path length (all trials, failures count
0 efficiency) with theirs, and the failed runs by class (`failure_class`: collision,
deadlock, timeout, localisation, arrival, setup, other). `paired_comparisons` compares
every two methods on the same layouts (rows of one configuration apart from the method,
and the same trial): McNemar's test on success, and the paired t and Wilcoxon
signed-rank tests on the completion time of the layouts both solved. Both are what
``polyform summary`` prints and what the Experiments window and ``polyform figure``
show; the statistics live in `stats`.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from .stats import mcnemar, paired_difference, t_interval, wilson_interval

Row = dict[str, Any]

NEEDED = ("trial", "success", "completion_time", "efficiency", "total_path_length")

#: CSV columns of `group_summary` after the grouping columns (success in percent).
GROUP_COLUMNS = (
    "trials",
    "successes",
    "success_pct",
    "success_low",
    "success_high",
    "completion_n",
    "completion_time_mean",
    "completion_time_low",
    "completion_time_high",
    "efficiency_mean",
    "efficiency_low",
    "efficiency_high",
    "total_path_mean",
    "total_path_low",
    "total_path_high",
    "fail_collision",
    "fail_deadlock",
    "fail_timeout",
    "fail_localisation",
    "fail_arrival",
    "fail_setup",
    "fail_other",
)

#: The classes of a failed run, in the order `failure_class` tries them: the first whose
#: words are in the row's ``failure`` text is the run's class.
FAILURE_CLASSES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("collision", ("collision", "obstacle contact")),
    ("deadlock", ("deadlock at",)),
    ("timeout", ("time limit",)),
    ("localisation", ("was not localised", "believed within tolerance")),
    ("arrival", ("did not arrive",)),
    ("setup", ("cannot set up",)),
)


def failure_class(row: Row) -> str:
    """Why a row failed, in one word: "" for a success; collision (robots touched, or a
    robot and an obstacle), deadlock (nobody could move and no resolution was left),
    timeout (the time limit), localisation (a follower never localised, or believed
    arrived where it was not), arrival (a follower that did not arrive for another
    reason), setup (the trial could not be set up), else other (a method's own error).
    A run with several reasons is counted once, by the first class of `FAILURE_CLASSES`
    it has."""
    if row["success"] is True:
        return ""
    text = str(row.get("failure") or "")
    for name, words in FAILURE_CLASSES:
        if any(w in text for w in words):
            return name
    return "other"


#: CSV columns of `paired_comparisons` after the grouping columns.
PAIRED_COLUMNS = (
    "method_a",
    "method_b",
    "pairs",
    "a_only",
    "b_only",
    "mcnemar_p",
    "time_pairs",
    "time_diff_mean",
    "time_diff_low",
    "time_diff_high",
    "paired_t_p",
    "wilcoxon_p",
)


def parse_csv(text: str) -> tuple[list[str], list[Row]]:
    """An experiment CSV's columns and rows, typed by `polyform_gui.core.results.parse`
    (the one reader): booleans, numbers (empty = nan), text (an empty ``failure`` is "")."""
    from .results import ResultsError, parse

    try:
        header = next(csv.reader(io.StringIO(text[: text.find("\n") + 1 or None])), [])
    except csv.Error:
        header = []  # parse says what is wrong with it
    missing = [c for c in NEEDED if c not in header]
    if missing:
        raise ResultsError(f"not an experiment CSV: missing column(s) {', '.join(missing)}")
    parsed = parse(text)
    cols = list(parsed.columns)
    rows = [{k: math.nan if v is None else v for k, v in r.items()} for r in parsed.rows]
    if not rows:
        raise ResultsError("the CSV has no rows")
    return cols, rows


def config_columns(columns: Sequence[str]) -> list[str]:
    """The configuration columns: those before ``trial``."""
    return list(columns[: list(columns).index("trial")])


def _groups(rows: Iterable[Row], by: Sequence[str]) -> dict[tuple[Any, ...], list[Row]]:
    out: dict[tuple[Any, ...], list[Row]] = {}  # first-appearance order: the CSV's grid order
    for r in rows:
        out.setdefault(tuple(r[b] for b in by), []).append(r)
    return out


def _values(rs: Sequence[Row], name: str) -> np.ndarray:
    return np.array([np.nan if r[name] is None else r[name] for r in rs], dtype=float)


def group_summary(
    rows: Sequence[Row], by: Sequence[str], confidence: float = 0.95
) -> list[dict[str, Any]]:
    """One dict per group of ``by`` values, with the columns of `GROUP_COLUMNS`."""
    out = []
    for key, rs in _groups(rows, by).items():
        ok = [r for r in rs if r["success"] is True]
        lo, hi = wilson_interval(len(ok), len(rs), confidence)
        t_mean, t_lo, t_hi = t_interval(_values(ok, "completion_time"), confidence)
        e_mean, e_lo, e_hi = t_interval(_values(rs, "efficiency"), confidence)
        p_mean, p_lo, p_hi = t_interval(_values(rs, "total_path_length"), confidence)
        classes = [failure_class(r) for r in rs]
        out.append(
            {
                **dict(zip(by, key)),
                "trials": len(rs),
                "successes": len(ok),
                "success_pct": 100.0 * len(ok) / len(rs),
                "success_low": 100.0 * lo,
                "success_high": 100.0 * hi,
                "completion_n": int(np.isfinite(_values(ok, "completion_time")).sum()),
                "completion_time_mean": t_mean,
                "completion_time_low": t_lo,
                "completion_time_high": t_hi,
                "efficiency_mean": e_mean,
                "efficiency_low": e_lo,
                "efficiency_high": e_hi,
                "total_path_mean": p_mean,
                "total_path_low": p_lo,
                "total_path_high": p_hi,
                **{
                    f"fail_{name}": classes.count(name)
                    for name in (*(c for c, _ in FAILURE_CLASSES), "other")
                },
            }
        )
    return out


def paired_comparisons(
    rows: Sequence[Row], by: Sequence[str], config: Sequence[str], confidence: float = 0.95
) -> list[dict[str, Any]]:
    """Every two methods compared on the same layouts, per group of ``by`` (less method).

    A pair is two rows that agree on every configuration column in ``config`` except
    ``method``, and on ``trial``. Time differences are a - b over the pairs where both
    succeeded (negative: a is faster).
    """
    if "method" not in config:
        return []
    by = [b for b in by if b != "method"]
    others = [c for c in config if c != "method"]
    out = []
    for key, rs in _groups(rows, by).items():
        methods = list(dict.fromkeys(str(r["method"]) for r in rs))
        runs: dict[str, dict[tuple[Any, ...], Row]] = {m: {} for m in methods}
        for r in rs:
            runs[str(r["method"])][(*(r[c] for c in others), r["trial"])] = r
        for i, a in enumerate(methods):
            for b in methods[i + 1 :]:
                common = [k for k in runs[a] if k in runs[b]]
                ra, rb = [runs[a][k] for k in common], [runs[b][k] for k in common]
                sa = [r["success"] is True for r in ra]
                sb = [r["success"] is True for r in rb]
                mc = mcnemar(sa, sb)
                ta = np.where(sa, _values(ra, "completion_time"), np.nan)
                tb = np.where(sb, _values(rb, "completion_time"), np.nan)
                diff = paired_difference(ta, tb, confidence)
                out.append(
                    {
                        **dict(zip(by, key)),
                        "method_a": a,
                        "method_b": b,
                        "pairs": mc.pairs,
                        "a_only": mc.a_only,
                        "b_only": mc.b_only,
                        "mcnemar_p": mc.p_value,
                        "time_pairs": diff.pairs,
                        "time_diff_mean": diff.mean,
                        "time_diff_low": diff.low,
                        "time_diff_high": diff.high,
                        "paired_t_p": diff.t_p_value,
                        "wilcoxon_p": diff.wilcoxon_p_value,
                    }
                )
    return out


# --------------------------------------------------------------------------- formatting


def _num(v: Any, digits: int) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return f"{v:.{digits}f}" if math.isfinite(v) else "-"
    return str(v)


def _interval(mean: float, low: float, high: float, digits: int) -> str:
    if not math.isfinite(mean):
        return "-"
    if not (math.isfinite(low) and math.isfinite(high)):
        return _num(mean, digits)
    return f"{mean:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def p_text(p: float) -> str:
    """A p-value for a table: three significant digits, '<0.001' below."""
    if not math.isfinite(p):
        return "-"
    return "<0.001" if p < 0.001 else f"{p:.3g}"


def _value_text(v: Any) -> str:
    if isinstance(v, float) and math.isfinite(v) and v == int(v):
        return f"{v:g}"
    return _num(v, 3) if isinstance(v, float) else str(v)


def group_table(groups: Sequence[Mapping[str, Any]], by: Sequence[str]) -> list[list[str]]:
    """Header and rows of the per-group table, intervals in brackets."""
    head = [
        *by,
        "trials",
        "success % [95 % CI]",
        "completion time s [95 % CI]",
        "efficiency % [95 % CI]",
        "total path [95 % CI]",
        "failures",
    ]
    body = []
    for g in groups:
        names = (*(c for c, _ in FAILURE_CLASSES), "other")
        fails = ", ".join(f"{n} {g[f'fail_{n}']}" for n in names if g.get(f"fail_{n}"))
        body.append(
            [
                *(_value_text(g[b]) for b in by),
                str(g["trials"]),
                _interval(g["success_pct"], g["success_low"], g["success_high"], 1),
                _interval(
                    g["completion_time_mean"],
                    g["completion_time_low"],
                    g["completion_time_high"],
                    2,
                ),
                _interval(g["efficiency_mean"], g["efficiency_low"], g["efficiency_high"], 1),
                _interval(g["total_path_mean"], g["total_path_low"], g["total_path_high"], 0),
                fails or "-",
            ]
        )
    return [head, *body]


def paired_table(pairs: Sequence[Mapping[str, Any]], by: Sequence[str]) -> list[list[str]]:
    """Header and rows of the paired-comparison table."""
    by = [b for b in by if b != "method"]
    head = [
        *by,
        "a vs b",
        "pairs",
        "only a / only b succeeded",
        "McNemar p",
        "time a - b s [95 % CI]",
        "paired t p",
        "Wilcoxon p",
    ]
    body = []
    for p in pairs:
        body.append(
            [
                *(_value_text(p[b]) for b in by),
                f"{p['method_a']} vs {p['method_b']}",
                str(p["pairs"]),
                f"{p['a_only']} / {p['b_only']}",
                p_text(p["mcnemar_p"]),
                _interval(p["time_diff_mean"], p["time_diff_low"], p["time_diff_high"], 2),
                p_text(p["paired_t_p"]),
                p_text(p["wilcoxon_p"]),
            ]
        )
    return [head, *body]


def as_text(table: Sequence[Sequence[str]]) -> str:
    """Columns padded to their widest cell; text left, numbers right."""
    widths = [max(len(r[i]) for r in table) for i in range(len(table[0]))]
    lines = []
    for n, r in enumerate(table):
        cells = []
        for i, c in enumerate(r):
            numeric = n > 0 and (c[:1].isdigit() or c[:1] in "-<")
            cells.append(c.rjust(widths[i]) if numeric else c.ljust(widths[i]))
        lines.append("  ".join(cells).rstrip())
    return "\n".join(lines) + "\n"


def as_markdown(table: Sequence[Sequence[str]]) -> str:
    """A table (header row first) as a GitHub-flavoured Markdown table."""
    head, *body = table
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines) + "\n"


def as_csv(records: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """Records as CSV; floats in shortest round-trip form, nan as an empty cell."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for rec in records:
        cells = []
        for c in columns:
            v = rec.get(c)
            if isinstance(v, bool):
                cells.append("true" if v else "false")
            elif isinstance(v, float):
                cells.append(repr(v) if math.isfinite(v) else "")
            else:
                cells.append("" if v is None else str(v))
        w.writerow(cells)
    return buf.getvalue()
