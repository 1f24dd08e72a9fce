"""``search.verify`` on synthetic pairs of fast and reference figures: agreement and
disagreement judged against ``TOLERANCE``, values at and near zero, the designs the
reference sees, and results in the order of the picks whatever order they finish in."""
from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

from vibroopt.config import validate_config
from vibroopt.physics.metrics import METRIC_NAMES
from vibroopt.search import verify as vf
from vibroopt.search.variables import design_space


@pytest.fixture
def space(delta_config):
    return design_space(validate_config(delta_config))


def picks_of(space, fast: dict, n=2):
    """n picked designs with the fast figures ``fast`` (metric -> n values)."""
    X = np.column_stack([np.linspace(0.1, 0.4, n), np.linspace(160.0, 200.0, n), np.linspace(0.0, 90.0, n)])
    frame = pd.DataFrame(X, columns=space.x_columns())
    frame["role"] = [f"pick{i}" for i in range(n)]
    frame["eval_index"] = np.arange(n) + 10
    for metric, values in fast.items():
        frame[metric] = values
    return frame


@pytest.fixture
def reference(monkeypatch):
    """Replace the reference integrator: ``reference.values`` holds each design's metrics;
    ``reference.designs`` records what it was asked to simulate."""

    class Fake:
        values: list[dict] = []
        designs: list = []

    def run(designs, executor=None, **kw):
        Fake.designs = list(designs)
        return [dict(v, status="ok", wall_time_s=0.5) for v in Fake.values]

    monkeypatch.setattr(vf, "run_reference", run)
    return Fake


def judged(table, metric):
    return table[table["metric"] == metric].set_index("eval_index")


def test_agreement_and_disagreement_against_the_tolerance(space, reference):
    tol = vf.TOLERANCE
    fast = {"steady_speed_mean_m_s": [2.0, 2.0], "bearing_load_peak_N": [4.0e4, 4.0e4]}
    reference.values = [{"steady_speed_mean_m_s": 2.0 * (1 + 0.5 * tol), "bearing_load_peak_N": 4.0e4 * (1 - 0.9 * tol)},
                        {"steady_speed_mean_m_s": 2.0 * (1 + 3.0 * tol), "bearing_load_peak_N": 4.0e4 * (1 - 1.5 * tol)}]
    table = vf.verify(space, picks_of(space, fast), metrics=list(fast))
    assert len(table) == 4 and set(table["reference_status"]) == {"ok"}
    speed, load = judged(table, "steady_speed_mean_m_s"), judged(table, "bearing_load_peak_N")
    assert speed["within_tolerance"].tolist() == [True, False]
    assert load["within_tolerance"].tolist() == [True, False]
    ref = 2.0 * (1 + 3.0 * tol)
    assert speed.loc[11, "abs_error"] == pytest.approx(ref - 2.0)
    assert speed.loc[11, "rel_error"] == pytest.approx((ref - 2.0) / ref)
    assert speed.loc[10, "role"] == "pick0" and speed.loc[11, "reference"] == ref


def test_values_at_and_near_zero(space, reference):
    """A zero reference has no relative error: equal is 0, different is infinite; a
    round-off difference around zero still agrees, a real one does not."""
    m = "steady_speed_mean_m_s"
    reference.values = [{m: 0.0}, {m: 0.0}, {m: -1e-13}]
    table = vf.verify(space, picks_of(space, {m: [0.0, 0.05, 1e-13]}, n=3), metrics=[m])
    t = judged(table, m)
    assert t["rel_error"].tolist()[:2] == [0.0, np.inf]
    assert t["within_tolerance"].tolist() == [True, False, True]
    assert t.loc[12, "abs_error"] == pytest.approx(2e-13)


def test_default_metrics_are_those_the_fast_simulator_computed(space, reference):
    fast = {m: [np.nan, np.nan] for m in METRIC_NAMES}  # a table has every metric's column
    fast.update({"steady_speed_mean_m_s": [2.0, 2.1], "distance_m": [np.nan, 30.0]})
    reference.values = [{"steady_speed_mean_m_s": 2.0, "distance_m": 1.0}] * 2
    table = vf.verify(space, picks_of(space, fast))
    assert set(table["metric"]) == {"steady_speed_mean_m_s"}  # distance is NaN for one pick


def test_the_reference_simulates_the_decoded_picks(space, reference):
    picks = picks_of(space, {"steady_speed_mean_m_s": [1.0, 1.0]})
    reference.values = [{"steady_speed_mean_m_s": 1.0}] * 2
    vf.verify(space, picks, metrics=["steady_speed_mean_m_s"])
    design, _ = space.decode(picks[space.x_columns()].to_numpy())
    assert [d.n for d in reference.designs] == [1, 1]
    for i, d in enumerate(reference.designs):
        for field in ("eccentricity", "gear_phase", "phase_delta", "vessel_mass", "speed"):
            assert getattr(d, field)[0] == getattr(design, field)[i]


def test_results_come_back_in_the_order_of_the_designs(monkeypatch):
    """The first design finishes last on the executor; its result is still first."""

    def slow_first(design, *args):
        time.sleep(0.3 if design == 0 else 0.0)
        return {"design": design, "status": "ok", "wall_time_s": 0.0}

    monkeypatch.setattr(vf, "reference_metrics", slow_first)
    with ThreadPoolExecutor(max_workers=3) as ex:
        out = vf.run_reference([0, 1, 2], ex)
    assert [r["design"] for r in out] == [0, 1, 2]
    assert vf.run_reference([], ex) == []


def test_one_local_worker_runs_the_jobs_here_in_order():
    """LocalPool(1) (``--workers 1``, or inside a worker) runs each job in this process when its
    result is asked for; ``collect`` returns them in the order submitted."""
    calls = []

    def job(i):
        calls.append(i)
        return i * i

    pool = vf.LocalPool(1)
    futures = [pool.submit(job, i) for i in range(3)]
    assert calls == [] and all(f.done() for f in futures)
    assert vf.collect(futures) == [0, 1, 4] and calls == [0, 1, 2]
    assert futures[0].result() == 0 and calls == [0, 1, 2]  # run once
