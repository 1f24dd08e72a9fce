"""The vibroopt command end to end, on the tiny config (a 2 s drive profile, ~1 s to simulate)."""
from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest

import vibroopt
from vibroopt import results
from vibroopt.cli import main
from vibroopt.physics.metrics import METRIC_NAMES
from vibroopt.results import FIGURES

SERIES_COLUMNS = [
    "time_s", "drive_angle_rad", "drive_speed_rad_s", "drive_accel_rad_s2", "crank_angle_rad",
    "crank_speed_rad_s", "crank_accel_rad_s2", "hull_displacement_m", "hull_speed_m_s",
    "hull_accel_m_s2", "drag_force_N",
]
WINDOW_COLUMNS = SERIES_COLUMNS + [
    "crank_torque_Nm", "motor_torque_Nm", "motor_torque_paper_Nm", "power_paper_W",
    "power_input_W", "power_drag_W", "bearing_load_N",
]


def run_cli(*args, cwd=None):
    """The console script in a fresh interpreter: (exit code, stdout, stderr)."""
    proc = subprocess.run([sys.executable, "-m", "vibroopt.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=240)
    return proc.returncode, proc.stdout, proc.stderr


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory, tiny_config):
    """One real ``vibroopt simulate`` of the tiny config with the default --out."""
    import yaml

    cwd = tmp_path_factory.mktemp("cli")
    (cwd / "tiny.yaml").write_text(yaml.safe_dump(tiny_config), encoding="utf-8")
    code, out, err = run_cli("simulate", "tiny.yaml", cwd=cwd)
    return {"code": code, "stdout": out, "stderr": err, "dir": cwd / "results" / "tiny", "cwd": cwd}


def test_simulate_exits_0_into_the_default_folder(tiny_run):
    assert tiny_run["code"] == 0, tiny_run["stderr"]
    run_dir = tiny_run["dir"]
    for name in (results.METRICS_FILE, results.SERIES_FILE, results.WINDOW_FILE,
                 results.STEADY_FILE, results.DRAG_FILE):
        assert (run_dir / name).is_file(), name
    assert sorted(p.name for p in (tiny_run["cwd"] / "results").iterdir()) == ["tiny"]  # no partial left


def test_metrics_json_has_every_metric_info_and_metadata(tiny_run):
    record = json.loads((tiny_run["dir"] / results.METRICS_FILE).read_text())
    assert set(record) == {"metrics", "info", "metadata"}
    assert list(record["metrics"]) == list(METRIC_NAMES)
    # every figure a number, but the rating life of an overloaded bearing (NaN: null), which the warnings explain
    assert all(isinstance(v, float) or (k == "bearing_life_L10h" and v is None)
               for k, v in record["metrics"].items()), record["metrics"]
    if record["metrics"]["bearing_life_L10h"] is None:
        assert "static_overload" in record["info"]["warnings"].split(";")
    assert record["info"]["status"] == "ok"
    for key in ("window_start_s", "window_end_s", "period_s", "n_rhs_calls", "wall_time_s"):
        assert key in record["info"]
    assert record["info"]["window_start_s"] == 1.0 and record["info"]["window_end_s"] == 1.1
    meta = record["metadata"]
    assert meta["vibroopt_version"] == vibroopt.__version__
    assert meta["config"]["drive"]["speed_rpm"] == 3000.0
    assert meta["config"]["bearing"]["dynamic_load_rating_N"] == 540e3  # resolved defaults


def test_stdout_is_the_metrics_table(tiny_run):
    lines = tiny_run["stdout"].splitlines()
    assert [line.split()[0] for line in lines] == list(METRIC_NAMES)
    record = json.loads((tiny_run["dir"] / results.METRICS_FILE).read_text())
    for line in lines:
        name, value = line.split()
        if record["metrics"][name] is None:  # NaN (no rating life of an overloaded bearing)
            assert value == "nan"
            continue
        assert float(value) == pytest.approx(record["metrics"][name], rel=1e-5)


def test_tables_have_the_contract_columns(tiny_run):
    run_dir = tiny_run["dir"]
    series = pd.read_parquet(run_dir / results.SERIES_FILE)
    window = pd.read_csv(run_dir / results.WINDOW_FILE)
    steady = pd.read_csv(run_dir / results.STEADY_FILE)
    assert list(series.columns) == SERIES_COLUMNS
    assert list(window.columns) == WINDOW_COLUMNS and list(steady.columns) == WINDOW_COLUMNS
    assert series["time_s"].iloc[0] == 0.0 and series["time_s"].iloc[-1] == pytest.approx(2.0)
    assert window["time_s"].iloc[0] == pytest.approx(1.0) and window["time_s"].iloc[-1] == pytest.approx(1.1)
    assert steady["time_s"].iloc[-1] == pytest.approx(0.02)  # one period at 3000 rpm


def test_plots_exist_as_png(tiny_run):
    plots = tiny_run["dir"] / results.PLOTS_DIR
    assert sorted(p.name for p in plots.iterdir()) == sorted(FIGURES.values())
    for png in plots.iterdir():
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png


def test_plot_redraws_from_the_folder_alone(tiny_run, capsys):
    plots = tiny_run["dir"] / results.PLOTS_DIR
    for png in plots.iterdir():
        png.unlink()
    assert main(["plot", str(tiny_run["dir"])]) == 0
    assert sorted(p.name for p in plots.iterdir()) == sorted(FIGURES.values())
    assert len(capsys.readouterr().out.splitlines()) == len(FIGURES)


def test_simulate_with_out_replaces_an_earlier_run(tmp_path, tiny_config_path, capsys):
    out = tmp_path / "runs" / "mine"
    out.mkdir(parents=True)
    results.write_json(out / results.METRICS_FILE, {"metrics": {}, "stale": True})
    assert main(["simulate", str(tiny_config_path), "--out", str(out)]) == 2  # not without --force
    assert json.loads((out / results.METRICS_FILE).read_text())["stale"]
    assert main(["simulate", str(tiny_config_path), "--out", str(out), "--force"]) == 0
    record = json.loads((out / results.METRICS_FILE).read_text())
    assert "stale" not in record and list(record["metrics"]) == list(METRIC_NAMES)
    assert sorted(p.name for p in out.parent.iterdir()) == ["mine"]
    assert capsys.readouterr().out.splitlines()[0].startswith("distance_m")


@pytest.mark.parametrize("mutation, fragment", [
    ({"gear": {"eccentricity": 1.2, "phase": 180.0}}, "gear.eccentricity: must be <= 0.95, got 1.2"),
    ({"rotor": {"masss": 500.0, "radius": 0.1}}, "rotor.masss: unknown key (did you mean 'mass'?)"),
])
def test_bad_config_exits_2_with_one_line_and_writes_nothing(tmp_path, write_config, config_dict,
                                                             mutation, fragment):
    config_dict.update(mutation)
    path = write_config(config_dict, "bad.yaml")
    code, out, err = run_cli("simulate", path, "--out", tmp_path / "out", cwd=tmp_path)
    assert code == 2
    assert out == ""
    assert err.splitlines() == [f"error: {path}: {fragment}"]
    assert not (tmp_path / "out").exists() and not (tmp_path / "results").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


def test_yaml_syntax_error_exits_2(tmp_path, write_config):
    path = write_config("vessel: {mass: [7000\n", "broken.yaml")
    code, out, err = run_cli("simulate", path, cwd=tmp_path)
    assert code == 2 and out == ""
    assert len(err.splitlines()) == 1 and err.startswith(f"error: {path}: line ")


def test_a_folder_that_is_not_a_run_is_refused_with_one_line(tmp_path, tiny_config_path):
    # --out on a folder that is not a run folder: refused before simulating, exit 2
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "notes.txt").write_text("keep me")
    code, out, err = run_cli("simulate", tiny_config_path, "--out", precious, cwd=tmp_path)
    assert code == 2 and out == ""
    assert err.splitlines() == [err.strip()] and err.startswith("error: --out ") and "not a vibroopt run" in err
    assert "Traceback" not in err
    assert sorted(p.name for p in precious.iterdir()) == ["notes.txt"]


