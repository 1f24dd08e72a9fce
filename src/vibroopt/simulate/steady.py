"""Vectorised steady-state simulator: N designs at once, the optimiser's fitness function.

Method (docs/model.md; the time-domain yardstick is ``reference.py``)
-------------------------------------------------------------------------
Over one crank turn (T = 2 pi/omega_m, 20 ms) the total momentum p = M_h y' + q barely
changes, while the hull's time constant is seconds (M_h = (1 + a_m) m_tot =
``design.hull_inertia``). Write p = P + p~(phase), P the turn-mean momentum and p~ the small
zero-mean ripple. Then

    y'(phase) = (P + p~ - q)/M_h,     dp~/dt = -(F_id(y') - <F_id>),     dP/dt = -<F_id>,

with <.> the time mean over the turn.

- Steady state (``steady_`` metrics and the loads): <F_id>(V) = 0 with V = P/M_h, monotone
  in V, solved by a bracketed, safeguarded Newton iteration jointly with the fixed point
  for p~ (spectral: p~ is the periodic antiderivative of -(F - <F>)); coarse nodes first,
  then a few iterations on the full set, one design at a time in compiled code
  (``orbit_kernels``, numba, as the turn's nodes and the metrics of a sampled motion), so
  a row's result does not depend on the others in its chunk. This is the reference's
  converged periodic orbit.
- Transient (``distance_m`` and the window state): the turn-averaged equation
  dP/dt = -<F_id>(P, omega_m(t)), frozen omega_m inside a turn, integrated by classical
  RK4 on each smooth piece of the profile (breaks at the ramp corners and at the window's
  ends), with a step set per design by the hull's rate lambda = (d<F>/dV)/M_h, one design
  at a time in compiled code (``transient_kernels``, numba). Its <F> is
  the node rule without p~ (kink-corrected only for designs whose velocity leaves the drag
  table, the kink error once an RK4 step); the difference to the steady orbit's <F> (kink-corrected, with p~) is removed as
  a bias scaled by omega_m^2, so that the run settles on the steady orbit. The hull is usually still accelerating at the window: the window state comes
  from this transient, not from the steady state.
- ``distance_m`` = y(t_end) = [int P dt - (s(t_end) - s(0))]/M_h, ``motion.hull_displacement``
  (the exact identity; int p~ dt over the run is O(p~ T), negligible). The drive's stop is
  included; the coasting after t_end is not (y at the end of the profile).
- Window metrics (Eq. 7 literally on [t_a, t_b]): the motion is rebuilt on phase nodes over
  the window: P(t) the cubic Hermite through the RK4 states and rates at t_a and t_b, p~
  the ripples of the states at t_a and t_b interpolated in time, q, theta', theta'' from
  the drive at each node's time (one design at a time in compiled code, ``window_kernels``).
- Every metric uses the formulas of ``physics`` (q, the gear law, Eq. 2 and 3, loads, eta)
  on node samples; the means of P_av (Eq. 3) are the kinetic-energy change plus the drag
  work, as in the reference.

Neglected: theta''_m inside a turn of the averaged equation (the momentum form needs none;
the ramps change omega_m by T/ramp, 0.2 % a turn on 10 s ramps; the first-order effect on
the drift has zero turn mean); second order in p~.

Quadrature (``_quadrature``): uniform nodes in the crank angle theta_v (the gear law's
phase; d theta_m/d theta_v = 1/rho is a Poisson kernel in it), 64 a turn (more above
e = 0.85, where the rule's aliasing ~ e^n would show: ``node_count``), the trapezoidal rule
corrected for the kinks of the PCHIP drag table (its nodes, the v|v| extension; to third
order, for tables finer than the velocity change between nodes), and forward pieces
integrated to O(h^4) between the Hermite roots of y'.

Failures are values: every design gets a ``status`` ("ok"; "nan": a non-finite input or
result; "invalid": a value out of its domain, e.g. e >= 1; "no_bracket": the drag curve is
not increasing or has the wrong sign, so <F> = 0 has no bracket; "diverged": no
convergence; "beyond_validated_range": e above E_VALIDATED, where the method is not checked
against the reference) and NaN metrics when it is not "ok"; the batch goes on. Beside it,
``warnings`` lists the codes of ``metrics.WARNINGS`` that apply (the eta metrics are NaN
under "degenerate_forcing").
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

import numpy as np
import pandas as pd

from ..physics import loads, metrics
from ..physics.drag import DragCurve
from ..physics.drive import RAMP_SHAPES, drive_duration, drive_motion
from ..physics.gears import (crank_angle_of_half, crank_half_angle, crank_kinematics, crank_kinematics_of_half,
                             crank_sincos, gear_k, gear_ratio_of_cos)
from ..physics.motion import (hull_acceleration, hull_displacement, hull_velocity, relative_momentum_of_sums,
                              relative_momentum_rate_of_sums, rotor_shift, rotor_sums_of_crank)
from . import _quadrature as quad
from . import pool as _workers
from .pool import PARALLEL_MIN, workers
from .design import DOMAIN, Design, in_domain

#: phase nodes per turn: the periodic orbit, its metrics, the window
N_STEADY = 64
#: phase nodes per turn of the first, coarse Newton iterations
N_COARSE = 16
#: phase nodes per turn in the transient (every k-th of N_STEADY)
N_TRANSIENT = 64
#: the node rule's aliasing error at eccentricity e is about 3 e^n with n nodes a turn (the
#: time weight is a Poisson kernel in the crank angle): designs with e^N_STEADY above
#: ALIAS_TOL get n = ln(ALIAS_TOL)/ln(e) nodes, in multiples of N_COARSE (``node_count``)
ALIAS_TOL = 4e-5
#: largest eccentricity the fast path is validated for (against the reference, to 1e-3);
#: above it a design gets the status "beyond_validated_range"
E_VALIDATED = 0.95
#: drag tables with nodes closer than this [m/s] are beyond the validated range (a warning)
TABLE_SPACING_VALIDATED = 0.005
#: so are ramps of fewer crank turns than this, for the distance and the window (a warning):
#: over 1-5 turns the averaged transient is off by up to 6e-3
RAMP_TURNS_VALIDATED = 10
#: so is a hull that the drag settles quickly against a crank turn, lambda T above this
#: (lambda = |d<F>/dV|/M_h at the steady orbit, T = 2 pi/omega_m; the averaged transient
#: holds P over a turn): the distance is off by up to 0.032 lambda T (a warning)
HULL_RATE_TURN_VALIDATED = 0.03
#: largest RK4 step of the transient [s]
MAX_STEP_S = 2.5
#: RK4 step times the hull's rate lambda, at most [-]
STIFF_STEP = 0.5
#: RK4 steps per ramp, at least
RAMP_STEPS = 4
#: the RK4 steps in the hold after the window's end (only the distance reads them) are this
#: many times as long: the distance moves by <= 1.5e-5 (x4: 6e-4; the ramp's steps as well: 7e-4)
AFTER_WINDOW_STRETCH = 2.0
#: Newton/fixed-point tolerance on V and p~/M_h [m/s], relative to 1 + |V|
TOL = 1e-6
#: the same for the coarse start
COARSE_TOL = 1e-3
MAX_ITER = 50
#: kink correction in the transient's <F> for every row: off (the bias does it near the
#: steady state; it costs 2.7x), "ends" (v = 0 and the table's ends) or "all"
TRANSIENT_KINKS = False
#: the same for the rows whose steady orbit leaves the drag table (the extension's kink)
OUTSIDE_KINKS = "ends"
#: drag tables with nodes closer than this [m/s] get the kink correction at every node in
#: the transient of the rows that leave the table (the bias alone leaves up to 2e-2 on eta_E)
FINE_TABLE = 0.5
#: rows per block of the window's reconstruction (~140 kB a row)
WINDOW_BLOCK = 512

STATUS_OK = "ok"
STATUS_BEYOND = "beyond_validated_range"
#: the column of semicolon-separated warning codes (``metrics.WARNINGS``)
WARNINGS = "warnings"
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
        Most designs per vectorised block; bounds the working memory (about 26 kB a
        design, ~105 MB at the default, per worker). Large batches are cut into smaller
        chunks so that every worker gets some; results do not depend on the chunking.
    progress : callable(int), optional
        Called after each chunk (in order) with the number of designs it held.

    Returns
    -------
    pandas.DataFrame indexed 0..N-1. ``status`` is "ok" or a reason code; metrics of rows
    that are not "ok" are NaN. Never raises for a bad design.

    Batches of at least ``PARALLEL_MIN`` designs run on ``workers()`` processes of a
    pool started once per process (forkserver: safe with threads running), unless the
    caller is itself a worker process (then in process); designs on isolators too (their
    frame is ``isolated.evaluate``'s).
    """
    n = design.n
    n_workers = workers() if n >= PARALLEL_MIN else 1
    bounds = _bounds(n, chunk_size, n_workers)
    if design.isolator is not None:  # the drive on vibration isolators (docs/isolator.md)
        if n_workers == 1:
            from . import isolated

            return isolated.evaluate(design, design.isolator, transient=transient, chunk_size=chunk_size,
                                     progress=progress)
        frames = []
        for frame, (start, stop) in zip(_chunks(design, bounds, transient, n_workers, _isolated_chunk_job), bounds):
            frames.append(frame)
            if progress is not None:
                progress(stop - start)
        return pd.concat(frames, ignore_index=True)
    out = {name: np.full(n, np.nan) for name in metrics.METRIC_NAMES}
    out[WARNINGS] = np.full(n, "", dtype=object)
    status = np.empty(n, dtype=object)
    for (values, st), (start, stop) in zip(_chunks(design, bounds, transient, n_workers), bounds):
        for name, v in values.items():
            out[name][start:stop] = v
        status[start:stop] = st
        if progress is not None:
            progress(stop - start)
    frame = pd.DataFrame(out, columns=list(metrics.METRIC_NAMES), copy=False)
    frame["status"] = status
    frame[WARNINGS] = out[WARNINGS]
    return frame


