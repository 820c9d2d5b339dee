"""Where chunks run (selfmotion.atlases.engines): a process pool and Dask give the serial table; workers that die
or outlive their parent."""

from __future__ import annotations

import os
import signal
import sys

import numpy as np
import pytest

from selfmotion.atlases import WorkerLostError, atlas
from selfmotion.robots.planar import paper_arm

from .support import CLI_FAST, FAST, assert_same_table, child_pids, is_running, run_cli, sample_targets, wait_for


@pytest.mark.slow
def test_process_pool_and_dask_give_the_serial_table(serial, limited_arm):
    targets = sample_targets(limited_arm)
    pooled = atlas(limited_arm, targets, workers=2, progress=False, chunk_size=3, **FAST)
    assert_same_table(serial, pooled)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        on_dask = atlas(limited_arm, targets, scheduler=cluster.scheduler_address, progress=False, chunk_size=3,
                        **FAST)
    assert_same_table(serial, on_dask)


class KillingArm:
    """The paper's arm, except that a worker process (not the test's) computing a target with x < -2 is killed."""

    def __init__(self) -> None:
        self._arm = paper_arm()
        self.parent = os.getpid()

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self._arm, name)

    def task_error(self, q, target):
        if target[0] < -2.0 and os.getpid() != self.parent:
            os.kill(os.getpid(), signal.SIGKILL)
        return self._arm.task_error(q, target)


@pytest.mark.slow
def test_a_killed_worker_says_how_many_chunks_are_saved_and_a_rerun_resumes(tmp_path):
    arm = KillingArm()
    targets = np.array([[2.0, 0.0], [0.5, 0.5], [-2.5, 0.0], [1.0, 1.0]])
    with pytest.raises(WorkerLostError) as caught:
        atlas(arm, targets, workers=1, chunk_size=1, progress=False, out_dir=tmp_path, **FAST)
    saved = sorted(p.name for p in (tmp_path / "chunks").glob("chunk-*.npz"))
    assert "chunk-00002.npz" not in saved
    message = str(caught.value)
    assert f"{len(saved)} of 4 chunks are saved in {tmp_path / 'chunks'}" in message
    assert "run the same command again to resume" in message and "\n" not in message
    resumed = atlas(arm, targets, executor="serial", chunk_size=1, progress=False, out_dir=tmp_path, **FAST)
    assert resumed.resumed == len(saved)
    assert [row.status for row in resumed.results] == ["ok", "ok", "ok", "ok"]
    with pytest.raises(WorkerLostError, match="0 of 1 chunks were computed but not kept: give out_dir"):
        atlas(arm, targets[2:3], workers=1, progress=False, **FAST)


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="watches processes through /proc")
def test_workers_end_with_a_killed_parent(tmp_path):
    with open(tmp_path / "run.log", "wb") as log:
        run = run_cli("atlas", "--grid", "12", "--out", str(tmp_path / "atlas"), "--workers", "2", *CLI_FAST,
                   stdout=log, stderr=log)
    workers: list[int] = []
    try:
        wait_for(lambda: any((tmp_path / "atlas" / "chunks").glob("chunk-*.npz")))
        workers = child_pids(run.pid)  # the two workers and multiprocessing's resource tracker
        assert len(workers) >= 2
        run.send_signal(signal.SIGKILL)
        run.wait(timeout=30)
        wait_for(lambda: not any(is_running(pid) for pid in workers), timeout=5.0)
    finally:
        for pid in workers:  # on failure, leave no orphan behind
            if is_running(pid):
                os.kill(pid, signal.SIGKILL)
        if run.poll() is None:
            run.kill()
