"""Numba kernels of the compiled reference integrator: right-hand side, DOP853, dense output.

Plain Python written for numba's nopython mode. They are not jitted here: ``compiled``
copies them, with the physics functions they call, into one generated module that numba
compiles and caches (see ``compiled._kernel_module``). The physics names used below
(``drive_motion``, ``crank_kinematics``, ...) and ``XP``, ``A``, ``B``, ``C``, ``D``,
``E3``, ``E5`` are globals of that module.

DOP853 is Hairer's 8(5,3) pair with scipy's ``solve_ivp`` step control (Hairer, Norsett &
Wanner 1993, section II.10; scipy's ``dop853_coefficients``) and its 7th-order dense output,
except on a step whose stages lie on different pieces of the drag table (``dop853``).
"""
# ruff: noqa: F821  (names resolved in the generated module)
import numpy as np

# P: the parameter vector of one design, indexed by these positions
P_ROTOR_MASS, P_RADIUS, P_DELTA, P_ECC, P_PSI, P_OMEGA, P_INERTIA, P_UP, P_HOLD, P_DOWN, P_COSINE = range(11)
N_PARAMS = 11

#: numba options of these kernels: IEEE division (inf or NaN, caught as a non-finite state, where
#: numba's default would raise ZeroDivisionError and test every divisor)
JIT_OPTIONS = {"error_model": "numpy"}

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 8.0
#: the same across a node of the drag table, where the local error drops to O(h^3) (a jump in
#: F_id'' is one in the integrand's second derivative): one rejection reaches the tolerance
NODE_ERROR_EXPONENT = -1.0 / 3.0


def drag_force(v, x, f, d, h):
    """F_id(v) (``DragCurve.scalar_function`` on arrays x, f, d (node slopes), h = diff(x))
    and the piece of the curve it is on: -1 below the table, j on [x_j, x_j+1], x.size - 1 above."""
    if v < x[0]:
        return f[0] * (v / x[0]) ** 2, -1
    if v > x[-1]:
        return f[-1] * (v / x[-1]) ** 2, x.size - 1
    j = min(np.searchsorted(x, v, side="right") - 1, x.size - 2)
    return _hermite((v - x[j]) / h[j], h[j], f[j], f[j + 1], d[j], d[j + 1]), j


def rate(t, u, steady, work, cosine, omega, up, hold, down, e, psi, m, r, delta, inertia, x, f, d, h):
    """The momentum-form rates of ``reference._Model.rhs`` (``rhs_work`` if ``work``).

    They depend on the state through u = p/M_h alone. Returns du/dt, dy/dt, d(int u)/dt and,
    if ``work`` (else 0), the drag and the exact input power over M_h, and the drag curve's
    piece (``drag_force``).
    """
    if steady:
        th_m, w_m, a_m = omega * t, omega, 0.0
    elif cosine:
        th_m, w_m, a_m = drive_motion(t, omega, up, hold, down, "cosine", XP)
    else:
        th_m, w_m, a_m = drive_motion(t, omega, up, hold, down, "linear", XP)
    th, w, a = crank_kinematics(th_m, w_m, a_m, e, psi, XP)
    v = hull_velocity(u * inertia, relative_momentum(th, w, m, r, delta, XP), inertia)
    force, piece = drag_force(v, x, f, d, h)
    drag_power = 0.0
    power = 0.0
    if work:
        acc = hull_acceleration(force, relative_momentum_rate(th, w, a, m, r, delta, XP), inertia)
        torque = crank_torque(th, a, acc, m, r, delta, XP)
        drag_power = force * v / inertia
        power = input_power(torque, w) / inertia
    return -force / inertia, v, u, drag_power, power, piece


def rate_call(t, u, steady, work, cosine, omega, up, hold, down, e, psi, m, r, delta, inertia, x, f, d, h):
    """``rate`` as a function of its own, for the start of an integration (two calls): every
    inlined copy costs compile time, and only those in the step loop pay off."""
    return rate(t, u, steady, work, cosine, omega, up, hold, down, e, psi, m, r, delta, inertia, x, f, d, h)


def put(K, s, n, k):
    """Row s of the stage table K from ``rate``'s tuple k (its first n entries)."""
    K[s, 0] = k[0]
    K[s, 1] = k[1]
    K[s, 2] = k[2]
    if n > 3:
        K[s, 3] = k[3]
        K[s, 4] = k[4]