def _bounds(n, chunk_size, n_workers):
    """(start, stop) of each chunk: at most ``chunk_size`` designs, and on ``n_workers`` > 1
    a whole number of equal chunks a worker (at least two each)."""
    chunk_size = max(int(chunk_size), 1)
    if n_workers > 1:
        n_chunks = -(-max(-(-n // chunk_size), 2 * n_workers) // n_workers) * n_workers
        chunk_size = -(-n // n_chunks)
    return [(start, min(start + chunk_size, n)) for start in range(0, n, chunk_size)]


def _chunk_job(args):
    design, transient = args
    return _evaluate_chunk(design, transient)


def _isolated_chunk_job(args):
    """A chunk of designs on isolators: ``isolated.evaluate``'s frame (its rows do not depend
    on the chunk)."""
    from . import isolated

    design, transient = args
    return isolated.evaluate(design, design.isolator, transient=transient)


def _chunks(design, bounds, transient, n_workers, job=_chunk_job):
    """``job``'s result of each chunk in order (``_chunk_job``: (values, status)): in
    process, or on the worker pool.

    A chunk is sent to a worker as its own rows (pickling 4096 rows takes ~1 ms, their
    evaluation seconds). An interrupt stops the pool (quietly) and propagates.
    """
    if n_workers > 1 and len(bounds) > 1:
        pool = _workers.get(n_workers)
        jobs = ((design.take(slice(start, stop)), transient) for start, stop in bounds)
        try:
            yield from pool.imap(job, jobs)
        except BaseException:  # also GeneratorExit: the caller stopped before the end
            _workers.stop()
            raise
        return
    for start, stop in bounds:
        yield job((design.take(slice(start, stop)), transient))


# ----------------------------------------------------------------------------------------
# one chunk

@dataclass
class _Params:
    """The numeric fields of a chunk as (N, 1) columns, plus derived constants."""

    m: np.ndarray          # rotor mass (one of two) [kg]
    r: np.ndarray          # crank radius [m]
    delta: np.ndarray      # phase between the cranks [rad]
    e: np.ndarray          # gear eccentricity [-]
    e_node: np.ndarray     # eccentricity of the node map theta_m(u) of _quadrature [-]
    psi: np.ndarray        # gear phase [rad]
    omega: np.ndarray      # steady drive speed [rad/s]
    inertia: np.ndarray    # M_h [kg]
    part_mass: np.ndarray  # m_p [kg]


def _params(design):
    col = lambda a: np.asarray(a, dtype=float)[:, None]
    return _Params(
        m=col(design.rotor_mass), r=col(design.radius), delta=col(design.phase_delta),
        e=col(design.eccentricity), e_node=col(quad.node_eccentricity(design.eccentricity)),
        psi=col(design.gear_phase), omega=col(design.speed), inertia=col(design.hull_inertia),
        part_mass=col(loads.part_mass(design.rotor_mass, design.n_split)))


def _curve_rows_ok(curve):
    """Per curve: finite, F of the sign of v and increasing (else <F> = 0 has no bracket)."""
    f = curve.force
    finite = np.all(np.isfinite(f), axis=1)
    with np.errstate(invalid="ignore"):
        shape = np.all(np.sign(f) == np.sign(curve.velocity), axis=1) & np.all(np.diff(f, axis=1) > 0, axis=1)
    return finite, shape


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
    curve_finite, curve_shape = (np.broadcast_to(a, (n,)) for a in _curve_rows_ok(design.drag))
    status[~(finite & curve_finite)] = "nan"
    with np.errstate(invalid="ignore"):
        valid = np.all([in_domain(name, getattr(design, name)) for name in DOMAIN], axis=0)
        valid &= ((design.hull_inertia > 0) & (design.window_end > design.window_start)
                  & (design.window_end <= design.duration) & np.isin(design.ramp_shape, RAMP_SHAPES))
    status[(status == STATUS_OK) & ~valid] = "invalid"
    status[(status == STATUS_OK) & ~curve_shape] = "no_bracket"
    status[(status == STATUS_OK) & (design.eccentricity > E_VALIDATED)] = STATUS_BEYOND
    return status


def _sanitised(design, bad):
    """The chunk with failed rows replaced by a harmless stand-in (so the batch runs on)."""
    if not bad.any():
        return design
    stand_in = dict(vessel_mass=1000.0, rotor_mass=100.0, radius=0.1, eccentricity=0.0,
                    gear_phase=0.0, speed=100.0, added_mass_coeff=0.0, phase_delta=np.pi,
                    n_split=1.0, ramp_up=1.0, steady=1.0, ramp_down=1.0, window_start=1.0,
                    window_end=1.1, dynamic_load_rating=1.0, static_load_rating=1.0,
                    limiting_speed=1.0)
    kw = {}
    for name, value in stand_in.items():
        a = np.array(getattr(design, name), dtype=float)
        a[bad] = value
        kw[name] = a
    shape = np.array(design.ramp_shape, dtype=object)
    shape[bad] = "linear"
    kw["ramp_shape"] = shape
    drag = design.drag
    finite, good = _curve_rows_ok(drag)
    if not np.all(finite & good):
        v = drag.velocity
        force = np.array(drag.force, dtype=float)
        force[~(finite & good)] = v * np.abs(v)  # a stand-in curve where the row's is broken
        kw["drag"] = DragCurve(v, force, source=drag.source, validate=False)
    return design.replace(**kw)


def node_count(eccentricity):
    """Phase nodes a turn per design: N_STEADY, or ln(ALIAS_TOL)/ln(e_n) where that is more."""
    e_n = quad.node_eccentricity(np.clip(np.nan_to_num(np.asarray(eccentricity, dtype=float)), 0.0, E_VALIDATED))
    with np.errstate(divide="ignore"):
        need = np.log(ALIAS_TOL) / np.log(e_n)
    return np.maximum(N_STEADY, N_COARSE * np.ceil(need / N_COARSE - 1e-9)).astype(int)


def _evaluate_chunk(design, transient):
    """(metric arrays with the warnings, status array) of one chunk: rows by node count."""
    nodes = node_count(design.eccentricity)
    sizes = np.unique(nodes)
    if sizes.size == 1:
        return _evaluate_nodes(design, transient, int(sizes[0]))
    values, status = {}, np.empty(design.n, dtype=object)
    for k in sizes:
        rows = np.flatnonzero(nodes == k)
        part, st = _evaluate_nodes(design.take(rows), transient, int(k))
        for name, v in part.items():
            values.setdefault(name, np.full(design.n, np.nan, dtype=v.dtype))[rows] = v
        status[rows] = st
    return values, status


def _evaluate_nodes(design, transient, n_nodes):
    """(metric arrays with the warnings, status array) of rows that share a node count."""
    status = _check(design)
    design = _sanitised(design, status != STATUS_OK)
    par = _params(design)
    curve = design.drag
    with np.errstate(all="ignore"):  # failed rows are flagged below, not warned about
        kinks = _kinks(curve)
        turn = _turn(par, n_nodes)
        orbit = _solve_orbit(curve, turn, par, kinks)
        status = np.where((status == STATUS_OK) & ~orbit.converged, "diverged", status)
        values = _steady_metrics(curve, turn, par, kinks, orbit, design)
        if transient:
            values.update(_transient_metrics(curve, turn, par, kinks, orbit, design))
    checked = [k for k in values if k.startswith(metrics.STEADY) or (transient and k in metrics.STATE_METRICS)]
    finite = np.all([np.isfinite(values[k]) for k in checked], axis=0)
    status = np.where((status == STATUS_OK) & ~finite, "nan", status)
    failed = status != STATUS_OK
    flags = metrics.warning_flags(values, design.limiting_speed * _RPM, design.dynamic_load_rating,
                                  metrics.power_scale(design.rotor_mass, design.radius, design.speed))
    for k in metrics.ETA_METRICS:  # ratios of round-off, not efficiencies
        if k in values:
            values[k] = np.where(flags["degenerate_forcing"], np.nan, values[k])
    for k in values:
        values[k] = np.where(failed, np.nan, values[k])
    flags = {k: f & ~failed for k, f in flags.items()}  # a failed row's figures are a stand-in's
    flags["beyond_validated_range"] = (status == STATUS_BEYOND) | (
        ~failed & beyond_validated(design, curve, orbit.slope, transient))
    values[WARNINGS] = metrics.warning_text(flags)
    return values, status


def beyond_validated(design, curve, slope, transient):
    """Rows the fast path evaluates outside its validated range (``beyond_validated_range``):
    a drag table finer than TABLE_SPACING_VALIDATED; with the transient, ramps of fewer than
    RAMP_TURNS_VALIDATED turns (it freezes omega_m inside a turn) or a hull the drag settles
    within a few turns (it holds P over a turn: lambda T > HULL_RATE_TURN_VALIDATED)."""
    fine = _table_spacing(curve) < TABLE_SPACING_VALIDATED * (1.0 - 1e-6)
    short_ramps = transient & (np.minimum(design.ramp_up, design.ramp_down) < RAMP_TURNS_VALIDATED * design.period)
    with np.errstate(invalid="ignore"):
        quick_hull = transient & (hull_rate_turn(slope, design) > HULL_RATE_TURN_VALIDATED)
    return fine | short_ramps | quick_hull


def hull_rate_turn(slope, design):
    """lambda T = |d<F>/dV|/M_h * 2 pi/omega_m [-]: the share of a mean-speed change the drag
    removes in one crank turn (``slope``: d<F>/dV at the steady orbit [N s/m], per design)."""
    return np.abs(slope) / design.hull_inertia * design.period


def _table_spacing(curve):
    """The drag table's finest node spacing [m/s]."""
    return float(np.min(np.diff(curve.velocity)))


def _rows_of(obj, rows, n_all):
    """A dataclass of per-design arrays (_Params, _Turn, _Drive, _Kinks) restricted to rows."""
    if rows.size == n_all:
        return obj
    return type(obj)(**{k: (v[rows] if isinstance(v, np.ndarray) and v.ndim and v.shape[0] == n_all else v)
                        for k, v in vars(obj).items()})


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

    u: np.ndarray        # phase nodes [rad] ((1, n) when shared by all rows)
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
    nd = par.e.shape[0]
    u = quad.turn_nodes(n)[None, :]
    if offset is not None:
        u = offset[:, None] + u
    # one block: numpy asks for huge pages above 4 MB (eight 2 MB arrays at 4096 rows: ~4000 page faults)
    fields = list(np.empty((8, nd, n)))
    col = _column
    orbit_module().turn_rows(np.zeros(nd) if offset is None else col(offset), offset is None, col(par.e_node), col(par.e),
                             col(par.psi), col(par.m), col(par.r), col(par.delta), *fields)
    theta_m, dthm, weight, theta, rho, drho, q1, dq2 = fields
    return _Turn(u, theta_m, dthm, weight, theta, rho, drho, q1, dq2)


def _column(a):
    """A per-design (N,) or (N, 1) array as a contiguous float (N,) array for the kernels."""
    return np.ascontiguousarray(np.reshape(a, -1), dtype=float)


def orbit_module():
    """The fast path's steady-state kernels (``orbit_kernels``): compiled once (~1 min), cached on disk."""
    from .compiled import _modules
    if "orbit" in _modules:  # built: three calls a chunk, ~0.3 ms each to rebuild the lists below
        return _modules["orbit"]
    import types

    from ..physics import drag as _drag
    from . import orbit_kernels, transient_kernels as tk
    from .compiled import _generated_module

    roots = (crank_angle_of_half, gear_ratio_of_cos, crank_half_angle, crank_sincos, crank_kinematics_of_half,
             rotor_shift, rotor_sums_of_crank, relative_momentum_of_sums, relative_momentum_rate_of_sums,
             hull_velocity, hull_acceleration, loads.crank_torque, loads.input_power, loads.motor_torque,
             loads.bearing_load, _drag._hermite, _drag._hermite_slope, quad.hermite_value, quad.hermite_slope,
             quad.hermite_curvature, quad._bernoulli2, quad._bernoulli3, quad._bernoulli4, tk.table_drag,
             tk.table_drag_slope, tk.bisect, tk.scalar_hermite_root, tk.turn_kink_error)
    # five entries, everything else inlined into them: a worker process loads five functions
    # from numba's cache (~0.1 s each), not thirty
    entries = ("turn_rows", "orbit_rows", "state_rows", "steady_rows", "state_row")
    inlined = tuple(name for name, fn in vars(orbit_kernels).items() if isinstance(fn, types.FunctionType)
                    and fn.__module__ == orbit_kernels.__name__ and name not in entries)
    return _generated_module("orbit", roots, orbit_kernels, inlined, entries, inline_roots=True)


def _ripple(force, mean_force, turn, omega):
    """p~ [kg m/s]: zero-time-mean periodic solution of dp~/dt = -(F - <F>) on the nodes."""
    with np.errstate(divide="ignore", invalid="ignore"):
        pt = -quad.antiderivative((force - mean_force[:, None]) * turn.dthm) / omega
    pt = np.where(np.isfinite(pt), pt, 0.0)
    return pt - np.sum(turn.weight * pt, axis=1, keepdims=True)


# ----------------------------------------------------------------------------------------
# the drag table's kinks

@dataclass
class _Kinks:
    """Nodes of the drag table and the jumps of G' and G'' there, (n_curves, K).

    For G = F (mean drag, input power), G = F v (drag power) and the forward drag power
    (F v where v > 0: only the table's nodes at v > 0; F v is smooth through v = 0).
    """

    knots: np.ndarray
    force1: np.ndarray
    force2: np.ndarray
    power1: np.ndarray
    power2: np.ndarray
    forward1: np.ndarray
    forward2: np.ndarray
    force3: np.ndarray
    power3: np.ndarray
    forward3: np.ndarray

    FIELDS = ("force1", "force2", "power1", "power2", "forward1", "forward2", "force3", "power3", "forward3")


def _kinks(curve):
    knots = curve.velocity
    j1, j2, j3 = quad.kink_jumps(curve)
    # the drag power G = F v: its k-th derivative jumps by v [F^(k)] + k [F^(k-1)]
    p1, p2, p3 = j1 * knots, j2 * knots + 2.0 * j1, j3 * knots + 3.0 * j2
    ahead = lambda a: np.where(knots > 0, a, 0.0)
    return _Kinks(knots, j1, j2, p1, p2, ahead(p1), ahead(p2), j3, p3, ahead(p3))


def _kinks_rows(kinks, rows, n_all, which="all"):
    """The kink tables for some rows (for "ends" only v = 0 and the table's ends)."""
    pick = lambda a: a[rows] if a.shape[0] == n_all and rows.size < n_all else a
    cols = slice(None)
    if which == "ends":
        k = kinks.knots
        cols = np.flatnonzero((k == k[0]) | (k == 0) | (k == k[-1]))
    return _Kinks(kinks.knots[cols], *(pick(getattr(kinks, f))[:, cols] for f in _Kinks.FIELDS))


# ----------------------------------------------------------------------------------------
# periodic orbit

@dataclass
class _Orbit:
    speed: np.ndarray      # V = mean hull speed [m/s], (N,)
    ripple: np.ndarray     # p~ on the nodes [kg m/s], (N, n)
    converged: np.ndarray  # (N,) bool
    slope: np.ndarray      # d<F>/dV at the solution [N s/m], (N,)
    iterations: int
    outside: np.ndarray = None  # (N,) bool: y' leaves the drag table somewhere


def _bracketed_newton(v, mean, slope, lo, hi):
    """One safeguarded Newton step on <F>(v) = 0 per row: (v_new, lo, hi).

    The bracket [lo, hi] shrinks to v on the side the sign of the mean drag <F> [N] rules
    out (<F> grows with v); the Newton step v - <F>/slope (slope = d<F>/dv [N s/m]) is
    taken inside it, else the bracket's midpoint (bisection).
    """
    lo = np.where(mean <= 0, np.maximum(lo, v), lo)
    hi = np.where(mean >= 0, np.minimum(hi, v), hi)
    with np.errstate(divide="ignore", invalid="ignore"):
        v_new = v - mean / slope
    inside = (v_new >= lo) & (v_new <= hi) & np.isfinite(v_new)
    return np.where(inside, v_new, 0.5 * (lo + hi)), lo, hi


def _solve_orbit(curve, turn, par, kinks=None, speed0=None, ripple0=None, tol=None):
    """Converged periodic orbit at constant omega_m: <F(y')> = 0 jointly with p~.

    A coarse solve on every k-th node gives the start (unless ``speed0`` and ``ripple0`` are
    given); then safeguarded Newton steps in V (bracket [-max w, -min w] with
    w = (p~ - q)/M_h: there every y' has one sign, so <F> changes sign inside for any drag
    curve) interleaved with p~ updates, each row until its own convergence; finally one
    Newton step on the kink-corrected <F>. Row by row in compiled code
    (``orbit_kernels.orbit_rows``).
    """
    nd, n = turn.q1.shape
    tol = TOL if tol is None else tol
    stride = n // N_COARSE if speed0 is None and n > N_COARSE and n % N_COARSE == 0 else 0
    speed = np.zeros(nd) if speed0 is None else np.array(speed0, dtype=float)
    ripple = np.zeros((nd, n)) if ripple0 is None else np.array(ripple0, dtype=float)
    coarse = n // stride if stride else 1
    if kinks is None:
        levels, jumps = np.zeros(1), (np.zeros((1, 1)),) * 3
    else:
        levels, jumps = kinks.knots, (kinks.force1, kinks.force2, kinks.force3)
    slope, iterations = np.empty(nd), np.zeros(nd, dtype=np.int64)
    converged, outside = np.zeros(nd, dtype=bool), np.zeros(nd, dtype=bool)
    node = lambda a: np.ascontiguousarray(a, dtype=float)
    orbit_module().orbit_rows(
        node(turn.q1), node(turn.weight), node(turn.dthm), node(turn.dq2), _column(par.omega), _column(par.inertia),
        stride, *_table(curve), node(levels), *(node(a) for a in jumps), _antiderivative(n), _antiderivative(coarse),
        _resampling(coarse, n), tol, COARSE_TOL, MAX_ITER, kinks is not None, speed, ripple, slope, converged,
        iterations, outside)
    return _Orbit(speed, ripple, converged, slope, int(iterations.max(initial=0)), outside)


def _table(curve):
    """The drag table for the kernels: grid, forces, node slopes (C, K), spacings."""
    node = lambda a: np.ascontiguousarray(a, dtype=float)
    return node(curve.velocity), node(curve.force), node(curve._slope), node(curve._h)


@functools.lru_cache(maxsize=None)
def _antiderivative(n):
    """``quad.antiderivative`` as an (n, n) operator on rows of samples (g @ A)."""
    return np.ascontiguousarray(quad.antiderivative(np.eye(n)))


@functools.lru_cache(maxsize=None)
def _resampling(m, n):
    """``quad.resample_periodic`` from m to n nodes as an (m, n) operator (f @ R)."""
    return np.ascontiguousarray(quad.resample_periodic(np.eye(m), n))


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
    wrap: np.ndarray | bool = True  # rows whose nodes span whole turns (start and end in phase)

    @property
    def dv(self):
        return self.accel * self.dt_du


def _state_metrics(curve, par, kinks, mot, speed_mean, periodic, prefix=""):
    """The six STATE_METRICS from a sampled motion over [t_0, t_1].

    speed_mean [m/s] comes from the exact distance identity. The mean of Eq. 3's
    P_av = M_h y' y'' + F y' is the kinetic-energy change over the span plus the drag work
    (the first term integrates exactly, as in the reference). Integrals are the
    trapezoidal rule in u with the time density dt/du (with the Gregory end terms of
    ``quad.cell_integrals`` on a window that is not whole turns), less the kink error of
    the drag terms (``quad.Crossings.kink_error``); P_md is ``quad.forward_power``. Row by
    row in compiled code (``orbit_kernels.state_rows``).
    """
    nd, m1 = mot.v.shape
    last = np.full(nd, m1 - 1) if mot.last is None else mot.last
    wrap = np.broadcast_to(np.asarray(mot.wrap, dtype=bool), (nd,))
    node = lambda a: np.ascontiguousarray(np.broadcast_to(a, (nd, m1)), dtype=float)
    out = np.empty((nd, 3))
    orbit_module().state_rows(
        node(mot.v), node(mot.dv), node(mot.force), node(mot.power_in), node(mot.q), node(mot.t), node(mot.dt_du),
        np.ascontiguousarray(np.broadcast_to(mot.h, (nd, m1 - 1)), dtype=float),
        np.ascontiguousarray(last, dtype=np.int64), np.ascontiguousarray(wrap), bool(periodic),
        _column(par.inertia), *_table(curve), *_kink_tables(kinks), *_RULES, out)
    return _state_dict(curve, speed_mean, out[:, 0], out[:, 1], out[:, 2], prefix)


#: the kernels' quadrature constants: whole-interval weights of the local cubics, Gauss points
_RULES = (np.ascontiguousarray(quad._WHOLE), quad._GAUSS_X, quad._GAUSS_W)


def _kink_tables(kinks):
    """Knots and the jumps for G = F v, F and the forward F v (``_Kinks``), for the kernels."""
    node = lambda a: np.ascontiguousarray(a, dtype=float)
    return (node(kinks.knots),) + tuple(node(getattr(kinks, f)) for f in (
        "power1", "power2", "power3", "force1", "force2", "force3", "forward1", "forward2", "forward3"))


def _state_dict(curve, speed_mean, p_mean, p_in, p_fwd, prefix):
    """STATE_METRICS by name from the mean speed [m/s] and the mean powers [W]."""
    return {
        prefix + "speed_mean_m_s": speed_mean,
        prefix + "power_mean_kW": p_mean / 1e3,
        prefix + "power_input_mean_kW": p_in / 1e3,
        prefix + "power_forward_kW": p_fwd / 1e3,
        prefix + "eta_paper": metrics.eta_paper(p_fwd, p_mean),
        prefix + "eta_effective": metrics.eta_effective(curve(speed_mean), speed_mean, p_mean),
    }


def _steady_metrics(curve, turn, par, kinks, orbit, design):
    """``steady_`` state metrics and the loads over the converged period.

    Row by row in compiled code (``orbit_kernels.steady_rows``): the motion on the turn's
    nodes, its state metrics (``_state_metrics`` on the closed turn), the peaks
    (``quad.periodic_peak``, ``quad.periodic_peak_hermite``), the time outside the table
    (``quad.positive_fraction``) and the bearing load at the nodes.
    """
    from . import orbit_kernels as ok

    nd, n = turn.q1.shape
    node = lambda a: np.ascontiguousarray(a, dtype=float)
    res, bearing = np.empty((nd, ok.N_STEADY_OUT)), np.empty((nd, n))
    col = _column
    orbit_module().steady_rows(
        node(turn.theta_m), node(turn.dthm), node(turn.weight), node(turn.theta), node(turn.rho), node(turn.drho),
        node(turn.q1), node(turn.dq2), col(par.omega), col(par.inertia), col(par.m), col(par.r), col(par.delta),
        col(par.part_mass), col(orbit.speed), node(orbit.ripple), *_table(curve), *_kink_tables(kinks), *_RULES,
        res, bearing)
    out = _state_dict(curve, res[:, ok.S_SPEED], res[:, ok.S_POWER], res[:, ok.S_POWER_IN], res[:, ok.S_FORWARD],
                      metrics.STEADY)
    # ISO 281 weights the load by the bearing's revolutions: d theta_v = rho d theta_m
    equivalent = loads.equivalent_dynamic_load(bearing, turn.rho * turn.dthm, design.bearing_life_exponent[:, None])
    out.update(load_metrics(design, res, ok, equivalent))
    return out


def load_metrics(design, res, cols, equivalent):
    """The peaks, ranges and bearing figures of a steady turn: ``res`` (N, ...) the kernels'
    per-design results at the columns of ``cols`` (a kernel module's ``S_`` indices),
    ``equivalent`` the bearing's equivalent dynamic load [N] (ISO 281)."""
    peak = res[:, cols.S_BEARING_PEAK]
    safety = loads.static_safety(design.static_load_rating, peak)
    return {
        "hull_accel_peak_m_s2": res[:, cols.S_ACCEL_PEAK],
        "hull_speed_min_m_s": res[:, cols.S_SPEED_MIN],
        "hull_speed_max_m_s": res[:, cols.S_SPEED_MAX],
        "time_outside_data_frac": res[:, cols.S_OUTSIDE],
        "crank_speed_peak_rpm": design.speed / gear_k(design.eccentricity) * _RPM,
        "motor_torque_peak_Nm": res[:, cols.S_TORQUE_PEAK],
        "bearing_load_peak_N": peak,
        "bearing_load_mean_N": res[:, cols.S_BEARING_MEAN],
        "bearing_load_equivalent_N": equivalent,
        "bearing_static_safety": safety,
        "bearing_life_L10h": loads.bearing_life_hours(design.dynamic_load_rating, equivalent,
                                                      design.speed * _RPM, design.bearing_life_exponent, safety),
    }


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


def run_marks(design):
    """(marks, end): each design's times 0, the hold's start and end, the run's end, t_a and
    t_b [s], shape (N, 6), and the run's end (N,)."""
    up, hold, down = design.ramp_up, design.steady, design.ramp_down
    end = drive_duration(up, hold, down)
    marks = np.stack([np.zeros(design.n), up, up + hold, end, design.window_start, design.window_end], axis=1)
    return marks, end


def step_level(slope, inertia):
    """The RK4 step per design, as halvings of MAX_STEP_S: the hull's rate lambda =
    (d<F>/dV)/M_h at the steady orbit (about the largest along the run), h <= STIFF_STEP/lambda."""
    with np.errstate(invalid="ignore", divide="ignore"):
        level = np.ceil(np.log2(np.maximum(MAX_STEP_S * np.abs(slope) / inertia / STIFF_STEP, 1.0)))
    return np.clip(np.nan_to_num(level, nan=0.0), 0, 8).astype(int)


def _transient_metrics(curve, turn, par, kinks, orbit, design):
    """``distance_m`` and the window state from the turn-averaged run."""
    drive = _Drive.of(design)
    nd = design.n
    marks, end = run_marks(design)
    level = step_level(orbit.slope, par.inertia[:, 0])
    # rows whose steady orbit leaves the drag table: the v|v| extension's kink in F' costs
    # the node rule O(h^2) and moves with the state, so their transient <F> is corrected too
    outside = orbit.outside if TRANSIENT_KINKS is False else np.ones(nd, dtype=bool)
    # with a fine table every node it crosses moves with the state, not only the ends
    outside_kinks = TRANSIENT_KINKS or ("all" if _table_spacing(curve) < FINE_TABLE else OUTSIDE_KINKS)
    steps = _rk_steps(marks, drive, MAX_STEP_S / 2.0**level, design.window_end)
    at = _run(curve, turn, kinks, orbit, drive, marks, steps, outside, outside_kinks, par.inertia[:, 0])
    p_at, y_at, r_at = at

    th_end = crank_kinematics(drive(end)[0], 1.0, 0.0, design.eccentricity, design.gear_phase)[0]
    c = lambda a: a[:, 0]
    distance = hull_displacement(y_at[:, 3], th_end, design.gear_phase, c(par.m), c(par.r),
                                 c(par.delta), c(par.inertia))
    out = {"distance_m": distance}
    # the window: rows of whole turns in the hold (the usual window) apart from the others
    # and by their number of nodes (so that no row is padded and a row's result does not
    # depend on its chunk), in blocks that bound the memory (~5 turns of nodes a row)
    # (the rows' window times stand in for the design: a Design.take costs ~1 ms)
    span = _Span(design.window_start, design.window_end)
    layout = _window_layout(par, span, drive, turn.n)
    key = 2 * layout["cells"] + layout["tiled"]
    window = {}
    for k in np.unique(key):
        group = np.flatnonzero(key == k)
        for start in range(0, group.size, WINDOW_BLOCK):
            rows = group[start:start + WINDOW_BLOCK]
            sub = _rows_of(par, rows, nd), _rows_of(span, rows, nd), _rows_of(drive, rows, nd)
            res = _window_metrics(curve if curve.n_curves == 1 or rows.size == nd else curve.take(rows), sub[0],
                                  _kinks_rows(kinks, rows, nd), sub[1], sub[2], turn.n,
                                  p_at[rows, 4:6], y_at[rows, 4:6], r_at[rows, 4:6],
                                  {k: a[rows] for k, a in layout.items()})
            for name, val in res.items():
                window.setdefault(name, np.full(nd, np.nan))[rows] = val
    out.update(window)
    return out


def _rk_steps(marks, drive, max_step, after=None):
    """RK4 steps on each piece between the sorted marks, per row (N, n_marks - 1).

    At most ``max_step`` [s] (per row), and at least RAMP_STEPS a ramp, where omega_m changes;
    the hold's pieces from ``after`` on [s] (per row: the window's end, after which only the
    distance reads the run) take steps AFTER_WINDOW_STRETCH times as long.
    """
    bp = np.sort(marks, axis=1)
    t0, t1 = bp[:, :-1], bp[:, 1:]
    hold_start, hold_end = (drive.up)[:, None], (drive.up + drive.hold)[:, None]
    on_up, on_down = t1 <= hold_start + 1e-12, t0 >= hold_end - 1e-12
    ramp = np.where(on_up, drive.up[:, None], drive.down[:, None])
    cap = np.broadcast_to(np.asarray(max_step, dtype=float).reshape(-1, 1), t0.shape)
    h = np.where(on_up | on_down, np.minimum(cap, ramp / RAMP_STEPS), cap)
    if after is not None:
        h = np.where((t0 >= after[:, None] - 1e-12) & ~(on_up | on_down), AFTER_WINDOW_STRETCH * h, h)
    return np.maximum(np.ceil((t1 - t0) / h - 1e-9), 1).astype(int)


def _run(curve, turn, kinks, orbit, drive, marks, steps, kinked, which, inertia):
    """RK4 on dP/dt = -<F>(P, omega_m(t)) and int P dt over the marks' pieces, in compiled code.

    ``steps``: the RK4 steps of each piece per row; ``kinked``: the rows whose <F> is
    kink-corrected at the table's nodes ``which`` ("ends" or "all"). Returns P, int P dt
    and dP/dt (at the start of the piece from each mark) at the marks, (3, N, n_marks).
    Each row is integrated on its own (its result does not depend on the others).
    """
    from .compiled import transient_module
    from . import transient_kernels as tk

    nd = marks.shape[0]
    turn = turn.every(max(N_STEADY // N_TRANSIENT, 1))
    order = np.argsort(marks, axis=1, kind="stable")
    bp = np.take_along_axis(marks, order, axis=1)
    rows = np.zeros((nd, tk.N_ROW))
    rows[:, tk.R_SPEED], rows[:, tk.R_UP], rows[:, tk.R_HOLD] = drive.speed, drive.up, drive.hold
    rows[:, tk.R_DOWN], rows[:, tk.R_COSINE] = drive.down, drive.cosine
    rows[:, tk.R_INERTIA], rows[:, tk.R_ORBIT_SPEED] = inertia, orbit.speed
    rows[:, tk.R_KINKS] = kinked
    kn = _kinks_rows(kinks, np.arange(nd), nd, which)
    node = lambda a: np.ascontiguousarray(np.broadcast_to(a, (nd, turn.n)), dtype=float)
    table = lambda a: np.ascontiguousarray(a, dtype=float)
    out = np.zeros((3,) + bp.shape)
    transient_module().transient_run(
        rows, table(bp), np.ascontiguousarray(steps, dtype=np.int64), node(turn.q1), node(turn.weight),
        node(turn.dthm), node(turn.dq2), table(curve.velocity), table(curve.force),
        table(curve._slope), table(curve._h), table(kn.knots), table(kn.force1), table(kn.force2),
        table(kn.force3), out)
    inv = np.argsort(order, axis=1)
    return np.stack([np.take_along_axis(a, inv, axis=1) for a in out])


@dataclass
class _Span:
    """Each design's window [t_a, t_b] [s] (what the window's functions read of a Design)."""

    window_start: np.ndarray
    window_end: np.ndarray

    @property
    def n(self):
        return self.window_start.shape[0]


@dataclass
class _NodeData:
    FIELDS = ("theta", "rho", "drho", "q1", "dq2")
    theta: np.ndarray
    rho: np.ndarray
    drho: np.ndarray
    q1: np.ndarray
    dq2: np.ndarray


def _window_metrics(curve, par, kinks, design, drive, n, p_ab, y_ab, r_ab, layout=None):
    """The window state on [t_a, t_b] from the transient's P, int P dt and dP/dt at t_a, t_b."""
    mot, speed_mean = _window_motion(curve, par, design, drive, n, p_ab, y_ab, r_ab, layout)
    return _state_metrics(curve, par, kinks, mot, speed_mean, periodic=False)


def _window_motion(curve, par, design, drive, n, p_ab, y_ab, r_ab, layout=None):
    """(_Motion, mean speed [m/s]) on the window's nodes, rebuilt in compiled code (``window_kernels``).

    Nodes: uniform in u from the window's phase u_a to u_b, about n a turn (the periodic
    nodes shifted to u_a when the window is whole turns). On them
    y' = (P(t) + p~ - q)/M_h with P(t) the cubic Hermite through the RK4 states and rates
    at the ends (the hull's acceleration changes over the window), p~ the ripples of the
    periodic solutions at the states at t_a and t_b (the ripple follows the state: with the
    hull still accelerating, it changes over the window), linear in time between them
    (scaled with omega_m(t) on a ramp), and q, theta', theta'' from the drive at each
    node's time (theta_m(t) inverted by Newton steps off the hold). ``layout``: the rows'
    ``_window_layout`` (computed when not given).
    """
    from . import window_kernels as wk

    nd = design.n
    lay = _window_layout(par, design, drive, n) if layout is None else layout
    cells = lay["cells"]
    width = int(cells.max()) + 1
    rows = np.zeros((nd, wk.N_WINDOW))
    columns = {
        wk.W_SPEED: drive.speed, wk.W_UP: drive.up, wk.W_HOLD: drive.hold, wk.W_DOWN: drive.down,
        wk.W_COSINE: drive.cosine, wk.W_ECC: par.e[:, 0], wk.W_ECC_NODE: par.e_node[:, 0], wk.W_PSI: par.psi[:, 0],
        wk.W_MASS: par.m[:, 0], wk.W_RADIUS: par.r[:, 0], wk.W_DELTA: par.delta[:, 0],
        wk.W_INERTIA: par.inertia[:, 0], wk.W_T_A: design.window_start, wk.W_T_B: design.window_end,
        wk.W_U_A: lay["u_a"], wk.W_HW: lay["hw"], wk.W_CELLS: cells, wk.W_ALIGNED: lay["aligned"],
        wk.W_TILED: lay["tiled"], wk.W_TH_A: lay["th_a"], wk.W_OM_A: lay["om_a"],
        wk.W_P_A: p_ab[:, 0], wk.W_P_B: p_ab[:, 1], wk.W_Y_A: y_ab[:, 0], wk.W_Y_B: y_ab[:, 1],
        wk.W_R_A: r_ab[:, 0], wk.W_R_B: r_ab[:, 1],
        wk.W_CURVE: np.arange(nd) if curve.n_curves > 1 else 0,
    }
    for col, val in columns.items():
        rows[:, col] = val
    v, t, dt_du = (np.empty((nd, width)) for _ in range(3))
    h = np.empty((nd, width - 1))
    speed_mean = np.empty(nd)
    motion = np.empty((wk.N_MOTION, nd, width))
    table = lambda a: np.ascontiguousarray(a, dtype=float)
    wk.window_module().window_nodes(rows, n, _antiderivative_kernel(n), table(curve.velocity), table(curve.force),
                                    table(curve._slope), table(curve._h), v, t, dt_du, h,
                                    speed_mean, motion)
    mot = _Motion(v, motion[wk.M_ACCEL], motion[wk.M_FORCE], motion[wk.M_POWER_IN], motion[wk.M_Q], t, dt_du, h,
                  cells, lay["aligned"])
    return mot, speed_mean


_ANTIDERIVATIVE = {}  # n -> the circulant of quad.antiderivative on n nodes


def _antiderivative_kernel(n):
    """quad.antiderivative of the unit sample at node 0, twice over (2 n,): the circulant that applies it."""
    if n not in _ANTIDERIVATIVE:
        unit = np.zeros((1, n))
        unit[0, 0] = 1.0
        _ANTIDERIVATIVE[n] = np.tile(quad.antiderivative(unit)[0], 2)
    return _ANTIDERIVATIVE[n]


def _window_layout(par, design, drive, n):
    """The window's phases and cells; which rows are whole turns, and in the hold as well."""
    t_a, t_b = design.window_start, design.window_end
    th_a, om_a, _ = drive(t_a)
    th_b = drive(t_b)[0]
    u_a = quad.phase_of(th_a, par.e_node[:, 0])
    u_b = quad.phase_of(th_b, par.e_node[:, 0])
    cells = np.maximum(np.ceil((u_b - u_a) / (2.0 * np.pi / n) - 1e-6), 3).astype(int)
    hw = (u_b - u_a) / cells
    aligned = (cells % n == 0) & np.isclose(hw * n, 2.0 * np.pi, rtol=1e-12, atol=0.0)
    in_hold = (t_a >= drive.up) & (t_b <= drive.up + drive.hold)
    return dict(u_a=u_a, cells=cells, hw=hw, aligned=aligned, tiled=aligned & in_hold,
                th_a=th_a, om_a=om_a)
