import json
import os
import stat

import numpy as np
import pytest

from selfmotion.errors import OutputError
from selfmotion.io import dumps_json, write_bytes, write_csv, write_json, write_text


def test_writes_are_whole_or_nothing(tmp_path, monkeypatch):
    target = tmp_path / "out.txt"
    write_text(target, "first")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OutputError, match="cannot write"):
        write_text(target, "second")
    assert target.read_text() == "first"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]  # no temporary left behind


def test_files_get_the_usual_permissions(tmp_path):
    path = write_bytes(tmp_path / "a.bin", b"x")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask


def test_unwritable_folder_is_a_clear_error():
    with pytest.raises(OutputError, match="choose a writable path"):
        write_text("/proc/selfmotion-no/x.txt", "x")


def test_json_is_strict_and_numpy_aware(tmp_path):
    data = {"a": np.array([1.0, np.nan, np.inf]), "b": np.float64(2.5), "c": np.bool_(True), "d": (1, 2)}
    text = dumps_json(data)
    assert json.loads(text) == {"a": [1.0, None, None], "b": 2.5, "c": True, "d": [1, 2]}
    write_json(tmp_path / "x.json", data)
    assert json.loads((tmp_path / "x.json").read_text())["b"] == 2.5


def test_csv_keeps_full_precision(tmp_path):
    value = 0.1 + 0.2
    write_csv(tmp_path / "t.csv", ["x"], [[value]])
    assert float((tmp_path / "t.csv").read_text().splitlines()[1]) == value
