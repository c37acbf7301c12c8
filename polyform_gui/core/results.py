"""Experiment CSVs read back strictly, with their provenance (for ``figure``, ``--resume``,
``summary`` and anything else that reads results).

A sweep's CSV is plain CSV (one header line, one row per trial), so any CSV reader takes
it. Its provenance lives beside it in ``<csv>.provenance.json`` (`provenance_path`):

    {"format": "polyform-experiment", "version": 1, "program": "polyform 0.1.0",
     "seed": 1, "trials": 20, "grid": {"robots": [3, 4], "spread": [150.0], ...},
     "base_sha256": "<digest of the base scenario's JSON>", "rows": 40}

`read` checks the columns (the grid's fields, ``trial``, ``seed``, then every metric), the
type of every cell, and, when the provenance file is there, that the CSV's grid columns,
values and trials agree with it. Every refusal is one `ResultsError` line naming the file
and the line: ``grid.csv: line 7: success: must be true or false (got 'maybe')``.

This is the one reader of experiment CSVs: ``polyform summary`` and ``figure``
(`polyform_gui.core.summary.parse_csv`, `polyform_gui.figure.parse_rows`), the DataFrames
of `polyform_gui.api.read_experiment` (`polyform_gui.core.frames.experiment_frame`) and
``--resume`` all type their cells here, so they agree on every cell: an empty ``failure``
is the text ``""``, an empty number is missing (None here, NaN in a float column).
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import typing
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from .choices import ESTIMATORS, METHODS, SOLVERS
from .errors import ResultsError as ResultsError
from .errors import show
from .run import Metrics

PROVENANCE_FORMAT = "polyform-experiment"
PROVENANCE_VERSION = 1
PROVENANCE_SUFFIX = ".provenance.json"
KEY_COLUMNS = ("trial", "seed")
#: The result columns a plot needs (`polyform figure` takes CSVs with only these).
PLOT_COLUMNS = ("trial", "success", "completion_time", "efficiency")
METRIC_COLUMNS = tuple(f.name for f in fields(Metrics))
#: A results file larger than this is refused before it is read (about 2 million rows).
MAX_RESULTS_BYTES = 512 * 1024 * 1024

# Each metric column's type, from the Metrics dataclass (so new metrics are read right).
_HINTS = typing.get_type_hints(Metrics)
_BOOL = {name for name in METRIC_COLUMNS if _HINTS[name] is bool}
_TEXT = {name for name in METRIC_COLUMNS if _HINTS[name] is str}
INT_COLUMNS = _INT = {name for name in METRIC_COLUMNS if _HINTS[name] is int}
_NOT_NULL = _BOOL


def program_version() -> str:
    """``polyform X.Y.Z``, from the package's one version source."""
    try:
        from polyform_gui import __version__
    except ImportError:  # pragma: no cover - the core used without its package
        return "polyform unknown"
    return f"polyform {__version__}"


def provenance_path(csv_path: str | os.PathLike[str]) -> Path:
    """Where the provenance of ``csv_path`` lives: the same name plus ``.provenance.json``."""
    p = Path(csv_path)
    return p.with_name(p.name + PROVENANCE_SUFFIX)


