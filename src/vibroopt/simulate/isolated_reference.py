"""Time-domain reference of the drive on isolators (docs/isolator.md): one design, the whole run.

As ``reference.py`` for the rigid model, on its ``Dop853Engine`` (scipy's DOP853, tolerance
1e-10, step capped at a fraction of the crank period; the compiled engine is the rigid
model's only), with the two-body states

    u_D = p_D/M, u_H = p_H/M [m/s], xi = x s_x [m/s], y_H [m],
    p_D = M_D y_D' + q, p_H = M_H y_H', M = M_D + M_H, s_x = max(omega_m, omega_n),

plus the drag work, the exact input work M_v theta' (Eq. 2 on the device's acceleration)
and the mount's dissipated work, all over M. The run gives ``distance_m`` and the window
state (resonances passed on the ramps included); the converged periodic state at constant
omega_m is found by Newton shooting on (u_D, u_H, xi) at theta_m = 0 (y_H drops out), the
Jacobian by finite differences (the map is linear but for the drag).
"""
from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from ..physics import isolator as iso
from ..physics import loads, metrics
from ..physics._xp import SCALAR
from ..physics.drive import drive_motion
from ..physics.gears import crank_kinematics, gear_ratio
from ..physics.motion import relative_momentum, relative_momentum_rate
from .design import Design
from .isolated_design import Isolator
from .reference import Dop853Engine
from .reference import _integrate_run, _Model as _RigidModel, _result, _state_at, motion_metrics, power_metrics

#: metrics of the isolated model beyond ``metrics.METRIC_NAMES`` (steady periodic state)
ISOLATOR_METRICS = (
    "mount_force_peak_N",
    "stroke_amplitude_m",
    "mount_dissipation_kW",
    "mount_dissipation_share",
    "mount_natural_frequency_Hz",
    "mount_frequency_ratio",
    "mount_damping_ratio",
    "steady_eta_input",
)
#: towing power at the mean speed over the exact input power (mount losses included): eta_E
#: with P_in for P_mav; in the rigid model the two are equal over a period
ETA_INPUT = "steady_eta_input"
ISOLATED_METRIC_NAMES = metrics.METRIC_NAMES + ISOLATOR_METRICS

_N_STATES = 4       # u_D, u_H, xi, y_H
_WORK = slice(4, 7)  # drag work, input work, dissipated work (over M)


