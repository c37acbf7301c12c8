"""`polyform`: the headless command line over the same core as the app.

    polyform run [SCENARIO.json] [--profile paper|polyform] [--method M]
                 [--solver heap|exact] [--seed N]
                 [--random N [--spread S]] [--obstacles K] [--set FIELD=VALUE ...]
                 [--json PATH|-] [--followers PATH.csv] [--trajectory PATH.csv]

    polyform experiment [--preset fig10a|fig10b|fig10c|fig10d] [--profile P] [--followers 3-7]
                 [--spread 100,150,200] [--lidar-step 1,2,3] [--method M,...]
                 [--obstacles 0,2,5,10] [--grid FIELD=V1,V2 ...] [--trials N] [--seed N]
                 --out results.csv
                 [--workers N] [--executor process|inline|dask-local|dask://HOST:PORT]
                 [--resume]

    polyform figure results.csv --out fig.pdf|fig.svg|fig.png

    polyform samples [--copy DIR]

    polyform --version;  polyform -v|--verbose ... ;  polyform --log-file PATH ...

    polyform summary results.csv [--by FIELD,...] [--format text|csv|markdown]
                 [--table groups|paired|both] [--profile NAME]
    polyform render [SCENARIO.json] --phase P --time T --out arena.png|svg|pdf
    polyform animate [SCENARIO.json] --out run.mp4|run.gif [--fps F] [--phase execute|scan]

Bad arguments and bad files end with one line on stderr and exit code 2. Standard output
that cannot be written ends with ``polyform: write error: REASON`` and exit code 1 (a
broken pipe silently, with 141), a sweep stopped by a dead worker or a trial that raised
with one line naming the trial and exit code 1, Ctrl+C with 130 and SIGTERM with 143.
See docs/reliability.md.
"""

from __future__ import annotations

# Only the standard library at import time: `polyform --help` and a refused argument
# answer before numpy and the pipeline load (see each command for its imports).
import argparse
import contextlib
import errno
import logging
import os
import signal
import stat
import sys
import threading
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, NoReturn

from .core.choices import METHODS, SOLVERS
from .core.outputs import StdoutError
from .core.profiles import NAMES as PROFILES

if TYPE_CHECKING:
    from .core import scenario as sc

EXIT_USAGE = 2
EXIT_FAILED = 1  # a write error on standard output, a sweep stopped by a dead worker
EXIT_INTERRUPTED = 130  # Ctrl+C (128 + SIGINT)
EXIT_TERMINATED = 143  # SIGTERM (128 + SIGTERM)
EXIT_BROKEN_PIPE = 141  # what a shell sees of a program killed by SIGPIPE
#: Largest seed (layout and noise seeds are 64-bit).
MAX_SEED = 2**63 - 1

log = logging.getLogger("polyform")


