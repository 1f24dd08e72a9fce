"""Vectorised steady-state simulator of the drive on isolators: N designs at once.

The two-body model of docs/isolator.md is linear but for the drag. On a crank turn at
constant omega_m, per time harmonic n (frequency n omega_m), the hull's speed follows from
the rotors' momentum q and the drag F by

    M V_H = [-D - M_D M_H (n w)^2 / M] q / den + [-D/(i n w) - i n w M_D^2 / M] R / den,
    den = D + (s/M) (D/(i n w) + i n w M_D^2 / M),   D = k - mu (n w)^2 + i n w c,

where the drag is split as F = s y_H' + R with s = <F'> its turn-mean slope (this puts the
drag's own damping into the linear operator: no harmonic is singular, not even at an
undamped resonance, and the remainder R iterates as a contraction). The mean speed solves
<F> = 0 (the mount carries no mean force on the periodic orbit) by safeguarded Newton
steps, jointly with R, as ``steady._solve_orbit`` does for the rigid drive. The stroke is
X = (i n w M_H V_H + F) / (k + i n w c). k -> infinity is the rigid model (D -> infinity).

Nodes are uniform in time (the transfer is per time harmonic), ``node_count`` a turn (by e and
the mount); every metric uses ``steady``'s quadrature (Hermite roots, kink-corrected drag power, peaks) and
the formulas of ``physics``. The steady state (orbit, kink step, the bodies' motion, the
turn's integrals and peaks) runs per design in one compiled pass over a block of any node
counts (``_steady_state``), the window (its ends' ripples, its nodes and integrals) in another
(``_window_metrics``): ``isolated_orbit_kernels`` with a real FFT of ``isolated_kernels``;
their numpy formulation is tests/simulate/isolated_numpy.py.

Transient (``distance_m`` and the window): as the rigid path, RK4 on the turn-averaged
dP/dt = -<F>(P, omega_m(t)) per design in compiled code (``isolated_kernels``), with the
isolated ripple at the frozen omega_m(t) in <F> (linear in q at the steady orbit's drag
slope, iterated once with the drag's remainder where that matters, ``NONLINEAR_SHARE``; the
bias to the full orbit removed as in ``steady._run``), the RK4 steps on a ramp
graded around the resonance peaks of <F>(omega_m) passed there (``_resonances``). This
is quasi-static: a resonance passed on a ramp is taken with its steady amplitude at each
speed; the free vibration a fast passage leaves is not carried into the window (such
designs get the status ``mount_ringing`` or ``mount_fast_passage``, docs/isolator.md).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..physics import isolator as iso
from ..physics import loads, metrics
from ..physics.drive import drive_motion
from ..physics.gears import (crank_angle_of_half, crank_half_angle, crank_kinematics, crank_kinematics_of_half,
                             crank_sincos, gear_k, gear_ratio_of_cos)
from ..physics.motion import (hull_displacement, relative_momentum_of_sums, relative_momentum_rate_of_sums,
                              rotor_shift, rotor_sums_of_crank)
from . import _quadrature as quad
from . import steady
from .design import Design
from .isolated_design import Isolator
from .isolated_reference import ETA_INPUT, ISOLATED_METRIC_NAMES

#: time-uniform nodes per turn by gear eccentricity (the gears' harmonics fall like e^n):
#: (largest e, nodes); on a stiff mount (omega_n > STIFF_RATIO omega_m) at least N_NODES_STIFF
#: (``node_count``): there the harmonics near omega_n/omega_m, amplified up to 1/(2 zeta_eff),
#: carry through the drag's nonlinearity into the harmonics the turn aliases. Measured against
#: 2048 nodes on 4 x 2000 designs (accuracy.random_designs, random mounts over the bounds,
#: steady state; 1024 agree with 2048 to 3.4e-5): every steady metric within 1e-3 but one
#: design's (6.4e-3 in time_outside_data_frac, absolute: e = 0.42 on an overdamped soft mount,
#: zeta = 4.2, which needs 256); by e alone (and the 3-node parabola's torque peak) 78 of them
#: were over 1e-3, worst 1.4e-2 (eta_paper at omega_n/omega_m = 2.8, zeta = 3e-3), 55 of them
#: on stiff mounts; with the interpolant's torque peak 46, all but that one on stiff mounts.
#: The stiff rows (29 % of those designs) take 1.9x their nodes (1.27x on all), the others as
#: many as before. Not fewer: half a band's nodes are off by 8e-3..7e-2 in the peaks. The
#: window's nodes follow the steady state's. The motor torque's peak is that of its
#: trigonometric interpolant (``isolated_orbit_kernels.trigonometric_extremum``): the 3-node
#: parabola's was over 1e-3 on 218 of 2000 designs on 128 nodes, on 5 on 256 (now 2 and 0)
N_NODES = ((0.3, 64), (0.55, 128), (0.75, 256), (1.0, 512))
N_NODES_STIFF = ((0.25, 128), (0.5, 256), (1.0, 512))
STIFF_RATIO = 1.5
#: nodes per turn of the transient's <F> (its harmonics truncated from the steady state's; a
#: multiple of 4, ``isolated_kernels.turn_ripple``'s symmetries), at least; half the steady
#: state's where those are more (e > 0.55: the gears' harmonics fall like e^h, e^32 = 8e-5 at
#: e = 0.74; on 64 one such design's window speed was off by 2.2e-3 against the reference)
N_TRANSIENT = 64
#: the transient's ripple is solved again at its own drag slope where that exceeds the
#: orbit's by this factor (a resonance passed on a ramp)
RESLOPE = 2.0
#: RK4 steps a ramp spends on the local scale of <F>(omega_m) near a resonance crossing (the
#: distance to it, at least the peak's width), the most crossings a ramp resolves, and the
#: forcing e^(h - 1) of the last one graded. On the 2017 runs of the throughput benchmark's
#: block of 4096 against steps 16x finer (64 a scale, 64 crossings, floor 1e-8): 1 run off by
#: more than 1e-3 (1.2e-3, zeta 1.3e-5), 9 by more than 5e-4; the earlier 8 crossings to a
#: floor of 1e-3, without the one above the hold's speed: 38 and 50, the worst 0.20 (the
#: ungraded peaks of lightly damped mounts, zeta ~1e-4, Q ~5000, whose forcing is below
#: 1e-3); the transient's CPU +18 %
RAMP_STEPS_PER_SCALE = 4.0
MAX_RESONANCES = 32
FORCING_FLOOR = 1e-6
#: RK4 stages k1 (always) and k3 (where h <F'>/M is at most this) are taken from the step's
#: solved stage at the nearest momentum along its <F'> (``isolated_kernels.graded_rk4``): two
#: or three <F> a step instead of four. Measured on the 2060 runs of the throughput benchmark's
#: blocks (80, 4096) against 8x finer steps (with the earlier grading of 8 crossings): as many
#: runs off by > 1e-3 (32, all at ungraded peaks) and by > 5e-4 (48) as with four stages, the
#: worst of the others 9.73e-4 (9.74e-4); with k3 taken from k2 at every step, three stiff rows
#: (h <F'>/M ~ 0.5) went from <= 1.5e-4 to <= 1.8e-3
LINEAR_STEP = 0.15
#: the most start-up ramp steps whose lengths and ripples are kept for a stop ramp as long
#: (``isolated_kernels.graded_rk4``: it takes them in reverse, the same speeds: no ripple solved
#: there but the resonances' own-slope ones; two ripples of n nodes a step). Against 8x finer steps on the runs above:
#: > 1e-3 32 (32), > 5e-4 47 (48), the worst of the others 9.73e-4; the runs within 1e-5
#: (1e-4) with the stop ramp's own steps within 6.6e-5 (2.6e-4)
RAMP_KEPT = 512
#: the ramps' ripple iterated once with the drag's remainder R where that moves <F> by more than
#: NONLINEAR_SHARE of F_id(V) at the hold or the first two crossings below it
#: (``isolated_kernels.nonlinear_share``; the hold's at the orbit's speed, the ramps' at the
#: momentum where each omega_m is first met). The linear ripple's <F> against the fixed-speed
#: orbit's on a ramp (row 10 of the seed-13 draw, r 0.48, near harmonic 2 at the hold): off
#: by 2-8 % of F_id, the hold's bias (3 %) not scaling as omega_m^2; its distance 1.2e-3 off
#: the reference (7e-4 at 5 s ramps, 1.9e-3 at 20 s), 2.4e-4 iterated. On the 1425 runs of a
#: block of 4096 random designs and mounts, against all rows iterated: linear, 40 off by more
#: than 1e-3 (up to 1.5e-2); by the share, none (2.5e-4 at most; 1.7e-4 at 1e-3, 6.5e-3
#: without the crossings' probes); the transient +15 % CPU (+28 % with all rows iterated)
NONLINEAR_ITERATIONS = 1
NONLINEAR_SHARE = 3e-3
#: harmonics of q below this share of its largest are left out of the transient's ripple
HARMONIC_FLOOR = 1e-13
TOL = 1e-7
#: nodes a turn and tolerance of the coarse start of the orbit
N_COARSE = 32
COARSE_TOL = 1e-3
MAX_ITER = 100
#: past MAX_ITER, a row goes on while its step halves every SLOW_CHECK iterations, up to MAX_ITER_SLOW
SLOW_CHECK = 25
MAX_ITER_SLOW = 2000

STATUS_OK = steady.STATUS_OK
_RPM = 2.0 * np.pi / 60.0
#: status (and warning) of a design whose mount still rings at the window after passing a
#: resonance on the start-up ramp: its window and distance are not the run's
RINGING = "mount_ringing"
#: the free vibration's share left at t_a above which a design is RINGING (measured: the
#: window agrees to ~2e-3 below it, up to 0.75 off above)
RINGING_MAX = 1e-3
#: and above which ``ringing_power`` (that share in power: times the peak input power over its
#: mean) makes it RINGING too. Against the whole run's reference on the shipped profile (50
#: random designs run): one almost undamped stiff mount (zeta 2.6e-5, share 1.1e-5, 4.1 in
#: power) had its window's P_in off by 0.94; the others were at most 7.6e-7 in power, within
#: 5e-6 of the input power. Of the throughput benchmark's 1499 runs of 4096 it refuses 58
RINGING_POWER_MAX = 1e-3
#: status of a design whose start-up ramp passes a forced resonance too fast for the
#: quasi-static run (``_quasi_static``): measured on 10 s ramps, passage 0.02-0.04 gave
#: distance errors of -39 %, -25 %, +0.4 %; 41 (zeta 0.2, 1 s ramp) 2e-3. Against the whole
#: run's reference on 50 random designs and mounts of the shipped 40 s profile
#: (``benchmarks/isolator_accuracy.py --run-ok 50 --profile 10 20 10``) with 1: the mean speed
#: or the distance over 1e-3 on 5 (up to 1.9e-2, passages ~5-7); with 10: 39 run, 1 over
#: (1.2e-3); 30 and 100 refuse 20 and 28 of them for no better
FAST_PASSAGE = "mount_fast_passage"
PASSAGE_MIN = 10.0
#: warning of a design whose steady P_mav is below MOUNT_RESIDUAL_SHARE of its input power
#: <P_in> (the mount dissipates the rest): the window's P_mav, the drag power plus the bodies'
#: kinetic energy change over a window of whole turns, is then a residual of the power the
#: device swings through the mount, which the quasi-static run gives to ~1e-8..2e-7 of <P_in>
#: (the 50 designs run of ``benchmarks/isolator_accuracy.py --run-ok 50 --profile 10 20 10``:
#: 32 below 1e-4, 8 of them with P_mav off by 1.1e-3..1.7e-2 of itself, some of the wrong sign,
#: all at shares up to 1.15e-5; the 18 above within 1.4e-4). It and its two etas are NaN there
#: (the steady ones hold: the period's kinetic terms cancel).
DISSIPATION_DOMINANT = "mount_dissipation_dominant"
MOUNT_RESIDUAL_SHARE = 1e-4
#: the metrics of the run (NaN where it is refused)
RUN_METRICS = ("distance_m",) + metrics.STATE_METRICS


def evaluate(design: Design, isolator: Isolator | None = None, *, transient: bool = True, chunk_size: int = 2048,
             progress=None, nodes=None) -> pd.DataFrame:
    """Metrics of N designs on their isolators: the columns of ``ISOLATED_METRIC_NAMES`` + status.

    Parameters
    ----------
    design : Design
        N designs.
    isolator : Isolator
        N isolators (or one for all).
    transient : bool
        Also the run (``distance_m`` and the window state); False: steady metrics only.
    chunk_size : int
        Most designs per vectorised block (results do not depend on it).
    progress : callable(int), optional
        Called after each block with the number of designs it held.
    nodes : int or array of int, optional
        Time-uniform nodes a turn of each design's steady state, powers of two from 16 to
        4096 (the default ``node_count``'s: a convergence study's knob).

    Returns
    -------
    pandas.DataFrame indexed 0..N-1; ``status`` "ok" or a reason ("nan", "invalid",
    "no_bracket", "diverged"); metrics of the other rows are NaN. Never raises for a bad
    design. The column ``mount_ringing_at_window`` (``ringing_at_window``) says how much of
    a free vibration started at the last resonance passed on the start-up ramp is left at
    t_a: above ``RINGING_MAX`` the quasi-static window state and distance miss it, and such
    a design's status is ``RINGING``; a start-up ramp that passes a forced resonance faster
    than the mode settles (``_quasi_static``) makes it ``FAST_PASSAGE``. With either the run
    is refused: ``distance_m`` and the window's metrics are NaN, the steady ones (which
    hold) are kept. Where the mount dissipates all but ``MOUNT_RESIDUAL_SHARE`` of the input
    power, the window's ``power_mean_kW``, ``eta_paper`` and ``eta_effective`` are NaN (warning
    ``DISSIPATION_DOMINANT``). ``warnings`` as ``steady.evaluate``'s, plus these three codes.
    """
    n = design.n
    isolator = (design.isolator if isolator is None else isolator).broadcast(n)
    out = {name: np.full(n, np.nan) for name in ISOLATED_METRIC_NAMES}
    status = np.empty(n, dtype=object)
    ringing = np.full(n, np.nan)
    beyond = np.zeros(n, dtype=bool)
    # blocks of rows by node count (each block's node counts in runs: ``_evaluate_chunk``)
    nodes = node_count(design, isolator) if nodes is None else _checked_nodes(nodes, n)
    order = np.argsort(nodes, kind="stable")
    step = max(int(chunk_size), 1)
    blocks = [order[i:i + step] for i in range(0, n, step)]
    tables = {}  # one drag table's kinks serve every block
    checked = _checked(design, isolator)  # row by row: once for all blocks
    for rows in blocks:
        same = rows.size == n and np.array_equal(rows, np.arange(n))
        part, mounts = (design, isolator) if same else (design.take(rows), isolator.take(rows))
        values, st = _evaluate_chunk(part, mounts, transient, tables, checked[rows], nodes[rows])
        ringing[rows] = values.pop("_ringing")
        beyond[rows] = values.pop("_beyond")
        for name, v in values.items():
            out[name][rows] = v
        status[rows] = st
        if progress is not None:
            progress(rows.size)
    warnings = _warnings(out, design, status, beyond)
    columns = {name: out[name] for name in ISOLATED_METRIC_NAMES}
    columns.update(warnings=warnings, status=status, mount_ringing_at_window=ringing)
    return pd.DataFrame(columns, copy=False)


def _warnings(values, design, status, beyond):
    """The ``warnings`` cells (as ``steady.evaluate``'s, plus RINGING, FAST_PASSAGE and
    DISSIPATION_DOMINANT; ``beyond`` the rows of ``steady.beyond_validated``); in place, the eta
    metrics NaN under degenerate forcing, the window's P_mav and etas where the mount dominates."""
    flags = metrics.warning_flags(values, design.limiting_speed * metrics.RPM, design.dynamic_load_rating,
                                  metrics.power_scale(design.rotor_mass, design.radius, design.speed))
    for k in metrics.ETA_METRICS + (ETA_INPUT,):  # ratios of round-off, not efficiencies
        values[k] = np.where(flags["degenerate_forcing"], np.nan, values[k])
    with np.errstate(invalid="ignore", divide="ignore"):
        dominant = (np.abs(values[metrics.STEADY + "power_mean_kW"])
                    < MOUNT_RESIDUAL_SHARE * np.abs(values[metrics.STEADY + "power_input_mean_kW"]))
    for k in ("power_mean_kW", "eta_paper", "eta_effective"):  # residuals of <P_in>, not the run's
        values[k] = np.where(dominant, np.nan, values[k])
    kept = (status == STATUS_OK) | (status == RINGING) | (status == FAST_PASSAGE)  # metrics kept
    flags = {k: f & kept for k, f in flags.items()}
    flags[DISSIPATION_DOMINANT] = dominant & kept
    flags["beyond_validated_range"] = (status == steady.STATUS_BEYOND) | (kept & beyond)
    flags[RINGING] = status == RINGING
    flags[FAST_PASSAGE] = status == FAST_PASSAGE
    return metrics.warning_text(flags)


