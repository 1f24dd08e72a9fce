"""One period of the converged periodic state of N designs, sampled in the crank angle.

At constant drive speed omega_m the hull's momentum equation (paper Eq. 1 in momentum
form, ``physics.motion``) is integrated over one crank turn in the driven-gear angle
theta_v, where the crank's dwell and spike are evenly resolved: dt/dtheta_v = 1/(rho
omega_m). The periodic orbit p(2 pi) = p(0) is found by Newton's method on the start
momentum, with the variational equation for the derivative (the shooting of the
reference integrator, vectorised over the designs, classical RK4 on a fixed grid).
"""
from __future__ import annotations

import numpy as np

from ..physics.gears import crank_angle, gear_ratio, gear_ratio_derivative
from ..physics.loads import paper_power
from ..physics.metrics import RPM
from ..physics.motion import hull_acceleration, hull_velocity, relative_momentum, relative_momentum_rate

#: RK4 steps per crank turn (uniform in theta_v): the period within ~2e-6 of the reference
#: integrator's (720: 5e-7), far below the page's quantisation (1/4000 of a series' range)
STEPS = 360
#: Newton iterations on the start momentum, at most
MAX_NEWTON = 8
#: convergence: |p(T) - p(0)|/M_h relative to 1 + |p(0)|/M_h [-]
TOL = 1e-9


def drive_angle_of_crank(theta_v, eccentricity):
    """theta_m(theta_v) [rad]: the inverse gear law.

    The law of ``gears.crank_angle`` is tan(theta_v/2) = k tan(theta_m/2), k = (1 - e)/(1 + e);
    its inverse is the same law with 1/k, i.e. with -e.
    """
    return crank_angle(theta_v, -np.asarray(eccentricity))


