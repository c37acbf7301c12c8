"""`polyform`: the headless command line over the same core as the app.

    polyform run [SCENARIO.json] [--profile paper|polyform] [--method M]
                 [--solver heap|exact] [--seed N]
                 [--random N [--spread S]] [--set FIELD=VALUE ...]
                 [--json PATH|-] [--followers PATH.csv] [--trajectory PATH.csv]

    polyform experiment [--preset fig10a|fig10b|fig10c|fig10d] [--profile P] [--robots 3-7]
                 [--spread 100,150,200] [--lidar-step 1,2,3] [--method M,...]
                 [--grid FIELD=V1,V2 ...] [--trials N] [--seed N] --out results.csv
                 [--workers N] [--executor process|inline|dask-local|dask://HOST:PORT]
                 [--resume]

    polyform figure results.csv --out fig.pdf|fig.svg|fig.png

    polyform samples [--copy DIR]

    polyform --version;  polyform -v|--verbose ... ;  polyform --log-file PATH ...

    polyform summary results.csv [--by FIELD,...] [--format text|csv|markdown]
                 [--table groups|paired|both] [--profile NAME]
    polyform render [SCENARIO.json] --phase P --time T --out arena.png|svg|pdf
    polyform animate [SCENARIO.json] --out run.mp4|run.gif [--fps F] [--phase execute|scan]

Bad arguments and bad files end with one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

import numpy as np

from .core import scenario as sc
from .core.formation import FormationError
from .core.plugins import method_names

EXIT_USAGE = 2

log = logging.getLogger("polyform")


class CliError(Exception):
    """A user error: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _write(path: str, text: str) -> None:
    if path == "-":
        sys.stdout.write(text)
        return
    try:
        sc.atomic_write_text(path, text)
    except OSError as exc:
        raise CliError(f"cannot write {path}: {exc.strerror or exc}") from None


def _overrides(pairs: Sequence[str]) -> dict[str, str]:
    out = {}
    for pair in pairs:
        field, sep, value = pair.partition("=")
        if not sep or not field:
            raise CliError(f"--set needs FIELD=VALUE (got {pair!r})")
        out[field.strip()] = value
    return out


def build_scenario(args: argparse.Namespace) -> sc.Scenario:
    """The scenario a `run` asks for: a file, a random layout, or the built-in default."""
    if args.scenario and args.random is not None:
        raise CliError("give a scenario file or --random N, not both")
    if args.random is not None:
        seed = 0 if args.seed is None else args.seed
        s = sc.random_scenario(args.random, args.spread, np.random.default_rng(seed))
    elif args.scenario:
        s = sc.load(args.scenario)
    else:
        s = sc.default_scenario()
    if args.profile:
        s = sc.apply_profile(s, args.profile)
    if args.seed is not None and args.random is None:
        s = dataclasses.replace(s, seed=args.seed)
    if args.method:
        s = dataclasses.replace(s, method=args.method)
    if args.solver:
        s = dataclasses.replace(s, solver=args.solver)
    if args.set:
        s = sc.apply_overrides(s, _overrides(args.set))
    return sc.validate(s)


def _cmd_run(args: argparse.Namespace) -> int:
    from .core import report
    from .core.simulation import simulate

    s = build_scenario(args)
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
    if args.json:
        _write(args.json, report.report_json(run))
    if args.followers:
        _write(args.followers, report.followers_csv(run))
    if args.trajectory:
        _write(args.trajectory, report.trajectory_csv(run))
    if args.json != "-":
        m = run.metrics
        status = "success" if m.success else f"failed: {m.failure}"
        named = f"{run.method} ({run.solver})" if run.solver else run.method
        print(
            f"{named}, {s.n_followers} followers: {status}; "
            f"completion {m.completion_time:.2f} s, efficiency {m.efficiency:.1f} %, "
            f"total path {m.total_path_length:.1f}, waits {m.waits}, "
            f"collisions {m.collisions}, min separation {m.min_separation:.1f}"
        )
    return 0


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1 (got {value})")
    return value


