"""Regenerate docs/fig10/: the Fig. 10 sweeps under each profile, their plots, the manual's tables.

    python docs/fig10/make_figures.py            # or: make figures
    python docs/fig10/make_figures.py --tables-only   # redraw plots and tables from the CSVs

For each profile (polyform, paper) and each preset (fig10a-d) it runs
``polyform experiment --preset P --profile PROFILE --trials 200 --seed 1`` into
docs/fig10/PROFILE/P.csv, draws ``polyform figure`` into P.png beside it, and writes the
tables of ``polyform summary --format markdown --profile PROFILE`` into the manual's
Results page (docs/results.md) between the two ``fig10 tables`` marker comments
(everything between them is replaced). Each command is the installed ``polyform``, run
as a reader would run it; a command that fails stops the script with its exit code.
``--resume`` continues sweeps a killed run left (without it every sweep starts afresh,
so rows of an older engine never survive).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BEGIN = "<!-- fig10 tables: begin (made by docs/fig10/make_figures.py; do not edit) -->"
END = "<!-- fig10 tables: end -->"

PROFILES = ("polyform", "paper")
#: preset -> (what it sweeps, the --by of its tables)
PRESETS = {
    "fig10a": ("Fig. 10(a): five followers, spreads 100, 150, 200", "method"),
    "fig10b": ("Fig. 10(b): seven followers, spreads 100, 150, 200", "method"),
    "fig10c": (
        "Fig. 10(c): 3-7 followers, spread 200, LIDAR step 1°, 2°, 3°",
        "lidar.step_deg,method",
    ),
    "fig10d": (
        "The LIDAR's scope (lidar.max_range 60-300): five followers, spread 200",
        "lidar.max_range,method",
    ),
}


def polyform(*args: str, capture: bool = False) -> str:
    """Run one ``polyform`` command; its stdout when ``capture``."""
    cmd = [sys.executable, "-m", "polyform_gui.cli", *args]
    print("+ polyform " + " ".join(args), file=sys.stderr, flush=True)
    done = subprocess.run(cmd, cwd=ROOT, text=True, stdout=subprocess.PIPE if capture else None)
    if done.returncode:
        sys.exit(done.returncode)
    return done.stdout if capture else ""


def section(profile: str, out: Path, page: Path, presets: list[str]) -> str:
    lines = [f"### Profile `{profile}`", ""]
    for preset in presets:
        title, by = PRESETS[preset]
        csv = out / profile / f"{preset}.csv"
        if not csv.exists():
            lines += [f"**{title}**: not run yet.", ""]
            continue
        rows = csv.read_text(encoding="utf-8").count("\n") - 1
        png = csv.with_suffix(".png")
        rel = png.resolve().relative_to(page.resolve().parent).as_posix()
        tables = polyform(
            "summary", str(csv), "--by", by, "--format", "markdown", "--profile", profile,
            capture=True,
        )  # fmt: skip
        lines += [f"**{title}** ({rows} runs; `{preset}`)", "", f"![{title}]({rel})", "", tables]
    return "\n".join(lines).rstrip() + "\n"


def write_page(page: Path, block: str) -> None:
    text = page.read_text(encoding="utf-8")
    if BEGIN not in text or END not in text:
        sys.exit(f"{page}: the fig10 tables markers are missing")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    tmp = page.with_name(page.name + ".tmp")
    tmp.write_text(head + BEGIN + "\n\n" + block + "\n" + END + tail, encoding="utf-8")
    tmp.replace(page)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", default="200", help="trials per configuration (200)")
    ap.add_argument("--seed", default="1", help="experiment seed (1)")
    ap.add_argument("--workers", help="worker processes (default: one per core)")
    ap.add_argument("--profiles", default=",".join(PROFILES))
    ap.add_argument("--presets", default=",".join(PRESETS))
    ap.add_argument("--out", default=str(ROOT / "docs" / "fig10"), help="folder of the results")
    ap.add_argument(
        "--page", default=str(ROOT / "docs" / "results.md"), help="the page the tables go in"
    )
    ap.add_argument("--tables-only", action="store_true", help="no sweeps: redraw from the CSVs")
    ap.add_argument("--resume", action="store_true", help="continue sweeps a killed run left")
    args = ap.parse_args(argv)
    out, page = Path(args.out), Path(args.page)
    profiles = [p for p in args.profiles.split(",") if p]
    presets = [p for p in args.presets.split(",") if p]
    for name in presets:
        if name not in PRESETS:
            ap.error(f"--presets: unknown {name!r} ({', '.join(PRESETS)})")
    for profile in profiles:
        (out / profile).mkdir(parents=True, exist_ok=True)
        for preset in presets:
            csv = out / profile / f"{preset}.csv"
            if not args.tables_only:
                run = ["experiment", "--preset", preset, "--profile", profile]
                run += ["--trials", args.trials, "--seed", args.seed, "--out", str(csv)]
                run += ["--workers", args.workers] if args.workers else []
                run += ["--resume"] if args.resume else []
                polyform(*run)
            if csv.exists():
                title = f"{preset}, profile {profile}"
                polyform(
                    "figure", str(csv), "--out", str(csv.with_suffix(".png")), "--title", title
                )
    block = "\n".join(section(p, out, page, presets) for p in profiles)
    write_page(page, block)
    return 0


if __name__ == "__main__":
    sys.exit(main())