class CliError(Exception):
    """A user error: printed as one line, exit code 2."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that the work stops as at Ctrl+C: finished
    rows are kept, temporary files are removed."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {_one_line(message)}\n")


def _one_line(text: str, limit: int = 300) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _short(text: str) -> str:
    return repr(text) if len(text) <= 40 else repr(text[:30]) + f"... ({len(text)} characters)"


def _whole(text: str, lo: int, hi: int) -> int:
    t = text.strip()
    body = t[1:] if t[:1] in "+-" else t
    if not body.isdigit() or len(body) > 20:
        raise argparse.ArgumentTypeError(f"{_short(text)} is not a whole number in {lo}..{hi}")
    value = int(t)
    if not lo <= value <= hi:
        raise argparse.ArgumentTypeError(f"must be in {lo}..{hi} (got {value})")
    return value


def _seed(text: str) -> int:
    return _whole(text, 0, MAX_SEED)


def _followers(text: str) -> int:
    from .core.scenario import MAX_FOLLOWERS

    return _whole(text, 1, MAX_FOLLOWERS)


def _obstacle_count(text: str) -> int:
    from .core.obstacles import MAX_OBSTACLES

    return _whole(text, 0, MAX_OBSTACLES)


def _finite(text: str) -> float:
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{_short(text)} is not a number") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive finite number (got {_short(text)})")
    return value


def _overrides(pairs: Sequence[str]) -> dict[str, str]:
    out = {}
    for pair in pairs:
        field, sep, value = pair.partition("=")
        if not sep or not field.strip():
            raise CliError(f"--set needs FIELD=VALUE (got {_short(pair)})")
        out[field.strip()] = value
    return out


# Fields a random layout decides; --set on them applies after the layout is drawn.
_LAYOUT_KEYS = ("leader", "followers", "seed", "name")


def build_scenario(args: argparse.Namespace) -> sc.Scenario:
    """The scenario a `run` asks for: a file, a random layout, or the built-in default.

    With ``--random``, every ``--set`` except those of the robots (and the seed and
    name, which the layout draws) applies first, so the layout is drawn in the arena
    (and with the robot size) asked for.
    """
    import dataclasses

    import numpy as np

    from .core import scenario as sc

    if args.scenario and args.random is not None:
        raise CliError("give a scenario file or --random N, not both")
    if getattr(args, "spread", None) is not None and args.random is None:
        raise CliError(
            f"--spread: only with --random N, the side of its square (got {args.spread:g})"
        )
    overrides = _overrides(args.set)
    if args.random is not None:
        before = {k: v for k, v in overrides.items() if k.split(".")[0] not in _LAYOUT_KEYS}
        after = {k: v for k, v in overrides.items() if k not in before}
        # The default robots stand in until the layout replaces them (not checked).
        base = sc.apply_overrides(sc.default_scenario(), before, robots=False) if before else None
        seed = 0 if args.seed is None else args.seed
        spread = 200.0 if args.spread is None else args.spread
        s = sc.random_scenario(args.random, spread, np.random.default_rng(seed), base=base)
        if args.profile:
            s = sc.apply_profile(s, args.profile)
            if before:  # --set wins over the profile, as without --random
                s = sc.apply_overrides(s, before)
    else:
        s = sc.load(args.scenario) if args.scenario else sc.default_scenario()
        if args.profile:
            s = sc.apply_profile(s, args.profile)
        after = overrides
        if args.seed is not None:
            s = dataclasses.replace(s, seed=args.seed)
    if args.method is not None:
        s = dataclasses.replace(s, method=args.method)
    if args.solver is not None:
        s = dataclasses.replace(s, solver=args.solver)
    if after:
        s = sc.apply_overrides(s, after)
    if args.obstacles is not None:
        # drawn from the layout seed (--seed), after every other setting
        seed = args.seed if args.seed is not None else (0 if args.random is not None else s.seed)
        spread = (
            (200.0 if args.spread is None else args.spread) if args.random is not None else None
        )
        s = sc.with_random_obstacles(s, args.obstacles, sc.obstacle_rng(seed), spread)
    return sc.validate(s)


def _cmd_run(args: argparse.Namespace) -> int:
    from .core import outputs

    # Every output is checked before the run: a bad one refuses the run, and no file
    # is touched until every output is ready (outputs.write_all).
    targets = outputs.check_all(
        [("--json", args.json), ("--followers", args.followers), ("--trajectory", args.trajectory)]
    )
    s = build_scenario(args)
    from .core import report
    from .core.simulation import heap_refusal, simulate

    why = heap_refusal(s.n_followers, s.method, args.solver)
    if why is not None:
        raise CliError(f"--solver heap: {why}; use --solver exact")

    log.info(
        "scenario %r: %d followers, method %s, solver %s, seed %d",
        s.name,
        s.n_followers,
        s.method,
        s.solver,
        s.seed,
    )
    run = simulate(s)
    log.debug("timings: %s", ", ".join(f"{k} {v:.3f} s" for k, v in run.timings.items()))
    make = {
        "--json": report.report_json,
        "--followers": report.followers_csv,
        "--trajectory": report.trajectory_csv,
    }
    outputs.write_all([(t, make[t.label](run)) for t in targets])
    if not any(t.to_stdout for t in targets):
        m = run.metrics
        status = "success" if m.success else f"failed: {m.failure}"
        named = f"{run.method} ({run.solver})" if run.solver else run.method
        _say(
            f"{named}, {s.n_followers} followers: {status}; "
            f"completion {m.completion_time:.2f} s, efficiency {m.efficiency:.1f} %, "
            f"total path {m.total_path_length:.1f}, waits {m.waits}, "
            f"collisions {m.collisions}, min separation {m.min_separation:.1f}"
            + (f", obstacle contacts {m.obstacle_contacts}" if s.obstacles else "")
        )
    return 0


def _say(line: str) -> None:
    # A failed write is kept by the guard on sys.stdout and said once, at the end (main).
    print(line, flush=True)


def _positive_int(text: str) -> int:
    return _whole(text, 1, 1_000_000)


class _NamedFlag(argparse.Action):
    """Store the value, and which of the option's names was typed (``args.<dest>_flag``),
    so a refusal names the option as the user wrote it."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        setattr(namespace, self.dest, values)
        setattr(namespace, f"{self.dest}_flag", option_string or self.option_strings[0])


def _ints(text: str, flag: str = "--followers") -> list[int]:
    from .core.scenario import MAX_FOLLOWERS

    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        lo, sep, hi = part.partition("-")
        ok = lo.strip().isdigit() and (not sep or hi.strip().isdigit())
        if not ok or len(lo) > 6 or len(hi) > 6:
            raise CliError(f"{flag}: {_short(part)} is not a number or a range like 3-7")
        a, b = int(lo), int(hi) if sep else int(lo)
        if b < a:
            raise CliError(f"{flag}: empty range {part!r}")
        if a < 1 or b > MAX_FOLLOWERS:
            raise CliError(f"{flag}: {part!r} is outside 1..{MAX_FOLLOWERS}")
        out.extend(range(a, b + 1))
    return out


def _floats(flag: str, text: str) -> list[float]:
    import math

    out: list[float] = []
    if not text.replace(",", "").strip():  # no item at all: refused where the option is read
        return out
    for v in text.split(","):
        if not v.strip():
            raise CliError(f"{flag}: an empty item in {_short(text)}")
        try:
            value = float(v)
        except ValueError:
            raise CliError(f"{flag}: {_short(v)} is not a number") from None
        if not math.isfinite(value):
            raise CliError(f"{flag}: {_short(v)} is not a finite number")
        out.append(value)
    return out


