"""Perception: pure functions from photos to screens, widgets, comparisons and GUI states."""
