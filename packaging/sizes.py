"""What each part of the standalone app costs on disk (run after `make dist`).

    python packaging/sizes.py [FOLDER] [--top N] [--markdown]

FOLDER is the bundle (default: dist/polyform). Prints the total, the executables, the
folders of ``_internal`` (one and two levels down) and its largest files, each with its
size in MB (10^6 bytes) and its share of the whole (a hard link counts once, under the
name found first); ``--markdown`` prints the same as
Markdown tables (the ones in docs/install.md).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MB = 1e6


def file_sizes(folder: Path) -> dict[Path, int]:
    """Every regular file under ``folder`` (symbolic links not followed) and the bytes it
    adds: a second name of a file already counted (a hard link) adds none."""
    sizes = {}
    seen: set[tuple[int, int]] = set()
    for dirpath, dirs, files in os.walk(folder):
        dirs.sort()
        for name in sorted(files):
            path = Path(dirpath) / name
            if path.is_file() and not path.is_symlink():
                st = path.stat()
                inode = (st.st_dev, st.st_ino)
                sizes[path.relative_to(folder)] = 0 if inode in seen else st.st_size
                seen.add(inode)
    return sizes


def by_prefix(sizes: dict[Path, int], depth: int, under: str = "_internal") -> dict[str, int]:
    """Bytes under each folder ``depth`` levels below ``under`` (files there count as
    themselves)."""
    totals: dict[str, int] = defaultdict(int)
    for path, size in sizes.items():
        parts = path.parts
        if not parts or parts[0] != under:
            continue
        key = "/".join(parts[1 : 1 + depth]) if len(parts) > depth + 1 else "/".join(parts[1:])
        totals[key] += size
    return dict(totals)


def rows(totals: dict[str, int], top: int, total: int) -> list[tuple[str, float, float]]:
    best = sorted(totals.items(), key=lambda kv: (-kv[1], kv[0]))[:top]
    return [(name, size / MB, 100.0 * size / total) for name, size in best]


def table(title: str, data: list[tuple[str, float, float]], markdown: bool) -> str:
    if markdown:
        lines = [f"| {title} | MB | share |", "|---|---:|---:|"]
        lines += [f"| `{n}` | {mb:.1f} | {pct:.1f} % |" for n, mb, pct in data]
    else:
        width = max([len(title)] + [len(n) for n, _, _ in data])
        lines = [f"{title:<{width}}  {'MB':>7}  {'share':>6}"]
        lines += [f"{n:<{width}}  {mb:7.1f}  {pct:5.1f}%" for n, mb, pct in data]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folder", nargs="?", type=Path, default=ROOT / "dist" / "polyform")
    parser.add_argument("--top", type=int, default=15, help="rows in each table (default 15)")
    parser.add_argument("--markdown", action="store_true", help="Markdown tables")
    args = parser.parse_args(argv)
    if not (args.folder / "_internal").is_dir():
        print(
            f"sizes.py: {args.folder} holds no _internal folder (run `make dist`)", file=sys.stderr
        )
        return 2
    sizes = file_sizes(args.folder)
    total = sum(sizes.values())
    print(f"{args.folder.name}/: {total / MB:.1f} MB in {len(sizes)} files\n")
    top_level = [
        (p.as_posix(), s / MB, 100.0 * s / total) for p, s in sizes.items() if len(p.parts) == 1
    ]
    sections = [
        ("executable", sorted(top_level, key=lambda r: -r[1])),
        ("_internal/ folder", rows(by_prefix(sizes, 1), args.top, total)),
        ("_internal/ two levels down", rows(by_prefix(sizes, 2), args.top, total)),
        (
            "largest files",
            rows({p.as_posix(): s for p, s in sizes.items()}, args.top, total),
        ),
    ]
    print("\n\n".join(table(title, data, args.markdown) for title, data in sections))
    return 0


if __name__ == "__main__":
    sys.exit(main())
