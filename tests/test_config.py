"""The config schema: every class of bad config is one line naming the key; SI conversion."""
from __future__ import annotations

import math

import numpy as np
import pytest

from vibroopt.config import Config, ConfigError, load_config, validate_config
from vibroopt.data import DATA_DIR

from config_errors import error_of  # tests/config_errors.py


def set_key(data, dotted, value):
    """data with data[a][b]... = value for dotted = "a.b..." (sections created as needed)."""
    *parents, last = dotted.split(".")
    node = data
    for key in parents:
        node = node.setdefault(key, {})
    node[last] = value
    return data


# ---------------------------------------------------------------------------------------
# valid configs


def test_round_trip_to_design_in_si(write_config, config_dict):
    config_dict["rotor"]["phase_delta"] = 90.0
    config_dict["bearing"] = {"limiting_speed_rpm": 3000.0}
    design = load_config(write_config(config_dict)).to_design()
    assert design.n == 1
    assert design.speed[0] == pytest.approx(314.159, abs=1e-3)  # 3000 rpm
    assert design.gear_phase[0] == pytest.approx(math.pi)  # 180 deg
    assert design.phase_delta[0] == pytest.approx(math.pi / 2)
    assert design.limiting_speed[0] == pytest.approx(100 * math.pi)
    assert design.vessel_mass[0] == 7000.0 and design.rotor_mass[0] == 500.0
    assert design.radius[0] == 0.1 and design.eccentricity[0] == 0.3
    assert design.n_split[0] == 20.0
    assert (design.ramp_up[0], design.steady[0], design.ramp_down[0]) == (0.5, 1.0, 0.5)
    assert (design.window_start[0], design.window_end[0]) == (1.0, 1.1)
    assert design.ramp_shape[0] == "linear"
    np.testing.assert_array_equal(design.drag.velocity, config_dict["drag"]["points"]["velocity_m_s"])
    np.testing.assert_array_equal(design.drag.force[0], config_dict["drag"]["points"]["force_N"])


def test_defaults_from_the_spec(write_config, drag_points):
    data = {"vessel": {"mass": 7000}, "rotor": {"mass": 500, "radius": 0.1},
            "gear": {"eccentricity": 0.3, "phase": 180}, "drive": {"speed_rpm": 3000},
            "drag": {"points": drag_points}}
    cfg = load_config(write_config(data))
    design = cfg.to_design()
    assert cfg.vessel.added_mass_coeff == 0.0 and cfg.rotor.phase_delta == 0.0
    assert cfg.rotor.n_split == 20 and cfg.drive.ramp_shape == "linear"
    assert (cfg.drive.ramp_up_s, cfg.drive.steady_s, cfg.drive.ramp_down_s) == (10.0, 20.0, 10.0)
    assert cfg.bearing.dynamic_load_rating_N == 540e3 and cfg.bearing.static_load_rating_N == 600e3
    assert design.limiting_speed[0] == pytest.approx(3200 * 2 * math.pi / 60)
    # no window: the Design's default, five periods from mid-hold (the paper's 20.0-20.1 s)
    assert design.window_start[0] == pytest.approx(20.0)
    assert design.window_end[0] == pytest.approx(20.1)


@pytest.mark.parametrize("window", [None, {}, {"start_s": None, "end_s": None}])
def test_absent_or_null_window_takes_the_default(write_config, config_dict, window):
    if window is None:
        del config_dict["window"]
    else:
        config_dict["window"] = window
    design = load_config(write_config(config_dict)).to_design()
    assert design.window_start[0] == pytest.approx(1.0)  # mid-hold of 0.5 + 1.0 s
    assert design.window_end[0] == pytest.approx(1.1)


def test_to_dict_is_resolved_and_validates_to_the_same_design(write_config, config_dict):
    del config_dict["window"]
    cfg = load_config(write_config(config_dict))
    data = cfg.to_dict()
    assert data["window"] == {"start_s": pytest.approx(1.0), "end_s": pytest.approx(1.1)}
    assert data["bearing"]["static_load_rating_N"] == 600e3
    again = validate_config(data).to_design()
    for name in ("speed", "window_start", "window_end", "gear_phase", "n_split"):
        np.testing.assert_array_equal(getattr(again, name), getattr(cfg.to_design(), name))