class _Model(_RigidModel):
    """One isolated design's right-hand side and its vectorised post-processing.

    The rigid model's design fields, drive and step cap, with the mount; its ``rhs`` carries
    the 4 states and the 3 works (``rhs_work`` is the same), so the reference's
    ``Dop853Engine`` integrates it.
    """

    n_states = _N_STATES + 3  # the run integrates the works too
    n_work = 3

    def __init__(self, design: Design, isolator: Isolator):
        super().__init__(design)
        iso_row = isolator.broadcast(design.n).row(0)
        self.k, self.c = float(iso_row.stiffness[0]), float(iso_row.damping[0])
        self.m_dev = float(iso_row.device_mass[0])
        self.md = float(iso_row.device_inertia(design)[0])
        self.mh = float(iso_row.hull_inertia(design)[0])
        self.mass = self.md + self.mh
        self.mu = iso.reduced_mass(self.md, self.mh)
        valid = self.k > 0 and self.mu > 0
        self.omega_n = iso.natural_frequency(self.k, self.mu, SCALAR) if valid else math.nan
        self.xs = max(self.omega, self.omega_n)

    def rhs(self, steady):
        """The 4 states and the 3 works."""
        m, r, delta, e, psi = self.m, self.r, self.delta, self.e, self.psi
        k, c, md, mh, mass, xs, drag, drive = (self.k, self.c, self.md, self.mh, self.mass, self.xs,
                                               self.drag, self.drive)

        def f(t, s):
            th_m, w_m, a_m = drive(t, steady, SCALAR)
            th, w, a = crank_kinematics(th_m, w_m, a_m, e, psi, SCALAR)
            q = relative_momentum(th, w, m, r, delta, SCALAR)
            v_d = iso.device_velocity(s[0] * mass, q, md)
            v_h = s[1] * mass / mh
            x_dot = v_d - v_h
            fm = iso.mount_force(k, c, s[2] / xs, x_dot)
            force = drag(v_h)
            acc_d = iso.device_acceleration(fm, relative_momentum_rate(th, w, a, m, r, delta, SCALAR), md)
            torque = loads.crank_torque(th, a, acc_d, m, r, delta, SCALAR)
            return [-fm / mass, (fm - force) / mass, x_dot * xs, v_h,
                    force * v_h / mass, loads.input_power(torque, w) / mass,
                    iso.mount_dissipation(c, x_dot) / mass]

        return f

    rhs_work = rhs

    # post-processing -------------------------------------------------------------------
    def frame(self, t, s, steady, full=False):
        """Every quantity at times t from the states s (7, n)."""
        t = np.asarray(t, dtype=float)
        th_m, w_m, a_m = self.drive(t, steady, np)
        th, w, a = crank_kinematics(th_m, w_m, a_m, self.e, self.psi)
        q = relative_momentum(th, w, self.m, self.r, self.delta)
        v_d = iso.device_velocity(s[0] * self.mass, q, self.md)
        v_h = s[1] * self.mass / self.mh
        x = s[2] / self.xs
        x_dot = v_d - v_h
        fm = iso.mount_force(self.k, self.c, x, x_dot)
        force = self.curve(v_h)
        acc_h = iso.isolated_hull_acceleration(fm, force, self.mh)
        cols = {
            "time_s": t, "drive_angle_rad": th_m, "drive_speed_rad_s": w_m, "drive_accel_rad_s2": a_m,
            "crank_angle_rad": th, "crank_speed_rad_s": w, "crank_accel_rad_s2": a,
            "hull_displacement_m": s[3], "hull_speed_m_s": v_h, "hull_accel_m_s2": acc_h,
            "drag_force_N": force, "device_speed_m_s": v_d, "stroke_m": x, "stroke_rate_m_s": x_dot,
            "mount_force_N": fm,
        }
        if full:
            acc_d = iso.device_acceleration(fm, relative_momentum_rate(th, w, a, self.m, self.r, self.delta),
                                            self.md)
            torque = loads.crank_torque(th, a, acc_d, self.m, self.r, self.delta)
            mp = loads.part_mass(self.m, self.d["n_split"])
            # Eq. 3's P_av for both bodies: d/dt[M_H y_H'^2/2 + M_D y_D'^2/2] + F y_H'
            p_av = self.mh * v_h * acc_h + self.md * v_d * acc_d + force * v_h
            with np.errstate(divide="ignore", invalid="ignore"):
                paper_torque = np.where(w_m > 0, p_av / w_m, np.nan)
            cols.update({
                "device_accel_m_s2": acc_d,
                "power_paper_W": p_av,
                "motor_torque_paper_Nm": paper_torque,
                "crank_torque_Nm": torque,
                "motor_torque_Nm": loads.motor_torque(torque, gear_ratio(th_m, self.e)),
                "power_input_W": loads.input_power(torque, w),
                "power_drag_W": force * v_h,
                "power_mount_W": iso.mount_dissipation(self.c, x_dot),
                "bearing_load_N": iso.bearing_load_on_device(th, w, a, acc_d, mp, self.r),
                "bearing_load_2_N": iso.bearing_load_on_device(th + self.delta, w, a, acc_d, mp, self.r),
            })
        return pd.DataFrame(cols)

    def kinetic(self, fr):
        """Translational kinetic energy of hull and device, M_H y_H'^2/2 + M_D y_D'^2/2 [J]."""
        return 0.5 * (self.mh * fr["hull_speed_m_s"] ** 2 + self.md * fr["device_speed_m_s"] ** 2)

    def energy(self, fr):
        """All kinetic energy (rotors included) plus the spring's [J]."""
        w = fr["crank_speed_rad_s"].to_numpy()
        q = relative_momentum(fr["crank_angle_rad"].to_numpy(), w, self.m, self.r, self.delta)
        v_d = fr["device_speed_m_s"].to_numpy()
        return (self.kinetic(fr).to_numpy() + v_d * q + self.m * self.r**2 * w * w
                + iso.spring_energy(self.k, fr["stroke_m"].to_numpy()))


def _speed_roots(model, sol, t0, t1, steady, per_period=4000):
    """Times in (t0, t1) where y_H' changes sign."""
    def speed(t):
        return model.frame(np.atleast_1d(t), sol(t).reshape(7, -1), steady)["hull_speed_m_s"].to_numpy()

    n = max(int(math.ceil((t1 - t0) / model.period * per_period)), 64)
    t = np.linspace(t0, t1, n + 1)
    v = speed(t)
    roots = [brentq(lambda x: speed(x)[0], t[i], t[i + 1], xtol=1e-14, rtol=4 * np.finfo(float).eps)
             for i in np.flatnonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)]
    return roots, bool(v[0] > 0 or (v[0] == 0 and v[1] > 0))


