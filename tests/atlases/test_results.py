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