def test_relative_table_resolves_against_the_config_folder_first(write_config, config_dict, tmp_path):
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "mine.csv").write_text(
        "# a local table\nvelocity_m_s,force_N\n-2,-800\n0,0\n2,400\n", encoding="utf-8")
    config_dict["drag"] = {"table": "tables/mine.csv"}
    cfg = load_config(write_config(config_dict))
    assert cfg.drag.table == str((tmp_path / "tables" / "mine.csv").resolve())
    assert cfg.to_design().drag.force[0].tolist() == [-800.0, 0.0, 400.0]


def test_relative_table_falls_back_to_the_shipped_data(write_config, config_dict):
    shipped = sorted(DATA_DIR.glob("*.csv"))
    if not shipped:
        pytest.fail("no shipped drag table in the package data folder")
    config_dict["drag"] = {"table": shipped[0].name}
    cfg = load_config(write_config(config_dict))
    assert cfg.drag.table == str(shipped[0].resolve())


def test_yaml_1_2_exponent_floats_are_numbers(write_config):
    text = ("vessel: {mass: 7e3}\nrotor: {mass: 500, radius: 1.0e-1}\ngear: {eccentricity: 0.3, phase: 180}\n"
            "drive: {speed_rpm: 3000, ramp_up_s: 0.5, steady_s: 1, ramp_down_s: 0.5}\n"
            "bearing: {dynamic_load_rating_N: 540e3}\n"
            "drag: {points: {velocity_m_s: [-1, 0, 1], force_N: [-2e3, 0, 1e3]}}\n")
    cfg = load_config(write_config(text))
    assert cfg.vessel.mass == 7000.0 and cfg.rotor.radius == 0.1
    assert cfg.bearing.dynamic_load_rating_N == 540e3


def test_config_composes_the_design_sections():
    # the optimiser adds top-level sections to Config; the design part stays one model
    from vibroopt.config import DesignConfig

    assert issubclass(Config, DesignConfig)
    assert set(DesignConfig.model_fields) == {"vessel", "rotor", "gear", "drive", "window", "drag", "bearing",
                                              "hull", "water", "planing", "propeller", "isolator"}


# ---------------------------------------------------------------------------------------
# invalid configs: one line, naming the key path and the problem


@pytest.mark.parametrize("key", [
    "masss", "vessel.masss", "rotor.masss", "gear.eccentricty", "drive.speed", "window.start",
    "drag.tabel", "drag.points.speed", "bearing.rating",
])
def test_unknown_key_at_every_level(write_config, config_dict, key):
    assert error_of(write_config, set_key(config_dict, key, 1.0)).startswith(f"{key}: unknown key")


def test_misspelt_key_is_reported_before_the_missing_one(write_config, config_dict):
    config_dict["rotor"]["masss"] = config_dict["rotor"].pop("mass")
    assert error_of(write_config, config_dict) == "rotor.masss: unknown key (did you mean 'mass'?)"


@pytest.mark.parametrize("key, value, expected", [
    ("gear.eccentricity", 1.2, "gear.eccentricity: must be <= 0.95, got 1.2"),
    ("gear.eccentricity", 0.96, "gear.eccentricity: must be <= 0.95, got 0.96"),  # beyond the validated range
    ("gear.eccentricity", -0.1, "gear.eccentricity: must be >= 0, got -0.1"),
    ("vessel.mass", -7000.0, "vessel.mass: must be > 0, got -7000"),
    ("rotor.mass", 0.0, "rotor.mass: must be > 0, got 0"),
    ("rotor.radius", -0.1, "rotor.radius: must be > 0, got -0.1"),
    ("rotor.n_split", 0, "rotor.n_split: must be >= 1, got 0"),
    ("vessel.added_mass_coeff", -0.5, "vessel.added_mass_coeff: must be >= 0, got -0.5"),
    ("drive.speed_rpm", 0.0, "drive.speed_rpm: must be > 0, got 0"),
    ("drive.ramp_up_s", 0.0, "drive.ramp_up_s: must be > 0, got 0"),
    ("drive.ramp_down_s", -1.0, "drive.ramp_down_s: must be > 0, got -1"),
    ("drive.steady_s", -1.0, "drive.steady_s: must be >= 0, got -1"),
    ("bearing.static_load_rating_N", 0.0, "bearing.static_load_rating_N: must be > 0, got 0"),
])
def test_out_of_range(write_config, config_dict, key, value, expected):
    assert error_of(write_config, set_key(config_dict, key, value)) == expected