def _counts(flag: str, text: str) -> list[int]:
    out = []
    for v in text.split(","):
        v = v.strip()
        if not v:
            continue
        if not v.isdigit() or len(v) > 6:
            raise CliError(f"{flag}: {_short(v)} is not a whole number of obstacles")
        out.append(int(v))
    return out


def _words(text: str, flag: str) -> list[str]:
    words = [v.strip() for v in text.split(",")]
    if any(words) and not all(words):  # no word at all: refused where the option is read
        raise CliError(f"{flag}: an empty item in {_short(text)}")
    return [w for w in words if w]


def experiment_grid(args: argparse.Namespace) -> dict[str, list]:
    """The grid a `polyform experiment` asks for: a preset, then the flags on top."""
    from .core.experiments import PRESETS
    from .core.scenario import parse_value

    grid: dict[str, list] = {}
    if args.preset:
        grid.update({k: list(v) for k, v in PRESETS[args.preset].items()})
    if args.robots is not None:
        grid["robots"] = _ints(args.robots, getattr(args, "robots_flag", "--followers"))
    if args.spread is not None:
        grid["spread"] = _floats("--spread", args.spread)
    if args.lidar_step is not None:
        grid["lidar.step_deg"] = _floats("--lidar-step", args.lidar_step)
    if args.method is not None:
        grid["method"] = _words(args.method, "--method")
    if args.solver is not None:
        grid["solver"] = _words(args.solver, "--solver")
    if args.estimator is not None:
        grid["estimator"] = _words(args.estimator, "--estimator")
    if args.noise is not None:
        grid["lidar.noise_frac"] = _floats("--noise", args.noise)
    if args.obstacles is not None:
        grid["obstacles"] = _counts("--obstacles", args.obstacles)
    for pair in args.grid:
        field, sep, values = pair.partition("=")
        if not sep or not field.strip():
            raise CliError(f"--grid needs FIELD=V1,V2,... (got {_short(pair)})")
        grid[field.strip()] = [parse_value(v) for v in values.split(",") if v.strip()]
    if not grid:
        raise CliError("nothing to sweep: give --preset or grid flags such as --followers 3-7")
    for name, vals in grid.items():
        if not vals:
            raise CliError(f"{name}: empty list of values")
    return grid


def _cmd_experiment(args: argparse.Namespace) -> int:
    import time
    from pathlib import Path

    from .core import experiments as ex
    from .core import outputs, results
    from .core import scenario as sc

    # The output first: a folder, a device or an unwritable place is refused before a
    # lock, a .partial file or a worker exists.
    target = outputs.check(args.out, label="--out")
    if target.in_place or target.path is None:
        raise CliError(
            f"--out {args.out}: must be a regular file (the sweep keeps "
            f"{Path(args.out).name}.partial and .lock beside it)"
        )
    # The file itself, not a link to it: the lock, the .partial file and the provenance
    # are named after the file, so a sweep through a link and one through the file are
    # one sweep (the second is refused), and the provenance stays beside its CSV.
    out = target.path
    if os.path.islink(args.out):
        log.info("--out %s is a link to %s", args.out, out)
    outputs.check(results.provenance_path(out), label="--out")
    base = sc.load(args.base) if args.base else sc.default_scenario()
    if args.profile:
        base = sc.apply_profile(base, args.profile)
    exp = ex.make_experiment(experiment_grid(args), args.trials, args.seed, base)
    partial = out.with_name(out.name + ".partial")
    with ex.SweepLock(out):
        rows = _resumed_rows(ex, results, exp, out, partial) if args.resume else []
        if not args.resume:
            for p in (partial, results.provenance_path(partial)):
                p.unlink(missing_ok=True)
        return _sweep(ex, exp, args, out, partial, rows, time.perf_counter())


def _resumed_rows(ex, results, exp, out, partial) -> list[dict]:  # noqa: ANN001
    """The rows of ``out`` and ``out.partial`` that belong to ``exp``, checked."""
    rows: list[dict] = []
    for p in (out, partial):
        if not p.exists():
            continue
        found = results.read_provenance(p)
        text = results.read_text(p)
        if found is None and text.strip():
            raise CliError(
                f"resume: {p} has no provenance file ({results.provenance_path(p).name}), "
                "so it cannot be told apart from another experiment's; move it away "
                "or run without --resume"
            )
        if text.strip():
            # A sweep killed mid-write leaves a last line without its newline.
            rows += ex.read_csv(exp, text, found=found, source=str(p), drop_cut_last_line=True)
    unique = {ex.row_key(r, exp.columns): r for r in rows}
    return list(unique.values())


