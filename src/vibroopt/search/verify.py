"""Re-simulation of chosen designs with the reference integrator, beside the fast figures.

The designs are rebuilt from their decision vectors (the ``x...`` columns of the tables)
through the same ``DesignSpace``, so the reference integrator sees exactly the design
the fast simulator saw. Each reference run takes seconds (~16 s for a 40 s profile), so
they run in parallel on an executor (anything with ``submit(fn, *args)`` returning a
future with ``result()``: a ``concurrent.futures`` pool or a ``dask.distributed.Client``).
"""
from __future__ import annotations

import os

import numpy as np
import pandas as pd

from ..physics.metrics import METRIC_NAMES
from .batch import spawn_pool, submit
from .variables import DesignSpace

#: the fast simulator's stated agreement with the reference (simulate/steady.py)
TOLERANCE = 1e-3


def reference_metrics(design) -> dict:
    """Metrics, status and wall time of one design (N = 1) by the reference integrator.

    A module-level function, so that it can be sent to worker processes.
    """
    from ..simulate.reference import simulate_reference

    result = simulate_reference(design)
    out = dict(result.metrics)
    out["status"] = result.status
    out["wall_time_s"] = float(result.info.get("wall_time_s", np.nan))
    return out


def run_reference(designs: list, executor=None) -> list[dict]:
    """``reference_metrics`` of each design, in order, on ``executor`` (default: a spawn
    pool of min(len, cpu count) processes; one design runs in this process)."""
    if not designs:
        return []
    if executor is None and len(designs) == 1:
        return [reference_metrics(designs[0])]
    own = executor is None
    if own:
        executor = spawn_pool(min(len(designs), os.cpu_count() or 1))
    try:
        futures = [submit(executor, reference_metrics, d) for d in designs]
        return [f.result() for f in futures]
    finally:
        if own:
            executor.shutdown()


def verify(space: DesignSpace, picks: pd.DataFrame, executor=None, metrics=None) -> pd.DataFrame:
    """Fast and reference figures of each picked design, side by side (long format).

    Columns: role, eval_index, metric, fast, reference, abs_error, rel_error,
    within_tolerance (|fast - reference| <= TOLERANCE |reference| + 1e-9), reference_status,
    reference_wall_time_s. ``metrics``: which to compare (default: every metric the fast
    simulator computed for these designs).
    """
    X = picks[space.x_columns()].to_numpy(dtype=float)
    design, _ = space.decode(X)
    results = run_reference([design.row(i) for i in range(design.n)], executor)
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
                "within_tolerance": bool(err <= TOLERANCE * abs(refv) + 1e-9),
                "reference_status": ref["status"], "reference_wall_time_s": ref["wall_time_s"],
            })
    return pd.DataFrame(rows)


__all__ = ["TOLERANCE", "reference_metrics", "run_reference", "verify"]
