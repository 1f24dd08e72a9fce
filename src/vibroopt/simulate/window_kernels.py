"""Numba kernel of the fast path's window: the motion rebuilt on phase nodes over [t_a, t_b].

Plain Python for numba's nopython mode, compiled by ``window_module`` (through
``compiled._generated_module``) with the physics functions it calls (``drive_motion``,
``crank_angle``, ``gear_ratio``, ``crank_kinematics``, ``relative_momentum``,
``relative_momentum_rate``, ``slider_offset``, ``hull_velocity``, ``hull_acceleration``,
``crank_torque``, ``input_power``, ``_hermite``, ``hermite_value`` and
``transient_kernels.table_drag`` are globals of that module). One design a loop pass: the
turn at the window's phase, the window's nodes and their times, the ripples at t_a and
t_b, P(t), the motion at the nodes and the mean speed of ``steady._window_metrics``.
"""
# ruff: noqa: F821  (names resolved in the generated module)
import math

import numpy as np

# columns of the per-design parameter array of ``window_nodes`` (the first five are
# transient_kernels.drive_rate's)
(W_SPEED, W_UP, W_HOLD, W_DOWN, W_COSINE, W_ECC, W_ECC_NODE, W_PSI, W_MASS, W_RADIUS, W_DELTA, W_INERTIA,
 W_T_A, W_T_B, W_U_A, W_HW, W_CELLS, W_ALIGNED, W_TILED, W_TH_A, W_OM_A, W_P_A, W_P_B, W_Y_A, W_Y_B,
 W_R_A, W_R_B, W_CURVE) = range(28)
N_WINDOW = 28
#: node fields of the kernel's node scratch: theta, rho, drho, q1, dq2 (``steady._NodeData.FIELDS``)
#: and the crank torque per unit hull acceleration (``node_kinematics``)
N_NODE = 6
#: fixed-point passes of the ripple at t_a from p~ = 0, and at t_b from the ripple at t_a (a
#: pass shrinks p~'s error by about lambda T/(2 pi), < 1e-2 in the validated range; p~ moves
#: y' by ~1e-3 of itself): against three passes at both ends the window metrics move by
#: <= 2.5e-7 (designs-10k, the accuracy benchmark's designs)
RIPPLE_PASSES = 2
RIPPLE_PASSES_B = 1
#: fields of the output ``motion`` array
M_FORCE, M_ACCEL, M_POWER_IN, M_Q = range(4)
N_MOTION = 4


def drive_state(t, row):
    """(theta_m, omega_m, alpha_m) of the design's profile at time t."""
    if row[W_COSINE] > 0.5:
        return drive_motion(t, row[W_SPEED], row[W_UP], row[W_HOLD], row[W_DOWN], "cosine", XP)
    return drive_motion(t, row[W_SPEED], row[W_UP], row[W_HOLD], row[W_DOWN], "linear", XP)


def node_kinematics(u, row, out, r, i):
    """theta_m, d theta_m/du and theta, rho, drho, q1, dq2 (``steady._turn``) at phase u into out[:, r, i],
    and the crank torque per unit hull acceleration at theta [kg m] (``crank_torque`` is linear in
    y'' and theta'': its y'' term once a turn node, not once a window node)."""
    e_node = row[W_ECC_NODE]
    theta_m = crank_angle(u, -e_node, XP)  # quad.drive_angle
    dthm = gear_ratio(u, -e_node, XP)  # quad.drive_angle_rate
    theta, rho, drho = crank_kinematics(theta_m, 1.0, 0.0, row[W_ECC], row[W_PSI], XP)
    m, rad, delta = row[W_MASS], row[W_RADIUS], row[W_DELTA]
    out[0, r, i] = theta_m
    out[1, r, i] = dthm
    out[2, r, i] = theta
    out[3, r, i] = rho
    out[4, r, i] = drho
    out[5, r, i] = relative_momentum(theta, rho, m, rad, delta, XP)
    out[6, r, i] = relative_momentum_rate(theta, rho, drho, m, rad, delta, XP)
    out[7, r, i] = crank_torque(theta, 0.0, 1.0, m, rad, delta, XP)


