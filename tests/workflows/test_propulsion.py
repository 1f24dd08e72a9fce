"""``vibroopt resistance`` / ``propeller`` end to end on configs/hull-13m.yaml, the drag tables
they write, the propeller beside a design, and the astern sensitivity."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from vibroopt.cli import main
from vibroopt.config import load_config
from vibroopt.propulsion import COLUMNS, METHODS, PROPELLER_COLUMNS
from vibroopt.propulsion.astern import DRAG_COEFFICIENT_TRANSOM_FIRST
from vibroopt.results import PROPULSION_FILES, read_json
from vibroopt.workflows import propulsion as wp

ROOT = Path(__file__).resolve().parents[2]
HULL_13M = ROOT / "configs" / "hull-13m.yaml"


@pytest.fixture(scope="module")
def resistance_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("res") / "run"
    assert main(["resistance", str(HULL_13M), "--out", str(out), "--speeds", "0.5:10.5:0.5"]) == 0
    return out


@pytest.fixture(scope="module")
def propeller_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("prop") / "run"
    assert main(["propeller", str(HULL_13M), "--out", str(out)]) == 0
    return out


def test_resistance_table_has_every_method_and_validity(resistance_run):
    t = pd.read_csv(resistance_run / PROPULSION_FILES["resistance"])
    assert list(t.columns) == ["method", *COLUMNS]
    assert set(t["method"]) == set(METHODS)
    assert t.groupby("method").size().eq(21).all()  # 0.5 ... 10.5 m/s every 0.5
    assert t["valid"].dtype == bool
    # the sum the columns state
    parts = t["form_factor"] * t["friction_N"] + t[["wave_N", "transom_N", "bulb_N", "appendage_N",
                                                     "correlation_N"]].sum(axis=1)
    np.testing.assert_allclose(parts, t["total_N"], rtol=1e-9)
    # L/B = 13.10/3.45 = 3.80 < 3.9 (Holtrop's lower bound): both revisions flagged at every speed
    assert 13.10 / 3.45 < 3.9
    assert not t.loc[t["method"].str.startswith("holtrop"), "valid"].any()
    # Savitsky's lambda <= 4 is met only near the 20 kn cruise
    sav = t[t["method"] == "savitsky_1964"]
    assert sav["valid"].any() and not sav.loc[sav["speed_m_s"] < 8, "valid"].any()
    assert (resistance_run / "resistance.png").stat().st_size > 10_000


def test_astern_band_is_ordered_and_bluff(resistance_run):
    a = pd.read_csv(resistance_run / PROPULSION_FILES["astern"])
    assert (a["low_N"] < a["central_N"]).all() and (a["central_N"] < a["high_N"]).all()
    cd = DRAG_COEFFICIENT_TRANSOM_FIRST
    # the band's spread is the pressure term's alone: (high - low) / (central - friction - waves)
    spread = (a["high_N"] - a["low_N"]) / (a["central_N"] - a["friction_N"] - a["wave_N"])
    np.testing.assert_allclose(spread, (cd["high"] - cd["low"]) / cd["central"], rtol=1e-9)


def test_written_drag_table_is_accepted_by_drag(resistance_run, write_config, config_dict):
    meta = read_json(resistance_run / PROPULSION_FILES["run"])
    assert "drag_holtrop_1984.csv" in meta["drag_tables"]
    assert any("van_oortmerssen_1971" in n and "not written" in n for n in meta["notes"])  # it falls past Fn 0.5
    config_dict["drag"] = {"table": str(resistance_run / "drag_holtrop_1984.csv")}
    curve = load_config(write_config(config_dict)).drag.curve
    t = pd.read_csv(resistance_run / PROPULSION_FILES["resistance"])
    h84 = t[t["method"] == "holtrop_1984"]
    np.testing.assert_allclose(curve(h84["speed_m_s"].to_numpy()), h84["total_N"], rtol=1e-6)
    a = pd.read_csv(resistance_run / PROPULSION_FILES["astern"])
    np.testing.assert_allclose(-curve(-a["speed_m_s"].to_numpy()), a["central_N"], rtol=1e-6)


def test_propeller_table_and_closed_forms(propeller_run):
    t = pd.read_csv(propeller_run / PROPULSION_FILES["propeller"])
    assert set(PROPELLER_COLUMNS) | {"valid"} <= set(t.columns)
    np.testing.assert_allclose(t["eta_D"], t["eta_open_water"] * t["eta_hull"] * t["eta_relative_rotative"],
                               rtol=1e-12)
    # P_D eta_D = R V with R the configured method's total (holtrop_1984 here)
    p = wp.load_propulsion(HULL_13M)
    from vibroopt.propulsion import resistance

    r = resistance("holtrop_1984", p.hull, p.water, t["speed_m_s"].to_numpy())["total_N"]
    np.testing.assert_allclose(t["power_delivered_kW"] * 1e3 * t["eta_D"], r * t["speed_m_s"], rtol=1e-9)
    # rpm from J: n = V_A / (J D)
    d = read_json(propeller_run / PROPULSION_FILES["run"])["installation"]["diameter_m"]
    va = t["speed_m_s"] * (1 - t["wake_fraction"])
    np.testing.assert_allclose(t["rpm"], 60 * va / (t["advance_ratio"] * d), rtol=1e-12)
    assert not t["valid"].any()  # holtrop_1984 is out of range on this hull at every speed: flagged
    for fig in ("open_water.png", "propeller.png"):
        assert (propeller_run / fig).stat().st_size > 10_000


def test_refuses_an_existing_folder_that_is_not_a_run(tmp_path, capsys):
    out = tmp_path / "busy"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    assert main(["resistance", str(HULL_13M), "--out", str(out)]) != 0
    assert (out / "keep.txt").is_file()


def test_comparison_columns_at_a_design_speed():
    p = wp.load_propulsion(HULL_13M)
    b = wp.baseline(p)
    c = wp.propeller_columns(b, [2.0, 3.0, 100.0])
    assert set(c) == {"propeller_eta_D", "propeller_power_delivered_kW", "propeller_valid"}
    assert np.isfinite(c["propeller_eta_D"][:2]).all() and np.isnan(c["propeller_eta_D"][2])  # no extrapolation
    line = wp.comparison_line(b, {"steady_speed_mean_m_s": 2.0, "steady_eta_effective": 0.3,
                                  "steady_power_mean_kW": 10.0}, "knee")
    assert "eta_D" in line and "P_D" in line and "outside its validity" in line


def test_simulate_fast_carries_the_propeller(tmp_path, write_config, config_dict):
    config_dict["hull"] = "hull-13m.yaml"
    out = tmp_path / "sim"
    assert main(["simulate", str(write_config(config_dict)), "--method", "fast", "--out", str(out)]) == 0
    m = read_json(out / "metrics.json")
    assert {"propeller_eta_D", "propeller_power_delivered_kW", "propeller_valid"} <= set(m["comparison"])
    assert (out / "propeller.csv").is_file()


def test_astern_sensitivity_moves_with_the_backward_drag(config_dict):
    from vibroopt.config import validate_config

    design = validate_config(config_dict).to_design()
    k = wp.astern_band_ratios()
    cd = DRAG_COEFFICIENT_TRANSOM_FIRST
    assert k[0] == pytest.approx(cd["low"] / cd["central"]) and k[-1] == pytest.approx(cd["high"] / cd["central"])
    t = wp.astern_sensitivity(design, k)
    assert len(t) == len(k)
    base = t.loc[np.isclose(t["backward_scale"], 1.0)].iloc[0]
    assert base["distance_m_rel_change"] == 0.0
    # more drag astern, more net thrust ahead: the distance grows with the astern drag
    assert np.all(np.diff(t["distance_m"]) > 0)
    assert "astern sensitivity" in wp.astern_sensitivity_line(t)


SEARCH = {
    "variables": {"gear.eccentricity": {"low": 0.1, "high": 0.5}, "gear.phase": {"low": 150.0, "high": 210.0}},
    "objectives": [{"metric": "steady_eta_effective", "sense": "max"}, {"metric": "distance_m", "sense": "max"}],
    "decision": {"verify": False},
}


def test_optimise_carries_the_comparison_and_the_sensitivity(tmp_path, write_config, config_dict):
    from vibroopt.workflows.optimise import optimise

    data = copy.deepcopy(config_dict)
    data.update({"hull": "hull-13m.yaml", "search": copy.deepcopy(SEARCH),
                 "algorithm": {"population": 8, "generations": 2, "seed": 3}})
    out = tmp_path / "run"
    res = optimise(write_config(data), out, progress=False)
    assert (out / PROPULSION_FILES["propeller"]).is_file()
    picks = pd.read_csv(out / "decisions.csv")
    assert {"propeller_eta_D", "propeller_power_delivered_kW", "propeller_valid"} <= set(picks.columns)
    m = read_json(out / "metrics.json")
    assert m["comparison"]["propeller_eta_D"] == pytest.approx(picks["propeller_eta_D"].iloc[0])
    sens = pd.read_csv(out / PROPULSION_FILES["astern_sensitivity"])
    assert {"backward_scale", "distance_m", "steady_eta_effective"} <= set(sens.columns)
    assert "twin propellers at the same speed: eta_D" in res.text and "astern sensitivity of the knee" in res.text
    assert (out / "pareto.png").stat().st_size > 10_000


def test_verified_rows_carry_the_propeller_at_the_reference_speed():
    p = wp.load_propulsion(HULL_13M)
    b = wp.baseline(p)
    picks = pd.DataFrame({"role": ["knee"], "steady_speed_mean_m_s": [2.0], "steady_eta_effective": [0.1],
                          "steady_power_mean_kW": [20.0]})
    verified = pd.DataFrame({"role": ["knee", "knee"], "metric": ["steady_speed_mean_m_s", "steady_eta_effective"],
                             "fast": [2.0, 0.1], "reference": [2.5, 0.1]})
    out = wp.verified_with_propeller(verified, picks, b)
    assert (out["propeller_speed_m_s"] == 2.5).all()  # the reference integrator's speed, not the fast one
    eta, power, _ = wp.pr.propeller_at(b, 2.5)
    assert out["propeller_eta_D"].iloc[0] == pytest.approx(float(eta))
    assert out["propeller_power_delivered_kW"].iloc[0] == pytest.approx(float(power))


def test_a_search_freeing_the_mass_gives_each_design_its_own_forward_branch(write_config, config_dict):
    """hull.displacement_follows_mass in a search: every decoded design's forward branch is
    the method's at that design's m_A (the single-design config at the same mass), and the
    two ends of the mass range differ."""
    from vibroopt.search.variables import design_space

    hull = yaml.safe_load(HULL_13M.read_text(encoding="utf-8"))
    del hull["hull"]["displacement_m3"]
    hull["hull"]["displacement_follows_mass"] = True
    data = copy.deepcopy(config_dict)
    data.update(copy.deepcopy(hull))
    data["drag"] = {"table": "fid4.csv", "forward": {"method": "holtrop_1984"}}
    search = copy.deepcopy(SEARCH)
    search["variables"]["mass_ratio"] = {"low": 10.0, "high": 20.0}
    data.update({"search": search, "algorithm": {"population": 8, "generations": 2, "seed": 3}})
    space = design_space(load_config(write_config(data)))
    design = space.decode(np.vstack([space.xl, space.xu])).design
    v = np.array([0.5, 2.0, 4.0])
    for i, mass in enumerate(design.vessel_mass):
        single = copy.deepcopy(data)
        del single["search"], single["algorithm"]
        single["vessel"]["mass"] = float(mass)
        alone = load_config(write_config(single, f"m{i}.yaml")).to_design().drag
        np.testing.assert_allclose(_forward(design.drag, i, v), _forward(alone, 0, v), rtol=1e-12)
    assert not np.allclose(_forward(design.drag, 0, v), _forward(design.drag, 1, v), rtol=1e-3)
    assert "displacement_follows_mass" not in (wp.forward_warning(load_config(write_config(data, "s.yaml"))) or "")


def _forward(curve, row, v):
    """Drag [N] of row ``row`` of a (possibly batched) drag curve at speeds v [m/s]."""
    return (curve.row(row) if curve.n_curves > 1 else curve)(v)
