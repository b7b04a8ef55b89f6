"""Experiments: the only layer that wires worlds, agents, perception and belief."""
