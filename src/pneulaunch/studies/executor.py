"""Where a study's designs run: in this process, or on a dask cluster, with the same results.

Every study builds a table of designs (config key -> SI values) and hands it to
:func:`evaluate`, which cuts it into chunks of about :data:`CHUNK` designs and runs each chunk
on the compiled batch solver (:func:`pneulaunch.designs.simulate_batch`):

- ``local`` (the default): the chunks run one after another in this process; the kernel runs a
  chunk's designs on every core (numba's ``prange``).
- ``dask``: the chunks are tasks of a `dask.distributed <https://distributed.dask.org>`_ cluster:
  a ``LocalCluster`` of one single-threaded worker process per core when no ``scheduler`` is
  given, else the running scheduler at that address (a cluster started by hand, or by
  dask-jobqueue on Slurm or PBS: ``docs/studies.md``). Each task runs the kernel on one thread;
  the parallelism is the cluster's.

A design's result does not depend on its chunk, on the executor nor on the number of threads:
the kernel integrates every design on its own, so both executors give identical numbers
(``tests/studies/test_executor.py``). A chunk of 10^4 designs takes about a second, a thousand
times a task's scheduling cost (about a millisecond). Before any worker starts, the compiled
kernel is loaded once (compiled, the first time on a machine, and cached): workers that compile
it at the same time can corrupt numba's cache.
"""

from __future__ import annotations

import contextlib
import itertools
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np

from pneulaunch.config import LaunchConfig, parse_config
from pneulaunch.errors import ConfigError, require

CHUNK = 10_000  # designs per task
EXECUTORS = ("local", "dask")
Progress = Callable[[int, int], None]  # (designs done, designs in all)


def chunk_slices(n: int, size: int = CHUNK) -> list[slice]:
    """Slices of about ``size`` designs each (equal within one) that cover ``n`` designs.

    >>> chunk_slices(25_000)
    [slice(0, 8333, None), slice(8333, 16667, None), slice(16667, 25000, None)]
    """
    count = max(1, math.ceil(n / size))
    edges = np.linspace(0, n, count + 1).round().astype(int)
    return [slice(int(a), int(b)) for a, b in itertools.pairwise(edges)]


def run_chunk(config_data: dict[str, Any], designs: dict[str, np.ndarray], threads: int | None = None) -> Any:
    """One task: the summary table (:func:`pneulaunch.studies.table.table_of`) of ``designs`` on
    the config ``config_data`` (a plain mapping, so that it travels to a worker as data), with
    the kernel on ``threads`` threads (None: numba's default, every core)."""
    from pneulaunch.designs import simulate_batch
    from pneulaunch.studies.table import table_of

    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    return table_of(simulate_batch(parse_config(config_data), designs))


def warm(config_data: dict[str, Any]) -> float:
    """Load (or compile and cache) the kernel and the config's gas table; returns the time [s]."""
    from pneulaunch.designs import warm_up

    return warm_up(parse_config(config_data))


class LocalExecutor:
    """Tasks in this process, one after another."""

    name = "local"
    threads: int | None = None  # the kernel's default: every core

    def __enter__(self) -> LocalExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    @property
    def workers(self) -> int:
        import numba

        return int(numba.get_num_threads())

    def map(self, fn: Callable[..., Any], tasks: Sequence[tuple], done: Callable[[int], None]) -> list[Any]:
        """``fn(*task)`` for each task in order; ``done(i)`` after task i."""
        out = []
        for i, task in enumerate(tasks):
            out.append(fn(*task))
            done(i)
        return out


