"""The hull:, water:, planing:, propeller: sections and drag.forward: valid, invalid (one line)."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from vibroopt.config import ConfigError, load_config
from vibroopt.propulsion import resistance
from vibroopt.workflows.propulsion import load_propulsion

ROOT = Path(__file__).resolve().parents[1]
HULL_13M = ROOT / "configs" / "hull-13m.yaml"


def hull_13m():
    return yaml.safe_load(HULL_13M.read_text(encoding="utf-8"))


def test_hull_only_config_is_valid():
    p = load_propulsion(HULL_13M)
    assert p.hull.length_waterline_m == 13.10 and p.hull.stern_shape == "normal"
    assert p.water.density_kg_m3 == 1025.9
    assert p.planing is not None and p.propeller.blades == 4


def test_hull_and_water_alone_are_enough(write_config):
    data = hull_13m()
    path = write_config({"hull": data["hull"], "water": data["water"]}, "bare.yaml")
    p = load_propulsion(path)
    assert p.planing is None and p.propeller.resistance_method == "holtrop_1984"


@pytest.mark.parametrize("key, value, problem", [
    ("length_waterline_m", -1.0, "must be > 0"),
    ("prismatic_coeff", 1.3, "must be <= 1"),
    ("stern_shape", "W", "must be one of"),
    ("lenght_waterline_m", 13.1, "unknown key"),
    ("draught_m", "1.2", "must be a number"),
])
def test_invalid_hull_is_one_line_naming_file_and_key(write_config, key, value, problem):
    data = hull_13m()
    data["hull"][key] = value
    path = write_config(data, "bad.yaml")
    with pytest.raises(ConfigError) as err:
        load_propulsion(path)
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(f"{path}: hull.{key}") and problem in msg


def test_displacement_given_twice_is_an_error(write_config):
    data = hull_13m()
    data["hull"]["displacement_follows_mass"] = True
    with pytest.raises(ConfigError, match=r"hull\.displacement_follows_mass: .*give one"):
        load_propulsion(write_config(data, "twice.yaml"))


def test_no_displacement_and_no_mass_is_an_error(write_config):
    data = hull_13m()
    del data["hull"]["displacement_m3"]
    with pytest.raises(ConfigError, match="displacement_m3 is not given"):
        load_propulsion(write_config(data, "nomass.yaml"))


def test_invalid_propeller_and_water(write_config):
    data = hull_13m()
    data["propeller"]["blades"] = 9
    with pytest.raises(ConfigError, match=r"propeller\.blades: must be <= 7"):
        load_propulsion(write_config(data, "z9.yaml"))
    data = hull_13m()
    data["water"]["density_kg_m3"] = 0
    with pytest.raises(ConfigError, match=r"water\.density_kg_m3: must be > 0"):
        load_propulsion(write_config(data, "rho0.yaml"))


def test_design_config_takes_hull_as_file_name(write_config, config_dict):
    # no hull-13m.yaml beside tmp_path: it comes from the shipped data, with its water: and planing:
    config_dict["hull"] = "hull-13m.yaml"
    cfg = load_config(write_config(config_dict))
    assert cfg.hull.length_waterline_m == 13.10
    assert cfg.water.density_kg_m3 == 1025.9 and cfg.planing is not None


def test_missing_hull_file_is_one_line(write_config, config_dict):
    config_dict["hull"] = "no-such-hull.yaml"
    path = write_config(config_dict)
    with pytest.raises(ConfigError, match=rf"^{path}: hull: file 'no-such-hull.yaml' not found"):
        load_config(path)


def test_displacement_follows_vessel_mass(write_config, config_dict):
    data = hull_13m()
    del data["hull"]["displacement_m3"]
    data["hull"]["displacement_follows_mass"] = True
    config_dict.update(copy.deepcopy(data))
    p = load_propulsion(write_config(config_dict))
    assert p.hull.volume_m3 == pytest.approx(config_dict["vessel"]["mass"] / data["water"]["density_kg_m3"])


def test_drag_forward_by_method(write_config, config_dict):
    data = hull_13m()
    config_dict.update(copy.deepcopy(data))
    config_dict["drag"] = {"table": "fid4.csv", "forward": {"method": "holtrop_1984"}}
    cfg = load_config(write_config(config_dict))
    curve = cfg.drag.curve
    table = load_config(write_config(dict(config_dict, drag={"table": "fid4.csv"}), "plain.yaml")).drag.curve
    p = load_propulsion(write_config(config_dict, "again.yaml"))
    fwd = curve.velocity > 0
    expected = resistance("holtrop_1984", p.hull, p.water, curve.velocity[fwd])["total_N"]
    np.testing.assert_allclose(curve.force[0][fwd], expected, rtol=1e-12)
    back = curve.velocity < 0
    np.testing.assert_array_equal(curve.force[0][back], table.force[0][table.velocity < 0])
    np.testing.assert_array_equal(curve.velocity[fwd], table.velocity[table.velocity > 0])  # the table's grid
    v = cfg.drag.forward_validity
    assert v["method"] == "holtrop_1984" and v["n_outside"] == v["n_speeds"]  # L/B 3.80 < 3.9 everywhere
    assert "outside the method's validity" in curve.source


def test_forward_branch_follows_each_designs_mass(write_config, config_dict):
    """Two vessel masses in one Design: each row's forward branch is the single-design
    computation at that mass; the backward branch stays the table's."""
    data = hull_13m()
    del data["hull"]["displacement_m3"]
    data["hull"]["displacement_follows_mass"] = True
    config_dict.update(copy.deepcopy(data))
    config_dict["drag"] = {"table": "fid4.csv", "forward": {"method": "holtrop_1984"}, "forward_scale": 1.1}

    def single(mass, name):
        cfg = load_config(write_config(dict(config_dict, vessel=dict(config_dict["vessel"], mass=mass)), name))
        return cfg.to_design()

    light, heavy = single(5000.0, "light.yaml"), single(11000.0, "heavy.yaml")
    both = light.replace(vessel_mass=np.array([5000.0, 11000.0]))
    assert both.drag.n_curves == 2
    fwd = both.drag.velocity > 0
    np.testing.assert_allclose(both.drag.force[0], light.drag.force[0], rtol=1e-12)
    np.testing.assert_allclose(both.drag.force[1], heavy.drag.force[0], rtol=1e-12)
    assert np.all(np.abs(both.drag.force[1][fwd] / both.drag.force[0][fwd] - 1.0) > 0.01)
    np.testing.assert_array_equal(both.drag.force[:, ~fwd], np.vstack([light.drag.force[0][~fwd]] * 2))
    # by hand: Holtrop 1984 at V = 11000 / rho, times forward_scale
    h = load_propulsion(write_config(dict(config_dict, vessel={"mass": 11000.0}), "byhand.yaml"))
    expected = 1.1 * resistance("holtrop_1984", h.hull, h.water, both.drag.velocity[fwd])["total_N"]
    np.testing.assert_allclose(both.drag.force[1][fwd], expected, rtol=1e-12)
    # rows taken, and equal masses, keep one shared curve's values
    np.testing.assert_allclose(both.row(1).drag.force[0], heavy.drag.force[0], rtol=1e-12)
    assert light.replace(vessel_mass=np.array([5000.0, 5000.0])).drag.n_curves == 1
    # without displacement_follows_mass the curve is the base mass's for every design
    fixed = load_config(write_config(dict(config_dict, hull=hull_13m()["hull"]), "fixed.yaml"))
    assert fixed.to_design().replace(vessel_mass=np.array([5000.0, 11000.0])).drag.n_curves == 1