# ----------------------------------------------------------------------------------------

@dataclass
class _Bodies:
    """The two bodies and the mount of a chunk as (N, 1) columns."""

    md: np.ndarray     # M_D = m_D + 2 m [kg]
    mh: np.ndarray     # M_H [kg]
    mass: np.ndarray   # M = M_D + M_H [kg]
    mu: np.ndarray     # reduced mass [kg]
    k: np.ndarray      # stiffness [N/m]
    c: np.ndarray      # damping [N s/m]


def _bodies(design, isolator):
    col = lambda a: np.asarray(a, dtype=float)[:, None]
    md, mh = isolator.device_inertia(design), isolator.hull_inertia(design)
    return _Bodies(col(md), col(mh), col(md + mh), col(iso.reduced_mass(md, mh)),
                   col(isolator.stiffness), col(isolator.damping))


def node_count(design, isolator):
    """Time-uniform nodes a turn for each design on its mount: ``N_NODES`` by e, at least
    ``N_NODES_STIFF`` where omega_n > ``STIFF_RATIO`` omega_m."""
    e = np.nan_to_num(np.asarray(design.eccentricity, dtype=float), nan=0.0)
    with np.errstate(all="ignore"):
        stiff = isolator.natural_frequency(design) > STIFF_RATIO * np.asarray(design.speed, dtype=float)
    return np.where(stiff, np.maximum(_by_eccentricity(e, N_NODES), _by_eccentricity(e, N_NODES_STIFF)),
                    _by_eccentricity(e, N_NODES))


