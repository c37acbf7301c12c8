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