def _ints(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        lo, sep, hi = part.partition("-")
        try:
            if sep:
                a, b = int(lo), int(hi)
                if b < a:
                    raise CliError(f"--robots: empty range {part!r}")
                out.extend(range(a, b + 1))
            else:
                out.append(int(part))
        except ValueError:
            raise CliError(f"--robots: {part!r} is not a number or a range like 3-7") from None
    return out


def _floats(flag: str, text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise CliError(f"{flag}: {text!r} is not a comma-separated list of numbers") from None


def _words(text: str) -> list[str]:
    return [v.strip() for v in text.split(",") if v.strip()]


def experiment_grid(args: argparse.Namespace) -> dict[str, list]:
    """The grid a `polyform experiment` asks for: a preset, then the flags on top."""
    from .core.experiments import PRESETS

    grid: dict[str, list] = {}
    if args.preset:
        grid.update({k: list(v) for k, v in PRESETS[args.preset].items()})
    if args.robots:
        grid["robots"] = _ints(args.robots)
    if args.spread:
        grid["spread"] = _floats("--spread", args.spread)
    if args.lidar_step:
        grid["lidar.step_deg"] = _floats("--lidar-step", args.lidar_step)
    if args.method:
        grid["method"] = _words(args.method)
    if args.solver:
        grid["solver"] = _words(args.solver)
    if args.estimator:
        grid["estimator"] = _words(args.estimator)
    if args.noise:
        grid["lidar.noise_frac"] = _floats("--noise", args.noise)
    for pair in args.grid:
        field, sep, values = pair.partition("=")
        if not sep or not field:
            raise CliError(f"--grid needs FIELD=V1,V2,... (got {pair!r})")
        grid[field.strip()] = [sc._parse_value(v) for v in values.split(",") if v.strip()]
    if not grid:
        raise CliError("nothing to sweep: give --preset or grid flags such as --robots 3-7")
    for name, vals in grid.items():
        if not vals:
            raise CliError(f"{name}: empty list of values")
    return grid


def _cmd_experiment(args: argparse.Namespace) -> int:
    import time

    from tqdm import tqdm

    from .core import experiments as ex

    base = sc.load(args.base) if args.base else sc.default_scenario()
    if args.profile:
        base = sc.apply_profile(base, args.profile)
    exp = ex.make_experiment(experiment_grid(args), args.trials, args.seed, base)
    out = Path(args.out)
    partial = out.with_name(out.name + ".partial")
    rows: list[dict] = []
    if args.resume:
        for p in (out, partial):
            if p.exists():
                text = p.read_text(encoding="utf-8")
                # A sweep killed mid-write leaves a last line without its newline.
                text = text[: text.rfind("\n") + 1]
                if text:
                    rows += ex.read_csv(exp, text)
    elif partial.exists():
        partial.unlink()
    in_grid = {(*(str(v) for _, v in c), t) for c, t in exp.row_keys()}
    unique = {}
    for r in rows:
        key = ex.row_key(r, exp.columns)
        if key in in_grid:  # rows of a larger earlier sweep (more trials) are not this one's
            unique[key] = r
    rows = list(unique.values())
    skip = ex.done_keys(exp, rows)
    if not out.parent.exists():
        raise CliError(f"cannot write {out}: folder {out.parent} does not exist")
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
    interrupted = False
    started = time.perf_counter()
    try:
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
            except KeyboardInterrupt:
                interrupted = True
                gen.close()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        close()
    try:
        sc.atomic_write_text(out, ex.rows_to_csv(exp, rows))
    except OSError as exc:
        raise CliError(f"cannot write {out}: {exc.strerror or exc}") from None
    partial.unlink(missing_ok=True)
    elapsed = time.perf_counter() - started
    if interrupted:
        print(
            f"polyform: interrupted; {len(rows)} of {exp.size} rows are in {out} "
            "(run again with --resume to finish)",
            file=sys.stderr,
        )
        return 130
    if not args.quiet:
        ran = len(rows) - len(skip)
        print(f"{len(rows)} rows in {out} ({ran} run in {elapsed:.1f} s)", file=sys.stderr)
    return 0


def _cmd_figure(args: argparse.Namespace) -> int:
    from .figure import figure_from_csv

    path = Path(args.csv)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CliError(f"cannot read {path}: {exc.strerror or exc}") from None
    log.info("drawing %s from %s", args.out, path)
    figure_from_csv(text, args.out, title=args.title or path.stem)
    return 0


def _cmd_samples(args: argparse.Namespace) -> int:
    from .samples import copy_samples, sample_scenarios

    if args.copy:
        try:
            copied = copy_samples(args.copy)
        except OSError as exc:
            raise CliError(
                f"cannot copy the samples to {args.copy}: {exc.strerror or exc}"
            ) from None
        for path in copied:
            print(path)
        log.info("copied %d samples to %s", len(copied), args.copy)
        return 0
    for title, path in sample_scenarios():
        print(f"{path.name:28s} {title}")
    return 0


def _cmd_summary(args: argparse.Namespace) -> int:
    from .core import summary as sm

    path = Path(args.csv)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CliError(f"cannot read {path}: {getattr(exc, 'strerror', None) or exc}") from None
    try:
        cols, rows = sm.parse_csv(text)
    except ValueError as exc:
        raise CliError(f"{path}: {exc}") from None
    config = sm.config_columns(cols)
    by = _words(args.by) if args.by else config
    for b in by:
        if b not in config:
            raise CliError(f"--by: {b!r} is not a configuration column ({', '.join(config)})")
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
                raise CliError("--table paired: the CSV has no method column to pair on")
    sys.stdout.write("\n".join(parts))
    return 0


PROFILE_HELP = (
    "set every field of a profile before --set: polyform (our default) or paper "
    "(the paper's estimator, exact ranges)"
)


def make_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = _Parser(prog="polyform", description=__doc__.split("\n")[0])
    parser.add_argument("--version", action="version", version=f"polyform {__version__}")
    add_logging_options(parser)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="run one scenario end to end and report it")
    run.add_argument("scenario", nargs="?", help="scenario JSON (default: built-in)")
    run.add_argument("--method", choices=method_names(), help="built-in or plugin method")
    run.add_argument("--solver", choices=sc.SOLVERS)
    run.add_argument("--seed", type=int, help="sensor-noise seed (and layout seed with --random)")
    run.add_argument("--profile", choices=sc.PROFILES, help=PROFILE_HELP)
    run.add_argument("--random", type=int, metavar="N", help="a random layout of N followers")
    run.add_argument("--spread", type=float, default=200.0, help="side of the random square")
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
    exp.add_argument("--profile", choices=sc.PROFILES, help=PROFILE_HELP)
    exp.add_argument("--robots", help="numbers of followers: 3-7 or 3,5,7")
    exp.add_argument("--spread", help="sides of the random square: 100,150,200")
    exp.add_argument("--lidar-step", help="LIDAR angular steps in degrees: 1,2,3")
    exp.add_argument("--method", help="methods: " + ",".join(method_names()))
    exp.add_argument("--solver", help="solvers: heap,exact")
    exp.add_argument("--estimator", help="estimators: fit,paper")
    exp.add_argument("--noise", help="LIDAR range noise fractions: 0,0.01")
    exp.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="FIELD=V1,V2",
        help="sweep any scenario field by its dotted JSON path",
    )
    exp.add_argument("--trials", type=_positive_int, default=200, help="trials per configuration")
    exp.add_argument("--seed", type=int, default=1, help="experiment seed")
    exp.add_argument("--base", help="scenario JSON whose settings the trials start from")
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
        help="name the profile the sweep ran with, and its settings, above the tables",
    )
    summ.set_defaults(func=_cmd_summary)

    from .ui.commands import add_commands  # render, animate: Qt loads only when they run

    add_commands(sub)
    return parser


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


