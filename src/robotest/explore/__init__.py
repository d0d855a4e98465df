"""Exploration strategies, registered by name, and the replay strategy."""