def dop853(P, x, f, d, h, steady, work, t0, y0, t_stops, rtol, atol, max_step, h_abs, dense, capacity, sample):
    """Integrate from (t0, y0) through every time of ``t_stops`` (increasing), hitting each.

    With ``sample`` the steps hit the last time only and the states at the others are the
    dense output's (its three extra stages on the steps that hold one of them): a grid finer
    than the step cap costs no clipped steps.

    Returns (states at t_stops (M, n), last step size, right-hand-side calls, status
    (0 ok, 1 step too small, 2 not finite), and when ``dense`` the steps' dense output:
    t_old (S,), h (S,), y_old (S, n), F (S, 7, n), S).

    ``rate`` is inlined into the stage loop and reads only u = y[0], so the stages form
    that component alone; nothing is allocated per step.

    A step whose stages fall on more than one piece of the drag table (the Hermite pieces, the
    extrapolations beyond it) is accepted on the 5th-order error estimate alone and resized
    with the exponent of an O(h^3) error: across a node the integrand's second derivative
    jumps, and the 8th-order estimate (Hairer's, scipy's) passed such steps at e = 0.9 with
    errors thousands of times the tolerance. Other steps are scipy's.
    """
    m, r, delta, inertia = P[P_ROTOR_MASS], P[P_RADIUS], P[P_DELTA], P[P_INERTIA]
    omega, up, hold, down = P[P_OMEGA], P[P_UP], P[P_HOLD], P[P_DOWN]
    e, psi, cosine = P[P_ECC], P[P_PSI], P[P_COSINE] > 0.5
    n = y0.size
    K = np.empty((16, n))
    states = np.zeros((t_stops.size, n))
    cap = capacity if dense else 1
    d_t = np.empty(cap)
    d_h = np.empty(cap)
    d_y = np.empty((cap, n))
    d_F = np.empty((cap, 7, n))
    count = 0
    t = t0
    y = y0.copy()
    y_new = np.empty(n)
    k_new = rate_call(t, y[0], steady, work, cosine, omega, up, hold, down, e, psi, m, r, delta, inertia,
                      x, f, d, h)
    put(K, 0, n, k_new)
    piece = k_new[5]
    nfev = 1
    if h_abs <= 0.0:
        # scipy's select_initial_step for an 8th-order method (error order 7)
        span = t_stops[-1] - t0
        d0 = 0.0
        d1 = 0.0
        for i in range(n):
            sc = atol + abs(y[i]) * rtol
            d0 += (y[i] / sc) ** 2
            d1 += (K[0, i] / sc) ** 2
        d0 = np.sqrt(d0 / n)
        d1 = np.sqrt(d1 / n)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, span)
        put(K, 1, n, rate_call(t + h0, y[0] + h0 * K[0, 0], steady, work, cosine, omega, up, hold, down, e, psi,
                               m, r, delta, inertia, x, f, d, h))
        nfev += 1
        d2 = 0.0
        for i in range(n):
            sc = atol + abs(y[i]) * rtol
            d2 += ((K[1, i] - K[0, i]) / sc) ** 2
        d2 = np.sqrt(d2 / n) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        h_abs = min(100.0 * h0, h1, span, max_step)
    F = np.empty((7, n))
    n_stops = t_stops.size
    k = 0
    while k < n_stops:
        t_bound = t_stops[n_stops - 1] if sample else t_stops[k]
        while t < t_bound:
            min_step = 10.0 * np.abs(np.nextafter(t, np.inf) - t)
            h_abs = min(max(h_abs, min_step), max_step)
            rejected = False
            while True:
                if h_abs < min_step:
                    return states, h_abs, nfev, 1, d_t, d_h, d_y, d_F, count
                t_new = min(t + h_abs, t_bound)
                hs = t_new - t
                lo = piece
                hi = piece
                for s in range(1, 12):
                    acc = 0.0
                    for j in range(s):
                        acc += K[j, 0] * A[s, j]
                    k_new = rate(t + C[s] * hs, y[0] + acc * hs, steady, work, cosine, omega, up, hold,
                                 down, e, psi, m, r, delta, inertia, x, f, d, h)
                    put(K, s, n, k_new)
                    lo = min(lo, k_new[5])
                    hi = max(hi, k_new[5])
                for i in range(n):
                    acc = 0.0
                    for j in range(12):
                        acc += K[j, i] * B[j]
                    y_new[i] = y[i] + hs * acc
                k_new = rate(t_new, y_new[0], steady, work, cosine, omega, up, hold, down, e, psi,
                             m, r, delta, inertia, x, f, d, h)
                put(K, 12, n, k_new)
                lo = min(lo, k_new[5])
                hi = max(hi, k_new[5])
                nfev += 12
                e5 = 0.0
                e3 = 0.0
                for i in range(n):
                    sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                    a5 = 0.0
                    a3 = 0.0
                    for j in range(13):
                        a5 += K[j, i] * E5[j]
                        a3 += K[j, i] * E3[j]
                    e5 += (a5 / sc) ** 2
                    e3 += (a3 / sc) ** 2
                exponent = ERROR_EXPONENT
                if e5 == 0.0 and e3 == 0.0:
                    err = 0.0
                elif lo != hi:
                    # across a node of the drag table (F_id'' jumps; F_id' at its ends) the
                    # 8th-order estimate (the 5th-order one damped by the 3rd's) fails
                    err = abs(hs) * np.sqrt(e5 / n)
                    exponent = NODE_ERROR_EXPONENT
                else:
                    err = abs(hs) * e5 / np.sqrt((e5 + 0.01 * e3) * n)
                if not np.isfinite(err):
                    return states, h_abs, nfev, 2, d_t, d_h, d_y, d_F, count
                if err < 1.0:
                    factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err ** exponent)
                    if rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    break
                h_abs *= max(MIN_FACTOR, SAFETY * err ** exponent)
                rejected = True
            if dense or (sample and k < n_stops - 1 and t_stops[k] < t_new):
                # the dense output's stages 13-15 (the step's are 1-11, 12 the new point's)
                nfev += extra_stages(t, y, hs, K, n, steady, work, cosine, omega, up, hold, down, e, psi,
                                     m, r, delta, inertia, x, f, d, h)
                interpolant(F, y, y_new, hs, K, n)
            while sample and k < n_stops - 1 and t_stops[k] <= t_new:
                if t_stops[k] == t_new:
                    for i in range(n):
                        states[k, i] = y_new[i]
                else:
                    xs = (t_stops[k] - t) / hs
                    for i in range(n):
                        acc = 0.0
                        for q in range(6, -1, -1):
                            acc += F[q, i]
                            if (6 - q) % 2 == 0:
                                acc *= xs
                            else:
                                acc *= 1.0 - xs
                        states[k, i] = acc + y[i]
                k += 1
            if dense:
                if count == d_t.size:
                    grow = 2 * count
                    d_t2 = np.empty(grow)
                    d_h2 = np.empty(grow)
                    d_y2 = np.empty((grow, n))
                    d_F2 = np.empty((grow, 7, n))
                    d_t2[:count] = d_t
                    d_h2[:count] = d_h
                    d_y2[:count] = d_y
                    d_F2[:count] = d_F
                    d_t, d_h, d_y, d_F = d_t2, d_h2, d_y2, d_F2
                d_t[count] = t
                d_h[count] = hs
                for i in range(n):
                    d_y[count, i] = y[i]
                    for q in range(7):
                        d_F[count, q, i] = F[q, i]
                count += 1
            t = t_new
            piece = k_new[5]
            for i in range(n):
                y[i] = y_new[i]
                K[0, i] = K[12, i]
        while k < n_stops:  # the last stop (every stop if not sample): reached by the steps
            for i in range(n):
                states[k, i] = y[i]
            k += 1
            if not sample:
                break
    return states, h_abs, nfev, 0, d_t, d_h, d_y, d_F, count


