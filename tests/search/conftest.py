"""Tiny search configs: the tiny 2 s design of tests/conftest.py plus search: and algorithm:."""
from __future__ import annotations

import copy

import pytest

#: Delta free against the bearing load: the model says Delta only weakens the forcing, so
#: the front of (max steady speed, min peak bearing load) lies at Delta = 0
DELTA_SEARCH = {
    "variables": {
        "gear.eccentricity": {"low": 0.0, "high": 0.5},
        "gear.phase": {"low": 150.0, "high": 210.0},
        "rotor.phase_delta": {"low": 0.0, "high": 180.0},
    },
    "objectives": [
        {"metric": "steady_speed_mean_m_s", "sense": "max"},
        {"metric": "bearing_load_peak_N", "sense": "min"},
    ],
    "decision": {"verify": False},
}

#: the paper's kind of search: mass ratio, e, psi, Delta and a knot backward branch,
#: window eta_paper against distance (transient)
KNOT_SEARCH = {
    "variables": {
        "mass_ratio": {"low": 10.0, "high": 22.0},
        "gear.eccentricity": {"low": 0.0, "high": 0.6},
        "gear.phase": {"low": 120.0, "high": 240.0},
        "rotor.phase_delta": {"low": 0.0, "high": 90.0},
        "drag.backward_knots": {"speeds_m_s": [1.0, 4.0], "low": 1.0, "high": 6.0},
    },
    "objectives": [
        {"metric": "steady_eta_effective", "sense": "max"},
        {"metric": "distance_m", "sense": "max"},
    ],
    "constraints": {"bearing_static_safety_min": 0.2},
    "decision": {"verify": False, "pseudo_weights": [0.5, 0.5]},
}


@pytest.fixture
def make_search(config_dict):
    """``make_search(search, population=16, generations=6, seed=1, **algorithm)``: the tiny
    design config (tests/conftest.py) with the given search: and algorithm: sections."""

    def make(search, population=16, generations=6, seed=1, **algorithm):
        data = copy.deepcopy(config_dict)
        data["search"] = copy.deepcopy(search)
        data["algorithm"] = {"population": population, "generations": generations, "seed": seed, **algorithm}
        return data

    return make


@pytest.fixture
def delta_config(make_search):
    return make_search(DELTA_SEARCH, population=24, generations=12)


@pytest.fixture
def knot_config(make_search):
    return make_search(KNOT_SEARCH)
