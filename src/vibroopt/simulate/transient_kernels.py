"""Numba kernels of the fast path's transient: RK4 of the turn-averaged momentum equation.

Plain Python for numba's nopython mode, compiled by ``compiled.transient_module`` together
with the physics functions they call (``drive_motion``, ``_hermite``, ``hermite_value``,
``hermite_slope``, ``hermite_curvature`` and the Bernoulli polynomials of ``_quadrature``
are globals of that module). One design a loop pass: the node rule's <F> on the turn's
phase nodes, the kink correction of ``_quadrature.Crossings.kink_error`` for the rows that
ask for it, and the RK4 steps of ``steady._transient_metrics`` (docs/model.md).
"""
# ruff: noqa: F821  (names resolved in the generated module)
import math

import numpy as np

# columns of the per-design parameter array of ``transient_run``
R_SPEED, R_UP, R_HOLD, R_DOWN, R_COSINE, R_INERTIA, R_ORBIT_SPEED, R_KINKS = range(8)
N_ROW = 8
#: the kink error of <F> is evaluated at the first RK4 stage of each step and held over the
#: step's other stages (rk4_pieces calls the rate KINK_STAGES = 4 times a step, in order):
#: it is small and varies slowly along the run, and at a steady state it is the exact one
#: (the run settles on the same orbit); an evaluation costs ~40 ns a crossed level, ~100
#: levels a turn on the search's tables. Against an evaluation at every stage this moves the
#: bar metrics by <= 2e-4 (eta_effective, designs-10k rows) and the accuracy benchmark's
#: worst error from 4.9e-4 to 4.6e-4; on tables of 1-0.005 m/s the worst errors not at all
KINK_STAGES = 4


def table_drag(v, x, f, d, hw, j):
    """(F_id(v), interval): ``DragCurve.__call__`` of one curve, the search walked from interval j.

    The phase nodes' velocities move little between calls: starting at the node's previous
    interval makes the search O(1). (The window's kernel calls it; ``turn_mean_drag``, the
    hot loop, writes it out with the table in power form.)
    """
    k = x.size
    if v < x[0]:
        return f[0] * (v / x[0]) ** 2, j
    if v > x[k - 1]:
        return f[k - 1] * (v / x[k - 1]) ** 2, j
    while j > 0 and v < x[j]:
        j -= 1
    while j < k - 2 and v >= x[j + 1]:
        j += 1
    return _hermite((v - x[j]) / hw[j], hw[j], f[j], f[j + 1], d[j], d[j + 1]), j


def power_form(f, d, h, out):
    """The drag table's cubic Hermite pieces (``drag._hermite``) in powers of v - x_j into out (K - 1, 4).

    f, d : (K,) one curve's forces [N] and node slopes [N s/m]; h : (K - 1,) spacings [m/s].
    Piece j is c0 + c1 t + c2 t^2 + c3 t^3, t = v - x_j in [0, h_j]: no division an evaluation.
    """
    for j in range(h.size):
        y0, y1, d0, d1, hj = f[j], f[j + 1], d[j], d[j + 1], h[j]
        out[j, 0] = y0
        out[j, 1] = d0
        out[j, 2] = (3.0 * (y1 - y0) / hj - 2.0 * d0 - d1) / hj
        out[j, 3] = (2.0 * (y0 - y1) / hj + d0 + d1) / (hj * hj)
    return out


def table_drag_slope(v, x, f, d, hw, j):
    """(F_id(v), dF_id/dv, interval): ``DragCurve.value_and_slope`` of one curve, walked from interval j
    (the orbit's and the isolated path's kernels)."""
    k = x.size
    if v < x[0]:
        return f[0] * (v / x[0]) ** 2, 2.0 * f[0] * v / x[0] ** 2, j
    if v > x[k - 1]:
        return f[k - 1] * (v / x[k - 1]) ** 2, 2.0 * f[k - 1] * v / x[k - 1] ** 2, j
    while j > 0 and v < x[j]:
        j -= 1
    while j < k - 2 and v >= x[j + 1]:
        j += 1
    s = (v - x[j]) / hw[j]
    return (_hermite(s, hw[j], f[j], f[j + 1], d[j], d[j + 1]),
            _hermite_slope(s, hw[j], f[j], f[j + 1], d[j], d[j + 1]), j)


def bisect(a, v, right):
    """``np.searchsorted(a, v, side="right" if right else "left")`` for a sorted array a."""
    lo, hi = 0, a.size
    while lo < hi:
        mid = (lo + hi) // 2
        if a[mid] < v or (right and a[mid] == v):
            lo = mid + 1
        else:
            hi = mid
    return lo


def scalar_hermite_root(y0, y1, d0, d1):
    """``_quadrature.hermite_root`` for floats: secant start, three clipped Newton steps."""
    gap = y0 - y1
    s = y0 / gap if gap != 0.0 else 0.5
    s = min(max(s, 0.0), 1.0)
    for _ in range(3):
        dh = hermite_slope(s, y0, y1, d0, d1)
        if dh != 0.0:
            s = min(max(s - hermite_value(s, y0, y1, d0, d1) / dh, 0.0), 1.0)
    return s


