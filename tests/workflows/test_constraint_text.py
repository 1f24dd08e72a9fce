"""Constraint limits as the summary and the Pareto figure state them (switches, code lists, numbers):
one function, ``config.search.constraint_text``, for both."""
import math

from vibroopt.config.search import Constraints, constraint_text


def test_a_list_of_forbidden_warnings_is_stated_by_its_codes():
    codes = ["static_overload", "crank_over_limiting_speed"]
    assert constraint_text("forbid_warnings", codes) == "forbid_warnings: static_overload, crank_over_limiting_speed"
    assert constraint_text("forbid_warnings", []) == "forbid_warnings: none"


def test_switches_and_numbers():
    assert constraint_text("crank_speed_within_bearing_limit", True) == "crank_speed_within_bearing_limit"
    assert constraint_text("simulation_ok", True) == "simulation_ok"
    assert constraint_text("engine_power_max_kW", 400.0) == "engine_power_max_kW = 400"
    # 4 significant digits, whatever the magnitude
    assert constraint_text("bearing_life_min_h", 123456.0) == "bearing_life_min_h = 1.235e+05"
    value = float(constraint_text("time_outside_data_frac_max", 1 / 3).split(" = ")[1])
    assert math.isclose(value, 1 / 3, rel_tol=1e-3) and not math.isclose(value, 1 / 3, rel_tol=1e-6)


def test_every_active_constraint_of_the_schema_has_a_text():
    cons = Constraints(bearing_static_safety_min=1.0, crank_speed_within_bearing_limit=True,
                       forbid_warnings=["static_overload"])
    texts = [constraint_text(k, v) for k, v in cons.active().items()]
    assert texts == ["bearing_static_safety_min = 1", "crank_speed_within_bearing_limit",
                     "forbid_warnings: static_overload"]


def test_the_summary_and_the_figure_use_it():
    """Neither module keeps a formatter of its own."""
    from vibroopt.plots import search as plots_search
    from vibroopt.workflows import optimise

    assert optimise.constraint_text is constraint_text and plots_search.constraint_text is constraint_text
    assert not hasattr(optimise, "_limit_text") and not hasattr(plots_search, "_constraint_text")
