"""The compiled orbit and motion of the isolated fast path over (N, n) node arrays, for the tests.

``isolated.evaluate`` runs ``isolated_orbit_kernels.orbit_row`` and ``motion_row`` inside its
one-pass kernels; ``solve_orbit`` (the free orbit, or at a fixed mean speed) and
``bodies_motion`` run them alone, row by row, so that tests can hold them against
isolated_numpy.py and the reference. Their row loops are jitted here on first use, over the
row functions of the generated module (``isolated._orbit_module``).
"""
import math
from types import SimpleNamespace

import numba
import numpy as np

from vibroopt.simulate import isolated, steady
from vibroopt.simulate import isolated_orbit_kernels as iok

_COMPILED = {}
# the generated module's functions the row loops call, bound by ``_loops``
orbit_row = motion_row = fft_twiddles = table_start = None


def _loops():
    """The jitted row loops (``orbit_rows``, ``motion_rows``), over the generated module's row functions."""
    global orbit_row, motion_row, fft_twiddles, table_start
    if not _COMPILED:
        module = isolated._orbit_module()
        orbit_row, motion_row = module.orbit_row, module.motion_row
        fft_twiddles, table_start = module.fft_twiddles, module.table_start
        for fn in (orbit_rows, motion_rows):
            _COMPILED[fn.__name__] = numba.njit(**iok.JIT_OPTIONS)(fn)
    return SimpleNamespace(**_COMPILED)


def solve_orbit(curve, turn, par, body, speed=None, tol=isolated.TOL, fixed_speed=False, ripple=None):
    """The periodic orbit at constant omega_m: <F> = 0 jointly with the ripple.

    With ``fixed_speed`` the mean speed stays at ``speed`` (the ripple of a state that
    is not periodic: the window's ends in the transient). Without a start, a coarse solve
    on every k-th node (``isolated.N_COARSE`` a turn, to ``COARSE_TOL``) gives it. Per harmonic
    the transfer of ``isolated``'s docstring (R iterated at the turn-mean slope s, safeguarded
    Newton steps on the mean speed, ``steady._bracketed_newton``), each row until its own
    convergence (past ``MAX_ITER`` while it still contracts, up to ``MAX_ITER_SLOW``), row by
    row in compiled code (``orbit_rows``).
    """
    nd, n = turn.q1.shape
    coarse = isolated.N_COARSE
    stride = n // coarse if speed is None and not fixed_speed and n > coarse and n % coarse == 0 else 0
    w = -(par.omega * turn.q1) / body.mass if ripple is None else ripple
    w = np.array(np.broadcast_to(w, (nd, n)), dtype=float)
    v_mean = np.zeros(nd) if speed is None else np.array(np.broadcast_to(speed, (nd,)), dtype=float)
    bodies, which = isolated._body_rows(body, nd), isolated._curve_rows(curve, nd)
    slope, iterations = np.empty(nd), np.zeros(nd, dtype=np.int64)
    converged = np.zeros(nd, dtype=bool)
    table = lambda a: np.ascontiguousarray(a, dtype=float)
    _loops().orbit_rows(
        table(turn.q1), steady._column(par.omega), bodies, np.ascontiguousarray(which, dtype=np.int64),
        table(curve.velocity), table(np.atleast_2d(curve.force)), isolated._power_form(curve), stride,
        bool(fixed_speed), float(tol), float(isolated.COARSE_TOL), int(isolated.MAX_ITER), int(isolated.SLOW_CHECK),
        int(isolated.MAX_ITER_SLOW), v_mean, w, slope, converged, iterations)
    return isolated._Orbit(v_mean, v_mean[:, None] + w, slope, converged, int(iterations.max(initial=0)))


def bodies_motion(curve, turn, par, body, v, omega, level=1):
    """Drag, stroke, mount force, accelerations on periodic nodes at constant omega (the
    stroke X of ``isolated``'s docstring: the hull's momentum balance), from ``level`` 1 on
    also theta', theta'', the torque and the input power, at 2 the two cranks' bearing loads
    on the device: a dict of (N, n) arrays."""
    out = motion_array(curve, turn, par, body, v, omega, level)
    v = np.ascontiguousarray(v, dtype=float)
    mo = dict(v=v, force=out[iok.M_FORCE], x=out[iok.M_X], x_dot=out[iok.M_X_DOT], mount=out[iok.M_MOUNT],
              acc_h=out[iok.M_ACC_H], acc_d=out[iok.M_ACC_D], v_d=v + out[iok.M_X_DOT])
    if level >= 1:
        mo.update(theta_dot=out[iok.M_THETA_DOT], theta_ddot=out[iok.M_THETA_DDOT], torque=out[iok.M_TORQUE],
                  power_in=out[iok.M_POWER_IN])
    if level >= 2:
        mo["bearings"] = (out[iok.M_BEARING_1], out[iok.M_BEARING_2])
    return mo


