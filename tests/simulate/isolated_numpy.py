"""The numpy formulation of the isolated fast path's periodic orbit: the yardstick of
``isolated_orbit_kernels``.

``isolated.py`` solves the orbit in compiled code, one design a loop pass; these are the
vectorised (N, n) numpy versions it replaced (``_solve_orbit`` with its transfer and ripple
update, ``_kink_step``, ``_bodies_motion``, ``_steady_metrics``, ``_metrics_of`` and, of them per node count,
``_steady_state``, ``_window_metrics``), kept for ``test_isolated_kernels.py``. The names are
isolated.py's kernels' steps (``_solve_orbit`` and ``_bodies_motion`` compiled are
isolated_rows.py's ``solve_orbit`` and ``bodies_motion``); they call isolated.py's helpers.
"""
from dataclasses import dataclass
from types import SimpleNamespace

import isolated_rows
import numpy as np

from vibroopt.physics import isolator as iso, loads, metrics
from vibroopt.physics.gears import gear_k
from vibroopt.simulate import _quadrature as quad
from vibroopt.simulate import isolated, steady
from vibroopt.simulate.isolated import (COARSE_TOL, MAX_ITER, N_COARSE, SLOW_CHECK, TOL, _Orbit)


def _drag(curve, v, rows=None):
    """(F_id(v), F_id'(v)) on (N, n) nodes by ``DragCurve.value_and_slope`` (numpy); ``rows``:
    the curves of v's rows, for a curve per design."""
    if curve.n_curves > 1 and rows is not None:
        curve = curve.take(rows)
    return curve.value_and_slope(v)


def _transfer(body, slope, iw):
    """(a, b): M_H-speed harmonics V = a Q + b R from those of q and the drag remainder R.

    Zero at the mean (n = 0, the mean speed is solved apart) and at the Nyquist harmonic.
    """
    return _Transfer.of(body, iw).at(slope)


@dataclass
class _Transfer:
    """The slope-free parts of ``_transfer``: a = num_a/(base + s g), b = num_b/(base + s g)."""

    num_a: np.ndarray
    num_b: np.ndarray
    base: np.ndarray
    g: np.ndarray

    @classmethod
    def of(cls, body, iw):
        iw = np.where(iw == 0, 1j, iw)
        md, mh, mass = body.md, body.mh, body.mass
        d = body.k + iw * iw * body.mu + iw * body.c
        return cls(-d + iw * iw * md * mh / mass, -d / iw - iw * md * md / mass, mass * d,
                   d / iw + iw * md * md / mass)

    def rows(self, index):
        return _Transfer(self.num_a[index], self.num_b[index], self.base[index], self.g[index])

    def at(self, slope):
        den = self.base + slope * self.g
        a, b = self.num_a / den, self.num_b / den
        a[:, 0] = b[:, 0] = 0.0  # the mean and the Nyquist harmonic
        a[:, -1] = b[:, -1] = 0.0
        return a, b




def _ripple_speed(curve, v, q_hat, transfer, n, rows=None):
    """One update of the ripple of y_H' (zero mean) from y_H' on the nodes (of the curves
    ``rows``); and <F>, <F'>."""
    force, slope = _drag(curve, v, rows)
    slope = np.mean(slope, axis=1)
    a, b = transfer.at(slope[:, None])
    r_hat = np.fft.rfft(force - slope[:, None] * v, axis=1)
    return np.fft.irfft(a * q_hat + b * r_hat, n=n, axis=1), np.mean(force, axis=1), slope