def _sweep(ex, exp, args, out, partial, rows, started) -> int:  # noqa: ANN001
    import time

    from tqdm import tqdm

    from .core import outputs, results

    skip = ex.done_keys(exp, rows)
    executor, close = ex.make_executor(args.executor, args.workers)
    todo = exp.size - len(skip)
    log.info(
        "%d configurations x %d trials = %d rows; %d already in %s, %d to run (executor %s)",
        len(exp.configurations()),
        exp.trials,
        exp.size,
        len(skip),
        out,
        todo,
        args.executor or "process",
    )
    stopped: BaseException | None = None  # an interruption, or a SweepError
    try:
        outputs.write_text(results.provenance_path(partial), ex.provenance_json(exp))
        with (
            partial.open("a", encoding="utf-8", newline="") as stream,
            tqdm(total=todo, unit="trial", disable=args.quiet, file=sys.stderr) as bar,
        ):
            if stream.tell() == 0:
                # The header first, so a sweep killed outright can still be resumed.
                stream.write(ex.rows_to_csv(exp, []))
                stream.flush()
            gen = ex.run_experiment(exp, executor, skip=skip, batch_size=args.batch)
            try:
                for prog in gen:
                    rows.extend(prog.rows)
                    stream.write(ex.rows_to_csv(exp, prog.rows).split("\n", 1)[1])
                    stream.flush()
                    bar.update(len(prog.rows))
            except (KeyboardInterrupt, ex.SweepError) as exc:
                stopped = exc
                gen.close()
    except KeyboardInterrupt as exc:
        stopped = exc
    except OSError as exc:
        raise CliError(f"cannot write {partial}: {exc.strerror or exc}") from None
    finally:
        close()
    ex.write_results(out, exp, rows)
    for p in (partial, results.provenance_path(partial)):
        p.unlink(missing_ok=True)
    elapsed = time.perf_counter() - started
    kept = f"{len(rows)} of {exp.size} rows are in {out}"
    again = f"run again with --resume to finish: {_resume_command()}"
    if isinstance(stopped, ex.SweepError):
        if isinstance(stopped, ex.TrialError) and stopped.detail:
            log.debug("the trial's traceback:\n%s", stopped.detail)
        print(
            f"polyform: error: {_one_line(str(stopped), 2000)}; {kept} ({again})", file=sys.stderr
        )
        return EXIT_FAILED
    if stopped is not None:
        print(f"polyform: interrupted; {kept} ({again})", file=sys.stderr)
        return EXIT_TERMINATED if isinstance(stopped, Terminated) else EXIT_INTERRUPTED
    if not args.quiet:
        ran = len(rows) - len(skip)
        failed = sum(1 for r in rows if str(r.get("failure", "")).startswith("cannot set up"))
        note = f"; {failed} could not be set up (see their failure column)" if failed else ""
        print(f"{len(rows)} rows in {out} ({ran} run in {elapsed:.1f} s){note}", file=sys.stderr)
    return 0


def _resume_command() -> str:
    """The command line that continues this sweep: the same arguments with --resume."""
    import shlex

    argv = list(_ARGV) if _ARGV is not None else sys.argv[1:]
    if "--resume" not in argv:
        argv.append("--resume")
    return shlex.join(["polyform", *argv])


