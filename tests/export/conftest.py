"""Fixtures of the twin's tests (built in :mod:`twin_fixtures`)."""

from twin_fixtures import apartment_episode, apartment_run, door_run

__all__ = ["apartment_episode", "apartment_run", "door_run"]
