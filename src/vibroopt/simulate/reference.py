"""Time-domain reference simulator: the whole drive profile, integrated adaptively.

Integrates paper Eq. 1 in momentum form (docs/model.md) with Hairer's DOP853 (8th order,
adaptive), the step capped at a fraction of the crank period so that every spike of the
crank speed is resolved. This is the yardstick the fast simulator is tested against, so it
favours exactness over speed:

- the whole run (start-up, hold, stop) gives the time series and ``distance_m``;
- the window [t_a, t_b] is integrated again from the run's state at t_a with dense output
  and extra quadrature states (drag work, exact input work), the zero crossings of y'
  found by root finding on the dense output (Eq. 7's sub-intervals);
- the converged periodic (``steady_``) state at constant omega_m is found by shooting:
  the total momentum p0 at the start of a period with p(T) = p0 (one scalar root).

Two engines integrate the same right-hand side (the physics functions) with the same
method and tolerances: ``"compiled"`` (the default; numba, ``compiled.CompiledEngine``,
under a second for a 40 s run; its run takes tolerance-driven steps, ``compiled.RUN_TIGHTEN``)
and ``"dop853"`` (scipy's DOP853 on the functions with ``xp=SCALAR``, ``Dop853Engine``; tens
of seconds, the yardstick the compiled one is tested against). The procedure and the
metrics below are shared.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.integrate import ode, solve_ivp
from scipy.optimize import brentq

from ..physics import loads, metrics
from ..physics._xp import SCALAR
from ..physics.drive import drive_duration, drive_motion
from ..physics.gears import crank_kinematics, gear_k, gear_ratio
from ..physics.motion import (hull_acceleration, hull_displacement, hull_velocity,
                              relative_momentum, relative_momentum_rate)
from .design import Design

RTOL = 1e-10


@dataclass
class ReferenceResult:
    """Output of ``simulate_reference`` for one design.

    metrics : every name of ``metrics.METRIC_NAMES`` (NaN where the design failed)
    series  : the whole run, uniformly sampled
    window  : dense samples over [t_a, t_b] with torques, powers and bearing load
    steady  : one period of the converged periodic state (time_s from 0 to T)
    info    : window bounds, period, right-hand-side calls, wall time, status
    """

    metrics: dict
    series: pd.DataFrame
    window: pd.DataFrame
    steady: pd.DataFrame
    info: dict = field(default_factory=dict)

    @property
    def status(self):
        return self.info.get("status", "ok")

    @property
    def warnings(self):
        """Semicolon-separated codes of ``metrics.WARNINGS`` ("" when none)."""
        return self.info.get("warnings", "")


class _Model:
    """One design's right-hand sides and its vectorised post-processing.

    The engines need of a model: ``rhs(steady)`` (the run's ``n_states`` states),
    ``rhs_work(steady)`` (those and ``n_work`` work states, integrated from 0), ``counted``,
    ``max_step()`` and ``atol()``; the two-body model of ``isolated_reference`` is one too.
    """

    #: states of the run (u, y, int u dt) and work states of the dense integration
    n_states = 3
    n_work = 2

    def __init__(self, design: Design):
        d = design.scalars()
        self.d = d
        self.curve = design.drag.row(0) if design.drag.n_curves > 1 else design.drag
        self.drag = self.curve.scalar_function(0)
        self.m, self.r, self.delta = d["rotor_mass"], d["radius"], d["phase_delta"]
        self.e, self.psi, self.omega = d["eccentricity"], d["gear_phase"], d["speed"]
        self.inertia = float(design.hull_inertia[0])
        self.period = 2.0 * math.pi / self.omega
        self.profile = (d["ramp_up"], d["steady"], d["ramp_down"], d["ramp_shape"])
        self.duration = drive_duration(d["ramp_up"], d["steady"], d["ramp_down"])
        self.nfev = 0

    # driving-gear motion: the ramped profile, or constant speed for the periodic state
    def drive(self, t, steady, xp):
        if steady:
            return self.omega * t, self.omega + 0.0 * t, 0.0 * t
        up, hold, down, shape = self.profile
        return drive_motion(t, self.omega, up, hold, down, shape, xp)

    def crank(self, t, steady, xp):
        th_m, w_m, a_m = self.drive(t, steady, xp)
        th, w, a = crank_kinematics(th_m, w_m, a_m, self.e, self.psi, xp)
        return th_m, w_m, th, w, a

    # States are scaled by M_h so that one absolute tolerance fits all of them:
    # u = p/M_h [m/s], y [m], int u dt [m], and in the work variant the drag work and the
    # exact input work over M_h [m^2/s^2].
    def rhs(self, steady):
        """du/dt, dy/dt, d(int u)/dt: the run's states."""
        m, r, delta, inertia, drag, crank = self.m, self.r, self.delta, self.inertia, self.drag, self.crank

        def f(t, s):
            _, _, th, w, _ = crank(t, steady, SCALAR)
            v = hull_velocity(s[0] * inertia, relative_momentum(th, w, m, r, delta, SCALAR), inertia)
            return [-drag(v) / inertia, v, s[0]]

        return f

    def rhs_work(self, steady):
        """The run's states plus drag work int F y' dt and exact input work int M_v theta' dt."""
        m, r, delta, inertia, drag, crank = self.m, self.r, self.delta, self.inertia, self.drag, self.crank

        def f(t, s):
            _, _, th, w, a = crank(t, steady, SCALAR)
            v = hull_velocity(s[0] * inertia, relative_momentum(th, w, m, r, delta, SCALAR), inertia)
            force = drag(v)
            acc = hull_acceleration(force, relative_momentum_rate(th, w, a, m, r, delta, SCALAR), inertia)
            torque = loads.crank_torque(th, a, acc, m, r, delta, SCALAR)
            return [-force / inertia, v, s[0], force * v / inertia,
                    loads.input_power(torque, w) / inertia]

        return f

    def speed(self, t, u, steady):
        """Hull speed y' [m/s] at times t from the scaled momentum u = p/M_h."""
        th_m, w_m, a_m = self.drive(np.asarray(t, dtype=float), steady, np)
        th, w, _ = crank_kinematics(th_m, w_m, a_m, self.e, self.psi)
        return hull_velocity(np.asarray(u) * self.inertia, relative_momentum(th, w, self.m, self.r, self.delta),
                             self.inertia)

    def counted(self, f):
        def g(t, s):
            self.nfev += 1
            return f(t, s)
        return g

    def max_step(self):
        return self.period / (200.0 if self.e >= 0.85 else 100.0)

    def atol(self):
        return RTOL

    # vectorised post-processing of sampled states ---------------------------------------
    def frame(self, t, u, y, steady, full=False):
        """Every quantity at times t from the scaled momentum u = p/M_h and y."""
        t = np.asarray(t, dtype=float)
        p = np.asarray(u) * self.inertia
        th_m, w_m, a_m = self.drive(t, steady, np)
        th, w, a = crank_kinematics(th_m, w_m, a_m, self.e, self.psi)
        q = relative_momentum(th, w, self.m, self.r, self.delta)
        v = hull_velocity(p, q, self.inertia)
        force = self.curve(v)
        acc = hull_acceleration(force, relative_momentum_rate(th, w, a, self.m, self.r, self.delta), self.inertia)
        cols = {
            "time_s": t, "drive_angle_rad": th_m, "drive_speed_rad_s": w_m, "drive_accel_rad_s2": a_m,
            "crank_angle_rad": th, "crank_speed_rad_s": w, "crank_accel_rad_s2": a,
            "hull_displacement_m": y, "hull_speed_m_s": v, "hull_accel_m_s2": acc, "drag_force_N": force,
        }
        if full:
            torque = loads.crank_torque(th, a, acc, self.m, self.r, self.delta)
            p_av = loads.paper_power(v, acc, force, self.inertia)
            with np.errstate(divide="ignore", invalid="ignore"):
                paper_torque = np.where(w_m > 0, p_av / w_m, np.nan)
            cols.update({
                "crank_torque_Nm": torque,
                "motor_torque_Nm": loads.motor_torque(torque, gear_ratio(th_m, self.e)),
                "motor_torque_paper_Nm": paper_torque,
                "power_paper_W": p_av,
                "power_input_W": loads.input_power(torque, w),
                "power_drag_W": force * v,
                "bearing_load_N": loads.bearing_load(w, a, loads.part_mass(self.m, self.d["n_split"]), self.r),
            })
        return pd.DataFrame(cols)


class Dop853Engine:
    """Integration of one design's momentum-form states by scipy's DOP853 (the yardstick)."""

    name = "dop853"

    def __init__(self, model: _Model):
        self.model = model

    def _solver(self, steady, t0, s0, tighten=1.0):
        m = self.model
        solver = ode(m.counted(m.rhs(steady))).set_integrator(
            "dop853", rtol=RTOL * tighten, atol=m.atol() * tighten, nsteps=10**9, max_step=m.max_step())
        solver.set_initial_value(list(s0), t0)
        return solver

    def grid(self, t_grid, s0, progress=None):
        """States at every time of t_grid (t_grid[0] is the start) on the ramped profile."""
        solver = self._solver(False, t_grid[0], s0)
        states = np.zeros((len(t_grid), len(s0)))
        states[0] = s0
        n = len(t_grid) - 1
        report = max(1, n // 200)
        for k in range(1, n + 1):
            states[k] = solver.integrate(t_grid[k])
            if not solver.successful() or not np.all(np.isfinite(states[k])):
                raise FloatingPointError(f"integration failed at t = {t_grid[k]:.4f} s")
            if progress is not None and k % report == 0:
                progress(k / n)
        return states

    def state(self, t0, s0, t1, steady=False, tighten=1.0):
        """State at t1 from (t0, s0)."""
        solver = self._solver(steady, t0, s0, tighten)
        s = solver.integrate(t1)
        if not solver.successful() or not np.all(np.isfinite(s)):
            raise FloatingPointError(f"integration failed on [{t0:.4f}, {t1:.4f}] s")
        return s

    def dense(self, t0, t1, s0, steady):
        """Integrate with work states and dense output on [t0, t1]."""
        m = self.model
        sol = solve_ivp(m.counted(m.rhs_work(steady)), (t0, t1), list(s0) + [0.0] * m.n_work, method="DOP853",
                        rtol=RTOL, atol=m.atol(), max_step=m.max_step(), dense_output=True)
        if not sol.success:
            raise FloatingPointError(f"integration failed on [{t0:.4f}, {t1:.4f}] s: {sol.message}")
        return sol.sol


ENGINES = ("compiled", "dop853")


def make_engine(model: _Model, engine: str = "compiled"):
    """The integration engine ``engine`` ("compiled" or "dop853") for one design's model."""
    if engine == "compiled":
        from .compiled import CompiledEngine

        return CompiledEngine(model)
    if engine == "dop853":
        return Dop853Engine(model)
    raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")


def _integrate_run(engine, model, progress, samples_per_period):
    """The whole profile; states sampled on a uniform grid."""
    n = int(round(model.duration / model.period * samples_per_period))
    t_grid = np.linspace(0.0, model.duration, n + 1)
    return t_grid, engine.grid(t_grid, np.zeros(model.n_states), progress)


def _state_at(engine, t_grid, states, t):
    """Exact state at time t, integrated on from the nearest earlier sample."""
    k = max(int(np.searchsorted(t_grid, t, side="right")) - 1, 0)
    if t_grid[k] == t:
        return states[k]
    return engine.state(t_grid[k], states[k], t)


def _dense(model, t0, t1, s0, steady, engine=None):
    """Integrate with work states and dense output on [t0, t1] (default engine: DOP853)."""
    return (engine or Dop853Engine(model)).dense(t0, t1, s0, steady)


def _speed_roots(model, sol, t0, t1, steady, per_period=4000):
    """Times in (t0, t1) where y' changes sign, refined by root finding."""
    def speed(t):
        t = np.atleast_1d(t)
        return model.speed(t, sol(t)[0], steady)

    n = max(int(math.ceil((t1 - t0) / model.period * per_period)), 64)
    t = np.linspace(t0, t1, n + 1)
    v = speed(t)
    roots = []
    for i in np.flatnonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0):
        roots.append(brentq(lambda x: speed(x)[0], t[i], t[i + 1], xtol=1e-14, rtol=4 * np.finfo(float).eps))
    start_positive = bool(v[0] > 0 or (v[0] == 0 and v[1] > 0))
    return roots, start_positive, t, v


def _state_metrics(model, sol, t0, t1, steady):
    """Mean speed, P_mav, exact input power, P_md and both etas on [t0, t1]."""
    s0, s1 = sol(t0), sol(t1)
    span = t1 - t0
    speed_mean = (s1[1] - s0[1]) / span
    v0, v1 = model.speed(np.array([t0, t1]), np.array([s0[0], s1[0]]), steady)
    # Eq. 3/6: mean of M_h y' y'' + F y' = kinetic-energy change plus drag work, exactly; on
    # the periodic orbit the change is zero by definition (what is left is the shooting
    # residual, ~1e-7 m/s, which must not leak into a low-power design's P_mav)
    ke = 0.0 if steady else 0.5 * (v1 * v1 - v0 * v0)
    power_mean = model.inertia * (ke + s1[3] - s0[3]) / span
    power_input = model.inertia * (s1[4] - s0[4]) / span
    roots, start_positive, _, _ = _speed_roots(model, sol, t0, t1, steady)
    pieces = metrics.forward_pieces(roots, start_positive, t0, t1, periodic=steady)
    energy = [model.inertia * sum(sol(b)[3] - sol(a)[3] for a, b in piece) for piece in pieces]
    duration = [sum(b - a for a, b in piece) for piece in pieces]
    return power_metrics(model.curve, speed_mean, power_mean, power_input, metrics.power_forward(energy, duration)), \
        len(pieces)


def power_metrics(curve, speed_mean, power_mean, power_input, power_forward):
    """The mean speed, powers (W in, kW out) and efficiencies of an interval."""
    drag_mean = float(curve(np.atleast_1d(speed_mean))[0])
    return {
        "speed_mean_m_s": speed_mean,
        "power_mean_kW": power_mean / 1e3,
        "power_input_mean_kW": power_input / 1e3,
        "power_forward_kW": power_forward / 1e3,
        "eta_paper": metrics.eta_paper(power_forward, power_mean),
        "eta_effective": metrics.eta_effective(drag_mean, speed_mean, power_mean),
    }


def _periodic_momentum(model, p_guess, engine=None):
    """u0 = p0/M_h with p(T) = p0 at constant omega_m: the converged periodic orbit."""
    engine = engine or Dop853Engine(model)

    # p(T) - p0 is a small difference of two O(1) numbers and the orbit's speed is that gap
    # amplified by the hull's time constant over T (hundreds): integrate it 1000x tighter
    # (100x leaves the compiled engine's steady eta 1e-6 off its converged value)
    def gap(p0):
        s = engine.state(0.0, [p0, 0.0, 0.0], model.period, steady=True, tighten=1e-3)
        return s[0] - p0  # = -int F dt over the period: decreasing in p0

    step = 0.5 + abs(p_guess) * 0.1
    lo, hi = p_guess - step, p_guess + step
    g_lo, g_hi = gap(lo), gap(hi)
    for _ in range(60):
        if g_lo > 0 > g_hi:
            break
        if g_lo <= 0:
            lo, g_lo = lo - 2 * step, gap(lo - 2 * step)
        if g_hi >= 0:
            hi, g_hi = hi + 2 * step, gap(hi + 2 * step)
        step *= 2
    else:
        raise FloatingPointError("no bracket for the periodic orbit")
    return brentq(gap, lo, hi, xtol=1e-13, rtol=1e-14)


def _load_metrics(model, sol, design_scalars, per_period=20000):
    """Machine loads and ranges over the steady period."""
    t = np.linspace(0.0, model.period, per_period, endpoint=False)
    s = sol(t)
    fr = model.frame(t, s[0], s[1], steady=True, full=True)
    v = fr["hull_speed_m_s"].to_numpy()
    bearing = fr["bearing_load_N"].to_numpy()
    peak = float(bearing.max())
    mean = float(bearing.mean())
    return motion_metrics(model, fr, v, bearing, fr["crank_speed_rad_s"].to_numpy(), design_scalars, peak, mean)


def motion_metrics(model, fr, v, bearings, crank_speed, d, peak, mean):
    """The steady period's ranges and bearing figures from its samples ``fr`` (uniform in
    time): ``bearings`` one or more bearings' load series [N] (the most loaded counts),
    ``crank_speed`` theta_v' [rad/s], ``d`` the design's scalars, ``peak``/``mean`` loads [N]."""
    exponent = d["bearing_life_exponent"]
    # ISO 281 weights the load by revolutions: on uniform time samples, by theta_v'
    equivalent = float(max(loads.equivalent_dynamic_load(b, crank_speed, exponent) for b in np.atleast_2d(bearings)))
    safety = float(loads.static_safety(d["static_load_rating"], peak))
    rpm = model.omega * metrics.RPM
    return {
        "hull_accel_peak_m_s2": float(np.abs(fr["hull_accel_m_s2"]).max()),
        "hull_speed_min_m_s": float(v.min()),
        "hull_speed_max_m_s": float(v.max()),
        "time_outside_data_frac": float(np.mean(model.curve.outside(v))),
        "crank_speed_peak_rpm": float(model.omega / gear_k(model.e) * metrics.RPM),
        "motor_torque_peak_Nm": float(np.abs(fr["motor_torque_Nm"]).max()),
        "bearing_load_peak_N": peak,
        "bearing_load_mean_N": mean,
        "bearing_load_equivalent_N": equivalent,
        "bearing_static_safety": safety,
        "bearing_life_L10h": float(loads.bearing_life_hours(d["dynamic_load_rating"], equivalent, rpm,
                                                            exponent, safety)),
    }


def simulate_reference(design: Design, progress=None, samples_per_period=40, window_samples_per_period=2000,
                       engine: str = "compiled"):
    """Simulate one design over its whole drive profile; window and steady metrics.

    Parameters
    ----------
    design : Design
        One design (row 0 is used).
    progress : callable(float), optional
        Called with the fraction of the run integrated so far (0..1).
    samples_per_period : int
        Output samples per steady crank period in ``series``.
    window_samples_per_period : int
        Samples per period in the ``window`` and ``steady`` tables.
    engine : {"compiled", "dop853"}
        The integrator: numba-compiled DOP853 (the first call in a process loads the kernels;
        once per machine it compiles them, tens of seconds) or scipy's DOP853, the yardstick.

    Returns
    -------
    ReferenceResult. A design the integrator cannot follow (NaN, blow-up, no periodic
    orbit) gets NaN metrics and ``info["status"]`` naming the failure; it does not raise.
    """
    if design.isolator is not None:  # the drive on vibration isolators (docs/isolator.md): its own DOP853
        from .isolated_reference import simulate_isolated_reference
        return simulate_isolated_reference(design, design.isolator, progress, samples_per_period,
                                           window_samples_per_period)
    start = time.perf_counter()
    model = _Model(design)
    d = model.d
    t_a, t_b = d["window_start"], d["window_end"]
    info = {"window_start_s": t_a, "window_end_s": t_b, "period_s": model.period, "status": "ok",
            "engine": engine}
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    empty = pd.DataFrame()
    try:
        integrator = make_engine(model, engine)
        t_grid, states = _integrate_run(integrator, model, progress, samples_per_period)
        series = model.frame(t_grid, states[:, 0], states[:, 1], steady=False)
        th_end = series["crank_angle_rad"].iloc[-1]
        th_0 = series["crank_angle_rad"].iloc[0]
        out = {"distance_m": float(states[-1, 1])}
        info["distance_identity_m"] = float(hull_displacement(
            states[-1, 2] * model.inertia, th_end, th_0, model.m, model.r, model.delta, model.inertia))

        # window state: dense re-integration from the run's exact state at t_a
        sol_w = integrator.dense(t_a, t_b, _state_at(integrator, t_grid, states, t_a), steady=False)
        window_metrics, k = _state_metrics(model, sol_w, t_a, t_b, steady=False)
        out.update(window_metrics)
        info["window_forward_intervals"] = k
        n_w = max(int(round((t_b - t_a) / model.period * window_samples_per_period)), 100)
        tw = np.linspace(t_a, t_b, n_w + 1)
        sw = sol_w(tw)
        window = model.frame(tw, sw[0], sw[1], steady=False, full=True)

        # converged periodic state at constant omega_m
        i_a = int(np.searchsorted(t_grid, t_a))
        p_guess = float(states[min(i_a, len(t_grid) - 1), 0])
        p0 = _periodic_momentum(model, p_guess, integrator)
        sol_s = integrator.dense(0.0, model.period, [p0, 0.0, 0.0], steady=True)
        steady_metrics, k = _state_metrics(model, sol_s, 0.0, model.period, steady=True)
        out.update({metrics.STEADY + name: value for name, value in steady_metrics.items()})
        info["steady_forward_intervals"] = k
        info["steady_mean_drag_N"] = float(-(sol_s(model.period)[0] - p0) * model.inertia / model.period)
        out.update(_load_metrics(model, sol_s, d))
        ts = np.linspace(0.0, model.period, window_samples_per_period + 1)
        ss = sol_s(ts)
        steady = model.frame(ts, ss[0], ss[1], steady=True, full=True)
    except (FloatingPointError, ValueError, RuntimeError) as exc:
        info["status"] = f"failed: {exc}"
        out = {name: math.nan for name in metrics.METRIC_NAMES}
        series = window = steady = empty
    return _result(model, out, info, metrics.METRIC_NAMES, (series, window, steady), start, progress)


def _result(model, out, info, names, tables, start, progress=None, etas=metrics.ETA_METRICS):
    """The ``ReferenceResult`` of a finished run: the warnings (the ``etas`` NaN under
    degenerate forcing), the calls and the wall time since ``start``."""
    d = model.d
    info["warnings"] = ""
    if info["status"] == "ok":
        flags = metrics.warning_flags(out, d["limiting_speed"] * metrics.RPM, d["dynamic_load_rating"],
                                      metrics.power_scale(d["rotor_mass"], d["radius"], d["speed"]))
        if flags["degenerate_forcing"]:  # the etas would be ratios of round-off
            out.update({name: math.nan for name in etas})
        info["warnings"] = str(metrics.warning_text(flags)[0])
    if progress is not None:
        progress(1.0)
    info["n_rhs_calls"] = model.nfev
    info["wall_time_s"] = time.perf_counter() - start
    series, window, steady = tables
    return ReferenceResult(metrics={name: float(out[name]) for name in names},
                           series=series, window=window, steady=steady, info=info)
