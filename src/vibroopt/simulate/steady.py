"""Vectorised steady-state simulator: N designs at once, the optimiser's fitness function.

Method (spec sections 4-6; the time-domain yardstick is ``reference.py``)
-------------------------------------------------------------------------
Over one crank turn (T = 2 pi/omega_m, 20 ms) the total momentum p = M_h y' + q barely
changes, while the hull's time constant is seconds. Write p = P + p~(phase), P the
turn-mean momentum and p~ the small zero-mean ripple. Then

    y'(phase) = (P + p~ - q)/M_h,      dp~/dt = -(F_id(y') - <F_id>),      dP/dt = -<F_id>,

with <.> the time mean over the turn (spec: M_h = (1 + a_m) m_tot = ``design.hull_inertia``).

- Steady state (prefix ``steady_``): <F_id>(V) = 0 with V = P/M_h, a monotone function of
  V, solved by a bracketed (safeguarded) Newton iteration, jointly with the fixed point
  for p~ (found spectrally: p~ is the periodic antiderivative of -(F - <F>)); a few
  iterations. This is the reference's converged periodic orbit.
- Transient (``distance_m`` and the window state): the turn-averaged momentum equation
  dP/dt = -<F_id>(P, omega_m(t)) along the ramped drive, integrated by classical RK4 on
  each smooth piece of the profile (breakpoints at the ramp corners and the window ends);
  p~ is carried along (updated from each stage's drag, one fixed-point step per stage).
  The hull is usually still accelerating at the window, so the window state comes from
  this transient, not from the steady state.
- distance y(t_end) = [int P dt - (s(t_end) - s(0))]/M_h (``motion.hull_displacement``, the
  exact identity; the integral of p~ over the run is O(p~ T), negligible).
- Window metrics (spec section 5, Eq. 7 literally on [t_a, t_b]): the motion is
  reconstructed on nodes over the window from P(t) (linear between the RK4 states at t_a
  and t_b), p~ and q(t), and the same formulas are applied as on the steady turn.

Neglected: inside one turn omega_m is frozen in the averaged equation (the ramps change it
by T/ramp ~ 0.2 % per turn; the first-order effect has zero turn mean); theta''_m enters
only through dq/dt, which the momentum form does not need (it is kept where Eq. 2, the
bearing load and y'' use it on the window nodes).

Quadrature over a turn: uniform nodes in the phase u of ``_quadrature`` (a "half gear
step"), which resolves the crank-speed spike to e = 0.8 with ~100 nodes.

Failures are values: every design gets a ``status`` ("ok", "nan", "invalid",
"no_bracket", "diverged") and NaN metrics when it is not "ok"; the batch goes on.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import pandas as pd

from ..physics import loads, metrics
from ..physics.drag import DragCurve
from ..physics.drive import drive_duration, drive_motion
from ..physics.gears import crank_kinematics, gear_k
from ..physics.motion import (hull_acceleration, hull_displacement, hull_velocity,
                              relative_momentum, relative_momentum_rate, slider_offset)
from . import _quadrature as quad
from .design import Design

#: phase nodes per turn for the periodic orbit, its metrics and the window
N_STEADY = 96
#: phase nodes per turn for the first, coarse Newton iterations of the periodic orbit
N_COARSE = 24
#: phase nodes per turn in the transient (turn-averaged) equation: every k-th steady node
N_TRANSIENT = 32
#: largest RK4 step of the transient [s]
MAX_STEP_S = 2.5
#: RK4 step times the hull's rate lambda = (d<F>/dV)/M_h, at most [-]
STIFF_STEP = 0.5
#: RK4 steps per ramp, at least
RAMP_STEPS = 4
#: Newton/fixed-point tolerance on V and p~/M_h [m/s], relative to 1 + |V|
TOL = 1e-8
#: the same for the coarse start
COARSE_TOL = 1e-4
MAX_ITER = 50

STATUS_OK = "ok"
_RPM = metrics.RPM


# ----------------------------------------------------------------------------------------
# public API

def evaluate(design: Design, *, transient: bool = True, chunk_size: int = 4096,
             progress: Callable[[int], None] | None = None) -> pd.DataFrame:
    """Metrics of N designs: one row per design, the columns of ``metrics.METRIC_NAMES`` + status.

    Parameters
    ----------
    design : Design
        N designs (SI arrays).
    transient : bool
        True: also the turn-averaged run over the drive profile (``distance_m`` and the
        window state). False: only the ``steady_`` metrics and the loads (window metrics
        and ``distance_m`` are NaN): the fast path.
    chunk_size : int
        Designs per vectorised block; bounds the working memory (~ chunk_size x 100 nodes
        x a few dozen float arrays).
    progress : callable(int), optional
        Called after each chunk with the number of designs it held.

    Returns
    -------
    pandas.DataFrame indexed 0..N-1. ``status`` is "ok" or a reason code; metrics of rows
    that are not "ok" are NaN. Never raises for a bad design.
    """
    n = design.n
    out = {name: np.full(n, np.nan) for name in metrics.METRIC_NAMES}
    status = np.empty(n, dtype=object)
    chunk_size = max(int(chunk_size), 1)
    for start in range(0, n, chunk_size):
        stop = min(start + chunk_size, n)
        part = design.take(slice(start, stop))
        values, st = _evaluate_chunk(part, transient)
        for name, v in values.items():
            out[name][start:stop] = v
        status[start:stop] = st
        if progress is not None:
            progress(stop - start)
    frame = pd.DataFrame(out, columns=list(metrics.METRIC_NAMES))
    frame["status"] = status
    return frame


# ----------------------------------------------------------------------------------------
# one chunk

@dataclass
class _Params:
    """The numeric fields of a chunk as (N, 1) columns, plus derived constants."""

    m: np.ndarray        # rotor mass (one of two) [kg]
    r: np.ndarray        # crank radius [m]
    delta: np.ndarray    # phase between the cranks [rad]
    e: np.ndarray        # gear eccentricity [-]
    e_half: np.ndarray   # the half-step eccentricity of _quadrature [-]
    psi: np.ndarray      # gear phase [rad]
    omega: np.ndarray    # steady drive speed [rad/s]
    inertia: np.ndarray  # M_h [kg]
    part_mass: np.ndarray  # m_p [kg]


def _params(design):
    col = lambda a: np.asarray(a, dtype=float)[:, None]
    return _Params(
        m=col(design.rotor_mass), r=col(design.radius), delta=col(design.phase_delta),
        e=col(design.eccentricity), e_half=col(quad.node_eccentricity(design.eccentricity)),
        psi=col(design.gear_phase), omega=col(design.speed), inertia=col(design.hull_inertia),
        part_mass=col(loads.part_mass(design.rotor_mass, design.n_split)))


def _check(design):
    """Status per design before any computation: "nan", "invalid", "no_bracket" or "ok"."""
    n = design.n
    status = np.full(n, STATUS_OK, dtype=object)
    fields = [design.vessel_mass, design.rotor_mass, design.radius, design.eccentricity,
              design.gear_phase, design.speed, design.added_mass_coeff, design.phase_delta,
              design.n_split, design.ramp_up, design.steady, design.ramp_down,
              design.window_start, design.window_end, design.dynamic_load_rating,
              design.static_load_rating]
    finite = np.all([np.isfinite(np.asarray(f, dtype=float)) for f in fields], axis=0)
    force = design.drag.force
    curve_finite = np.all(np.isfinite(force), axis=1)
    if force.shape[0] == 1:
        curve_finite = np.broadcast_to(curve_finite, (n,))
    status[~(finite & curve_finite)] = "nan"
    with np.errstate(invalid="ignore"):
        valid = ((design.eccentricity >= 0) & (design.eccentricity < 1) & (design.rotor_mass > 0)
                 & (design.vessel_mass >= 0) & (design.hull_inertia > 0) & (design.radius >= 0)
                 & (design.speed > 0) & (design.ramp_up > 0) & (design.ramp_down > 0)
                 & (design.steady >= 0) & (design.n_split > 0)
                 & (design.window_end > design.window_start) & (design.window_start >= 0)
                 & (design.window_end <= design.duration)
                 & np.isin(design.ramp_shape, ("linear", "cosine")))
    status[(status == STATUS_OK) & ~valid] = "invalid"
    # a drag curve that is not one (wrong sign, not increasing) has no bracket for <F> = 0
    v = design.drag.velocity
    with np.errstate(invalid="ignore"):
        good = np.all(np.sign(force) == np.sign(v), axis=1) & np.all(np.diff(force, axis=1) > 0, axis=1)
    if force.shape[0] == 1:
        good = np.broadcast_to(good, (n,))
    status[(status == STATUS_OK) & ~good] = "no_bracket"
    return status


def _sanitised(design, bad):
    """The chunk with failed rows replaced by a harmless stand-in (so the batch runs on)."""
    if not bad.any():
        return design
    kw = {}
    stand_in = dict(vessel_mass=1000.0, rotor_mass=100.0, radius=0.1, eccentricity=0.0,
                    gear_phase=0.0, speed=100.0, added_mass_coeff=0.0, phase_delta=np.pi,
                    n_split=1.0, ramp_up=1.0, steady=1.0, ramp_down=1.0, window_start=1.0,
                    window_end=1.1, dynamic_load_rating=1.0, static_load_rating=1.0,
                    limiting_speed=1.0)
    for name, value in stand_in.items():
        a = np.array(getattr(design, name), dtype=float)
        a[bad] = value
        kw[name] = a
    shape = np.array(design.ramp_shape, dtype=object)
    shape[bad] = "linear"
    kw["ramp_shape"] = shape
    drag = design.drag
    if drag.n_curves > 1:
        good_rows = np.flatnonzero(~bad)
        force = drag.force.copy()
        # a stand-in curve: a valid row of the batch, or v|v|
        force[bad] = force[good_rows[0]] if good_rows.size else drag.velocity * np.abs(drag.velocity)
        kw["drag"] = DragCurve(drag.velocity, force, source=drag.source, validate=False)
    elif (_check_curve_rows(drag) is False):
        kw["drag"] = DragCurve(drag.velocity, drag.velocity * np.abs(drag.velocity), validate=False)
    return design.replace(**kw)


def _check_curve_rows(curve):
    f = curve.force
    with np.errstate(invalid="ignore"):
        return bool(np.all(np.isfinite(f)) and np.all(np.sign(f) == np.sign(curve.velocity))
                    and np.all(np.diff(f, axis=1) > 0))


def _evaluate_chunk(design, transient):
    status = _check(design)
    bad = status != STATUS_OK
    design = _sanitised(design, bad)
    par = _params(design)
    curve = design.drag

    kinks = _kinks(curve)
    turn = _turn(par, N_STEADY)
    orbit = _solve_orbit(curve, turn, par, kinks)
    status = np.where((status == STATUS_OK) & ~orbit.converged, "diverged", status)
    values = _steady_metrics(curve, turn, par, kinks, orbit, design)
    if transient:
        values.update(_transient_metrics(curve, turn, par, kinks, orbit, design))
    finite = np.all([np.isfinite(values[k]) for k in values
                     if k.startswith(metrics.STEADY) or (transient and k in metrics.STATE_METRICS)], axis=0)
    status = np.where((status == STATUS_OK) & ~finite, "nan", status)
    failed = status != STATUS_OK
    for k in values:
        values[k] = np.where(failed, np.nan, values[k])
    return values, status


# ----------------------------------------------------------------------------------------
# one crank turn on phase nodes

@dataclass
class _Turn:
    """Phase-node data of one crank turn, per unit drive speed (N, n arrays).

    At drive speed omega and acceleration alpha: theta' = rho omega,
    theta'' = rho alpha + drho omega^2, q = omega q1, dq/dt = alpha q1 + omega^2 dq2
    (q and dq/dt are linear in theta' and in (theta'', theta'^2): motion.py's formulas
    evaluated at unit speed and scaled).
    """

    u: np.ndarray        # phase nodes [rad]
    theta_m: np.ndarray  # driving-gear angle [rad]
    dthm: np.ndarray     # d theta_m / du [-]
    weight: np.ndarray   # time weights, summing to 1 over the turn [-]
    theta: np.ndarray    # crank angle [rad]
    rho: np.ndarray      # gear ratio [-]
    drho: np.ndarray     # d rho / d theta_m [1/rad]
    q1: np.ndarray       # relative momentum at unit drive speed [kg m]
    dq2: np.ndarray      # dq/dt at unit drive speed, constant speed [kg m]

    def every(self, k):
        """Every k-th node (a coarser uniform turn)."""
        if k == 1:
            return self
        w = self.dthm[:, ::k]
        return _Turn(self.u[..., ::k], self.theta_m[:, ::k], w, w / w.sum(axis=1, keepdims=True),
                     self.theta[:, ::k], self.rho[:, ::k], self.drho[:, ::k], self.q1[:, ::k],
                     self.dq2[:, ::k])

    @property
    def n(self):
        return self.theta_m.shape[1]


def _turn(par, n, offset=None):
    """Phase nodes u_j = offset + 2 pi j/n (offset per design, default 0) and their kinematics."""
    u = quad.turn_nodes(n)[None, :]
    if offset is not None:
        u = offset[:, None] + u
    theta_m = quad.drive_angle(u, par.e_half)
    dthm = quad.drive_angle_rate(u, par.e_half)
    theta_m, dthm = np.broadcast_arrays(theta_m, dthm)
    theta, rho, drho = crank_kinematics(theta_m, 1.0, 0.0, par.e, par.psi)
    q1 = relative_momentum(theta, rho, par.m, par.r, par.delta)
    dq2 = relative_momentum_rate(theta, rho, drho, par.m, par.r, par.delta)
    weight = dthm / dthm.sum(axis=1, keepdims=True)
    return _Turn(u, theta_m, dthm, weight, theta, rho, drho, q1, dq2)


def _ripple(force, mean_force, turn, omega):
    """p~ [kg m/s]: zero-time-mean periodic solution of dp~/dt = -(F - <F>) on the nodes."""
    with np.errstate(divide="ignore", invalid="ignore"):
        pt = -quad.antiderivative((force - mean_force[:, None]) * turn.dthm) / omega
    pt = np.where(np.isfinite(pt), pt, 0.0)
    return pt - np.sum(turn.weight * pt, axis=1, keepdims=True)


# ----------------------------------------------------------------------------------------
# periodic orbit

@dataclass
class _Kinks:
    """Nodes of the drag table and the jumps of G' and G'' there (n_curves or 1, K).

    For G = F (mean drag, input power), G = F v (drag power) and G = max(F v, 0) (forward
    drag power, whose kink at v = 0 bounds each forward piece).
    """

    knots: np.ndarray
    force1: np.ndarray
    force2: np.ndarray
    power1: np.ndarray
    power2: np.ndarray
    forward1: np.ndarray
    forward2: np.ndarray


def _kinks(curve):
    knots = curve.velocity
    j1, j2 = quad.kink_jumps(curve, knots)
    p1, p2 = j1 * knots, j2 * knots + 2.0 * j1
    zero = np.zeros((curve.n_curves, 1))
    slope0 = curve.slope(zero if curve.n_curves > 1 else zero[0])
    slope0 = np.reshape(slope0, (curve.n_curves, 1))
    f1 = np.where(knots > 0, p1, 0.0)
    f2 = np.where(knots > 0, p2, np.where(knots == 0, 2.0 * slope0, 0.0))
    return _Kinks(knots, j1, j2, p1, p2, f1, f2)


@dataclass
class _Orbit:
    speed: np.ndarray      # V = mean hull speed [m/s], (N,)
    ripple: np.ndarray     # p~ on the nodes [kg m/s], (N, n)
    converged: np.ndarray  # (N,) bool
    slope: np.ndarray      # d<F>/dV at the solution [N s/m], (N,)
    iterations: int


def _solve_orbit(curve, turn, par, kinks=None, speed0=None, ripple0=None, tol=None):
    """Converged periodic orbit at constant omega_m: <F(y')> = 0 jointly with p~.

    A coarse solve on every k-th node gives the start; then safeguarded Newton steps in V
    (bracket [-max w, -min w] with w = (p~ - q)/M_h: there every y' has one sign, so
    <F> changes sign inside for any drag curve) interleaved with p~ updates, on the rows
    not yet converged; finally one Newton step on the kink-corrected <F>
    (``quad.Crossings.kink_error``).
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
    v_all = speed0.astype(float).copy()
    pt_all = ripple0.copy()
    w = (pt_all - q_all) / inertia
    lo_all, hi_all = -w.max(axis=1), -w.min(axis=1)
    v_all = np.clip(v_all, lo_all, hi_all)
    y_all = v_all[:, None] + w
    force_all = np.zeros_like(w)
    slope_all = np.full(nd, np.nan)
    converged = np.zeros(nd, dtype=bool)

    # rows iterate until their own convergence and are then frozen, so that a row's result
    # does not depend on the others in the chunk; rows still iterating are compacted
    active = np.arange(nd)
    sub, cv, q, om, mh = turn, curve, q_all, omega, inertia
    v, pt, lo, hi = v_all.copy(), pt_all.copy(), lo_all, hi_all
    frozen = np.zeros(nd, dtype=bool)
    it = 0
    for it in range(1, MAX_ITER + 1):
        w = (pt - q) / mh
        y = v[:, None] + w
        force = cv(y)
        mean = np.sum(sub.weight * force, axis=1)
        slope = np.sum(sub.weight * cv.slope(y), axis=1)
        # shrink the bracket with the sign of <F>; Newton inside it, else bisect
        lo = np.where(mean <= 0, np.maximum(lo, v), lo)
        hi = np.where(mean >= 0, np.minimum(hi, v), hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            v_new = v - mean / slope
        inside = (v_new >= lo) & (v_new <= hi) & np.isfinite(v_new)
        v_new = np.where(inside, v_new, 0.5 * (lo + hi))
        pt_new = _ripple(force, mean, sub, om)
        dpt = np.max(np.abs(pt_new - pt), axis=1) / mh[:, 0]
        done = (np.abs(v_new - v) <= tol * (1.0 + np.abs(v))) & (dpt <= tol * (1.0 + np.abs(v)))
        # a p~ update moves every y' by at most dpt: widen the bracket by as much
        w_new = (pt_new - q) / mh
        lo = np.maximum(lo - dpt, -w_new.max(axis=1))
        hi = np.minimum(hi + dpt, -w_new.min(axis=1))
        # record the rows not frozen before: the last evaluation (for the kink step below)
        # and the update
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
        # compact: go on with the rows still iterating
        keep = ~frozen
        active = active[keep]
        sub = turn_rows(turn, active, nd)
        cv = curve.take(active) if curve.n_curves > 1 else curve
        q, om, mh = q_all[active], omega[active], inertia[active]
        v, pt, lo, hi = v[keep], pt[keep], lo[keep], hi[keep]
        frozen = frozen[keep]
    v = v_all
    if kinks is not None:
        # y' at each row's last evaluation differs from its solution by < tol: its kink error
        accel = hull_acceleration(force_all, omega * omega * turn.dq2, inertia)
        c = quad.closed
        h = np.full((nd, n), 2.0 * np.pi / n)
        cross = quad.Crossings(c(y_all), c(accel * turn.dthm / omega), h, kinks.knots)
        err = cross.kink_error(c(turn.weight / h), kinks.force1, kinks.force2).sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            v = v + err / slope_all
    return _Orbit(v, pt_all, converged, slope_all, it)


def turn_rows(turn, rows, n_all):
    """The turn restricted to some rows (itself when all rows are kept)."""
    if rows.size == n_all:
        return turn
    return _Turn(turn.u if turn.u.shape[0] == 1 else turn.u[rows], *(getattr(turn, f)[rows] for f in
                 ("theta_m", "dthm", "weight", "theta", "rho", "drho", "q1", "dq2")))


# ----------------------------------------------------------------------------------------
# metrics of a sampled motion (a closed turn or a window)

@dataclass
class _Motion:
    """The motion on closed nodes (N, m + 1) over a turn or a window."""

    v: np.ndarray         # hull speed [m/s]
    accel: np.ndarray     # hull acceleration [m/s^2]
    force: np.ndarray     # drag [N]
    power_in: np.ndarray  # exact input power M_v theta' [W]
    q: np.ndarray         # relative momentum [kg m/s] (P_in = -q F/M_h + terms without F)
    t: np.ndarray         # node times [s]
    dt_du: np.ndarray     # time density [s]
    h: np.ndarray         # (N, m) interval lengths in u [rad]
    last: np.ndarray | None = None  # (N,) index of the last node of a padded window

    @property
    def dv(self):
        return self.accel * self.dt_du

    def closed(self):
        c = quad.closed
        t = np.concatenate([self.t, self.t[:, :1] + (self.t[:, -1:] - self.t[:, :1]) * 0.0], axis=1)
        return _Motion(c(self.v), c(self.accel), c(self.force), c(self.power_in), c(self.q),
                       t, c(self.dt_du), self.h)


def _motion(curve, par, nodes, hull_speed, omega, alpha, t, dt_du, h, last=None):
    """Drag, hull acceleration, torque and input power at the nodes (see ``_Turn``)."""
    force = curve(hull_speed)
    theta_dot = nodes.rho * omega
    theta_ddot = nodes.rho * alpha + nodes.drho * omega * omega
    q_rate = alpha * nodes.q1 + omega * omega * nodes.dq2
    accel = hull_acceleration(force, q_rate, par.inertia)
    torque = loads.crank_torque(nodes.theta, theta_ddot, accel, par.m, par.r, par.delta)
    mot = _Motion(hull_speed, accel, force, loads.input_power(torque, theta_dot),
                  omega * nodes.q1, t, dt_du, h, last)
    return mot, dict(theta_dot=theta_dot, theta_ddot=theta_ddot, torque=torque)


def _state_metrics(curve, par, kinks, mot, speed_mean, periodic, prefix=""):
    """The six STATE_METRICS from a sampled motion over [t_0, t_1].

    speed_mean [m/s] comes from the exact distance identity. The mean of Eq. 3's
    P_av = M_h y' y'' + F y' is the kinetic-energy change over the span plus the drag work
    (the first term integrates exactly, as in the reference). Integrals are the
    trapezoidal rule in u with the time density dt/du, less the kink error of the drag
    terms (``quad.Crossings.kink_error``) and, on a window, the Euler-Maclaurin end terms.
    """
    h, d, v, dv = mot.h, mot.dt_du, mot.v, mot.dv
    rows = np.arange(v.shape[0])
    last = mot.last if mot.last is not None else np.full(v.shape[0], v.shape[1] - 1)
    span = mot.t[rows, last] - mot.t[:, 0]

    def integral(f, error):
        total = np.sum(0.5 * (f[:, :-1] + f[:, 1:]) * h - error, axis=1)
        if not periodic:
            at_a, at_b = quad.end_correction(f, h, last)
            total = total - at_a - at_b
        return total

    inertia = par.inertia[:, 0]
    drag_power = mot.force * v * d
    cross = quad.Crossings(v, dv, h, kinks.knots)
    e_drag = integral(drag_power, cross.kink_error(d, kinks.power1, kinks.power2))
    e_in = integral(mot.power_in * d, cross.kink_error(-mot.q * d / par.inertia, kinks.force1, kinks.force2))
    kinetic = 0.5 * inertia * (v[rows, last] ** 2 - v[:, 0] ** 2)
    p_mean = (kinetic + e_drag) / span
    p_in = e_in / span
    forward = np.maximum(drag_power, 0.0)
    p_fwd, _ = quad.forward_power(
        v, dv, forward, mot.t, d, h,
        cross.kink_error(d, kinks.forward1, kinks.forward2),
        periodic, last)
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
    nd = design.n
    q = omega * turn.q1
    v = hull_velocity(par.inertia * orbit.speed[:, None] + orbit.ripple, q, par.inertia)
    h = np.full((nd, n), 2.0 * np.pi / n)
    t = turn.theta_m / omega
    mot, kin = _motion(curve, par, turn, v, omega, 0.0, t, turn.dthm / omega, h)
    closed = mot.closed()
    closed.t[:, -1] = closed.t[:, 0] + 2.0 * np.pi / omega[:, 0]  # one period on
    speed_mean = np.sum(turn.weight * v, axis=1)
    out = _state_metrics(curve, par, kinks, closed, speed_mean, periodic=True, prefix=metrics.STEADY)

    # loads and ranges over the period
    bearing = loads.bearing_load(kin["theta_dot"], kin["theta_ddot"], par.part_mass, par.r)
    peak = quad.periodic_peak(bearing)
    equivalent = loads.equivalent_load(np.sum(turn.weight * bearing**3, axis=1))
    lo, hi = curve.velocity_range
    dv = closed.dv
    outside = (quad.positive_fraction(closed.v - hi, dv, closed.t, closed.dt_du, h)
               + quad.positive_fraction(lo - closed.v, -dv, closed.t, closed.dt_du, h))
    motor = loads.motor_torque(kin["torque"], turn.rho)
    rpm = design.speed * _RPM
    out.update({
        "hull_accel_peak_m_s2": quad.periodic_peak(np.abs(mot.accel)),
        "hull_speed_min_m_s": -quad.periodic_peak_hermite(-v, -mot.dv, h[:, :1]),
        "hull_speed_max_m_s": quad.periodic_peak_hermite(v, mot.dv, h[:, :1]),
        "time_outside_data_frac": outside,
        "crank_speed_peak_rpm": design.speed / gear_k(design.eccentricity) * _RPM,
        "motor_torque_peak_Nm": quad.periodic_peak(np.abs(motor)),
        "bearing_load_peak_N": peak,
        "bearing_load_mean_N": np.sum(turn.weight * bearing, axis=1),
        "bearing_load_equivalent_N": equivalent,
        "bearing_static_safety": loads.static_safety(design.static_load_rating, peak),
        "bearing_life_L10h": loads.rating_life_hours(design.dynamic_load_rating, equivalent, rpm),
    })
    return out


# ----------------------------------------------------------------------------------------
# transient: the turn-averaged momentum equation along the drive profile

@dataclass
class _Drive:
    """theta_m(t), omega_m(t), alpha_m(t) of each design's profile (t of shape (N,) or (N, n))."""

    speed: np.ndarray
    up: np.ndarray
    hold: np.ndarray
    down: np.ndarray
    cosine: np.ndarray  # bool: the cosine ramp shape

    @classmethod
    def of(cls, design):
        return cls(design.speed, design.ramp_up, design.steady, design.ramp_down,
                   design.ramp_shape == "cosine")

    def __call__(self, t):
        extra = (slice(None),) + (None,) * (np.ndim(t) - 1)
        args = (self.speed[extra], self.up[extra], self.hold[extra], self.down[extra])
        if self.cosine.all():
            return drive_motion(t, *args, "cosine")
        if not self.cosine.any():
            return drive_motion(t, *args, "linear")
        a = drive_motion(t, *args, "linear")
        b = drive_motion(t, *args, "cosine")
        sel = self.cosine[extra]
        return tuple(np.where(sel, y, x) for x, y in zip(a, b))


def _transient_metrics(curve, turn_fine, par, kinks, orbit, design):
    """``distance_m`` and the window state from the turn-averaged run."""
    drive = _Drive.of(design)
    nd = design.n
    up, hold, down = design.ramp_up, design.steady, design.ramp_down
    end = drive_duration(up, hold, down)
    t_a, t_b = design.window_start, design.window_end
    marks = np.stack([np.zeros(nd), up, up + hold, end, t_a, t_b], axis=1)

    # step refinement per design: the hull's rate lambda = (d<F>/dV)/M_h at the steady orbit
    # (the largest along the run) sets the RK4 step, h <= STIFF_STEP/lambda
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = np.abs(orbit.slope) / par.inertia[:, 0]
        level = np.ceil(np.log2(np.maximum(MAX_STEP_S * lam / STIFF_STEP, 1.0)))
    level = np.clip(np.nan_to_num(level, nan=0.0), 0, 6).astype(int)
    at_p = np.zeros((nd, marks.shape[1]))
    at_y = np.zeros((nd, marks.shape[1]))
    for lev in np.unique(level):
        rows = np.flatnonzero(level == lev)
        at_p[rows], at_y[rows] = _run(curve, turn_fine, par, orbit, design, drive, marks, rows,
                                      MAX_STEP_S / 2.0**lev)
    p_a, p_b, y_a, y_b = at_p[:, 4], at_p[:, 5], at_y[:, 4], at_y[:, 5]

    c = lambda a: a[:, 0]
    th_end = crank_kinematics(drive(end)[0], 1.0, 0.0, design.eccentricity, design.gear_phase)[0]
    th_0 = design.gear_phase
    distance = hull_displacement(at_y[:, 3], th_end, th_0, c(par.m), c(par.r), c(par.delta),
                                 c(par.inertia))
    out = {"distance_m": distance}
    out.update(_window_metrics(curve, par, kinks, design, drive, turn_fine.n, p_a, p_b, y_a, y_b))
    return out


def _rows_of(obj, rows, n_all):
    """A _Params, _Turn or _Drive-like object restricted to some rows."""
    if rows.size == n_all:
        return obj
    if isinstance(obj, _Turn):
        return turn_rows(obj, rows, n_all)
    return type(obj)(**{k: (v[rows] if isinstance(v, np.ndarray) and v.ndim and v.shape[0] == n_all else v)
                        for k, v in vars(obj).items()})


def _run(curve, turn_fine, par, orbit, design, drive, marks, rows, max_step):
    """RK4 on dP/dt = -<F>(P, omega_m(t)), int P dt, over the marks' pieces, for some rows.

    Returns P and int P dt at the marks (rows, n_marks).
    """
    nd = design.n
    k = max(turn_fine.n // N_TRANSIENT, 1)
    turn = _rows_of(turn_fine.every(k), rows, nd)
    par = _rows_of(par, rows, nd)
    drv = _rows_of(drive, rows, nd)
    cv = curve.take(rows) if (curve.n_curves > 1 and rows.size < nd) else curve
    inertia = par.inertia
    omega_s = par.omega[:, 0]
    n = rows.size

    # quadrature bias of the coarse transient turn: its <F> at the fine steady orbit, removed
    # (scaled by omega^2) so that the transient settles on the fine (kink-corrected) orbit
    y_s = orbit.speed[rows, None] + (orbit.ripple[rows, ::k] - par.omega * turn.q1) / inertia
    bias = np.sum(turn.weight * cv(y_s), axis=1) if BIAS_CORRECTION else np.zeros(n)
    state = {"pt": np.zeros_like(turn.q1)}

    def rate(t, p):
        """dP/dt = -<F> at time t (n,), turn-mean momentum p (n,)."""
        _, om, _ = drv(t)
        y = (p[:, None] + state["pt"] - om[:, None] * turn.q1) / inertia
        force = cv(y)
        mean = np.sum(turn.weight * force, axis=1)
        # p~ for the next stage from this one's drag (one fixed-point step per stage)
        state["pt"] = _ripple(force, mean, turn, om[:, None])
        return -(mean - bias * (om / omega_s) ** 2)

    mk = marks[rows]
    order = np.argsort(mk, axis=1, kind="stable")
    bp = np.take_along_axis(mk, order, axis=1)
    p = np.zeros(n)
    y_int = np.zeros(n)
    at_p = np.zeros_like(bp)
    at_y = np.zeros_like(bp)
    up, hold = drv.up, drv.up + drv.hold
    for seg in range(bp.shape[1] - 1):
        t0, t1 = bp[:, seg], bp[:, seg + 1]
        length = t1 - t0
        # on a ramp omega_m changes: at least RAMP_STEPS steps per ramp
        on_ramp = (t1 <= up + 1e-12) | (t0 >= hold - 1e-12)
        ramp = np.where(t1 <= up + 1e-12, drv.up, drv.down)
        h_seg = np.where(on_ramp, np.minimum(max_step, ramp / RAMP_STEPS), max_step)
        steps = max(int(np.ceil(np.max(length / h_seg) - 1e-9)), 1)
        hstep = length / steps
        t = t0.copy()
        for _ in range(steps):
            k1 = rate(t, p)
            k2 = rate(t + 0.5 * hstep, p + 0.5 * hstep * k1)
            k3 = rate(t + 0.5 * hstep, p + 0.5 * hstep * k2)
            k4 = rate(t + hstep, p + hstep * k3)
            y_int = y_int + hstep * (p + hstep * (k1 + k2 + k3) / 6.0)
            p = p + hstep * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
            t = t + hstep
        at_p[:, seg + 1] = p
        at_y[:, seg + 1] = y_int
    inv = np.argsort(order, axis=1)
    return np.take_along_axis(at_p, inv, axis=1), np.take_along_axis(at_y, inv, axis=1)


BIAS_CORRECTION = True


def _window_metrics(curve, par, kinks, design, drive, n, p_a, p_b, y_a, y_b):
    """The window state on [t_a, t_b] from the transient's P(t_a), P(t_b) and int P dt.

    Nodes: uniform in u from the window's phase u_a to u_b, about n per turn. On them
    y' = (P(t) + p~ - q)/M_h with P linear in t between the RK4 states, p~ the ripple of
    the periodic solution at the window's mean momentum and drive speed (scaled with
    omega_m(t) if the window is on a ramp), and q, theta', theta'' from the drive at each
    node's time.
    """
    nd = design.n
    t_a, t_b = design.window_start, design.window_end
    th_a, om_a, _ = drive(t_a)
    th_b, _, _ = drive(t_b)
    en = par.e_half[:, 0]
    u_a = quad.phase_of(th_a, en)
    u_b = quad.phase_of(th_b, en)
    step = 2.0 * np.pi / n
    cells = np.maximum(np.ceil((u_b - u_a) / step - 1e-6), 3).astype(int)
    hw = (u_b - u_a) / cells
    width = int(cells.max()) + 1
    idx = np.arange(width)[None, :]
    u = u_a[:, None] + np.minimum(idx, cells[:, None]) * hw[:, None]
    turn = _turn(par, n, offset=u_a)
    # rows of whole turns on the periodic nodes: tile the turn (theta_m advances 2 pi a turn);
    # the other rows get their nodes' kinematics computed
    aligned = (cells % n == 0) & np.isclose(hw * n, 2.0 * np.pi, rtol=1e-12, atol=0.0)
    j = np.broadcast_to(np.minimum(idx, cells[:, None]) % n, u.shape)
    wrap = np.minimum(idx, cells[:, None]) // n
    rows = np.arange(nd)[:, None]
    node = _NodeData(*(getattr(turn, f)[rows, j] for f in _NodeData.FIELDS))
    theta_m = turn.theta_m[rows, j] + 2.0 * np.pi * wrap
    dthm = turn.dthm[rows, j]
    other = np.flatnonzero(~aligned)
    if other.size:
        po = _rows_of(par, other, nd)
        tm = quad.drive_angle(u[other], po.e_half)
        theta_m[other] = tm
        dthm[other] = quad.drive_angle_rate(u[other], po.e_half)
        th, rho, drho = crank_kinematics(tm, 1.0, 0.0, po.e, po.psi)
        for f, val in zip(_NodeData.FIELDS, (th, rho, drho,
                                              relative_momentum(th, rho, po.m, po.r, po.delta),
                                              relative_momentum_rate(th, rho, drho, po.m, po.r, po.delta))):
            getattr(node, f)[other] = val

    # time of each node: invert theta_m(t) by Newton from the window's start
    t = t_a[:, None] + (theta_m - th_a[:, None]) / om_a[:, None]
    for _ in range(4):
        th, om, _ = drive(t)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(om > 0, t - (th - theta_m) / om, t)
        t = np.clip(t, t_a[:, None], t_b[:, None])
    t[:, 0] = t_a
    t = np.where(idx >= cells[:, None], t_b[:, None], t)
    _, om, al = drive(t)

    # the ripple: periodic solution at the window's mean state (mid speed of the drive)
    p_mid = 0.5 * (p_a + p_b)
    om_mid = drive(0.5 * (t_a + t_b))[1][:, None]
    q_turn = om_mid * turn.q1
    pt = np.zeros_like(turn.q1)
    for _ in range(3):
        y = (p_mid[:, None] + pt - q_turn) / par.inertia
        force = curve(y)
        pt = _ripple(force, np.sum(turn.weight * force, axis=1), turn, om_mid)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(om_mid > 0, om / om_mid, 0.0)
    pt_nodes = _periodic_interp(pt, (u - u_a[:, None]) / step) * scale

    frac = (t - t_a[:, None]) / (t_b - t_a)[:, None]
    p_t = p_a[:, None] + frac * (p_b - p_a)[:, None]
    v = hull_velocity(p_t + pt_nodes, om * node.q1, par.inertia)
    with np.errstate(divide="ignore", invalid="ignore"):
        dt_du = np.where(om > 0, dthm / om, 0.0)
    h = np.diff(u, axis=1)
    mot, _ = _motion(curve, par, node, v, om, al, t, dt_du, h, last=cells)

    # mean speed from the distance identity y = [int p dt - (s - s_0)]/M_h
    int_pt = np.sum(0.5 * (pt_nodes[:, :-1] * dt_du[:, :-1] + pt_nodes[:, 1:] * dt_du[:, 1:]) * h, axis=1)
    rows = np.arange(nd)
    s_a = slider_offset(node.theta[:, 0], par.m[:, 0], par.r[:, 0], par.delta[:, 0])
    s_b = slider_offset(node.theta[rows, cells], par.m[:, 0], par.r[:, 0], par.delta[:, 0])
    speed_mean = (y_b - y_a + int_pt - (s_b - s_a)) / (par.inertia[:, 0] * (t_b - t_a))
    return _state_metrics(curve, par, kinks, mot, speed_mean, periodic=False)


@dataclass
class _NodeData:
    FIELDS = ("theta", "rho", "drho", "q1", "dq2")
    theta: np.ndarray
    rho: np.ndarray
    drho: np.ndarray
    q1: np.ndarray
    dq2: np.ndarray


def _periodic_interp(f, x):
    """Linear interpolation of periodic node samples f (N, n) at fractional node indices x (N, m)."""
    n = f.shape[1]
    i0 = np.floor(x).astype(int)
    s = x - i0
    rows = np.arange(f.shape[0])[:, None]
    return (1 - s) * f[rows, i0 % n] + s * f[rows, (i0 + 1) % n]