def turn_ripple(p_end, om_end, q1, dthm, weight, inertia, anti, x, f, d, hw, pt, passes, g, acc, idx):
    """p~ on the turn's nodes at momentum P and drive speed omega: ``passes`` fixed-point passes of
    ``steady._ripple`` from the p~ in pt.

    anti : (2 n,) twice over, the zero-mean periodic antiderivative of the unit sample at
    node 0 (``quad.antiderivative`` is linear and shift-invariant: a circulant).
    pt : (n,) the start and the result; g, acc : work (n,).
    """
    n = q1.size
    for _ in range(passes):
        mean = 0.0
        for j in range(n):
            y = (p_end + pt[j] - om_end * q1[j]) / inertia
            fj, idx[j] = table_drag(y, x, f, d, hw, idx[j])
            g[j] = fj
            mean += weight[j] * fj
        for j in range(n):
            g[j] = (g[j] - mean) * dthm[j]
        # pt_i = sum_j anti[(i - j) mod n] g_j, a column at a time (contiguous: SIMD)
        for i in range(n):
            acc[i] = 0.0
        for j in range(n):
            gj = g[j]
            col = anti[n - j:2 * n - j]
            for i in range(n):
                acc[i] += col[i] * gj
        shift = 0.0
        for i in range(n):
            val = -acc[i] / om_end
            if not math.isfinite(val):
                val = 0.0
            pt[i] = val
            shift += weight[i] * val
        for i in range(n):
            pt[i] -= shift