def configure_logging(verbose: int, log_file: str | None) -> None:
    """The ``polyform`` logger: warnings by default, more with -v; a file gets everything."""
    root = logging.getLogger("polyform")
    for handler in list(root.handlers):
        root.removeHandler(handler)
        handler.close()
    level = logging.WARNING if verbose <= 0 else logging.INFO if verbose == 1 else logging.DEBUG
    fmt = logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s")
    console = logging.StreamHandler(sys.stderr)
    console.setLevel(level)
    console.setFormatter(logging.Formatter("%(name)s: %(message)s"))
    root.addHandler(console)
    root.setLevel(level)
    if log_file:
        try:
            handler = logging.FileHandler(log_file, encoding="utf-8")
        except OSError as exc:
            raise CliError(f"--log-file: cannot write {log_file}: {exc.strerror or exc}") from None
        handler.setLevel(logging.DEBUG)
        handler.setFormatter(fmt)
        root.addHandler(handler)
        root.setLevel(logging.DEBUG)
    root.propagate = False


def main(argv: Sequence[str] | None = None) -> int:
    parser = make_parser()
    args = parser.parse_args(argv)
    try:
        configure_logging(args.verbose, args.log_file)
        log.debug("polyform %s", " ".join(sys.argv[1:] if argv is None else argv))
        return int(args.func(args))
    except (CliError, sc.ScenarioError, FormationError, ValueError, OSError) as exc:
        print(f"polyform: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("polyform: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
