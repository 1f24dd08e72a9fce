"""Parametric backward branches and the physical cap (physics/drag.py, issue 4)."""
from __future__ import annotations

import numpy as np
import pytest

from vibroopt.data import data_path
from vibroopt.physics.drag import (DragCurve, backward_grid, backward_multiplier_branch, bluff_body_drag,
                                   cap_backward, knot_multiplier, mirrored_forward,
                                   strictly_increasing_backward, validate_drag_table)


@pytest.fixture
def fid4():
    return DragCurve.from_csv(data_path("fid4"))


def test_grid_holds_table_points_knots_and_zero(fid4):
    grid = backward_grid(fid4, 0.25, [0.5, 1.3])
    assert grid[0] == -8.0 and grid[-1] == 8.0 and 0.0 in grid
    assert {-0.5, -1.3, -7.75}.issubset(set(np.round(grid, 12)))
    assert set(fid4.velocity[fid4.velocity >= 0]).issubset(set(grid))
    assert np.all(np.diff(grid) > 0)


def test_mirrored_forward_is_odd(fid4):
    grid = backward_grid(fid4, 0.5)
    f = mirrored_forward(fid4, grid)[0]
    back = grid < 0
    assert np.allclose(f[back], -fid4(np.abs(grid[back])))
    assert np.allclose(f[~back], fid4(grid[~back]))


def test_knot_multiplier_linear_between_constant_beyond():
    m = knot_multiplier(np.array([0.0, 1.0, 2.5, 4.0, 9.0]), [1.0, 4.0], np.array([[5.0, 2.0], [1.0, 1.0]]))
    assert m.shape == (2, 5)
    np.testing.assert_allclose(m[0], [5.0, 5.0, 3.5, 2.0, 2.0])
    np.testing.assert_allclose(m[1], 1.0)


def test_constant_multiplier_scales_the_mirrored_branch(fid4):
    grid = backward_grid(fid4, 0.5)
    curve, active = backward_multiplier_branch(fid4, grid, np.array([1.0, 3.0]))
    assert curve.n_curves == 2 and not active.any()
    back = grid < 0
    np.testing.assert_allclose(curve.force[1, back], 3.0 * curve.force[0, back])
    np.testing.assert_allclose(curve.force[:, ~back], np.broadcast_to(fid4(grid[~back]), (2, (~back).sum())))


def test_cap_limits_magnitude_only_backward():
    v = np.array([-2.0, -1.0, 0.0, 1.0])
    f = np.array([[-500.0, -50.0, 0.0, 900.0]])
    capped, active = cap_backward(f, v, np.array([100.0, 100.0, 0.0, 10.0]))
    np.testing.assert_array_equal(capped, [[-100.0, -50.0, 0.0, 900.0]])
    np.testing.assert_array_equal(active, [[True, False, False, False]])


def test_falling_multiplier_gives_a_valid_capped_curve(fid4):
    """A steep multiplier (much more drag at low backward speed) would make |F| fall with |v|;
    the result is still strictly increasing, through 0, and never above the cap."""
    grid = backward_grid(fid4, 0.25, [0.5, 1, 2, 4, 8])
    cap = np.abs(bluff_body_drag(grid, 1.364, 1.42, 1025.9)) + np.abs(mirrored_forward(fid4, grid)[0])
    mult = np.array([[25.0, 20.0, 10.0, 2.0, 1.0], [1.0, 1.0, 1.0, 1.0, 1.0], [25.0, 25.0, 25.0, 25.0, 25.0]])
    curve, active = backward_multiplier_branch(fid4, grid, mult, [0.5, 1, 2, 4, 8], cap_force=cap)
    for i in range(curve.n_curves):
        validate_drag_table(grid, curve.force[i])  # strictly increasing, F(0) = 0, sign of v
    back = grid < 0
    assert np.all(-curve.force[:, back] <= cap[back] * (1 + 1e-9) + 1e-9)
    assert active[2, back].all()          # 25 x everywhere: the cap decides
    assert not active[1].any()            # x 1: far below the cap
    # the cap is what a bluff body of the section makes plus the hull's forward resistance
    np.testing.assert_allclose(-curve.force[2, back], cap[back], rtol=1e-9)


def test_strictly_increasing_backward_leaves_valid_branches_alone():
    v = np.array([-2.0, -1.0, 0.0, 1.0])
    good = np.array([[-400.0, -100.0, 0.0, 50.0]])
    np.testing.assert_array_equal(strictly_increasing_backward(good, v), good)
    bad = np.array([[-100.0, -300.0, 0.0, 50.0]])  # more drag at 1 m/s than at 2 m/s
    fixed = strictly_increasing_backward(bad, v)
    assert fixed[0, 0] < fixed[0, 1] == -300.0
