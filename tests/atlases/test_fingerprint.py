"""The run's fingerprint (selfmotion.atlases.fingerprint): chunks of another run are not reused."""

from __future__ import annotations

import numpy as np

from selfmotion.atlases import atlas

from .support import FAST, sample_targets


def test_chunks_of_another_run_are_not_reused(serial, limited_arm, tmp_path):
    targets = sample_targets(limited_arm)[:6]
    atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    other_limits = limited_arm.with_limits(effort=[150.0, 100.0, 50.0])
    rerun = atlas(other_limits, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert rerun.resumed == 0
    # Halving the torque limits divides every sustainable speed by sqrt(2) (|s| = sqrt(tau_max / |t|)).
    ok = rerun.table["status"] == "ok"
    np.testing.assert_allclose(rerun.table["max_speed"][ok] * np.sqrt(2.0), serial.table["max_speed"][:6][ok],
                               rtol=1e-12)
    fewer = atlas(other_limits, targets[:3], executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert fewer.resumed == 3  # the first chunk is the same run's
    assert sorted(p.name for p in (tmp_path / "chunks").iterdir()) == ["chunk-00000.npz"]
