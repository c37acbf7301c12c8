"""Baking Qt's SVG transforms into the geometry, checked on shapes worked out by hand."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import pytest

from polyform_gui.ui.svg import SvgBakeError, bake_transforms, parse_matrix, transform_path

NS = "{http://www.w3.org/2000/svg}"

DOC = """<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<svg width="100mm" height="100mm" viewBox="0 0 200 200"
 xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" version="1.2"
 baseProfile="tiny">
<title>t</title>
<g fill="none" stroke="black" stroke-width="1" font-family="Sans Serif">
<g fill="#ff0000" stroke="#0000ff" stroke-width="1.5" transform="matrix(62,0,0,-62,100,50)"
font-family="Sans Serif" font-size="12">
<path vector-effect="non-scaling-stroke" fill-rule="evenodd"
 d="M0.5,0 C0.5,0.25 0.25,0.5 0,0.5 L-0.5,0 Z"/>
<ellipse vector-effect="non-scaling-stroke" cx="0" cy="0" rx="0.5" ry="0.25"/>
<rect vector-effect="non-scaling-stroke" x="0" y="0" width="1" height="2"/>
<polyline fill="none" vector-effect="non-scaling-stroke" points="0,0 1,1 "/>
</g>
<g fill="none" stroke="#333333" transform="matrix(1,0,0,1,10,20)" font-family="Sans Serif">
<text x="4" y="15" stroke="none">label</text>
</g>
<g fill="none" stroke="#333333" stroke-width="3" transform="matrix(2,0,0,2,0,0)">
<path fill-rule="evenodd" d="M0,0 L10,0"/>
</g>
</g>
</svg>
"""


def _shapes(text: str) -> list[ET.Element]:
    root = ET.fromstring(text)
    return [
        el for el in root.iter() if el.tag[len(NS) :] in ("path", "ellipse", "rect", "polyline")
    ]


def test_matrix_and_path_by_hand() -> None:
    m = parse_matrix("matrix(62,0,0,-62,100,50)")
    assert m == (62.0, 0.0, 0.0, -62.0, 100.0, 50.0)
    # x' = 62 x + 100, y' = -62 y + 50
    assert transform_path("M0.5,0 C0.5,0.25 0.25,0.5 0,0.5 L-0.5,0 Z", m) == (
        "M131,50 C131,34.5 115.5,19 100,19 L69,50 Z"
    )
    turn = parse_matrix("matrix(0,1,-1,0,0,0)")  # a quarter turn: (x, y) -> (-y, x)
    assert transform_path("M1,0 L2,3", turn) == "M0,1 L-3,2"
    with pytest.raises(SvgBakeError):
        transform_path("M0,0 a1,1 0 0 1 2,2", m)  # not a command Qt writes


def test_bake_rewrites_non_scaling_groups_only() -> None:
    out = bake_transforms(DOC)
    assert "non-scaling-stroke" not in out
    path, ellipse, rect, polyline, plain = _shapes(out)
    assert path.get("d") == "M131,50 C131,34.5 115.5,19 100,19 L69,50 Z"
    # the ellipse: centre (100, 50), radii 62 x 0.5 and 62 x 0.25
    assert (ellipse.get("cx"), ellipse.get("cy"), ellipse.get("rx"), ellipse.get("ry")) == (
        "100",
        "50",
        "31",
        "15.5",
    )
    # the rectangle (0, 0)-(1, 2) maps to (100, 50)-(162, -74): its top-left is (100, -74)
    assert [rect.get(k) for k in ("x", "y", "width", "height")] == ["100", "-74", "62", "124"]
    assert polyline.get("points") == "100,50 162,-12"
    # the group keeps its pen (1.5 pixels: the stroke width as drawn) and loses the matrix
    root = ET.fromstring(out)
    groups = [g for g in root.iter(f"{NS}g") if g.get("stroke") == "#0000ff"]
    assert groups[0].get("stroke-width") == "1.5" and groups[0].get("transform") is None
    # a group of text, and one whose stroke should scale, are left as they were
    text_group = next(g for g in root.iter(f"{NS}g") if g.find(f"{NS}text") is not None)
    assert text_group.get("transform") == "matrix(1,0,0,1,10,20)"
    assert plain.get("d") == "M0,0 L10,0"
    # a generic family name gets the CSS generic family after it
    assert text_group.get("font-family") == "Sans Serif, sans-serif"


def test_a_turned_ellipse_becomes_a_path_on_the_same_points() -> None:
    doc = DOC.replace("matrix(62,0,0,-62,100,50)", "matrix(0,2,-2,0,10,10)")
    out = bake_transforms(doc)
    shapes = _shapes(out)
    turned = shapes[1]
    assert turned.tag == f"{NS}path"
    nums = [float(v) for v in turned.get("d").replace("M", " ").replace("C", " ").replace(
        "Z", " ").replace(",", " ").split()]  # fmt: skip
    # the four arc ends (the path's points 0, 3, 6, 9, 12) lie on the ellipse turned a
    # quarter: x = 10 - 2 (0.25 sin), y = 10 + 2 (0.5 cos): radii 0.5 and 1 about (10, 10)
    ends = [(nums[k], nums[k + 1]) for k in (0, 6, 12, 18, 24)]
    for x, y in ends:
        assert ((x - 10) / 0.5) ** 2 + ((y - 10) / 1.0) ** 2 == pytest.approx(1.0)
    assert math.isclose(ends[0][0], ends[-1][0]) and math.isclose(ends[0][1], ends[-1][1])


def test_text_among_non_scaling_strokes_is_refused() -> None:
    doc = DOC.replace("<rect vector-effect", '<text x="0" y="0">x</text><rect vector-effect')
    with pytest.raises(SvgBakeError):
        bake_transforms(doc)
