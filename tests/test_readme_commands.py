"""Every ``polyform ...`` command shown in the README and the manual runs and exits 0.

The commands are taken from the fenced ``sh`` blocks (also ``bash``, ``shell`` and
``console``, where a leading ``$ `` is dropped) of README.md and of every page of the manual
(docs/*.md): every line whose first word is ``polyform``; ``polyform-gui`` and ``make`` lines
are not commands of the CLI, and blocks marked ``text`` are shown, not run. A line ending in
``\\`` goes on with the next one, ``# comments`` are dropped, and the command ends at the
first pipe, redirection or ``&&``/``;``.

How they run: page by page, each page's commands in order in one fresh temporary folder (so
a ``polyform figure`` can read the CSV an earlier ``polyform experiment`` of the same page
wrote), through ``polyform_gui.cli.main``. Paths are written as a reader in the repository's
root folder types them: an argument that names a file of the repository
(``resources/scenarios/...``) is handed over as that file's absolute path; every other
argument is left as it is, so outputs land in the temporary folder (with their parent
folders made there). To stay fast, ``--trials N`` becomes ``--trials 1``, ``--workers N``
``--workers 1``, and an animation's or a picture's ``--fps`` and ``--size`` become 2 frames a
second at 64 x 64 pixels; commands that need a running Dask scheduler (``dask://``) are
skipped.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from polyform_gui import cli

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
#: The README and every page of the manual; generated and excluded pages are not in docs/.
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]
MIN_COMMANDS = 3

_FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})\s*(\S*)")
_SHELL_LANGS = {"sh", "bash", "shell", "console", "shell-session"}
_STOP = {"|", "||", "&&", ";", "&", ">", ">>", "<", "2>", "2>>"}
_SHRINK = {"--trials": "1", "--workers": "1", "--fps": "2", "--size": "64x64"}


def shell_lines(markdown: str) -> list[str]:
    """The command lines of the fenced shell blocks, continuations joined."""
    lines: list[str] = []
    fence = ""
    in_shell = False
    pending = ""
    for raw in markdown.splitlines():
        match = _FENCE.match(raw)
        if not fence:
            if match:
                fence, in_shell = match.group(2), match.group(3).lower() in _SHELL_LANGS
            continue
        stripped = raw.strip()
        if set(stripped) == {fence[0]} and len(stripped) >= len(fence):
            fence, in_shell, pending = "", False, ""
            continue
        if not in_shell:
            continue
        line = raw.strip()
        if not pending and line.startswith("$ "):
            line = line[2:].lstrip()
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        lines.append(pending + line)
        pending = ""
    return lines


def _words(line: str) -> list[str]:
    lexer = shlex.shlex(line, posix=True, punctuation_chars=True)
    lexer.whitespace_split = True
    lexer.commenters = "#"
    words: list[str] = []
    for word in lexer:
        if word in _STOP:
            break
        words.append(word)
    return words


def polyform_commands(markdown: str) -> list[list[str]]:
    """The ``polyform`` commands of the README's shell blocks, as argument lists."""
    found = []
    for line in shell_lines(markdown):
        words = _words(line)
        if words and words[0] == "polyform":
            found.append(words)
    return found


def prepare(words: list[str], root: Path, workdir: Path) -> list[str] | None:
    """The arguments for `cli.main` (without ``polyform``), or None to skip the command."""
    if any("dask://" in w for w in words):
        return None
    args: list[str] = []
    shrink = ""
    for word in words[1:]:
        if shrink:
            args.append(_SHRINK[shrink])
            shrink = ""
            continue
        flag, eq, value = word.partition("=")
        if flag in _SHRINK:
            if eq:
                args.append(f"{flag}={_SHRINK[flag]}")
            else:
                args.append(word)
                shrink = flag
            continue
        if word.startswith("--") and eq:
            args.append(f"{flag}={_path(value, root, workdir)}")
        else:
            args.append(_path(word, root, workdir))
    return args


def _path(word: str, root: Path, workdir: Path) -> str:
    if word.startswith("-") or word == "" or Path(word).is_absolute():
        return word
    if (root / word).is_file():
        return str(root / word)  # an input shipped with the repository
    if "/" in word and not (workdir / word).exists():
        (workdir / word).parent.mkdir(parents=True, exist_ok=True)  # an output in a subfolder
    return word