def _checked_nodes(nodes, n):
    """``evaluate``'s ``nodes`` as (n,) int, or ValueError."""
    nodes = np.asarray(nodes)
    if nodes.size not in (1, n):
        raise ValueError(f"nodes must be one count or one for each of the {n} designs, not {nodes.size}")
    nodes = np.broadcast_to(nodes.reshape(-1), (n,))
    if (nodes.dtype.kind not in "iu" or np.any(nodes < 16) or np.any(nodes > 4096)
            or np.any(nodes & (nodes - 1))):
        raise ValueError("nodes must be powers of two from 16 to 4096")
    return nodes.astype(np.int64)


def _by_eccentricity(e, table):
    """The nodes of a (largest e, nodes) table for each e."""
    out = np.full(e.shape, table[-1][1])
    for top, n in reversed(table):
        out = np.where(e <= top, n, out)
    return out


def _checked(design, isolator):
    """The status of each row before it runs: ``steady._check``'s, or "invalid" (the isolator)."""
    status = steady._check(design)
    status[(status == STATUS_OK) & ~isolator.valid(design)] = "invalid"
    return status


def _evaluate_chunk(design, isolator, transient, tables=None, checked=None, nodes=None):
    """(metric arrays, status array) of a block of rows (any node counts; rows sorted by node
    count take one pass: each count's rows a run); ``tables``: the kinks of the drag tables
    met so far (a dict by table, filled here); ``checked``: the rows' ``_checked`` status,
    ``nodes`` their ``node_count`` (each computed when not given)."""
    status = _checked(design, isolator) if checked is None else np.array(checked, dtype=object)
    nodes = node_count(design, isolator) if nodes is None else np.asarray(nodes)
    if np.any(np.diff(nodes) < 0):  # sorted, then back in the caller's order
        order = np.argsort(nodes, kind="stable")
        values, st = _evaluate_chunk(design.take(order), isolator.take(order), transient, tables, status[order],
                                     nodes[order])
        back = np.argsort(order)
        return {k: v[back] for k, v in values.items()}, st[back]
    bad = status != STATUS_OK
    design = steady._sanitised(design, bad)
    if bad.any():
        isolator = Isolator(np.where(bad, 1e9, isolator.stiffness), np.where(bad, 1e3, isolator.damping),
                            np.where(bad, 0.0, isolator.device_mass))
    par = steady._params(design)
    par.e_node = np.zeros_like(par.e_node)  # nodes uniform in theta_m: in time
    body = _bodies(design, isolator)
    par.inertia = body.mass
    curve = design.drag
    with np.errstate(all="ignore"):
        kinks = _kinks_of(curve, {} if tables is None else tables)
        turn = _FlatTurn.of(par, nodes)
        orbit, values = _steady_state(curve, turn, par, body, kinks, design, isolator)
        status = np.where((status == STATUS_OK) & ~orbit.converged, "diverged", status)
        ringing = ringing_at_window(design, isolator, orbit.slope)
        # the runs the quasi-static transient cannot follow: refused (their steady state holds)
        rings = (ringing > RINGING_MAX) | (ringing_power(ringing, values, design) > RINGING_POWER_MAX)
        refused = np.where(rings, RINGING,
                           np.where(_quasi_static(design, isolator, orbit.slope), STATUS_OK, FAST_PASSAGE))
        refused = np.where(transient & (status == STATUS_OK), refused, STATUS_OK)
        if transient:
            run = {name: np.full(design.n, np.nan) for name in RUN_METRICS}
            coef = _power_form(curve)
            for g, rows in turn.runs():  # the run per node count
                one = lambda obj: steady._rows_of(obj, rows, design.n)
                part = design if rows.size == design.n else design.take(rows)
                got = _transient_metrics(part.drag, turn.uniform(g, rows), one(par), one(body),
                                         steady._kinks_rows(kinks, rows, design.n), turn.orbit(orbit, g, rows),
                                         part, g, refused[rows] != STATUS_OK, _coef_rows(coef, rows))
                for k in RUN_METRICS:
                    run[k][rows] = got[k]
            values.update(run)
            for k in RUN_METRICS:
                values[k] = np.where(refused != STATUS_OK, np.nan, values[k])
    checked = [k for k in values if k.startswith(metrics.STEADY)]
    finite = np.all([np.isfinite(values[k]) for k in checked], axis=0)
    if transient:
        finite &= (refused != STATUS_OK) | np.all([np.isfinite(values[k]) for k in metrics.STATE_METRICS], axis=0)
    status = np.where((status == STATUS_OK) & ~finite, "nan", status)
    status = np.where(status == STATUS_OK, refused, status)
    failed = (status != STATUS_OK) & (status != RINGING) & (status != FAST_PASSAGE)
    for k in values:
        values[k] = np.where(failed, np.nan, values[k])
    values["_ringing"] = np.where(failed, np.nan, ringing)
    values["_beyond"] = steady.beyond_validated(design, curve, orbit.slope, transient)
    return values, status


