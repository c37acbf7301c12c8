"""Shared test set-up: no display is needed, and every run draws the same examples."""

from __future__ import annotations

import gc
import os
from collections.abc import Iterator

import pytest
from hypothesis import settings

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

# Property tests draw the same examples on every machine and every run, so a suite that
# passed once passes again (`make test` is what CI runs). To search new examples, run
# with HYPOTHESIS_PROFILE=explore; a failure found there belongs in a fixed test.
settings.register_profile("fixed", derandomize=True, database=None)
settings.register_profile("explore", max_examples=500)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fixed"))


# --------------------------------------------------------------------------- Qt


@pytest.fixture
def gui_thread_gc(qapp: object) -> Iterator[None]:
    """Collect cycles on the GUI thread only, as the application does (`ui.workers`).

    Every test that makes a window needs it (tests/ui/ has it for each test): Python's
    collector otherwise runs in whichever thread allocates, and a worker's simulation
    destroying an earlier test's Qt wrappers off the GUI thread deadlocks against it
    (the GUI thread waits for Qt's lock, the worker for the interpreter's).
    """
    from polyform_gui.ui.workers import GuiGarbageCollector

    collector = GuiGarbageCollector()
    yield
    collector.stop()
    collector.deleteLater()
    gc.collect()  # this test's windows and plots are freed here, on the GUI thread
    # What survives is still referenced (modules, caches, module-scoped runs): moved out of
    # the collector's sight, so that the next test's collections walk only the objects
    # made since (a full collection over a worker's whole heap took a third of a second).
    gc.freeze()


# --------------------------------------------------------------------------- schemas


def _checked(original, name: str):
    from schema_check import schema_validator

    def wrapper(*args, **kwargs):
        out = original(*args, **kwargs)
        errors = sorted(schema_validator(name).iter_errors(out), key=str)
        assert not errors, f"{name} does not match its schema: {errors[0].message}"
        return out

    wrapper.__wrapped__ = original
    return wrapper


def pytest_configure(config) -> None:
    # Every report and every scenario file any test produces is checked against the
    # shipped JSON Schema, at the one place each is made (report_dict / to_dict).
    from polyform_gui.core import report, scenario

    report.report_dict = _checked(report.report_dict, "report")
    scenario.to_dict = _checked(scenario.to_dict, "scenario")