def run_commands(commands: list[list[str]], root: Path, workdir: Path, capsys) -> list[str]:
    """Run each command in ``workdir``; the failures, one message each."""
    failures = []
    for words in commands:
        args = prepare(words, root, workdir)
        if args is None:
            continue
        try:
            code = cli.main(args)
        except SystemExit as exc:  # argparse: bad flags in the README
            code = exc.code
        out = capsys.readouterr()
        shown = shlex.join(words)
        if code != 0:
            failures.append(f"`{shown}` exited {code}: {(out.err or out.out).strip()[-500:]}")
            continue
        for flag, value in zip(args, args[1:]):
            if flag in OUTPUT_FLAGS and value != "-":
                written = workdir / value
                if not written.exists() or written.stat().st_size == 0:
                    failures.append(f"`{shown}` did not write {value}")
    return failures


# Flags whose value is a file the command must write.
OUTPUT_FLAGS = ("--json", "--out", "--followers", "--trajectory")


def test_readme_shows_polyform_commands() -> None:
    commands = polyform_commands(README.read_text(encoding="utf-8"))
    assert len(commands) >= MIN_COMMANDS, (
        f"README.md has {len(commands)} `polyform ...` command lines in its ```sh blocks; "
        f"expected at least {MIN_COMMANDS} (run, experiment, figure)"
    )


def test_the_manual_shows_commands_of_every_kind() -> None:
    shown = {
        words[1]
        for page in PAGES[1:]
        for words in polyform_commands(page.read_text(encoding="utf-8"))
        if len(words) > 1
    }
    assert {"run", "experiment", "figure", "summary", "samples", "render", "animate"} <= shown


def _pages_with_commands() -> list[Path]:
    return [p for p in PAGES if polyform_commands(p.read_text(encoding="utf-8"))]


@pytest.mark.slow
@pytest.mark.parametrize(
    "page", _pages_with_commands(), ids=lambda p: p.relative_to(ROOT).as_posix()
)
def test_commands_of_the_page_exit_zero(page: Path, tmp_path, monkeypatch, capsys) -> None:
    commands = polyform_commands(page.read_text(encoding="utf-8"))
    monkeypatch.chdir(tmp_path)
    failures = run_commands(commands, ROOT, tmp_path, capsys)
    assert not failures, "\n".join(failures)


# --------------------------------------------------------------------------- the extraction

SAMPLE_README = """\
Intro `polyform run` in prose is not a command.

```sh
make run                      # not the CLI
polyform-gui                  # not the CLI either
polyform run resources/scenarios/crowded.json --json out/report.json
$ polyform experiment --robots 3-7 --trials 200 --workers=8 \\
      --out results.csv   # a comment
polyform experiment --executor dask://10.0.0.1:8786 --trials 5 --out x.csv
polyform run --json - | python -m json.tool
```

```python
polyform run not-shell.json
```

~~~bash
polyform figure results.csv --out "fig 10.png"
~~~
"""


def test_extraction_keeps_polyform_lines_of_shell_blocks_only() -> None:
    assert polyform_commands(SAMPLE_README) == [
        [
            "polyform",
            "run",
            "resources/scenarios/crowded.json",
            "--json",
            "out/report.json",
        ],
        [
            "polyform",
            "experiment",
            "--robots",
            "3-7",
            "--trials",
            "200",
            "--workers=8",
            "--out",
            "results.csv",
        ],
        [
            "polyform",
            "experiment",
            "--executor",
            "dask://10.0.0.1:8786",
            "--trials",
            "5",
            "--out",
            "x.csv",
        ],
        ["polyform", "run", "--json", "-"],
        ["polyform", "figure", "results.csv", "--out", "fig 10.png"],
    ]


def test_prepare_shrinks_trials_resolves_inputs_and_skips_dask(tmp_path) -> None:
    run, exp, dask, _, fig = polyform_commands(SAMPLE_README)
    sample = "resources/scenarios/crowded.json"
    assert prepare(run, ROOT, tmp_path) == ["run", str(ROOT / sample), "--json", "out/report.json"]
    assert (tmp_path / "out").is_dir()
    assert prepare(exp, ROOT, tmp_path) == [
        "experiment",
        "--robots",
        "3-7",
        "--trials",
        "1",
        "--workers=1",
        "--out",
        "results.csv",
    ]
    assert prepare(dask, ROOT, tmp_path) is None
    assert prepare(fig, ROOT, tmp_path) == ["figure", "results.csv", "--out", "fig 10.png"]
    animate = ["polyform", "animate", "--out", "run.mp4", "--fps", "12", "--size=640x640"]
    assert prepare(animate, ROOT, tmp_path) == [
        "animate", "--out", "run.mp4", "--fps", "2", "--size=64x64"
    ]  # fmt: skip