class DaskExecutor:
    """Tasks on a dask.distributed cluster: an embedded ``LocalCluster``, or ``scheduler``'s."""

    name = "dask"
    threads = 1  # a task runs the kernel on one thread; the workers are the parallelism

    def __init__(self, scheduler: str | None = None, workers: int | None = None) -> None:
        self.scheduler = scheduler
        self.n_workers = workers
        self.client: Any = None
        self.cluster: Any = None
        self._threads = 0

    def __enter__(self) -> DaskExecutor:
        import os

        distributed = require("distributed", "the dask executor")
        Client, LocalCluster = distributed.Client, distributed.LocalCluster  # noqa: N806

        if self.scheduler is None:
            self.cluster = LocalCluster(
                n_workers=self.n_workers or os.cpu_count() or 1,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=50,  # logging.CRITICAL: the progress bar is the report
            )
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(self.scheduler, timeout="10s")
            except OSError as error:
                raise ConfigError(
                    f"--scheduler: cannot reach a dask scheduler at {self.scheduler!r} ({error})"
                ) from None
        if self.scheduler is None:
            self.client.wait_for_workers(len(self.cluster.workers))
        self._threads = sum(self.client.nthreads().values())
        return self

    def __exit__(self, *exc: object) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    @property
    def workers(self) -> int:
        """Worker threads of the cluster (counted when it opened)."""
        return self._threads

    def warm(self, config_data: dict[str, Any]) -> None:
        """On one worker first, so that the others load what it compiled (a shared cache)."""
        first = sorted(self.client.scheduler_info()["workers"])[:1]
        self.client.submit(warm, config_data, workers=first, pure=False).result()

    def map(self, fn: Callable[..., Any], tasks: Sequence[tuple], done: Callable[[int], None]) -> list[Any]:
        from distributed import as_completed

        futures = [self.client.submit(fn, *task, pure=False) for task in tasks]
        index = {future.key: i for i, future in enumerate(futures)}
        for future in as_completed(futures):
            done(index[future.key])
        return self.client.gather(futures)


def open_executor(name: str = "local", scheduler: str | None = None, workers: int | None = None) -> Any:
    """The executor called ``name`` (``local`` or ``dask``), to be used as a context manager.

    For ``local``, before any work: the kernel is loaded in this process. For ``dask`` without a
    scheduler, the kernel is warmed here before the ``LocalCluster``'s workers start.
    """
    if name not in EXECUTORS:
        raise ConfigError(f"--executor: must be one of {', '.join(EXECUTORS)}, got {name!r}")
    if name == "local":
        if scheduler is not None:
            raise ConfigError("--scheduler: needs --executor dask")
        if workers is not None:
            raise ConfigError("--workers: needs --executor dask (the local kernel uses every core)")
        return LocalExecutor()
    if scheduler is not None and workers is not None:
        raise ConfigError(
            "--workers: only for the embedded LocalCluster; a running scheduler has its own workers"
        )
    return DaskExecutor(scheduler, workers)


@contextlib.contextmanager
def executing(
    config: LaunchConfig, name: str = "local", scheduler: str | None = None, workers: int | None = None
) -> Iterator[Any]:
    """An open executor whose workers have the compiled kernel (and the config's gas table)."""
    executor = open_executor(name, scheduler, workers)
    data = config.to_dict()
    if name == "local" or scheduler is None:
        warm(data)  # here, before any worker process starts
    with executor:
        if name == "dask" and scheduler is not None:
            executor.warm(data)
        yield executor


def evaluate(
    config: LaunchConfig,
    designs: Mapping[str, np.ndarray],
    executor: Any = None,
    progress: Progress | None = None,
    chunk: int = CHUNK,
) -> Any:
    """The summary table (a pandas DataFrame, one row a design in the order given) of
    ``designs`` on ``config``, run in chunks on ``executor`` (default: local)."""
    import pandas as pd

    executor = executor or LocalExecutor()
    columns = {key: np.atleast_1d(np.asarray(values, dtype=float)) for key, values in designs.items()}
    n = len(next(iter(columns.values()))) if columns else 1
    data = config.to_dict()
    slices = chunk_slices(n, chunk)
    tasks = [(data, {k: v[s] for k, v in columns.items()}, executor.threads) for s in slices]
    finished = [0]

    def done(i: int) -> None:
        finished[0] += slices[i].stop - slices[i].start
        if progress is not None:
            progress(finished[0], n)

    if progress is not None:
        progress(0, n)
    parts = executor.map(run_chunk, tasks, done)
    return pd.concat(parts, ignore_index=True)


__all__ = [
    "CHUNK",
    "EXECUTORS",
    "DaskExecutor",
    "LocalExecutor",
    "chunk_slices",
    "evaluate",
    "executing",
    "open_executor",
    "run_chunk",
]
