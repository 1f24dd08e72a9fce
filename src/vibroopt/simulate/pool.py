"""This process's worker processes for large batches: one pool, started once, kept, stopped at exit.

A forkserver (else spawn) pool, safe to start with threads running; its server imports the
fast simulator and loads its compiled kernels (``_forkserver``), so that a worker forked
from it starts in milliseconds with them. Light to import (the standard library only): a
command starts the pool before its heavy imports.
"""
from __future__ import annotations

import atexit
import multiprocessing as mp
import os
import signal
import sys
import threading

#: batches smaller than this run in process (a pool costs ~0.1 s to start)
PARALLEL_MIN = 2048

_POOL = {}  # {"pool": multiprocessing.Pool, "size": int}
_LOCK = threading.RLock()
_STARTING = threading.Event()  # a background start (``start``) under way


def workers() -> int:
    """Worker processes for large batches: $VIBROOPT_WORKERS, else the CPU count (1 in a worker)."""
    if mp.parent_process() is not None:
        return 1  # a worker process (of this pool, a batch or a cluster) does not start another
    env = os.environ.get("VIBROOPT_WORKERS", "").strip()
    if env:
        try:
            return max(int(env), 1)
        except ValueError:
            pass
    return os.cpu_count() or 1


def size() -> int | None:
    """Workers of the running pool (None: none running)."""
    return _POOL.get("size")


def get(n_workers: int):
    """The pool of ``n_workers`` (started on first use, kept for the next batches). Thread-safe."""
    with _LOCK:
        if _POOL.get("size") == n_workers:
            return _POOL["pool"]
        _stop_running()
        _POOL.update(pool=_context().Pool(n_workers, initializer=_worker_init), size=n_workers)
        return _POOL["pool"]


#: what the fork server imports: the fast path's kernels, and the mounts' when a command
#: asked for them (``start(isolated=True)``; kept for later servers of this process)
_PRELOAD = [f"{__package__}._forkserver"]


def _context():
    if "forkserver" not in mp.get_all_start_methods():
        return mp.get_context("spawn")
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(list(_PRELOAD))
    return ctx


def start(n_designs: int | None = None, isolated: bool = False) -> None:
    """Start the pool in a background thread if a batch of ``n_designs`` (None: any size)
    would use it: its server loads the kernels while this process goes on, with
    ``isolated`` also the kernels of the drive on mounts (~0.3 s more; else each worker
    loads them at its first such batch)."""
    n_workers = workers()
    if n_workers < 2 or (n_designs is not None and n_designs < PARALLEL_MIN) or size() == n_workers \
            or _STARTING.is_set():  # not needed, running, or on its way (the CLI and the workflow both ask)
        return
    _STARTING.set()
    if isolated and f"{__package__}._forkserver_isolated" not in _PRELOAD:
        _PRELOAD.append(f"{__package__}._forkserver_isolated")
    if _context().get_start_method() == "forkserver":  # the server now (its pid known to ``stop``),
        from multiprocessing import forkserver       # the workers when it has loaded the kernels

        forkserver.ensure_running()
    threading.Thread(target=_start_quietly, args=(n_workers,), name="vibroopt-pool-start", daemon=True).start()


def _start_quietly(n_workers):
    try:
        get(n_workers)
    except Exception:  # noqa: BLE001 - the batch that needs the pool starts it again, and reports
        pass
    finally:
        _STARTING.clear()


#: the workers' niceness above the command's: while a search's verification runs on them,
#: the figures the command draws meanwhile come first (the command waits for both)
WORKER_NICENESS = 5


def _worker_init():
    # Ctrl-C reaches the whole process group: the parent stops the pool, the workers stay quiet
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        os.nice(WORKER_NICENESS)
    except OSError:
        pass
    # a job's exception travels to the parent (the pool wraps it); what a worker would print
    # itself is the pool's own traceback when the parent has gone (a broken result pipe)
    sys.stderr = open(os.devnull, "w")  # noqa: SIM115 - for the worker's life


@atexit.register
def stop() -> None:
    """Stop the pool and its fork server (also one still loading the kernels)."""
    if _stop_running():
        return
    server = getattr(getattr(mp, "forkserver", None), "_forkserver", None)
    pid = getattr(server, "_forkserver_pid", None)
    if _STARTING.is_set() and pid is not None:
        # a start still loading the kernels (the command ended early, e.g. on a bad input): the
        # server would fork the requested workers after this process has gone, and they would
        # print tracebacks into its terminal
        try:
            os.kill(pid, signal.SIGTERM)
            server._stop()  # reaped, and forgotten: a later start spawns a new one
        except OSError:
            pass


def _stop_running() -> bool:
    """Stop the running pool and its fork server; False if none was running."""
    pool = _POOL.pop("pool", None)
    _POOL.pop("size", None)
    if pool is None:
        return False
    pool.terminate()
    pool.join()
    # and the fork server, which has reaped the workers: waited for here, their CPU time
    # counts as this process's children's (getrusage, /usr/bin/time)
    server = getattr(getattr(mp, "forkserver", None), "_forkserver", None)
    if getattr(server, "_forkserver_pid", None) is not None:
        try:
            server._stop()
        except OSError:  # its socket's folder already removed at exit
            pass
    return True


def terminate_on_interrupt() -> None:
    """After an interrupt: keep the pool from replacing the workers being killed (a busy
    one would be replaced by a new one, which then outlives the command)."""
    import multiprocessing.pool

    handler = getattr(_POOL.get("pool"), "_worker_handler", None)
    if handler is not None:
        handler._state = multiprocessing.pool.TERMINATE
