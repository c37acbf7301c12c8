"""Dock panels: scenario, permutations, playback, metrics, matrices."""
