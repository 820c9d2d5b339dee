"""Chunks (selfmotion.atlases.chunks): an interrupted atlas resumes to the same table; deleted or damaged chunks
are recomputed."""

from __future__ import annotations

import pytest

from selfmotion.atlases import atlas

from .support import FAST, Interrupted, assert_same_table, sample_targets


@pytest.mark.slow
@pytest.mark.parametrize("executor", ["serial", "process"])
def test_interrupted_atlas_resumes_to_the_same_table(serial, limited_arm, tmp_path, executor):
    targets = sample_targets(limited_arm)
    seen = []

    def stop_after_two(index, rows):
        seen.append(index)
        if len(seen) == 2:
            raise Interrupted

    with pytest.raises(Interrupted):
        atlas(limited_arm, targets, executor=executor, workers=2, progress=False, chunk_size=3, out_dir=tmp_path,
              on_chunk=stop_after_two, **FAST)
    written = sorted(p.name for p in (tmp_path / "chunks").iterdir())
    assert written == sorted(f"chunk-{index:05d}.npz" for index in seen)
    resumed = atlas(limited_arm, targets, workers=2, progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert resumed.resumed == sum(len(serial.results[3 * index:3 * index + 3]) for index in seen)
    assert_same_table(serial, resumed)


def test_deleted_or_damaged_chunks_are_recomputed(serial, limited_arm, tmp_path):
    targets = sample_targets(limited_arm)
    first = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert first.resumed == 0
    (tmp_path / "chunks" / "chunk-00002.npz").unlink()
    again = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert again.resumed == len(targets) - 3
    assert_same_table(serial, again)

    # A damaged chunk file is not trusted.
    (tmp_path / "chunks" / "chunk-00001.npz").write_bytes(b"not an npz file")
    repaired = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert repaired.resumed == len(targets) - 3
    assert_same_table(serial, repaired)
