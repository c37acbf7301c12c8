"""The README and the manual: their size, the API page's coverage, the examples they show.

- The README stays a README: at most 250 lines, the two set-up commands first.
- The API reference (docs/api.md) lists every name of ``polyform_gui.api.__all__``.
- Every scenario shown as JSON in the manual loads and runs to a successful formation.
- The docstrings' examples run as doctests, and each documented module has some.
- The generated reference pages hold every sub-command and every scenario field.
"""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import json
import re
from pathlib import Path

import pytest

from polyform_gui import api
from polyform_gui.core import schemas

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"

#: Modules whose public functions carry numpydoc docstrings with examples.
DOCTEST_MODULES = [
    "polyform_gui.core.assignment",
    "polyform_gui.core.capt",
    "polyform_gui.core.formation",
    "polyform_gui.core.geometry",
    "polyform_gui.core.obstacles",
    "polyform_gui.core.planning",
    "polyform_gui.core.routing",
    "polyform_gui.core.stats",
]


def test_the_readme_is_short_and_starts_with_the_two_commands() -> None:
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 250, f"README.md has {len(lines)} lines; the limit is 250"
    first = next(i for i, line in enumerate(lines) if line.startswith("```"))
    block = lines[first + 1 : lines.index("```", first + 1)]
    assert [line.split("#")[0].strip() for line in block] == ["make run", "make test"]
    assert all(not line.strip() or line.startswith("# ") for line in lines[:first])


def test_no_page_promises_an_install_from_the_package_index() -> None:
    # The distribution is not published: "pip install polyform-sim" must not be offered
    # as a command anywhere a user reads it.
    offer = re.compile(r"^\s*(\$ )?pip install ['\"]?polyform-sim", re.MULTILINE)
    for page in [ROOT / "README.md", *DOCS.glob("*.md")]:
        assert not offer.search(page.read_text(encoding="utf-8")), page.name
    for page in [ROOT / "README.md", DOCS / "install.md", DOCS / "pypi.md"]:
        assert "not on the package index" in " ".join(page.read_text(encoding="utf-8").split())


def test_the_api_page_lists_every_public_name() -> None:
    text = (DOCS / "api.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"^ {3}(\w+)$", text, re.MULTILINE))
    missing = set(api.__all__) - listed
    assert not missing, f"docs/api.md does not list {sorted(missing)}"


def _json_scenarios() -> list[tuple[str, str]]:
    found = []
    for page in sorted(DOCS.glob("*.md")):
        text = page.read_text(encoding="utf-8")
        for block in re.findall(r"^```json\n(.*?)^```", text, re.MULTILINE | re.DOTALL):
            if '"polyform-scenario"' in block:
                found.append((page.name, block))
    return found


def test_the_manual_shows_a_scenario_file() -> None:
    assert _json_scenarios()


@pytest.mark.parametrize(("page", "block"), _json_scenarios(), ids=lambda v: str(v)[:20])
def test_every_scenario_example_loads_and_forms(page: str, block: str, tmp_path) -> None:
    path = tmp_path / "example.json"
    path.write_text(block, encoding="utf-8")
    s = api.load_scenario(path)
    run = api.simulate(s)
    assert run.metrics.success, f"{page}: {run.metrics.failure}"
    # The file says what the run used: every field it sets is the scenario's.
    data = json.loads(block)
    assert len(s.followers) == len(data["followers"])
    assert len(s.obstacles) == len(data.get("obstacles", []))


@pytest.mark.parametrize("name", DOCTEST_MODULES)
def test_docstring_examples_run(name: str) -> None:
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE, report=False)
    assert result.attempted >= 5, f"{name} has {result.attempted} doctest examples"
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed"


def _reference():
    spec = importlib.util.spec_from_file_location(
        "polyform_reference", DOCS / "_ext" / "polyform_reference.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_command_line_reference_has_every_command_and_flag() -> None:
    from polyform_gui import cli

    pages = _reference().cli_pages()
    text = pages["cli-polyform.md"]
    parser = cli.make_parser()
    (sub,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    for name, command in sub.choices.items():
        assert f"#### `polyform {name}`" in text
        for action in command._actions:
            for flag in action.option_strings:
                if flag not in ("-h", "--help"):
                    assert f"`{flag}`" in text, f"polyform {name} {flag}"
    gui = pages["cli-polyform-gui.md"]
    for flag in ("--screenshot", "--phase", "--time", "--select", "--raise", "--size"):
        assert f"`{flag}`" in gui


def test_the_scenario_reference_has_every_field() -> None:
    text = _reference().schema_markdown("scenario")
    rows = {m.group(1) for m in re.finditer(r"^\| `([^`]+)` \|", text, re.MULTILINE)}
    # scenario_field_names() spells list items without brackets (obstacles.r) and a
    # robot's pose as pose.x; the table has obstacles[] (circle).r and leader.x.
    plain = {re.sub(r"\[\]( \(\w+\))?", "", r) for r in rows}
    plain |= {"pose." + r.split(".", 1)[1] for r in plain if r.startswith("leader.")}
    missing = set(schemas.scenario_field_names()) - plain
    assert not missing, f"the scenario reference lacks {sorted(missing)}"
