"""Shared test set-up: no display is needed, and every run draws the same examples."""

from __future__ import annotations

import os

from hypothesis import settings

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

# Property tests draw the same examples on every machine and every run, so a suite that
# passed once passes again (`make test` is what CI runs). To search new examples, run
# with HYPOTHESIS_PROFILE=explore; a failure found there belongs in a fixed test.
settings.register_profile("fixed", derandomize=True, database=None)
settings.register_profile("explore", max_examples=500)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "fixed"))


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