def _kinks_of(curve, tables):
    """``steady._kinks`` of a drag table, once per table shared by all rows (``tables`` by the
    table's values: each block's ``Design.take`` makes a new curve of the same table)."""
    if curve.n_curves > 1:
        return steady._kinks(curve)
    key = (curve.velocity.tobytes(), np.asarray(curve.force).tobytes())
    if key not in tables:
        tables[key] = steady._kinks(curve)
    return tables[key]


def _quasi_static(design, isolator, drag_slope):
    """Whether the start-up ramp passes the lowest resonance slowly enough for the
    quasi-static run: A = 2 zeta_eff^2 omega_n^2 T_up / (n1 omega_m) >= ``PASSAGE_MIN`` (the
    peak's width over the ramp's rate, in units of the mode's settling time), or its forcing
    e^(n1 - 1) below 1e-3 (harmonic n1 = ceil(omega_n/omega_m) met first)."""
    md, mh = isolator.device_inertia(design), isolator.hull_inertia(design)
    mu = iso.reduced_mass(md, mh)
    wn = isolator.natural_frequency(design)
    with np.errstate(divide="ignore", invalid="ignore"):
        n1 = np.maximum(np.ceil(wn / design.speed), 1.0)
        c_eff = isolator.damping + np.nan_to_num(drag_slope) * (md / (md + mh)) ** 2
        zeta = c_eff / (2.0 * np.sqrt(isolator.stiffness * mu))
        passage = 2.0 * zeta**2 * wn**2 * design.ramp_up / (n1 * design.speed)
        forcing = np.where(n1 <= 1, 1.0, design.eccentricity ** (n1 - 1.0))
    return (passage >= PASSAGE_MIN) | (forcing < 1e-3) | ~np.isfinite(passage)