def scenario_digest(scenario_dict: Mapping[str, Any]) -> str:
    """SHA-256 of a scenario's JSON form with sorted keys (the base scenario's identity)."""
    text = json.dumps(scenario_dict, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class Results:
    """A checked results file: its columns, typed rows and provenance (None if absent)."""

    source: str
    columns: tuple[str, ...]
    rows: list[dict[str, Any]]
    provenance: dict[str, Any] | None

    @property
    def config_columns(self) -> tuple[str, ...]:
        """The configuration columns: every column before ``trial``."""
        return self.columns[: self.columns.index("trial")]


def _err(source: str, line: int | None, text: str) -> ResultsError:
    where = f"{source}: " if source else ""
    at = f"line {line}: " if line is not None else ""
    return ResultsError(f"{where}{at}{text}")


def _cell(name: str, text: str) -> Any:
    """A typed cell; raises ValueError(reason) when the text is not of the column's type."""
    if name in _NOT_NULL and text == "":
        raise ValueError("is empty")
    if name in _BOOL:
        if text not in ("true", "false"):
            raise ValueError("must be true or false")
        return text == "true"
    if name in _TEXT:
        return text
    if text == "":
        return None
    if name in _INT or name in ("trial", "seed", "robots"):
        if not (text.isdigit() and len(text) <= 20):
            raise ValueError("must be a whole number >= 0")
        return int(text)
    if name in METRIC_COLUMNS or name == "spread":
        try:
            value = float(text)
        except ValueError:
            raise ValueError("must be a number") from None
        if not math.isfinite(value):
            raise ValueError("must be a finite number (missing values are empty)")
        return value
    if name == "method" and text not in METHODS:
        from .plugins import method_names  # built-in methods and installed plugins

        if text not in method_names():
            raise ValueError(f"must be one of {', '.join(method_names())}")
    if name == "solver" and text not in SOLVERS:
        raise ValueError(f"must be one of {', '.join(SOLVERS)}")
    if name == "estimator" and text not in ESTIMATORS:
        raise ValueError(f"must be one of {', '.join(ESTIMATORS)}")
    return _grid_value(text)


def _grid_value(text: str) -> Any:
    """A swept field's cell as the grid holds it: a JSON number or literal, else the text."""
    try:
        value = json.loads(text)
    except (ValueError, RecursionError):
        return text
    if isinstance(value, float) and not math.isfinite(value):
        return text
    return value if isinstance(value, int | float | bool) or value is None else text


def parse(
    text: str,
    source: str = "",
    *,
    provenance: Mapping[str, Any] | None = None,
    drop_cut_last_line: bool = False,
    complete: bool = False,
) -> Results:
    """Check and type an experiment CSV's text (see the module's docstring).

    ``drop_cut_last_line``: a last line without its newline (a sweep killed mid-write) is
    dropped instead of refused. ``complete``: every result column, in the sweep's order.
    """
    if "\x00" in text:
        raise _err(source, text.count("\n", 0, text.index("\x00")) + 1, "has a NUL byte")
    if drop_cut_last_line and text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    lines = text.splitlines(keepends=True)
    if not lines or not lines[0].strip():
        raise _err(source, 1, "not an experiment CSV: the header line is empty")
    try:
        header = next(csv.reader([lines[0]]))
    except csv.Error as exc:
        raise _err(source, 1, f"not valid CSV ({exc})") from None
    try:
        config = tuple(header[: header.index("trial")])
    except ValueError:
        first = lines[0].strip()
        raise _err(
            source, 1, f"not an experiment CSV: no 'trial' column (header {show(first)})"
        ) from None
    expected = (*config, *KEY_COLUMNS, *METRIC_COLUMNS)
    # A complete CSV (what a sweep writes, what --resume needs) has every column in order;
    # otherwise the result columns must be known ones, with at least those a plot needs.
    needed = expected if complete else (*config, *PLOT_COLUMNS)
    missing = [c for c in needed if c not in header]
    extra = [c for c in header[len(config) :] if c not in expected]
    if missing or extra or (complete and tuple(header) != expected):
        what = (
            f"missing {', '.join(missing)}"
            if missing
            else f"unknown {', '.join(extra)}"
            if extra
            else "columns out of order"
        )
        raise _err(source, 1, f"not an experiment CSV of this version: {what}")
    if len(set(config)) != len(config):
        raise _err(source, 1, "a column is named twice")
    grid = _check_provenance(provenance, config, source) if provenance is not None else None
    trials = provenance["trials"] if provenance is not None else 0
    rows: list[dict[str, Any]] = []
    seen: dict[tuple[Any, ...], int] = {}
    reader = csv.reader(io.StringIO(text))
    next(reader)
    for record in _records(reader, source):
        line = reader.line_num
        if not record:
            continue
        if len(record) != len(header):
            raise _err(
                source, line, f"has {len(record)} cells, the header {len(header)} (a cut row?)"
            )
        row: dict[str, Any] = {}
        for name, cell in zip(header, record):
            try:
                row[name] = _cell(name, cell)
            except ValueError as exc:
                raise _err(source, line, f"{name}: {exc} (got {show(cell)})") from None
        for name in ("trial", "seed", "robots"):
            if name in row and row[name] is None:
                raise _err(source, line, f"{name}: is empty")
        if grid is not None:
            for name in config:
                if not any(same_value(row[name], v) for v in grid[name]):
                    raise _err(
                        source,
                        line,
                        f"{name}: {show(row[name])} is not in the grid of its provenance file",
                    )
            if row["trial"] >= trials:
                raise _err(
                    source,
                    line,
                    f"trial: {row['trial']} but the provenance file says {trials} trials",
                )
        key = (*(repr(row[c]) for c in config), row["trial"])
        if key in seen:
            raise _err(source, line, f"repeats the row of line {seen[key]}")
        seen[key] = line
        rows.append(row)
    return Results(source, tuple(header), rows, dict(provenance) if provenance else None)


def _records(reader: Any, source: str) -> Iterator[list[str]]:
    """The reader's records; a record the csv module cannot read (a cell longer than its
    field limit, a quote it cannot close) is one `ResultsError` naming the line."""
    while True:
        try:
            record: list[str] = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            raise _err(source, reader.line_num, f"not valid CSV ({exc})") from None
        yield record


def same_value(a: Any, b: Any) -> bool:
    """Whether a typed cell and a grid value are the same value (1 and 1.0 are)."""
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, int | float) and isinstance(b, int | float):
        return float(a) == float(b)
    return a == b or str(a) == str(b)