def test_drag_forward_on_a_stated_grid_and_errors(write_config, config_dict):
    config_dict.update(hull_13m())
    config_dict["drag"] = {"table": "fid4.csv", "forward": {"method": "holtrop_mennen_1982",
                                                            "velocity_m_s": [1.0, 2.0, 5.0]}}
    cfg = load_config(write_config(config_dict))
    assert cfg.drag.curve.velocity[cfg.drag.curve.velocity > 0].tolist() == [1.0, 2.0, 5.0]
    # a method whose resistance falls with speed on this hull cannot make a drag curve
    config_dict["drag"] = {"table": "fid4.csv", "forward": {"method": "van_oortmerssen_1971"}}
    path = write_config(config_dict, "vo.yaml")
    with pytest.raises(ConfigError, match=rf"^{path}: drag.forward: van_oortmerssen_1971 .*does not increase"):
        load_config(path)
    # forward by method needs a hull (and a propeller: section needs one too)
    del config_dict["hull"]
    path = write_config(config_dict, "prop-nohull.yaml")
    with pytest.raises(ConfigError, match=rf"^{path}: propeller: given, but there is no hull"):
        load_config(path)
    del config_dict["propeller"]
    config_dict["drag"] = {"table": "fid4.csv", "forward": {"method": "holtrop_1984"}}
    path = write_config(config_dict, "nohull.yaml")
    with pytest.raises(ConfigError, match=rf"^{path}: drag.forward: needs a hull: section"):
        load_config(path)


def test_a_design_config_without_hull_is_refused_by_the_propulsion_commands(tiny_config_path):
    with pytest.raises(ConfigError, match=rf"^{tiny_config_path}: hull: missing required key"):
        load_propulsion(tiny_config_path)


def test_the_shipped_hull_file_is_the_configs_one():
    from vibroopt.data import DATA_DIR

    shipped = yaml.safe_load((DATA_DIR / "hull-13m.yaml").read_text(encoding="utf-8"))
    assert shipped == hull_13m()


def test_propeller_on_savitsky_needs_planing(write_config):
    data = hull_13m()
    data["propeller"]["resistance_method"] = "savitsky_1964"
    del data["planing"]
    path = write_config(data, "sav.yaml")
    with pytest.raises(ConfigError, match=rf"^{path}: propeller.resistance_method: savitsky_1964 needs a planing"):
        load_propulsion(path)


def test_hull_with_vessel_mass_alone(write_config):
    data = hull_13m()
    del data["hull"]["displacement_m3"]
    data["vessel"] = {"mass": 9000.0}
    p = load_propulsion(write_config(data, "mass.yaml"))
    assert p.hull.volume_m3 == pytest.approx(9000.0 / data["water"]["density_kg_m3"])
