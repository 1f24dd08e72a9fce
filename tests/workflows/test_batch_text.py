"""The batch summary text: the warnings line per config and the propeller beside the knee."""
import pandas as pd

from vibroopt.results import warnings_text
from vibroopt.workflows.optimise import batch_text


def _row(name, **extra):
    row = {"config": f"configs/{name}.yaml", "n_eval": 100, "feasible_share": 0.5, "front_size": 10,
           "hypervolume": 0.5, "objective_1": "max eta_paper", "knee_objective_1_fast": 0.1,
           "knee_objective_1_reference": 0.1, "knee_max_rel_error": 1e-4, "wall_time_s": 3.0}
    row.update(extra)
    return row


def test_warning_counts_as_the_optimise_summary_states_them():
    counts = {"history": {"outside_drag_data": 12, "static_overload": 3}, "front": {"outside_drag_data": 2}}
    assert warnings_text(counts) == "outside_drag_data: 12 / 2; static_overload: 3 / 0"
    assert warnings_text({"history": {}, "front": {}}) == "none"
    assert warnings_text(None) == "none"


def test_each_config_gets_its_warnings_line_and_the_knee_propeller():
    summary = pd.DataFrame([
        _row("a", warnings="outside_drag_data: 12 / 2", knee_propeller_speed_m_s=2.0, knee_propeller_eta_D=0.7,
             knee_propeller_power_delivered_kW=5.0, knee_propeller_valid=False),
        _row("b", warnings="none", knee_propeller_speed_m_s=float("nan"), knee_propeller_eta_D=float("nan"),
             knee_propeller_power_delivered_kW=float("nan"), knee_propeller_valid=float("nan")),
    ])
    text = batch_text(summary)
    assert "a.yaml: warnings (evaluated / front): outside_drag_data: 12 / 2" in text
    assert "b.yaml: warnings (evaluated / front): none" in text
    prop = [ln for ln in text.splitlines() if "twin propellers" in ln]
    assert len(prop) == 1 and prop[0].startswith("a.yaml") and "eta_D 0.7" in prop[0] and "outside its validity" in prop[0]
