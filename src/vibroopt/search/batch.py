"""Evaluation on many processes: local worker processes or a Dask distributed cluster.

A population is split into chunks of ``chunk_size`` designs, one task each, so that every
task is still a vectorised call of the fast simulator (a task per design would spend its
time on overheads). The chunks are the same ones the in-process evaluation uses
(``DesignProblem.chunk_size``), so a design's numbers do not depend on where it ran: a
search gives the same front on one process, on local workers or on a cluster.

Executors are anything with ``submit(fn, *args)`` returning a future with ``result()``:
a ``concurrent.futures.ProcessPoolExecutor`` (spawned, not forked, because the batch
drives its searches from threads) or a ``dask.distributed.Client``.
"""
from __future__ import annotations

import os
import signal
import threading
from contextlib import contextmanager
from typing import Iterator

import pandas as pd



def _quiet_worker():
    """Ctrl-C reaches the whole process group: a worker leaves it to the command, which
    stops its workers (no traceback from each of them)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def spawn_pool(n_workers: int):
    """A process pool that is safe to start from a threaded program (spawn, not fork)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    pool = ProcessPoolExecutor(max_workers=max(1, n_workers), mp_context=multiprocessing.get_context("spawn"),
                               initializer=_quiet_worker)
    # every worker started now (a task each), from this thread with SIGINT ignored, so that
    # each is born ignoring it: one spawned later for a search thread's task (no signal
    # handling there) would take a Ctrl-C while still importing, and print a traceback
    for _ in range(max(1, n_workers)):
        submit(pool, int)
    return pool


def evaluate_chunk(design, transient: bool, chunk_size: int) -> pd.DataFrame:
    """The fast simulator on one chunk (a module-level function: sent to workers)."""
    from ..simulate.steady import evaluate

    return evaluate(design, transient=transient, chunk_size=chunk_size)


def evaluate_each(designs: list, transient: bool) -> list:
    """The fast simulator on each design of a list in turn (designs that cannot share a
    block: other drag grids); a module-level function, sent to workers."""
    from ..simulate.steady import evaluate

    return [evaluate(design, transient=transient) for design in designs]


def submit(executor, fn, *args):
    """``executor.submit``; Dask tasks are marked impure (no hashing of Design objects).

    A process pool spawns its workers inside ``submit``: SIGINT is ignored meanwhile, so a
    worker is born ignoring it (a Ctrl-C while it still imports would print a traceback)."""
    if _is_dask(executor):
        return executor.submit(fn, *args, pure=False)
    with _sigint_ignored():
        return executor.submit(fn, *args)


@contextmanager
def _sigint_ignored():
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _is_dask(executor) -> bool:
    return type(executor).__module__.startswith("distributed")


class ChunkedEvaluator:
    """``evaluate(design, transient) -> DataFrame`` on an executor, a block of at most
    ``chunk_size`` designs per task.

    ``n_parts``: each population cut into that many equal blocks instead (still at most
    ``chunk_size`` each). A design's row does not depend on its block (the fast simulator's rows are
    independent: tests/search/test_batch.py), so the history is the in-process one bit for
    bit, on any number of workers.
    """

    def __init__(self, executor, chunk_size: int = 128, n_parts: int | None = None):
        self.executor = executor
        self.chunk_size = max(int(chunk_size), 1)
        self.n_parts = None if n_parts is None else max(int(n_parts), 1)

    def __call__(self, design, transient):
        n = design.n
        block = self.chunk_size
        if self.n_parts is not None:
            block = min(block, -(-n // min(self.n_parts, max(n, 1))))
        parts = [design.take(slice(i, min(i + block, n))) for i in range(0, n, block)]
        futures = [submit(self.executor, evaluate_chunk, part, transient, block) for part in parts]
        return pd.concat([f.result() for f in futures], ignore_index=True)


@contextmanager
def executor(workers: int | None = None, scheduler: str | None = None) -> Iterator[object]:
    """Local worker processes (``workers``, default the CPU count) or, with a scheduler
    address, a ``dask.distributed.Client`` connected to that cluster."""
    if scheduler:
        try:
            from dask.distributed import Client
        except ImportError:
            raise ImportError('a Dask scheduler needs the cluster extra: pip install -e ".[cluster]"') from None

        client = Client(scheduler)
        try:
            yield client
        finally:
            try:
                client.close(timeout=2)
            except Exception:  # noqa: BLE001 - an interrupted client may already be closing
                pass
    else:
        pool = spawn_pool(workers or os.cpu_count() or 1)
        try:
            yield pool
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)  # interrupted: do not wait for the tasks
            raise
        pool.shutdown()


__all__ = ["spawn_pool", "evaluate_chunk", "evaluate_each", "submit", "ChunkedEvaluator", "executor"]
