"""Reference pages generated at build time, so the manual cannot drift from the code.

When Sphinx starts, this writes Markdown into ``docs/_generated/`` (not checked in):

- ``cli-polyform.md`` and ``cli-polyform-gui.md``: every command, argument, choice and
  default of the ``polyform`` and ``polyform-gui`` argument parsers, read from the parsers
  themselves (`polyform_gui.cli.make_parser` and `polyform_gui.ui.app.parse_args`);
- ``schema-scenario.md`` and ``schema-report.md``: every field of the scenario and report
  files, with its type, default, allowed values and description, read from the JSON
  Schemas that ship in ``polyform_gui/schemas/``.

The pages include them with MyST's ``{include}`` directive. Run it by hand with
``python docs/_ext/polyform_reference.py`` to see what it writes.
"""

from __future__ import annotations

import argparse
import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

DOCS = Path(__file__).resolve().parents[1]
OUT = DOCS / "_generated"
SCHEMAS = DOCS.parent / "polyform_gui" / "schemas"


# --------------------------------------------------------------------------- argparse


def _cell(text: object) -> str:
    """Text safe inside a Markdown table cell."""
    return " ".join(str(text).split()).replace("|", "\\|")


def _code(text: object) -> str:
    s = str(text)
    tick = "``" if "`" in s else "`"
    pad = " " if s.startswith("`") or s.endswith("`") else ""
    return f"{tick}{pad}{s}{pad}{tick}".replace("|", "\\|")


def _argument(action: argparse.Action) -> str:
    if action.option_strings:
        names = ", ".join(_code(o) for o in action.option_strings)
        if action.nargs == 0:
            return names
        metavar = action.metavar or (action.dest.upper())
        return f"{names} {_code(metavar)}"
    return _code(action.metavar or action.dest)


def _default(action: argparse.Action) -> str:
    if action.nargs == 0 or action.default in (None, argparse.SUPPRESS, [], False):
        return ""
    if isinstance(action.default, tuple) and len(action.default) == 2:  # polyform-gui --size
        return _code(f"{action.default[0]}x{action.default[1]}")
    return _code(action.default)


def _help(action: argparse.Action, prog: str) -> str:
    text = action.help or ""
    if "%" in text:
        text = text % {**vars(action), "prog": prog}
    if action.choices is not None and not isinstance(action, argparse._SubParsersAction):
        text += ("; " if text else "") + "one of " + ", ".join(_code(c) for c in action.choices)
    if action.required and action.option_strings:
        text += " (required)"
    repeatable = isinstance(action, argparse._AppendAction | argparse._CountAction)
    if repeatable and "repeatable" not in text:
        text += " (repeatable)"
    return _cell(text)


def _usage(parser: argparse.ArgumentParser) -> str:
    formatter = parser._get_formatter()
    formatter.add_usage(parser.usage, parser._actions, parser._mutually_exclusive_groups, "")
    return " ".join(formatter.format_help().split())


def _arguments_table(parser: argparse.ArgumentParser) -> list[str]:
    rows = []
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction | argparse._SubParsersAction):
            continue
        rows.append(f"| {_argument(action)} | {_default(action)} | {_help(action, parser.prog)} |")
    if not rows:
        return []
    return ["| argument | default | meaning |", "|---|---|---|", *rows, ""]


def parser_markdown(parser: argparse.ArgumentParser, level: int = 2) -> str:
    """One parser, and each sub-command of it, as Markdown sections."""
    lines = ["```text", _usage(parser), "```", ""]
    if parser.description:
        lines += [_cell(parser.description), ""]
    lines += _arguments_table(parser)
    for action in parser._actions:
        if not isinstance(action, argparse._SubParsersAction):
            continue
        helps = {a.dest: a.help for a in action._choices_actions}
        for name, sub in action.choices.items():
            lines += [f"{'#' * level} `{parser.prog} {name}`", ""]
            if helps.get(name):
                lines += [_cell(helps[name][0].upper() + helps[name][1:]) + ".", ""]
            lines += ["```text", _usage(sub), "```", ""]
            lines += _arguments_table(sub)
    return "\n".join(lines).rstrip() + "\n"


class _Captured(Exception):
    def __init__(self, parser: argparse.ArgumentParser) -> None:
        self.parser = parser


def gui_parser() -> argparse.ArgumentParser:
    """The parser `polyform_gui.ui.app.parse_args` builds (caught before it parses)."""
    from polyform_gui.ui import app

    def capture(self: argparse.ArgumentParser, *args: Any, **kwargs: Any) -> Any:
        raise _Captured(self)

    original = app._Parser.parse_args
    app._Parser.parse_args = capture  # type: ignore[method-assign]
    try:
        app.parse_args([])
    except _Captured as caught:
        return caught.parser
    finally:
        app._Parser.parse_args = original  # type: ignore[method-assign]
    raise RuntimeError("polyform_gui.ui.app.parse_args built no parser")


def cli_pages() -> dict[str, str]:
    from polyform_gui import cli

    return {
        "cli-polyform.md": parser_markdown(cli.make_parser(), level=4),
        "cli-polyform-gui.md": parser_markdown(gui_parser()),
    }


# --------------------------------------------------------------------------- JSON Schema


def _resolve(node: dict[str, Any], root: dict[str, Any]) -> tuple[dict[str, Any], str]:
    """The node a ``$ref`` points at (merged with the referring node), and the def's name."""
    ref = node.get("$ref")
    if not ref:
        return node, ""
    name = ref.rsplit("/", 1)[-1]
    target = dict(root["$defs"][name])
    target.update({k: v for k, v in node.items() if k != "$ref"})
    return target, name


