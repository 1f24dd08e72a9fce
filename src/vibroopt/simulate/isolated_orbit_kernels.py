"""Numba kernels of the isolated fast path's steady state: the periodic orbit of the two
bodies, their motion on its nodes, the steady turn's peaks and the window's nodes; each
as a row function (``orbit_row``, ``motion_row``, ``kink_row``, ``steady_row``), its rows'
loop, and the two one-pass kernels that chain them (``steady_turn_rows``: the steady state
on flat per-row node counts; ``window_state_rows``: the window).

Plain Python for numba's nopython mode, compiled by ``isolated._orbit_module`` (through
``compiled._generated_module``) with the real FFT of ``isolated_kernels`` (``rfft_row``,
``irfft_row``), ``orbit_kernels``' Newton step, peaks and ranges, its state integrals (``state_row``) and the
physics functions of the motion as globals; the drag table in power form (``transient_kernels.power_form``).
One design a loop pass, the operations of the numpy formulation (kept in
tests/simulate/isolated_numpy.py as the yardstick), so that a row's result does not depend
on its chunk. Compiled with numba's error_model="numpy" (``JIT_OPTIONS``).
"""
# ruff: noqa: F821  (names resolved in the generated module)
import math

import numpy as np

JIT_OPTIONS = {"error_model": "numpy"}

# columns of the bodies' array: M, M_D, M_H, mu [kg], k [N/m], c [N s/m]
B_MASS, B_MD, B_MH, B_MU, B_K, B_C = range(6)
N_BODY = 6


