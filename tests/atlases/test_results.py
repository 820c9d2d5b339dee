"""The atlas table and its files (selfmotion.atlases.results): CSV, NPZ and Parquet read back bit for bit."""

from __future__ import annotations

import json

import numpy as np
import pytest

from selfmotion.atlases import load_table


def test_written_tables_read_back(serial, limited_arm, tmp_path):
    npz = serial.write(tmp_path / "npz", table_format="npz")
    assert npz.table_format == "npz" and npz.table.name == "atlas.npz"
    expected = serial.table
    for path in (npz.csv, npz.table):
        loaded = load_table(path)
        assert list(loaded) == list(serial.columns)
        for name in serial.columns:
            if expected[name].dtype.kind == "f":
                np.testing.assert_array_equal(loaded[name], expected[name])  # repr() in CSV keeps every bit
            else:
                assert loaded[name].tolist() == expected[name].tolist()
    manifest = json.loads(npz.manifest.read_text())
    assert manifest["fingerprint"] == serial.fingerprint and manifest["targets"] == len(serial)


def test_parquet_table_reads_back(serial, tmp_path):
    pytest.importorskip("pyarrow")
    expected = serial.table
    parquet = serial.write(tmp_path / "parquet", table_format="parquet")
    assert parquet.table_format == "parquet" and parquet.table.name == "atlas.parquet"
    loaded = load_table(parquet.table)
    assert list(loaded) == list(serial.columns)
    for name in serial.columns:
        if expected[name].dtype.kind == "f":
            assert loaded[name].tobytes() == expected[name].tobytes(), name
        else:
            assert loaded[name].tolist() == expected[name].tolist(), name


def test_atlas_options_hold_one_trace_options_and_keep_the_old_keywords_and_keys():
    import dataclasses
    import pickle

    from selfmotion.atlases.results import AtlasOptions
    from selfmotion.curves.continuation import TraceOptions
    from selfmotion.errors import InvalidInputError

    options = AtlasOptions(seeds=12, max_step=0.02)  # the old fields, a convenience
    assert options.trace == TraceOptions(seeds=12, max_step=0.02) and options.chunk_size == 4
    assert AtlasOptions(TraceOptions(max_turn=0.03), max_turn=0.05).trace.max_turn == 0.05  # keywords override
    assert (options.seeds, options.max_step, options.max_turn, options.max_length) == (12, 0.02, 0.04, 500.0)
    assert options.record() == {"seeds": 12, "max_step": 0.02, "max_turn": 0.04, "max_length": 500.0, "chunk_size": 4}
    assert pickle.loads(pickle.dumps(options)) == options  # it travels to worker processes
    assert dataclasses.replace(options, chunk_size=7).trace == options.trace
    for bad, message in ((dict(max_turn=float("nan")), "max_turn must be a positive number"),
                         (dict(seeds=0), "seeds must be a positive integer"),
                         (dict(chunk_size=0), "chunk_size must be a positive integer"),
                         (dict(trace={"max_step": 0.1}), "trace must be a TraceOptions")):
        with pytest.raises(InvalidInputError, match=message):
            AtlasOptions(**bad)