def _state_metrics(model, sol, t0, t1, steady):
    """The six STATE_METRICS of the hull on [t0, t1]; P_mav from the translational kinetic energy."""
    s0, s1 = sol(t0), sol(t1)
    span = t1 - t0
    fr = model.frame([t0, t1], np.stack([s0, s1], axis=1), steady)
    speed_mean = (s1[3] - s0[3]) / span
    # Eq. 3/6 on both bodies: d/dt (M_H y_H'^2 + M_D y_D'^2)/2 + F y_H'; zero change on the orbit
    ke = 0.0 if steady else float(np.diff(model.kinetic(fr))[0])
    power_mean = (ke + model.mass * (s1[4] - s0[4])) / span
    power_input = model.mass * (s1[5] - s0[5]) / span
    roots, start_positive = _speed_roots(model, sol, t0, t1, steady)
    pieces = metrics.forward_pieces(roots, start_positive, t0, t1, periodic=steady)
    energy = [model.mass * sum(sol(b)[4] - sol(a)[4] for a, b in piece) for piece in pieces]
    duration = [sum(b - a for a, b in piece) for piece in pieces]
    return power_metrics(model.curve, speed_mean, power_mean, power_input, metrics.power_forward(energy, duration)), \
        len(pieces)


def _periodic_state(model, engine, s_guess, max_iter=20):
    """(u_D, u_H, xi) at theta_m = 0 of the periodic orbit at constant omega_m: Newton shooting."""
    def period_map(s0):
        return engine.state(0.0, list(s0) + [0.0] * 4, model.period, steady=True, tighten=1e-2)[:3]

    s = np.array(s_guess[:3], dtype=float)
    for _ in range(max_iter):
        g = period_map(s) - s
        h = 1e-5 * (1.0 + np.abs(s))
        jac = np.empty((3, 3))
        for j in range(3):
            sp = s.copy()
            sp[j] += h[j]
            jac[:, j] = (period_map(sp) - sp - g) / h[j]
        step = np.linalg.solve(jac, -g)
        if not np.all(np.isfinite(step)):
            raise FloatingPointError("singular shooting Jacobian")
        s = s + step
        # the map's integration noise (~1e-10) amplified by the hull's slow mode (1/(lambda T))
        if np.max(np.abs(step)) <= 1e-8 * (1.0 + np.max(np.abs(s))):
            return s
    raise FloatingPointError("shooting did not converge")


def _load_metrics(model, sol, per_period=20000):
    """(machine loads, ranges and the mount's figures over the steady period; the mean input
    power on its samples [W])."""
    t = np.linspace(0.0, model.period, per_period, endpoint=False)
    fr = model.frame(t, sol(t), steady=True, full=True)
    v = fr["hull_speed_m_s"].to_numpy()
    loads_1, loads_2 = fr["bearing_load_N"].to_numpy(), fr["bearing_load_2_N"].to_numpy()
    peak = float(max(loads_1.max(), loads_2.max()))
    mean = float(max(loads_1.mean(), loads_2.mean()))
    x = fr["stroke_m"].to_numpy()
    values = {
        **motion_metrics(model, fr, v, np.stack([loads_1, loads_2]), fr["crank_speed_rad_s"].to_numpy(),
                         model.d, peak, mean),
        "mount_force_peak_N": float(np.abs(fr["mount_force_N"]).max()),
        "stroke_amplitude_m": 0.5 * float(x.max() - x.min()),
    }
    return values, math.fsum(fr["power_input_W"].to_numpy()) / per_period  # an exact sum: the swing


def _run(model, engine, out, info, progress, samples_per_period, window_samples_per_period):
    """The whole run: ``distance_m``, the window state and the energy balance (into out, info).

    Returns the series, the window table and the run's state at the first theta_m = 2 pi j
    after t_a in the hold (the shooting's start).
    """
    d = model.d
    t_a, t_b = d["window_start"], d["window_end"]
    t_grid, states = _integrate_run(engine, model, progress, samples_per_period)
    series = model.frame(t_grid, states.T, steady=False)
    out["distance_m"] = float(states[-1, 3])
    # energy balance of the run: input work = drag work + dissipation + change of energy
    ends = model.frame(t_grid[[0, -1]], states[[0, -1]].T, steady=False)
    w_drag, w_in, w_diss = model.mass * states[-1, _WORK]
    change = float(np.diff(model.energy(ends))[0])
    info.update(run_input_work_J=w_in, run_drag_work_J=w_drag, run_dissipated_work_J=w_diss,
                run_energy_change_J=change, energy_residual_J=w_in - w_drag - w_diss - change)

    sol_w = engine.dense(t_a, t_b, _state_at(engine, t_grid, states, t_a)[:_N_STATES], steady=False)
    window_metrics, k = _state_metrics(model, sol_w, t_a, t_b, steady=False)
    out.update(window_metrics)
    info["window_forward_intervals"] = k
    n_w = max(int(round((t_b - t_a) / model.period * window_samples_per_period)), 100)
    tw = np.linspace(t_a, t_b, n_w + 1)
    window = model.frame(tw, sol_w(tw), steady=False, full=True)

    th_a = float(drive_motion(t_a, model.omega, *model.profile)[0])
    t_g = t_a + (2.0 * math.pi * math.ceil(th_a / (2.0 * math.pi)) - th_a) / model.omega
    in_hold = t_g <= d["ramp_up"] + d["steady"]
    guess = _state_at(engine, t_grid, states, t_g) if in_hold else np.zeros(7)
    return series, window, guess