def _cmd_figure(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .core import outputs, results

    path = Path(args.csv)
    if Path(args.out).suffix.lower() not in (".pdf", ".svg", ".png"):
        raise CliError(f"--out: {Path(args.out).name} must end in .pdf, .svg or .png")
    import importlib.util

    if importlib.util.find_spec("matplotlib") is None:  # the standalone app leaves it out
        raise CliError(
            "figure needs matplotlib, which is not installed here (the standalone app "
            "leaves it out): pip install matplotlib, or install polyform-sim from its wheel"
        )
    outputs.check(args.out, label="--out")
    from .figure import MAX_TITLE, check_title, figure_from_csv

    if args.title is not None:
        check_title(args.title, "--title")
    # Columns, cell types and provenance, each refusal naming the file and the line.
    data = results.read(path)
    if not data.rows:
        raise CliError(f"{path}: the CSV has no rows")

    log.info("drawing %s from %s", args.out, path)
    title = args.title or path.stem[:MAX_TITLE]  # a long file name is cut, not refused
    figure_from_csv(results.read_text(path), args.out, title=title)
    return 0


def _cmd_samples(args: argparse.Namespace) -> int:
    from .samples import copy_samples, sample_scenarios

    if args.copy is not None:
        # All or nothing: every destination is checked and written to a temporary name
        # before any is renamed into place (samples.copy_samples).
        copied = copy_samples(args.copy)
        for path in copied:
            print(path)
        log.info("copied %d samples to %s", len(copied), args.copy)
        return 0
    for title, path in sample_scenarios():
        print(f"{path.name:28s} {title}")
    return 0


def _cmd_summary(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .core import results
    from .core import summary as sm

    path = Path(args.csv)
    # Columns, cell types and provenance, as `figure` checks them: one line naming the
    # file and the line.
    if not results.read(path).rows:
        raise CliError(f"{path}: the CSV has no rows")
    text = results.read_text(path)
    try:
        cols, rows = sm.parse_csv(text)
    except ValueError as exc:
        raise CliError(f"{path}: {exc}") from None
    config = sm.config_columns(cols)
    by = config if args.by is None else _words(args.by, "--by")
    if not by:
        raise CliError(f"--by: names no column (got {_short(args.by)}; {', '.join(config)})")
    for b in by:
        if b not in config:
            raise CliError(f"--by: {_short(b)} is not a configuration column ({', '.join(config)})")
    if len(set(by)) != len(by):
        raise CliError(f"--by: a column is named twice (got {_short(args.by)})")
    table = args.table or ("groups" if args.format == "csv" else "both")
    parts: list[str] = []
    if args.profile:
        from .core.profiles import settings_line

        parts.append(settings_line(args.profile, config) + "\n")
    groups = sm.group_summary(rows, by)
    pairs = sm.paired_comparisons(rows, by, config) if table != "groups" else []
    if args.format == "csv":
        if table != "paired":
            parts.append(sm.as_csv(groups, [*by, *sm.GROUP_COLUMNS]))
        if table != "groups":
            pair_by = [b for b in by if b != "method"]
            parts.append(sm.as_csv(pairs, [*pair_by, *sm.PAIRED_COLUMNS]))
    else:
        fmt = sm.as_markdown if args.format == "markdown" else sm.as_text
        if table != "paired":
            parts.append(fmt(sm.group_table(groups, by)))
        if table != "groups":
            if pairs:
                parts.append(fmt(sm.paired_table(pairs, by)))
            elif table == "paired":
                if "method" not in config:
                    raise CliError("--table paired: the CSV has no method column to pair on")
                methods = sorted({str(r["method"]) for r in rows})
                raise CliError(
                    f"--table paired: the CSV has one method ({', '.join(methods)}); pairs need two"
                )
    sys.stdout.write("\n".join(parts))  # a failed write is said once, by main
    return 0


PROFILE_HELP = (
    "set every field of a profile before --set: polyform (our default) or paper "
    "(the paper's estimator, exact ranges)"
)


# = core.plugins.GROUP, not imported from there: that module loads numpy, and --help
# must answer without it.
_PLUGIN_GROUP = "polyform.methods"


def _method_names() -> str:
    """The built-in methods and the installed plugins' (by their entry-point names, so the
    plugins are not imported for --help; methods registered in this process too)."""
    from importlib import metadata

    plugins = sys.modules.get("polyform_gui.core.plugins")
    if plugins is not None:
        names = list(plugins.listed_names())
    else:
        names = list(METHODS)
        names += sorted({ep.name for ep in metadata.entry_points(group=_PLUGIN_GROUP)} - set(names))
    return ", ".join(names)


def make_parser() -> argparse.ArgumentParser:
    """The ``polyform`` argument parser, every subcommand with its options."""
    from . import __version__

    parser = _Parser(prog="polyform", description=__doc__.split("\n")[0])
    parser.add_argument("--version", action="version", version=f"polyform {__version__}")
    add_logging_options(parser)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="run one scenario end to end and report it")
    run.add_argument("scenario", nargs="?", help="scenario JSON, TOML or YAML (default: built-in)")
    run.add_argument("--method", metavar="M", help=f"method: {_method_names()}")
    run.add_argument("--solver", choices=SOLVERS)
    run.add_argument("--seed", type=_seed, help="sensor-noise seed (and layout seed with --random)")
    run.add_argument("--profile", choices=PROFILES, help=PROFILE_HELP)
    run.add_argument(
        "--random", type=_followers, metavar="N", help="a random layout of N followers"
    )
    run.add_argument(
        "--spread", type=_finite, help="side of the random square, with --random (default 200)"
    )
    run.add_argument(
        "--obstacles",
        type=_obstacle_count,
        metavar="K",
        help="K random obstacles in place of the scenario's, drawn from --seed",
    )
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="override a scenario field by its dotted JSON path, e.g. lidar.step_deg=2",
    )
    run.add_argument("--json", metavar="PATH", help="write the JSON report ('-' = stdout)")
    run.add_argument("--followers", metavar="PATH", help="write the per-follower CSV")
    run.add_argument("--trajectory", metavar="PATH", help="write the trajectory CSV")
    run.set_defaults(func=_cmd_run)

    exp = sub.add_parser("experiment", help="sweep a grid of settings over seeded trials")
    exp.add_argument("--preset", choices=("fig10a", "fig10b", "fig10c", "fig10d"))
    exp.add_argument("--profile", choices=PROFILES, help=PROFILE_HELP)
    exp.add_argument(
        "--followers",
        "--robots",
        dest="robots",
        action=_NamedFlag,
        help="numbers of followers: 3-7 or 3,5,7 (--robots, the CSV column's name, is the "
        "same option)",
    )
    exp.add_argument("--spread", help="sides of the random square: 100,150,200")
    exp.add_argument("--lidar-step", help="LIDAR angular steps in degrees: 1,2,3")
    exp.add_argument("--method", help=f"methods: {_method_names()}")
    exp.add_argument("--solver", help="solvers: heap,exact")
    exp.add_argument("--estimator", help="estimators: fit,paper")
    exp.add_argument("--noise", help="LIDAR range noise fractions: 0,0.01")
    exp.add_argument("--obstacles", help="random obstacles per trial: 0,2,5,10")
    exp.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="FIELD=V1,V2",
        help="sweep any scenario field by its dotted JSON path",
    )
    exp.add_argument("--trials", type=_positive_int, default=200, help="trials per configuration")
    exp.add_argument("--seed", type=_seed, default=1, help="experiment seed")
    exp.add_argument("--base", help="scenario file whose settings the trials start from")
    exp.add_argument("--out", required=True, help="CSV to write")
    exp.add_argument(
        "--workers", type=_positive_int, help="worker processes (default: one per core)"
    )
    exp.add_argument("--executor", help="process, inline, dask-local or dask://HOST:PORT")
    exp.add_argument("--resume", action="store_true", help="skip rows already in --out")
    exp.add_argument(
        "--batch", type=_positive_int, default=8, help="trials per task sent to a worker"
    )
    exp.add_argument("--quiet", action="store_true", help="no progress bar")
    exp.set_defaults(func=_cmd_experiment)

    fig = sub.add_parser("figure", help="draw the summary plots of an experiment CSV")
    fig.add_argument("csv")
    fig.add_argument("--out", required=True, help="PDF, SVG or PNG to write (by extension)")
    fig.add_argument("--title", help="title above the plots")
    fig.set_defaults(func=_cmd_figure)

    smp = sub.add_parser(
        "samples", help="list the sample scenarios shipped with the package, or copy them"
    )
    smp.add_argument("--copy", metavar="DIR", help="copy every sample into DIR (made if missing)")
    smp.set_defaults(func=_cmd_samples)

    summ = sub.add_parser(
        "summary", help="intervals per group and paired method comparisons of an experiment CSV"
    )
    summ.add_argument("csv")
    summ.add_argument(
        "--by",
        metavar="FIELD,...",
        help="group by these configuration columns (default: all of them)",
    )
    summ.add_argument("--format", choices=("text", "csv", "markdown"), default="text")
    summ.add_argument(
        "--table",
        choices=("groups", "paired", "both"),
        help="which tables (default: both; groups only with --format csv)",
    )
    summ.add_argument(
        "--profile",
        choices=PROFILES,
        help="name the profile the sweep ran with, and its settings, above the tables",
    )
    summ.set_defaults(func=_cmd_summary)

    from .ui.commands import add_commands  # render, animate: Qt loads only when they run

    add_commands(sub)
    # Their arguments are checked here, before Qt loads and before any work.
    for name, check in (("render", check_render_args), ("animate", check_animate_args)):
        command = sub.choices[name]
        command.set_defaults(func=_checked(check, command.get_default("func")))
    from .replay_cli import add_replay  # real sweeps: ROS bags, RPLIDAR CSV, scan JSON

    add_replay(sub)
    return parser


