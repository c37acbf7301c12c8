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


def test_a_failing_plugin_is_a_message_and_the_app_goes_on(window, qtbot) -> None:
    import dataclasses

    plugins.register_method("boom", lambda cost: 1 / 0)
    try:
        doc = window.document
        doc.new(dataclasses.replace(doc.scenario, method="boom"), None)
        with qtbot.waitSignal(window.runFailed, timeout=120_000) as failed:
            window.run_all(play=False)
        assert "method boom failed: ZeroDivisionError" in failed.args[0]
        assert window.errors and window.errors[-1][0] == "Simulation failed"
        # The scenario is still open, and a built-in method runs as before.
        doc.new(dataclasses.replace(doc.scenario, method="greedy"), None)
        with qtbot.waitSignal(window.runFinished, timeout=120_000) as finished:
            window.run_all(play=False)
        assert finished.args[0].method == "greedy"
    finally:
        plugins.unregister_method("boom")
        window.document.undo_stack.setClean()