def turn_kink_error(y, force, alpha, omega, q1, weight, dthm, dq2, inertia, levels, j1, j2, j3, below):
    """The node rule's kink error of <F> over one turn [N] (the numpy formulation: tests/simulate/steady_numpy.py).

    y, force : the hull speeds and drags at the turn's n nodes; levels, j1..j3: the kinks
    (table nodes) and the jumps of F', F'', F''' there. ``below`` (n,) holds the number of
    levels <= y at each node from the previous call (any start works): walked from there,
    it tells which levels an interval crosses without a search, and only the crossed
    levels cost anything.
    """
    n = y.size
    n_lev = levels.size
    h = 2.0 * math.pi / n
    # no level within the turn's speeds (the usual case for the table's ends): no crossing
    lo_v, hi_v = y[0], y[0]
    for i in range(n):
        lo_v = min(lo_v, y[i])
        hi_v = max(hi_v, y[i])
    first = bisect(levels, lo_v, False)
    if first >= n_lev or levels[first] > hi_v:
        return 0.0
    for i in range(n):
        k = below[i]
        v = y[i]
        while k > 0 and levels[k - 1] > v:
            k -= 1
        while k < n_lev and levels[k] <= v:
            k += 1
        below[i] = k
    err = 0.0
    for i in range(n):
        i1 = i + 1 if i + 1 < n else 0
        y0, y1 = y[i], y[i1]
        # the levels in [min, max) of the interval's ends (np.searchsorted right and left)
        if y0 <= y1:
            lo, hi, top = below[i], below[i1], y1
        else:
            lo, hi, top = below[i1], below[i], y0
        if hi > 0 and levels[hi - 1] == top:
            hi -= 1
        if hi <= lo:
            continue
        # the slopes of y(u) at both ends: the hull's acceleration times dt/du
        d0, d1 = 0.0, 0.0
        if omega > 0:
            d0 = -(force[i] + (alpha * q1[i] + omega * omega * dq2[i])) / inertia * dthm[i] / omega * h
            d1 = -(force[i1] + (alpha * q1[i1] + omega * omega * dq2[i1])) / inertia * dthm[i1] / omega * h
        a0, a1 = weight[i] / h, weight[i1] / h
        for lev in range(lo, hi):
            x = levels[lev]
            s = scalar_hermite_root(y0 - x, y1 - x, d0, d1)
            g = hermite_slope(s, y0, y1, d0, d1) / h
            g2 = hermite_curvature(s, y0, y1, d0, d1) / (h * h)
            sign = 1.0 if g > 0 else (-1.0 if g < 0 else 0.0)
            k1 = j1[lev] * abs(g)
            k2 = j2[lev] * g * abs(g) + sign * j1[lev] * g2
            k3 = j3[lev] * abs(g) ** 3 + 3.0 * sign * j2[lev] * g * g2
            e = (h ** 3 / 6.0 * _bernoulli3(s) * k2 - h ** 2 / 2.0 * _bernoulli2(s) * k1
                 - h ** 4 / 24.0 * _bernoulli4(s) * k3)
            err += e * (a0 + s * (a1 - a0))
    return err


def turn_mean_drag(p, omega, alpha, args):
    """The node rule's <F> [N] at momentum P without p~, kink-corrected when ``kinks``.

    args : (q1, weight, dthm, dq2, inertia, x, f, coef, idx, y, force, kinks, levels, j1, j2, j3,
    below, memo), one tuple (the RK4 stages inline this function: a call with eighteen
    arguments cost about a fifth of the transient); memo : (2,) the calls since the count
    was reset and the last kink error evaluated.
    """
    q1, weight, dthm, dq2, inertia, x, f, coef, idx, y, force, kinks, levels, j1, j2, j3, below, memo = args
    total = 0.0
    k = x.size
    x0, x1, f0, f1 = x[0], x[k - 1], f[0], f[k - 1]
    # y' = (P - omega q1)/M_h with the division hoisted out of the node loop
    p_h, omega_h = p / inertia, omega / inertia
    for i in range(q1.size):
        v = p_h - omega_h * q1[i]
        # ``table_drag`` with the table in power form (coef, ``power_form``), written out: the
        # hot loop, 2-4x slower through a helper returning (F, interval) (numba)
        j = idx[i]
        if v < x0:
            fi = f0 * (v / x0) ** 2
        elif v > x1:
            fi = f1 * (v / x1) ** 2
        else:
            while j > 0 and v < x[j]:
                j -= 1
            while j < k - 2 and v >= x[j + 1]:
                j += 1
            t = v - x[j]
            fi = coef[j, 0] + t * (coef[j, 1] + t * (coef[j, 2] + t * coef[j, 3]))
        idx[i] = j
        y[i] = v
        force[i] = fi
        total += weight[i] * fi
    if kinks:
        # the error at the step's first stage, held over its other three (``KINK_STAGES``)
        if memo[0] % KINK_STAGES == 0:
            memo[1] = turn_kink_error(y, force, alpha, omega, q1, weight, dthm, dq2, inertia, levels, j1, j2, j3, below)
        memo[0] += 1
        total -= memo[1]
    return total


