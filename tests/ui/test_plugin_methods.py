"""A registered plugin method appears in the app's method lists (Scenario dock, sweeps)."""

from __future__ import annotations

import pytest

from polyform_gui.core import plugins


@pytest.fixture
def far_last():
    plugins.register_method("far-last", lambda cost: list(range(len(cost)))[::-1])
    yield "far-last"
    plugins.unregister_method("far-last")


def test_the_scenario_dock_and_the_sweep_window_list_it(far_last, qtbot) -> None:
    from polyform_gui.ui.experiments import ExperimentsWindow
    from polyform_gui.ui.main_window import MainWindow

    window = MainWindow(remember_settings=False)
    qtbot.addWidget(window)
    combo = window.scenario_panel.method
    items = [combo.itemText(i) for i in range(combo.count())]
    assert items == list(plugins.method_names()) and items[-1] == far_last
    exp = ExperimentsWindow()
    qtbot.addWidget(exp)
    listed = [exp.methods_list.item(i).text() for i in range(exp.methods_list.count())]
    assert far_last in listed and listed[:4] == list(plugins.method_names())[:4]
    exp.shutdown()
    window.document.undo_stack.setClean()
    window.close()