def ringing_power(ringing, values, design):
    """The free vibration's share left at the window (``ringing_at_window``) times the steady
    turn's peak input power over its mean [-]: the size of the power the free vibration
    exchanges with the forced motion in the window against the mean power the window
    measures (a stiff mount's input power swings ~10^5 times its mean)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        peak = np.abs(values["motor_torque_peak_Nm"]) * design.speed
        out = ringing * peak / np.abs(values[metrics.STEADY + "power_input_mean_kW"] * 1e3)
    return np.where(np.isfinite(out), out, 0.0)


def ringing_at_window(design, isolator, drag_slope):
    """exp(-sigma (t_a - t_r)) [-]: the share of a free mount vibration left at the window.

    t_r is the last resonance on the start-up ramp (harmonic n* = ceil(omega_n/omega_m)
    met at omega_m(t_r) = omega_n/n*), sigma = c_eff/(2 mu) the mode's decay rate with the
    drag's damping c_eff = c + <F'> (M_D/M)^2 (in the free mode M_D y_D' + M_H y_H' = 0),
    times e^(n* - 1), the forcing of harmonic n* relative to the first (none at e = 0).
    0 where the mount is resonant at the hold speed itself (then it is forced, not free).
    """
    md, mh = isolator.device_inertia(design), isolator.hull_inertia(design)
    mu = iso.reduced_mass(md, mh)
    wn = isolator.natural_frequency(design)
    w = design.speed
    with np.errstate(divide="ignore", invalid="ignore"):
        n_star = np.ceil(wn / w * (1.0 - 1e-12))
        frac = np.clip(wn / n_star / w, 0.0, 1.0)
    t_up = np.where(design.ramp_shape == "cosine", design.ramp_up / np.pi * np.arccos(1.0 - 2.0 * frac),
                    design.ramp_up * frac)
    sigma = (isolator.damping + drag_slope * (md / (md + mh)) ** 2) / (2.0 * mu)
    # the passage excites the mode by harmonic n*'s forcing: the gears' harmonics fall like e^n
    with np.errstate(divide="ignore", invalid="ignore"):
        forcing = np.where(n_star <= 1, 1.0, np.minimum(design.eccentricity ** (n_star - 1.0), 1.0))
    return np.where(frac >= 1.0, 0.0, forcing * np.exp(-sigma * np.maximum(design.window_start - t_up, 0.0)))


# ----------------------------------------------------------------------------------------
# the linear two-body transfer per time harmonic

@dataclass
class _Orbit:
    speed: np.ndarray      # V, the mean hull speed [m/s] (N,)
    v: np.ndarray          # y_H' on the nodes [m/s] (N, n)
    slope: np.ndarray      # <F'> [N s/m] (N,)
    converged: np.ndarray  # (N,) bool
    iterations: int


def _orbit_module():
    """The compiled orbit (``isolated_orbit_kernels``), generated and cached as the rigid path's."""
    from . import compiled
    if "isolated_orbit" in compiled._modules:  # built: five calls a block, ~20 us each to rebuild the lists below
        return compiled._modules["isolated_orbit"]
    from ..physics import drag as _drag
    from . import isolated_kernels as ik, isolated_orbit_kernels, orbit_kernels, transient_kernels

    roots = (quad.hermite_value, quad.hermite_slope, quad.hermite_curvature, quad._bernoulli2, quad._bernoulli3,
             transient_kernels.scalar_hermite_root, orbit_kernels.ieee_div,
             orbit_kernels.np_max, orbit_kernels.np_min, orbit_kernels.bracketed_newton, ik.fft_twiddles,
             ik.complex_fft, ik.rfft_row, ik.irfft_row, iso.mount_force, iso.device_acceleration,
             iso.isolated_hull_acceleration, iso.bearing_load_on_device_of_sincos, iso.mount_dissipation,
             loads.crank_torque, loads.crank_torque_of_sum,
             loads.input_power, loads.motor_torque, orbit_kernels.turn_peak, orbit_kernels.turn_peak_hermite,
             orbit_kernels.positive_time, orbit_kernels.positive_share, transient_kernels.bisect, quad._bernoulli4,
             _drag._hermite, transient_kernels.table_drag, orbit_kernels.knot_count, orbit_kernels.kink_term,
             orbit_kernels.wrap_index, orbit_kernels.cell_whole, orbit_kernels.partial_energy, orbit_kernels.piece_mean, orbit_kernels.state_row,
             crank_angle_of_half, gear_ratio_of_cos, crank_half_angle, crank_sincos, crank_kinematics_of_half,
             rotor_shift, rotor_sums_of_crank, relative_momentum_of_sums, relative_momentum_rate_of_sums, gear_k)
    return compiled._generated_module("isolated_orbit", roots, isolated_orbit_kernels,
                                      ("nan_max", "nan_min", "transfer_parts", "drag_nodes", "ripple_update",
                                       "table_start", "twiddle_level"),
                                      ("fixed_point", "orbit_row", "motion_row",
                                       "steady_row", "kink_row", "trigonometric_extremum", "steady_turn_rows",
                                       "window_state_rows", "uniform_turn_rows"),
                                      inline_roots=False)


@dataclass
class _FlatTurn:
    """The turns of a block of rows sorted by node count, flat: row r's ``nodes[r]``
    time-uniform nodes (``steady._Turn``'s fields at e_node = 0) from ``offset[r]``."""

    nodes: np.ndarray   # (N,) int
    offset: np.ndarray  # (N,) int
    fields: np.ndarray  # (8, total) theta_m, dthm, weight, theta, rho, drho, q1, dq2

    FIELDS = ("theta_m", "dthm", "weight", "theta", "rho", "drho", "q1", "dq2")

    @classmethod
    def of(cls, par, nodes):
        """The turns of rows with ``nodes`` (non-decreasing), run by run
        (``isolated_orbit_kernels.uniform_turn_rows``)."""
        nodes = np.asarray(nodes, dtype=np.int64)
        offset = np.concatenate([[0], np.cumsum(nodes)[:-1]]).astype(np.int64)
        turn = cls(nodes, offset, np.empty((8, int(nodes.sum()))))
        col = steady._column
        for g, rows in turn.runs():
            sl, span = slice(rows[0], rows[-1] + 1), turn._span(rows)
            fields = [turn.fields[k, span].reshape(rows.size, g) for k in range(8)]
            _orbit_module().uniform_turn_rows(*(col(getattr(par, a)[sl]) for a in ("e", "psi", "m", "r", "delta")),
                                              *fields)
        return turn

    def runs(self):
        """(node count, its rows) of each run of equal node counts."""
        cut = np.flatnonzero(np.diff(self.nodes)) + 1
        return [(int(self.nodes[r[0]]), r) for r in np.split(np.arange(self.nodes.size), cut) if r.size]

    def _span(self, rows):
        return slice(int(self.offset[rows[0]]), int(self.offset[rows[-1]] + self.nodes[rows[-1]]))

    def rows_of(self, flat, g, rows):
        """A flat node array's run ``rows`` (of node count g) as (rows, g)."""
        return flat[..., self._span(rows)].reshape(flat.shape[:-1] + (rows.size, g))

    def uniform(self, g, rows):
        """The run's ``steady._Turn`` (views)."""
        got = {name: self.rows_of(self.fields[k], g, rows) for k, name in enumerate(self.FIELDS)}
        return steady._Turn(quad.turn_nodes(g)[None, :], **got)

    def orbit(self, orbit, g, rows):
        """The run's ``_Orbit`` (y_H' as (rows, g))."""
        sl = slice(rows[0], rows[-1] + 1)
        return _Orbit(orbit.speed[sl], self.rows_of(orbit.v, g, rows), orbit.slope[sl], orbit.converged[sl],
                      orbit.iterations)


