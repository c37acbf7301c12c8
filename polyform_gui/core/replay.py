"""Real sweeps in: ROS bags, RPLIDAR CSV logs and Polyform's scan JSON as `Scan` objects,
replayed through the leader's identification and localisation (Step 1, eqs. 9-21).

Everything is turned into the simulator's units and convention (`lidar.Scan`): ranges in
cm (1 arena unit = 1 cm), beam k at k * step anticlockwise from the robot's heading, the
same number of beams for every robot, ``inf`` where there is no return.

- ROS 1 and ROS 2 bags, ``sensor_msgs/LaserScan`` (read with ``rosbags``, no ROS
  install): ranges in metres (x 100 -> cm); reading k at ``angle_min + k *
  angle_increment`` radians, anticlockwise about +z in the scanner's frame (REP 103: x
  forward, y left). Each message is one sweep. ``+inf`` and readings above ``range_max``
  mean nothing in range; ``NaN``, ``-inf`` and readings below ``range_min`` are lost
  returns (REP 117).
- RPLIDAR CSV (as logged from the ``rplidar`` / ``pyrplidar`` packages): columns
  ``scan, quality, angle_deg, distance_mm``, one file per robot. Angles run clockwise in
  degrees from the sensor's 0 (its front), distances in millimetres (/ 10 -> cm). Quality
  0 or distance 0 is a lost return; distances outside the LIDAR's window
  (``LidarSpec.min_range`` / ``max_range``, 15-1200 cm for the A1) are dropped. Rows of
  one ``scan`` number form one revolution.
- Polyform scan JSON (`scans_json` writes it): ``{"format": "polyform-scans", "version":
  1, "robots": [{"name": ..., "sweeps": [{"ranges": [cm or null], "angles": [rad]}]}]}``;
  ``angles`` is optional (then k * 360 / n degrees), ``null`` is no return.

Sweeps whose readings do not fall on the target step (an RPLIDAR's jittering angles, a
LaserScan of 2 pi / (n - 1) increments) are binned onto it: each reading goes to the
nearest beam, and a beam that gets several keeps the nearest (the first thing along it).
Binning moves a reading by at most half a step, as a real beam's width does. A sweep
whose readings are sparser than the step (more than 1.5 steps apart) is refused: binning
would leave every other beam empty. The robots are taken to stand still over the sweeps
read, and each scanner at its robot's centre with its 0 direction along the heading.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import os
from collections.abc import Generator, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import libm
from .errors import show
from .identification import Localization, localize
from .lidar import NO_RETURN, LidarSpec, Scan, lidar_problem
from .segmentation import ESTIMATORS, RANGE_FLOOR, RANGE_NOISE

SCANS_FORMAT = "polyform-scans"
SCANS_VERSION = 1
REPLAY_FORMAT = "polyform-replay"
REPLAY_VERSION = 1

#: `Scan.target` of a real return: what it hit is unknown (the simulator's codes are
#: ground truth it does not have).
REAL_RETURN = -4
#: LaserScan ranges are metres, RPLIDAR distances millimetres; the arena unit is 1 cm.
CM_PER_M = 100.0
CM_PER_MM = 0.1
#: A reading within this share of a step of a beam's angle is on that beam (LaserScan's
#: angle_min and angle_increment are float32: 360 of them sum to ~2e-7 rad off).
ON_GRID = 1e-4
#: Readings further apart than this many target steps cannot be binned onto it.
SPARSE_LIMIT = 1.5
#: An RPLIDAR revolution at either end of a log counts as complete when no two of its
#: readings (lost ones too: the sensor turned there) are further apart than this.
COVER_GAP_DEG = 5.0
#: Bounds on what one file may hold (a sweep is at most 3600 beams once binned).
MAX_READINGS = 100_000
MAX_JSON_BYTES = 200_000_000
CSV_COLUMNS = ("scan", "quality", "angle_deg", "distance_mm")
LASERSCAN = "sensor_msgs/msg/LaserScan"
BAG_SUFFIXES = (".bag", ".db3", ".mcap")


class ScanError(ValueError):
    """A log that cannot be used: one line naming the file (or topic), the field and the
    value, ``robot1.csv: line 7: distance_mm: must be a number (got 'x')``."""

    def __init__(self, file: str, where: str, reason: str, value: Any = None) -> None:
        self.file, self.where, self.reason, self.value = file, where, reason, value
        text = reason if value is None else f"{reason} (got {show(value)})"
        text = f"{where}: {text}" if where else text
        super().__init__(f"{file}: {text}" if file else text)

    def __reduce__(self) -> tuple[type[ScanError], tuple[str, str, str, Any]]:
        """Pickle whole (file, place, reason and value) across a process boundary."""
        return (type(self), (self.file, self.where, self.reason, self.value))


# --------------------------------------------------------------------------- sweeps as read


@dataclass(frozen=True, eq=False)
class Sweep:
    """One revolution of one scanner as read, in the project's units, before binning.

    ``angles`` are radians anticlockwise from the heading, in [0, 2 pi); ``ranges`` are cm,
    ``inf`` where nothing was in range and ``nan`` where a return was lost (quality 0,
    distance 0, NaN, below the minimum range). ``step`` is the angle between readings when
    the format states one (LaserScan's ``angle_increment``, a JSON sweep without angles).
    """

    angles: NDArray[np.float64]
    ranges: NDArray[np.float64]
    index: int  # the message / scan number / position in the log
    stamp: float | None = None  # seconds (a bag's header stamp)
    step: float | None = None
    where: str = ""  # for messages: "message 3", "scan 12"


@dataclass(frozen=True, eq=False)
class Stream:
    """One robot's log: a topic of a bag, an RPLIDAR CSV, a robot of a scan JSON.

    ``sweeps`` are its complete sweeps in order; ``skipped`` counts the incomplete ones
    (an RPLIDAR log's first and last revolutions, cut by the start and end of logging).
    """

    file: str
    name: str  # the topic, the robot's name, or "" for a CSV (the file is the robot)
    sweeps: tuple[Sweep, ...]
    skipped: int = 0
    label: str = ""  # the source name replay reports; set by `read_logs`
    others: tuple[tuple[str, str], ...] = ()  # a bag's other topics: (topic, type)

    @property
    def source(self) -> str:
        """The robot's name in messages and reports: its label, else its topic or file."""
        return self.label or self.name or self.file


def _wrap_2pi(a: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.mod(a, 2.0 * math.pi)
    out[out >= 2.0 * math.pi] = 0.0  # mod of a tiny negative number rounds up to 2 pi
    return out


# --------------------------------------------------------------------------- ROS bags


def _bag_path(p: Path) -> Path:
    """What rosbags opens: a ROS 2 bag's folder for its metadata.yaml, else the path."""
    if p.name == "metadata.yaml":
        return p.parent
    return p


def read_bag(path: str | os.PathLike[str], max_sweeps: int | None = None) -> list[Stream]:
    """Every ``sensor_msgs/LaserScan`` topic of a ROS 1 bag (``.bag``) or a ROS 2 bag (its
    folder, its ``metadata.yaml``, or one ``.db3`` / ``.mcap`` file), one `Stream` each;
    with ``max_sweeps``, reading stops once every topic has that many messages."""
    name = os.fspath(path)
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:  # pragma: no cover - rosbags is a dependency of the scans extra
        raise ScanError(
            name, "", "reading ROS bags needs the rosbags package (pip install polyform-sim[scans])"
        ) from None
    bag = _bag_path(Path(name))
    if bag.is_dir() and not (bag / "metadata.yaml").is_file():
        raise ScanError(name, "", "is a folder without metadata.yaml: not a ROS 2 bag")
    store = get_typestore(Stores.ROS2_HUMBLE)
    out: list[Stream] = []
    try:
        with AnyReader([bag], default_typestore=store) as reader:
            scans = [c for c in reader.connections if c.msgtype == LASERSCAN]
            if not scans:
                found = sorted({f"{c.topic} ({c.msgtype})" for c in reader.connections})
                raise ScanError(
                    name,
                    "",
                    "no sensor_msgs/LaserScan topic in this bag"
                    + (f"; it has {', '.join(found)}" if found else "; it has no topics"),
                )
            others = tuple(
                sorted({(c.topic, c.msgtype) for c in reader.connections if c.msgtype != LASERSCAN})
            )
            by_topic: dict[str, list[Sweep]] = {c.topic: [] for c in scans}
            for conn, stamp_ns, raw in reader.messages(connections=scans):
                sweeps = by_topic[conn.topic]
                where = f"{conn.topic}: message {len(sweeps)}"
                msg = reader.deserialize(raw, conn.msgtype)
                sweeps.append(_laserscan_sweep(msg, len(sweeps), stamp_ns, name, where))
                if max_sweeps is not None and all(len(v) >= max_sweeps for v in by_topic.values()):
                    break
    except ScanError:
        raise
    except FileNotFoundError:
        raise ScanError(name, "", "no such file or folder") from None
    except Exception as exc:  # rosbags' errors for damaged or foreign files
        raise ScanError(name, "", f"not a readable ROS bag ({_one_line(exc)})") from None
    for topic, sweeps in by_topic.items():
        if not sweeps:
            raise ScanError(name, topic, "the topic has no messages")
        out.append(Stream(file=name, name=topic, sweeps=tuple(sweeps), others=others))
    return out


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 160 else text[:157] + "..."


def _laserscan_sweep(msg: Any, index: int, stamp_ns: int, file: str, where: str) -> Sweep:
    """One LaserScan message as a `Sweep` (metres -> cm, REP 103 / REP 117)."""
    for fld in ("angle_min", "angle_increment", "range_min", "range_max"):
        v = float(getattr(msg, fld))
        if not math.isfinite(v):
            raise ScanError(file, f"{where}: {fld}", "must be a finite number", v)
    inc = float(msg.angle_increment)
    with np.errstate(all="ignore"):  # a damaged message's ranges are checked below
        r_m = np.asarray(msg.ranges, dtype=np.float64).reshape(-1)
    n = r_m.shape[0]
    if n == 0:
        raise ScanError(file, f"{where}: ranges", "is empty")
    if n > MAX_READINGS:
        raise ScanError(file, f"{where}: ranges", f"more than {MAX_READINGS} readings", n)
    if inc == 0.0 and n > 1:
        raise ScanError(file, f"{where}: angle_increment", "must not be 0", inc)
    if abs(inc) * (n - 1) > 2.0 * math.pi * (1.0 + 1e-6):
        raise ScanError(
            file,
            f"{where}: angle_increment",
            f"{n} readings this far apart span more than 360 degrees",
            inc,
        )
    lo, hi = float(msg.range_min), float(msg.range_max)
    angles = _wrap_2pi(float(msg.angle_min) + inc * np.arange(n, dtype=np.float64))
    r = np.full(n, np.nan)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(r_m) & (r_m >= lo) & (r_m <= hi)
        beyond = (r_m == np.inf) | (np.isfinite(r_m) & (r_m > hi))
    r[ok] = r_m[ok] * CM_PER_M
    r[beyond] = np.inf
    stamp = getattr(getattr(msg, "header", None), "stamp", None)
    t = stamp.sec + 1e-9 * stamp.nanosec if stamp is not None else 1e-9 * stamp_ns
    return Sweep(angles, r, index, float(t), abs(inc) or None, where)


# --------------------------------------------------------------------------- RPLIDAR CSV


def read_rplidar_csv(path: str | os.PathLike[str], spec: LidarSpec | None = None) -> list[Stream]:
    """An RPLIDAR log, ``scan, quality, angle_deg, distance_mm`` rows (a header naming
    them in any order, or no header and these four columns first, in this order), as one
    `Stream` of its complete revolutions. ``spec`` gives the range window (A1 default)."""
    name = os.fspath(path)
    spec = spec or LidarSpec()
    text = _read_text(name)
    rows = _csv_rows(name, csv.reader(io.StringIO(text)))
    first: list[str] | None = None
    line = 0
    for fields in rows:
        line += 1
        if any(f.strip() for f in fields):
            first = fields
            break
    if first is None:
        raise ScanError(name, "", "the CSV has no rows")
    header = [f.strip().lower() for f in first]
    if all(_is_number(f) for f in header):
        cols = {c: i for i, c in enumerate(CSV_COLUMNS)}
        width = len(CSV_COLUMNS)
        data_rows: Iterable[list[str]] = _chain([first], rows)
        line -= 1
        if len(header) < width:
            raise ScanError(
                name,
                f"line {line + 1}",
                f"{len(header)} fields and no header: expected {', '.join(CSV_COLUMNS)}",
            )
    else:
        missing = [c for c in CSV_COLUMNS if c not in header]
        if missing:
            raise ScanError(
                name,
                f"line {line}",
                f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                f"(the header has {', '.join(h or repr(h) for h in header)})",
            )
        cols = {c: header.index(c) for c in CSV_COLUMNS}
        width = len(header)
        data_rows = rows
    need = max(cols.values()) + 1
    scan_no: list[int] = []
    quality: list[float] = []
    angle: list[float] = []
    dist: list[float] = []
    for fields in data_rows:
        line += 1
        if not any(f.strip() for f in fields):
            continue
        if len(fields) < need:
            raise ScanError(name, f"line {line}", f"{len(fields)} fields, the header has {width}")
        if len(scan_no) >= 50 * MAX_READINGS:
            raise ScanError(name, f"line {line}", f"more than {50 * MAX_READINGS} rows")
        s = _csv_number(name, line, "scan", fields[cols["scan"]])
        if not (math.isfinite(s) and s == math.floor(s) and 0 <= s < 2**62):
            raise ScanError(
                name, f"line {line}: scan", "must be a whole number >= 0", fields[cols["scan"]]
            )
        if scan_no and s < scan_no[-1]:
            raise ScanError(
                name,
                f"line {line}: scan",
                f"goes back from {scan_no[-1]}: the rows must be in recording order",
                int(s),
            )
        q = _csv_number(name, line, "quality", fields[cols["quality"]])
        a = _csv_number(name, line, "angle_deg", fields[cols["angle_deg"]])
        d = _csv_number(name, line, "distance_mm", fields[cols["distance_mm"]])
        if math.isnan(q) or q < 0:
            raise ScanError(name, f"line {line}: quality", "must be a number >= 0", q)
        if not math.isfinite(a):
            raise ScanError(name, f"line {line}: angle_deg", "must be a finite number", a)
        if d < 0:
            raise ScanError(name, f"line {line}: distance_mm", "must be >= 0", d)
        scan_no.append(int(s))
        quality.append(q)
        angle.append(a)
        dist.append(d)
    if not scan_no:
        raise ScanError(name, "", "the CSV has a header and no rows")
    s_arr = np.array(scan_no, dtype=np.int64)
    q_arr = np.array(quality)
    # clockwise degrees -> anticlockwise radians; millimetres -> cm
    a_arr = _wrap_2pi(np.radians(-np.array(angle)))
    d_cm = np.array(dist) * CM_PER_MM
    r = np.full(d_cm.shape, np.nan)
    ok = (q_arr > 0) & (d_cm > 0) & np.isfinite(d_cm) & (d_cm >= spec.min_range)
    r[ok & (d_cm <= spec.max_range)] = d_cm[ok & (d_cm <= spec.max_range)]
    r[(q_arr > 0) & (d_cm > spec.max_range)] = np.inf  # nothing within range
    starts = np.flatnonzero(np.diff(s_arr, prepend=-1))
    ends = np.append(starts[1:], s_arr.shape[0])
    sweeps: list[Sweep] = []
    skipped = 0
    for g, (i0, i1) in enumerate(zip(starts.tolist(), ends.tolist(), strict=True)):
        inner = 0 < g < starts.shape[0] - 1  # a new revolution began on both sides
        if i1 - i0 > MAX_READINGS:
            raise ScanError(name, f"scan {s_arr[i0]}", f"more than {MAX_READINGS} rows", i1 - i0)
        if inner or _covers_circle(a_arr[i0:i1]):
            sweeps.append(
                Sweep(
                    a_arr[i0:i1].copy(), r[i0:i1].copy(), int(s_arr[i0]), where=f"scan {s_arr[i0]}"
                )
            )
        else:
            skipped += 1
    if not sweeps:
        raise ScanError(
            name,
            "",
            f"no complete revolution: each of its {starts.shape[0]} scan number(s) leaves a gap "
            f"wider than {COVER_GAP_DEG:g} degrees",
        )
    return [Stream(file=name, name="", sweeps=tuple(sweeps), skipped=skipped)]


def _csv_rows(file: str, reader: Any) -> Iterator[list[str]]:
    """The reader's rows; its own refusals (a field over the csv module's size limit, an
    unclosed quote) as `ScanError` naming the line."""
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            raise ScanError(file, f"line {reader.line_num}", f"not a CSV row ({exc})") from None
        yield row


def _chain(head: list[list[str]], rest: Iterable[list[str]]) -> Iterable[list[str]]:
    yield from head
    yield from rest


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _csv_number(file: str, line: int, column: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ScanError(file, f"line {line}: {column}", "must be a number", text.strip()) from None


def _covers_circle(angles: NDArray[np.float64]) -> bool:
    """No gap wider than `COVER_GAP_DEG` between neighbouring readings, round the circle."""
    if angles.shape[0] < 2:
        return False
    a = np.sort(angles)
    gaps = np.diff(np.append(a, a[0] + 2.0 * math.pi))
    return bool(gaps.max() <= math.radians(COVER_GAP_DEG))


def _read_text(name: str, limit: int = MAX_JSON_BYTES) -> str:
    p = Path(name)
    try:
        if p.is_dir():
            raise ScanError(name, "", "is a folder, not a file")
        with p.open("rb") as fh:
            raw = fh.read(limit + 1)
    except FileNotFoundError:
        raise ScanError(name, "", "no such file") from None
    except OSError as exc:
        raise ScanError(name, "", f"cannot read ({exc.strerror or exc})") from None
    if len(raw) > limit:
        raise ScanError(name, "", f"too large (more than {limit} bytes)")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ScanError(
            name, f"line {line}", f"not UTF-8 text (byte 0x{raw[exc.start]:02x})"
        ) from None


# --------------------------------------------------------------------------- scan JSON


def read_scans_json(path: str | os.PathLike[str]) -> list[Stream]:
    """Polyform's scan JSON (`scans_json`), one `Stream` per robot."""
    name = os.fspath(path)
    text = _read_text(name)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ScanError(name, f"line {exc.lineno}", f"not valid JSON ({exc.msg})") from None
    except RecursionError:
        raise ScanError(name, "", "nested too deeply") from None
    if not isinstance(data, dict):
        raise ScanError(name, "", "must be a JSON object", type(data).__name__)
    if data.get("format") != SCANS_FORMAT:
        raise ScanError(name, "format", f"must be {SCANS_FORMAT!r}", data.get("format"))
    if data.get("version") != SCANS_VERSION:
        raise ScanError(name, "version", f"must be {SCANS_VERSION}", data.get("version"))
    robots = data.get("robots")
    if not isinstance(robots, list) or not robots:
        raise ScanError(name, "robots", "must be a non-empty list", robots)
    out: list[Stream] = []
    names: set[str] = set()
    for i, rob in enumerate(robots):
        at = f"robots[{i}]"
        if not isinstance(rob, dict):
            raise ScanError(name, at, "must be an object", rob)
        rname = rob.get("name")
        if not isinstance(rname, str) or not rname.strip():
            raise ScanError(name, f"{at}.name", "must be a non-empty string", rname)
        if rname in names:
            raise ScanError(name, f"{at}.name", "is used by another robot", rname)
        names.add(rname)
        sweeps_in = rob.get("sweeps")
        if not isinstance(sweeps_in, list) or not sweeps_in:
            raise ScanError(name, f"{at}.sweeps", "must be a non-empty list", sweeps_in)
        sweeps = tuple(
            _json_sweep(name, f"{at}.sweeps[{k}]", sw, k) for k, sw in enumerate(sweeps_in)
        )
        out.append(Stream(file=name, name=rname, sweeps=sweeps))
    return out


def _json_numbers(file: str, where: str, values: Any, nulls: bool) -> NDArray[np.float64]:
    if not isinstance(values, list) or not values:
        raise ScanError(file, where, "must be a non-empty list of numbers", values)
    if len(values) > MAX_READINGS:
        raise ScanError(file, where, f"more than {MAX_READINGS} readings", len(values))
    out = np.empty(len(values))
    for k, v in enumerate(values):
        if v is None and nulls:
            out[k] = np.inf
        elif isinstance(v, bool) or not isinstance(v, int | float):
            raise ScanError(file, f"{where}[{k}]", "must be a number" + (" or null" * nulls), v)
        else:
            try:
                out[k] = float(v)
            except OverflowError:
                raise ScanError(file, f"{where}[{k}]", "is too large", v) from None
    return out


def _json_sweep(file: str, where: str, sw: Any, index: int) -> Sweep:
    if not isinstance(sw, dict):
        raise ScanError(file, where, "must be an object", sw)
    unknown = sorted(set(sw) - {"ranges", "angles", "stamp"})
    if unknown:
        raise ScanError(file, f"{where}.{unknown[0]}", "is not a field of a sweep")
    r = _json_numbers(file, f"{where}.ranges", sw.get("ranges"), nulls=True)
    with np.errstate(invalid="ignore"):
        neg = np.flatnonzero(r < 0)
    if neg.size:
        k = int(neg[0])
        raise ScanError(file, f"{where}.ranges[{k}]", "must be >= 0 (cm)", float(r[k]))
    r[np.isfinite(r) & (r == 0)] = np.nan  # a zero range is a lost return, as RPLIDAR's
    n = r.shape[0]
    step: float | None
    if "angles" in sw:
        a = _json_numbers(file, f"{where}.angles", sw["angles"], nulls=False)
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            k = int(bad[0])
            raise ScanError(file, f"{where}.angles[{k}]", "must be a finite number", float(a[k]))
        if a.shape[0] != n:
            raise ScanError(
                file, f"{where}.angles", f"has {a.shape[0]} values for {n} ranges", a.shape[0]
            )
        d = np.diff(a)
        step = float(d[0]) if n > 1 and np.allclose(d, d[0], rtol=0, atol=1e-12) else None
        angles = _wrap_2pi(a)
    else:
        step = 2.0 * math.pi / n
        angles = np.arange(n, dtype=np.float64) * step
    stamp = sw.get("stamp")
    if stamp is not None and (isinstance(stamp, bool) or not isinstance(stamp, int | float)):
        raise ScanError(file, f"{where}.stamp", "must be a number of seconds or null", stamp)
    return Sweep(
        angles,
        r,
        index,
        None if stamp is None else float(stamp),
        abs(step) if step else None,
        where.split(".", 1)[-1],
    )


def scans_json(scans: Sequence[Scan], names: Sequence[str] | None = None) -> str:
    """The scan JSON of one sweep per robot (``scans[0]`` the leader, named ``names``),
    as `read_scans_json` reads it back: ranges in cm, ``null`` for no return."""
    names = (
        list(names) if names is not None else ["leader"] + [f"F{i}" for i in range(1, len(scans))]
    )
    if len(names) != len(scans):
        raise ValueError(f"names: {len(names)} names for {len(scans)} scans")
    robots = []
    for s, nm in zip(scans, names, strict=True):
        ranges = [float(v) if math.isfinite(v) else None for v in np.asarray(s.ranges).tolist()]
        robots.append(
            {"name": nm, "sweeps": [{"ranges": ranges, "angles": np.asarray(s.angles).tolist()}]}
        )
    data = {"format": SCANS_FORMAT, "version": SCANS_VERSION, "robots": robots}
    return json.dumps(data, allow_nan=False) + "\n"


# --------------------------------------------------------------------------- any log


def log_kind(path: str | os.PathLike[str]) -> str:
    """``"bag"``, ``"csv"`` or ``"json"``: by the name, else by the first bytes."""
    p = Path(path)
    suffix = p.suffix.lower()
    if p.is_dir() or p.name == "metadata.yaml" or suffix in BAG_SUFFIXES:
        return "bag"
    if suffix == ".csv":
        return "csv"
    if suffix == ".json":
        return "json"
    try:
        with p.open("rb") as fh:
            head = fh.read(16)
    except FileNotFoundError:
        raise ScanError(os.fspath(path), "", "no such file or folder") from None
    except OSError as exc:
        raise ScanError(os.fspath(path), "", f"cannot read ({exc.strerror or exc})") from None
    if head.startswith((b"#ROSBAG", b"SQLite format 3", b"\x89MCAP")):
        return "bag"
    if head.lstrip()[:1] == b"{":
        return "json"
    raise ScanError(
        os.fspath(path),
        "",
        "cannot tell its format: a ROS bag (.bag, .db3, .mcap or a ROS 2 bag folder), an "
        "RPLIDAR log (.csv) or a Polyform scan file (.json)",
    )


def read_log(
    path: str | os.PathLike[str], spec: LidarSpec | None = None, max_sweeps: int | None = None
) -> list[Stream]:
    """The robots' streams of one log file, whatever its format (`log_kind`); a bag is
    read only as far as ``max_sweeps`` messages per topic."""
    name = os.fspath(path)
    if not Path(name).exists():
        raise ScanError(name, "", "no such file or folder")
    kind = log_kind(name)
    if kind == "bag":
        return read_bag(name, max_sweeps)
    if kind == "csv":
        return read_rplidar_csv(name, spec)
    return read_scans_json(name)


def read_logs(
    paths: Sequence[str | os.PathLike[str]],
    spec: LidarSpec | None = None,
    max_sweeps: int | None = None,
) -> list[Stream]:
    """Every stream of every log, each labelled with a unique source name: the topic or
    robot name where no other log has the same, else ``FILE:NAME``; a CSV's is its file."""
    steps = read_logs_steps(paths, spec, max_sweeps)
    while True:
        try:
            next(steps)
        except StopIteration as done:
            return list(done.value)


def read_logs_steps(
    paths: Sequence[str | os.PathLike[str]],
    spec: LidarSpec | None = None,
    max_sweeps: int | None = None,
) -> Generator[tuple[str, float], None, list[Stream]]:
    """`read_logs` as the core's long work: yields ``("read", share of the logs read)``
    before each log, returns the streams."""
    if not paths:
        raise ScanError("", "", "no logs given")
    streams: list[Stream] = []
    seen: dict[str, str] = {}
    for i, p in enumerate(paths):
        yield ("read", i / len(paths))
        key = os.path.realpath(os.fspath(p))
        if key in seen:
            raise ScanError(os.fspath(p), "", f"is given twice (also as {seen[key]})")
        seen[key] = os.fspath(p)
        streams += read_log(p, spec, max_sweeps)
    return label_streams(streams)


def label_streams(streams: Sequence[Stream]) -> list[Stream]:
    """The streams, each labelled with its source name: its topic or robot name where no
    other stream has the same, else ``FILE:NAME``; a CSV's (no name) is its file."""
    count: dict[str, int] = {}
    for s in streams:
        count[s.name or s.file] = count.get(s.name or s.file, 0) + 1
    out = []
    for s in streams:
        base = s.name or s.file
        label = base if count[base] == 1 or not s.name else f"{s.file}:{s.name}"
        out.append(dataclasses.replace(s, label=label))
    return out


def find_leader(streams: Sequence[Stream], leader: str) -> int:
    """The index of the stream ``leader`` names: a source name, a topic or robot name that
    only one log has, or a log file that holds one stream."""
    exact = [i for i, s in enumerate(streams) if s.source == leader]
    if len(exact) == 1:
        return exact[0]
    by_name = [i for i, s in enumerate(streams) if s.name and s.name == leader]
    if len(by_name) == 1:
        return by_name[0]
    if len(by_name) > 1:
        raise ScanError(
            "",
            "--leader",
            f"{leader} is in several logs; name one of "
            + ", ".join(streams[i].source for i in by_name),
        )
    real = os.path.realpath(leader)
    by_file = [i for i, s in enumerate(streams) if os.path.realpath(s.file) == real]
    if len(by_file) == 1:
        return by_file[0]
    if len(by_file) > 1:
        raise ScanError(
            "",
            "--leader",
            f"{leader} holds {len(by_file)} robots; name one of "
            + ", ".join(streams[i].source for i in by_file),
        )
    for s in streams:
        for topic, kind in s.others:
            if topic == leader:
                raise ScanError(
                    s.file, f"--leader {leader}", f"the topic is {kind}, not {LASERSCAN}"
                )
    raise ScanError(
        "",
        "--leader",
        f"{leader} is none of the logs' robots ({', '.join(s.source for s in streams)})",
    )


# --------------------------------------------------------------------------- onto one step


@dataclass(frozen=True)
class Binned:
    """How a sweep went onto the target step: ``binned`` False when every reading was on
    a beam already; ``merged`` readings shared a beam with a nearer one; ``lost`` beams
    got no usable return though the scanner looked there (lost returns, or holes left by
    binning)."""

    binned: bool
    merged: int
    lost: int


def beams_for(step_deg: float) -> int:
    """The number of beams of a step, checked as `LidarSpec` checks it."""
    problem = lidar_problem(LidarSpec(step_deg=step_deg))
    if problem is not None and problem[0] == "step_deg":
        raise ScanError("", "step", problem[2], step_deg)
    return int(round(360.0 / step_deg))


def to_scan(
    sweep: Sweep, n_beams: int, *, binning: bool = True, source: str = ""
) -> tuple[Scan, Binned]:
    """``sweep`` on ``n_beams`` beams from the heading (beam k at k * 360 / n degrees).

    A reading goes to its nearest beam; a beam with several keeps the nearest return
    (lost and out-of-range readings count only where the beam has no return). With
    ``binning`` False a reading off the beams is refused instead; readings sparser than
    `SPARSE_LIMIT` steps are refused either way.
    """
    step = 2.0 * math.pi / n_beams
    x = sweep.angles / step
    k = np.rint(x).astype(np.int64)
    off = np.abs(x - k)
    on_grid = bool(np.all(off <= ON_GRID))
    k %= n_beams
    label = sweep.where or f"sweep {sweep.index}"
    where = f"{source}: {label}" if source else label
    if not on_grid:
        bad = int(np.flatnonzero(off > ON_GRID)[0])
        if not binning:
            raise ScanError(
                "",
                f"{where}: reading {bad}",
                f"angle {math.degrees(float(sweep.angles[bad])):.4g} degrees is not on the "
                f"{360.0 / n_beams:g}-degree step (binning is off)",
            )
    spacing = _spacing(sweep)
    if spacing > SPARSE_LIMIT * step:
        raise ScanError(
            "",
            where,
            f"readings {math.degrees(spacing):.3g} degrees apart cannot be binned onto a "
            f"{360.0 / n_beams:g}-degree step (every other beam would be empty); give a "
            f"coarser step",
        )
    r = sweep.ranges
    out = np.full(n_beams, np.inf)
    fin = np.isfinite(r)
    np.minimum.at(out, k[fin], r[fin])
    has_return = np.isfinite(out)
    looked = np.zeros(n_beams, dtype=bool)
    looked[k] = True
    lost_reading = np.zeros(n_beams, dtype=bool)
    lost_reading[k[np.isnan(r)]] = True
    lost_beams = lost_reading & ~has_return
    if not on_grid and _covers_circle(sweep.angles):
        lost_beams |= ~looked  # a beam binning left empty in a full revolution
    merged = int(fin.sum() - has_return.sum())
    target = np.where(has_return, REAL_RETURN, NO_RETURN).astype(np.int64)
    scan = Scan(
        angles=np.arange(n_beams, dtype=np.float64) * math.radians(360.0 / n_beams),
        ranges=out,
        target=target,
        pose=(math.nan, math.nan, math.nan),
    )
    return scan, Binned(not on_grid, merged, int(lost_beams.sum()))


def _spacing(sweep: Sweep) -> float:
    """The angle between neighbouring readings: the stated step, else the median gap
    between neighbouring distinct angles (the circle's for a lone reading)."""
    if sweep.step is not None:
        return sweep.step
    a = np.unique(sweep.angles)
    gaps = np.diff(a)
    return float(np.median(gaps)) if gaps.size else 2.0 * math.pi


def choose_step(
    streams: Sequence[Stream], sweeps: Sequence[Sweep], default_deg: float = 1.0
) -> float:
    """The step all robots go onto when none is asked for: the one step of the sweeps
    whose readings lie on a step dividing 360 degrees (from the heading), else
    ``default_deg`` (the A1's 1 degree).

    Sweeps that state different such steps are refused: mismatched beam counts.
    """
    stated: dict[int, list[str]] = {}
    for st, sw in zip(streams, sweeps, strict=True):
        if sw.step is None:
            continue
        n = 2.0 * math.pi / sw.step
        if round(n) < 1 or abs(n - round(n)) > ON_GRID * n:
            continue
        x = sw.angles / (2.0 * math.pi / round(n))
        if np.all(np.abs(x - np.rint(x)) <= ON_GRID):  # its readings lie on that step
            stated.setdefault(int(round(n)), []).append(st.source)
    if len(stated) > 1:
        parts = [f"{', '.join(src)} {n} beams" for n, src in sorted(stated.items())]
        raise ScanError(
            "",
            "",
            "mismatched beam counts: " + "; ".join(parts) + ": give --step to bin them onto one",
        )
    if stated:
        return 360.0 / next(iter(stated))
    return default_deg


# --------------------------------------------------------------------------- a scan set


@dataclass(frozen=True, eq=False)
class ScanSet:
    """The sweeps to localise from, leader first, on one step, in the leader's frame
    (its scan's pose is (0, 0, 0); the followers' poses are unknown, nan).

    ``sources`` name each robot's log (`Stream.source`), ``sweeps`` which of its sweeps
    was taken, ``binning`` how it went onto the step, ``dropout`` the largest share of
    beams with a lost return (what `localize` is told)."""

    scans: tuple[Scan, ...]
    sources: tuple[str, ...]
    files: tuple[str, ...]
    sweeps: tuple[Sweep, ...]
    binning: tuple[Binned, ...]
    step_deg: float
    dropout: float
    skipped: tuple[int, ...] = field(default=())

    @property
    def n_followers(self) -> int:
        """Followers in the set (every sweep but the leader's)."""
        return len(self.scans) - 1


def scan_set(
    streams: Sequence[Stream],
    leader: int,
    *,
    sweep: int = 0,
    step_deg: float | None = None,
    binning: bool = True,
) -> ScanSet:
    """Sweep ``sweep`` (0 = the first complete one) of every stream, the leader's first,
    on ``step_deg`` (or `choose_step`'s)."""
    if not 0 <= leader < len(streams):
        raise IndexError(f"leader {leader} out of range for {len(streams)} streams")
    order = [leader] + [i for i in range(len(streams)) if i != leader]
    chosen = [streams[i] for i in order]
    picked: list[Sweep] = []
    for st in chosen:
        if sweep >= len(st.sweeps):
            raise ScanError(
                "",
                st.source,
                f"has {len(st.sweeps)} complete sweep(s); --sweep {sweep} asks for number "
                f"{sweep} counting from 0",
            )
        picked.append(st.sweeps[sweep])
    step = choose_step(chosen, picked) if step_deg is None else step_deg
    n = beams_for(step)
    scans: list[Scan] = []
    binned: list[Binned] = []
    for st, sw in zip(chosen, picked, strict=True):
        sc, b = to_scan(sw, n, binning=binning, source=st.source)
        if not np.isfinite(sc.ranges).any():
            raise ScanError("", f"{st.source}: {sw.where}", "has no valid return")
        scans.append(sc)
        binned.append(b)
    lead = scans[0]
    scans[0] = Scan(lead.angles, lead.ranges, lead.target, (0.0, 0.0, 0.0))
    return ScanSet(
        scans=tuple(scans),
        sources=tuple(st.source for st in chosen),
        files=tuple(st.file for st in chosen),
        sweeps=tuple(picked),
        binning=tuple(binned),
        step_deg=360.0 / n,
        dropout=max(b.lost for b in binned) / n,
        skipped=tuple(st.skipped for st in chosen),
    )


def open_scans(
    paths: Sequence[str | os.PathLike[str]],
    leader: str,
    *,
    sweep: int = 0,
    step_deg: float | None = None,
    binning: bool = True,
    spec: LidarSpec | None = None,
) -> ScanSet:
    """Read ``paths`` and take the sweeps to localise from: `read_logs`, `find_leader`
    and `scan_set` in one call (what File -> Open scans and ``polyform replay`` do)."""
    streams = read_logs(paths, spec, max_sweeps=sweep + 1)
    return scan_set(
        streams, find_leader(streams, leader), sweep=sweep, step_deg=step_deg, binning=binning
    )


# --------------------------------------------------------------------------- localisation


@dataclass(frozen=True)
class FollowerPose:
    """A follower's pose in the leader's frame (cm, radians), or why there is none.

    ``sigma`` is the RMS distance (cm) between the estimate and the sightings that placed
    it (`identification.Estimate.residual`), None when one sighting alone placed it."""

    source: str
    localised: bool
    x: float | None = None
    y: float | None = None
    theta: float | None = None
    sigma: float | None = None
    how: str | None = None
    via: str | None = None
    reason: str | None = None


@dataclass(frozen=True, eq=False)
class Replay:
    """`localize` on a `ScanSet`: the leader's picture and each follower's pose."""

    scans: ScanSet
    localization: Localization
    followers: tuple[FollowerPose, ...]
    radius: float
    estimator: str
    dropout: float


def replay(
    scans: ScanSet,
    radius: float,
    estimator: str = "fit",
    *,
    range_noise: float = RANGE_NOISE,
    range_floor: float = RANGE_FLOOR,
    dropout: float | None = None,
) -> Replay:
    """Identify and localise every follower of ``scans`` from their sweeps
    (`identification.localize`, the leader at the origin heading +x).

    ``dropout`` (default: the scan set's measured share of lost returns) is the
    sensor's, for the segmentation's gap rule."""
    if estimator not in ESTIMATORS:
        raise ScanError("", "estimator", f"must be one of {', '.join(ESTIMATORS)}", estimator)
    if not (math.isfinite(radius) and radius > 0):
        raise ScanError("", "radius", "must be a positive number (cm)", radius)
    drop = scans.dropout if dropout is None else float(dropout)
    loc = localize(
        scans.scans,
        radius,
        estimator,
        leader_pose=(0.0, 0.0, 0.0),
        range_noise=range_noise,
        range_floor=range_floor,
        dropout=drop,
    )
    out: list[FollowerPose] = []
    for j, e in enumerate(loc.estimates, start=1):
        src = scans.sources[j]
        if e is None:
            why = _why_not(loc, j, radius, range_noise, range_floor)
            out.append(FollowerPose(src, False, reason=why))
            continue
        out.append(
            FollowerPose(
                src,
                True,
                x=e.x,
                y=e.y,
                theta=e.theta,
                sigma=e.residual if math.isfinite(e.residual) else None,
                how=e.how,
                via=scans.sources[e.via] if e.via is not None else None,
            )
        )
    return Replay(scans, loc, tuple(out), float(radius), estimator, drop)


def replay_steps(
    paths: Sequence[str | os.PathLike[str]],
    leader: str,
    radius: float,
    estimator: str = "fit",
    *,
    sweep: int = 0,
    step_deg: float | None = None,
    binning: bool = True,
    spec: LidarSpec | None = None,
    range_noise: float = RANGE_NOISE,
    range_floor: float = RANGE_FLOOR,
    dropout: float | None = None,
) -> Generator[tuple[str, float], None, Replay]:
    """`open_scans` then `replay`, as the core's long work (what a window's worker
    drives: File -> Open scans): yields ``("read", share)`` per log and
    ``("localise", 0.0)``, returns the `Replay`."""
    streams = yield from read_logs_steps(paths, spec, max_sweeps=sweep + 1)
    sset = scan_set(
        streams, find_leader(streams, leader), sweep=sweep, step_deg=step_deg, binning=binning
    )
    yield ("localise", 0.0)
    return replay(
        sset,
        radius,
        estimator,
        range_noise=range_noise,
        range_floor=range_floor,
        dropout=dropout,
    )


def arena_poses(
    rep: Replay, leader_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
) -> NDArray[np.float64]:
    """Every robot's pose, leader first, with the leader put at ``leader_pose``: the
    leader-frame estimates turned and moved with it (nan rows for the followers not
    localised). What a view needs to draw the real sweeps in an arena."""
    x0, y0, t0 = (float(v) for v in leader_pose)
    c, s = libm.fcos(t0), libm.fsin(t0)
    out = np.full((len(rep.followers) + 1, 3), np.nan)
    out[0] = (x0, y0, t0)
    for j, f in enumerate(rep.followers, start=1):
        if f.localised and f.x is not None and f.y is not None and f.theta is not None:
            th = (t0 + f.theta + math.pi) % (2.0 * math.pi) - math.pi
            out[j] = (x0 + c * f.x - s * f.y, y0 + s * f.x + c * f.y, th)
    return out


def placed_scans(
    rep: Replay, leader_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
) -> tuple[Scan, ...]:
    """The replayed sweeps with each robot's pose set to `arena_poses` (``Scan.points``
    then draws every return where the leader believes it is)."""
    poses = arena_poses(rep, leader_pose)
    return tuple(
        Scan(s.angles, s.ranges, s.target, (float(p[0]), float(p[1]), float(p[2])))
        for s, p in zip(rep.scans.scans, poses, strict=True)
    )


def is_replayed(run: Any) -> bool:
    """Whether ``run``'s sweeps are real ones (`placed_scans` of a replay): their returns
    are marked `REAL_RETURN`, where a simulated sweep names what each beam hit. Such a
    run has no ground truth for its estimates."""
    scans = getattr(run, "scans", None) or ()
    return any(bool(np.any(np.asarray(s.target) == REAL_RETURN)) for s in scans)


def _why_not(
    loc: Localization, j: int, radius: float, range_noise: float, range_floor: float
) -> str:
    """Why follower j was left unplaced, from what the sweeps show."""
    own = loc.clusters[j]
    if not own:
        return "its sweep shows no robot-sized disc, so no robot's sighting can be matched to it"
    placed = [0] + [i for i, e in enumerate(loc.estimates, start=1) if e is not None]
    dist_j = np.array([c.distance for c in own])
    fits = 0
    for i in placed:
        for c in loc.clusters[i]:
            tol = 4.0 * (range_noise * c.distance + range_floor) + radius
            fits += int(np.sum(np.abs(dist_j - c.distance) <= tol))
    shown = ", ".join(f"{d:.0f}" for d in sorted(dist_j)[:6])
    if fits == 0:
        return (
            f"none of its {len(own)} disc(s) (at {shown} cm) is at a distance at which the "
            "leader or a placed follower sees a disc: no mutual sighting"
        )
    return (
        f"its {len(own)} disc(s) (at {shown} cm) fit {fits} disc(s) of placed robots by "
        "distance, but no placement was unambiguous and corroborated"
    )


def replay_dict(rep: Replay) -> dict[str, Any]:
    """The replay as plain JSON data (``polyform replay --json``)."""
    s = rep.scans
    robots = []
    for k in range(len(s.scans)):
        sw, b = s.sweeps[k], s.binning[k]
        robots.append(
            {
                "source": s.sources[k],
                "file": s.files[k],
                "role": "leader" if k == 0 else "follower",
                "sweep": sw.where,
                "stamp": sw.stamp,
                "returns": int(np.isfinite(s.scans[k].ranges).sum()),
                "binned": b.binned,
                "merged": b.merged,
                "lost": b.lost,
                "discs": len(rep.localization.clusters[k]),
            }
        )

    def num(v: float | None) -> float | None:
        return None if v is None or not math.isfinite(v) else float(v)

    return {
        "format": REPLAY_FORMAT,
        "version": REPLAY_VERSION,
        "frame": "leader: the origin at the leader, +x its heading; cm and radians",
        "leader": s.sources[0],
        "step_deg": s.step_deg,
        "beams": s.scans[0].n_beams,
        "radius": rep.radius,
        "estimator": rep.estimator,
        "dropout": rep.dropout,
        "robots": robots,
        "followers": [
            {
                "source": f.source,
                "localised": f.localised,
                "x": num(f.x),
                "y": num(f.y),
                "theta": num(f.theta),
                "sigma": num(f.sigma),
                "how": f.how,
                "via": f.via,
                "reason": f.reason,
            }
            for f in rep.followers
        ],
    }


def replay_json(rep: Replay) -> str:
    """`replay_dict` as JSON text (what ``polyform replay --json`` writes)."""
    return json.dumps(replay_dict(rep), indent=2, allow_nan=False) + "\n"


def replay_text(rep: Replay) -> str:
    """The replay as a table: one line per follower."""
    s = rep.scans
    lines = [
        f"leader {s.sources[0]} ({s.sweeps[0].where}); {s.scans[0].n_beams} beams, a "
        f"{s.step_deg:g}-degree step; radius {rep.radius:g} cm; poses in the leader's "
        "frame (cm, rad)"
    ]
    width = max([len("follower")] + [len(f.source) for f in rep.followers])
    lines.append(f"{'follower':<{width}}  {'x':>9} {'y':>9} {'theta':>8} {'sigma':>7}  how")
    for f in rep.followers:
        if not f.localised:
            lines.append(f"{f.source:<{width}}  not localised: {f.reason}")
            continue
        assert f.x is not None and f.y is not None and f.theta is not None
        sig = "-" if f.sigma is None else f"{f.sigma:.2f}"
        how = f"relay via {f.via}" if f.how == "relay" else (f.how or "")
        lines.append(f"{f.source:<{width}}  {f.x:9.2f} {f.y:9.2f} {f.theta:8.4f} {sig:>7}  {how}")
    return "\n".join(lines) + "\n"