def motion_array(curve, turn, par, body, v, omega, level=1):
    """``bodies_motion`` as the (N_MOTION, N, n) array of ``motion_rows``
    (row by row in compiled code; the rows above ``level`` not filled)."""
    v = np.ascontiguousarray(v, dtype=float)
    nd, n = v.shape
    out = np.empty((iok.N_MOTION, nd, n))
    col = steady._column
    node = lambda a: np.ascontiguousarray(np.broadcast_to(a, (nd, n)), dtype=float)
    table = lambda a: np.ascontiguousarray(a, dtype=float)
    _loops().motion_rows(
        node(turn.theta), node(turn.rho), node(turn.drho), node(turn.dq2), col(np.broadcast_to(omega, (nd, 1))),
        isolated._body_rows(body, nd), isolated._curve_rows(curve, nd), col(par.m), col(par.r), col(par.delta),
        col(np.broadcast_to(par.part_mass, (nd, 1))), table(curve.velocity), table(np.atleast_2d(curve.force)),
        isolated._power_form(curve), v, int(level), out)
    return out


# the row loops (jitted by ``_loops``)

def orbit_rows(q1, omega, bodies, which, x, f, coef, stride, fixed_speed, tol, coarse_tol, max_iter, slow_check,
               max_iter_slow, speed, ripple, slope, converged, iterations):
    """``solve_orbit`` row by row (``orbit_row``): with ``stride`` > 0 a coarse solve on every
    stride-th node (from V = 0 and w = -omega q/M, to ``coarse_tol``) resampled to all
    nodes as the start, else the start is speed (N,) and ripple (N, n); the solve on all nodes.

    q1 (N, n) q at unit drive speed on time-uniform nodes (n = 2^k); omega (N,); bodies
    (N, N_BODY); which (N,) the drag table of each row in f (C, K) and coef (C, K - 1, 4),
    its forces and its pieces in power form; x the tables' grid. Outputs: speed (N,), ripple
    (N, n) the ripple w = y_H' - V, slope (N,) <F'>, converged (N,) bool, iterations (N,) int.
    """
    nd, n = q1.shape
    m = n // 2
    mc = n // stride if stride > 0 else 2
    tw, tw_c = np.empty((3, m + 1)), np.empty((3, mc // 2 + 1))
    fft_twiddles(n, tw)
    fft_twiddles(mc, tw_c)
    parts, parts_c = np.empty((8, m + 1)), np.empty((8, mc // 2 + 1))
    work, work_c = np.empty((6, m + 1)), np.empty((6, mc // 2 + 1))
    q_re, q_im, qc_re, qc_im = np.empty(m + 1), np.empty(m + 1), np.empty(mc // 2 + 1), np.empty(mc // 2 + 1)
    v, w_new, slope_nodes, force = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    wc, qc = np.empty(mc), np.empty(mc)
    idx = np.empty(n, dtype=np.int64)
    start = table_start(x)
    for r in range(nd):
        vm, s, done, it = orbit_row(q1[r], omega[r], bodies[r], x, f[which[r]], coef[which[r]], start, stride,
                                    fixed_speed, tol, coarse_tol, max_iter, slow_check, max_iter_slow, speed[r],
                                    ripple[r], tw, tw_c, parts, parts_c, work, work_c, q_re, q_im, qc_re, qc_im,
                                    v, w_new, slope_nodes, force, wc, qc, idx)
        speed[r], slope[r], converged[r], iterations[r] = vm, s, done, it


def motion_rows(theta, rho, drho, dq2, omega, bodies, which, rotor_mass, radius, delta, part_mass, x, f, coef,
                v, level, out):
    """``bodies_motion`` row by row (``motion_row``): from y_H' = v (N, n) on time-uniform nodes at
    constant omega (N,), the drag, the stroke X = (i W M_H V + F)/(k + i W c) and its rate (the
    mean of V and the Nyquist harmonic of X left out), the mount force and both accelerations
    into out (N_MOTION, N, n); from ``level`` 1 on also theta', theta'', the crank torque and
    the input power, at 2 the two cranks' bearing loads on the device (at theta and theta + Delta).
    """
    nd, n = v.shape
    m = n // 2
    tw = np.empty((3, m + 1))
    fft_twiddles(n, tw)
    work = np.empty((10, m + 1))
    idx, slope = np.empty(n, dtype=np.int64), np.empty(n)
    crank = np.empty((2, n))
    for r in range(nd):
        for j in range(n):
            crank[0, j], crank[1, j] = math.cos(theta[r, j]), math.sin(theta[r, j])
        motion_row(crank, rho[r], drho[r], dq2[r], omega[r], bodies[r], rotor_mass[r], radius[r], delta[r],
                   part_mass[r], x, f[which[r]], coef[which[r]], v[r], level, out[:, r], tw, work, idx, slope, False)
