"""Polyform: leader-follower static polygon formation simulator."""

__version__ = "0.1.0"
