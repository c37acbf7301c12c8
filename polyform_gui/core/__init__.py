"""Numerical core: numpy and scipy only, never Qt."""