# --------------------------------------------------------------------- render, animate

#: Sides of a rendered arena or an animation frame, in pixels (the app's largest
#: screenshot; a larger image exhausts the image memory).
PICTURE_SIDES = (16, 8192)
#: Frames per second of `polyform animate`.
FPS_RANGE = (0.1, 240.0)


def _checked(check, run):  # noqa: ANN001, ANN202
    def checked(args: argparse.Namespace) -> int:
        check(args)
        return int(run(args))

    return checked


def _number(flag: str, value: float, lo: float, hi: float | None = None) -> None:
    import math

    if math.isnan(value) or math.isinf(value):
        raise CliError(f"{flag}: must be a finite number (got {value})")
    if value < lo:
        raise CliError(f"{flag}: must be at least {lo:g} (got {value})")
    if hi is not None and value > hi:
        raise CliError(f"{flag}: must be at most {hi:g} (got {value})")


def picture_size(text: str) -> tuple[int, int]:
    """``--size WxH``: whole numbers of pixels, each side in `PICTURE_SIDES`."""
    lo, hi = PICTURE_SIDES
    w, sep, h = text.strip().lower().partition("x")
    w, h = w.strip(), h.strip()
    if not (sep and w.isdigit() and h.isdigit() and len(w) <= 6 and len(h) <= 6):
        raise CliError(f"--size: use WIDTHxHEIGHT in pixels, e.g. 900x900 (got {_short(text)})")
    size = int(w), int(h)
    if not all(lo <= v <= hi for v in size):
        raise CliError(f"--size: each side must be in {lo}..{hi} pixels (got {_short(text)})")
    return size


def check_render_args(args: argparse.Namespace) -> None:
    """``render``: --time is a finite number >= 0 (seconds, a share of the sweep, or a
    Heap candidate's index, as in polyform-gui), --size in `PICTURE_SIDES`."""
    if args.time is not None:
        _number("--time", args.time, 0.0)
    picture_size(args.size)


def check_animate_args(args: argparse.Namespace) -> None:
    """``animate``: --fps in `FPS_RANGE`, --size in `PICTURE_SIDES`."""
    import math

    if math.isfinite(args.fps) and args.fps <= 0:
        raise CliError(f"--fps: must be above 0 (got {args.fps})")
    _number("--fps", args.fps, *FPS_RANGE)
    picture_size(args.size)


def add_logging_options(parser: argparse.ArgumentParser) -> None:
    """``-v/--verbose`` (repeat for debug) and ``--log-file``; shared with polyform-gui."""
    parser.add_argument(
        "-v",
        "--verbose",
        action="count",
        default=0,
        help="log progress to stderr (-v: info, -vv: debug)",
    )
    parser.add_argument("--log-file", metavar="PATH", help="also write the log (debug) to PATH")