def _steady_state(curve, turn, par, body, kinks, design, isolator):
    """(orbit, steady metrics) of a block's rows on their turns (``_FlatTurn``), row by row in
    compiled code (``isolated_orbit_kernels.steady_turn_rows``): the orbit (``orbit_row``,
    from the coarse start), one Newton step on the kink-corrected <F> (the drag table's
    nodes, its v|v| ends; y_H'' at the nodes the derivative of the ripple's harmonics), the
    motion on the converged period (``motion_row`` with the bearings), its state metrics
    (``steady._state_metrics``' integrals on the closed turn, the hull's M_H: the input power
    has no kink) and the loads, peaks and ranges (``quad.periodic_peak``,
    ``periodic_peak_hermite``, ``positive_fraction``); ISO 281's bearing figures and the mount's.
    """
    from . import isolated_orbit_kernels as iok

    nd, total = design.n, turn.fields.shape[1]
    col = steady._column
    speed, slope = np.empty(nd), np.empty(nd)
    iterations, converged = np.zeros(nd, dtype=np.int64), np.zeros(nd, dtype=bool)
    v, bearings, theta_dot = np.empty(total), np.empty((2, total)), np.empty(total)
    powers, res = np.empty((nd, 3)), np.empty((nd, iok.N_STEADY))
    x, f, d, hw = steady._table(curve)
    lo, hi = curve.velocity_range
    _orbit_module().steady_turn_rows(
        turn.offset, turn.nodes, int(N_COARSE), *(turn.fields[k] for k in (6, 0, 2, 3, 4, 5, 7)), col(par.omega),
        _body_rows(body, nd), _curve_rows(curve, nd), col(par.m), col(par.r), col(par.delta),
        col(np.broadcast_to(par.part_mass, (nd, 1))), x, np.atleast_2d(f), _power_form(curve), np.atleast_2d(d), hw,
        float(TOL), float(COARSE_TOL), int(MAX_ITER), int(SLOW_CHECK), int(MAX_ITER_SLOW), *steady._kink_tables(kinks),
        *steady._RULES, float(lo), float(hi), speed, v, slope, converged, iterations, powers, res, bearings, theta_dot)
    orbit = _Orbit(speed, v, slope, converged, int(iterations.max(initial=0)))
    out = steady._state_dict(curve, speed, powers[:, 0], powers[:, 1], powers[:, 2], metrics.STEADY)
    # ISO 281 weights the load by the bearing's revolutions: on time-uniform nodes, by theta_v'
    exponent = design.bearing_life_exponent
    equivalent = np.empty(nd)
    for g, rows in turn.runs():
        sl = slice(rows[0], rows[-1] + 1)
        weight = turn.rows_of(theta_dot, g, rows)
        equivalent[sl] = np.maximum(*(loads.equivalent_dynamic_load(b, weight, exponent[sl, None])
                                      for b in turn.rows_of(bearings, g, rows)))
    return orbit, _steady_figures(curve, design, isolator, out, res, equivalent, speed)


def _steady_figures(curve, design, isolator, out, res, equivalent, speed):
    """The steady metrics from the state metrics ``out`` (updated), the kernels' peaks and means
    ``res`` (N, N_STEADY) and the bearing's equivalent load [N]."""
    from . import isolated_orbit_kernels as iok

    dissipation = res[:, iok.S_DISSIPATION]
    wn = isolator.natural_frequency(design)
    out.update(steady.load_metrics(design, res, iok, equivalent))  # the bearings ride on the device
    out.update({
        "mount_force_peak_N": res[:, iok.S_MOUNT_PEAK],
        "stroke_amplitude_m": res[:, iok.S_STROKE],
        "mount_dissipation_kW": dissipation / 1e3,
        "mount_dissipation_share": dissipation / (out[metrics.STEADY + "power_mean_kW"] * 1e3),
        ETA_INPUT: metrics.eta_effective(curve(speed), speed, out[metrics.STEADY + "power_input_mean_kW"] * 1e3),
        "mount_natural_frequency_Hz": wn / (2.0 * np.pi),
        "mount_frequency_ratio": iso.frequency_ratio(design.speed, wn),
        "mount_damping_ratio": iso.damping_ratio(isolator.stiffness, isolator.damping,
                                                 isolator.reduced_mass(design)),
    })
    return out


# ----------------------------------------------------------------------------------------
# the kernels' arrays

def _body_rows(body, nd):
    """The bodies as the kernels' (N, N_BODY) array."""
    from . import isolated_orbit_kernels as iok

    rows = np.empty((nd, iok.N_BODY))
    for col, a in ((iok.B_MASS, body.mass), (iok.B_MD, body.md), (iok.B_MH, body.mh), (iok.B_MU, body.mu),
                   (iok.B_K, body.k), (iok.B_C, body.c)):
        rows[:, col] = np.reshape(a, -1)
    return rows


def _curve_rows(curve, nd):
    """The drag table of each row (its index in the curve's tables)."""
    return np.arange(nd, dtype=np.int64) if curve.n_curves > 1 else np.zeros(nd, dtype=np.int64)


# ----------------------------------------------------------------------------------------
# transient: the turn-averaged momentum equation with the isolated ripple at omega_m(t)

