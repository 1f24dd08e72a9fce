"""The fast simulator's worker pool: the same numbers on one process and on several."""
import threading

import numpy as np
import pandas as pd

from vibroopt.physics.drag import DragCurve
from vibroopt.simulate import pool, steady
from vibroopt.simulate.design import Design

DATA = "src/vibroopt/data"


def designs(n):
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    rng = np.random.default_rng(7)
    w = 3000 * np.pi / 30
    return Design(vessel_mass=rng.uniform(5000, 11000, n), rotor_mass=500.0, radius=0.1,
                  eccentricity=rng.uniform(0.0, 0.6, n), gear_phase=rng.uniform(np.pi / 2, 1.5 * np.pi, n),
                  phase_delta=rng.uniform(0.0, np.pi, n), speed=w,
                  drag=DragCurve.from_csv(root / DATA / "fid4.csv"),
                  ramp_up=1.0, steady=2.0, ramp_down=1.0, window_start=2.0, window_end=2.0 + 5 * 2 * np.pi / w)


def test_same_numbers_on_one_and_two_workers_with_a_thread_running(monkeypatch):
    d = designs(48)
    monkeypatch.setenv("VIBROOPT_WORKERS", "1")
    one = steady.evaluate(d, chunk_size=48)
    monkeypatch.setattr(steady, "PARALLEL_MIN", 1)
    monkeypatch.setenv("VIBROOPT_WORKERS", "2")
    stop = threading.Event()
    other = threading.Thread(target=stop.wait, daemon=True)  # e.g. a progress bar's thread
    other.start()
    seen = []
    try:
        two = steady.evaluate(d, chunk_size=12, progress=seen.append)
        assert pool.size() == 2  # the pool ran, a thread notwithstanding
    finally:
        stop.set()
        pool.stop()
    assert sum(seen) == d.n and len(seen) == 4
    assert (one["status"] == "ok").all()
    pd.testing.assert_frame_equal(one, two, check_exact=True)


def test_designs_on_isolators_use_the_workers_with_the_same_numbers(monkeypatch):
    from vibroopt.simulate.isolated_design import Isolator

    d = designs(24)
    rng = np.random.default_rng(3)
    d = d.replace(isolator=Isolator(np.exp(rng.uniform(np.log(1e8), np.log(1e10), d.n)), 2e4, 500.0))
    monkeypatch.setenv("VIBROOPT_WORKERS", "1")
    one = steady.evaluate(d)
    monkeypatch.setattr(steady, "PARALLEL_MIN", 1)
    monkeypatch.setenv("VIBROOPT_WORKERS", "2")
    seen = []
    try:
        two = steady.evaluate(d, chunk_size=6, progress=seen.append)
        assert pool.size() == 2
    finally:
        pool.stop()
    assert sum(seen) == d.n and len(seen) == 4
    # the short ramps pass the mounts' resonances fast (status mount_fast_passage: the run
    # refused); the steady state holds for every row
    assert one["steady_speed_mean_m_s"].notna().all() and one["mount_force_peak_N"].gt(0).all()
    pd.testing.assert_frame_equal(one, two, check_exact=True)


def test_a_worker_does_not_start_a_pool(monkeypatch):
    import multiprocessing

    monkeypatch.delenv("VIBROOPT_WORKERS", raising=False)
    monkeypatch.setattr(multiprocessing, "parent_process", lambda: object())
    assert pool.workers() == 1


def test_a_pool_stopped_while_it_starts_leaves_no_server(monkeypatch):
    """A command that ends early (a bad input) stops a pool whose server is still loading the
    kernels: the server is gone (it would fork the requested workers into a dead command's
    terminal), and a later batch starts a new one."""
    import os
    from multiprocessing import forkserver

    monkeypatch.setenv("VIBROOPT_WORKERS", "2")
    pool.stop()
    pool.start()
    pool.start()  # asked twice (the CLI and the workflow): one start
    server = forkserver._forkserver._forkserver_pid
    assert server is not None
    pool.stop()
    try:
        os.kill(server, 0)
        alive = True
    except ProcessLookupError:
        alive = False
    assert not alive and pool.size() is None
    try:
        assert pool.get(2).map(abs, [-1, -2]) == [1, 2]
    finally:
        pool.stop()