@pytest.mark.parametrize("key, value, expected", [
    ("rotor.radius", "0.1", "rotor.radius: must be a number, got '0.1'"),
    ("vessel.mass", True, "vessel.mass: must be a number, got True"),
    ("rotor.n_split", 2.5, "rotor.n_split: must be an integer, got 2.5"),
    ("drive.ramp_shape", "cos", "drive.ramp_shape: must be one of 'linear' or 'cosine', got 'cos'"),
    ("vessel", 7000, "vessel: must be a mapping of keys, got 7000"),
    ("gear.phase", float("nan"), "gear.phase: must be a finite number, got nan"),
    ("drag.points.force_N", [-1.0, 0.0, "x", 1.0, 2.0], "drag.points.force_N[2]: must be a number, got 'x'"),
])
def test_wrong_type(write_config, config_dict, key, value, expected):
    assert error_of(write_config, set_key(config_dict, key, value)) == expected


def test_missing_required_key(write_config, config_dict):
    del config_dict["gear"]["eccentricity"]
    assert error_of(write_config, config_dict) == "gear.eccentricity: missing required key"


@pytest.mark.parametrize("window, key, fragment", [
    ({"start_s": 0.2, "end_s": 1.0}, "window.start_s", "must be >= drive.ramp_up_s (the hold is 0.5..1.5 s), got 0.2"),
    ({"start_s": 1.0, "end_s": 1.6}, "window.end_s", "must be <= drive.ramp_up_s + drive.steady_s (the hold is 0.5..1.5 s), got 1.6"),
    ({"start_s": 1.0, "end_s": 1.0}, "window.end_s", "must be > window.start_s = 1, got 1"),
    ({"start_s": 1.48}, "window.end_s", "got 1.58 (the default end, five periods after the start; set window.end_s)"),
])
def test_window_outside_the_hold(write_config, config_dict, window, key, fragment):
    config_dict["window"] = window
    message = error_of(write_config, config_dict)
    assert message.startswith(f"{key}: ") and fragment in message, message


def test_default_window_outside_a_short_hold(write_config, config_dict):
    del config_dict["window"]
    config_dict["drive"]["steady_s"] = 0.1  # mid-hold + 5 periods = 0.65 s > 0.6 s
    message = error_of(write_config, config_dict)
    assert message.startswith("window.end_s: must be <=") and "(the default end, five periods after the start" in message


def test_both_table_and_points(write_config, config_dict):
    config_dict["drag"]["table"] = "fid4.csv"
    assert error_of(write_config, config_dict) == (
        "drag: give exactly one of 'table' (a CSV path) or 'points', got both")


def test_neither_table_nor_points(write_config, config_dict):
    config_dict["drag"] = {}
    assert error_of(write_config, config_dict) == (
        "drag: give exactly one of 'table' (a CSV path) or 'points', got neither")


def test_missing_table_file(write_config, config_dict, tmp_path):
    config_dict["drag"] = {"table": "no_such_table.csv"}
    message = error_of(write_config, config_dict)
    assert message.startswith("drag.table: file 'no_such_table.csv' not found in ")
    assert str(tmp_path.resolve()) in message and str(DATA_DIR) in message


def test_bad_drag_table_gives_the_table_error_line(write_config, config_dict, tmp_path):
    table = tmp_path / "bad.csv"
    table.write_text("velocity_m_s,force_N\n-2,-800\n0,0\n2,-400\n", encoding="utf-8")
    config_dict["drag"] = {"table": "bad.csv"}
    message = error_of(write_config, config_dict)
    assert message.startswith(f"drag.table: drag table {table.resolve()}: line 4: ")
    assert "must have the sign of the velocity" in message


def test_bad_drag_points_name_the_row(write_config, config_dict):
    config_dict["drag"]["points"]["force_N"] = [-60000.0, -15000.0, 0.0, 8000.0, 7000.0]
    message = error_of(write_config, config_dict)
    assert message.startswith("drag.points: row 5: force_N 7000 does not increase"), message


def test_unequal_drag_point_columns(write_config, config_dict):
    config_dict["drag"]["points"]["force_N"] = [-1.0, 0.0, 1.0]
    assert error_of(write_config, config_dict).startswith("drag.points: ")


def test_yaml_syntax_error_names_its_line(write_config):
    text = "vessel:\n  mass: 7000\nrotor: {mass: 500, radius: [0.1\ngear:\n"
    message = error_of(write_config, text)
    assert message.startswith("line ") and "YAML syntax error" in message, message