def test_debug_shows_the_traceback(tmp_path, tiny_config_path):
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "notes.txt").write_text("keep me")
    code, _, err = run_cli("simulate", tiny_config_path, "--out", precious, "--debug", cwd=tmp_path)
    assert code == 2
    assert "Traceback (most recent call last)" in err
    assert err.splitlines()[-1].startswith("error: --out ")


def test_version():
    code, out, err = run_cli("--version")
    assert code == 0 and out.strip() == f"vibroopt {vibroopt.__version__}"


def test_bad_command_line_exits_2(tmp_path):
    code, _, _ = run_cli("simulate", cwd=tmp_path)
    assert code == 2
    code, _, _ = run_cli("no-such-command", cwd=tmp_path)
    assert code == 2


def test_the_pool_is_told_of_mounts_from_the_files_text(tmp_path):
    """``_on_mounts``: the config's top-level isolator: key or a designs header with isolator.
    columns (the fork server then preloads the mounts' kernels); anything else, or a file that
    cannot be read, is a rigid run."""
    from vibroopt.cli import _on_mounts

    rigid, mounted = tmp_path / "rigid.yaml", tmp_path / "mounted.yaml"
    rigid.write_text("vessel:\n  mass: 7000\n# isolator: commented out\n")
    mounted.write_text("vessel:\n  mass: 7000\nisolator:\n  stiffness_N_m: 1.0e9\n")
    table = tmp_path / "d.csv"
    table.write_text("# isolator.stiffness_N_m in a comment only\nvessel.mass,isolator.stiffness_N_m\n7000,1e9\n")
    plain = tmp_path / "p.csv"
    plain.write_text("vessel.mass\n7000\n")
    assert _on_mounts(mounted) and _on_mounts(rigid, table)
    assert not _on_mounts(rigid) and not _on_mounts(rigid, plain) and not _on_mounts(tmp_path / "missing.yaml")
