"""The optional isolator: section: valid and invalid values (one line), the registry, the Design."""
from __future__ import annotations

import numpy as np
import pytest

from vibroopt.config import load_config
from vibroopt.config.parameters import PARAMETERS, parameter

from config_errors import error_of  # tests/config_errors.py

MOUNT = {"stiffness_N_m": 2.0e8, "damping_N_s_m": 2.0e4, "device_mass_kg": 500.0}


def test_absent_section_is_the_rigid_model(write_config, config_dict):
    assert load_config(write_config(config_dict)).to_design().isolator is None


@pytest.mark.parametrize("damping", [0.0, 1e2, 1e6])
def test_section_reaches_the_design_in_si(write_config, config_dict, damping):
    config_dict["isolator"] = dict(MOUNT, damping_N_s_m=damping)
    cfg = load_config(write_config(config_dict))
    iso = cfg.to_design().isolator
    assert (iso.stiffness[0], iso.damping[0], iso.device_mass[0]) == (2.0e8, damping, 500.0)
    # the resolved config validates again to the same mount
    again = load_config(write_config(cfg.to_dict(), "again.yaml")).to_design().isolator
    assert again.stiffness[0] == 2.0e8 and again.damping[0] == damping


@pytest.mark.parametrize("key, value, fragment", [
    ("stiffness_N_m", 1e4, "isolator.stiffness_N_m: must be >= 100000, got 10000"),
    ("stiffness_N_m", 2e10, "isolator.stiffness_N_m: must be <= 1e+10, got 2e+10"),
    ("damping_N_s_m", 50.0, "isolator.damping_N_s_m: must be 0 or >= 100, got 50"),
    ("damping_N_s_m", -1.0, "isolator.damping_N_s_m: must be >= 0, got -1"),
    ("device_mass_kg", 50.0, "isolator.device_mass_kg: must be >= 100, got 50"),
    ("device_mass_kg", "500", "isolator.device_mass_kg: "),
    ("spring", 1.0, "isolator.spring"),
])
def test_invalid_values_are_one_line_naming_the_key(write_config, config_dict, key, value, fragment):
    config_dict["isolator"] = dict(MOUNT, **{key: value})
    assert fragment in error_of(write_config, config_dict)


def test_missing_key(write_config, config_dict):
    config_dict["isolator"] = {"stiffness_N_m": 1e8, "damping_N_s_m": 1e3}
    assert "isolator.device_mass_kg" in error_of(write_config, config_dict)


def test_frame_heavier_than_the_vessel_leaves_no_hull(write_config, config_dict):
    config_dict["vessel"]["mass"] = 1500.0
    config_dict["isolator"] = dict(MOUNT, device_mass_kg=1500.0)
    message = error_of(write_config, config_dict)
    assert message.startswith("isolator.device_mass_kg: must be < vessel.mass = 1500"), message


def test_registry_names_the_search_variables_log_scaled():
    for key in ("isolator.stiffness_N_m", "isolator.damping_N_s_m"):
        assert PARAMETERS[key].log and parameter(key).label == key
    assert not PARAMETERS["isolator.device_mass_kg"].log
    assert PARAMETERS["isolator.stiffness_N_m"].bounds[:2] == (1e5, 1e10)
    assert PARAMETERS["isolator.device_mass_kg"].problem(99.0) == "must be >= 100, got 99"


def test_design_replace_and_selection_slice_the_isolator(write_config, config_dict):
    config_dict["isolator"] = MOUNT
    d = load_config(write_config(config_dict)).to_design()
    many = d.replace(**{"isolator.stiffness": np.array([1e6, 1e7, 1e8])})
    assert many.n == 3 and list(many.isolator.stiffness) == [1e6, 1e7, 1e8]
    assert list(many.isolator.damping) == [2e4] * 3
    assert many.take([2, 0]).isolator.stiffness.tolist() == [1e8, 1e6]
    from vibroopt.simulate.design import concat_designs
    both = concat_designs([many.row(1), many.row(0)])
    assert both.isolator.stiffness.tolist() == [1e7, 1e6]
    with pytest.raises(ValueError, match="with and without an isolator"):
        concat_designs([many.row(0), many.row(0).replace(isolator=None)])
    with pytest.raises(ValueError, match="no isolator"):
        d.replace(isolator=None).replace(**{"isolator.stiffness": 1e6})


def test_isolator_metric_as_objective_needs_the_section(write_config, config_dict):
    config_dict["search"] = {"variables": {"gear.eccentricity": {"low": 0.0, "high": 0.4}},
                             "objectives": [{"metric": "steady_eta_input", "sense": "max"},
                                            {"metric": "steady_speed_mean_m_s", "sense": "max"}]}
    config_dict["algorithm"] = {"population": 8, "generations": 2, "seed": 1}
    message = error_of(write_config, config_dict)
    assert "objectives.0.metric: steady_eta_input" in message and "needs an isolator: section" in message, message
    config_dict["isolator"] = MOUNT
    assert load_config(write_config(config_dict)).search.objectives[0].metric == "steady_eta_input"
