"""The search: and algorithm: sections: every class of bad config is one line naming the key."""
from __future__ import annotations

import copy

import pytest
import yaml

from vibroopt.cli import main
from vibroopt.config import load_config

from config_errors import error_of  # tests/config_errors.py


def edit(data, dotted, value, delete=False):
    """data with the dotted key set (or deleted); list items as [i]."""
    data = copy.deepcopy(data)
    node = data
    parts = dotted.split("/")
    for part in parts[:-1]:
        node = node[int(part)] if isinstance(node, list) else node.setdefault(part, {})
    last = parts[-1]
    if isinstance(node, list):
        node[int(last)] = value
    elif delete:
        del node[last]
    else:
        node[last] = value
    return data


def test_valid_search_config_round_trips(write_config, knot_config):
    cfg = load_config(write_config(knot_config))
    assert cfg.search.variables.backward == "knots"
    assert cfg.search.needs_transient  # distance_m is an objective
    assert cfg.algorithm.name == "nsga2" and cfg.algorithm.seed == 1
    again = load_config(write_config(cfg.to_dict(), "again.yaml"))  # dumped under the dotted names
    assert again.search == cfg.search and again.algorithm == cfg.algorithm


def test_design_config_without_search_still_valid(write_config, config_dict):
    cfg = load_config(write_config(config_dict))
    assert cfg.search is None and cfg.algorithm is None


# (key path written with "/" between levels, value, expected start of the message)
BAD = [
    # unknown keys at every level
    ("search/variabels", {}, "search.variabels: unknown key"),
    ("search/variables/gear.eccentricty", {"low": 0, "high": 1}, "search.variables.gear.eccentricty: unknown key"),
    ("search/variables/gear.phase/lo", 1.0, "search.variables.gear.phase.lo: unknown key"),
    ("search/objectives/0/weight", 1.0, "search.objectives[0].weight: unknown key"),
    ("search/constraints/bearing_safety", 1.0, "search.constraints.bearing_safety: unknown key"),
    ("search/backward_drag/cap/cd", 1.0, "search.backward_drag.cap.cd: unknown key"),
    ("algorithm/populaton", 10, "algorithm.populaton: unknown key"),
    ("algorithm/operators/eta", 10, "algorithm.operators.eta: unknown key"),
    # bounds
    ("search/variables/gear.phase", {"low": 200.0, "high": 100.0}, "search.variables.gear.phase.high: must be > low"),
    ("search/variables/gear.eccentricity", {"low": 0.0, "high": 1.0}, "search.variables.gear.eccentricity.high: must be <= 0.95"),
    ("search/variables/mass_ratio", {"low": -1.0, "high": 5.0}, "search.variables.mass_ratio.low: must be > 0"),
    ("search/variables/rotor.n_split", {"low": 0.0, "high": 4.0}, "search.variables.rotor.n_split.low: must be >= 1"),
    ("search/variables/rotor.radius", {"low": 0.1}, "search.variables.rotor.radius.high: missing required key"),
    ("search/variables/gear.phase", {"low": "90", "high": 180.0}, "search.variables.gear.phase.low: must be a number"),
    ("search/variables/gear.phase", [90, 180], "search.variables.gear.phase: must be a mapping"),
    ("search/variables/vessel.mass", {"low": 5000.0, "high": 9000.0}, "search.variables.vessel.mass: give mass_ratio or vessel.mass"),
    ("search/variables/drag.backward_multiplier", {"low": 1.0, "high": 3.0},
     "search.variables.drag.backward_knots: give drag.backward_multiplier or drag.backward_knots"),
    ("search/variables/drag.backward_knots/speeds_m_s", [4.0, 1.0],
     "search.variables.drag.backward_knots.speeds_m_s[1]: knot speeds must increase"),
    ("search/variables/drag.backward_knots/speeds_m_s", [], "search.variables.drag.backward_knots.speeds_m_s:"),
    ("search/variables/drag.backward_knots/low", 0.0, "search.variables.drag.backward_knots.low: must be > 0"),
    ("search/variables", {}, "search.variables: no free variable"),
    # objectives
    ("search/objectives/0/metric", "eta", "search.objectives[0].metric: unknown metric 'eta'"),
    ("search/objectives/0/sense", "maximise", "search.objectives[0].sense: must be one of"),
    ("search/objectives", [{"metric": "eta_paper", "sense": "max"}], "search.objectives: "),
    ("search/objectives/1/metric", "steady_eta_effective", "search.objectives[1].metric: 'steady_eta_effective' is already objective 0"),
    # constraints
    ("search/constraints/bearing_static_safety_min", -1.0, "search.constraints.bearing_static_safety_min: must be > 0"),
    ("search/constraints/time_outside_data_frac_max", 1.5, "search.constraints.time_outside_data_frac_max: must be <= 1"),
    ("search/constraints/crank_speed_within_bearing_limit", "yes", "search.constraints.crank_speed_within_bearing_limit:"),
    ("search/constraints/forbid_warnings", ["static_overlaod"], "search.constraints.forbid_warnings[0]: must be one of"),
    # decision
    ("search/decision/pseudo_weights", [1.0], "search.decision.pseudo_weights: needs one weight per objective (2), got 1"),
    ("search/decision/pseudo_weights", [0.0, 0.0], "search.decision.pseudo_weights: at least one weight must be > 0"),
    # algorithm
    ("algorithm/name", "cmaes", "algorithm.name: must be one of"),
    ("algorithm/population", 2, "algorithm.population: must be >= 4"),
    ("algorithm/population", 10.5, "algorithm.population: must be an integer"),
    ("algorithm/seed", -1, "algorithm.seed: must be >= 0"),
    ("algorithm/termination", {"n_gen": 5}, "algorithm.generations: give exactly one of generations or termination, got both"),
    ("algorithm/operators/crossover_prob", 1.5, "algorithm.operators.crossover_prob: must be <= 1"),
]


