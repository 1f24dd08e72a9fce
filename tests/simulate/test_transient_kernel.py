"""The fast path's compiled transient: RK4 of the turn-averaged momentum equation, row by row."""
import numpy as np
import pytest

import steady_numpy

from vibroopt.physics.drag import DragCurve
from vibroopt.simulate import steady
from vibroopt.simulate.design import Design

W = 3000 * np.pi / 30
V = np.linspace(-8, 8, 17)


def curve():
    return DragCurve(V, np.where(V < 0, 1000.0, 250.0) * V * np.abs(V) + 20.0 * V)


def run(scale=1, **kw):
    """P, int P dt and dP/dt at the marks from ``steady._run``, with ``scale`` times the shipped RK4 steps."""
    d = Design(**{**dict(vessel_mass=7000.0, rotor_mass=500.0, radius=0.1, eccentricity=0.3, gear_phase=np.pi,
                         speed=W, drag=curve()), **kw})
    par = steady._params(d)
    turn = steady._turn(par, steady.N_STEADY)
    kinks = steady._kinks(d.drag)
    orbit = steady._solve_orbit(d.drag, turn, par, kinks)
    drive = steady._Drive.of(d)
    marks = np.stack([np.zeros(d.n), d.ramp_up, d.ramp_up + d.steady, d.duration, d.window_start, d.window_end],
                     axis=1)
    lam = np.abs(orbit.slope) / par.inertia[:, 0]
    level = np.clip(np.ceil(np.log2(np.maximum(steady.MAX_STEP_S * lam / steady.STIFF_STEP, 1.0))), 0, 8)
    steps = steady._rk_steps(marks, drive, steady.MAX_STEP_S / 2.0**level, d.window_end) * scale
    return steady._run(d.drag, turn, kinks, orbit, drive, marks, steps, orbit.outside, "ends", par.inertia[:, 0])


PROFILE = dict(ramp_up=8.0, steady=12.0, ramp_down=6.0, window_start=10.0, window_end=10.2)


def test_shipped_steps_converged():
    # P and int P dt at the ramp's end and the window's ends, and int P dt (the distance) at
    # the run's end, with the shipped RK4 steps against 64x as many (<F>(P) is only piecewise
    # smooth where nodes cross the table's, so no clean order; after the window the steps are
    # longer: only the distance reads them)
    exact, got = run(64, **PROFILE)[:2, 0], run(1, **PROFILE)[:2, 0]
    read = [1, 4, 5]
    assert np.all(np.abs(got[:, read] - exact[:, read]) <= 1e-4 * np.abs(exact[:, read]))
    assert abs(got[1, 3] - exact[1, 3]) <= 1e-4 * abs(exact[1, 3])
    assert not np.array_equal(run(1, **PROFILE), run(2, **PROFILE))  # the steps are the ones given


def test_rate_is_the_averaged_equation_at_the_corners():
    # dP/dt at a piece's start is the first RK4 stage: a finite difference of P across it
    at = run(64, **PROFILE)
    p, rate = at[0, 0], at[2, 0]
    near = run(64, **dict(PROFILE, window_start=8.0 + 1e-3, window_end=10.2))[0, 0, 4]
    assert rate[1] == pytest.approx((near - p[1]) / 1e-3, rel=1e-2)


def test_rows_are_independent_of_their_block():
    # each row is integrated alone: a row's transient is the same alone and beside others
    at_one = run(ramp_up=3.0, steady=4.0, ramp_down=2.0, window_start=4.0, window_end=4.1)
    profile = dict(ramp_up=np.array([3.0, 1.0]), steady=np.array([4.0, 9.0]), ramp_down=np.array([2.0, 5.0]),
                   window_start=np.array([4.0, 2.0]), window_end=np.array([4.1, 2.1]))
    at_two = run(**profile)
    np.testing.assert_array_equal(at_one[:, 0], at_two[:, 0])


