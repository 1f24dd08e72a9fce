"""Numba kernels of the fast path's steady state: turn nodes, periodic orbit, metrics of a motion.

Plain Python for numba's nopython mode, compiled by ``steady.orbit_module`` together with
the physics functions they call and the scalar kernels of ``transient_kernels``
(``table_drag``, ``table_drag_slope``, ``bisect``, ``scalar_hermite_root``, ``turn_kink_error``): those, the
Hermite and Bernoulli polynomials of ``_quadrature`` and ``XP`` are globals of the
generated module. One design a loop pass, the operations of the numpy formulation in
``_quadrature`` and ``steady`` (kept in tests/simulate/steady_numpy.py as the yardstick),
so that a row's result does not depend on its chunk. Compiled with numba's "numpy" error
model (``JIT_OPTIONS``).
"""
# ruff: noqa: F821  (names resolved in the generated module)
import math

import numpy as np

#: numba options of these kernels (``compiled._generated_module``): IEEE division, inf or NaN
#: as numpy gives under ``errstate`` (the default model tests every divisor: ~5x a table lookup)
JIT_OPTIONS = {"error_model": "numpy"}

# columns of ``steady_rows``' output
(S_SPEED, S_POWER, S_POWER_IN, S_FORWARD, S_ACCEL_PEAK, S_SPEED_MIN, S_SPEED_MAX, S_OUTSIDE,
 S_TORQUE_PEAK, S_BEARING_PEAK, S_BEARING_MEAN) = range(11)
N_STEADY_OUT = 11


def ieee_div(a, b):
    """a / b as numpy gives it under ``errstate(divide="ignore")`` (inf or NaN for b = 0)."""
    if b != 0.0:
        return a / b
    if a == 0.0 or a != a:
        return math.nan
    return math.copysign(math.inf, a) * math.copysign(1.0, b)