def drive_rate(t, row):
    """(omega_m, alpha_m) of the design's profile at time t."""
    if row[R_COSINE] > 0.5:
        _, om, al = drive_motion(t, row[R_SPEED], row[R_UP], row[R_HOLD], row[R_DOWN], "cosine", XP)
    else:
        _, om, al = drive_motion(t, row[R_SPEED], row[R_UP], row[R_HOLD], row[R_DOWN], "linear", XP)
    return om, al


def rk4_pieces(rate, args, row, marks_r, steps_r, bias, out, r):
    """RK4 on dP/dt = -(rate(P, omega_m, alpha_m, args) - bias omega_m^2) and int P dt through one row's marks.

    rate : a jitted <F> [N] of the momentum P [kg m/s] at the drive's (omega_m, alpha_m) of
    ``drive_rate``; row : the design's row (its drive columns first); marks_r : (M,) sorted
    times [s]; steps_r : (M - 1,) RK4 steps of each piece. Writes out[:, r]: P, int P dt at
    each mark and dP/dt at the start of the piece from each (classical RK4, with int P dt
    by its own Simpson weights of the stages).
    """
    p = 0.0
    y_int = 0.0
    for m in range(3):
        out[m, r, 0] = 0.0
    for seg in range(marks_r.size - 1):
        t0 = marks_r[seg]
        n_steps = steps_r[seg]
        h = (marks_r[seg + 1] - t0) / n_steps
        half = 0.5 * h
        om0, al0 = drive_rate(t0, row)
        for step in range(n_steps):
            om1, al1 = drive_rate(t0 + half * (2 * step + 1), row)
            om2, al2 = drive_rate(t0 + half * (2 * step + 2), row)
            k1 = -(rate(p, om0, al0, args) - bias * om0 * om0)
            if step == 0:
                out[2, r, seg] = k1
            k2 = -(rate(p + half * k1, om1, al1, args) - bias * om1 * om1)
            k3 = -(rate(p + half * k2, om1, al1, args) - bias * om1 * om1)
            k4 = -(rate(p + h * k3, om2, al2, args) - bias * om2 * om2)
            y_int = y_int + h * (p + h * (k1 + k2 + k3) / 6.0)
            p = p + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
            om0, al0 = om2, al2
        out[0, r, seg + 1] = p
        out[1, r, seg + 1] = y_int
    out[2, r, marks_r.size - 1] = 0.0


def transient_run(rows, marks, steps, q1, weight, dthm, dq2, x, f, d, hw, levels, j1, j2, j3, out):
    """RK4 on dP/dt = -(<F>(P, omega_m(t)) - b omega_m^2) and int P dt through the sorted marks.

    rows : (N, N_ROW) the designs' drive, M_h, steady-orbit speed V and kink flag;
    marks : (N, M) sorted times [s]; steps : (N, M - 1) RK4 steps of each piece;
    q1, weight, dthm, dq2 : (N, n) the turn's node data (``steady._Turn``);
    x, hw : the table's grid and spacings; f, d : (C, K) forces and node slopes (C = 1 or N);
    levels (L,), j1..j3 (C, L): the kinks corrected in the rows that ask for them.
    The bias b makes <F> vanish at the steady orbit (its rule without p~, scaled by omega_m^2).
    out : (3, N, M) P, int P dt at each mark and dP/dt at the start of the piece from each.
    """
    nd, n = q1.shape
    per_curve = f.shape[0] > 1
    idx = np.empty(n, dtype=np.int64)
    y = np.empty(n)
    force = np.empty(n)
    below = np.zeros(n, dtype=np.int64)
    memo = np.zeros(2)
    cr = np.empty((hw.size, 4))
    start = min(max(bisect(x, 0.0, True) - 1, 0), x.size - 2)
    for r in range(nd):
        c = r if per_curve else 0
        row = rows[r]
        fr = f[c]
        if r == 0 or per_curve:
            power_form(fr, d[c], hw, cr)
        k1r, k2r, k3r = j1[c], j2[c], j3[c]
        qr, wr, tr, sr = q1[r], weight[r], dthm[r], dq2[r]
        inertia = row[R_INERTIA]
        kinks = row[R_KINKS] > 0.5
        omega_s = row[R_SPEED]
        idx[:] = start
        args = (qr, wr, tr, sr, inertia, x, fr, cr, idx, y, force, kinks, levels, k1r, k2r, k3r, below, memo)
        memo[0] = 0.0
        bias = turn_mean_drag(row[R_ORBIT_SPEED] * inertia, omega_s, 0.0, args) / (omega_s * omega_s)
        memo[0] = 0.0  # the RK4 steps' first stages are the calls 0, 4, 8, ...
        rk4_pieces(turn_mean_drag, args, row, marks[r], steps[r], bias, out, r)
