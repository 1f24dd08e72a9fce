"""vibroopt simulate and evaluate on a config with an isolator: section."""
from __future__ import annotations

import pandas as pd

from vibroopt import results
from vibroopt.cli import main

MOUNT = {"stiffness_N_m": 1e9, "damping_N_s_m": 2e4, "device_mass_kg": 500.0}


def test_simulate_reference_and_fast(write_config, config_dict, tmp_path):
    config_dict["isolator"] = MOUNT
    path = write_config(config_dict)
    ref, fast = tmp_path / "ref", tmp_path / "fast"
    assert main(["simulate", str(path), "--out", str(ref)]) == 0
    m = results.read_json(ref / results.METRICS_FILE)["metrics"]
    assert m["mount_force_peak_N"] > 0 and m["mount_natural_frequency_Hz"] > 0
    assert (ref / results.PLOTS_DIR).is_dir()
    assert main(["simulate", str(path), "--method", "fast", "--out", str(fast)]) == 0
    f = results.read_json(fast / results.METRICS_FILE)
    # the two simulators on the same mount: steady speed to the fast path's accuracy
    assert abs(f["metrics"]["steady_speed_mean_m_s"] / m["steady_speed_mean_m_s"] - 1) < 1e-3


def test_evaluate_reads_isolator_columns(write_config, config_dict, tmp_path):
    config_dict["isolator"] = MOUNT
    path = write_config(config_dict)
    designs = tmp_path / "d.csv"
    designs.write_text("isolator.stiffness_N_m,isolator.damping_N_s_m\n1e8,1e4\n1e9,0\n")
    out = tmp_path / "m.csv"
    assert main(["evaluate", str(designs), "--config", str(path), "--out", str(out), "--steady-only"]) == 0
    table = pd.read_csv(out)
    assert table["isolator.stiffness_N_m"].tolist() == [1e8, 1e9]
    assert (table["status"] == "ok").all() and table["steady_speed_mean_m_s"].nunique() == 2


def test_evaluate_writes_the_mount_columns(write_config, config_dict, tmp_path):
    from vibroopt.simulate.isolated_reference import ISOLATOR_METRICS
    designs = tmp_path / "d.csv"
    designs.write_text("isolator.stiffness_N_m,isolator.device_mass_kg\n1e8,500\n4e8,500\n")
    rigid = tmp_path / "rigid.csv"
    assert main(["evaluate", str(_rigid_designs(tmp_path)), "--config", str(write_config(config_dict)),
                 "--out", str(rigid), "--steady-only"]) == 0
    assert not set(ISOLATOR_METRICS) & set(pd.read_csv(rigid).columns)
    config_dict["isolator"] = MOUNT
    out = tmp_path / "m.csv"
    assert main(["evaluate", str(designs), "--config", str(write_config(config_dict)), "--out", str(out),
                 "--steady-only"]) == 0
    table = pd.read_csv(out)
    assert set(ISOLATOR_METRICS) | {"mount_ringing_at_window"} <= set(table.columns)
    assert (table["status"] == "ok").all() and table["mount_force_peak_N"].gt(0).all()
    # a 4x stiffer mount: twice the natural frequency, the same damping's ratio halved
    f = table["mount_natural_frequency_Hz"].to_numpy()
    z = table["mount_damping_ratio"].to_numpy()
    assert abs(f[1] / f[0] - 2.0) < 1e-12
    assert abs(z[0] / z[1] - 2.0) < 1e-12


def _rigid_designs(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("gear.eccentricity\n0.1\n0.2\n")
    return path


def test_evaluate_takes_the_mounts_from_the_table_alone(write_config, config_dict, tmp_path, capsys):
    """A rigid base config: all three mount columns make the isolated drive (the same numbers
    as the base config's isolator: section); fewer are one line naming what is missing."""
    names = ("isolator.stiffness_N_m", "isolator.damping_N_s_m", "isolator.device_mass_kg")
    designs = tmp_path / "d.csv"
    designs.write_text(",".join(names) + "\n" + ",".join(str(MOUNT[n.split(".")[1]]) for n in names) + "\n")
    alone, with_section = tmp_path / "alone.csv", tmp_path / "section.csv"
    assert main(["evaluate", str(designs), "--config", str(write_config(config_dict)), "--out", str(alone),
                 "--steady-only"]) == 0
    config_dict["isolator"] = MOUNT
    assert main(["evaluate", str(designs), "--config", str(write_config(config_dict)), "--out", str(with_section),
                 "--steady-only"]) == 0
    a, b = pd.read_csv(alone), pd.read_csv(with_section)
    assert (a["status"] == "ok").all() and a["mount_force_peak_N"].gt(0).all()
    pd.testing.assert_frame_equal(a, b)

    del config_dict["isolator"]
    partial = tmp_path / "p.csv"
    partial.write_text("isolator.stiffness_N_m,isolator.device_mass_kg\n1e8,500\n")
    capsys.readouterr()
    assert main(["evaluate", str(partial), "--config", str(write_config(config_dict)),
                 "--out", str(tmp_path / "p-m.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "isolator.damping_N_s_m" in err[0] and "isolator:" in err[0], err
    assert not (tmp_path / "p-m.csv").exists()
