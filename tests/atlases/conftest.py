"""The atlas tests' fixtures: the paper's arm with torque limits, and its serial atlas (computed once here)."""

from __future__ import annotations

import pytest

from selfmotion.atlases import atlas
from selfmotion.robots.planar import paper_arm

from .support import FAST, TORQUE, sample_targets


@pytest.fixture(scope="package")
def limited_arm():
    return paper_arm().with_limits(effort=TORQUE)


@pytest.fixture(scope="package")
def serial(limited_arm):
    return atlas(limited_arm, sample_targets(limited_arm), executor="serial", progress=False, chunk_size=3, **FAST)