def simulate_isolated_reference(design: Design, isolator: Isolator, progress=None, samples_per_period=40,
                                window_samples_per_period=2000, steady_only=False):
    """Simulate one design on its isolator over the whole drive profile; window and steady metrics.

    Parameters
    ----------
    design : Design
        One design (row 0 is used).
    isolator : Isolator
        Its mount (row 0, or the only row).
    progress, samples_per_period, window_samples_per_period
        As ``reference.simulate_reference``.
    steady_only : bool
        Only the periodic state (shooting from rest): ``distance_m`` and the window's
        metrics are NaN.

    Returns
    -------
    ReferenceResult with the metrics of ``ISOLATED_METRIC_NAMES``; ``series``, ``window``
    and ``steady`` carry the device's speed, the stroke and the mount force too, and
    ``info`` the energy balance of the run (``energy_residual_J``). A design the integrator
    cannot follow gets NaN metrics and ``info["status"]`` naming the failure.
    """
    start = time.perf_counter()
    model = _Model(design, isolator)
    engine = Dop853Engine(model)
    t_a, t_b = model.d["window_start"], model.d["window_end"]
    info = {"window_start_s": t_a, "window_end_s": t_b, "period_s": model.period, "status": "ok",
            "natural_frequency_rad_s": model.omega_n}
    empty = pd.DataFrame()
    fixed = {
        "mount_natural_frequency_Hz": model.omega_n / (2.0 * math.pi),
        "mount_frequency_ratio": iso.frequency_ratio(model.omega, model.omega_n),
        "mount_damping_ratio": model.c / (2.0 * model.mu * model.omega_n),
    }
    try:
        if not bool(isolator.broadcast(design.n).row(0).valid(design)[0]):
            raise ValueError("isolator out of its domain (k > 0, c >= 0, 0 <= m_D < m_A)")
        out = {name: math.nan for name in ISOLATED_METRIC_NAMES}
        series = window = empty
        guess = np.zeros(7)
        if not steady_only:
            series, window, guess = _run(model, engine, out, info, progress, samples_per_period,
                                         window_samples_per_period)
        s0 = _periodic_state(model, engine, guess)
        sol_s = engine.dense(0.0, model.period, np.concatenate([s0, [0.0]]), steady=True)
        steady_metrics, k = _state_metrics(model, sol_s, 0.0, model.period, steady=True)
        out.update({metrics.STEADY + name: value for name, value in steady_metrics.items()})
        info["steady_forward_intervals"] = k
        s_end = sol_s(model.period)
        info["steady_mean_drag_N"] = float(-(s_end[0] + s_end[1] - s0[0] - s0[1]) * model.mass / model.period)
        w_drag, w_in, w_diss = model.mass * s_end[_WORK]
        info.update(steady_input_work_J=w_in, steady_drag_work_J=w_drag, steady_dissipated_work_J=w_diss)
        load_values, power_input = _load_metrics(model, sol_s)
        out.update(load_values)
        # <P_in> as the mean of crank torque x speed on the period's uniform samples (the
        # trapezoid rule of a periodic integrand: spectral): the integrated work state holds it
        # to its tolerance times the input power's swing, which on a fully isolating mount is
        # ~4e11 times the mean (its balance off by 15 % there, the samples' within 1e-5)
        out[metrics.STEADY + "power_input_mean_kW"] = power_input / 1e3
        out["mount_dissipation_kW"] = w_diss / model.period / 1e3
        out["mount_dissipation_share"] = out["mount_dissipation_kW"] / out["steady_power_mean_kW"]
        speed = out["steady_speed_mean_m_s"]
        out[ETA_INPUT] = metrics.eta_effective(float(model.curve(np.atleast_1d(speed))[0]), speed,
                                               out["steady_power_input_mean_kW"] * 1e3)
        ts = np.linspace(0.0, model.period, window_samples_per_period + 1)
        steady = model.frame(ts, sol_s(ts), steady=True, full=True)
    except (FloatingPointError, ValueError, RuntimeError, np.linalg.LinAlgError) as exc:
        info["status"] = f"failed: {exc}"
        out = {name: math.nan for name in ISOLATED_METRIC_NAMES}
        series = window = steady = empty
    out.update(fixed)
    return _result(model, out, info, ISOLATED_METRIC_NAMES, (series, window, steady), start, progress,
                   etas=metrics.ETA_METRICS + (ETA_INPUT,))
