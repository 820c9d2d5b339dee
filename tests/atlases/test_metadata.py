"""What made an atlas table (selfmotion.atlases.metadata): every setting stored with the tables, and a manifest
that always describes the tables beside it."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from selfmotion.atlases import atlas, read_metadata
from selfmotion.errors import InvalidInputError

from .support import FAST, TORQUE, Interrupted, sample_targets


def test_tables_carry_every_setting(limited_arm, tmp_path):
    pytest.importorskip("pyarrow")
    targets = sample_targets(limited_arm)[:4]
    result = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path / "p",
                   provenance={"grid": 5, "robot": "planar3"}, **FAST)
    npz = result.write(tmp_path / "n", table_format="npz")
    assert result.files is not None
    stored = [read_metadata(path) for path in (result.files.csv, result.files.table, npz.table)]
    assert stored[0] == stored[1] == stored[2]
    meta = stored[0]
    assert meta["fingerprint"] == result.fingerprint
    assert meta["robot"]["limits"]["effort"] == TORQUE and meta["robot"]["limits"]["velocity"] is None
    assert meta["robot"]["lengths"] == [1.0, 1.0, 1.0] and meta["robot"]["gravity"] == 0.0
    assert meta["options"] == {"seeds": 8, "max_step": 0.05, "max_turn": 0.05, "max_length": 500.0, "chunk_size": 3}
    assert meta["trace_options"]["max_step"] == 0.05 and meta["trace_options"]["tolerance"] > 0
    assert meta["provenance"] == {"grid": 5, "robot": "planar3"} and meta["targets"] == 4
    # An infinite limit is kept as such (strict JSON has no inf): "inf", not null (= no limit).
    unlimited = atlas(limited_arm.with_limits(velocity=[np.inf, 2.0, 3.0]), targets[:1], executor="serial",
                      progress=False, out_dir=tmp_path / "inf", **FAST)
    assert read_metadata(unlimited.files.table)["robot"]["limits"]["velocity"] == ["inf", 2.0, 3.0]
    # The CSV is still a plain table for NumPy (its metadata is the sidecar manifest.json).
    plain = np.genfromtxt(result.files.csv, delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert len(plain) == 4


def test_the_manifest_always_describes_the_tables_beside_it(limited_arm, tmp_path, monkeypatch):
    targets = sample_targets(limited_arm)[:6]
    first = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)

    def consistent() -> dict:
        manifest = json.loads((tmp_path / "manifest.json").read_text())
        for name in manifest["tables"]:
            assert read_metadata(tmp_path / name)["fingerprint"] == manifest["fingerprint"]
        return manifest

    assert consistent()["fingerprint"] == first.fingerprint

    def stop(index, rows):
        raise Interrupted

    other = limited_arm.with_limits(effort=[150.0, 100.0, 50.0])
    with pytest.raises(Interrupted):  # a run of other settings, stopped after its first chunk
        atlas(other, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, on_chunk=stop, **FAST)
    assert consistent()["fingerprint"] == first.fingerprint  # still the first run's, and its tables

    import selfmotion.io

    original = selfmotion.io.write_bytes

    def table_disk_full(path, data, **options):  # atlas.csv is written, the binary table is not
        if Path(path).name.startswith("atlas."):
            raise selfmotion.io.OutputError("cannot write: No space left on device")
        return original(path, data, **options)

    monkeypatch.setattr(sys.modules["selfmotion.atlases.results"], "write_bytes", table_disk_full)  # as the atlas writes
    with pytest.raises(selfmotion.io.OutputError):  # the tables of a second run cannot be written completely
        atlas(other, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert not (tmp_path / "manifest.json").exists()  # the folder does not claim to be complete
    with pytest.raises(InvalidInputError, match="no manifest.json"):
        read_metadata(tmp_path / "atlas.csv")