def _transient_metrics(curve, turn, par, body, kinks, orbit, design, n_nodes, refused, coef):
    """``distance_m`` and the window state from the turn-averaged run; NaN for the ``refused`` rows
    (not run); ``coef`` the rows' drag tables in power form (``_power_form``)."""
    nd = design.n
    if refused.any():
        rows = np.flatnonzero(~refused)
        out = {name: np.full(nd, np.nan) for name in RUN_METRICS}
        if rows.size:
            pick = lambda obj: steady._rows_of(obj, rows, nd)
            part = _transient_metrics(curve.take(rows) if curve.n_curves > 1 else curve, pick(turn), pick(par),
                                      pick(body), steady._kinks_rows(kinks, rows, nd), pick(orbit), design.take(rows),
                                      n_nodes, np.zeros(rows.size, dtype=bool), _coef_rows(coef, rows))
            for name, v in part.items():
                out[name][rows] = v
        return out
    drive = steady._Drive.of(design)
    marks, end = steady.run_marks(design)
    level = steady.step_level(orbit.slope, par.inertia[:, 0])
    steps = _rk_steps(marks, drive, steady.MAX_STEP_S / 2.0**level, np.full(design.n, steady.RAMP_STEPS))
    at = _run(curve, coef, turn, body, orbit, drive, marks, steps, _resonances(design, body, orbit),
              max(N_TRANSIENT, n_nodes // 2))
    p_at, y_at, r_at = at

    # distance: y_H = [int P dt - (s(t) - s(0)) - M_D x(t)]/M, the stroke at rest holding
    # the device's share of the hull's drag at the end: k x = (M_D/M) F(y_H')
    th_end = crank_kinematics(drive(end)[0], 1.0, 0.0, design.eccentricity, design.gear_phase)[0]
    c = lambda a: a[:, 0]
    v_end = p_at[:, 3] / c(body.mass)
    x_end = c(body.md) / c(body.mass) * curve(v_end[:, None])[:, 0] / c(body.k)
    distance = hull_displacement(y_at[:, 3] - c(body.md) * x_end, th_end, design.gear_phase, c(par.m), c(par.r),
                                 c(par.delta), c(body.mass))
    out = {"distance_m": distance}
    out.update(_window_metrics(curve, coef, par, body, kinks, design, drive, p_at[:, 4:6], r_at[:, 4:6], n_nodes,
                               orbit))
    return out


def _resonances(design, body, orbit):
    """(omega_n, width, h_first, h_last) per row: the crossings h omega_m = omega_n the ramps
    pass, for the RK4 steps around them (``isolated_kernels.resonance_scale``).

    Harmonic h meets the mount at omega_m = omega_n/h <= omega; its peak in <F>(omega_m) is
    2 zeta_eff omega_n/h wide (zeta_eff with the drag's damping c + <F'> (M_D/M)^2). From
    h = ceil(omega_n/omega) - 1 on (the first crossing above the hold's speed: the ramp meets
    its flank), at most ``MAX_RESONANCES`` of them, while the forcing (the gears' harmonics
    fall like e^h) is at least ``FORCING_FLOOR`` of the first's; none at e = 0 but h = 1.
    """
    c_eff = body.c[:, 0] + orbit.slope * (body.md[:, 0] / body.mass[:, 0]) ** 2
    wn = np.sqrt(body.k[:, 0] / body.mu[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        first = np.maximum(np.ceil(wn / design.speed), 1.0)
        log_e = np.log(np.maximum(design.eccentricity, 1e-300))
        # the last harmonic forced above FORCING_FLOOR: (h - 1) ln e > ln FORCING_FLOOR
        last = np.where(log_e < 0, np.ceil(np.log(FORCING_FLOOR) / log_e), np.inf)
        last = np.minimum(last, first + MAX_RESONANCES - 1)
        width = c_eff / body.mu[:, 0]
    ok = np.isfinite(width) & np.isfinite(wn) & (width > 0)
    # and the crossing just above the hold's speed: not passed, but its flank is
    first = np.maximum(first - 1.0, 1.0)
    last = np.where(ok, last, 0.0)
    return (np.where(ok, wn, 0.0), np.where(ok, width, 1.0), np.where(ok, first, 1.0),
            np.where(ok & (first == 1), np.maximum(last, 1.0), last))


def _rk_steps(marks, drive, max_step, ramp_steps):
    """``steady._rk_steps`` with the steps a ramp per row."""
    bp = np.sort(marks, axis=1)
    t0, t1 = bp[:, :-1], bp[:, 1:]
    hold_start, hold_end = drive.up[:, None], (drive.up + drive.hold)[:, None]
    on_up, on_down = t1 <= hold_start + 1e-12, t0 >= hold_end - 1e-12
    ramp = np.where(on_up, drive.up[:, None], drive.down[:, None])
    cap = np.broadcast_to(np.asarray(max_step, dtype=float).reshape(-1, 1), t0.shape)
    h = np.where(on_up | on_down, np.minimum(cap, ramp / ramp_steps[:, None]), cap)
    return np.maximum(np.ceil((t1 - t0) / h - 1e-9), 1).astype(int)


def _transient_module():
    """The compiled transient (``isolated_kernels``), generated and cached as the rigid path's."""
    from . import compiled, isolated_kernels, transient_kernels
    from . import isolated_orbit_kernels as iok

    # the orbit's ripple update for the ramps' drag remainder (``isolated_kernels.nonlinear_ripple``)
    roots = (drive_motion, transient_kernels.drive_rate, iok.transfer_parts, iok.drag_nodes, iok.ripple_update)
    # the stages' functions inlined into the RK4 loop, without reference counting
    # (``isolated_kernels.JIT_OPTIONS``: each stage's dozen arrays cost a fifth of the transient)
    module = compiled._generated_module("isolated_transient", roots,
                                        isolated_kernels, ("resonance_table", "resonance_scale", "drag_pass",
                                                           "nonlinear_ripple", "nonlinear_share", "turn_ripple",
                                                           "isolated_mean_drag"),
                                        ("graded_rk4", "isolated_transient_run", "synthesis_tables",
                                         "fft_twiddles", "complex_fft", "rfft_row", "irfft_row"),
                                        inline_roots=True,
                                        header="from vibroopt.simulate.isolated_orbit_kernels import "
                                               "B_MASS, B_MD, B_MH, B_MU, B_K, B_C\n")
    return module


_POWER_FORMS = {}  # id(curve) -> (curve, its power form): the curve held, its id stays its own


def _power_form(curve):
    """The drag tables' pieces in powers of v - x_j, (C, K - 1, 4) (``transient_kernels.power_form``),
    kept for the last few curves (a block's kernels all use its curve)."""
    from .compiled import transient_module

    if id(curve) not in _POWER_FORMS:
        if len(_POWER_FORMS) >= 4:
            _POWER_FORMS.clear()
        f, d = np.atleast_2d(curve.force), np.atleast_2d(curve._slope)
        coef = np.empty((f.shape[0], f.shape[1] - 1, 4))
        power_form = transient_module().power_form  # compiled, a curve a call
        for c in range(f.shape[0]):
            power_form(f[c], d[c], curve._h, coef[c])
        _POWER_FORMS[id(curve)] = (curve, coef)
    return _POWER_FORMS[id(curve)][1]


def _coef_rows(coef, rows):
    """The power forms of ``rows`` (all rows share one when there is one drag table)."""
    return coef if coef.shape[0] == 1 else np.ascontiguousarray(coef[rows])


def _run(curve, coef, turn_fine, body, orbit, drive, marks, steps, resonances, n=N_TRANSIENT):
    """RK4 on dP/dt = -<F>(P, omega_m(t)) and int P dt over the marks' pieces, per row in
    compiled code (``isolated_kernels``), <F> on n nodes a turn: P, int P dt and dP/dt at the
    marks, (3, N, n_marks)."""
    from . import isolated_kernels as ik

    nd = marks.shape[0]
    order = np.argsort(marks, axis=1, kind="stable")
    bp = np.take_along_axis(marks, order, axis=1)
    rows = np.zeros((nd, ik.N_IROW))
    rows[:, ik.R_SPEED], rows[:, ik.R_UP], rows[:, ik.R_HOLD] = drive.speed, drive.up, drive.hold
    rows[:, ik.R_DOWN], rows[:, ik.R_COSINE] = drive.down, drive.cosine
    for col, a in ((ik.I_MASS, body.mass), (ik.I_MD, body.md), (ik.I_MH, body.mh), (ik.I_MU, body.mu),
                   (ik.I_K, body.k), (ik.I_C, body.c)):
        rows[:, col] = a[:, 0]
    rows[:, ik.I_SLOPE], rows[:, ik.I_ORBIT_SPEED] = orbit.slope, orbit.speed
    for col, a in zip((ik.I_WN, ik.I_WIDTH, ik.I_H_FIRST, ik.I_H_LAST), resonances):
        rows[:, col] = a
    q_hat = np.fft.rfft(turn_fine.q1, axis=1)[:, : n // 2 + 1] * (n / turn_fine.n)
    size = np.abs(q_hat)
    kept = size > HARMONIC_FLOOR * np.max(size, axis=1, keepdims=True)
    rows[:, ik.I_HARMONICS] = n // 2 + 1 - np.argmax(kept[:, ::-1], axis=1)  # 1 + the last kept
    rows[:, ik.I_NONLINEAR], rows[:, ik.I_SHARE] = NONLINEAR_ITERATIONS, NONLINEAR_SHARE
    table = lambda a: np.ascontiguousarray(a, dtype=float)
    out = np.zeros((3,) + bp.shape)
    # the kernel's work arrays (it allocates nothing): ripple tables, ripples, the start-up
    # ramp's ripples and steps kept, crossings
    crossings = max(1, int(np.max(rows[:, ik.I_H_LAST] - rows[:, ik.I_H_FIRST], initial=0.0)) + 1)
    _transient_module().isolated_transient_run(
        rows, table(bp), np.ascontiguousarray(steps, dtype=np.int64), table(q_hat.real), table(q_hat.imag),
        table(curve.velocity), table(np.atleast_2d(curve.force)), coef, float(RESLOPE),
        float(RAMP_STEPS_PER_SCALE), float(LINEAR_STEP), np.zeros((2, n // 2, n // 4 + 1)), np.zeros((4, n // 4 + 1)),
        np.zeros(n), np.zeros((2 * RAMP_KEPT + 2, n)), np.zeros(2 * RAMP_KEPT + 2), np.zeros(n, dtype=np.int64),
        np.zeros((2, crossings)), np.zeros(RAMP_KEPT),
        (np.zeros((4, n)), np.zeros((6, n // 2 + 1)), np.zeros((2, n // 2)), np.zeros((8, n // 2 + 1)),
         np.zeros((3, n // 2 + 1))), out)
    inv = np.argsort(order, axis=1)
    return np.stack([np.take_along_axis(a, inv, axis=1) for a in out])


def _window_metrics(curve, coef, par, body, kinks, design, drive, p_ab, r_ab, n, orbit):
    """The window state from P and dP/dt at t_a, t_b: the ripples at both ends' speeds.

    Time-uniform nodes from t_a, n a turn; y_H' = V(t) + ripple, V the cubic Hermite
    through the RK4 states, the ripple (solved at fixed V at each end, on the turn that
    starts at the window's phase, from the steady orbit's ripple shifted to that phase)
    interpolated linearly in time. Windows of whole turns at constant speed (the usual, in
    the hold); others are taken at the speed at t_a. Row by row in compiled code
    (``isolated_orbit_kernels.window_state_rows``: the ends' ripples and motions, the nodes,
    ``steady._state_metrics``' integrals with the hull's M_H); P_av's kinetic term gets the
    device's too.
    """
    from . import isolated_orbit_kernels as iok

    nd = design.n
    t_a, t_b = design.window_start, design.window_end
    th_a, om_a, _ = drive(t_a)
    span = t_b - t_a
    cells = np.maximum(np.round(span * om_a / (2.0 * np.pi) * n), 3).astype(np.int64)
    wpar = steady._Params(**{**vars(par), "omega": om_a[:, None]})
    phase = np.mod(th_a, 2.0 * np.pi)
    turn = steady._turn(wpar, n, offset=phase)
    out = np.empty((nd, iok.N_WINDOW_OUT))
    x, f, d, hw = steady._table(curve)
    col = steady._column
    table = lambda a: np.ascontiguousarray(a, dtype=float)
    _orbit_module().window_state_rows(
        cells, col(t_a), col(span), col(om_a), col(phase), table(orbit.v - orbit.speed[:, None]), table(p_ab),
        table(r_ab), turn.q1, turn.theta, turn.rho, turn.drho, turn.dq2, _body_rows(body, nd), _curve_rows(curve, nd),
        col(par.m), col(par.r), col(par.delta), col(np.broadcast_to(par.part_mass, (nd, 1))), x, np.atleast_2d(f),
        coef, np.atleast_2d(d), hw, 1e-9, int(MAX_ITER), int(SLOW_CHECK), int(MAX_ITER_SLOW),
        *steady._kink_tables(kinks), *steady._RULES, out)
    # P_av's kinetic term over the window (not periodic): the device's too
    duration = (t_a + span) - t_a
    extra = 0.5 * body.md[:, 0] * (out[:, iok.O_V_D_LAST] ** 2 - out[:, iok.O_V_D_FIRST] ** 2) / duration
    return steady._state_dict(curve, out[:, iok.O_SPEED_MEAN], out[:, iok.O_POWER] + extra, out[:, iok.O_POWER_IN],
                              out[:, iok.O_FORWARD], "")
