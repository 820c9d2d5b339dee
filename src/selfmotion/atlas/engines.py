"""Where chunks run: serially, on a local process pool, or on a Dask cluster."""


from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..errors import InvalidInputError, MissingDependencyError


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


def open_engine(executor: Any, scheduler: Any, workers: int | None, chunks: int) -> Engine:
    """The engine for :func:`~selfmotion.atlas.atlas`'s ``executor``/``scheduler``/``workers`` (``chunks`` pending)."""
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
        pool = futures.ProcessPoolExecutor(max_workers=count, mp_context=multiprocessing.get_context("spawn"))
        return Engine(pool, f"process pool ({count} worker{'s' if count > 1 else ''})",
                       lambda failed: pool.shutdown(wait=not failed, cancel_futures=True))
    if hasattr(executor, "submit"):
        return Engine(executor, type(executor).__name__)
    raise InvalidInputError(
        f"executor must be None or 'process' (local process pool), 'serial', a Dask scheduler address "
        f"('tcp://host:port') or a concurrent.futures.Executor, got {executor!r}"
    )