def _type_of(node: dict[str, Any], root: dict[str, Any]) -> str:
    node, name = _resolve(node, root)
    if "const" in node:
        return _code(json.dumps(node["const"]))
    if "anyOf" in node or "oneOf" in node:
        parts = [_type_of(n, root) for n in node.get("anyOf", node.get("oneOf", []))]
        return " or ".join(dict.fromkeys(parts))
    if node.get("type") == "array" and "oneOf" in node.get("items", {}):
        kinds = [_resolve(v, root)[0] for v in node["items"]["oneOf"]]
        names = [k.get("properties", {}).get("type", {}).get("const", "?") for k in kinds]
        return "list of " + ", ".join(f"{n}" for n in names[:-1]) + f" or {names[-1]} objects"
    kind = node.get("type")
    if kind == "array":
        if "prefixItems" in node:
            inner = ", ".join(_type_of(n, root).strip("*") for n in node["prefixItems"])
            return f"[{inner}]"
        items = node.get("items", {})
        return f"list of {_type_of(items, root)}" if items else "list"
    if kind == "object" or name:
        return "object" if not name else f"object ({name})"
    if isinstance(kind, list):
        return " or ".join(str(k) for k in kind)
    return str(kind or "any")


def _constraints(node: dict[str, Any]) -> str:
    parts = []
    if "enum" in node:
        parts.append("one of " + ", ".join(_code(json.dumps(v)) for v in node["enum"]))
    for key, word in (
        ("minimum", "≥"),
        ("exclusiveMinimum", ">"),
        ("maximum", "≤"),
        ("exclusiveMaximum", "<"),
    ):
        if key in node:
            parts.append(f"{word} {node[key]}")
    if "minItems" in node and "prefixItems" not in node:
        n = node["minItems"]
        parts.append(f"at least {n} item" + ("s" if n != 1 else ""))
    return "; ".join(parts)


def _rows(
    node: dict[str, Any], root: dict[str, Any], path: str, required: bool, skip: set[str]
) -> Iterator[tuple[str, str, str, str, str, str]]:
    resolved, name = _resolve(node, root)
    if name in skip:
        yield (path, f"object ({name})", "", "", "yes" if required else "", "see above")
        return
    described = resolved.get("description", "")
    default = _code(json.dumps(resolved["default"])) if "default" in resolved else ""
    yield (
        path,
        _type_of(node, root),
        default,
        _constraints(resolved),
        "yes" if required else "",
        _cell(described or resolved.get("title", "")),
    )
    # Descend into objects, lists of objects and the variants of a oneOf list.
    if resolved.get("type") == "array" and isinstance(resolved.get("items"), dict):
        items = resolved["items"]
        variants = items.get("oneOf")
        if variants:
            for variant in variants:
                target, _ = _resolve(variant, root)
                kind = target.get("properties", {}).get("type", {}).get("const", "")
                yield from _children(target, root, f"{path}[] ({kind})", skip)
            return
        target, _ = _resolve(items, root)
        if "properties" in target:
            yield from _children(target, root, f"{path}[]", skip)
        return
    if "properties" in resolved:
        yield from _children(resolved, root, path, skip)


def _children(
    node: dict[str, Any], root: dict[str, Any], path: str, skip: set[str]
) -> Iterator[tuple[str, str, str, str, str, str]]:
    required = set(node.get("required", ()))
    for key, child in node.get("properties", {}).items():
        yield from _rows(child, root, f"{path}.{key}" if path else key, key in required, skip)


def schema_markdown(name: str, skip: set[str] = frozenset()) -> str:  # type: ignore[assignment]
    """Every field of one shipped schema as a Markdown table."""
    root = json.loads((SCHEMAS / f"{name}.schema.json").read_text(encoding="utf-8"))
    lines = [
        f"Generated from `polyform_gui/schemas/{name}.schema.json` "
        f"(JSON Schema draft 2020-12, `$id` `{root['$id']}`).",
        "",
        _cell(root.get("description", "")),
        "",
        "| field | type | default | meaning |",
        "|---|---|---|---|",
    ]
    for path, kind, default, allowed, required, meaning in _children(root, root, "", set(skip)):
        notes = "; ".join(x for x in ("required" if required else "", allowed) if x)
        text = f"{meaning} ({notes})" if meaning and notes else meaning or notes
        lines.append(f"| {_code(path)} | {kind} | {default} | {text} |")
    return "\n".join(lines) + "\n"


def schema_pages() -> dict[str, str]:
    return {
        "schema-scenario.md": schema_markdown("scenario"),
        "schema-report.md": schema_markdown("report", skip={"Scenario"}),
    }


# --------------------------------------------------------------------------- Sphinx


def write_pages(out: Path = OUT) -> list[Path]:
    """Write every generated page (only those whose text changed, so rebuilds stay quick)."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in {**cli_pages(), **schema_pages()}.items():
        path = out / name
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            tmp = path.with_name(name + ".tmp")
            tmp.write_text(text, encoding="utf-8")
            os.replace(tmp, path)
        written.append(path)
    return written


def _on_builder_inited(app: Any) -> None:
    write_pages()


def setup(app: Any) -> dict[str, Any]:
    app.connect("builder-inited", _on_builder_inited)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}


if __name__ == "__main__":
    for written in write_pages():
        print(written)