class _LogFile(logging.Handler):
    """The --log-file handler: each record written at once, unbuffered (so what is in the
    file is what was said, and nothing waits to fail at exit); a failed write is kept
    (`failed`) and said once by the command line, and nothing more is written, instead
    of logging's "--- Logging error ---" traceback at every record."""

    def __init__(self, path: str) -> None:
        super().__init__()
        self.baseFilename = path  # noqa: N815 - logging.FileHandler's name
        self.failed: OSError | None = None
        self._fd: int | None = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)

    def emit(self, record: logging.LogRecord) -> None:
        if self.failed is not None or self._fd is None:
            return
        try:
            data = memoryview((self.format(record) + "\n").encode("utf-8", "replace"))
            while data:
                data = data[os.write(self._fd, data) :]
        except OSError as exc:
            self.failed = exc

    def close(self) -> None:
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.close(self._fd)
            self._fd = None
        super().close()


class _Console(logging.StreamHandler):
    """Log lines on stderr; one that cannot be written is dropped (there is nowhere left
    to say so)."""

    def handleError(self, record: logging.LogRecord) -> None:  # noqa: N802
        pass


def configure_logging(verbose: int, log_file: str | None) -> None:
    """The ``polyform`` logger: warnings by default, more with -v; a file gets everything.

    The log file's first line is written and flushed here, so a file that cannot be
    written (a folder, a read-only place, a full device) is refused before any work."""
    root = logging.getLogger("polyform")
    for handler in list(root.handlers):
        root.removeHandler(handler)
        handler.close()
    level = logging.WARNING if verbose <= 0 else logging.INFO if verbose == 1 else logging.DEBUG
    fmt = logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s")
    console = _Console(sys.stderr)
    console.setLevel(level)
    console.setFormatter(logging.Formatter("%(name)s: %(message)s"))
    root.addHandler(console)
    root.setLevel(level)
    root.propagate = False
    if log_file is None:
        return
    if not log_file:
        raise CliError("--log-file: the path is empty")
    if os.path.isdir(log_file):
        raise CliError(f"--log-file: cannot write {log_file}: it is a folder")
    try:
        handler = _LogFile(log_file)
    except OSError as exc:
        raise CliError(f"--log-file: cannot write {log_file}: {exc.strerror or exc}") from None
    handler.setLevel(logging.DEBUG)
    handler.setFormatter(fmt)
    root.addHandler(handler)
    root.setLevel(logging.DEBUG)
    from . import __version__

    # The first line goes to the file alone, so a refusal is the only line on stderr.
    first = root.makeRecord(
        root.name,
        logging.DEBUG,
        __file__,
        0,
        "polyform %s: %s",
        (__version__, " ".join(sys.argv[1:] if _ARGV is None else _ARGV)),
        None,
    )
    handler.handle(first)
    if handler.failed is None and first.levelno >= console.level:
        console.handle(first)
    if handler.failed is not None:
        why = handler.failed.strerror or str(handler.failed)
        root.removeHandler(handler)
        handler.close()
        raise CliError(f"--log-file: cannot write {log_file}: {why}")


def log_file_error() -> str | None:
    """Why the --log-file could not be written during the run, if it could not."""
    for handler in logging.getLogger("polyform").handlers:
        if isinstance(handler, _LogFile) and handler.failed is not None:
            return f"--log-file {handler.baseFilename}: {handler.failed.strerror or handler.failed}"
    return None


class _Guarded:
    """sys.stdout or sys.stderr while a command runs: the first write that fails is kept
    (`error`) and the output after it dropped, so the failure is said once, at the end,
    instead of a traceback where it happened or an "Exception ignored" at exit."""

    def __init__(self, stream: object) -> None:
        self._stream = stream  # None when the process started with the descriptor closed
        self.error: OSError | None = None

    def _do(self, method: str, *args: object) -> object:
        if self.error is None:
            if self._stream is None:
                if args and args[0]:  # something to write, and nowhere to write it
                    self.error = OSError(errno.EBADF, os.strerror(errno.EBADF))
                return None
            try:
                return getattr(self._stream, method)(*args)
            except OSError as exc:
                self.error = exc
        return None

    def write(self, text: str) -> int:
        self._do("write", text)
        return len(text)

    def flush(self) -> None:
        self._do("flush")

    def fileno(self) -> int:
        if self._stream is None:
            raise OSError(errno.EBADF, os.strerror(errno.EBADF))
        return int(self._stream.fileno())  # type: ignore[attr-defined]

    @property
    def buffer(self) -> object:
        return getattr(self._stream, "buffer", None)

    def isatty(self) -> bool:
        try:
            return bool(self._stream.isatty())  # type: ignore[attr-defined]
        except (AttributeError, OSError, ValueError):
            return False

    def __getattr__(self, name: str) -> object:
        return getattr(self._stream, name)


def _silence(stream: object) -> None:
    """Point a failed stream's descriptor at /dev/null, so that what is left in its buffer
    goes nowhere at exit instead of failing again (Python would say so, and exit 120)."""
    try:
        fd = stream.fileno()  # type: ignore[attr-defined]
    except (AttributeError, OSError, ValueError):
        return
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, fd)
        os.close(null)
    except OSError:
        pass


_ARGV: list[str] | None = None  # the arguments of the command running (for --resume)


def _on_sigterm(signum: int, frame: object) -> None:
    raise Terminated


