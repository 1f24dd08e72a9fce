"""The numpy formulation of the fast path's steady state: the yardstick of ``orbit_kernels``.

``steady.py`` runs the periodic orbit, the node kinematics and the metrics of a sampled
motion in compiled code, one design a loop pass; these are the vectorised (N, n) numpy
versions they replaced, kept for the tests that check the kernels against them
(``test_orbit_kernels.py``, ``test_window_kernel.py``). The names are steady.py's; they call its helpers.
"""
import numpy as np

from vibroopt.physics import loads, metrics
from vibroopt.physics.gears import crank_kinematics, gear_k
from vibroopt.physics.motion import hull_acceleration, hull_velocity, relative_momentum, relative_momentum_rate
from vibroopt.simulate import _quadrature as quad
from vibroopt.simulate.steady import (COARSE_TOL, MAX_ITER, N_COARSE, TOL, _Motion, _Orbit, _RPM, _Turn,
                                      _bracketed_newton, _ripple, _rows_of)


def _motion(curve, par, nodes, hull_speed, omega, alpha, t, dt_du, h, last=None, wrap=True):
    """Drag, hull acceleration, torque and input power at the nodes (see ``_Turn``)."""
    force = curve(hull_speed)
    theta_dot = nodes.rho * omega
    theta_ddot = nodes.rho * alpha + nodes.drho * omega * omega
    q_rate = alpha * nodes.q1 + omega * omega * nodes.dq2
    accel = hull_acceleration(force, q_rate, par.inertia)
    torque = loads.crank_torque(nodes.theta, theta_ddot, accel, par.m, par.r, par.delta)
    mot = _Motion(hull_speed, accel, force, loads.input_power(torque, theta_dot),
                  omega * nodes.q1, t, dt_du, h, last, wrap)
    return mot, dict(theta_dot=theta_dot, theta_ddot=theta_ddot, torque=torque)


def _turn(par, n, offset=None):
    """Phase nodes u_j = offset + 2 pi j/n (offset per design, default 0) and their kinematics."""
    u = quad.turn_nodes(n)[None, :]
    if offset is not None:
        u = offset[:, None] + u
    theta_m = quad.drive_angle(u, par.e_node)
    dthm = quad.drive_angle_rate(u, par.e_node)
    theta_m, dthm = np.broadcast_arrays(theta_m, dthm)
    theta, rho, drho = crank_kinematics(theta_m, 1.0, 0.0, par.e, par.psi)
    q1 = relative_momentum(theta, rho, par.m, par.r, par.delta)
    dq2 = relative_momentum_rate(theta, rho, drho, par.m, par.r, par.delta)
    weight = dthm / dthm.sum(axis=1, keepdims=True)
    return _Turn(u, theta_m, np.array(dthm), weight, theta, rho, drho, q1, dq2)



def _mean_drag_error(y, force, alpha, omega, turn, inertia, kinks):
    """Kink error of the node rule's <F> for y' on the turn's nodes, (N,)."""
    accel = hull_acceleration(force, alpha * turn.q1 + omega * omega * turn.dq2, inertia)
    with np.errstate(divide="ignore", invalid="ignore"):
        dv = np.where(omega > 0, accel * turn.dthm / omega, 0.0)
    c = quad.closed
    h = np.full(y.shape, 2.0 * np.pi / turn.n)
    cross = quad.Crossings(c(y), c(dv), h, kinks.knots)
    return cross.kink_error(c(turn.weight / h), kinks.force1, kinks.force2, kinks.force3).sum(axis=1)


# ----------------------------------------------------------------------------------------
# periodic orbit