def _solve_orbit(curve, turn, par, body, speed=None, tol=TOL, fixed_speed=False, ripple=None):
    """The periodic orbit at constant omega_m: <F> = 0 jointly with the ripple.

    With ``fixed_speed`` the mean speed stays at ``speed`` (the ripple of a state that
    is not periodic: the window's ends in the transient). Without a start, a coarse solve
    on every k-th node (``N_COARSE`` a turn, to ``COARSE_TOL``) gives it.
    """
    n = turn.n
    nd = par.omega.shape[0]
    if speed is None and not fixed_speed and n > N_COARSE and n % N_COARSE == 0:
        coarse = _solve_orbit(curve, turn.every(n // N_COARSE), par, body, np.zeros(nd), COARSE_TOL,
                              ripple=-(par.omega * turn.q1[:, :: n // N_COARSE]) / body.mass)
        speed = np.where(np.isfinite(coarse.speed), coarse.speed, 0.0)
        ripple = quad.resample_periodic(np.nan_to_num(coarse.v - coarse.speed[:, None]), n)
    iw_all = _harmonics(n, par.omega)
    q_hat_all = np.fft.rfft(par.omega * turn.q1, axis=1)
    v_mean = np.zeros(nd) if speed is None else np.asarray(speed, dtype=float).copy()
    w_all = -(par.omega * turn.q1) / body.mass if ripple is None else np.array(ripple, dtype=float)
    w_all = w_all - np.mean(w_all, axis=1, keepdims=True)
    lo, hi = -w_all.max(axis=1), -w_all.min(axis=1)
    if not fixed_speed:
        v_mean = np.clip(v_mean, lo, hi)
    slope_all = np.full(nd, np.nan)
    converged = np.zeros(nd, dtype=bool)
    active = np.arange(nd)
    transfer_all = _Transfer.of(body, iw_all)
    transfer, q_hat = transfer_all, q_hat_all
    checkpoint = np.full(nd, np.inf)  # the step a row had SLOW_CHECK iterations ago
    it = 0
    for it in range(1, isolated.MAX_ITER_SLOW + 1):
        w, V = w_all[active], v_mean[active]
        w_new, mean, slope = _ripple_speed(curve, V[:, None] + w, q_hat, transfer, n, active)
        dw = np.max(np.abs(w_new - w), axis=1)
        if fixed_speed:
            v_new = V
        else:
            v_new, l, h = steady._bracketed_newton(V, mean, slope, lo[active], hi[active])
            lo[active] = np.maximum(l - dw, -w_new.max(axis=1))
            hi[active] = np.minimum(h + dw, -w_new.min(axis=1))
        scale = tol * (1.0 + np.abs(V))
        step = np.maximum(np.abs(v_new - V), dw)
        done = step <= scale
        w_all[active], v_mean[active], slope_all[active] = w_new, v_new, slope
        converged[active] = done
        keep = ~done
        if it % SLOW_CHECK == 0:
            # past MAX_ITER, only the rows still contracting go on (a resonant mount whose only
            # damping is the drag's converges slowly: ~0.9 a step)
            if it >= MAX_ITER:
                keep &= step < 0.5 * checkpoint[active]
            checkpoint[active] = step
        if not keep.any():
            break
        if not keep.all():  # the rows still iterating (a row's result does not depend on the others)
            active = active[keep]
            transfer = transfer_all.rows(active)
            q_hat = q_hat_all[active]
    return _Orbit(v_mean, v_mean[:, None] + w_all, slope_all, converged, it)


def _harmonics(n, omega):
    """i n w for the rfft harmonics 0..n/2 [rad/s], (N, n/2 + 1)."""
    return 1j * np.arange(n // 2 + 1)[None, :] * omega


def _stroke(body, iw, speed_hat, force_hat):
    """Stroke harmonics X = (i n w M_H V_H + F)/(k + i n w c) (the hull's momentum balance)."""
    x = (iw * body.mh * speed_hat + force_hat) / (body.k + iw * body.c)
    x[:, -1] = 0.0
    return x


def _bodies_motion(curve, turn, par, body, v, omega, alpha=0.0):
    """Drag, stroke, mount force, accelerations, torque and input power on periodic nodes."""
    n = turn.n
    iw = _harmonics(n, omega)
    force = _drag(curve, v)[0]
    v_hat = np.fft.rfft(v, axis=1)
    v_hat[:, 0] = 0.0
    f_hat = np.fft.rfft(force, axis=1)
    x_hat = _stroke(body, iw, v_hat, f_hat)
    x = np.fft.irfft(x_hat, n=n, axis=1)
    x_dot = np.fft.irfft(iw * x_hat, n=n, axis=1)
    mount = iso.mount_force(body.k, body.c, x, x_dot)
    q_rate = alpha * turn.q1 + omega * omega * turn.dq2
    acc_h = iso.isolated_hull_acceleration(mount, force, body.mh)
    acc_d = iso.device_acceleration(mount, q_rate, body.md)
    theta_dot = turn.rho * omega
    theta_ddot = turn.rho * alpha + turn.drho * omega * omega
    torque = loads.crank_torque(turn.theta, theta_ddot, acc_d, par.m, par.r, par.delta)
    return dict(v=v, force=force, x=x, x_dot=x_dot, mount=mount, acc_h=acc_h, acc_d=acc_d,
                theta_dot=theta_dot, theta_ddot=theta_ddot, torque=torque,
                power_in=loads.input_power(torque, theta_dot), v_d=v + x_dot)


def _window_metrics(curve, coef, par, body, kinks, design, drive, p_ab, r_ab, n, orbit):
    """The window state from P and dP/dt at t_a, t_b: the ripples at both ends' speeds.

    Time-uniform nodes from t_a, n a turn; y_H' = V(t) + ripple, V the cubic Hermite
    through the RK4 states, the ripple (solved at fixed V at each end, on the turn that
    starts at the window's phase, from the steady orbit's ripple shifted to that phase)
    interpolated linearly in time. Windows of whole turns at constant speed (the usual, in
    the hold); others are taken at the speed at t_a. (``coef``, the kernel's power form of the
    drag tables, is not read: the numpy formulation evaluates the tables itself.)
    """
    nd = design.n
    t_a, t_b = design.window_start, design.window_end
    (p_a, p_b), (r_a, r_b) = p_ab.T, r_ab.T
    th_a, om_a, _ = drive(t_a)
    omega = om_a[:, None]
    span = t_b - t_a
    cells = np.maximum(np.round(span * om_a / (2.0 * np.pi) * n), 3).astype(int)
    m = int(cells.max())
    idx = np.arange(m + 1)[None, :]
    frac = np.minimum(idx, cells[:, None]) / cells[:, None]
    t = t_a[:, None] + frac * span[:, None]
    wpar = steady._Params(**{**vars(par), "omega": omega})
    turn = steady._turn(wpar, n, offset=np.mod(th_a, 2.0 * np.pi))
    mass = body.mass
    rows = np.arange(nd)[:, None]
    j = np.minimum(idx, cells[:, None]) % n
    blend = {}
    # the steady ripple at the window's phase: a time shift, e^(i h theta_a) on harmonic h
    shift = np.exp(1j * np.arange(n // 2 + 1)[None, :] * np.mod(th_a, 2.0 * np.pi)[:, None])
    ripple = np.fft.irfft(np.fft.rfft(orbit.v - orbit.speed[:, None], axis=1) * shift, n=n, axis=1)
    for p_end, weight in ((p_a, 1.0 - frac), (p_b, frac)):
        orb = isolated_rows.solve_orbit(curve, turn, wpar, body, speed=p_end / mass[:, 0], fixed_speed=True, tol=1e-9,
                           ripple=np.where(np.isfinite(ripple), ripple, 0.0))
        mo = isolated_rows.bodies_motion(curve, turn, wpar, body, orb.v, omega)
        mo["ripple"] = orb.v - orb.speed[:, None]
        ripple = mo["ripple"]  # the start at t_b
        for key in ("ripple", "x_dot", "acc_h", "acc_d"):  # the last three have zero turn means
            blend[key] = blend.get(key, 0.0) + weight * mo[key][rows, j]
    hermite = (frac, p_a[:, None], p_b[:, None], (r_a * span)[:, None], (r_b * span)[:, None])
    accel_mean = quad.hermite_slope(*hermite) / (span[:, None] * mass)  # both bodies: dV/dt
    v = quad.hermite_value(*hermite) / mass + blend["ripple"]
    acc_d = blend["acc_d"] + accel_mean
    theta_ddot = turn.drho[rows, j] * omega * omega
    torque = loads.crank_torque(turn.theta[rows, j], theta_ddot, acc_d, par.m, par.r, par.delta)
    closed = dict(v=v, force=_drag(curve, v)[0], acc_h=blend["acc_h"] + accel_mean, v_d=v + blend["x_dot"],
                  power_in=loads.input_power(torque, turn.rho[rows, j] * omega),
                  u=idx * (2.0 * np.pi / n) * np.ones((nd, 1)), dt_du=np.broadcast_to(1.0 / omega, v.shape))
    return _metrics_of(curve, par, body, kinks, closed, t, _mean_over(v, cells), False, last=cells,
                       wrap=np.ones(nd, dtype=bool))


def _mean_over(v, cells):
    """Trapezoid mean of node samples v over the first cells intervals of each row."""
    rows = np.arange(v.shape[0])
    total = np.cumsum(0.5 * (v[:, 1:] + v[:, :-1]), axis=1)
    return total[rows, cells - 1] / cells


def _steady_metrics(curve, turn, par, body, kinks, orbit, design, isolator):
    omega = par.omega
    n = turn.n
    mo = _bodies_motion(curve, turn, par, body, orbit.v, omega)
    c = quad.closed
    t = turn.theta_m / omega
    closed = {key: c(val) for key, val in mo.items()}
    closed["u"] = c(np.broadcast_to(turn.u, t.shape).copy())
    closed["u"][:, -1] += 2.0 * np.pi
    closed["dt_du"] = np.broadcast_to(1.0 / omega, closed["v"].shape)
    t_closed = np.concatenate([t, t[:, :1] + 2.0 * np.pi / omega], axis=1)
    closed["acc_h"] = c(mo["acc_h"])
    out = _metrics_of(curve, par, body, kinks, closed, t_closed, orbit.speed, True, metrics.STEADY)

    # loads and ranges over the period; the bearings ride on the device
    h = np.full((design.n, n), 2.0 * np.pi / n)
    bearings = [iso.bearing_load_on_device(turn.theta + phase, mo["theta_dot"], mo["theta_ddot"], mo["acc_d"],
                                           par.part_mass, par.r) for phase in (0.0, par.delta)]
    peak = np.maximum(*(quad.periodic_peak(b) for b in bearings))
    # ISO 281 weights the load by the bearing's revolutions: on time-uniform nodes, by theta_v'
    exponent = design.bearing_life_exponent
    equivalent = np.maximum(*(loads.equivalent_dynamic_load(b, mo["theta_dot"], exponent[:, None])
                              for b in bearings))
    safety = loads.static_safety(design.static_load_rating, peak)
    lo, hi = curve.velocity_range
    dv = closed["acc_h"] / omega
    outside = (quad.positive_fraction(closed["v"] - hi, dv, t_closed, closed["dt_du"], h)
               + quad.positive_fraction(lo - closed["v"], -dv, t_closed, closed["dt_du"], h))
    motor = loads.motor_torque(mo["torque"], turn.rho)
    dissipation = np.mean(iso.mount_dissipation(body.c, mo["x_dot"]), axis=1)
    wn = isolator.natural_frequency(design)
    out.update({
        "hull_accel_peak_m_s2": quad.periodic_peak(np.abs(mo["acc_h"])),
        "hull_speed_min_m_s": -quad.periodic_peak_hermite(-mo["v"], -mo["acc_h"] / omega, h[:, 0]),
        "hull_speed_max_m_s": quad.periodic_peak_hermite(mo["v"], mo["acc_h"] / omega, h[:, 0]),
        "time_outside_data_frac": outside,
        "crank_speed_peak_rpm": design.speed / gear_k(design.eccentricity) * metrics.RPM,
        "motor_torque_peak_Nm": _trigonometric_peak(motor),
        "bearing_load_peak_N": peak,
        "bearing_load_mean_N": np.maximum(*(np.mean(b, axis=1) for b in bearings)),
        "bearing_load_equivalent_N": equivalent,
        "bearing_static_safety": safety,
        "bearing_life_L10h": loads.bearing_life_hours(design.dynamic_load_rating, equivalent,
                                                      design.speed * metrics.RPM, exponent, safety),
        "mount_force_peak_N": quad.periodic_peak(np.abs(mo["mount"])),
        "stroke_amplitude_m": 0.5 * (quad.periodic_peak(mo["x"]) + quad.periodic_peak(-mo["x"])),
        "mount_dissipation_kW": dissipation / 1e3,
        "mount_dissipation_share": dissipation / (out[metrics.STEADY + "power_mean_kW"] * 1e3),
        isolated.ETA_INPUT: metrics.eta_effective(curve(orbit.speed), orbit.speed,
                                         out[metrics.STEADY + "power_input_mean_kW"] * 1e3),
        "mount_natural_frequency_Hz": wn / (2.0 * np.pi),
        "mount_frequency_ratio": iso.frequency_ratio(design.speed, wn),
        "mount_damping_ratio": iso.damping_ratio(isolator.stiffness, isolator.damping,
                                                 isolator.reduced_mass(design)),
    })
    return out


def _trigonometric_peak(s):
    """max |s(t)| of the trigonometric interpolant of periodic samples s (N, n): Newton steps on
    s' from the largest and the smallest node, each at most half a node, while s'' < 0
    (``isolated_orbit_kernels.trigonometric_extremum``)."""
    nd, n = s.shape
    spectrum = np.fft.rfft(s, axis=1)
    h = np.arange(n // 2 + 1)
    weight = np.where((h > 0) & (h < n // 2), 2.0, 1.0) / n
    best = np.full(nd, -np.inf)
    for start, sign in ((np.argmax(s, axis=1), 1.0), (np.argmin(s, axis=1), -1.0)):
        t = 2.0 * np.pi * start / n
        going = np.ones(nd, dtype=bool)
        for _ in range(8):
            e = np.exp(1j * h * t[:, None]) * spectrum * weight
            p, d1, d2 = (sign * np.sum(x, axis=1).real for x in (e, 1j * h * e, -(h ** 2) * e))
            best = np.where(going, np.maximum(best, p), best)
            going &= d2 < 0.0
            step = np.clip(-d1 / np.where(going, d2, -1.0), -np.pi / n, np.pi / n)
            t = np.where(going, t + step, t)
            going &= np.abs(step) >= 1e-9 * np.pi / n
    return best


def _kink_step(curve, turn, par, body, kinks, orbit):
    """One Newton step on the kink-corrected <F> (the drag table's nodes, its v|v| ends), in
    place; y_H'' the derivative of the ripple's harmonics (the mean and the Nyquist term out)."""
    n = turn.n
    spectrum = np.fft.rfft(orbit.v, axis=1) * _harmonics(n, par.omega)
    spectrum[:, 0] = spectrum[:, -1] = 0.0
    acc_h = np.fft.irfft(spectrum, n=n, axis=1)
    c = quad.closed
    h = np.full(orbit.v.shape, 2.0 * np.pi / turn.n)
    cross = quad.Crossings(c(orbit.v), c(acc_h / par.omega), h, kinks.knots)
    err = cross.kink_error(c(turn.weight / h), kinks.force1, kinks.force2).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        step = np.where(np.isfinite(err / orbit.slope), err / orbit.slope, 0.0)
    orbit.speed += step
    orbit.v += step[:, None]


def _steady_state(curve, turn, par, body, kinks, design, isolator):
    """``isolated._steady_state`` per node count: ``_solve_orbit``, ``_kink_step``, ``_steady_metrics``."""
    nd = design.n
    speed, slope, v = np.empty(nd), np.empty(nd), np.empty(turn.fields.shape[1])
    converged = np.zeros(nd, dtype=bool)
    out = {}
    for g, rows in turn.runs():
        one = lambda obj: steady._rows_of(obj, rows, nd)
        part = design.take(rows)
        uniform = turn.uniform(g, rows)
        orbit = _solve_orbit(part.drag, uniform, one(par), one(body))
        _kink_step(part.drag, uniform, one(par), one(body), steady._kinks_rows(kinks, rows, nd), orbit)
        values = _steady_metrics(part.drag, uniform, one(par), one(body), steady._kinks_rows(kinks, rows, nd), orbit,
                                 part, isolator.take(rows))
        for name, val in values.items():
            out.setdefault(name, np.full(nd, np.nan))[rows] = val
        speed[rows], slope[rows], converged[rows] = orbit.speed, orbit.slope, orbit.converged
        turn.rows_of(v, g, rows)[...] = orbit.v
    return _Orbit(speed, v, slope, converged, 0), out


def _metrics_of(curve, par, body, kinks, m, t, speed_mean, periodic, prefix="", last=None, wrap=True):
    """STATE_METRICS from closed node arrays m (dict of (N, m + 1)) over [t_0, t_last] (the
    integrals ``steady_turn_rows`` and ``window_state_rows`` take with ``orbit_kernels.state_row``).

    ``steady._state_metrics`` with the hull's M_H; P_av's kinetic term gets the device's too.
    The input power has no kink (it does not involve F): its kink correction is off.
    """
    h = np.diff(m["u"], axis=1)
    d = m["dt_du"]
    mot = steady._Motion(m["v"], m["acc_h"], m["force"], m["power_in"], np.zeros_like(m["v"]),
                         t, d, h, last, wrap)
    out = steady._state_metrics(curve, SimpleNamespace(inertia=body.mh), kinks, mot, speed_mean, periodic, prefix)
    if not periodic:
        rows = np.arange(t.shape[0])
        end = last if last is not None else np.full(t.shape[0], t.shape[1] - 1)
        span = t[rows, end] - t[:, 0]
        extra = 0.5 * body.md[:, 0] * (m["v_d"][rows, end] ** 2 - m["v_d"][:, 0] ** 2) / span
        p_mean = out[prefix + "power_mean_kW"] * 1e3 + extra
        p_fwd = out[prefix + "power_forward_kW"] * 1e3
        out[prefix + "power_mean_kW"] = p_mean / 1e3
        out[prefix + "eta_paper"] = metrics.eta_paper(p_fwd, p_mean)
        out[prefix + "eta_effective"] = metrics.eta_effective(curve(speed_mean), speed_mean, p_mean)
    return out
