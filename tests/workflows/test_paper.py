"""The paper's Table 3 cases: configs, observations and the reproduce command."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vibroopt.config import load_config
from vibroopt.simulate.steady import evaluate
from vibroopt.workflows.paper import case_configs, paper_table3, table3_observations

ROOT = Path(__file__).resolve().parents[2]


def test_table3_has_its_14_cases():
    t = paper_table3()
    assert len(t) == 14 and t["case"].is_unique
    assert set(t["curve"]) == {f"fid{i}" for i in range(8)}


def test_shipped_paper_configs_are_the_cases():
    for cfg, case in zip(case_configs(), paper_table3()["case"]):
        shipped = load_config(ROOT / "configs" / "paper" / f"{case}.yaml").to_design()
        ours = cfg.to_design()
        for field in ("vessel_mass", "rotor_mass", "eccentricity", "gear_phase", "speed", "window_start", "window_end"):
            assert np.array_equal(getattr(shipped, field), getattr(ours, field)), (case, field)
        assert np.array_equal(shipped.drag.force, ours.drag.force), case


def test_shipped_observations_are_derived_from_table3():
    shipped = pd.read_csv(ROOT / "configs" / "calibration" / "table3-observations.csv", comment="#")
    derived = table3_observations(0.1)
    assert list(shipped.columns) == list(derived.columns)
    pd.testing.assert_frame_equal(shipped, derived, check_dtype=False, rtol=1e-3)


def test_reproduce_table3_fast(tmp_path, capsys):
    from vibroopt.cli import main

    out = tmp_path / "t3"
    assert main(["reproduce", "table3", "--method", "fast", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "fid7-mA5000" in printed and "median" in printed
    table = pd.read_csv(out / "table3.csv")
    assert (out / "table3.png").is_file() and (out / "table3.md").is_file() and (out / "run.json").is_file()
    # the vibroopt columns are computed: they equal a direct evaluation of the case's config
    cfg = case_configs()[7]
    direct = evaluate(cfg.to_design()).iloc[0]
    assert table.loc[7, "distance_m"] == pytest.approx(direct["distance_m"])
    assert table.loc[7, "distance_m_paper"] == paper_table3().loc[7, "distance_m"]
    rel = (table["distance_m"] - table["distance_m_paper"]) / table["distance_m_paper"]
    assert np.allclose(rel, table["distance_m_rel_diff"])
    # the propeller beside each case (data/paper_base.yaml has hull: hull-13m.yaml), at its steady speed
    assert {"propeller_eta_D", "propeller_power_delivered_kW", "propeller_valid"} <= set(table.columns)
    np.testing.assert_array_equal(table["propeller_speed_m_s"], table["steady_speed_mean_m_s"])
    assert "twin propellers at each case's steady mean speed" in printed and (out / "propeller.csv").is_file()


def test_forward_choices_are_drag_forward_methods():
    import typing

    from vibroopt import cli
    from vibroopt.propulsion import METHODS

    hint = typing.get_type_hints(cli.reproduce_table3, include_extras=True)["forward"]
    optional = typing.get_args(hint)[0]  # Annotated[Optional[Literal[...]], Option]
    (literal,) = [a for a in typing.get_args(optional) if a is not type(None)]
    assert list(typing.get_args(literal)) == list(METHODS)
    assert cli.main(["reproduce", "table3", "--forward", "holtrop", "--out", "/nonexistent/x"]) == 2


def test_forward_branch_mirrors_the_search_configs():
    # the grid, the method and the hull's displacement handling are the shipped searches'
    from vibroopt.workflows.paper import FORWARD_SPEEDS_M_S

    case = case_configs(forward="holtrop_1984")[0]
    for name in ("nsga2-13m.yaml", "nsga2-13m-engineering.yaml", "nsga2-13m-isolated.yaml"):
        search = load_config(ROOT / "configs" / name)
        assert search.drag.forward.method == "holtrop_1984", name
        assert list(search.drag.forward.velocity_m_s) == list(FORWARD_SPEEDS_M_S), name
        assert search.hull == case.hull, name


def test_reproduce_table3_forward_holtrop(tmp_path, capsys):
    import json

    from vibroopt.cli import main
    from vibroopt.data import DATA_DIR
    from vibroopt.physics.drag import DragCurve
    from vibroopt.propulsion import resistance
    from vibroopt.workflows.paper import simulate_cases
    from vibroopt.workflows.propulsion import load_propulsion

    out = tmp_path / "t3h"
    assert main(["reproduce", "table3", "--method", "fast", "--forward", "holtrop_1984", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "forward branch (v > 0): holtrop_1984" in printed
    table = pd.read_csv(out / "table3.csv")
    assert (table["forward_branch"] == "holtrop_1984").all()
    assert json.loads((out / "run.json").read_text())["config"]["forward"]["method"] == "holtrop_1984"

    hull = load_propulsion(ROOT / "configs" / "hull-13m.yaml")
    holtrop_2 = resistance("holtrop_1984", hull.hull, hull.water, np.array([2.0]))["total_N"][0]
    configs = case_configs(forward="holtrop_1984")
    for cfg, curve in zip(configs, paper_table3()["curve"]):
        drag = cfg.drag.curve
        v, f = drag.velocity, drag.force[0]
        assert f[v == 2.0][0] == pytest.approx(holtrop_2, rel=1e-12), curve
        own = DragCurve.from_csv(DATA_DIR / f"{curve}.csv")
        np.testing.assert_array_equal(v[v < 0], own.velocity[own.velocity < 0])
        np.testing.assert_array_equal(f[v < 0], own.force[0][own.velocity < 0])
    # the table is these configs' run, and eta_E moves off the default (own tables) run in every case
    direct = simulate_cases(configs, method="fast")
    np.testing.assert_allclose(table["steady_eta_effective"], direct["steady_eta_effective"], rtol=1e-9)
    default = simulate_cases(case_configs(), method="fast")
    rel = (table["steady_eta_effective"] - default["steady_eta_effective"]) / default["steady_eta_effective"]
    assert (rel.abs() > 0.01).all(), rel.tolist()
