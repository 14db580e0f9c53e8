"""Shared fixtures; hypothesis is seeded so that every run checks the same cases."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

import wrenchset as ws

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"

settings.register_profile("wrenchset", derandomize=True, deadline=None, max_examples=60,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("wrenchset")


@pytest.fixture(scope="session")
def robocrane() -> ws.Robot:
    return ws.load_robot(CONFIGS / "robocrane_6x6.yaml")


# one robot per test module, as each module had it
@pytest.fixture(scope="module")
def suspended() -> ws.Robot:
    return ws.load_robot(CONFIGS / "suspended_8x6.yaml")


@pytest.fixture(scope="module")
def planar() -> ws.Robot:
    return ws.load_robot(CONFIGS / "planar_4x3.yaml")
