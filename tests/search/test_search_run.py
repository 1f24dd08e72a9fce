"""Search runs on tiny budgets: drift to Delta = 0, beating random sampling, determinism,
resume after SIGKILL, batch on a Dask LocalCluster, and the command end to end."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from vibroopt import results
from vibroopt.cli import main
from vibroopt.search import front as fr
from vibroopt.search.run import load_checkpoint, random_search, run_search
from vibroopt.workflows.optimise import checkpoint_path, optimise, prepare


def search(path):
    prep = prepare(path)
    state = run_search(prep.problem, prep.config.algorithm, digest=prep.digest)
    history = state.history_table()
    return prep, state, history, fr.pareto_front(history, prep.problem.objectives, prep.space.x_columns())


@pytest.fixture
def delta_run(write_config, delta_config):
    return search(write_config(delta_config, "delta.yaml"))


def test_small_budget_drifts_to_delta_zero(delta_run):
    """Delta only scales the forcing by cos(Delta/2) (spec 4), so at a given bearing load
    (which Delta does not change) Delta = 0 is fastest: the front gathers there."""
    prep, state, history, front = delta_run
    assert state.n_eval == 24 * 12
    first = history[history["generation"] == 1]["rotor.phase_delta_deg"]
    assert first.median() > 45  # uniform start on [0, 180]
    assert len(front) >= 5
    assert front["rotor.phase_delta_deg"].median() < 10.0
    assert front["rotor.phase_delta_deg"].quantile(0.9) < 30.0
    fastest = front.loc[front["steady_speed_mean_m_s"].idxmax()]
    assert fastest["rotor.phase_delta_deg"] < 10.0


def test_front_beats_random_sampling_of_the_same_budget(delta_run):
    prep, state, history, front = delta_run
    rand = random_search(prep.problem, state.n_eval, seed=12345)
    objectives = prep.problem.objectives
    Fa = fr.minimised(front, objectives)
    Fr = fr.minimised(fr.pareto_front(rand, objectives), objectives)
    ideal, nadir = fr.bounds(np.vstack([Fa, Fr]))
    hv_search, hv_random = fr.hypervolume(Fa, ideal, nadir), fr.hypervolume(Fr, ideal, nadir)
    assert hv_search > hv_random, (hv_search, hv_random)


def test_same_seed_same_front_bit_for_bit(write_config, delta_config, delta_run):
    _, _, history_a, front_a = delta_run
    _, _, history_b, front_b = search(write_config(delta_config, "delta.yaml"))
    pd.testing.assert_frame_equal(history_a, history_b, check_exact=True)
    pd.testing.assert_frame_equal(front_a, front_b, check_exact=True)
    delta_config["algorithm"]["seed"] = 2
    _, _, history_c, _ = search(write_config(delta_config, "other.yaml"))
    assert not np.array_equal(history_c["gear.eccentricity"], history_a["gear.eccentricity"])


def test_resume_after_sigkill_gives_the_same_front(write_config, knot_config, tmp_path):
    knot_config["algorithm"].update(population=40, generations=20)
    path = write_config(knot_config, "kill.yaml")
    out = tmp_path / "killed"
    ckpt = checkpoint_path(out)
    proc = subprocess.Popen([sys.executable, "-m", "vibroopt.cli", "optimise", str(path), "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        generation = 0
        while time.monotonic() < deadline and proc.poll() is None:
            if ckpt.exists():
                generation = load_checkpoint(ckpt).generation
                if generation >= 3:
                    break
            time.sleep(0.01)
        assert proc.poll() is None, "the run finished before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        assert proc.wait(timeout=10) == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            proc.kill()
    killed_at = load_checkpoint(ckpt).generation
    assert 3 <= killed_at < 20 and not out.exists()
    assert main(["optimise", str(path), "--out", str(out), "--resume"]) == 0
    assert not ckpt.exists()
    record = results.read_json(out / "run.json")
    assert record["summary"]["sessions"] == 2 and record["summary"]["generations"] == 20
    fresh = tmp_path / "fresh"
    assert main(["optimise", str(path), "--out", str(fresh)]) == 0
    for name in ("pareto.csv", "history.parquet"):
        pd.testing.assert_frame_equal(results.read_table(out / name), results.read_table(fresh / name), check_exact=True)
    assert (out / "pareto.csv").read_bytes() == (fresh / "pareto.csv").read_bytes()


def test_resume_refuses_a_checkpoint_of_another_config(write_config, delta_config, tmp_path, capsys):
    path = write_config(delta_config, "delta.yaml")
    out = tmp_path / "run"
    optimise(path, out, progress=False, stop_after=1)
    delta_config["algorithm"]["seed"] = 9
    other = write_config(delta_config, "delta.yaml")
    assert main(["optimise", str(other), "--out", str(out), "--resume"]) == 2
    assert "belongs to another config" in capsys.readouterr().err


def test_checkpoint_resume_in_process(write_config, delta_config, tmp_path):
    """Stopping after a few generations and resuming from the checkpoint is the same run."""
    delta_config["algorithm"]["generations"] = 6
    path = write_config(delta_config, "delta.yaml")
    out = tmp_path / "run"
    assert optimise(path, out, progress=False, stop_after=3) is None
    state = load_checkpoint(checkpoint_path(out))
    assert state.generation == 3 and not state.finished and not out.exists()
    resumed = optimise(path, out, resume=True, progress=False)
    assert resumed.summary["sessions"] == 2 and not checkpoint_path(out).exists()
    optimise(path, tmp_path / "fresh", progress=False)
    for name in ("pareto.csv", "history.parquet", "convergence.csv"):
        pd.testing.assert_frame_equal(results.read_table(out / name), results.read_table(tmp_path / "fresh" / name),
                                      check_exact=True)


@pytest.mark.parametrize("name", ["nsga2", "nsga3", "unsga3", "spea2", "smsemoa"])
def test_every_offered_algorithm_runs(write_config, delta_config, name):
    delta_config["algorithm"] = {"name": name, "population": 8, "generations": 2, "seed": 3}
    prep, state, history, front = search(write_config(delta_config, f"{name}.yaml"))
    assert state.finished and state.generation == 2 and len(front) >= 1
