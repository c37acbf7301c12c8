"""SVG that every renderer draws alike: transforms baked into the geometry.

Qt's SVG generator writes each painter state as a group with a ``transform`` and marks
the strokes of cosmetic pens (every pyqtgraph pen) ``vector-effect="non-scaling-stroke"``:
a robot's disc becomes a unit circle scaled 62 times whose 1-pixel outline must not be
scaled. Qt draws that right; librsvg, ImageMagick and others ignore the vector effect and
draw 62-pixel rings. `bake_transforms` rewrites such a group's shapes in the picture's
own coordinates (every point through the group's matrix) and drops the transform and the
vector effect, so a 1.5-pixel line is a 1.5-pixel line in every renderer. Groups without
non-scaling strokes (text, images, strokes that should scale) are left as they are.
Generic font names Qt writes ("Sans Serif") get the CSS generic family as a fallback.

No Qt here: plain text in, plain text out (`xml.etree`).
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Iterator

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_TOKEN = re.compile(r"[A-Za-z]|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_MATRIX = re.compile(r"^\s*matrix\(([^)]*)\)\s*$")
_KAPPA = 4.0 * (math.sqrt(2.0) - 1.0) / 3.0  # a quarter circle as one cubic
# Path commands Qt writes, and how many numbers each takes (absolute coordinates only).
_ARITY = {"M": 2, "L": 2, "C": 6, "Q": 4, "Z": 0}
GENERIC_FONTS = {
    "sans serif": "sans-serif",
    "sans": "sans-serif",
    "serif": "serif",
    "monospace": "monospace",
    "mono": "monospace",
}

Matrix = tuple[float, float, float, float, float, float]  # a, b, c, d, e, f as in SVG
IDENTITY: Matrix = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)


class SvgBakeError(ValueError):
    """The SVG holds something this module cannot rewrite (it is then left as Qt wrote it)."""


def _tag(el: ET.Element) -> str:
    return el.tag.rsplit("}", 1)[-1]


def parse_matrix(text: str | None) -> Matrix:
    """``matrix(a,b,c,d,e,f)`` as a tuple (None or empty: the identity)."""
    if not text or not text.strip():
        return IDENTITY
    m = _MATRIX.match(text)
    if m is None:
        raise SvgBakeError(f"transform {text!r} is not a matrix(...)")
    values = [float(v) for v in _NUMBER.findall(m.group(1))]
    if len(values) != 6:
        raise SvgBakeError(f"transform {text!r} does not have six numbers")
    return (values[0], values[1], values[2], values[3], values[4], values[5])


def apply(m: Matrix, x: float, y: float) -> tuple[float, float]:
    """The point (x, y) mapped by the SVG matrix ``m``."""
    a, b, c, d, e, f = m
    return a * x + c * y + e, b * x + d * y + f


def _fmt(v: float) -> str:
    if not math.isfinite(v):
        raise SvgBakeError(f"coordinate {v} is not finite")
    text = f"{v:.3f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _numbers(text: str | None) -> list[float]:
    return [float(v) for v in _NUMBER.findall(text or "")]


def transform_path(d: str, m: Matrix) -> str:
    """Path data ``d`` (absolute M, L, C, Q, Z as Qt writes them) with every point
    mapped through ``m``."""
    tokens = _TOKEN.findall(d)
    out: list[str] = []
    k = 0
    command = ""
    while k < len(tokens):
        tok = tokens[k]
        if tok.isalpha():
            command = tok
            if command not in _ARITY:
                raise SvgBakeError(f"path command {command!r} is not one Qt writes")
            k += 1
            if command == "Z":
                out.append("Z")
                continue
        elif not command or command == "Z":
            raise SvgBakeError(f"path data {d[:40]!r} has numbers without a command")
        count = _ARITY[command]
        values = tokens[k : k + count]
        if len(values) < count or any(v.isalpha() for v in values):
            raise SvgBakeError(f"path data {d[:40]!r} ends inside a {command}")
        nums = [float(v) for v in values]
        pts = [apply(m, nums[i], nums[i + 1]) for i in range(0, count, 2)]
        out.append(command + " ".join(f"{_fmt(x)},{_fmt(y)}" for x, y in pts))
        k += count
        if command == "M":
            command = "L"  # further pairs after a move are lines
    return " ".join(out)


def _ellipse_path(cx: float, cy: float, rx: float, ry: float) -> str:
    """An axis-aligned ellipse as four cubic arcs."""
    kx, ky = _KAPPA * rx, _KAPPA * ry
    return (
        f"M{cx + rx},{cy} "
        f"C{cx + rx},{cy + ky} {cx + kx},{cy + ry} {cx},{cy + ry} "
        f"C{cx - kx},{cy + ry} {cx - rx},{cy + ky} {cx - rx},{cy} "
        f"C{cx - rx},{cy - ky} {cx - kx},{cy - ry} {cx},{cy - ry} "
        f"C{cx + kx},{cy - ry} {cx + rx},{cy - ky} {cx + rx},{cy} Z"
    )


def _bake_shape(el: ET.Element, m: Matrix) -> None:
    """Rewrite shape ``el`` in place in the coordinates outside matrix ``m``."""
    tag = _tag(el)
    a, b, c, d, _, _ = m
    axis_aligned = abs(b) < 1e-12 and abs(c) < 1e-12
    if tag == "path":
        el.set("d", transform_path(el.get("d", ""), m))
    elif tag in ("polyline", "polygon"):
        nums = _numbers(el.get("points"))
        pts = [apply(m, nums[i], nums[i + 1]) for i in range(0, len(nums) - 1, 2)]
        el.set("points", " ".join(f"{_fmt(x)},{_fmt(y)}" for x, y in pts))
    elif tag == "line":
        x1, y1 = apply(m, float(el.get("x1", 0)), float(el.get("y1", 0)))
        x2, y2 = apply(m, float(el.get("x2", 0)), float(el.get("y2", 0)))
        for key, v in (("x1", x1), ("y1", y1), ("x2", x2), ("y2", y2)):
            el.set(key, _fmt(v))
    elif tag == "rect":
        x, y = float(el.get("x", 0)), float(el.get("y", 0))
        w, h = float(el.get("width", 0)), float(el.get("height", 0))
        if el.get("rx") or el.get("ry"):
            raise SvgBakeError("a rounded rectangle")
        if axis_aligned:
            (x0, y0), (x1, y1) = apply(m, x, y), apply(m, x + w, y + h)
            el.set("x", _fmt(min(x0, x1)))
            el.set("y", _fmt(min(y0, y1)))
            el.set("width", _fmt(abs(x1 - x0)))
            el.set("height", _fmt(abs(y1 - y0)))
        else:  # turned: its four corners as a path
            for key in ("x", "y", "width", "height"):
                el.attrib.pop(key, None)
            el.tag = f"{{{SVG_NS}}}path" if "}" in el.tag else "path"
            corners = f"M{x},{y} L{x + w},{y} L{x + w},{y + h} L{x},{y + h} Z"
            el.set("d", transform_path(corners, m))
    elif tag in ("ellipse", "circle"):
        cx, cy = float(el.get("cx", 0)), float(el.get("cy", 0))
        if tag == "circle":
            rx = ry = float(el.get("r", 0))
        else:
            rx, ry = float(el.get("rx", 0)), float(el.get("ry", 0))
        if axis_aligned:
            x, y = apply(m, cx, cy)
            attrs = {"cx": _fmt(x), "cy": _fmt(y), "rx": _fmt(abs(a) * rx), "ry": _fmt(abs(d) * ry)}
            for key in ("r", "cx", "cy", "rx", "ry"):
                el.attrib.pop(key, None)
            el.tag = f"{{{SVG_NS}}}ellipse" if "}" in el.tag else "ellipse"
            el.attrib.update(attrs)
        else:
            for key in ("r", "cx", "cy", "rx", "ry"):
                el.attrib.pop(key, None)
            el.tag = f"{{{SVG_NS}}}path" if "}" in el.tag else "path"
            el.set("d", transform_path(_ellipse_path(cx, cy, rx, ry), m))
    else:
        raise SvgBakeError(f"a <{tag}> among non-scaling strokes")
    el.attrib.pop("vector-effect", None)


def _groups(root: ET.Element) -> Iterator[ET.Element]:
    for el in root.iter():
        if _tag(el) == "g":
            yield el


def bake_element_tree(root: ET.Element) -> int:
    """Bake the transforms of every group with non-scaling strokes under ``root``;
    returns how many groups were rewritten."""
    baked = 0
    parent = {ch: el for el in root.iter() for ch in el}
    for g in list(_groups(root)):
        up = parent.get(g)
        while up is not None:  # Qt's groups are flat; a nested transform would be lost
            if up.get("transform") and parse_matrix(up.get("transform")) != IDENTITY:
                raise SvgBakeError("a group inside a transformed group")
            up = parent.get(up)
        children = list(g)
        non_scaling = [ch for ch in children if ch.get("vector-effect") == "non-scaling-stroke"]
        if not non_scaling:
            continue
        m = parse_matrix(g.get("transform"))
        shapes = [ch for ch in children if _tag(ch) not in ("title", "desc")]
        if any(_tag(ch) in ("g", "text", "image", "use") for ch in shapes):
            raise SvgBakeError("a group mixes non-scaling strokes with text or images")
        for ch in shapes:
            _bake_shape(ch, m)
        g.attrib.pop("transform", None)
        baked += 1
    return baked


def _generic_fonts(root: ET.Element) -> None:
    for el in root.iter():
        family = el.get("font-family")
        if family and "," not in family:
            generic = GENERIC_FONTS.get(family.strip().strip("'\"").lower())
            if generic is not None:
                el.set("font-family", f"{family.strip()}, {generic}")
            else:
                el.set("font-family", f"{family.strip()}, sans-serif")


def bake_transforms(text: str) -> str:
    """The SVG document ``text`` with the transforms of its non-scaling strokes baked
    into their geometry (see the module); raises `SvgBakeError` if it cannot."""
    ET.register_namespace("", SVG_NS)
    ET.register_namespace("xlink", XLINK_NS)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise SvgBakeError(f"not well-formed SVG: {exc}") from None
    bake_element_tree(root)
    _generic_fonts(root)
    body = ET.tostring(root, encoding="unicode")
    return '<?xml version="1.0" encoding="UTF-8" standalone="no"?>\n' + body + "\n"
