"""Re-simulation of chosen designs with the reference integrator, beside the fast figures.

The designs are rebuilt from their decision vectors (the ``x...`` columns of the tables)
through the same ``DesignSpace``, so the reference integrator sees exactly the design
the fast simulator saw. A reference run of a 40 s profile takes about a second on the
compiled engine (``engine="dop853"``, the yardstick: tens of seconds); they run in
parallel on an executor (anything with ``submit(fn, *args)`` returning a future with
``done()`` and ``result()``: ``LocalPool``, a ``concurrent.futures`` pool or a
``dask.distributed.Client``).
"""
from __future__ import annotations

import time

import numpy as np
import pandas as pd

from ..physics.metrics import METRIC_NAMES
from ..simulate.pool import workers
from .batch import submit
from .variables import DesignSpace

#: the fast simulator's stated agreement with the reference (simulate/steady.py)
TOLERANCE = 1e-3
#: absolute floors by unit suffix: below them a difference is round-off around zero
#: (a power of 1e-7 kW in both simulators is zero), not a disagreement
ABS_FLOOR = {"_kW": 1e-3, "_m_s2": 1e-3, "_m_s": 1e-4, "_m": 1e-3, "_N": 1.0, "_Nm": 1.0, "_rpm": 1e-2,
             "_h": 1e-3, "_frac": 1e-6}
ABS_FLOOR_DIMENSIONLESS = 1e-6


def abs_floor(metric: str) -> float:
    """The absolute tolerance below which two values of ``metric`` agree (its unit's floor)."""
    for suffix in sorted(ABS_FLOOR, key=len, reverse=True):
        if metric.endswith(suffix):
            return ABS_FLOOR[suffix]
    return ABS_FLOOR_DIMENSIONLESS


class _AsyncFuture:
    """A ``multiprocessing`` AsyncResult as a future: done(), result()."""

    def __init__(self, async_result):
        self._r = async_result

    def done(self):
        return self._r.ready()

    def result(self):
        return self._r.get()


class _Deferred:
    """A job run in this process when its result is first asked for."""

    def __init__(self, fn, args):
        self._job, self._value = (fn, args), None

    def done(self):
        return True

    def result(self):
        if self._job is not None:
            fn, args = self._job
            self._value, self._job = fn(*args), None
        return self._value


class LocalPool:
    """This process's worker pool (``simulate.steady``'s: forkserver, safe with threads,
    workers ignoring SIGINT, started once and kept) behind ``submit(fn, *args)``.

    With one worker (``--workers 1``, or inside a worker process) a job runs in this
    process when its result is asked for. Jobs go to the pool in the order submitted.
    """

    def __init__(self, n_workers: int | None = None):
        self.n_workers = workers() if n_workers is None else max(int(n_workers), 1)

    def submit(self, fn, *args):
        if self.n_workers <= 1:
            return _Deferred(fn, args)
        from ..simulate import pool

        return _AsyncFuture(pool.get(self.n_workers).apply_async(fn, args))

    def shutdown(self, *args, **kwargs):
        """The pool stays for the process's next jobs (it is stopped at exit)."""


def reference_metrics(design, progress=None, engine: str = "compiled") -> dict:
    """Metrics, status and wall time of one design (N = 1) by the reference integrator.

    A module-level function, so that it can be sent to worker processes.
    """
    from ..simulate.reference import simulate_reference

    result = simulate_reference(design, progress=progress, engine=engine)
    out = dict(result.metrics)
    out["status"] = result.status
    out["warnings"] = result.warnings
    out["wall_time_s"] = float(result.info.get("wall_time_s", np.nan))
    return out


def submit_reference(designs: list, executor, engine: str = "compiled") -> list:
    """Futures of ``reference_metrics`` of each design on ``executor`` (submitted now)."""
    return [submit(executor, reference_metrics, d, None, engine) for d in designs]


def collect(futures: list, tick=None, done=None) -> list:
    """The results of ``futures`` in order. ``tick()`` is called at least twice a second
    while waiting, ``done()`` as each completes."""
    results, pending = [None] * len(futures), list(range(len(futures)))
    while pending:  # poll: concurrent.futures, Dask and LocalPool futures all have done()
        ready = [i for i in pending if futures[i].done()]
        for i in ready:
            results[i] = futures[i].result()
            pending.remove(i)
            if done:
                done()
        if tick:
            tick()
        if pending and not ready:
            time.sleep(0.05)
    return results


def run_reference(designs: list, executor=None, tick=None, done=None, engine: str = "compiled") -> list[dict]:
    """``reference_metrics`` of each design, in order, on ``executor`` (default:
    ``LocalPool``; one design runs in this process). ``tick()`` is called at least twice a
    second while waiting, ``done()`` as each design completes."""
    if not designs:
        return []
    if executor is None and len(designs) == 1:
        out = [reference_metrics(designs[0], (lambda f: tick()) if tick else None, engine)]
        if done:
            done()
        return out
    return collect(submit_reference(designs, executor or LocalPool(), engine), tick, done)


def picked_designs(space: DesignSpace, picks: pd.DataFrame) -> list:
    """The picked designs (N = 1 each), rebuilt from their decision vectors."""
    design, _ = space.decode(picks[space.x_columns()].to_numpy(dtype=float))
    return [design.row(i) for i in range(design.n)]


def verify(space: DesignSpace, picks: pd.DataFrame, executor=None, metrics=None, tick=None, done=None,
           engine: str = "compiled") -> pd.DataFrame:
    """Fast and reference figures of each picked design, side by side (long format).

    Columns: role, eval_index, metric, fast, reference, abs_error, rel_error,
    within_tolerance (|fast - reference| <= TOLERANCE |reference| + abs_floor(metric)), reference_status,
    reference_wall_time_s. ``metrics``: which to compare (default: every metric the fast
    simulator computed for these designs). ``engine``: the reference's integrator,
    "compiled" or "dop853" (``simulate.reference``).
    """
    results = run_reference(picked_designs(space, picks), executor, tick=tick, done=done, engine=engine)
    return compare(picks, results, metrics)


def compare(picks: pd.DataFrame, results: list, metrics=None) -> pd.DataFrame:
    """``verify``'s table from the picks (fast figures) and their ``reference_metrics``."""
    names = metrics or [m for m in METRIC_NAMES if np.isfinite(picks[m].to_numpy(dtype=float)).all()]
    rows = []
    for (_, pick), ref in zip(picks.iterrows(), results):
        for name in names:
            fast, refv = float(pick[name]), float(ref.get(name, np.nan))
            err = abs(fast - refv)
            rows.append({
                "role": pick.get("role", ""), "eval_index": int(pick.get("eval_index", -1)), "metric": name,
                "fast": fast, "reference": refv, "abs_error": err,
                "rel_error": err / abs(refv) if refv != 0 else (0.0 if err == 0 else np.inf),
                "within_tolerance": bool(err <= TOLERANCE * abs(refv) + abs_floor(name)),
                "reference_status": ref["status"], "reference_wall_time_s": ref["wall_time_s"],
            })
    return pd.DataFrame(rows)


__all__ = ["TOLERANCE", "ABS_FLOOR", "abs_floor", "LocalPool", "reference_metrics", "submit_reference", "collect",
           "run_reference", "picked_designs", "verify", "compare"]
