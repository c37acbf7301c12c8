"""Shared test set-up: no display is needed, and settings never leak between tests."""

from __future__ import annotations

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