def window_nodes(rows, n, anti, x, f, d, hw, speed, t, dt_du, h, speed_mean, motion):
    """The window's motion on nodes (``steady._window_metrics`` before its metrics), row by row.

    rows : (N, N_WINDOW) the design, its window layout (``steady._window_layout``) and the
    transient's P, int P dt and dP/dt at t_a and t_b; n : nodes a turn; anti : (2 n,)
    ``turn_ripple``'s circulant; x, hw : the drag table's grid and spacings; f, d : (C, K)
    forces and node slopes (row W_CURVE of them). Writes, on the W = cells + 1 nodes (rows
    with fewer cells padded with their last node): the hull speed, the node times t and
    dt/du (N, W); h (N, W - 1); the mean speed from the distance identity (N,); motion
    (N_MOTION, N, W): the drag, hull acceleration, exact input power and q at the nodes
    (``steady._Motion``).
    """
    nd, width = t.shape
    turn = np.empty((2 + N_NODE, 1, n))  # theta_m, dthm and the node fields of the turn at u_a
    here = np.empty((2 + N_NODE, 1, 1))
    # one row's node fields, omega_m and alpha_m at the window's nodes (nobody reads them after)
    node = np.empty((N_NODE, 1, width))
    omega = np.empty((1, width))
    alpha = np.empty((1, width))
    weight = np.empty(n)
    pt_a = np.empty(n)
    pt_b = np.empty(n)
    g = np.empty(n)
    acc = np.empty(n)
    idx = np.empty(n, dtype=np.int64)
    theta_m = np.empty(width)
    dthm = np.empty(width)
    pt_nodes = np.empty(width)
    u = np.empty(width)
    start = min(max(bisect(x, 0.0, True) - 1, 0), x.size - 2)
    two_pi = 2.0 * math.pi
    for r in range(nd):
        row = rows[r]
        c = int(row[W_CURVE])
        fr, dr = f[c], d[c]
        inertia = row[W_INERTIA]
        t_a, t_b, u_a, hw_u = row[W_T_A], row[W_T_B], row[W_U_A], row[W_HW]
        cells = int(row[W_CELLS])
        aligned, tiled = row[W_ALIGNED] > 0.5, row[W_TILED] > 0.5
        # crank_torque's theta'' term [kg m^2] (node_kinematics holds the y'' term)
        torque_rate = crank_torque(0.0, 1.0, 0.0, row[W_MASS], row[W_RADIUS], row[W_DELTA], XP)
        total = 0.0
        for j in range(n):
            node_kinematics(u_a + two_pi * j / n, row, turn, 0, j)
            total += turn[1, 0, j]
        for j in range(n):
            weight[j] = turn[1, 0, j] / total
        # the nodes and their times
        for i in range(width):
            ii = min(i, cells)
            u[i] = u_a + ii * hw_u
            j = ii % n
            if tiled or aligned:
                theta_m[i] = turn[0, 0, j] + two_pi * (ii // n)
                dthm[i] = turn[1, 0, j]
                for k in range(N_NODE):
                    node[k, 0, i] = turn[2 + k, 0, j]
            else:
                node_kinematics(u[i], row, here, 0, 0)
                theta_m[i] = here[0, 0, 0]
                dthm[i] = here[1, 0, 0]
                for k in range(N_NODE):
                    node[k, 0, i] = here[2 + k, 0, 0]
            if tiled:  # whole turns in the hold: constant speed
                om = row[W_SPEED]
                ti = t_a + (theta_m[i] - row[W_TH_A]) / om
                if i == 0:
                    ti = t_a
                elif i == width - 1:
                    ti = t_b
                omega[0, i] = om
                alpha[0, i] = 0.0
            else:  # theta_m(t) inverted by Newton steps from the window's start
                ti = t_a + (theta_m[i] - row[W_TH_A]) / row[W_OM_A]
                for _ in range(8):
                    ti = min(max(ti, t_a), t_b)
                    if i == 0:
                        ti = t_a
                    if i >= cells:
                        ti = t_b
                    th, om, al = drive_state(ti, row)
                    omega[0, i] = om
                    alpha[0, i] = al
                    if not abs(th - theta_m[i]) > 1e-12 * (1.0 + abs(theta_m[i])):
                        break
                    if om > 0:
                        ti = ti - (th - theta_m[i]) / om
            t[r, i] = ti
        # the ripples at t_a and t_b, linear in time between them (scaled with omega_m)
        span = t_b - t_a
        om_ends = (drive_state(t_a, row)[1], drive_state(t_b, row)[1])
        idx[:] = start
        pt_a[:] = 0.0
        turn_ripple(row[W_P_A], om_ends[0], turn[5, 0], turn[1, 0], weight, inertia, anti, x, fr, dr, hw, pt_a,
                    RIPPLE_PASSES, g, acc, idx)
        pt_b[:] = pt_a
        turn_ripple(row[W_P_B], om_ends[1], turn[5, 0], turn[1, 0], weight, inertia, anti, x, fr, dr, hw, pt_b,
                    RIPPLE_PASSES_B, g, acc, idx)
        step = two_pi / n
        jd = start
        for i in range(width):
            frac = (t[r, i] - t_a) / span
            om = omega[0, i]
            if tiled:
                va, vb = pt_a[i % n], pt_b[i % n]
            else:
                xi = (u[i] - u_a) / step
                i0 = int(math.floor(xi))
                s = xi - i0
                va = (1 - s) * pt_a[i0 % n] + s * pt_a[(i0 + 1) % n]
                vb = (1 - s) * pt_b[i0 % n] + s * pt_b[(i0 + 1) % n]
                va *= om / om_ends[0] if om_ends[0] > 0 else 0.0
                vb *= om / om_ends[1] if om_ends[1] > 0 else 0.0
            pt_nodes[i] = (1.0 - frac) * va + frac * vb
            p_t = hermite_value(frac, row[W_P_A], row[W_P_B], row[W_R_A] * span, row[W_R_B] * span)
            speed[r, i] = hull_velocity(p_t + pt_nodes[i], om * node[3, 0, i], inertia)
            dt_du[r, i] = dthm[i] / om if om > 0 else 0.0
            # drag, acceleration, torque and input power at the node
            al = alpha[0, i]
            fi, jd = table_drag(speed[r, i], x, fr, dr, hw, jd)
            accel = hull_acceleration(fi, al * node[3, 0, i] + om * om * node[4, 0, i], inertia)
            theta_ddot = node[1, 0, i] * al + node[2, 0, i] * om * om
            torque = node[5, 0, i] * accel + torque_rate * theta_ddot
            motion[M_FORCE, r, i] = fi
            motion[M_ACCEL, r, i] = accel
            motion[M_POWER_IN, r, i] = input_power(torque, node[1, 0, i] * om)
            motion[M_Q, r, i] = om * node[3, 0, i]
        # mean speed from the distance identity y = [int p dt - (s - s_0)]/M_h
        int_pt = 0.0
        for i in range(width - 1):
            h[r, i] = u[i + 1] - u[i]
            int_pt += 0.5 * (pt_nodes[i] * dt_du[r, i] + pt_nodes[i + 1] * dt_du[r, i + 1]) * h[r, i]
        m, rad, delta = row[W_MASS], row[W_RADIUS], row[W_DELTA]
        s_a = slider_offset(node[0, 0, 0], m, rad, delta, XP)
        s_b = slider_offset(node[0, 0, cells], m, rad, delta, XP)
        speed_mean[r] = (row[W_Y_B] - row[W_Y_A] + int_pt - (s_b - s_a)) / (inertia * span)


def window_module():
    """The window's kernel, compiled once (cached on disk) and loaded into this process."""
    from ..physics import drag as _drag
    from ..physics.drive import drive_motion
    from ..physics.gears import crank_angle, crank_kinematics, gear_ratio
    from ..physics import loads
    from ..physics.motion import (hull_acceleration, hull_velocity, relative_momentum, relative_momentum_rate,
                                  slider_offset)
    from . import _quadrature as quad, compiled, transient_kernels
    from . import window_kernels

    roots = (drive_motion, crank_angle, gear_ratio, crank_kinematics, relative_momentum, relative_momentum_rate,
             slider_offset, hull_velocity, hull_acceleration, loads.crank_torque, loads.input_power, _drag._hermite,
             quad.hermite_value, transient_kernels.table_drag, transient_kernels.bisect)
    return compiled._generated_module("window", roots, window_kernels, ("drive_state", "node_kinematics"),
                                      ("turn_ripple", "window_nodes"))
