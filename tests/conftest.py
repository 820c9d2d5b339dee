"""Shared fixtures: the paper's arm and configurations away from singularities."""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

from selfmotion.robots.planar import paper_arm

# Figures are only written to files: no window, whatever the machine has. Set before anything imports
# Matplotlib (the library itself never picks a backend).
os.environ.setdefault("MPLBACKEND", "Agg")

settings.register_profile("selfmotion", max_examples=40, deadline=None)
settings.load_profile("selfmotion")


@pytest.fixture(scope="session")
def arm():
    return paper_arm()
