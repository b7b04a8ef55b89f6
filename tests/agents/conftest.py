"""Fixtures shared by the agents' tests."""

import pytest
from safe_world import load_safe


@pytest.fixture
def safe():
    """The foreign safe fixture, freshly loaded."""
    return load_safe()
