"""One run per folder (selfmotion.atlases.lock): a second run is refused, a killed run leaves no lock, another
thread cannot write into a locked folder."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading

import pytest

from selfmotion.atlases import FolderInUseError, atlas, grid
from selfmotion.atlases.lock import locked_folder

from .support import CLI_FAST, FAST, lock_is_held, run_cli, wait_for


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="watches processes through /proc")
def test_a_second_run_into_a_busy_folder_is_refused_and_a_killed_run_leaves_no_lock(tmp_path, limited_arm):
    out = tmp_path / "atlas"
    with open(tmp_path / "first.log", "wb") as log:
        first = run_cli("atlas", "--grid", "12", "--out", str(out), "--serial", "--chunk-size", "1", *CLI_FAST,
                     stdout=log, stderr=log)
    try:
        wait_for(lambda: lock_is_held(out) and any((out / "chunks").glob("chunk-*.npz")))
        second = run_cli("atlas", "--grid", "3", "--out", str(out), "--serial", *CLI_FAST,
                      stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        stdout, stderr = second.communicate(timeout=120)
        assert second.returncode == 2
        lines = stderr.decode().strip().splitlines()
        assert len(lines) == 1 and f"in use by another atlas run (pid {first.pid}" in lines[0], lines
        assert first.poll() is None  # the first run goes on
        first.send_signal(signal.SIGKILL)
        first.wait(timeout=30)
    finally:
        if first.poll() is None:
            first.kill()
    assert not (out / "manifest.json").exists()  # the killed run wrote no tables, and says nothing it did not do
    # The lock died with the process: the next run into the folder works and reuses nothing of another grid.
    again = atlas(limited_arm, grid(limited_arm, 3), executor="serial", progress=False, out_dir=out, **FAST)
    assert again.files is not None and again.files.manifest.is_file()


def test_another_thread_cannot_write_into_a_locked_folder(tmp_path, limited_arm):
    errors = []

    def other_run():
        try:
            atlas(limited_arm, [[2.0, 0.0]], executor="serial", progress=False, out_dir=tmp_path, **FAST)
        except FolderInUseError as exc:
            errors.append(str(exc))

    with locked_folder(tmp_path):
        thread = threading.Thread(target=other_run)
        thread.start()
        thread.join()
        # the same thread may re-enter (the command line holds the lock around the atlas and its map)
        inner = atlas(limited_arm, [[2.0, 0.0]], executor="serial", progress=False, out_dir=tmp_path, **FAST)
    assert len(errors) == 1 and "in use by another atlas run in this process" in errors[0]
    assert inner.results[0].status == "ok"
    with locked_folder(tmp_path):  # released
        pass
