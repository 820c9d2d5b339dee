"""The run's fingerprint (selfmotion.atlases.fingerprint): chunks of another run are not reused."""

from __future__ import annotations

import numpy as np
import pytest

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


def test_every_trace_option_is_in_the_fingerprint(limited_arm):
    import dataclasses

    from selfmotion.atlases.fingerprint import fingerprint
    from selfmotion.atlases.results import AtlasOptions
    from selfmotion.curves.continuation import TraceOptions

    base = AtlasOptions(TraceOptions(**FAST))
    changed = {"max_step": 0.06, "max_turn": 0.06, "max_length": 10.0, "max_steps": 1000, "tolerance": 1e-10,
               "seeds": 9, "self_check": False}
    assert set(changed) == {f.name for f in dataclasses.fields(TraceOptions)}  # a new field must be added here
    keys = {fingerprint(limited_arm, base)}
    for name, value in changed.items():
        keys.add(fingerprint(limited_arm, AtlasOptions(dataclasses.replace(base.trace, **{name: value}))))
    keys.add(fingerprint(limited_arm, AtlasOptions(base.trace, chunk_size=5)))
    assert len(keys) == len(changed) + 2


def _old_layout_key(arm, seeds, max_step, max_turn, max_length, chunk_size):
    """The fingerprint as selfmotion computed it when AtlasOptions had these four tracer fields of its own."""
    import hashlib

    from selfmotion._version import __version__
    from selfmotion.atlases.fingerprint import _digest
    from selfmotion.atlases.results import FORMAT_VERSION

    sink = hashlib.sha256()
    _digest({"format": FORMAT_VERSION, "selfmotion": __version__, "arm_type": type(arm).__qualname__, "arm": arm,
             "options": {"seeds": seeds, "max_step": max_step, "max_turn": max_turn, "max_length": max_length,
                         "chunk_size": chunk_size}}, sink)
    return sink.hexdigest()


def _relabel_chunks(folder, key):
    for path in sorted((folder / "chunks").iterdir()):
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
        arrays["fingerprint"] = np.array(key)
        np.savez(path, **arrays)


def test_a_folder_of_the_old_layout_resumes_when_the_run_is_the_same(limited_arm, tmp_path):
    from selfmotion.curves.continuation import TraceOptions

    from .support import assert_same_table

    targets = sample_targets(limited_arm)[:6]
    first = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    old_key = _old_layout_key(limited_arm, FAST["seeds"], FAST["max_step"], FAST["max_turn"],
                              TraceOptions.max_length, 3)
    assert old_key != first.fingerprint
    _relabel_chunks(tmp_path, old_key)  # the chunk files an older selfmotion wrote for this very run
    resumed = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path,
                    options=TraceOptions(**FAST))
    assert resumed.resumed == 6
    assert_same_table(first, resumed)
    # A tracer setting the old layout could not express (it always used the default) matches no old chunk.
    _relabel_chunks(tmp_path, old_key)
    finer = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path,
                  options=TraceOptions(tolerance=1e-11, **FAST))
    assert finer.resumed == 0


def test_options_and_the_old_keywords_build_one_trace_options(limited_arm):
    from selfmotion.curves.continuation import TraceOptions
    from selfmotion.errors import InvalidInputError

    targets = sample_targets(limited_arm)[:1]
    run = atlas(limited_arm, targets, executor="serial", progress=False, options=TraceOptions(max_turn=0.05),
                seeds=8, max_step=0.05)
    assert run.options.trace == TraceOptions(seeds=8, max_step=0.05, max_turn=0.05)
    assert run.describe()["options"]["seeds"] == 8 and run.describe()["trace_options"]["tolerance"] == 1e-12
    with pytest.raises(InvalidInputError, match="max_step must be a positive number"):
        atlas(limited_arm, targets, executor="serial", progress=False, max_step=-1.0)
    with pytest.raises(InvalidInputError, match="options must be a TraceOptions"):
        atlas(limited_arm, targets, executor="serial", progress=False, options={"max_step": 0.1})