@pytest.mark.parametrize("key, value, expected", BAD, ids=[b[0] for b in BAD])
def test_bad_search_config(write_config, knot_config, key, value, expected):
    assert error_of(write_config, edit(knot_config, key, value)).startswith(expected)


def test_backward_drag_needs_a_backward_variable(write_config, knot_config):
    data = edit(knot_config, "search/variables/drag.backward_knots", None, delete=True)
    data["search"]["backward_drag"] = {"base": "mirrored_forward"}
    assert error_of(write_config, data).startswith("search.backward_drag: given, but neither")


def test_termination_must_be_bounded(write_config, knot_config):
    data = edit(knot_config, "algorithm/generations", None, delete=True)
    data["algorithm"]["termination"] = {"ftol": 0.01}
    assert error_of(write_config, data).startswith("algorithm.termination.n_gen: give n_gen or n_eval")


def test_neither_generations_nor_termination(write_config, knot_config):
    data = edit(knot_config, "algorithm/generations", None, delete=True)
    assert error_of(write_config, data).startswith("algorithm.generations: give exactly one of generations or termination, got neither")


def test_sections_come_together(write_config, knot_config):
    no_algo = copy.deepcopy(knot_config)
    del no_algo["algorithm"]
    assert error_of(write_config, no_algo).startswith("algorithm: missing: a search: section needs an algorithm: section")
    no_search = copy.deepcopy(knot_config)
    del no_search["search"]
    assert error_of(write_config, no_search).startswith("search: missing: an algorithm: section needs a search: section")


def test_free_speed_needs_default_window_for_window_metrics(write_config, knot_config):
    data = edit(knot_config, "search/variables/drive.speed_rpm", {"low": 1000.0, "high": 3000.0})
    data["search"]["objectives"][0]["metric"] = "eta_paper"
    assert error_of(write_config, data).startswith("window: drive.speed_rpm is free and a window metric")


def test_cli_bad_search_config_exits_2_with_one_line(write_config, knot_config, capsys, tmp_path):
    path = write_config(edit(knot_config, "search/objectives/0/metric", "speed"), "bad.yaml")
    code = main(["optimise", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert err.count("\n") == 0 and err.startswith(f"error: {path}: search.objectives[0].metric: unknown metric")
    assert not (tmp_path / "out").exists()


def test_cli_design_config_without_search_exits_2(tiny_config_path, capsys, tmp_path):
    code = main(["optimise", str(tiny_config_path), "--out", str(tmp_path / "out")])
    assert code == 2
    assert "search: missing required key" in capsys.readouterr().err


def test_shipped_search_configs_are_valid():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "configs"
    for name in ("nsga2-13m.yaml", "nsga2-13m-engineering.yaml"):
        cfg = load_config(root / name)
        assert cfg.search is not None and cfg.algorithm is not None
        assert yaml.safe_load((root / name).read_text())["algorithm"]["seed"] == cfg.algorithm.seed