def _check_provenance(
    prov: Mapping[str, Any], config: Sequence[str], source: str
) -> dict[str, list[Any]]:
    grid = prov.get("grid")
    if not isinstance(grid, Mapping) or not all(isinstance(v, list) for v in grid.values()):
        raise _err(source, None, "the provenance file's grid is not field -> list of values")
    if tuple(grid) != tuple(config):
        raise _err(
            source,
            1,
            f"the columns {', '.join(config)} are not the provenance file's grid "
            f"({', '.join(grid)})",
        )
    return dict(grid)


def check_provenance_record(data: Any, source: str) -> dict[str, Any]:
    """A provenance record's shape (format, version, types); `ResultsError` otherwise."""
    if not isinstance(data, Mapping) or data.get("format") != PROVENANCE_FORMAT:
        raise _err(source, None, f"not a provenance file (format must be {PROVENANCE_FORMAT!r})")
    if type(data.get("version")) is not int or data["version"] != PROVENANCE_VERSION:
        raise _err(source, None, f"provenance version {show(data.get('version'))} is not 1")
    for key, kind in (
        ("program", str),
        ("seed", int),
        ("trials", int),
        ("grid", Mapping),
        ("base_sha256", str),
    ):
        value = data.get(key)
        if not isinstance(value, kind) or isinstance(value, bool):
            raise _err(source, None, f"provenance {key}: missing or of the wrong type")
    if data["trials"] < 1 or data["seed"] < 0:
        raise _err(source, None, "provenance trials or seed out of range")
    return dict(data)


def read_text(path: Path, what: str = "") -> str:
    """A results file's text: refused (naming the file) if a folder, too large or not UTF-8."""
    try:
        size = path.stat().st_size
        if path.is_dir():
            raise _err(str(path), None, "is a folder, not a CSV file")
        if size > MAX_RESULTS_BYTES:
            raise _err(str(path), None, f"too large ({size} bytes; at most {MAX_RESULTS_BYTES})")
        raw = path.read_bytes()
    except OSError as exc:
        raise _err(str(path), None, f"cannot read{what} ({exc.strerror or exc})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise _err(
            str(path), line, f"not UTF-8 text (byte 0x{raw[exc.start]:02x}); is it a CSV?"
        ) from None


def read_provenance(csv_path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The provenance record beside ``csv_path``, checked; None when there is none."""
    p = provenance_path(csv_path)
    if not p.exists():
        return None
    text = read_text(p)
    try:
        data = json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise _err(str(p), None, f"not valid JSON ({exc})") from None
    return check_provenance_record(data, str(p))


def read(path: str | os.PathLike[str], *, drop_cut_last_line: bool = False) -> Results:
    """Read and check an experiment CSV and its provenance file (if there is one)."""
    p = Path(path)
    text = read_text(p)
    return parse(text, str(p), provenance=read_provenance(p), drop_cut_last_line=drop_cut_last_line)


def load(source: str | os.PathLike[str] | Results) -> Results:
    """`Results` from a path (`read`, with its provenance file), from CSV text (a string
    with a line break in it: `parse`), or a `Results` as it is."""
    if isinstance(source, Results):
        return source
    if isinstance(source, str) and "\n" in source:
        return parse(source)
    return read(source)


def provenance_record(
    *, seed: int, trials: int, grid: Mapping[str, Sequence[Any]], base_sha256: str, rows: int
) -> dict[str, Any]:
    """The provenance written beside a sweep's CSV.

    Parameters
    ----------
    seed : int
        The sweep's base seed.
    trials : int
        Trials per configuration.
    grid : mapping of str to sequence
        The swept fields and their values.
    base_sha256 : str
        `scenario_digest` of the base scenario.
    rows : int
        Number of data rows in the CSV.

    Returns
    -------
    dict
        The record with its format, version and the program's version, ready for
        ``json.dump``.
    """
    return {
        "format": PROVENANCE_FORMAT,
        "version": PROVENANCE_VERSION,
        "program": program_version(),
        "seed": seed,
        "trials": trials,
        "grid": {k: list(v) for k, v in grid.items()},
        "base_sha256": base_sha256,
        "rows": rows,
    }


def differences(found: Mapping[str, Any], wanted: Mapping[str, Any]) -> list[str]:
    """What makes two provenance records different experiments (rows of one are not the
    other's): program, seed, base scenario, the grid's fields. Trials and grid values may
    differ (a larger or smaller sweep of the same experiment shares its rows)."""
    out = []
    if found.get("program") != wanted.get("program"):
        out.append(f"program {found.get('program')} there, {wanted.get('program')} here")
    if found.get("seed") != wanted.get("seed"):
        out.append(f"seed {found.get('seed')} there, {wanted.get('seed')} here")
    if found.get("base_sha256") != wanted.get("base_sha256"):
        out.append("another base scenario (its digest differs)")
    if list(found.get("grid", {})) != list(wanted.get("grid", {})):
        out.append(
            f"grid fields {','.join(found.get('grid', {}))} there, "
            f"{','.join(wanted.get('grid', {}))} here"
        )
    return out
