"""The layer list: visibility, opacity and colour per layer, with a legend."""

from __future__ import annotations

import pytest
from PySide6 import QtCore


@pytest.fixture
def ran(window, qtbot):
    with qtbot.waitSignal(window.runFinished, timeout=60_000):
        assert window.run_all(play=False)
    return window


def test_hiding_a_layer_hides_its_items_and_the_trails_action_follows(ran) -> None:
    window = ran
    panel = window.layers_panel
    row = panel._rows["trails"]
    assert window.stack.layer_shown("trails")
    panel.table.item(row, 0).setCheckState(QtCore.Qt.CheckState.Unchecked)
    assert not window.stack.layer_shown("trails")
    assert not any(item.isVisible() for item in window.stack.entries["trails"].parts())
    assert not window.act_trails.isChecked()
    window.act_trails.setChecked(True)
    assert panel.table.item(row, 0).checkState() == QtCore.Qt.CheckState.Checked
    assert all(item.isVisible() for item in window.stack.entries["trails"].parts())


def test_opacity_and_colour_reach_the_drawing(ran) -> None:
    window = ran
    panel = window.layers_panel
    panel.sliders["paths"].setValue(30)
    assert all(
        item.opacity() == pytest.approx(0.3) for item in window.stack.entries["paths"].parts()
    )
    panel.ask_colour = lambda current: "#ff00aa"
    panel.colour_buttons["goals"].click()
    assert window.goals_layer.vertices.opts["pen"].color().name() == "#ff00aa"
    # Layers in the robots' colours offer no colour of their own.
    assert "trails" not in panel.colour_buttons and "robots" not in panel.colour_buttons


def test_rows_outside_the_phase_are_greyed_and_legends_differ(ran) -> None:
    window = ran
    window.show_phase("scan")
    panel = window.layers_panel
    grey = {
        name
        for name, row in panel._rows.items()
        if panel.table.item(row, 0).foreground().color().name() != "#000000"
    }
    assert grey == {"estimates", "candidates", "paths", "trails", "belief"}
    icons = [panel.table.item(r, 0).icon().pixmap(36, 12).toImage() for r in panel._rows.values()]
    assert all(not icon.isNull() for icon in icons)
    styles = {e.pen.style() for e in window.stack.entries.values()}
    assert len(styles) >= 4  # solid, dotted, dashed, dash-dot
