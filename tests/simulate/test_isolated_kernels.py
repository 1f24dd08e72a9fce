"""The isolated fast path's compiled orbit, FFT and transient ripple against their numpy formulation.

The yardstick is tests/simulate/isolated_numpy.py (the vectorised ``_solve_orbit`` the
kernel replaced) and numpy's own FFT; on the shipped designs on random mounts over the
bounds, every node count, the free orbit and the window's fixed-speed solves.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

import isolated_numpy
import isolated_rows
from vibroopt.simulate import isolated, steady

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from isolator_throughput import BASE, DESIGNS, random_isolators  # noqa: E402

from vibroopt.config import load_config  # noqa: E402
from vibroopt.workflows.evaluate import designs_from_table, read_designs  # noqa: E402

RTOL = 1e-10


@pytest.fixture(scope="module")
def chunks():
    """(turn, par, body, curve) of 300 shipped designs on random mounts, by node count."""
    table = designs_from_table(load_config(BASE), read_designs(DESIGNS))
    d, m = table.take(slice(0, 300)), random_isolators(table.n, 13).take(slice(0, 300))
    nodes = isolated.node_count(d, m)
    out = []
    for n in np.unique(nodes):
        rows = np.flatnonzero(nodes == n)
        part, mount = d.take(rows), m.take(rows)
        par = steady._params(part)
        par.e_node = np.zeros_like(par.e_node)
        body = isolated._bodies(part, mount)
        par.inertia = body.mass
        out.append((steady._turn(par, int(n)), par, body, part.drag))
    return out


@pytest.mark.parametrize("n", [32, 64, 256, 512])
def test_real_fft_is_numpys(n):
    k = isolated._transient_module()
    rng = np.random.default_rng(n)
    x = rng.normal(size=n)
    tw = np.empty((3, n // 2 + 1))
    k.fft_twiddles(n, tw)
    re, im, zr, zi = np.empty(n // 2 + 1), np.empty(n // 2 + 1), np.empty(n // 2), np.empty(n // 2)
    k.rfft_row(x, tw, re, im, zr, zi)
    assert np.allclose(re + 1j * im, np.fft.rfft(x), rtol=0, atol=1e-13 * n)
    spec = rng.normal(size=n // 2 + 1) + 1j * rng.normal(size=n // 2 + 1)  # the ends' imaginary parts ignored
    out = np.empty(n)
    k.irfft_row(spec.real.copy(), spec.imag.copy(), tw, out, zr, zi)
    assert np.allclose(out, np.fft.irfft(spec, n=n), rtol=0, atol=1e-15 * n)


@pytest.mark.parametrize("harmonics", [6, 33])
def test_transient_ripple_is_the_numpy_transfer(chunks, harmonics):
    # the transient's ripple at a frozen omega_m, summed on the quarter-turn tables:
    # irfft(a(omega) omega q_hat) of the numpy transfer, its harmonics from ``harmonics`` on dropped
    from vibroopt.simulate import isolated_kernels as ik

    k = isolated._transient_module()
    n = isolated.N_TRANSIENT
    tab, work, w = np.zeros((2, n // 2, n // 4 + 1)), np.zeros((4, n // 4 + 1)), np.zeros(n)
    k.synthesis_tables(n, tab)
    rng = np.random.default_rng(harmonics)
    for turn, par, body, curve in chunks:
        q_hat = np.fft.rfft(turn.q1, axis=1)[:, : n // 2 + 1] * (n / turn.n)
        omega = rng.uniform(5.0, 400.0, q_hat.shape[0])  # [rad/s], over the ramps' speeds
        slope = rng.uniform(10.0, 1e4, omega.size)
        iw = 1j * np.arange(n // 2 + 1)[None, :] * omega[:, None]
        a, _ = isolated_numpy._transfer(body, slope[:, None], iw)
        spec = a * omega[:, None] * q_hat
        spec[:, harmonics:] = 0.0
        ref = np.fft.irfft(spec, n=n, axis=1)
        for r in range(omega.size):
            row = np.zeros(ik.N_IROW)
            for col, arr in ((ik.I_MASS, body.mass), (ik.I_MD, body.md), (ik.I_MH, body.mh), (ik.I_MU, body.mu),
                             (ik.I_K, body.k), (ik.I_C, body.c)):
                row[col] = arr[r, 0]
            row[ik.I_HARMONICS] = harmonics
            k.turn_ripple(omega[r], slope[r], row, q_hat[r].real.copy(), q_hat[r].imag.copy(), tab, work, w)
            assert np.allclose(w, ref[r], rtol=0, atol=1e-12 * (1.0 + np.abs(ref[r]).max())), (turn.n, r)


def test_ramp_ripple_iterated_is_the_fixed_speed_orbit(chunks):
    # the transient's ripple iterated with the drag's remainder (``nonlinear_ripple``) from the
    # linear one converges to the orbit at fixed (V, omega_m) (``isolated_rows.solve_orbit(fixed_speed=True)``);
    # one iteration moves <F> towards it: the linear ripple's <F> error at least halved
    from vibroopt.simulate import isolated_kernels as ik

    k = isolated._transient_module()
    rng = np.random.default_rng(5)
    compared = improved = 0
    for turn, par, body, curve in chunks:
        n = turn.n
        if n > 256:
            continue
        tab, work = np.zeros((2, n // 2, n // 4 + 1)), np.zeros((4, n // 4 + 1))
        k.synthesis_tables(n, tab)
        nl = (np.zeros((4, n)), np.zeros((6, n // 2 + 1)), np.zeros((2, n // 2)), np.zeros((8, n // 2 + 1)),
              np.zeros((3, n // 2 + 1)))
        k.fft_twiddles(n, nl[4])
        q_hat = np.fft.rfft(turn.q1, axis=1)
        x, f = curve.velocity, np.atleast_2d(curve.force)
        coef = isolated._power_form(curve)
        for r in range(min(8, turn.q1.shape[0])):
            c = r if f.shape[0] > 1 else 0
            curve_r = curve.take([r]) if f.shape[0] > 1 else curve
            omega = par.omega[r, 0] * rng.uniform(0.3, 1.0)
            speed = rng.uniform(0.2, 5.0)
            one = lambda a: a[r:r + 1]
            wpar = steady._Params(**{**vars(par), "omega": np.array([[omega]])})
            rturn = type(turn)(**{name: one(getattr(turn, name)) if np.ndim(getattr(turn, name)) == 2
                                  else getattr(turn, name) for name in vars(turn)})
            rbody = type(body)(**{name: one(getattr(body, name)) for name in vars(body)})
            with np.errstate(all="ignore"):
                orbit = isolated_rows.solve_orbit(curve_r, rturn, wpar, rbody, speed=np.array([speed]), fixed_speed=True)
            if not orbit.converged[0]:
                continue
            slope = orbit.slope[0]
            row = np.zeros(ik.N_IROW)
            for col, arr in ((ik.I_MASS, body.mass), (ik.I_MD, body.md), (ik.I_MH, body.mh), (ik.I_MU, body.mu),
                             (ik.I_K, body.k), (ik.I_C, body.c)):
                row[col] = arr[r, 0]
            row[ik.I_HARMONICS] = n // 2
            mean_drag = lambda ripple: np.mean(curve_r(speed + ripple[None, :])[0])
            exact = mean_drag(orbit.v[0] - speed)
            w = np.zeros(n)
            idx = np.zeros(n, dtype=np.int64)
            k.turn_ripple(omega, slope, row, q_hat[r].real.copy(), q_hat[r].imag.copy(), tab, work, w)
            linear = mean_drag(w)
            row[ik.I_NONLINEAR] = 1
            k.nonlinear_ripple(speed, omega, row, q_hat[r].real.copy(), q_hat[r].imag.copy(), x, f[c], coef[c],
                               idx, w, nl)
            once = mean_drag(w)
            row[ik.I_NONLINEAR] = 60
            k.nonlinear_ripple(speed, omega, row, q_hat[r].real.copy(), q_hat[r].imag.copy(), x, f[c], coef[c],
                               idx, w, nl)
            scale = 1e-6 * (1.0 + np.abs(orbit.v[0] - speed).max())
            assert np.allclose(w, orbit.v[0] - speed, rtol=0, atol=scale), (n, r)
            compared += 1
            if abs(linear - exact) > 1e-6 * abs(exact):
                assert abs(once - exact) <= 0.5 * abs(linear - exact), (n, r, linear, once, exact)
                improved += 1
    assert compared >= 10 and improved >= 5


def close(a, b, scale):
    return np.all(np.abs(a - b) <= RTOL * scale)


def test_orbit_kernel_is_the_numpy_orbit(chunks):
    rows = 0
    for turn, par, body, curve in chunks:
        with np.errstate(all="ignore"):
            got = isolated_rows.solve_orbit(curve, turn, par, body)
            ref = isolated_numpy._solve_orbit(curve, turn, par, body)
        assert (got.converged == ref.converged).all()
        ok = ref.converged
        scale = 1.0 + np.abs(ref.v[ok]).max(axis=1)
        assert close(got.speed[ok], ref.speed[ok], scale), turn.n
        assert close(got.v[ok], ref.v[ok], scale[:, None]), turn.n
        assert close(got.slope[ok], ref.slope[ok], np.abs(ref.slope[ok])), turn.n
        rows += ok.sum()
    assert rows > 250


def test_fixed_speed_kernel_is_the_numpy_solve(chunks):
    # the window's solves: the mean speed held (off the orbit's), from the orbit's ripple
    for turn, par, body, curve in chunks:
        with np.errstate(all="ignore"):
            orbit = isolated_rows.solve_orbit(curve, turn, par, body)
            start = np.nan_to_num(orbit.v - orbit.speed[:, None])
            speed = 0.97 * orbit.speed
            got = isolated_rows.solve_orbit(curve, turn, par, body, speed=speed, fixed_speed=True, tol=1e-9,
                                        ripple=start)
            ref = isolated_numpy._solve_orbit(curve, turn, par, body, speed=speed, fixed_speed=True, tol=1e-9,
                                              ripple=start)
        ok = ref.converged & orbit.converged
        assert (got.converged[ok]).all() and ok.sum() > 0.8 * ok.size
        scale = 1.0 + np.abs(ref.v[ok]).max(axis=1)
        assert np.array_equal(got.speed[ok], speed[ok])
        assert close(got.v[ok], ref.v[ok], scale[:, None]), turn.n


def test_motion_kernel_is_the_numpy_motion(chunks):
    for turn, par, body, curve in chunks:
        with np.errstate(all="ignore"):
            orbit = isolated_rows.solve_orbit(curve, turn, par, body)
            ok = orbit.converged
            got = isolated_rows.bodies_motion(curve, turn, par, body, orbit.v, par.omega, level=2)
            ref = isolated_numpy._bodies_motion(curve, turn, par, body, orbit.v, par.omega)
        bearings = [isolated.iso.bearing_load_on_device(turn.theta + phase, ref["theta_dot"], ref["theta_ddot"],
                                                        ref["acc_d"], par.part_mass, par.r)
                    for phase in (0.0, par.delta)]
        for name in ("force", "x", "x_dot", "mount", "acc_h", "acc_d", "theta_dot", "theta_ddot", "torque",
                     "power_in", "v_d"):
            scale = np.abs(ref[name][ok]).max(axis=1, keepdims=True) + 1e-300
            assert close(got[name][ok], ref[name][ok], scale), (turn.n, name)
        for a, b in zip(got["bearings"], bearings):
            assert close(a[ok], b[ok], np.abs(b[ok]).max(axis=1, keepdims=True)), turn.n


def test_window_kernel_is_the_numpy_window(monkeypatch):
    from vibroopt.physics import metrics
    table = designs_from_table(load_config(BASE), read_designs(DESIGNS))
    d, m = table.take(slice(0, 300)), random_isolators(table.n, 13).take(slice(0, 300))
    got = isolated.evaluate(d, m)
    monkeypatch.setattr(isolated, "_window_metrics", isolated_numpy._window_metrics)
    ref = isolated.evaluate(d, m)
    assert (got["status"] == ref["status"]).all() and (ref["status"] == "ok").sum() > 100
    for name in metrics.STATE_METRICS:
        a, b = got[name].to_numpy(), ref[name].to_numpy()
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        ok = ~np.isnan(b)
        assert close(a[ok], b[ok], np.abs(b[ok])), name


def test_steady_state_kernel_is_the_numpy_formulation(monkeypatch):
    # the orbit, its kink step, the motion, state metrics and peaks in one pass over blocks of
    # every node count against the numpy steps per node count
    from vibroopt.physics import metrics
    from vibroopt.simulate.isolated_reference import ISOLATED_METRIC_NAMES
    table = designs_from_table(load_config(BASE), read_designs(DESIGNS))
    d, m = table.take(slice(0, 300)), random_isolators(table.n, 13).take(slice(0, 300))
    assert np.unique(isolated.node_count(d, m)).size == len(isolated.N_NODES)
    got = isolated.evaluate(d, m, transient=False)
    monkeypatch.setattr(isolated, "_steady_state", isolated_numpy._steady_state)
    ref = isolated.evaluate(d, m, transient=False)
    assert (got["status"] == ref["status"]).all() and (ref["status"] == "ok").all()
    # the mean input power is a small mean of a large swing: to that scale (as the rigid path's)
    swing = metrics.power_scale(d.rotor_mass, d.radius, d.speed) / 1e3
    p_in = np.abs(ref["steady_power_input_mean_kW"].to_numpy())
    # the orbits agree to RTOL of (1 m/s + |V|) (``test_orbit_kernel_is_the_numpy_orbit``):
    # speeds to that scale, the etas that go like the speed squared with it (as accuracy.errors)
    speed = np.abs(ref["steady_speed_mean_m_s"].to_numpy())
    near_rest = np.maximum(1.0, 1.0 / speed**2)
    for name in ISOLATED_METRIC_NAMES:
        a, b = got[name].to_numpy(), ref[name].to_numpy()
        if np.isnan(b).all():  # the run's
            continue
        scale = np.abs(b)
        if name == "steady_power_input_mean_kW":
            scale = scale + 1e-3 * swing  # RTOL x 1e-3: 1e-13 of the swing
        elif name == "steady_eta_input":
            scale = scale * (1.0 + 1e-3 * swing / p_in) * near_rest
        elif name.endswith("_m_s"):
            scale = 1.0 + scale
        elif name.endswith("eta_effective"):
            scale = scale * near_rest
        assert np.array_equal(np.isnan(a), np.isnan(b)), name  # (L10h: NaN where ISO 281 does not apply)
        ok = ~np.isnan(b)
        assert close(a[ok], b[ok], scale[ok]), name


def test_a_rows_numbers_do_not_depend_on_its_block():
    table = designs_from_table(load_config(BASE), read_designs(DESIGNS))
    d, m = table.take(slice(0, 120)), random_isolators(table.n, 13).take(slice(0, 120))
    whole = isolated.evaluate(d, m, chunk_size=120)
    parts = isolated.evaluate(d, m, chunk_size=7)
    assert (whole["status"] == parts["status"]).all()
    for name in whole.columns:
        if whole[name].dtype.kind == "f":
            assert np.array_equal(whole[name].to_numpy(), parts[name].to_numpy(), equal_nan=True), name
