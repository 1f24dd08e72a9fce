"""Many configs on a Dask LocalCluster and on local workers; the optimise command end to end."""
from __future__ import annotations

import pandas as pd
import pytest

from vibroopt import results
from vibroopt.cli import main
from vibroopt.workflows.optimise import STAGES
from vibroopt.search.run import run_search
from vibroopt.workflows.optimise import BATCH_SUMMARY, optimise_batch, prepare


def in_process_history(path):
    prep = prepare(path)
    return run_search(prep.problem, prep.config.algorithm, digest=prep.digest).history_table()


@pytest.fixture
def two_configs(write_config, delta_config, knot_config):
    delta_config["algorithm"].update(population=12, generations=4)
    knot_config["algorithm"].update(population=12, generations=4)
    return write_config(delta_config, "delta.yaml"), write_config(knot_config, "knots.yaml")


def test_batch_on_a_local_cluster_gives_the_in_process_fronts(two_configs, tmp_path):
    LocalCluster = pytest.importorskip("dask.distributed", reason="the cluster extra is not installed").LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        summary, runs = optimise_batch(two_configs, tmp_path / "batch", scheduler=cluster.scheduler_address,
                                       progress=False)
    assert list(summary["config"]) == [str(p) for p in two_configs]
    assert (summary["front_size"] > 0).all() and (summary["n_eval"] == 48).all()
    assert (tmp_path / "batch" / BATCH_SUMMARY).is_file()
    for path, run in zip(two_configs, runs):
        assert run.out == tmp_path / "batch" / path.stem
        distributed = results.read_table(run.out / "history.parquet")
        pd.testing.assert_frame_equal(distributed, in_process_history(path), check_exact=True)


def test_batch_command_on_local_workers(two_configs, tmp_path, capsys):
    code = main(["batch", *map(str, two_configs), "--workers", "2", "--out", str(tmp_path / "b")])
    assert code == 0
    out = capsys.readouterr().out
    assert "delta.yaml" in out and "knots.yaml" in out
    table = results.read_table(tmp_path / "b" / BATCH_SUMMARY)
    assert len(table) == 2


def test_batch_validates_every_config_first(two_configs, write_config, tmp_path, capsys):
    bad = write_config("vessel: {mass: 7000}\n", "bad.yaml")
    assert main(["batch", str(two_configs[0]), str(bad), "--out", str(tmp_path / "b")]) == 2
    assert capsys.readouterr().err.startswith(f"error: {bad}: ")
    assert not (tmp_path / "b" / two_configs[0].stem).exists()


def test_optimise_command_end_to_end(write_config, knot_config, tmp_path, capsys):
    knot_config["algorithm"].update(population=12, generations=4)
    knot_config["search"]["decision"] = {"verify": True, "verify_extremes": False}
    out = tmp_path / "run"
    assert main(["optimise", str(write_config(knot_config, "e2e.yaml")), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Pareto front:" in text and "knee" in text and "reference" in text
    for name in ("pareto.csv", "history.parquet", "convergence.csv", "decisions.csv", "verified.csv",
                 "run.json", "metrics.json", "pareto.png", "convergence.png", "picked_drag.png"):
        assert (out / name).is_file(), name
    assert not (out / "pareto.svg").exists()  # on request only: vibroopt plot RUN --svg
    record = results.read_json(out / "run.json")
    assert record["seed"] == 1 and record["config"]["algorithm"]["population"] == 12
    assert record["versions"]["pymoo"] and record["summary"]["wall_time_s"] > 0
    stages = record["summary"]["stage_times_s"]
    assert set(stages) == set(STAGES) and all(t >= 0 for t in stages.values())
    assert sum(stages.values()) <= record["summary"]["wall_time_s"]
    assert main(["plot", str(out), "--svg"]) == 0 and (out / "pareto.svg").is_file()
    front = results.read_table(out / "pareto.csv")
    assert {"mass_ratio", "gear.eccentricity", "gear.phase_deg", "distance_m", "steady_eta_effective"} <= set(front)
    verified = results.read_table(out / "verified.csv")
    steady = verified[verified["metric"].str.startswith("steady_")]
    assert len(steady) and (steady["rel_error"] < 1e-3).all()  # the periodic state does not depend on the ramps


def test_a_scheduler_without_dask_names_the_extra(monkeypatch):
    import builtins

    from vibroopt.search.batch import executor

    real = builtins.__import__

    def no_dask(name, *args, **kwargs):
        if name.startswith("dask"):
            raise ImportError("no dask here")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_dask)
    with pytest.raises(ImportError, match=r'pip install -e "\.\[cluster\]"'):
        with executor(scheduler="tcp://127.0.0.1:1"):
            pass