def steady_period(design, speed_guess, samples=360, steps=STEPS):
    """The converged periodic state of each design over one crank turn.

    Parameters
    ----------
    design : vibroopt.simulate.design.Design
        N designs (SI).
    speed_guess : array_like (N,)
        A start for the mean hull speed [m/s] (e.g. the table's ``steady_speed_mean_m_s``).
    samples : int
        Output samples per turn, uniform in the crank angle (``steps`` a multiple of it).

    Returns
    -------
    dict of arrays: ``crank_angle_deg`` (samples + 1,) from 0 to 360 (theta = theta_v + psi,
    the period starts at theta = 0), and (N, samples + 1) ``hull_speed_m_s``,
    ``drag_force_kN``, ``power_paper_kW`` (P_av, Eq. 3 times omega_m),
    ``crank_speed_rpm``; (N,) ``speed_mean_m_s`` and ``power_mean_kW`` (time means over
    the turn), ``converged`` (bool), ``residual_m_s`` (|p(T) - p(0)|/M_h).
    """
    n = design.n
    col = lambda a: np.asarray(a, dtype=float)[:, None]
    m, r, delta = col(design.rotor_mass), col(design.radius), col(design.phase_delta)
    e, psi, omega, inertia = col(design.eccentricity), col(design.gear_phase), col(design.speed), col(design.hull_inertia)
    curve = design.drag
    # half-step grid in theta_v, starting where the crank angle theta = theta_v + psi is 0
    h = 2.0 * np.pi / steps
    tv = -psi + 0.5 * h * np.arange(2 * steps + 1)[None, :]
    tm = drive_angle_of_crank(tv, e)
    rho = gear_ratio(tm, e)
    crank = tv + psi
    q = relative_momentum(crank, rho * omega, m, r, delta)
    dt = 1.0 / (rho * omega)  # dt/dtheta_v [s/rad]
    inv_m = 1.0 / inertia[:, 0]

    def orbit(p0, rows):
        """p on the nodes over one turn from p0 of the designs ``rows``, by RK4 (len(rows), steps + 1)."""
        c = curve if curve.n_curves == 1 else curve.take(rows)
        q_r, dt_r, m_r = q[rows], dt[rows], inertia[rows, 0]
        rate = lambda p, k: -c(hull_velocity(p, q_r[:, k], m_r)[:, None])[:, 0] * dt_r[:, k]
        p = np.empty((rows.size, steps + 1))
        p[:, 0] = p0
        for s in range(steps):
            k = 2 * s
            a1 = rate(p[:, s], k)
            a2 = rate(p[:, s] + 0.5 * h * a1, k + 1)
            a3 = rate(p[:, s] + 0.5 * h * a2, k + 1)
            a4 = rate(p[:, s] + h * a3, k + 2)
            p[:, s + 1] = p[:, s] + h * (a1 + 2 * a2 + 2 * a3 + a4) / 6.0
        return p

    # start: y' = V + (<q> - q)/M_h, so p0 = M_h V + <q> (the ripple neglected); then Newton
    # on g(p0) = p(2 pi) - p0 with g' = -int F'(y') dt/M_h (the variational equation to first
    # order in the turn over the hull's time constant, whose error only slows convergence);
    # each iteration integrates only the designs not yet converged
    nodes = slice(0, None, 2)
    dt_n = dt[:, nodes]
    period = np.sum(0.5 * (dt_n[:, 1:] + dt_n[:, :-1]) * h, axis=1)
    trap = lambda f, rows=slice(None): np.sum(0.5 * (f[:, 1:] * dt_n[rows, 1:] + f[:, :-1] * dt_n[rows, :-1]) * h,
                                              axis=1)
    p0 = inertia[:, 0] * np.nan_to_num(np.asarray(speed_guess, dtype=float)) + trap(q[:, nodes]) / period
    converged = np.zeros(n, dtype=bool)
    p = np.empty((n, steps + 1))
    gap = np.zeros(n)
    active = np.arange(n)
    with np.errstate(all="ignore"):
        for _ in range(MAX_NEWTON):
            p[active] = orbit(p0[active], active)
            gap[active] = p[active, -1] - p0[active]
            converged[active] = np.abs(gap[active]) * inv_m[active] <= TOL * (1.0 + np.abs(p0[active]) * inv_m[active])
            active = active[~converged[active]]
            if active.size == 0:
                break
            c = curve if curve.n_curves == 1 else curve.take(active)
            slope = -trap(c.slope(hull_velocity(p[active], q[active][:, nodes], inertia[active])), active) * inv_m[active]
            p0[active] = p0[active] - gap[active] / slope
    qn, rho_n, tm_n, crank_n = q[:, nodes], rho[:, nodes], tm[:, nodes], crank[:, nodes]
    v = hull_velocity(p, qn, inertia)
    force = curve(v)
    theta_dot = rho_n * omega
    theta_ddot = gear_ratio_derivative(tm_n, e) * omega * omega
    accel = hull_acceleration(force, relative_momentum_rate(crank_n, theta_dot, theta_ddot, m, r, delta), inertia)
    power = paper_power(v, accel, force, inertia)
    mean = lambda f: trap(f) / period  # time means over the turn
    every = steps // samples
    pick = slice(0, None, every)
    return {
        "crank_angle_deg": np.degrees(crank_n[0, pick] - crank_n[0, 0]),
        "hull_speed_m_s": v[:, pick],
        "drag_force_kN": force[:, pick] / 1e3,
        "power_paper_kW": power[:, pick] / 1e3,
        "crank_speed_rpm": theta_dot[:, pick] * RPM,
        "speed_mean_m_s": mean(v),
        "power_mean_kW": mean(power) / 1e3,
        "converged": converged & np.all(np.isfinite(v), axis=1),
        "residual_m_s": np.abs(gap) * inv_m,
    }





def reference_period(design, speed_guess, samples=360, engine="compiled"):
    """The same period of one design (N = 1) by the reference integrator's shooting.

    At the reference's tolerances (``simulate.reference``) on its ``engine`` ("compiled",
    a fraction of a second a design once the kernels are loaded, or "dop853", the
    yardstick). Returns the dict of ``steady_period`` for one design (arrays of shape
    (samples + 1,)).
    """
    from ..simulate import reference as ref

    model = ref._Model(design)
    integrator = ref.make_engine(model, engine)
    u0 = ref._periodic_momentum(model, float(speed_guess), integrator)
    sol = ref._dense(model, 0.0, model.period, [u0, 0.0, 0.0], steady=True, engine=integrator)
    theta = np.linspace(0.0, 2.0 * np.pi, samples + 1)
    tm = drive_angle_of_crank(theta - model.psi, model.e)
    t = np.mod(tm / model.omega, model.period)
    s = sol(t)
    fr = model.frame(t, s[0], s[1], steady=True, full=True)
    return {
        "crank_angle_deg": np.degrees(theta),
        "hull_speed_m_s": fr["hull_speed_m_s"].to_numpy(),
        "drag_force_kN": fr["drag_force_N"].to_numpy() / 1e3,
        "power_paper_kW": fr["power_paper_W"].to_numpy() / 1e3,
        "crank_speed_rpm": fr["crank_speed_rad_s"].to_numpy() * RPM,
    }


__all__ = ["steady_period", "reference_period", "drive_angle_of_crank", "STEPS"]