def test_yaml_tab_indent_is_a_syntax_error_at_line_2(write_config):
    message = error_of(write_config, "vessel:\n\tmass: 7000\n")
    assert message.startswith("line 2, column 1: YAML syntax error: "), message


def test_duplicate_key_is_an_error(write_config, config_dict):
    text = "vessel:\n  mass: 7000\n  mass: 6000\n"
    assert error_of(write_config, text) == "line 3, column 3: duplicate key 'mass'"


@pytest.mark.parametrize("text, expected", [
    ("", "the config is empty"),
    ("- vessel\n- rotor\n", "must be a mapping of sections (vessel:, rotor:, ...), got list"),
])
def test_not_a_mapping(write_config, text, expected):
    assert error_of(write_config, text) == expected


def test_unsafe_yaml_tag_is_refused(write_config):
    message = error_of(write_config, "vessel: !!python/object/apply:os.system ['true']\n")
    assert "could not determine a constructor" in message


def test_unreadable_file(tmp_path):
    with pytest.raises(ConfigError, match=r"^.*nope\.yaml: cannot be read"):
        load_config(tmp_path / "nope.yaml")


@pytest.mark.parametrize("kind, exponent", [("roller", 10 / 3), ("ball", 3.0)])
def test_bearing_type_sets_the_life_exponent(write_config, config_dict, kind, exponent):
    design = load_config(write_config(set_key(config_dict, "bearing.type", kind))).to_design()
    assert design.bearing_life_exponent[0] == pytest.approx(exponent)


def test_default_bearing_is_a_roller_bearing(write_config, config_dict):
    assert load_config(write_config(config_dict)).to_design().bearing_life_exponent[0] == pytest.approx(10 / 3)


def test_bad_bearing_type(write_config, config_dict):
    message = error_of(write_config, set_key(config_dict, "bearing.type", "needle"))
    assert message.startswith("bearing.type: must be one of 'roller' or 'ball', got 'needle'"), message


def test_the_schema_accepts_only_designs_the_simulators_can_evaluate():
    """Every registry parameter with a Design field in simulate.design.DOMAIN: the config's
    bounds (SI) lie inside the simulators' domain, so a valid config never fails the fast
    path's own check; and the domain's bounds are the fast path's (a value outside one is
    "invalid")."""
    import math

    import numpy as np

    from vibroopt.config.parameters import BY_FIELD
    from vibroopt.simulate.design import DOMAIN, in_domain

    # bounded by a cross-field check instead (window.start_s >= drive.ramp_up_s > 0)
    cross_checked = {"window_start"}
    checked = 0
    for field_name, (low, high, low_strict, high_strict) in DOMAIN.items():
        p = BY_FIELD[field_name]
        if field_name in cross_checked:
            checked += 1
            continue
        lo, hi, lo_strict, hi_strict = p.bounds
        if low is not None:
            assert lo is not None, f"{p.path}: the schema has no lower bound, the simulators need {low}"
            lo_si = p.to_si(lo)
            assert lo_si > low or (lo_si == low and (lo_strict or not low_strict)), p.path
        if high is not None:
            assert hi is not None, f"{p.path}: the schema has no upper bound, the simulators need {high}"
            hi_si = p.to_si(hi)
            assert hi_si < high or (hi_si == high and (hi_strict or not high_strict)), p.path
        # the domain's own edge: the bound itself is in or out as stated
        if low is not None:
            assert bool(in_domain(field_name, low)) is (not low_strict)
            assert not in_domain(field_name, low - 1e-9 * max(1.0, abs(low)))
        if high is not None:
            assert bool(in_domain(field_name, high)) is (not high_strict)
        assert not in_domain(field_name, math.nan)
        checked += 1
    assert checked == len(DOMAIN) >= 8
    assert np.array_equal(in_domain("eccentricity", [0.0, 0.5, 0.999, 1.0, -0.1]), [True, True, True, False, False])


def test_a_window_before_the_start_is_refused_by_the_schema(write_config, config_dict):
    import copy

    data = copy.deepcopy(config_dict)
    data["window"] = {"start_s": -1.0, "end_s": 1.0}
    with pytest.raises(ConfigError, match=r"window\.start_s: must be >= drive\.ramp_up_s"):
        load_config(write_config(data))