@pytest.mark.parametrize("which", ["ends", "all"])
def test_kink_corrected_mean_drag_equals_numpy(which):
    # the compiled <F> (the table in power form; the node rule less the kink error, the crossed levels found by walking
    # from the previous call) against the numpy formulation's _mean_drag_error on the same turn
    from vibroopt.simulate import transient_kernels as tk
    from vibroopt.simulate.compiled import transient_module

    rng = np.random.default_rng(7)
    n_rows = 40
    v = np.linspace(-3, 3, 25)  # a fine table the turn's speeds cross and leave
    d = Design(vessel_mass=rng.uniform(3000, 9000, n_rows), rotor_mass=500.0, radius=0.1,
               eccentricity=rng.uniform(0, 0.7, n_rows), gear_phase=rng.uniform(0, 6, n_rows), speed=W,
               drag=DragCurve(v, np.where(v < 0, 1000.0, 250.0) * v * np.abs(v) + 20.0 * v))
    par = steady._params(d)
    turn = steady._turn(par, steady.N_STEADY)
    kn = steady._kinks_rows(steady._kinks(d.drag), np.arange(n_rows), n_rows, which)
    k = transient_module()
    c = d.drag
    n = turn.n
    idx, y, force, below = np.zeros(n, dtype=np.int64), np.empty(n), np.empty(n), np.zeros(n, dtype=np.int64)
    memo = np.zeros(2)  # a call count of 0: the kink error evaluated
    coef = tk.power_form(c.force[0], c._slope[0], c._h, np.empty((c._h.size, 4)))
    crossed = 0
    for momentum in rng.uniform(-4, 4, (6, n_rows)) * par.inertia[:, 0]:
        alpha = rng.uniform(-50, 50)
        yy = (momentum[:, None] - W * turn.q1) / par.inertia
        ff = c(yy)
        want = np.sum(turn.weight * ff, axis=1) - steady_numpy._mean_drag_error(yy, ff, alpha, W, turn, par.inertia, kn)
        for r in range(n_rows):
            got = k.turn_mean_drag(momentum[r], W, alpha, (turn.q1[r], turn.weight[r], turn.dthm[r], turn.dq2[r],
                                   par.inertia[r, 0], c.velocity, c.force[0], coef, idx, y, force,
                                   True, kn.knots, kn.force1[0], kn.force2[0], kn.force3[0], below, memo))
            memo[0] = 0.0
            assert got == pytest.approx(want[r], rel=1e-10, abs=1e-9 * np.abs(ff[r]).max())
            plain = k.turn_mean_drag(momentum[r], W, alpha, (turn.q1[r], turn.weight[r], turn.dthm[r], turn.dq2[r],
                                     par.inertia[r, 0], c.velocity, c.force[0], coef, idx, y, force,
                                     False, kn.knots, kn.force1[0], kn.force2[0], kn.force3[0], below, memo))
            assert plain == pytest.approx(np.sum(turn.weight[r] * ff[r]), rel=1e-10, abs=1e-9 * np.abs(ff[r]).max())
        crossed += np.sum(np.any((yy.min(axis=1)[:, None] < kn.knots) & (yy.max(axis=1)[:, None] > kn.knots), axis=1))
    assert crossed > 100
    assert np.any(steady_numpy._mean_drag_error(yy, ff, 0.0, W, turn, par.inertia, kn) != 0)


def test_run_settles_on_the_steady_orbit_with_the_held_kink_error():
    # a row whose velocity leaves the table (its <F> kink-corrected, the error held over each
    # RK4 step): after a long hold P is the steady orbit's momentum, the bias being exact there
    d = Design(vessel_mass=1500.0, rotor_mass=500.0, radius=0.1, eccentricity=0.3, gear_phase=np.pi, speed=W,
               drag=curve(), ramp_up=2.0, steady=60.0, ramp_down=2.0, window_start=61.0, window_end=61.1)
    par = steady._params(d)
    orbit = steady._solve_orbit(d.drag, steady._turn(par, steady.N_STEADY), par, steady._kinks(d.drag))
    assert orbit.outside[0]
    at = run(ramp_up=2.0, steady=60.0, ramp_down=2.0, window_start=61.0, window_end=61.1, vessel_mass=1500.0)
    assert at[0, 0, 4] == pytest.approx(orbit.speed[0] * par.inertia[0, 0], rel=1e-9)