def main(argv: Sequence[str] | None = None) -> int:
    """The ``polyform`` command; returns its exit code (see the module's docstring)."""
    global _ARGV
    _ARGV = list(sys.argv[1:] if argv is None else argv)
    real_out, real_err = sys.stdout, sys.stderr
    out, err = _Guarded(real_out), _Guarded(real_err)
    sys.stdout, sys.stderr = out, err
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if in_main else None
    try:
        code = _main(_ARGV)
        out.flush()
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        sys.stdout, sys.stderr = real_out, real_err
    failed = out.error
    if failed is not None:
        _silence(real_out)
        if failed.errno == errno.EPIPE:  # the reader left (| head): quietly, as by SIGPIPE
            code = EXIT_BROKEN_PIPE
        else:
            _complain(err, f"polyform: write error: {failed.strerror or failed}")
            code = EXIT_FAILED if code in (0, EXIT_FAILED) else code
    if err.error is not None:
        _silence(real_err)
    return code


def _complain(err: _Guarded, line: str) -> None:
    err.write(line + "\n")
    err.flush()


#: Input paths by their attribute and how the command line names them (the outputs are
#: checked by `core.outputs`).
_INPUT_PATHS = (("scenario", "SCENARIO"), ("base", "--base"), ("csv", "CSV"))


def _check_input_paths(args: argparse.Namespace) -> None:
    """An empty input path is refused (it would mean the built-in default, or ".")."""
    for attr, flag in _INPUT_PATHS:
        if getattr(args, attr, None) == "":
            raise CliError(f"{flag}: the path is empty")


#: What a command writes, by attribute and flag (str values only: replay's --followers
#: is a count); beside an experiment's --out its provenance file.
_OUTPUT_PATHS = (("json", "--json"), ("followers", "--followers"), ("trajectory", "--trajectory"),
                 ("out", "--out"), ("screenshot", "--screenshot"))  # fmt: skip


def _same_path(a: str, b: str) -> bool:
    """Whether ``a`` and ``b`` are one regular file (or will be: one that is not there
    yet, under one real path). Devices and pipes (/dev/stdout, /dev/null) are written in
    place, never replaced, so two names of one are no collision."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:  # one of them is not there (yet)
        return os.path.realpath(a) == os.path.realpath(b)
    return stat.S_ISREG(sa.st_mode) and os.path.samestat(sa, sb)


def _paths(args: argparse.Namespace) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """(what the command reads, what it writes) as (flag, path) pairs."""
    reads: list[tuple[str, str]] = []
    replay = getattr(args, "logs", None) is not None
    for attr, flag in _INPUT_PATHS:
        path = getattr(args, attr, None)
        if isinstance(path, str) and path:
            reads.append(("--scenario" if replay and attr == "scenario" else flag, path))
            if attr == "csv":
                reads.append((flag, path + ".provenance.json"))
    for path in getattr(args, "logs", None) or ():
        reads.append(("LOG", path))
    leader = getattr(args, "leader", None)
    if isinstance(leader, str) and os.path.isfile(leader):
        reads.append(("--leader", leader))
    writes: list[tuple[str, str]] = []
    for attr, flag in _OUTPUT_PATHS:
        path = getattr(args, attr, None)
        if isinstance(path, str) and path and path != "-":
            writes.append((flag, path))
            if attr == "out" and getattr(args, "trials", None) is not None:
                writes.append((flag, path + ".provenance.json"))
    return reads, writes


def check_collisions(args: argparse.Namespace) -> None:
    """No output over an input, and no --log-file over either (`polyform` and
    `polyform-gui`): the log is opened, to append, before anything is read, and an output
    replaces its file. A refusal is a `CliError` naming both."""
    reads, writes = _paths(args)
    for wflag, w in writes:
        for rflag, r in reads:
            if _same_path(w, r):
                raise CliError(f"{wflag} {w}: the same file as {rflag} {r}, which is read")
    log = getattr(args, "log_file", None)
    if log:
        for flag, path in reads + writes:
            if _same_path(log, path):
                raise CliError(f"--log-file {log}: the same file as {flag} {path}")


def _main(argv: list[str]) -> int:
    parser = make_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and refused arguments
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    try:
        _check_input_paths(args)
        check_collisions(args)
        configure_logging(args.verbose, args.log_file)
        code = int(args.func(args))
        why = log_file_error()
        if why is not None:
            print(f"polyform: write error: {why}", file=sys.stderr)
            return code or EXIT_FAILED
        return code
    except StdoutError as exc:  # said once, by main, with any other failed write
        guard = sys.stdout
        if isinstance(guard, _Guarded) and guard.error is None:
            guard.error = exc
        return EXIT_FAILED
    except (CliError, ValueError, OSError) as exc:
        # ScenarioError, FormationError, ExperimentError, ResultsError are ValueErrors;
        # OutputError is an OSError: each is one line naming the field, file or path.
        print(f"polyform: error: {_one_line(str(exc), 2000)}", file=sys.stderr)
        return EXIT_USAGE
    except RecursionError:
        print("polyform: error: the input is nested too deeply", file=sys.stderr)
        return EXIT_USAGE
    except Terminated:
        print("polyform: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("polyform: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