def np_max(a, b):
    """``np.maximum`` of two floats (NaN wins)."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


def np_min(a, b):
    """``np.minimum`` of two floats (NaN wins)."""
    if a != a or b != b:
        return math.nan
    return a if a <= b else b


# ------------------------------------------------------------------------------------------
# the turn's nodes

def turn_rows(offset, shared, e_node, e, psi, m, r, delta, theta_m, dthm, weight, theta, rho, drho, q1, dq2):
    """``steady._turn``: node kinematics at unit drive speed, written into the (N, n) outputs.

    offset (N,) phase of node 0 [rad], unless ``shared`` (all nodes at 2 pi j/n: the trigonometry
    of u in ``_quadrature.drive_angle`` and ``drive_angle_rate`` is then done once for all rows);
    e_node, e, psi, m, r, delta (N,) the designs' columns. Along the chain u -> theta_m ->
    theta_v the half angles follow from the gear laws (``crank_half_angle``, ``crank_sincos``)
    and the rotor sums by angle addition: two arctangents a node, no sine or cosine.
    """
    nd, n = theta_m.shape
    sin_half, cos_half, cos_u = np.empty(n), np.empty(n), np.empty(n)
    for j in range(n):
        u = 2.0 * math.pi * j / n
        sin_half[j], cos_half[j], cos_u[j] = math.sin(0.5 * u), math.cos(0.5 * u), math.cos(u)
    for i in range(nd):
        cos_shift, sin_shift, amplitude = rotor_shift(psi[i], delta[i], XP)
        total = 0.0
        for j in range(n):
            if shared:
                u = 2.0 * math.pi * j / n
                su, cu, cos_uj = sin_half[j], cos_half[j], cos_u[j]
            else:
                u = offset[i] + 2.0 * math.pi * j / n
                su, cu, cos_uj = math.sin(0.5 * u), math.cos(0.5 * u), math.cos(u)
            # drive_angle(u, e_n) = crank_angle(u, -e_n), drive_angle_rate = gear_ratio(u, -e_n)
            tm = crank_angle_of_half(u, su, cu, -e_node[i], XP)
            w = gear_ratio_of_cos(cos_uj, -e_node[i])
            sm, cm = crank_half_angle(su, cu, -e_node[i], XP)
            th, rh, drh = crank_kinematics_of_half(tm, sm, cm, 1.0, 0.0, e[i], psi[i], XP)
            cos_v, sin_v = crank_sincos(sm, cm, e[i])
            cos_sum, sin_sum = rotor_sums_of_crank(cos_v, sin_v, cos_shift, sin_shift, amplitude)
            theta_m[i, j], dthm[i, j], theta[i, j], rho[i, j], drho[i, j] = tm, w, th, rh, drh
            q1[i, j] = relative_momentum_of_sums(cos_sum, rh, m[i], r[i])
            dq2[i, j] = relative_momentum_rate_of_sums(cos_sum, sin_sum, rh, drh, m[i], r[i])
            total += w
        for j in range(n):
            weight[i, j] = dthm[i, j] / total


# ------------------------------------------------------------------------------------------
# the periodic orbit

def bracketed_newton(v, mean, slope, lo, hi):
    """``steady._bracketed_newton`` of one row: (v_new, lo, hi)."""
    if mean <= 0:
        lo = np_max(lo, v)
    if mean >= 0:
        hi = np_min(hi, v)
    v_new = v - ieee_div(mean, slope)
    if v_new >= lo and v_new <= hi and math.isfinite(v_new):
        return v_new, lo, hi
    return 0.5 * (lo + hi), lo, hi


def circulant(g, a, out):
    """out = g @ a for an (m, n) operator on periodic samples (the antiderivative, a resampling)."""
    n = out.size
    for i in range(n):
        out[i] = 0.0
    j = 0
    while j + 4 <= g.size:  # four rows a pass: a quarter of the loads and stores of out
        g0, g1, g2, g3 = g[j], g[j + 1], g[j + 2], g[j + 3]
        r0, r1, r2, r3 = a[j], a[j + 1], a[j + 2], a[j + 3]
        for i in range(n):
            out[i] += g0 * r0[i] + g1 * r1[i] + g2 * r2[i] + g3 * r3[i]
        j += 4
    while j < g.size:
        gj, row = g[j], a[j]
        for i in range(n):
            out[i] += gj * row[i]
        j += 1


def fixed_point(q1, weight, dthm, omega, inertia, speed0, pt, tol, max_iter, anti, x, f, d, hw, idx,
                y, force, work, pt_new, rel):
    """``steady._solve_orbit``'s iteration for one row on its nodes: V and p~ (in place).

    pt holds p~'s start and returns its last update; y and force the last evaluation; rel
    (scratch) y' - V = (p~ - q)/M_h at the nodes, kept from the p~ update for the next pass.
    Returns (V, slope d<F>/dV, converged, iterations).
    """
    n = q1.size
    lo, hi = math.inf, -math.inf
    wmax, wmin = -math.inf, math.inf
    for i in range(n):
        w = (pt[i] - omega * q1[i]) / inertia
        rel[i] = w
        wmax, wmin = np_max(wmax, w), np_min(wmin, w)
    lo, hi = -wmax, -wmin
    v = np_min(np_max(speed0, lo), hi)
    slope_out, v_out, done = math.nan, v, False
    it = 0
    for it in range(1, max_iter + 1):
        mean = 0.0
        slope = 0.0
        for i in range(n):
            yi = v + rel[i]
            fi, si, idx[i] = table_drag_slope(yi, x, f, d, hw, idx[i])
            y[i], force[i] = yi, fi
            mean += weight[i] * fi
            slope += weight[i] * si
        v_new, lo, hi = bracketed_newton(v, mean, slope, lo, hi)
        # the ripple, steady._ripple
        for i in range(n):
            work[i] = (force[i] - mean) * dthm[i]
        circulant(work, anti, pt_new)
        pmean = 0.0
        for i in range(n):
            p = ieee_div(-pt_new[i], omega)
            pt_new[i] = p if math.isfinite(p) else 0.0
            pmean += weight[i] * pt_new[i]
        dpt = 0.0
        wmax, wmin = -math.inf, math.inf
        for i in range(n):
            pt_new[i] = pt_new[i] - pmean
            dpt = np_max(dpt, abs(pt_new[i] - pt[i]))
            w = (pt_new[i] - omega * q1[i]) / inertia
            rel[i] = w
            wmax, wmin = np_max(wmax, w), np_min(wmin, w)
        dpt = dpt / inertia
        bound = tol * (1.0 + abs(v))
        done = abs(v_new - v) <= bound and dpt <= bound
        # a p~ update moves every y' by at most dpt: widen the bracket by as much
        lo = np_max(lo - dpt, -wmax)
        hi = np_min(hi + dpt, -wmin)
        for i in range(n):
            pt[i] = pt_new[i]
        slope_out, v_out = slope, v_new
        if done:
            break
        v = v_new
    return v_out, slope_out, done, it


def orbit_rows(q1, weight, dthm, dq2, omega, inertia, stride, x, f, d, hw, levels, j1, j2, j3,
               anti, anti_coarse, resample, tol, coarse_tol, max_iter, kinks, speed, ripple, slope,
               converged, iterations, outside):
    """``steady._solve_orbit`` row by row: coarse solve on every ``stride``-th node, resampled
    start, the solve on all nodes, the kink-corrected Newton step (when ``kinks``).

    q1, weight, dthm, dq2 (N, n) the turn; omega, inertia (N,); x, hw the table's grid and
    spacings, f, d (C, K) forces and node slopes (C = 1 or N); levels (L,), j1..j3 (C', L)
    the kinks; anti (n, n), anti_coarse (m, m) the antiderivative, resample (m, n) the
    trigonometric interpolation from m = n/stride nodes (None-like: stride 0, no coarse
    solve: speed and ripple hold the start). Outputs: speed, slope (N,), ripple (N, n),
    converged, outside (N,) bool and iterations (N,) int.
    """
    nd, n = q1.shape
    m = n // stride if stride > 0 else 0
    idx = np.empty(n, dtype=np.int64)
    y, force, work, pt_new, rel = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    below = np.zeros(n, dtype=np.int64)  # turn_kink_error's level counts (any start works)
    qc, wc, tc = np.empty(m), np.empty(m), np.empty(m)
    ptc, ptc_new = np.empty(m), np.empty(m)
    start = min(max(bisect(x, 0.0, True) - 1, 0), x.size - 2)
    per_curve = f.shape[0] > 1
    per_kinks = j1.shape[0] > 1
    lo_v, hi_v = x[0], x[x.size - 1]
    for r in range(nd):
        c = r if per_curve else 0
        ck = r if per_kinks else 0
        fr, dr = f[c], d[c]
        om, mh = omega[r], inertia[r]
        pt = ripple[r]
        v0 = speed[r]
        if m > 0:
            # the coarse turn (``_Turn.every``): every stride-th node, weights renormalised
            total = 0.0
            for i in range(m):
                qc[i], tc[i] = q1[r, i * stride], dthm[r, i * stride]
                total += tc[i]
                ptc[i] = 0.0
            for i in range(m):
                wc[i] = tc[i] / total
            idx[:m] = start
            v0, _, _, _ = fixed_point(qc, wc, tc, om, mh, 0.0, ptc, coarse_tol, max_iter, anti_coarse, x, fr, dr,
                                      hw, idx[:m], y[:m], force[:m], work[:m], ptc_new, rel[:m])
            circulant(ptc, resample, pt)
        idx[:] = start
        v, s, done, it = fixed_point(q1[r], weight[r], dthm[r], om, mh, v0, pt, tol, max_iter, anti, x, fr, dr, hw,
                                     idx, y, force, work, pt_new, rel)
        if kinks:
            # the last evaluation differs from the solution by < tol: its kink error
            err = turn_kink_error(y, force, 0.0, om, q1[r], weight[r], dthm[r], dq2[r], mh, levels, j1[ck], j2[ck],
                                  j3[ck], below)
            v = v + ieee_div(err, s)
        speed[r], slope[r], converged[r], iterations[r] = v, s, done, it
        out = False
        for i in range(n):
            if y[i] < lo_v or y[i] > hi_v:
                out = True
        outside[r] = out


# ------------------------------------------------------------------------------------------
# metrics of a sampled motion: one row's closed node arrays (m + 1) over m intervals

def knot_count(knots, v, j):
    """(number of knots <= v, number equal to v), the first walked from j (its value nearby)."""
    k = knots.size
    while j > 0 and knots[j - 1] > v:
        j -= 1
    while j < k and knots[j] <= v:
        j += 1
    equal = 0
    while equal < j and knots[j - 1 - equal] == v:
        equal += 1
    return j, equal


def kink_term(s, h, g, g2, j1, j2, j3):
    """``_quadrature.Crossings.kink_error``'s error of one crossing (before the factor a)."""
    sign = 1.0 if g > 0 else (-1.0 if g < 0 else 0.0)
    k1 = j1 * abs(g)
    k2 = j2 * g * abs(g) + sign * j1 * g2
    k3 = j3 * abs(g) ** 3 + 3.0 * sign * j2 * g * g2
    return h ** 3 / 6.0 * _bernoulli3(s) * k2 - h ** 2 / 2.0 * _bernoulli2(s) * k1 - h ** 4 / 24.0 * _bernoulli4(s) * k3


def wrap_index(j, period):
    """j % period for j a few periods off [0, period) (an integer division costs ~30 cycles)."""
    while j < 0:
        j += period
    while j >= period:
        j -= period
    return j


def cell_whole(g, h, i, m, last, wrap, whole):
    """``_quadrature.cell_integrals`` of interval i over the whole interval (a = 0, b = 1)."""
    if wrap:
        period = max(last, 1)
        w = whole[1]
        total = 0.0
        for k in range(4):
            total = total + g[wrap_index(i - 1 + k, period)] * w[k]
        return total * h[i]
    first = min(max(i - 1, 0), max(last - 3, 0))
    shift = min(max(first - (i - 1), -1), 1)
    w = whole[shift + 1]
    total = 0.0
    for k in range(4):
        total = total + g[min(first + k, m)] * w[k]
    return total * h[i]


def positive_time(x0, x1, dx0, dx1, t0, t1, e0, e1):
    """``_quadrature._positive_time`` of one interval with a sign change: (time with x > 0, root s)."""
    s = scalar_hermite_root(x0, x1, dx0, dx1)
    t_s = hermite_value(s, t0, t1, e0, e1)
    return (t_s - t0 if x0 > 0 else t1 - t_s), s


def partial_energy(v, dv, t, dt_du, h, i, lo, hi, x, f, d, hw, gauss_x, gauss_w, j):
    """``_quadrature._partial_energy`` of interval i over [lo, hi] (Gauss points on the Hermites):
    (energy, the table interval of the last point, the search's start for the next)."""
    hh = h[i]
    v0, v1, d0, d1 = v[i], v[i + 1], dv[i] * hh, dv[i + 1] * hh
    t0, t1, e0, e1 = t[i], t[i + 1], dt_du[i] * hh, dt_du[i + 1] * hh
    total = 0.0
    for k in range(gauss_x.size):
        s = lo + (hi - lo) * 0.5 * (1.0 + gauss_x[k])
        vs = hermite_value(s, v0, v1, d0, d1)
        ts = hermite_slope(s, t0, t1, e0, e1)
        fs, j = table_drag(vs, x, f, d, hw, j)
        total += gauss_w[k] * fs * vs * ts
    return 0.5 * (hi - lo) * total, j


def state_row(v, dv, force, power_in, q, t, dt_du, h, m, last, wrap, periodic, inertia, x, f, d, hw, knots,
              p1, p2, p3, f1, f2, f3, w1, w2, w3, whole, gauss_x, gauss_w, work):
    """``steady._state_metrics``' integrals of one row: (P_av mean, P_in mean, P_md) [W].

    v, dv, force, power_in, q, t, dt_du: closed node arrays (m + 1) of y', dy'/du, F, P_in,
    q and the times and time density; h (m,); last: the last node; wrap: the nodes span whole
    turns; periodic: one turn (forward pieces wrap around). p1..p3, f1..f3, w1..w3: the jumps
    of G', G'', G''' at the knots for G = F v, F, and F v ahead. work: (9, m + 1).
    """
    err_p, err_in, err_fw = work[0], work[1], work[2]
    g_drag, g_in = work[3], work[4]
    energy, duration, root, flags = work[5], work[6], work[7], work[8]
    for i in range(m + 1):
        g_drag[i] = force[i] * v[i] * dt_du[i]
        g_in[i] = power_in[i] * dt_du[i]
    # kink errors of the three drag terms (``Crossings.kink_error``): the knots strictly
    # between y0 and y1, counted by a search walked from the previous node's
    below, at = knot_count(knots, v[0], bisect(knots, v[0], True))
    for i in range(m):
        e_p, e_in, e_fw = 0.0, 0.0, 0.0
        y0, y1 = v[i], v[i + 1]
        below1, at1 = knot_count(knots, y1, below)
        # searchsorted(knots, min, "right") and searchsorted(knots, max, "left")
        lo = below if y0 <= y1 else below1
        hi = below1 - at1 if y0 <= y1 else below - at
        below, at = below1, at1
        if hi > lo:
            hh = h[i]
            d0, d1 = dv[i] * hh, dv[i + 1] * hh
            safe = hh if hh > 0 else 1.0
            a_in0, a_in1 = -q[i] * dt_du[i] / inertia, -q[i + 1] * dt_du[i + 1] / inertia
            for lev in range(lo, hi):
                xk = knots[lev]
                s = scalar_hermite_root(y0 - xk, y1 - xk, d0, d1)
                g = hermite_slope(s, y0, y1, d0, d1) / safe
                g2 = hermite_curvature(s, y0, y1, d0, d1) / safe ** 2
                at_d = dt_du[i] + s * (dt_du[i + 1] - dt_du[i])
                e_p += kink_term(s, hh, g, g2, p1[lev], p2[lev], p3[lev]) * at_d
                e_in += kink_term(s, hh, g, g2, f1[lev], f2[lev], f3[lev]) * (a_in0 + s * (a_in1 - a_in0))
                e_fw += kink_term(s, hh, g, g2, w1[lev], w2[lev], w3[lev]) * at_d
        err_p[i], err_in[i], err_fw[i] = e_p, e_in, e_fw
    # the drag work and the input energy: the trapezoid on whole turns, else the Gregory ends
    e_drag, e_input = 0.0, 0.0
    for i in range(m):
        if wrap:
            e_drag += 0.5 * (g_drag[i] + g_drag[i + 1]) * h[i] - err_p[i]
            e_input += 0.5 * (g_in[i] + g_in[i + 1]) * h[i] - err_in[i]
        else:
            e_drag += cell_whole(g_drag, h, i, m, last, False, whole) - err_p[i]
            e_input += cell_whole(g_in, h, i, m, last, False, whole) - err_in[i]
    span = t[last] - t[0]
    kinetic = 0.5 * inertia * (v[last] ** 2 - v[0] ** 2)
    p_mean = ieee_div(kinetic + e_drag, span)
    p_in = ieee_div(e_input, span)

    # P_md (``_quadrature.forward_power``): flags 1 = y' > 0 at the interval's start,
    # 2 = at its end, 4 = a sign change, 8 = the forward part [lo, hi] is not empty
    lo_part, hi_part = err_p, err_in  # reused: the forward part of each interval
    for i in range(m):
        p0, p1_ = v[i] > 0, v[i + 1] > 0
        cross = p0 != p1_
        dur = t[i + 1] - t[i] if (p0 and p1_) else 0.0
        s = 0.0
        if cross:
            hh = h[i]
            dur, s = positive_time(v[i], v[i + 1], dv[i] * hh, dv[i + 1] * hh, t[i], t[i + 1], dt_du[i] * hh,
                                   dt_du[i + 1] * hh)
        lo_i = s if (cross and not p0) else (0.0 if p0 else 1.0)
        hi_i = np_max(s if (cross and p0) else (1.0 if (p0 or p1_) else 0.0), lo_i)
        duration[i], root[i], lo_part[i], hi_part[i] = dur, s, lo_i, hi_i
        e = cell_whole(g_drag, h, i, m, last, periodic, whole) if (p0 and p1_) else 0.0
        if p0 or p1_:
            e = e - err_fw[i]
        energy[i] = e
        flags[i] = (1 if p0 else 0) + (2 if p1_ else 0) + (4 if cross else 0) + (8 if hi_i > lo_i else 0)
    # intervals with a root and their neighbours: Gauss points on the Hermite of y'
    j = min(max(bisect(x, 0.0, True) - 1, 0), x.size - 2)  # y' is near 0 there
    for i in range(m):
        fl = int(flags[i])
        near = fl & 4 != 0
        if periodic:
            near = near or (int(flags[wrap_index(i - 1, m)]) & 4 != 0) or (int(flags[wrap_index(i + 1, m)]) & 4 != 0)
        else:
            near = near or (i > 0 and int(flags[i - 1]) & 4 != 0) or (i < m - 1 and int(flags[i + 1]) & 4 != 0)
        if near and fl & 8 != 0 and h[i] > 0:
            e, j = partial_energy(v, dv, t, dt_du, h, i, lo_part[i], hi_part[i], x, f, d, hw, gauss_x, gauss_w, j)
            energy[i] = e - err_fw[i] if fl & 3 != 0 else e
    # the pieces: one starts where y' turns positive (and, in a window, at its start)
    count = 0
    for i in range(m):
        fl = int(flags[i])
        if (fl & 4 != 0 and fl & 2 != 0) or (not periodic and i == 0 and fl & 1 != 0):
            count += 1
        root[i] = count - 1  # reused: the piece label
    whole_turn = False
    if periodic and count == 0 and v[0] > 0:
        whole_turn = True
        count = 1
    e_piece, t_piece = g_drag, g_in  # reused: per-piece sums
    for k in range(count):
        e_piece[k], t_piece[k] = 0.0, 0.0
    for i in range(m):
        label = int(root[i])
        if whole_turn:
            label = 0
        elif periodic and label < 0:
            label = count - 1
        if int(flags[i]) & 3 != 0 and label >= 0:
            e_piece[label] += energy[i]
            t_piece[label] += duration[i]
    return p_mean, p_in, piece_mean(e_piece, t_piece, count)


def piece_mean(energy, duration, count):
    """``metrics.power_forward`` of the first ``count`` pieces: the mean of their mean powers
    over those of positive duration, 0 without any [W]."""
    total, real = 0.0, 0
    for k in range(count):
        if duration[k] > 0:
            total += energy[k] / duration[k]
            real += 1
    return total / real if real > 0 else 0.0


def state_rows(v, dv, force, power_in, q, t, dt_du, h, last, wrap, periodic, inertia, x, f, d, hw, knots,
               p1, p2, p3, f1, f2, f3, w1, w2, w3, whole, gauss_x, gauss_w, out):
    """``state_row`` for each row of (N, m + 1) closed node arrays: out (N, 3) P_av, P_in, P_md [W].

    last (N,) int, wrap (N,) bool; f, d (C, K) and the jumps (C', K) per curve (C, C' = 1 or N).
    """
    nd, m1 = v.shape
    m = m1 - 1
    work = np.empty((9, m1))
    per_curve = f.shape[0] > 1
    per_kinks = p1.shape[0] > 1
    for r in range(nd):
        c = r if per_curve else 0
        k = r if per_kinks else 0
        out[r, 0], out[r, 1], out[r, 2] = state_row(
            v[r], dv[r], force[r], power_in[r], q[r], t[r], dt_du[r], h[r], m, last[r], wrap[r], periodic,
            inertia[r], x, f[c], d[c], hw, knots, p1[k], p2[k], p3[k], f1[k], f2[k], f3[k], w1[k], w2[k], w3[k],
            whole, gauss_x, gauss_w, work)


# ------------------------------------------------------------------------------------------
# the steady turn: motion, state metrics, loads and ranges

def turn_peak(f, n):
    """``_quadrature.periodic_peak`` of one row's n periodic samples."""
    j = 0
    for i in range(1, n):
        if f[i] > f[j]:
            j = i
    fm2, fm1, f0, fp1, fp2 = f[(j - 2) % n], f[(j - 1) % n], f[j], f[(j + 1) % n], f[(j + 2) % n]
    c1 = (8.0 * (fp1 - fm1) - (fp2 - fm2)) / 12.0
    c2 = (16.0 * (fp1 + fm1) - (fp2 + fm2) - 30.0 * f0) / 24.0
    c3 = ((fp2 - fm2) - 2.0 * (fp1 - fm1)) / 12.0
    c4 = ((fp2 + fm2) - 4.0 * (fp1 + fm1) + 6.0 * f0) / 24.0
    x = -c1 / (2.0 * c2) if c2 < 0 else 0.0
    x = 0.0 if x != x else x
    x = min(max(x, -0.5), 0.5)
    for _ in range(3):
        d1 = c1 + 2.0 * c2 * x + 3.0 * c3 * x * x + 4.0 * c4 * x ** 3
        d2 = 2.0 * c2 + 6.0 * c3 * x + 12.0 * c4 * x * x
        x = min(max(x - (d1 / d2 if d2 < 0 else 0.0), -1.0), 1.0)
    peak = f0 + c1 * x + c2 * x * x + c3 * x ** 3 + c4 * x ** 4
    return np_max(peak, f0)


def turn_peak_hermite(f, df, n, h):
    """``_quadrature.periodic_peak_hermite`` of one row: max f from samples f, df/du (n), spacing h."""
    j = 0
    for i in range(1, n):
        if f[i] > f[j]:
            j = i
    i0 = j if df[j] > 0 else (j - 1) % n
    i1 = (i0 + 1) % n
    y0, y1 = f[i0], f[i1]
    d0, d1 = df[i0] * h, df[i1] * h
    a = 6.0 * (y0 - y1) + 3.0 * (d0 + d1)
    b = -6.0 * (y0 - y1) - 4.0 * d0 - 2.0 * d1
    c = d0
    disc = math.sqrt(np_max(b * b - 4.0 * a * c, 0.0))
    qq = -0.5 * (b + math.copysign(disc, b))
    best = f[j]
    for rr in (ieee_div(qq, a), ieee_div(c, qq)):
        if math.isfinite(rr) and rr > 0 and rr < 1:
            best = np_max(best, hermite_value(rr, y0, y1, d0, d1))
    return best


def positive_share(x, dx, t, dt_du, h, m, sign, level):
    """``_quadrature.positive_fraction`` of sign (x - level) on closed samples (m + 1)."""
    total = 0.0
    for i in range(m):
        x0, x1 = sign * (x[i] - level), sign * (x[i + 1] - level)
        p0, p1 = x0 > 0, x1 > 0
        if p0 and p1:
            total += t[i + 1] - t[i]
        elif p0 != p1:
            hh = h[i]
            total += positive_time(x0, x1, sign * dx[i] * hh, sign * dx[i + 1] * hh, t[i], t[i + 1],
                                   dt_du[i] * hh, dt_du[i + 1] * hh)[0]
    return total / (t[m] - t[0])


def steady_rows(theta_m, dthm, weight, theta, rho, drho, q1, dq2, omega, inertia, rotor_mass, radius, delta,
                part_mass, speed, ripple, x, f, d, hw, knots, p1, p2, p3, f1, f2, f3, w1, w2, w3, whole,
                gauss_x, gauss_w, out, bearing):
    """``steady._steady_metrics`` row by row, on the converged orbit (V, p~).

    The turn (N, n) and the designs' columns (N,); out (N, N_STEADY_OUT) the S_ columns;
    bearing (N, n) the bearing load F_r [N] at the nodes (for ISO 281's mean load).
    """
    nd, n = q1.shape
    h = np.full(n, 2.0 * math.pi / n)
    v, dv, force, power_in, q = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
    t, dt_du, accel, motor = np.empty(n + 1), np.empty(n + 1), np.empty(n), np.empty(n)
    accel_out = np.empty(n)
    work = np.empty((9, n + 1))
    per_curve = f.shape[0] > 1
    per_kinks = p1.shape[0] > 1
    lo_v, hi_v = x[0], x[x.size - 1]
    for r in range(nd):
        c = r if per_curve else 0
        k = r if per_kinks else 0
        om, mh = omega[r], inertia[r]
        fr, dr = f[c], d[c]  # the row's views once (a view a node costs its reference count)
        j = 0
        mean_v, mean_bearing = 0.0, 0.0
        for i in range(n):
            qi = om * q1[r, i]
            vi = hull_velocity(mh * speed[r] + ripple[r, i], qi, mh)
            fi, j = table_drag(vi, x, fr, dr, hw, j)
            theta_dot = rho[r, i] * om
            theta_ddot = rho[r, i] * 0.0 + drho[r, i] * om * om
            acc = hull_acceleration(fi, 0.0 * q1[r, i] + om * om * dq2[r, i], mh)
            torque = crank_torque(theta[r, i], theta_ddot, acc, rotor_mass[r], radius[r], delta[r], XP)
            v[i], force[i], q[i], accel[i] = vi, fi, qi, acc
            power_in[i] = input_power(torque, theta_dot)
            t[i], dt_du[i] = theta_m[r, i] / om, dthm[r, i] / om
            dv[i] = acc * dt_du[i]
            motor[i] = abs(motor_torque(torque, rho[r, i]))
            bearing[r, i] = bearing_load(theta_dot, theta_ddot, part_mass[r], radius[r], XP)
            mean_v += weight[r, i] * vi
            mean_bearing += weight[r, i] * bearing[r, i]
        # closed: the first node one period on
        v[n], dv[n], force[n], power_in[n], q[n], dt_du[n] = v[0], dv[0], force[0], power_in[0], q[0], dt_du[0]
        t[n] = t[0] + 2.0 * math.pi / om
        out[r, S_SPEED] = mean_v
        out[r, S_POWER], out[r, S_POWER_IN], out[r, S_FORWARD] = state_row(
            v, dv, force, power_in, q, t, dt_du, h, n, n, True, True, mh, x, fr, dr, hw, knots, p1[k], p2[k],
            p3[k], f1[k], f2[k], f3[k], w1[k], w2[k], w3[k], whole, gauss_x, gauss_w, work)
        for i in range(n):
            accel_out[i] = abs(accel[i])
        out[r, S_ACCEL_PEAK] = turn_peak(accel_out, n)
        for i in range(n):
            accel_out[i] = -v[i]
            work[0, i] = -dv[i]
        out[r, S_SPEED_MIN] = -turn_peak_hermite(accel_out, work[0], n, h[0])
        out[r, S_SPEED_MAX] = turn_peak_hermite(v, dv, n, h[0])
        out[r, S_OUTSIDE] = (positive_share(v, dv, t, dt_du, h, n, 1.0, hi_v)
                             + positive_share(v, dv, t, dt_du, h, n, -1.0, lo_v))
        out[r, S_TORQUE_PEAK] = turn_peak(motor, n)
        out[r, S_BEARING_PEAK] = turn_peak(bearing[r], n)
        out[r, S_BEARING_MEAN] = mean_bearing