def _solve_orbit(curve, turn, par, kinks=None, speed0=None, ripple0=None, tol=None):
    """Converged periodic orbit at constant omega_m: <F(y')> = 0 jointly with p~.

    A coarse solve on every k-th node gives the start; then safeguarded Newton steps in V
    (bracket [-max w, -min w] with w = (p~ - q)/M_h: there every y' has one sign, so <F>
    changes sign inside for any drag curve) interleaved with p~ updates, on the rows not
    yet converged; finally one Newton step on the kink-corrected <F>.
    """
    omega, inertia = par.omega, par.inertia
    n = turn.n
    nd = omega.shape[0]
    tol = TOL if tol is None else tol
    if speed0 is None and n > N_COARSE and n % N_COARSE == 0:
        coarse = _solve_orbit(curve, turn.every(n // N_COARSE), par, None, np.zeros(nd),
                              np.zeros((nd, N_COARSE)), tol=COARSE_TOL)
        speed0 = coarse.speed
        ripple0 = quad.resample_periodic(coarse.ripple, n)
    if speed0 is None:
        speed0 = np.zeros(nd)
        ripple0 = np.zeros_like(turn.q1)
    q_all = omega * turn.q1
    pt_all = ripple0.copy()
    w = (pt_all - q_all) / inertia
    lo, hi = -w.max(axis=1), -w.min(axis=1)
    v_all = np.clip(speed0.astype(float), lo, hi)
    y_all = v_all[:, None] + w
    force_all = np.zeros_like(w)
    slope_all = np.full(nd, np.nan)
    converged = np.zeros(nd, dtype=bool)

    # rows iterate until their own convergence and are then frozen (a row's result does
    # not depend on its chunk); once most are, the others go on alone
    active = np.arange(nd)
    sub, cv, q, om, mh = turn, curve, q_all, omega, inertia
    v, pt = v_all.copy(), pt_all.copy()
    frozen = np.zeros(nd, dtype=bool)
    it = 0
    for it in range(1, MAX_ITER + 1):
        w = (pt - q) / mh
        y = v[:, None] + w
        force = cv(y)
        mean = np.sum(sub.weight * force, axis=1)
        slope = np.sum(sub.weight * cv.slope(y), axis=1)
        v_new, lo, hi = _bracketed_newton(v, mean, slope, lo, hi)
        pt_new = _ripple(force, mean, sub, om)
        dpt = np.max(np.abs(pt_new - pt), axis=1) / mh[:, 0]
        done = (np.abs(v_new - v) <= tol * (1.0 + np.abs(v))) & (dpt <= tol * (1.0 + np.abs(v)))
        # a p~ update moves every y' by at most dpt: widen the bracket by as much
        w_new = (pt_new - q) / mh
        lo = np.maximum(lo - dpt, -w_new.max(axis=1))
        hi = np.minimum(hi + dpt, -w_new.min(axis=1))
        # record the rows not frozen before: the update and the last evaluation (the kink
        # step below uses it)
        live = ~frozen
        rec = active[live]
        y_all[rec], force_all[rec], slope_all[rec] = y[live], force[live], slope[live]
        v_all[rec], pt_all[rec] = v_new[live], pt_new[live]
        converged[rec] = done[live]
        frozen = frozen | done
        if frozen.all():
            break
        v, pt = v_new, pt_new
        if frozen.mean() <= 0.5 or active.size < 64:
            continue
        keep = ~frozen
        active = active[keep]
        sub = _rows_of(turn, active, nd)
        cv = curve.take(active) if curve.n_curves > 1 else curve
        q, om, mh = q_all[active], omega[active], inertia[active]
        v, pt, lo, hi, frozen = v[keep], pt[keep], lo[keep], hi[keep], frozen[keep]
    v = v_all
    if kinks is not None:
        # each row's last evaluation differs from its solution by < tol: its kink error
        err = _mean_drag_error(y_all, force_all, 0.0, omega, turn, inertia, kinks)
        with np.errstate(divide="ignore", invalid="ignore"):
            v = v + err / slope_all
    lo_v, hi_v = curve.velocity_range
    outside = (y_all.min(axis=1) < lo_v) | (y_all.max(axis=1) > hi_v)
    return _Orbit(v, pt_all, converged, slope_all, it, outside)


# ----------------------------------------------------------------------------------------
# metrics of a sampled motion (a closed turn or a window)


def _state_metrics(curve, par, kinks, mot, speed_mean, periodic, prefix=""):
    """``steady._state_metrics`` on (N, m + 1) arrays (its docstring says what is integrated how)."""
    h, d, v, dv = mot.h, mot.dt_du, mot.v, mot.dv
    rows = np.arange(v.shape[0])
    last = mot.last if mot.last is not None else np.full(v.shape[0], v.shape[1] - 1)
    span = mot.t[rows, last] - mot.t[:, 0]
    wrap = np.broadcast_to(np.asarray(mot.wrap, dtype=bool), (v.shape[0],))

    def integral(f, error):
        # whole turns: the trapezoidal rule (periodic, or nearly so on a window); else with
        # the Gregory end terms of the local cubics
        total = np.sum(0.5 * (f[:, :-1] + f[:, 1:]) * h - error, axis=1)
        if not wrap.all():
            cells = quad.cell_integrals(f, h, np.zeros(h.shape), np.ones(h.shape), wrap, mot.last)
            total = np.where(wrap, total, np.sum(cells - error, axis=1))
        return total

    inertia = par.inertia[:, 0]
    drag_power = mot.force * v * d
    cross = quad.Crossings(v, dv, h, kinks.knots)
    e_drag = integral(drag_power, cross.kink_error(d, kinks.power1, kinks.power2, kinks.power3))
    e_in = integral(mot.power_in * d, cross.kink_error(-mot.q * d / par.inertia, kinks.force1, kinks.force2,
                                                       kinks.force3))
    kinetic = 0.5 * inertia * (v[rows, last] ** 2 - v[:, 0] ** 2)
    p_mean = (kinetic + e_drag) / span
    p_in = e_in / span
    p_fwd, _ = quad.forward_power(v, dv, drag_power, mot.t, d, h,
                                  cross.kink_error(d, kinks.forward1, kinks.forward2, kinks.forward3),
                                  periodic, mot.last, curve)
    drag_at_mean = curve(speed_mean)
    return {
        prefix + "speed_mean_m_s": speed_mean,
        prefix + "power_mean_kW": p_mean / 1e3,
        prefix + "power_input_mean_kW": p_in / 1e3,
        prefix + "power_forward_kW": p_fwd / 1e3,
        prefix + "eta_paper": metrics.eta_paper(p_fwd, p_mean),
        prefix + "eta_effective": metrics.eta_effective(drag_at_mean, speed_mean, p_mean),
    }


def _steady_metrics(curve, turn, par, kinks, orbit, design):
    """``steady_`` state metrics and the loads over the converged period."""
    omega = par.omega
    n = turn.n
    q = omega * turn.q1
    v = hull_velocity(par.inertia * orbit.speed[:, None] + orbit.ripple, q, par.inertia)
    h = np.full((design.n, n), 2.0 * np.pi / n)
    t = turn.theta_m / omega
    mot, kin = _motion(curve, par, turn, v, omega, 0.0, t, turn.dthm / omega, h)
    c = quad.closed
    t_closed = np.concatenate([t, t[:, :1] + 2.0 * np.pi / omega], axis=1)  # one period on
    closed = _Motion(c(mot.v), c(mot.accel), c(mot.force), c(mot.power_in), c(mot.q), t_closed,
                     c(mot.dt_du), h)
    speed_mean = np.sum(turn.weight * v, axis=1)
    out = _state_metrics(curve, par, kinks, closed, speed_mean, periodic=True, prefix=metrics.STEADY)

    # loads and ranges over the period
    bearing = loads.bearing_load(kin["theta_dot"], kin["theta_ddot"], par.part_mass, par.r)
    peak = quad.periodic_peak(bearing)
    exponent = design.bearing_life_exponent
    # ISO 281 weights the load by the bearing's revolutions: d theta_v = rho d theta_m
    equivalent = loads.equivalent_dynamic_load(bearing, turn.rho * turn.dthm, exponent[:, None])
    safety = loads.static_safety(design.static_load_rating, peak)
    lo, hi = curve.velocity_range
    dv = closed.dv
    outside = (quad.positive_fraction(closed.v - hi, dv, closed.t, closed.dt_du, h)
               + quad.positive_fraction(lo - closed.v, -dv, closed.t, closed.dt_du, h))
    motor = loads.motor_torque(kin["torque"], turn.rho)
    out.update({
        "hull_accel_peak_m_s2": quad.periodic_peak(np.abs(mot.accel)),
        "hull_speed_min_m_s": -quad.periodic_peak_hermite(-v, -mot.dv, h[:, 0]),
        "hull_speed_max_m_s": quad.periodic_peak_hermite(v, mot.dv, h[:, 0]),
        "time_outside_data_frac": outside,
        "crank_speed_peak_rpm": design.speed / gear_k(design.eccentricity) * _RPM,
        "motor_torque_peak_Nm": quad.periodic_peak(np.abs(motor)),
        "bearing_load_peak_N": peak,
        "bearing_load_mean_N": np.sum(turn.weight * bearing, axis=1),
        "bearing_load_equivalent_N": equivalent,
        "bearing_static_safety": safety,
        "bearing_life_L10h": loads.bearing_life_hours(design.dynamic_load_rating, equivalent,
                                                      design.speed * _RPM, exponent, safety),
    })
    return out


# ----------------------------------------------------------------------------------------
# transient: the turn-averaged momentum equation along the drive profile