def nan_max(a, b):
    """``np.maximum`` of two floats (NaN wins)."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


def nan_min(a, b):
    """``np.minimum`` of two floats (NaN wins)."""
    if a != a or b != b:
        return math.nan
    return a if a <= b else b


def transfer_parts(body, omega, m, parts):
    """The slope-free parts of the transfer of ``isolated``'s docstring for harmonics 0..m into
    parts (8, m + 1): the real and imaginary parts of num_a, num_b, base, g, the M_H-speed
    harmonics V = a Q + b R with a = num_a/(base + s g), b = num_b/(base + s g)."""
    mass, md, mh, mu, k, c = body[B_MASS], body[B_MD], body[B_MH], body[B_MU], body[B_K], body[B_C]
    for h in range(m + 1):
        big_w = h * omega if h > 0 else 1.0  # iw = i at the mean (zeroed there)
        dr, di = k - mu * big_w * big_w, big_w * c  # D = k + (iW)^2 mu + iW c
        # -D + (iW)^2 M_D M_H/M;  -D/(iW) - iW M_D^2/M;  M D;  D/(iW) + iW M_D^2/M
        parts[0, h], parts[1, h] = -dr - big_w * big_w * md * mh / mass, -di
        parts[2, h], parts[3, h] = -di / big_w, dr / big_w - big_w * md * md / mass
        parts[4, h], parts[5, h] = mass * dr, mass * di
        parts[6, h], parts[7, h] = di / big_w, -dr / big_w + big_w * md * md / mass


def drag_nodes(v, x, f, coef, idx, force, slope):
    """F_id and F_id' at y_H' = v on the nodes into force, slope (``DragCurve.value_and_slope``
    with the table in power form, ``isolated_kernels.drag_pass``); returns their sums."""
    k = x.size
    x0, x1, f0, f1 = x[0], x[k - 1], f[0], f[k - 1]
    total, total_slope = 0.0, 0.0
    for i in range(v.size):
        vi = v[i]
        j = idx[i]
        if vi < x0:
            fi, gi = f0 * (vi / x0) ** 2, 2.0 * f0 * vi / x0 ** 2
        elif vi > x1:
            fi, gi = f1 * (vi / x1) ** 2, 2.0 * f1 * vi / x1 ** 2
        else:
            while j > 0 and vi < x[j]:
                j -= 1
            while j < k - 2 and vi >= x[j + 1]:
                j += 1
            t = vi - x[j]
            c1, c2, c3 = coef[j, 1], coef[j, 2], coef[j, 3]
            fi = coef[j, 0] + t * (c1 + t * (c2 + t * c3))
            gi = c1 + t * (2.0 * c2 + 3.0 * t * c3)
        idx[i] = j
        force[i], slope[i] = fi, gi
        total += fi
        total_slope += gi
    return total, total_slope


def ripple_update(v, w_new, slope_nodes, force, q_re, q_im, parts, tw, r_re, r_im, x_re, x_im, zr, zi, x, f, coef,
                  idx):
    """One ripple update of one row (``_ripple_speed`` of tests/simulate/isolated_numpy.py):
    into w_new from y_H' = v on the nodes; returns (<F>, <F'>). r_re, r_im the remainder's
    harmonics, x_re, x_im the ripple's (n/2 + 1), zr, zi the FFT's work (n/2)."""
    n = v.size
    m = n // 2
    mean, slope = drag_nodes(v, x, f, coef, idx, force, slope_nodes)
    mean /= n
    slope /= n
    for j in range(n):
        slope_nodes[j] = force[j] - slope * v[j]  # the drag's remainder R
    rfft_row(slope_nodes, tw, r_re, r_im, zr, zi)
    x_re[0], x_im[0], x_re[m], x_im[m] = 0.0, 0.0, 0.0, 0.0  # the mean and the Nyquist harmonic
    for h in range(1, m):
        den_r = parts[4, h] + slope * parts[6, h]
        den_i = parts[5, h] + slope * parts[7, h]
        size = den_r * den_r + den_i * den_i
        inv_r, inv_i = den_r / size, -den_i / size
        a_r = parts[0, h] * inv_r - parts[1, h] * inv_i
        a_i = parts[0, h] * inv_i + parts[1, h] * inv_r
        b_r = parts[2, h] * inv_r - parts[3, h] * inv_i
        b_i = parts[2, h] * inv_i + parts[3, h] * inv_r
        x_re[h] = a_r * q_re[h] - a_i * q_im[h] + b_r * r_re[h] - b_i * r_im[h]
        x_im[h] = a_r * q_im[h] + a_i * q_re[h] + b_r * r_im[h] + b_i * r_re[h]
    irfft_row(x_re, x_im, tw, w_new, zr, zi)
    return mean, slope


def fixed_point(v_mean, w, q_re, q_im, parts, tw, work, x, f, coef, idx, v, w_new, slope_nodes, force,
                fixed_speed, tol, max_iter, slow_check, max_iter_slow):
    """The orbit's iteration for one row from V = v_mean and the ripple w (in
    place, its mean removed): (V, <F'>, converged, iterations). work (6, >= n/2 + 1): on return
    rows 2, 3 the harmonics of the last ripple."""
    n = w.size
    r_re, r_im, x_re, x_im, zr, zi = work[0], work[1], work[2], work[3], work[4], work[5]  # views once
    total = 0.0
    for j in range(n):
        total += w[j]
    total /= n
    w_max, w_min = -math.inf, math.inf
    for j in range(n):
        w[j] -= total
        w_max, w_min = nan_max(w_max, w[j]), nan_min(w_min, w[j])
    lo, hi = -w_max, -w_min
    if not fixed_speed:
        v_mean = nan_min(nan_max(v_mean, lo), hi)
    slope_out, done = math.nan, False
    checkpoint = math.inf
    it = 0
    for it in range(1, max_iter_slow + 1):
        for j in range(n):
            v[j] = v_mean + w[j]
        mean, slope = ripple_update(v, w_new, slope_nodes, force, q_re, q_im, parts, tw, r_re, r_im, x_re, x_im, zr,
                                    zi, x, f, coef, idx)
        dw = 0.0
        w_max, w_min = -math.inf, math.inf
        for j in range(n):
            dw = nan_max(dw, abs(w_new[j] - w[j]))
            w_max, w_min = nan_max(w_max, w_new[j]), nan_min(w_min, w_new[j])
        v_new = v_mean
        if not fixed_speed:
            v_new, l_new, h_new = bracketed_newton(v_mean, mean, slope, lo, hi)
            lo = nan_max(l_new - dw, -w_max)
            hi = nan_min(h_new + dw, -w_min)
        scale = tol * (1.0 + abs(v_mean))
        step = nan_max(abs(v_new - v_mean), dw)
        done = step <= scale
        for j in range(n):
            w[j] = w_new[j]
        v_mean, slope_out = v_new, slope
        keep = not done
        if it % slow_check == 0:
            # past max_iter, a row goes on only while it still contracts
            if it >= max_iter:
                keep = keep and step < 0.5 * checkpoint
            checkpoint = step
        if not keep:
            break
    return v_mean, slope_out, done, it


def orbit_row(q1, om, body, x, fr, cr, start, stride, fixed_speed, tol, coarse_tol, max_iter, slow_check,
              max_iter_slow, v0, w, tw, tw_c, parts, parts_c, work, work_c, q_re, q_im, qc_re, qc_im, v, w_new,
              slope_nodes, force, wc, qc, idx):
    """The periodic orbit of one row on its n = q1.size nodes (the work arrays at least as long: v,
    w_new, slope_nodes, force, idx n; parts, work, q_re, q_im n/2 + 1 columns; tw this n's
    ``fft_twiddles``, tw_c the coarse turn's, its work arrays (mc = n/stride)). w (n) the
    start's ripple, overwritten by the orbit's; on return work[2], work[3] hold the ripple's
    harmonics. Returns (V, <F'>, converged, iterations)."""
    n = q1.size
    m = n // 2
    v, w_new, slope_nodes, force = v[:n], w_new[:n], slope_nodes[:n], force[:n]
    if stride > 0:
        mc = n // stride
        for j in range(mc):
            qc[j] = om * q1[j * stride]
            wc[j] = -qc[j] / body[B_MASS]
        rfft_row(qc[:mc], tw_c, qc_re, qc_im, work_c[4], work_c[5])
        transfer_parts(body, om, mc // 2, parts_c)
        idx[:mc] = start
        vc, _, _, _ = fixed_point(0.0, wc[:mc], qc_re, qc_im, parts_c, tw_c, work_c, x, fr, cr, idx[:mc], v[:mc],
                                  w_new[:mc], slope_nodes[:mc], force[:mc], False, coarse_tol, max_iter,
                                  slow_check, max_iter_slow)
        v0 = vc if math.isfinite(vc) else 0.0
        # quad.resample_periodic of the coarse ripple (NaN as 0, as np.nan_to_num)
        for j in range(mc):
            if wc[j] != wc[j]:
                wc[j] = 0.0
            elif wc[j] == math.inf:
                wc[j] = 1.7976931348623157e308
            elif wc[j] == -math.inf:
                wc[j] = -1.7976931348623157e308
        rfft_row(wc[:mc], tw_c, qc_re, qc_im, work_c[4], work_c[5])
        qc_re[mc // 2] *= 0.5
        qc_im[mc // 2] *= 0.5
        scale = n / mc
        for h in range(m + 1):
            if h <= mc // 2:
                work[0, h], work[1, h] = qc_re[h] * scale, qc_im[h] * scale
            else:
                work[0, h], work[1, h] = 0.0, 0.0
        irfft_row(work[0], work[1], tw, w, work[4], work[5])
    for j in range(n):
        v[j] = om * q1[j]
    rfft_row(v, tw, q_re, q_im, work[4], work[5])
    transfer_parts(body, om, m, parts)
    idx[:n] = start
    return fixed_point(v0, w, q_re, q_im, parts, tw, work, x, fr, cr, idx, v, w_new, slope_nodes, force,
                       fixed_speed, tol, max_iter, slow_check, max_iter_slow)


def table_start(x):
    """The drag table's interval of y_H' = 0 (the searches' start)."""
    start = 0
    while start < x.size - 2 and x[start + 1] <= 0.0:
        start += 1
    return start


# ------------------------------------------------------------------------------------------
# the turn's node kinematics on time-uniform nodes

def uniform_turn_rows(e, psi, m, r, delta, theta_m, dthm, weight, theta, rho, drho, q1, dq2):
    """``orbit_kernels.turn_rows`` on the nodes u = 2 pi j/n shared by all rows, uniform in time
    (e_node = 0: theta_m = u, d theta_m/du = 1), value for value: the drive angle's half-angle
    sines and cosines, its arctangent and gear ratio are the same for every design and are
    computed once a node, not once a node and design (one arctangent a node and design left,
    theta's). e, psi, m, r, delta (N,) the designs' columns; outputs (N, n)."""
    nd, n = theta_m.shape
    tm, w, sm, cm = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    total = 0.0
    for j in range(n):
        u = 2.0 * math.pi * j / n
        su, cu = math.sin(0.5 * u), math.cos(0.5 * u)
        # drive_angle(u, 0) = crank_angle(u, -0), drive_angle_rate = gear_ratio(u, -0), as turn_rows
        tm[j] = crank_angle_of_half(u, su, cu, -0.0, XP)
        w[j] = gear_ratio_of_cos(math.cos(u), -0.0)
        sm[j], cm[j] = crank_half_angle(su, cu, -0.0, XP)
        total += w[j]
    for i in range(nd):
        cos_shift, sin_shift, amplitude = rotor_shift(psi[i], delta[i], XP)
        for j in range(n):
            th, rh, drh = crank_kinematics_of_half(tm[j], sm[j], cm[j], 1.0, 0.0, e[i], psi[i], XP)
            cos_v, sin_v = crank_sincos(sm[j], cm[j], e[i])
            cos_sum, sin_sum = rotor_sums_of_crank(cos_v, sin_v, cos_shift, sin_shift, amplitude)
            theta_m[i, j], dthm[i, j], theta[i, j], rho[i, j], drho[i, j] = tm[j], w[j], th, rh, drh
            q1[i, j] = relative_momentum_of_sums(cos_sum, rh, m[i], r[i])
            dq2[i, j] = relative_momentum_rate_of_sums(cos_sum, sin_sum, rh, drh, m[i], r[i])
            weight[i, j] = w[j] / total


# ------------------------------------------------------------------------------------------
# the motion of both bodies on the nodes

# rows of ``motion_row``'s output
(M_FORCE, M_X, M_X_DOT, M_MOUNT, M_ACC_H, M_ACC_D, M_THETA_DOT, M_THETA_DDOT, M_TORQUE, M_POWER_IN,
 M_BEARING_1, M_BEARING_2) = range(12)
N_MOTION = 12


def motion_row(crank, rho, drho, dq2, om, body, rotor_mass, radius, delta, part_mass, x, fr, cr, v, level, out,
               tw, work, idx, slope, v_hat):
    """The motion of both bodies of one row on its n = v.size nodes: into out (N_MOTION, >= n) from the
    nodes' cos theta and sin theta (crank (2, >= n), read from ``level`` 1 on), rho, drho, dq2 (>= n); tw this n's ``fft_twiddles``, work (10, >= n/2 + 1),
    idx and slope (>= n) work; with ``v_hat`` work[0], work[1] hold v's harmonics 1..n/2
    (a solve's ripple: v's transform is not taken again)."""
    n = v.size
    m = n // 2
    mh, md, k, c = body[B_MH], body[B_MD], body[B_K], body[B_C]
    force, xs, x_dot = out[M_FORCE, :n], out[M_X, :n], out[M_X_DOT, :n]
    cos_delta, sin_delta = math.cos(delta), math.sin(delta)
    idx[:n] = min(max(np.searchsorted(x, v[0]) - 1, 0), x.size - 2)
    drag_nodes(v, x, fr, cr, idx, force, slope)
    if not v_hat:
        rfft_row(v, tw, work[0], work[1], work[8], work[9])
    rfft_row(force, tw, work[2], work[3], work[8], work[9])
    work[0, 0], work[1, 0] = 0.0, 0.0  # the mean speed moves no stroke
    for h in range(m + 1):
        big_w = h * om
        # X = (i W M_H V + F)/(k + i W c)
        nr = -big_w * mh * work[1, h] + work[2, h]
        ni = big_w * mh * work[0, h] + work[3, h]
        size = k * k + big_w * big_w * c * c
        xr, xi = (nr * k + ni * big_w * c) / size, (ni * k - nr * big_w * c) / size
        if h == m:
            xr, xi = 0.0, 0.0
        work[4, h], work[5, h] = xr, xi
        work[6, h], work[7, h] = -big_w * xi, big_w * xr  # i W X
    irfft_row(work[4], work[5], tw, xs, work[8], work[9])
    irfft_row(work[6], work[7], tw, x_dot, work[8], work[9])
    for i in range(n):
        mount = mount_force(k, c, xs[i], x_dot[i])
        acc_d = device_acceleration(mount, om * om * dq2[i], md)
        out[M_MOUNT, i] = mount
        out[M_ACC_H, i] = isolated_hull_acceleration(mount, force[i], mh)
        out[M_ACC_D, i] = acc_d
        if level < 1:
            continue
        theta_dot = rho[i] * om
        theta_ddot = drho[i] * om * om
        # the second crank's (theta + Delta) by angle addition
        cos_1, sin_1 = crank[0, i], crank[1, i]
        cos_2, sin_2 = cos_1 * cos_delta - sin_1 * sin_delta, sin_1 * cos_delta + cos_1 * sin_delta
        torque = crank_torque_of_sum(cos_1 + cos_2, theta_ddot, acc_d, rotor_mass, radius)
        out[M_THETA_DOT, i], out[M_THETA_DDOT, i] = theta_dot, theta_ddot
        out[M_TORQUE, i] = torque
        out[M_POWER_IN, i] = input_power(torque, theta_dot)
        if level > 1:
            out[M_BEARING_1, i] = bearing_load_on_device_of_sincos(cos_1, sin_1, theta_dot, theta_ddot, acc_d,
                                                                   part_mass, radius, XP)
            out[M_BEARING_2, i] = bearing_load_on_device_of_sincos(cos_2, sin_2, theta_dot, theta_ddot, acc_d,
                                                                   part_mass, radius, XP)


# ------------------------------------------------------------------------------------------
# the window's ends

# rows of ``window_state_rows``' ends (the motions at t_a and t_b)
E_RIPPLE, E_X_DOT, E_ACC_H, E_ACC_D = range(4)
N_END = 4


# ------------------------------------------------------------------------------------------
# the steady turn's peaks, ranges and means

# columns of ``steady_row``'s output
(S_ACCEL_PEAK, S_SPEED_MIN, S_SPEED_MAX, S_OUTSIDE, S_TORQUE_PEAK, S_BEARING_PEAK, S_BEARING_MEAN, S_MOUNT_PEAK,
 S_STROKE, S_DISSIPATION) = range(10)
N_STEADY = 10


def steady_row(motion, rho, om, damping, lo_v, hi_v, v, out, f, g, vc, dvc, t, dt_du, h):
    """The steady turn's peaks and means of one row on its n = v.size time-uniform nodes from the
    motion with the bearings (``motion_row``'s out, (N_MOTION, >= n); rho (>= n) the nodes' gear
    ratio, v y_H'): ``orbit_kernels.turn_peak`` (``quad.periodic_peak``), ``turn_peak_hermite``
    and ``positive_share`` (``quad.positive_fraction``, on the closed turn) of the quantities,
    into out (N_STEADY,); lo_v, hi_v the drag table's range [m/s]; the closed turn (n + 1
    nodes) as ``state_row`` takes it: vc y_H', dvc dy_H'/du, t, dt_du, h the steps (n); f, g
    (>= n) work."""
    n = v.size
    acc, torque = motion[M_ACC_H], motion[M_TORQUE]
    for i in range(n):
        f[i] = abs(acc[i])
    out[S_ACCEL_PEAK] = turn_peak(f, n)
    for i in range(n):
        f[i], g[i] = -v[i], -acc[i] / om
    out[S_SPEED_MIN] = -turn_peak_hermite(f, g, n, h[0])
    for i in range(n):
        g[i] = acc[i] / om
    out[S_SPEED_MAX] = turn_peak_hermite(v, g, n, h[0])
    out[S_OUTSIDE] = (positive_share(vc, dvc, t, dt_du, h, n, 1.0, hi_v)
                      + positive_share(vc, dvc, t, dt_du, h, n, -1.0, lo_v))
    for i in range(n):
        f[i] = abs(motor_torque(torque[i], rho[i]))
    out[S_TORQUE_PEAK] = turn_peak(f, n)
    out[S_BEARING_PEAK] = np_max(turn_peak(motion[M_BEARING_1], n), turn_peak(motion[M_BEARING_2], n))
    mean_1, mean_2, dissipation = 0.0, 0.0, 0.0
    for i in range(n):
        mean_1 += motion[M_BEARING_1, i]
        mean_2 += motion[M_BEARING_2, i]
        dissipation += mount_dissipation(damping, motion[M_X_DOT, i])
    out[S_BEARING_MEAN] = np_max(mean_1 / n, mean_2 / n)
    out[S_DISSIPATION] = dissipation / n
    for i in range(n):
        f[i] = abs(motion[M_MOUNT, i])
    out[S_MOUNT_PEAK] = turn_peak(f, n)
    for i in range(n):
        g[i] = -motion[M_X, i]
    out[S_STROKE] = 0.5 * (turn_peak(motion[M_X], n) + turn_peak(g, n))


# ------------------------------------------------------------------------------------------
# the kink-corrected Newton step of the orbit

def kink_row(y, acc_h, weight, om, levels, j1, j2, below):
    """``quad.Crossings(...).kink_error`` of <F> over one row's closed turn of n = y.size nodes:
    the node rule's error [N] from F's kinks at the table's nodes ``levels`` (the jumps j1, j2
    of F', F'' there, (K,)) where y_H' = y crosses them, its slope y_H'' dt/du = acc_h/omega;
    weight the time weights (acc_h, weight, below (work) >= n); as
    ``transient_kernels.turn_kink_error`` without the third-order term."""
    n = y.size
    n_lev = levels.size
    h = 2.0 * math.pi / n
    k = 0
    for i in range(n):
        while k > 0 and levels[k - 1] > y[i]:
            k -= 1
        while k < n_lev and levels[k] <= y[i]:
            k += 1
        below[i] = k
    total = 0.0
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
        d0, d1 = acc_h[i] / om * h, acc_h[i1] / om * h
        a0, a1 = weight[i] / h, weight[i1] / h
        for lev in range(lo, hi):
            x = levels[lev]
            s = scalar_hermite_root(y0 - x, y1 - x, d0, d1)
            g = hermite_slope(s, y0, y1, d0, d1) / h
            g2 = hermite_curvature(s, y0, y1, d0, d1) / (h * h)
            sign = 1.0 if g > 0 else (-1.0 if g < 0 else 0.0)
            k1 = j1[lev] * abs(g)
            k2 = j2[lev] * g * abs(g) + sign * j1[lev] * g2
            e = h ** 3 / 6.0 * _bernoulli3(s) * k2 - h ** 2 / 2.0 * _bernoulli2(s) * k1
            total += e * (a0 + s * (a1 - a0))
    return total


# ------------------------------------------------------------------------------------------
# the steady turn in one pass: orbit, kink step, motion, state metrics, peaks

def trigonometric_extremum(re, im, n, j, sign):
    """The largest sign * s(t) met by Newton steps on s' from node j (t_j = 2 pi j/n), each at
    most half a node, while s'' < 0, on the trigonometric interpolant of n periodic samples s
    (re, im its ``np.fft.rfft``; the Nyquist term counted once): a peak between the nodes to
    the samples' own spectral accuracy."""
    m = n // 2
    t = 2.0 * math.pi * j / n
    best = -math.inf
    for it in range(8):
        c1, s1 = math.cos(t), math.sin(t)
        ch, sh = 1.0, 0.0
        p, d1, d2 = re[0] / n, 0.0, 0.0
        for h in range(1, m + 1):
            ch, sh = ch * c1 - sh * s1, sh * c1 + ch * s1  # cos(h t), sin(h t)
            w = 2.0 / n if h < m else 1.0 / n  # the Nyquist term once
            a = w * (re[h] * ch - im[h] * sh)
            b = w * (re[h] * sh + im[h] * ch)
            p += a
            d1 -= h * b
            d2 -= h * h * a
        p, d1, d2 = sign * p, sign * d1, sign * d2
        best = nan_max(best, p)
        if not d2 < 0.0:
            break
        step = -d1 / d2
        half = math.pi / n
        step = nan_min(nan_max(step, -half), half)
        t += step
        if abs(step) < 1e-9 * half:
            break
    return best


def twiddle_level(n):
    """log2(n) for n = 2^k: the row of n's tables in ``steady_turn_rows``' twiddle stack."""
    level = 0
    while (1 << level) < n:
        level += 1
    return level


def steady_turn_rows(offset, nodes, n_coarse, q1, theta_m, weight, theta, rho, drho, dq2, omega, bodies, which,
                     rotor_mass, radius, delta, part_mass, x, f, coef, d, hw, tol, coarse_tol, max_iter, slow_check,
                     max_iter_slow, knots, p1, p2, p3, f1, f2, f3, w1, w2, w3, whole, gauss_x, gauss_w, lo_v, hi_v,
                     speed, v, slope, converged, iterations, powers, res, bearings, theta_dot):
    """``isolated._steady_state`` row by row: the orbit (``orbit_row``, from the coarse start
    where n > n_coarse), the kink-corrected Newton step (``kink_row`` with y_H'' the ripple's
    derivative), the motion with the bearings (``motion_row``), the state integrals of the closed
    turn (``orbit_kernels.state_row``, the hull's M_H) and the peaks (``steady_row``).

    Node arrays are flat, row r on nodes[r] = 2^k nodes from offset[r]: the turn's (q1,
    theta_m, weight, theta, rho, drho, dq2), the outputs v (y_H'), bearings (2, total) and
    theta_dot. Drag table: grid x, forces f, slopes d (C, K), spacings hw, its pieces in power
    form coef (C, K - 1, 4), which (N,) its row; its kinks knots and jumps p1..w3 (C' = 1 or N,
    ``steady._kink_tables``); whole, gauss_x, gauss_w ``steady._RULES``. Outputs per row: speed,
    slope (<F'>), converged, iterations (N,), powers (N, 3) P_av, P_in, P_md [W], res (N, N_STEADY)
    (the motor torque's peak that of its trigonometric interpolant: ``trigonometric_extremum``).
    """
    nd = nodes.size
    n_max = 2
    for r in range(nd):
        n_max = max(n_max, nodes[r])
    m_max = n_max // 2
    mc = n_coarse
    tw_all = np.empty((twiddle_level(n_max) + 1, 3, m_max + 1))
    half_all = np.empty((tw_all.shape[0], 2, n_max))  # sin and cos of theta_v/2 at e = 0 on each n's nodes
    crank = np.empty((2, n_max))
    built = np.zeros(tw_all.shape[0], dtype=np.bool_)
    tw_c = np.empty((3, mc // 2 + 1))
    fft_twiddles(mc, tw_c)
    parts, parts_c = np.empty((8, m_max + 1)), np.empty((8, mc // 2 + 1))
    work, work_c = np.empty((10, m_max + 1)), np.empty((6, mc // 2 + 1))
    q_re, q_im, qc_re, qc_im = np.empty(m_max + 1), np.empty(m_max + 1), np.empty(mc // 2 + 1), np.empty(mc // 2 + 1)
    buf, w_new, slope_nodes, force = np.empty(n_max), np.empty(n_max), np.empty(n_max), np.empty(n_max)
    acc = np.empty(n_max)
    wc, qc = np.empty(mc), np.empty(mc)
    idx, below = np.empty(n_max, dtype=np.int64), np.empty(n_max, dtype=np.int64)
    motion = np.empty((N_MOTION, n_max))
    closed = np.empty((7, n_max + 1))
    state_work = np.empty((9, n_max + 1))
    f_s, g_s, h_s = np.empty(n_max), np.empty(n_max), np.empty(n_max)
    start = table_start(x)
    per_curve = f.shape[0] > 1
    per_kinks = p1.shape[0] > 1
    for r in range(nd):
        n, o = nodes[r], offset[r]
        m = n // 2
        level = twiddle_level(n)
        tw = tw_all[level]
        half = half_all[level]
        if not built[level]:
            fft_twiddles(n, tw)
            for j in range(n):  # as uniform_turn_rows
                u = 2.0 * math.pi * j / n
                half[0, j], half[1, j] = crank_half_angle(math.sin(0.5 * u), math.cos(0.5 * u), -0.0, XP)
            built[level] = True
        c = which[r] if per_curve else 0
        k = r if per_kinks else 0
        fr, cr = f[c], coef[c]
        body = bodies[r]
        om = omega[r]
        q1r, vr = q1[o:o + n], v[o:o + n]
        stride = n // mc if n > mc and n % mc == 0 else 0
        if stride == 0:  # the start of a turn without the coarse solve (else the coarse ripple's)
            for j in range(n):
                vr[j] = -om * q1r[j] / body[B_MASS]
        vm, s, done, it = orbit_row(q1r, om, body, x, fr, cr, start, stride, False, tol, coarse_tol, max_iter,
                                    slow_check, max_iter_slow, 0.0, vr, tw, tw_c, parts, parts_c, work, work_c,
                                    q_re, q_im, qc_re, qc_im, buf, w_new, slope_nodes, force, wc, qc, idx)
        # y_H'' on the nodes: the derivative of the ripple's harmonics (work[2], work[3])
        for h in range(m + 1):
            work[6, h], work[7, h] = -h * om * work[3, h], h * om * work[2, h]
        irfft_row(work[6], work[7], tw, acc[:n], work[8], work[9])
        for j in range(n):
            vr[j] += vm
        err = kink_row(vr, acc, weight[o:o + n], om, knots, f1[k], f2[k], below)
        step = err / s
        if not math.isfinite(step):
            step = 0.0
        vm += step
        for j in range(n):
            vr[j] += step
        speed[r], slope[r], converged[r], iterations[r] = vm, s, done, it

        for h in range(m + 1):  # y_H' harmonics for the motion: the ripple's (its mean moves no stroke)
            work[0, h], work[1, h] = work[2, h], work[3, h]
        # cos theta, sin theta without trigonometry (``uniform_turn_rows``' chain): node 0 is u = 0,
        # where theta = psi and rho = k, and e = gear_k(k) (the map is its own inverse)
        gear_e = gear_k(rho[o])
        cos_psi, sin_psi = math.cos(theta[o]), math.sin(theta[o])
        for j in range(n):
            cos_v, sin_v = crank_sincos(half[0, j], half[1, j], gear_e)
            crank[0, j], crank[1, j] = rotor_sums_of_crank(cos_v, sin_v, cos_psi, sin_psi, 1.0)
        motion_row(crank, rho[o:o + n], drho[o:o + n], dq2[o:o + n], om, body, rotor_mass[r], radius[r],
                   delta[r], part_mass[r], x, fr, cr, vr, 2, motion, tw, work, idx, slope_nodes, True)
        # the closed turn (node n the first again, a period later) for the state integrals
        for j in range(n + 1):
            i = j if j < n else 0
            closed[0, j] = vr[i]
            closed[1, j] = motion[M_ACC_H, i] / om  # dy_H'/du: u is omega t
            closed[2, j] = motion[M_FORCE, i]
            closed[3, j] = motion[M_POWER_IN, i]
            closed[4, j] = 0.0  # q: the input power is exact (no kink correction)
            closed[5, j] = theta_m[o + i] / om if j < n else theta_m[o] / om + 2.0 * math.pi / om
            closed[6, j] = 1.0 / om
        for j in range(n):
            h_s[j] = 2.0 * math.pi / n
        powers[r, 0], powers[r, 1], powers[r, 2] = state_row(
            closed[0], closed[1], closed[2], closed[3], closed[4], closed[5], closed[6], h_s, n, n, True, True,
            body[B_MH], x, fr, d[c], hw, knots, p1[k], p2[k], p3[k], f1[k], f2[k], f3[k], w1[k], w2[k], w3[k],
            whole, gauss_x, gauss_w, state_work)
        steady_row(motion, rho[o:o + n], om, body[B_C], lo_v, hi_v, vr, res[r], f_s, g_s, closed[0], closed[1],
                   closed[5], closed[6], h_s)  # state_row leaves the closed turn as it was
        for j in range(n):
            bearings[0, o + j] = motion[M_BEARING_1, j]
            bearings[1, o + j] = motion[M_BEARING_2, j]
            theta_dot[o + j] = motion[M_THETA_DOT, j]
        # the motor torque's peak between the nodes from its harmonics: sharp at large e, where
        # the 3-node parabola of turn_peak is off by 1e-3 on 256 nodes a turn
        j_hi, j_lo = 0, 0
        for j in range(n):
            f_s[j] = motor_torque(motion[M_TORQUE, j], rho[o + j])
            if f_s[j] > f_s[j_hi]:
                j_hi = j
            if f_s[j] < f_s[j_lo]:
                j_lo = j
        rfft_row(f_s[:n], tw, work[4], work[5], work[8], work[9])
        peak = nan_max(trigonometric_extremum(work[4], work[5], n, j_hi, 1.0),
                       trigonometric_extremum(work[4], work[5], n, j_lo, -1.0))
        if math.isfinite(peak):
            res[r, S_TORQUE_PEAK] = peak


# ------------------------------------------------------------------------------------------
# the window in one pass: both ends' ripples and motions, the window's nodes, its integrals

# columns of ``window_state_rows``' output
(O_POWER, O_POWER_IN, O_FORWARD, O_SPEED_MEAN, O_V_D_FIRST, O_V_D_LAST) = range(6)
N_WINDOW_OUT = 6


def window_state_rows(cells, t_a, span, omega, phase, ripple, p_ab, r_ab, q1, theta, rho, drho, dq2, bodies, which,
                      rotor_mass, radius, delta, part_mass, x, f, coef, d, hw, tol, max_iter, slow_check,
                      max_iter_slow, knots, p1, p2, p3, f1, f2, f3, w1, w2, w3, whole, gauss_x, gauss_w, out):
    """``isolated._window_metrics`` row by row: the steady ripple (N, n) shifted by the
    window's phase (N,) (e^(i h phase) on harmonic h) starts the ripple at fixed V = P/M at
    t_a, that one the ripple at t_b (``orbit_row``, ``fixed_point``), each end's motion
    (``motion_row``); then the window's time-uniform nodes i = 0..cells from t_a over span
    (n a turn, node i on the turn's node i mod n: q1, theta, rho, drho, dq2 (N, n) of the
    turn from the window's phase), y_H' = V(t) + the ends' ripples blended linearly in time, and their integrals
    (``orbit_kernels.state_row``, not periodic, the hull's M_H) into out (N, N_WINDOW_OUT):
    P_av less the device's kinetic term, P_in, P_md [W], the trapezoid mean of y_H' [m/s] and
    y_D' at the window's first and last node [m/s].
    """
    nd, n = q1.shape
    m = n // 2
    width = 1
    for r in range(nd):
        width = max(width, cells[r] + 1)
    tw, tw_c = np.empty((3, m + 1)), np.empty((3, 2))
    fft_twiddles(n, tw)
    parts, work, work_c = np.empty((8, m + 1)), np.empty((10, m + 1)), np.empty((6, 2))
    q_re, q_im, qc = np.empty(m + 1), np.empty(m + 1), np.empty(2)
    buf, w_new, slope_nodes, force, w = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    idx = np.empty(max(n, width), dtype=np.int64)
    ends = np.empty((2, N_END, n))
    motion = np.empty((N_MOTION, n))
    nodes = np.empty((7, width))
    slope_w = np.empty(width)
    h = np.empty(width)
    state_work = np.empty((9, width))
    start = table_start(x)
    per_curve = f.shape[0] > 1
    per_kinks = p1.shape[0] > 1
    for r in range(nd):
        c = which[r] if per_curve else 0
        k = r if per_kinks else 0
        fr, cr = f[c], coef[c]
        body = bodies[r]
        om, ms = omega[r], body[B_MASS]
        # the steady ripple at the window's phase (NaN as 0)
        rfft_row(ripple[r], tw, work[0], work[1], work[8], work[9])
        for hh in range(m + 1):
            cs, sn = math.cos(hh * phase[r]), math.sin(hh * phase[r])
            a, b = work[0, hh], work[1, hh]
            work[0, hh], work[1, hh] = a * cs - b * sn, a * sn + b * cs
        irfft_row(work[0], work[1], tw, w, work[8], work[9])
        for j in range(n):
            if not math.isfinite(w[j]):
                w[j] = 0.0
        for e in range(2):
            v_end = p_ab[r, e] / ms
            if e == 0:
                orbit_row(q1[r], om, body, x, fr, cr, start, 0, True, tol, tol, max_iter, slow_check, max_iter_slow,
                          v_end, w, tw, tw_c, parts, parts, work, work_c, q_re, q_im, qc, qc, buf, w_new,
                          slope_nodes, force, qc, qc, idx)
            else:  # from t_a's ripple (q's harmonics and the transfer's parts held)
                idx[:n] = start
                fixed_point(v_end, w, q_re, q_im, parts, tw, work, x, fr, cr, idx, buf, w_new, slope_nodes, force,
                            True, tol, max_iter, slow_check, max_iter_slow)
            for j in range(n):
                buf[j] = v_end + w[j]
            motion_row(motion, rho[r], drho[r], dq2[r], om, body, rotor_mass[r], radius[r], delta[r],
                       part_mass[r], x, fr, cr, buf, 0, motion, tw, work, idx, slope_nodes, False)  # level 0: no crank
            for j in range(n):
                ends[e, E_RIPPLE, j] = w[j]
                ends[e, E_X_DOT, j] = motion[M_X_DOT, j]
                ends[e, E_ACC_H, j] = motion[M_ACC_H, j]
                ends[e, E_ACC_D, j] = motion[M_ACC_D, j]
        # the window's nodes: V the cubic Hermite through P and dP/dt at both ends over the mass;
        # the ends' ripple, x', y_H'' and y_D'' blended linearly in time
        cr_ = cells[r]
        sp = span[r]
        p_a, p_b, d_a, d_b = p_ab[r, 0], p_ab[r, 1], r_ab[r, 0] * sp, r_ab[r, 1] * sp
        for i in range(cr_ + 1):
            s = i / cr_
            j = i % n
            a_w, b_w = 1.0 - s, s
            accel_mean = hermite_slope(s, p_a, p_b, d_a, d_b) / (sp * ms)  # both bodies: dV/dt
            vi = hermite_value(s, p_a, p_b, d_a, d_b) / ms + (a_w * ends[0, E_RIPPLE, j] + b_w * ends[1, E_RIPPLE, j])
            acc_d = a_w * ends[0, E_ACC_D, j] + b_w * ends[1, E_ACC_D, j] + accel_mean
            theta_ddot = drho[r, j] * om * om
            torque = crank_torque(theta[r, j], theta_ddot, acc_d, rotor_mass[r], radius[r], delta[r], XP)
            nodes[0, i] = vi
            nodes[1, i] = (a_w * ends[0, E_ACC_H, j] + b_w * ends[1, E_ACC_H, j] + accel_mean) * (1.0 / om)  # dv/du
            nodes[3, i] = input_power(torque, rho[r, j] * om)
            nodes[4, i] = 0.0  # q: the input power is exact (no kink correction)
            nodes[5, i] = t_a[r] + s * sp
            nodes[6, i] = 1.0 / om
            if i == 0:
                out[r, O_V_D_FIRST] = vi + a_w * ends[0, E_X_DOT, j] + b_w * ends[1, E_X_DOT, j]
            if i == cr_:
                out[r, O_V_D_LAST] = vi + a_w * ends[0, E_X_DOT, j] + b_w * ends[1, E_X_DOT, j]
        v = nodes[0, :cr_ + 1]
        idx[:cr_ + 1] = min(max(np.searchsorted(x, v[0]) - 1, 0), x.size - 2)
        drag_nodes(v, x, fr, cr, idx, nodes[2, :cr_ + 1], slope_w)
        total = 0.0
        for i in range(cr_):
            total += 0.5 * (v[i + 1] + v[i])
            h[i] = (i + 1) * (2.0 * math.pi / n) - i * (2.0 * math.pi / n)  # np.diff of the nodes' u
        out[r, O_SPEED_MEAN] = total / cr_
        out[r, O_POWER], out[r, O_POWER_IN], out[r, O_FORWARD] = state_row(
            nodes[0], nodes[1], nodes[2], nodes[3], nodes[4], nodes[5], nodes[6], h, cr_, cr_, True, False,
            body[B_MH], x, fr, d[c], hw, knots, p1[k], p2[k], p3[k], f1[k], f2[k], f3[k], w1[k], w2[k], w3[k],
            whole, gauss_x, gauss_w, state_work)
