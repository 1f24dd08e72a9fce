"""The search over mounts: log-scaled isolator variables, the mount's limits, a tiny run end to end."""
from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from vibroopt import results
from vibroopt.cli import main
from vibroopt.config import ConfigError, load_config
from vibroopt.search.variables import design_space

MOUNT = {"stiffness_N_m": 2e8, "damping_N_s_m": 2e4, "device_mass_kg": 500.0}
SEARCH = {
    "variables": {
        "gear.eccentricity": {"low": 0.0, "high": 0.4},
        "isolator.stiffness_N_m": {"low": 1e6, "high": 1e10},
        "isolator.damping_N_s_m": {"low": 1e3, "high": 1e5},
    },
    "objectives": [{"metric": "steady_eta_effective", "sense": "max"},
                   {"metric": "steady_speed_mean_m_s", "sense": "max"}],
    "constraints": {"mount_force_peak_max_N": 5e7, "stroke_amplitude_max_m": 0.3},
    "decision": {"verify": False},
}


def tiny(config_dict, search=SEARCH, mount=MOUNT, population=8, generations=2):
    data = copy.deepcopy(config_dict)
    if mount is not None:
        data["isolator"] = dict(mount)
    data["search"] = copy.deepcopy(search)
    data["algorithm"] = {"population": population, "generations": generations, "seed": 3}
    return data


def test_log_scaled_variables_decode_to_the_mount(write_config, config_dict):
    space = design_space(load_config(write_config(tiny(config_dict))))
    names = space.names
    i, j = names.index("isolator.stiffness_N_m"), names.index("isolator.damping_N_s_m")
    assert (space.xl[i], space.xu[i]) == (6.0, 10.0) and (space.xl[j], space.xu[j]) == (3.0, 5.0)
    X = np.array([[0.1, 7.0, 4.0], [0.3, 9.5, 3.0]])
    design, table = space.decode(X)
    np.testing.assert_allclose(design.isolator.stiffness, [1e7, 10**9.5], rtol=1e-14)
    np.testing.assert_allclose(design.isolator.damping, [1e4, 1e3], rtol=1e-14)
    assert design.isolator.device_mass.tolist() == [500.0, 500.0]
    np.testing.assert_allclose(table["isolator.stiffness_N_m"], [1e7, 10**9.5], rtol=1e-14)
    # log-uniform samples stay inside the box
    s = space.sample(200, np.random.default_rng(0))
    assert np.all((s >= space.xl) & (s <= space.xu))


def test_mount_variables_and_limits_need_an_isolator_section(write_config, config_dict):
    with pytest.raises(ConfigError, match="isolator.stiffness_N_m: needs an isolator: section"):
        load_config(write_config(tiny(config_dict, mount=None)))
    only_limit = copy.deepcopy(SEARCH)
    only_limit["variables"] = {"gear.eccentricity": {"low": 0.0, "high": 0.4}}
    with pytest.raises(ConfigError, match="constraints.mount_force_peak_max_N: needs an isolator"):
        load_config(write_config(tiny(config_dict, only_limit, mount=None)))
    bad = copy.deepcopy(SEARCH)
    bad["variables"]["isolator.damping_N_s_m"] = {"low": 0.0, "high": 1e5}
    with pytest.raises(ConfigError, match=r"isolator.damping_N_s_m.low: must be > 0 \(searched on a log scale\)"):
        load_config(write_config(tiny(config_dict, bad)))


def test_isolated_search_end_to_end(write_config, config_dict, tmp_path):
    out = tmp_path / "run"
    assert main(["optimise", str(write_config(tiny(config_dict))), "--out", str(out), "-j", "1"]) == 0
    front = pd.read_csv(out / results.SEARCH_FILES["pareto"])
    assert len(front) >= 1
    k = front["isolator.stiffness_N_m"].to_numpy()
    assert np.all((k >= 1e6) & (k <= 1e10))
    # the front's mounts respect the mount's limits
    assert np.all(front["mount_force_peak_N"] <= 5e7) and np.all(front["stroke_amplitude_m"] <= 0.3)


def test_engine_power_limit_is_on_the_input_power_of_a_dissipating_mount(write_config, config_dict):
    """A mount near resonance (k 2e8 N/m, c 2e4 N s/m, e = 0.3, 3000 rpm: r ~ 0.8) burns most
    of the input power; P_mav (the bodies' Eq. 3) leaves that out, the engine supplies it."""
    from vibroopt.search.problem import DesignProblem

    search = copy.deepcopy(SEARCH)
    search["objectives"][0]["metric"] = "steady_eta_input"
    search["constraints"] = {"engine_power_max_kW": 1e9}
    X = np.array([[0.3, np.log10(2.0e8), np.log10(2.0e4)]])  # e, log10 k, log10 c
    cfg = load_config(write_config(tiny(config_dict, search)))
    t = DesignProblem(design_space(cfg), cfg.search).evaluate_table(X).table
    p_mav, p_in, lost = (float(t[c].iloc[0]) for c in
                         ("steady_power_mean_kW", "steady_power_input_mean_kW", "mount_dissipation_kW"))
    assert p_in > 10 * p_mav  # the premise: the mount dissipates much
    # energy balance over the period: <P_in> = <F y_H'> + <c x'^2>
    assert abs(p_in - (p_mav + lost)) < 1e-5 * p_in
    # a 400 kW-like limit between the two: met by P_mav, violated by the input power
    search["constraints"] = {"engine_power_max_kW": float(np.sqrt(p_mav * p_in))}
    cfg = load_config(write_config(tiny(config_dict, search)))
    t = DesignProblem(design_space(cfg), cfg.search).evaluate_table(X).table
    assert t["g:engine_power_max_kW"].iloc[0] > 0 and not t["feasible"].iloc[0]
