"""The fast path's compiled steady state (``orbit_kernels``) against its numpy formulation.

The yardstick is tests/simulate/steady_numpy.py: the vectorised (N, n) versions of
``steady._turn``, ``_solve_orbit``, ``_steady_metrics`` and ``_state_metrics`` that the
kernels replaced. Both run on the shipped 10k designs and on search-like designs with fine
per-design drag tables, rows whose speed leaves the table and every node count.
"""
import numpy as np
import pandas as pd
import pytest

import steady_numpy
from vibroopt.config import load_config
from vibroopt.physics import metrics
from vibroopt.physics.drag import DragCurve
from vibroopt.physics.gears import gear_k
from vibroopt.simulate import steady
from vibroopt.workflows.evaluate import designs_from_table, read_designs

#: agreement asked of every metric, relative; absolute floors below
RTOL = 1e-10
#: the mean input power is a small mean of a large swing (the masses exchange up to
#: m r^2 theta'^3, theta' up to omega_m/k): compared to that scale [-]
INPUT_POWER_ATOL = 1e-14


def shipped(n):
    """The first n rows of configs/designs-10k.csv on the fid4-mA7000 paper base."""
    cfg = load_config("configs/paper/fid4-mA7000.yaml")
    design = designs_from_table(cfg, read_designs("configs/designs-10k.csv").iloc[:n])
    return design[0] if isinstance(design, tuple) else design


def search_like(n, seed):
    """Designs with their own 56-node drag tables (fine near v = 0, narrow enough that some
    rows leave the table) and eccentricities up to 0.95 (every node count)."""
    rng = np.random.default_rng(seed)
    base = shipped(n)
    grid = np.unique(np.concatenate([np.linspace(-2.5, 0.0, 20), np.linspace(0.0, 0.1, 12),
                                     np.linspace(0.1, 4.0, 26)]))
    assert grid.size == 56
    fw, bw, lin = rng.uniform(200, 900, (n, 1)), rng.uniform(500, 4000, (n, 1)), rng.uniform(5, 80, (n, 1))
    wiggle = 1.0 + 0.05 * np.sin(rng.uniform(1, 9, (n, 1)) * grid)
    force = (np.where(grid < 0, bw, fw) * grid * np.abs(grid) + lin * grid) * wiggle
    force[:, grid == 0] = 0.0
    return base.replace(drag=DragCurve(grid, force, source="search-like"),
                        eccentricity=rng.uniform(0.0, 0.95, n), gear_phase=rng.uniform(0, 2 * np.pi, n),
                        phase_delta=rng.uniform(0, np.pi, n), radius=rng.uniform(0.06, 0.14, n))


@pytest.fixture(scope="module")
def designs():
    return shipped(500), search_like(700, seed=5)


def numpy_path(monkeypatch):
    """steady's steady-state functions replaced by their numpy formulation."""
    for name in ("_turn", "_solve_orbit", "_steady_metrics", "_state_metrics"):
        monkeypatch.setattr(steady, name, getattr(steady_numpy, name))


def assert_same(a, b, design):
    """Frames of the two paths: the same status and warnings, every metric to RTOL."""
    assert (a["status"] == b["status"]).all()
    assert (a["warnings"] == b["warnings"]).all()
    peak_speed = design.speed / gear_k(design.eccentricity)
    scale = metrics.power_scale(design.rotor_mass, design.radius, peak_speed) / 1e3  # [kW]
    for name in metrics.METRIC_NAMES:
        x, y = a[name].to_numpy(), b[name].to_numpy()
        assert np.array_equal(np.isnan(x), np.isnan(y)), name
        ok = ~np.isnan(y)
        floor = INPUT_POWER_ATOL * scale[ok] if name.endswith("power_input_mean_kW") else 0.0
        err = np.abs(x[ok] - y[ok]) - RTOL * np.abs(y[ok]) - floor
        assert np.all(err <= 1e-300), (name, np.max(err))


def test_steady_path_equals_the_numpy_formulation(designs, monkeypatch):
    # >= 1000 rows (shipped and search-like), every node count, rows outside the table
    shipped_rows, search_rows = designs
    nodes = steady.node_count(search_rows.eccentricity)
    assert np.unique(nodes).size >= 5
    for design in (shipped_rows, search_rows):
        compiled = steady.evaluate(design, transient=False)
        with monkeypatch.context() as m:
            numpy_path(m)
            yardstick = steady.evaluate(design, transient=False)
        assert_same(compiled, yardstick, design)
    frame = steady.evaluate(search_rows, transient=False)
    assert (frame["time_outside_data_frac"] > 0).sum() > 50  # the kink of the v|v| extension
    assert frame["status"].isin(["ok", "beyond_validated_range"]).all()


def test_window_metrics_equal_the_numpy_formulation(designs, monkeypatch):
    # the window (padded rows, Gregory ends, cut forward pieces) through the same kernel
    shipped_rows, search_rows = designs
    for rows in (shipped_rows.take(np.arange(0, 500, 5)), search_rows.take(np.arange(0, 700, 7))):
        rng = np.random.default_rng(3)
        t_a = rows.ramp_up * rng.uniform(0.2, 1.5, rows.n)  # some on the ramp, some not whole turns
        rows = rows.replace(window_start=t_a, window_end=t_a + rows.period * rng.uniform(0.3, 4.7, rows.n))
        compiled = steady.evaluate(rows, transient=True)
        with monkeypatch.context() as m:
            numpy_path(m)
            yardstick = steady.evaluate(rows, transient=True)
        assert_same(compiled, yardstick, rows)


def test_orbit_rows_do_not_depend_on_their_chunk(designs):
    # frozen at its own convergence: a row alone equals the row in its batch, bit for bit
    rows = designs[1].take(np.arange(40))
    whole = steady.evaluate(rows, transient=False)
    alone = pd.concat([steady.evaluate(rows.take(np.array([i])), transient=False) for i in range(0, 40, 9)])
    pd.testing.assert_frame_equal(alone.reset_index(drop=True), whole.iloc[::9].reset_index(drop=True))
