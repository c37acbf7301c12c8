"""``polyform replay``: real sweeps (ROS bags, RPLIDAR CSV logs, scan JSON) through the
leader's identification and localisation.

    polyform replay LOG... --leader TOPIC|FILE [--radius R] [--json PATH|-] [--sweep K]
                    [--step DEG] [--no-bin] [--scenario FILE] [--followers N]
                    [--estimator fit|paper] [--dropout P]

cli.py adds the subcommand (`add_replay`); the readers and the replay are
`polyform_gui.core.replay`, imported only when the command runs, so ``polyform --help``
answers without numpy. Bad logs end with one line naming the file, the field and the
value, and exit code 2 (cli.main reports every ValueError so).
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
from typing import Any

log = logging.getLogger("polyform.replay")

#: What --radius is when neither it nor --scenario is given (cm, `RobotGeometry.radius`).
DEFAULT_RADIUS = 10.0


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive finite number (got {text!r})")
    from .core.scenario import MAX_LENGTH  # the scenario's bound on every length

    if value > MAX_LENGTH:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_LENGTH:g} (got {text!r})")
    return value


def _share(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1) (got {text!r})")
    return value


def _count(text: str) -> int:
    t = text.strip()
    if not t.isdigit() or len(t) > 9:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number >= 0")
    return int(t)


def add_replay(sub: Any) -> None:
    """Add ``replay`` to an argparse subparsers object."""
    p = sub.add_parser(
        "replay",
        help="localise the followers from real sweeps: ROS bags, RPLIDAR CSV logs, scan JSON",
        description="Read each robot's LIDAR log, take one complete sweep of each, and "
        "run the leader's identification and localisation on them. Poses are printed "
        "in the leader's frame (the leader at the origin heading +x), in cm and radians.",
    )
    p.add_argument(
        "logs",
        nargs="+",
        metavar="LOG",
        help="a ROS 1 bag, a ROS 2 bag (folder, metadata.yaml, .db3 or .mcap), an RPLIDAR "
        "CSV (scan,quality,angle_deg,distance_mm; one per robot) or a scan JSON",
    )
    p.add_argument(
        "--leader",
        required=True,
        metavar="TOPIC|FILE",
        help="the leader's topic, robot name or log file",
    )
    p.add_argument(
        "--radius",
        type=_positive,
        metavar="R",
        help=f"robot radius in cm (default: --scenario's, else {DEFAULT_RADIUS:g})",
    )
    p.add_argument("--json", metavar="PATH", help="write the poses as JSON ('-' = stdout)")
    p.add_argument(
        "--sweep",
        type=_count,
        default=0,
        metavar="K",
        help="take each robot's K-th complete sweep, counting from 0 (default: the first)",
    )
    p.add_argument(
        "--step",
        type=_positive,
        metavar="DEG",
        help="bin every sweep onto this step (default: --scenario's, else the logs' "
        "common step, else 1)",
    )
    p.add_argument(
        "--no-bin",
        dest="binning",
        action="store_false",
        help="refuse a sweep whose angles are off the step instead of binning it",
    )
    p.add_argument(
        "--scenario",
        metavar="FILE",
        help="take the robot radius, the LIDAR's step, noise and range window, the "
        "estimator and the number of followers from this scenario",
    )
    p.add_argument(
        "--followers",
        type=_count,
        metavar="N",
        help="the number of followers; logs of a different number are refused (a robot's "
        "log missing)",
    )
    p.add_argument("--estimator", choices=("fit", "paper"), help="disc-centre estimator")
    p.add_argument(
        "--dropout",
        type=_share,
        metavar="P",
        help="share of returns the sensor loses (default: as measured in the sweeps)",
    )
    p.set_defaults(func=cmd_replay)


def cmd_replay(args: argparse.Namespace) -> int:
    """``polyform replay``: localise the followers from recorded LIDAR logs; print the text
    report, unless ``--json`` goes to standard output. Returns the exit status, 0."""
    from .core import outputs
    from .core import replay as rp
    from .core.lidar import LidarSpec
    from .core.segmentation import RANGE_NOISE

    targets = outputs.check_all([("--json", args.json)])
    spec = LidarSpec()
    radius, estimator, step = args.radius, args.estimator, args.step
    noise = RANGE_NOISE
    followers: int | None = None
    if args.scenario:
        from .core import scenario as sc

        s = sc.load(args.scenario)
        spec, noise, followers = s.lidar, s.lidar.noise_frac, s.n_followers
        radius = s.robot.radius if radius is None else radius
        estimator = s.estimator if estimator is None else estimator
        step = s.lidar.step_deg if step is None else step
    streams = rp.read_logs(args.logs, spec, max_sweeps=args.sweep + 1)
    leader = rp.find_leader(streams, args.leader)
    if len(streams) < 2:
        raise rp.ScanError(streams[0].source, "", "is the only robot: give the followers' logs too")
    if args.followers is not None:
        followers, said = args.followers, "--followers"
    else:
        said = args.scenario or ""
    if followers is not None and len(streams) - 1 != followers:
        whose = "--followers says" if said == "--followers" else "the scenario has"
        raise rp.ScanError(
            "" if said == "--followers" else said,
            "followers",
            f"{whose} {followers} followers and the logs hold {len(streams) - 1} "
            f"({', '.join(st.source for i, st in enumerate(streams) if i != leader) or 'none'}): "
            "is a robot's log missing?",
        )
    sset = rp.scan_set(streams, leader, sweep=args.sweep, step_deg=step, binning=args.binning)
    for src, sw, b, skipped in zip(
        sset.sources, sset.sweeps, sset.binning, sset.skipped, strict=True
    ):
        if skipped:
            log.info("%s: %d incomplete revolution(s) skipped", src, skipped)
        if b.binned:
            log.info(
                "%s: %s binned onto the %g-degree step (%d readings merged, %d beams lost)",
                src,
                sw.where,
                sset.step_deg,
                b.merged,
                b.lost,
            )
    rep = rp.replay(
        sset,
        DEFAULT_RADIUS if radius is None else radius,
        estimator or "fit",
        range_noise=noise,
        dropout=args.dropout,
    )
    seen = len(rep.localization.clusters[0])
    if seen > sset.n_followers:
        log.warning(
            "the leader's sweep shows %d robot-sized discs and %d follower logs were "
            "given: a robot's log may be missing (or something robot-sized stands near)",
            seen,
            sset.n_followers,
        )
    outputs.write_all([(t, rp.replay_json(rep)) for t in targets])
    if not any(t.to_stdout for t in targets):
        try:
            sys.stdout.write(rp.replay_text(rep))
            sys.stdout.flush()
        except OSError as exc:
            raise outputs.OutputError(
                f"cannot write to standard output: {exc.strerror or exc}"
            ) from None
    return 0