def extra_stages(t, y, hs, K, n, steady, work, cosine, omega, up, hold, down, e, psi, m, r, delta, inertia,
                 x, f, d, h):
    """Stages 13-15 of the step (t, hs) into K's rows: the dense output's. Returns the 3 calls."""
    for s in range(13, 16):
        acc = 0.0
        for j in range(s):
            acc += K[j, 0] * A[s, j]
        put(K, s, n, rate(t + C[s] * hs, y[0] + acc * hs, steady, work, cosine, omega, up, hold, down, e, psi,
                          m, r, delta, inertia, x, f, d, h))
    return 3


def interpolant(F, y, y_new, hs, K, n):
    """The step's 7th-order dense-output coefficients F (7, n) (scipy's ``Dop853DenseOutput``)."""
    for i in range(n):
        dy = y_new[i] - y[i]
        F[0, i] = dy
        F[1, i] = hs * K[0, i] - dy
        F[2, i] = 2.0 * dy - hs * (K[12, i] + K[0, i])
        for q in range(4):
            acc = 0.0
            for j in range(16):
                acc += D[q, j] * K[j, i]
            F[3 + q, i] = hs * acc


def dense_eval(tq, d_t, d_h, d_y, d_F, count):
    """The dense output at times tq (M,): an (n, M) array (scipy's ``Dop853DenseOutput``)."""
    n = d_y.shape[1]
    out = np.empty((n, tq.size))
    for m in range(tq.size):
        # the step holding tq[m]: scipy's OdeSolution picks the left step at a shared end
        k = np.searchsorted(d_t[:count], tq[m], side="left") - 1
        k = min(max(k, 0), count - 1)
        xs = (tq[m] - d_t[k]) / d_h[k]
        for i in range(n):
            acc = 0.0
            for q in range(6, -1, -1):
                acc += d_F[k, q, i]
                if (6 - q) % 2 == 0:
                    acc *= xs
                else:
                    acc *= 1.0 - xs
            out[i, m] = acc + d_y[k, i]
    return out
