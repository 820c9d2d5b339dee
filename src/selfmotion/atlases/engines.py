"""Where chunks run: serially, on a local process pool, or on a Dask cluster.

The workers of the local pool end with the process that started them: a
``SIGKILL`` of ``selfmotion atlas`` leaves no orphan computing on (see
:func:`exit_with_parent`). A worker that dies (killed, out of memory) breaks the
pool; :func:`is_lost_worker` recognizes that failure (and Dask's
``KilledWorker``), which the atlas reports as :class:`WorkerLostError`.
"""


from __future__ import annotations

import os
import sys
import threading
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..errors import InvalidInputError, MissingDependencyError, WorkerLostError  # noqa: F401 - WorkerLostError: re-exported

#: Seconds between two looks of a worker's watch thread at its parent.
PARENT_POLL_INTERVAL = 0.5
#: ``prctl`` option: the signal the kernel sends a process when its parent dies (Linux).
_PR_SET_PDEATHSIG = 1


def is_lost_worker(exc: BaseException) -> bool:
    """Whether ``exc`` says a worker process died: a broken local pool, or Dask's ``KilledWorker``."""
    from concurrent.futures.process import BrokenProcessPool

    return isinstance(exc, BrokenProcessPool) or type(exc).__name__ == "KilledWorker"


def _watch_parent(parent_pid: int) -> None:
    import multiprocessing
    from multiprocessing.connection import wait

    parent = multiprocessing.parent_process()
    sentinel = getattr(parent, "sentinel", None)
    while True:
        if sentinel is not None:
            if wait([sentinel], timeout=PARENT_POLL_INTERVAL):
                os._exit(1)  # the parent's end of the pipe closed: it died
        else:
            threading.Event().wait(PARENT_POLL_INTERVAL)
        if os.name == "posix" and os.getppid() != parent_pid:  # re-parented: the parent died
            os._exit(1)


def exit_with_parent(parent_pid: int) -> None:
    """Pool initializer: end this worker process as soon as the process ``parent_pid`` that started it dies.

    On Linux the kernel kills the worker when its parent dies
    (``prctl(PR_SET_PDEATHSIG, SIGKILL)``); everywhere a daemon thread also watches
    the parent (the sentinel of :func:`multiprocessing.parent_process`, and on POSIX
    ``os.getppid()``) and ends the worker with ``os._exit`` once it is gone.
    """
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            import signal

            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the watch thread still ends the worker
            pass
    if os.name == "posix" and os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), name="selfmotion-parent-watch", daemon=True).start()


@dataclass
class Engine:
    """Where chunks run: an executor (``None``: this process), its description, and how to close it."""

    executor: Any  # None: run in this process
    description: str
    close: Callable[[bool], None] = field(default=lambda failed: None)


def _dask_engine(scheduler: Any) -> Engine:
    try:
        from distributed import Client
    except ImportError:
        raise MissingDependencyError(
            "running the atlas on a Dask cluster needs dask.distributed: pip install 'dask[distributed]'"
        ) from None
    if isinstance(scheduler, Client):
        return Engine(scheduler.get_executor(), f"dask {scheduler.scheduler.address}")
    address = getattr(scheduler, "scheduler_address", scheduler)  # a LocalCluster, or an address
    if not isinstance(address, str):
        raise InvalidInputError(
            f"scheduler must be a Dask scheduler address ('tcp://host:port') or Client, got {scheduler!r}"
        )
    try:
        client = Client(address, timeout="20s")
    except OSError as exc:
        raise InvalidInputError(f"cannot connect to the Dask scheduler at {address}: {exc}; start one "
                                "(`dask scheduler` and `dask worker ADDRESS`) or check the address") from exc
    return Engine(client.get_executor(), f"dask {address}", lambda failed: client.close())


def _close_pool(pool: Any, failed: bool) -> None:
    """Shut the pool down; after a failure (an error, Ctrl-C, SIGTERM) end its workers first, so that the
    exit neither waits for their running chunks nor leaves their semaphores to the resource tracker."""
    if failed:
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.terminate()
    pool.shutdown(wait=True, cancel_futures=True)


def open_engine(executor: Any, scheduler: Any, workers: int | None, chunks: int) -> Engine:
    """The engine for :func:`~selfmotion.atlases.atlas`'s ``executor``/``scheduler``/``workers`` (``chunks`` pending)."""
    if scheduler is not None:
        if executor is not None:
            raise InvalidInputError("give either executor or scheduler (a Dask cluster), not both")
        return _dask_engine(scheduler)
    if isinstance(executor, str) and "://" in executor:
        return _dask_engine(executor)
    if executor == "serial":
        return Engine(None, "serial")
    if executor is None or executor == "process":
        if workers is not None and not (isinstance(workers, (int, np.integer)) and workers >= 1):
            raise InvalidInputError(f"workers must be a positive integer, got {workers!r}")
        count = int(workers) if workers is not None else (os.cpu_count() or 1)
        count = max(1, min(count, chunks))
        import concurrent.futures as futures
        import multiprocessing

        # spawn: no fork of a process that may run threads (tqdm, Dask); the same on every platform.
        pool = futures.ProcessPoolExecutor(max_workers=count, mp_context=multiprocessing.get_context("spawn"),
                                           initializer=exit_with_parent, initargs=(os.getpid(),))
        return Engine(pool, f"process pool ({count} worker{'s' if count > 1 else ''})",
                       lambda failed: _close_pool(pool, failed))
    if hasattr(executor, "submit"):
        return Engine(executor, type(executor).__name__)
    raise InvalidInputError(
        f"executor must be None or 'process' (local process pool), 'serial', a Dask scheduler address "
        f"('tcp://host:port') or a concurrent.futures.Executor, got {executor!r}"
    )

