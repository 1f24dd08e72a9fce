"""vibroopt resonance end to end on a tiny config: the table, the figure, the rigid line."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np
import pandas as pd
import pytest

from vibroopt import results
from vibroopt.cli import main
from vibroopt.config import load_config
from vibroopt.plots.resonance import resonance_figure
from vibroopt.simulate import steady
from vibroopt.workflows import resonance

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


@pytest.fixture
def small_sweep(monkeypatch):
    monkeypatch.setattr(resonance, "N_RATIOS", 7)
    monkeypatch.setattr(resonance, "REFINE", 3)
    monkeypatch.setattr(resonance, "DAMPING_RATIOS", (0.05,))


def test_resonance_command_end_to_end(write_config, config_dict, tmp_path, small_sweep, capsys):
    config_dict["isolator"] = {"stiffness_N_m": 2e8, "damping_N_s_m": 2e4, "device_mass_kg": 500.0}
    path = write_config(config_dict)
    out = tmp_path / "res"
    assert main(["resonance", str(path), "--out", str(out)]) == 0
    table = pd.read_csv(out / results.RESONANCE_FILES["table"])
    assert (out / results.RESONANCE_FILES["figure"]).stat().st_size > 10_000
    assert set(table["family"]) == {"config", "zeta=0.05"}
    assert (table["status"] == "ok").all()
    # each row is the mount it names: omega_n = omega_m / r, the zeta family's damping ratio
    cfg = load_config(path)
    d = cfg.to_design()
    mu = float(d.isolator.reduced_mass(d)[0])
    wn = np.sqrt(table["isolator.stiffness_N_m"] / mu)
    np.testing.assert_allclose(table["mount_frequency_ratio"], d.speed[0] / wn, rtol=1e-12)
    np.testing.assert_allclose(table.loc[table["family"] == "zeta=0.05", "mount_damping_ratio"], 0.05, rtol=1e-12)
    # the resonances of harmonics 1..3 are in the sweep, over the whole range
    r = table["mount_frequency_ratio"].to_numpy()
    for n in resonance.HARMONICS:
        assert np.min(np.abs(r - 1.0 / n)) < 1e-12
    info = results.read_json(out / results.RESONANCE_FILES["run"])
    rigid = steady.evaluate(d.replace(isolator=None), transient=False).iloc[0]
    assert info["rigid"]["steady_eta_effective"] == pytest.approx(float(rigid["steady_eta_effective"]), rel=1e-12)
    assert r.min() == pytest.approx(resonance.RATIO_RANGE[0]) and r.max() == pytest.approx(resonance.RATIO_RANGE[1])
    # an existing folder is refused without --force (the shared output check)
    assert main(["resonance", str(path), "--out", str(out)]) == 2
    assert "fastest" in capsys.readouterr().out

    # the true efficiency: the towing power over <P_in> = P_mav + <c x'^2> (the mount is passive), so
    # never above eta_E, which divides by P_mav alone
    for col in ("steady_eta_input", "steady_power_input_mean_kW", "mount_dissipation_kW",
                resonance.INPUT_SHARE):
        assert col in table and table[col].notna().all(), col
    np.testing.assert_allclose(table["steady_power_mean_kW"] + table["mount_dissipation_kW"],
                               table["steady_power_input_mean_kW"], rtol=1e-3)
    assert (table["steady_eta_input"] <= table["steady_eta_effective"] * (1 + 1e-12)).all()
    np.testing.assert_allclose(table[resonance.INPUT_SHARE],
                               table["mount_dissipation_kW"] / table["steady_power_input_mean_kW"], rtol=1e-12)
    assert info["rigid"]["steady_eta_input"] == pytest.approx(float(
        rigid["steady_eta_effective"] * rigid["steady_power_mean_kW"] / rigid["steady_power_input_mean_kW"]), rel=1e-12)

    # the efficiency panel's curves are steady_eta_input (eta_E only as the dashed twin), the rigid line too
    fig = resonance_figure(table, info)
    lines = {line.get_gid(): line for ax in fig.axes for line in ax.get_lines() if line.get_gid()}
    ok = table[table["family"] == "config"].sort_values("mount_frequency_ratio")
    solid, dashed = lines["steady_eta_input:config"], lines["steady_eta_effective:config"]
    assert solid.axes is dashed.axes is lines["steady_eta_input:rigid"].axes
    np.testing.assert_allclose(solid.get_xdata(), ok["mount_frequency_ratio"], rtol=1e-12)
    np.testing.assert_allclose(solid.get_ydata(), ok["steady_eta_input"], rtol=1e-12)
    np.testing.assert_allclose(dashed.get_ydata(), ok["steady_eta_effective"], rtol=1e-12)
    assert solid.get_linestyle() == "-" and dashed.get_linestyle() == "--"
    assert lines["steady_eta_input:rigid"].get_ydata()[0] == pytest.approx(info["rigid"]["steady_eta_input"])
    assert "P_in" in solid.axes.get_ylabel()
    plt.close(fig)


def test_eta_input_equals_eta_e_in_the_rigid_limit():
    """A stiff mount (r = 1e-4, omega_n = 1e4 omega_m) loses nothing: eta_in = eta_E = the rigid eta.

    On the shipped config (fid4 drag data); the tiny config's five-point drag, whose hull speed
    crosses the kink at 0, leaves the isolated path's <P_in> 2.7e-4 off P_mav at any stiffness."""
    d = load_config(CONFIGS / "resonance-13m.yaml").to_design()
    table = resonance.resonance_sweep(d, r=[1e-4], damping_ratios=(0.05,))
    rigid = resonance.rigid_values(d)
    np.testing.assert_allclose(table["steady_eta_input"], table["steady_eta_effective"], rtol=1e-4)
    np.testing.assert_allclose(table["steady_eta_input"], rigid["steady_eta_input"], rtol=1e-4)
    assert (table[resonance.INPUT_SHARE] < 1e-6).all()
    assert rigid["steady_eta_input"] == pytest.approx(rigid["steady_eta_effective"], rel=1e-4)


def test_resonance_needs_an_isolator(write_config, config_dict, tmp_path, capsys):
    assert main(["resonance", str(write_config(config_dict)), "--out", str(tmp_path / "r")]) == 2
    assert "isolator: missing" in capsys.readouterr().err
