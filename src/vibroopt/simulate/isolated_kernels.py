"""Numba kernels of the isolated fast path's transient (RK4 of the turn-averaged momentum
equation) and the real FFT the isolated kernels share.

Plain Python for numba's nopython mode, compiled by ``isolated._transient_module`` (through
``compiled._generated_module``) with ``transient_kernels.drive_rate`` and the physics'
``drive_motion`` as globals. One design a loop pass: <F> over a turn of time-uniform nodes
(the drag table in power form, ``transient_kernels.power_form``) with the ripple of the
linear two-body transfer at the frozen omega_m (``isolated``'s docstring, summed from its
harmonics on cosine and sine tables, ``turn_ripple``), solved again at its own drag slope
where that exceeds the orbit's by ``reslope``; RK4 as ``transient_kernels.rk4_pieces`` with
the steps on the ramps graded around the resonance crossings, and the stages whose momentum
is close to an evaluated one's taken from its <F> and <F'> (``graded_rk4``). The stages'
functions are inlined into the RK4 loop (``isolated._transient_module``), and nothing is
reference-counted. Compiled with numba's error_model="numpy" (``JIT_OPTIONS``): a float
division by zero is inf or nan.
"""
# ruff: noqa: F821  (names resolved in the generated module)
import math

import numpy as np

#: numba options of these kernels (``compiled._generated_module``): IEEE division, inf or NaN
#: as numpy gives under ``errstate`` (the default model tests every divisor: ~5x a table lookup);
#: no reference counting (the kernels allocate nothing, the caller passes the work arrays:
#: with it every inlined stage increfs and decrefs its dozen arrays, a fifth of the transient)
JIT_OPTIONS = {"error_model": "numpy", "_nrt": False}

# columns of the per-design parameter array (the first five are transient_kernels.drive_rate's)
R_SPEED, R_UP, R_HOLD, R_DOWN, R_COSINE = range(5)
I_MASS, I_MD, I_MH, I_MU, I_K, I_C, I_SLOPE, I_ORBIT_SPEED = range(5, 13)
# the resonances the ramps pass: omega_n [rad/s], the peak's width 2 zeta_eff omega_n [rad/s],
# the first and last harmonic h of the crossings h omega_m = omega_n (none: first > last)
# and the harmonics of q summed (the others are round-off)
I_WN, I_WIDTH, I_H_FIRST, I_H_LAST, I_HARMONICS = range(13, 18)
# the drag remainder's iterations on a new omega_m's ripple (``nonlinear_ripple``; 0: the linear ripple)
I_NONLINEAR = 18
# the ``nonlinear_share`` above which a row takes them (``isolated_transient_run`` zeroes
# I_NONLINEAR of the others)
I_SHARE = 19
N_IROW = 20
#: resonance crossings below the hold's speed where ``nonlinear_share`` looks too
NONLINEAR_PROBES = 2


# ------------------------------------------------------------------------------------------
# the real FFT of n = 2^k samples (numpy.fft's rfft and irfft, by an n/2-point complex FFT)

def fft_twiddles(n, tw):
    """The tables of the n-point real FFT (n = 2^k) into tw (3, n/2 + 1): rows 0, 1
    e^(-2 pi i k/n), k = 0..n/2 (the real transform's); row 2 (as a float) the bit
    reversal of 0..n/2 - 1 (the n/2-point complex transform's order)."""
    m = n // 2
    for k in range(m + 1):
        tw[0, k] = np.cos(2.0 * np.pi * k / n)
        tw[1, k] = -np.sin(2.0 * np.pi * k / n)
    j = 0
    tw[2, 0] = 0.0
    for i in range(1, m):
        bit = m >> 1
        while j & bit:
            j ^= bit
            bit >>= 1
        j |= bit
        tw[2, i] = j


def complex_fft(re, im, m, tw):
    """In-place forward FFT (e^(-i)) of m = 2^j points re + i im given in bit-reversed order
    (``rfft_row`` and ``irfft_row`` store them so: no permutation pass), m half the real FFT's n
    (``fft_twiddles``' tables tw: its twiddles e^(-2 pi i k/m) are tw[:2, 2 k])."""
    if m < 4:
        if m == 2:
            re[0], re[1], im[0], im[1] = re[0] + re[1], re[0] - re[1], im[0] + im[1], im[0] - im[1]
        return
    for a in range(0, m, 4):  # the first two stages (twiddles 1 and -i) as one radix-4 pass
        r0, i0, r1, i1 = re[a], im[a], re[a + 1], im[a + 1]
        r2, i2, r3, i3 = re[a + 2], im[a + 2], re[a + 3], im[a + 3]
        s0r, s0i, d0r, d0i = r0 + r1, i0 + i1, r0 - r1, i0 - i1
        s1r, s1i, d1r, d1i = r2 + r3, i2 + i3, r2 - r3, i2 - i3
        re[a], im[a] = s0r + s1r, s0i + s1i
        re[a + 2], im[a + 2] = s0r - s1r, s0i - s1i
        re[a + 1], im[a + 1] = d0r + d1i, d0i - d1r
        re[a + 3], im[a + 3] = d0r - d1i, d0i + d1r
    half = 4
    while half < m:
        step = m // half  # e^(-i pi k/half) = tw[:2, step k] (n = 2 m)
        if 4 * half <= m:
            # two stages (blocks of half to 4 half) a pass: half the loads and stores
            for start in range(0, m, 4 * half):
                for k in range(half):
                    ar, ai = tw[0, k * step], tw[1, k * step]  # the first stage's twiddle
                    br, bi = tw[0, k * step // 2], tw[1, k * step // 2]  # the second's (and -i that)
                    a0 = start + k
                    a1, a2, a3 = a0 + half, a0 + 2 * half, a0 + 3 * half
                    x1r, x1i, x3r, x3i = re[a1], im[a1], re[a3], im[a3]
                    t1r, t1i = x1r * ar - x1i * ai, x1r * ai + x1i * ar
                    t3r, t3i = x3r * ar - x3i * ai, x3r * ai + x3i * ar
                    x0r, x0i, x2r, x2i = re[a0], im[a0], re[a2], im[a2]
                    u0r, u0i, u1r, u1i = x0r + t1r, x0i + t1i, x0r - t1r, x0i - t1i
                    u2r, u2i, u3r, u3i = x2r + t3r, x2i + t3i, x2r - t3r, x2i - t3i
                    pr, pi = u2r * br - u2i * bi, u2r * bi + u2i * br
                    qr, qi = u3r * bi + u3i * br, -(u3r * br - u3i * bi)  # -i b u3
                    re[a0], im[a0] = u0r + pr, u0i + pi
                    re[a2], im[a2] = u0r - pr, u0i - pi
                    re[a1], im[a1] = u1r + qr, u1i + qi
                    re[a3], im[a3] = u1r - qr, u1i - qi
            half *= 4
            continue
        for start in range(0, m, 2 * half):
            for k in range(half):
                wr, wi = tw[0, k * step], tw[1, k * step]
                a = start + k
                b = a + half
                br, bi, ar, ai = re[b], im[b], re[a], im[a]
                xr = br * wr - bi * wi
                xi = br * wi + bi * wr
                re[b], im[b] = ar - xr, ai - xi
                re[a], im[a] = ar + xr, ai + xi
        half *= 2


def rfft_row(x, tw, out_re, out_im, zr, zi):
    """``np.fft.rfft`` of the n real samples x into out_re, out_im (n/2 + 1); zr, zi (n/2) work.
    Harmonics k and n/2 - k from one pass over their pair of complex terms (their even and odd
    parts are the same up to signs), the 1/2 of the split applied once at the end (exact)."""
    n = x.size
    m = n // 2
    for j in range(m):  # packed into the complex transform's bit-reversed order
        i = int(tw[2, j])
        zr[i], zi[i] = x[2 * j], x[2 * j + 1]
    complex_fft(zr, zi, m, tw)
    half = m // 2
    for k in range(half + 1):
        a, b = (k if k < m else 0), (m - k if k > 0 else 0)  # k mod m, (m - k) mod m
        er, ei = zr[a] + zr[b], zi[a] - zi[b]  # twice the even samples' transform
        orr, oi = zi[a] + zi[b], -(zr[a] - zr[b])  # twice the odd samples'
        wr, wi = tw[0, k], tw[1, k]
        out_re[k] = 0.5 * (er + wr * orr - wi * oi)
        out_im[k] = 0.5 * (ei + wr * oi + wi * orr)
        if k == 0:  # the Nyquist harmonic from the mean's terms
            wr, wi = tw[0, m], tw[1, m]
            out_re[m] = 0.5 * (er + wr * orr - wi * oi)
            out_im[m] = 0.5 * (ei + wr * oi + wi * orr)
        elif k < half:  # harmonic m - k: even part (er, -ei), odd part (orr, -oi)
            kk = m - k
            wr, wi = tw[0, kk], tw[1, kk]
            out_re[kk] = 0.5 * (er + wr * orr + wi * oi)
            out_im[kk] = 0.5 * (-ei - wr * oi + wi * orr)


def irfft_row(x_re, x_im, tw, out, zr, zi):
    """``np.fft.irfft`` of the n/2 + 1 harmonics x_re + i x_im into the n samples out (the
    imaginary parts of the mean and the Nyquist term ignored, as numpy does); zr, zi (n/2) work.
    Terms k and n/2 - k from one pass over their pair of harmonics, the 1/2 of the split in the
    final scale (exact)."""
    n = out.size
    m = n // 2
    half = m // 2
    for k in range(half + 1):
        br, bi = x_re[m - k], -x_im[m - k]  # conj(X_(m-k))
        ar, ai = x_re[k], x_im[k]
        if k == 0:  # numpy ignores the imaginary parts of the mean and the Nyquist term
            ai, bi = 0.0, 0.0
        er, ei = ar + br, ai + bi  # twice the even and odd parts
        dr, di = ar - br, ai - bi
        wr, wi = tw[0, k], -tw[1, k]  # e^(+2 pi i k/n)
        orr, oi = dr * wr - di * wi, dr * wi + di * wr
        # Z = E + i O, conjugated for the inverse by the forward transform, in bit-reversed order
        i = int(tw[2, k])
        zr[i], zi[i] = er - oi, -(ei + orr)
        if 0 < k < half:  # term m - k: even part (er, -ei), odd part (-dr, di)
            kk = m - k
            wr, wi = tw[0, kk], -tw[1, kk]
            orr, oi = -dr * wr - di * wi, -dr * wi + di * wr
            i = int(tw[2, kk])
            zr[i], zi[i] = er - oi, -(-ei + orr)
    complex_fft(zr, zi, m, tw)
    scale = 0.5 / m
    for j in range(m):
        out[2 * j], out[2 * j + 1] = zr[j] * scale, -zi[j] * scale


# ------------------------------------------------------------------------------------------
# the transient

def synthesis_tables(n, tab):
    """cos and sin of 2 pi h j/n into tab (2, n/2, n/4 + 1), harmonic h = 0..n/2 - 1, node
    j = 0..n/4 (``turn_ripple``'s: the other nodes follow by symmetry)."""
    for h in range(n // 2):
        for j in range(n // 4 + 1):
            tab[0, h, j] = np.cos(2.0 * np.pi * h * j / n)
            tab[1, h, j] = np.sin(2.0 * np.pi * h * j / n)


def turn_ripple(omega, slope, row, qre, qim, tab, work, w):
    """The hull's speed ripple on the turn's n nodes (n a multiple of 4) into w: irfft(a(omega) omega q1_hat).

    a is the M_H-speed response to q at the drag slope ``slope`` (``isolated``'s docstring); the
    mean and the Nyquist harmonic are zero. Summed over the row's harmonics on the tables of
    ``synthesis_tables`` (tab) at the nodes j <= n/4, the cosine and sine parts of the even and
    the odd harmonics apart, the other nodes by the half- and quarter-turn symmetries of cos
    and sin (n/2 products a harmonic: below an FFT's cost at the <= 30 harmonics kept).
    work: (4, n/4 + 1).
    """
    n = w.size
    m = n // 2
    q = n // 4
    mass, md, mh, mu, k, c = row[I_MASS], row[I_MD], row[I_MH], row[I_MU], row[I_K], row[I_C]
    if omega == 0.0:  # at rest: q = 0
        for j in range(n):
            w[j] = 0.0
        return
    for j in range(q + 1):
        work[0, j], work[1, j], work[2, j], work[3, j] = 0.0, 0.0, 0.0, 0.0
    # ``isolated_orbit_kernels.transfer_parts``' a in real arithmetic (complex division costs ~10x here)
    dev, both = md * md / mass, md * mh / mass
    scale = 2.0 / n  # irfft's 1/n, twice for the harmonic and its conjugate
    for h in range(1, min(qre.size - 1, int(row[I_HARMONICS]))):
        big_w = h * omega
        inv_w = 1.0 / big_w
        dr, di = k - mu * big_w * big_w, big_w * c  # D
        # den = M D + s (D/(i W) + i W M_D^2/M), num = -D - W^2 M_D M_H/M
        den_r = mass * dr + slope * di * inv_w
        den_i = mass * di + slope * (big_w * dev - dr * inv_w)
        if den_r == 0.0 and den_i == 0.0:  # as numpy's division: the row's result is not finite ("nan")
            for j in range(n):
                w[j] = np.nan
            return
        num_r, num_i = -dr - big_w * big_w * both, -di
        inv = scale * omega / (den_r * den_r + den_i * den_i)
        tr, ti = (num_r * den_r + num_i * den_i) * inv, (num_i * den_r - num_r * den_i) * inv
        qr, qi = qre[h], qim[h]
        xr, xi = tr * qr - ti * qi, tr * qi + ti * qr
        odd = h % 2
        for j in range(q + 1):
            work[odd, j] += xr * tab[0, h, j]  # the cosine part, of the even or the odd harmonics
            work[2 + odd, j] += xi * tab[1, h, j]  # the sine part
    # at node m - j: cos(pi h - x) = (-1)^h cos x, sin(pi h - x) = -(-1)^h sin x; at n - j: w = cos + sin
    for j in range(q + 1):
        ce, co, se, so = work[0, j], work[1, j], work[2, j], work[3, j]
        cos_j, sin_j = ce + co, se + so
        if j == 0:
            w[0] = cos_j
        else:
            w[j], w[n - j] = cos_j - sin_j, cos_j + sin_j
        if j < q:
            cos_k, sin_k = ce - co, so - se  # at node k = m - j
            if j == 0:
                w[m] = cos_k
            else:
                w[m - j], w[m + j] = cos_k - sin_k, cos_k + sin_k


def drag_pass(v_mean, w, x, f, coef, idx):
    """(sum of F_id, sum of F_id') over the nodes at y_H' = v_mean + w: ``DragCurve.value_and_slope``
    with the table in power form (coef (K - 1, 4), ``transient_kernels.power_form``), written
    out (numba: 2-4x slower through a helper returning (F, F', interval) a node)."""
    k = x.size
    x0, x1, f0, f1 = x[0], x[k - 1], f[0], f[k - 1]
    total, slope = 0.0, 0.0
    for i in range(w.size):
        v = v_mean + w[i]
        j = idx[i]
        if v < x0:
            fi, gi = f0 * (v / x0) ** 2, 2.0 * f0 * v / x0 ** 2
        elif v > x1:
            fi, gi = f1 * (v / x1) ** 2, 2.0 * f1 * v / x1 ** 2
        else:
            while j > 0 and v < x[j]:
                j -= 1
            while j < k - 2 and v >= x[j + 1]:
                j += 1
            t = v - x[j]
            c1, c2, c3 = coef[j, 1], coef[j, 2], coef[j, 3]
            fi = coef[j, 0] + t * (c1 + t * (c2 + t * c3))
            gi = c1 + t * (2.0 * c2 + 3.0 * t * c3)
        idx[i] = j
        total += fi
        slope += gi
    return total, slope


def nonlinear_ripple(v_mean, omega, row, qre, qim, x, f, coef, idx, w, nl):
    """The ripple w at fixed mean speed v_mean iterated ``row[I_NONLINEAR]`` times with the drag's
    remainder R = F - <F'> y_H' (``isolated_orbit_kernels.ripple_update``, from the linear ripple
    in w): the periodic orbit at (v_mean, omega_m) as its solve takes it, R being what the
    linear ripple leaves out (near a resonance of its harmonics, a few % of <F>).
    nl: (v_nodes (4, n), harmonics (6, n/2 + 1), fft work (2, n/2), transfer parts (8, n/2 + 1),
    twiddles (3, n/2 + 1)) work arrays."""
    nodes, harm, fz, parts, tw = nl[0], nl[1], nl[2], nl[3], nl[4]
    n = w.size
    m = n // 2
    transfer_parts(row[I_MASS:I_C + 1], omega, m, parts)
    for h in range(m + 1):
        harm[4, h], harm[5, h] = omega * qre[h], omega * qim[h]
    for _ in range(int(row[I_NONLINEAR])):
        for j in range(n):
            nodes[0, j] = v_mean + w[j]
        ripple_update(nodes[0], nodes[1], nodes[2], nodes[3], harm[4], harm[5], parts, tw, harm[0], harm[1],
                      harm[2], harm[3], fz[0], fz[1], x, f, coef, idx)
        for j in range(n):
            w[j] = nodes[1, j]


def nonlinear_share(row, args):
    """The largest change of <F> that ``nonlinear_ripple`` makes, over |F_id(V)| at the orbit's
    speed V: at the hold (V, omega) and at the first ``NONLINEAR_PROBES`` resonance crossings
    omega_n/h below it (at V omega_n/(h omega): the ramp's ripple is amplified there)."""
    _, qre, qim, tab, work, x, f, coef, idx, w, _, _, _, nl = args
    n = w.size
    omega_s, v_s = row[R_SPEED], row[I_ORBIT_SPEED]
    for j in range(n):
        w[j] = 0.0
    scale = abs(drag_pass(v_s, w, x, f, coef, idx)[0] / n)
    worst = 0.0
    h = max(row[I_H_FIRST], 1.0)
    for probe in range(NONLINEAR_PROBES + 1):
        omega = omega_s
        if probe > 0:
            while h <= row[I_H_LAST] and not row[I_WN] / h < omega_s:
                h += 1.0
            if h > row[I_H_LAST]:
                break
            omega = row[I_WN] / h
            h += 1.0
        v = v_s * omega / omega_s
        turn_ripple(omega, row[I_SLOPE], row, qre, qim, tab, work, w)
        linear = drag_pass(v, w, x, f, coef, idx)[0] / n
        nonlinear_ripple(v, omega, row, qre, qim, x, f, coef, idx, w, nl)
        worst = max(worst, abs(drag_pass(v, w, x, f, coef, idx)[0] / n - linear))
    return worst / scale if scale > 0.0 else math.inf


def isolated_mean_drag(p, omega, slot, args):
    """(<F> [N], <F'> [N s/m]) over a turn at total momentum p: the ripple at the orbit's drag
    slope, or at its own where that is more than ``reslope`` times larger (a resonance passed
    on a ramp), or, on rows with ``I_NONLINEAR`` > 0, that ripple iterated with the drag's
    remainder at the momentum where its omega_m is first met (``nonlinear_ripple``); <F'>
    that of the ripple used (the ripple held: d<F>/dP = <F'>/M).

    args : (row, qre, qim, tab, work, x, f, coef, idx, w, store, memo, reslope, nl), one tuple
    (the RK4 stages inline this function). store[slot] holds the ripple for the drive speed
    memo[slot] (solved again where that is not omega: once through the hold; ``graded_rk4``
    keeps the start-up ramp's in slots of their own).
    """
    row, qre, qim, tab, work, x, f, coef, idx, w, store, memo, reslope, nl = args
    n = w.size
    v_mean = p / row[I_MASS]
    slope = row[I_SLOPE]
    nonlinear = row[I_NONLINEAR] > 0.0
    if nonlinear and omega == row[R_SPEED]:
        slot = store.shape[0] - 1  # the hold's: iterated at the orbit's speed (the bias's), held
    w0 = store[slot]
    if memo[slot] != omega:
        turn_ripple(omega, slope, row, qre, qim, tab, work, w0)
        memo[slot] = omega
        if nonlinear and omega != 0.0:
            nonlinear_ripple(v_mean, omega, row, qre, qim, x, f, coef, idx, w0, nl)
    total, local = drag_pass(v_mean, w0, x, f, coef, idx)
    local /= n
    if nonlinear or not local > reslope * slope:
        return total / n, local
    turn_ripple(omega, local, row, qre, qim, tab, work, w)
    total, local = drag_pass(v_mean, w, x, f, coef, idx)
    return total / n, local / n


def resonance_table(row, cross):
    """The crossings omega_n/h [rad/s] and their peaks' widths 2 zeta_eff omega_n/h [rad/s]
    of h = first..last (``resonance_scale``'s) into cross (2, >= their number); returns the number."""
    count = 0
    h = row[I_H_FIRST]
    while h <= row[I_H_LAST]:
        cross[0, count], cross[1, count] = row[I_WN] / h, row[I_WIDTH] / h
        count += 1
        h += 1.0
    return count


def resonance_scale(om_a, om_b, cross, count):
    """The local scale [rad/s] of <F>(omega_m) over a step from om_a to om_b: the distance
    to the nearest crossing omega_n/h, or that peak's width 2 zeta_eff omega_n/h (a
    Lorentzian in omega_m) where larger or where the step passes the crossing
    (cross, count: ``resonance_table``)."""
    lo, hi = min(om_a, om_b), max(om_a, om_b)
    scale = np.inf
    for i in range(count):
        c = cross[0, i]
        gap = 0.0 if lo <= c <= hi else min(abs(om_a - c), abs(om_b - c))
        scale = min(scale, max(gap, cross[1, i]))
    return scale


def graded_rk4(row, marks_r, steps_r, bias, out, r, per_scale, linear_step, cross, kept, args):
    """``transient_kernels.rk4_pieces`` on isolated_mean_drag with the steps graded around the
    ramps' resonance crossings (``resonance_scale``): steps_r gives each piece's longest step;
    where omega_m changes, a step is shorter near a crossing h omega_m = omega_n.

    Two of the four stages are solved, k2 and k4 (each at a new omega_m, so a new ripple on a
    ramp); k1 is the previous step's k4 stage moved to the step's momentum along its <F'>
    (an O(h^2) move: an O(h^4) change of k1, of the order RK4 keeps), and so is k3 from k2
    where h <F'>/M <= ``linear_step`` (above, in the stiff rows' hold, k3 is solved). A
    piece's first stage is solved: its dP/dt is the window's.

    The stop ramp, where it is one piece as long as the start-up ramp (one piece of at most
    kept.size steps, kept: their lengths), takes that ramp's steps in reverse: omega_m(t) is
    the start-up's mirrored in time, so the steps meet the same speeds, whose ripples (at
    the orbit's slope) are kept in the store's slots 1.. (``isolated_mean_drag``).
    """
    p = 0.0
    y_int = 0.0
    inv_mass = 1.0 / row[I_MASS]
    memo = args[11]
    count = resonance_table(row, cross)
    f_e, g_e, p_e = 0.0, 0.0, 0.0  # the last solved stage: <F>, <F'> at momentum p_e
    ramp = -1  # the start-up ramp's steps kept (-1: none, or more than kept.size)
    for m in range(3):
        out[m, r, 0] = 0.0
    for seg in range(marks_r.size - 1):
        t0, t1 = marks_r[seg], marks_r[seg + 1]
        h_cap = (t1 - t0) / steps_r[seg]
        keep = t0 == 0.0 and t1 == row[R_UP]
        mirror = (ramp > 0 and seg == marks_r.size - 2 and t0 == row[R_UP] + row[R_HOLD]
                  and row[R_DOWN] == row[R_UP])
        if keep:
            ramp = 0
        t = t0
        om0, al0 = drive_rate(t, row)
        f_e, g_e = isolated_mean_drag(p, om0, 0, args)
        p_e = p
        first = True
        step = 0
        while True:
            if mirror:  # the start-up ramp's step ramp - 1 - step, backwards
                back = ramp - 1 - step
                h = kept[back]
                last = back == 0
                if last:
                    h = t1 - t
                s1, s2 = 1 + 2 * back, (2 * back if back > 0 else 0)
                om1, om2 = memo[s1], (memo[s2] if back > 0 else 0.0)
            else:
                # the longest step (at most h_cap) over which omega_m changes by at most
                # 1/per_scale of the local scale of <F>(omega_m)
                h = h_cap
                while True:
                    last = t + h >= t1 - 1e-9 * h_cap
                    if last:
                        h = t1 - t
                    om2, al2 = drive_rate(t1 if last else t + h, row)
                    change = abs(om2 - om0) * per_scale
                    allowed = resonance_scale(om0, om2, cross, count)
                    if change <= allowed or h <= 1e-3 * h_cap:
                        break
                    h = h * max(0.1, 0.9 * allowed / change)
                om1, al1 = drive_rate(t + 0.5 * h, row)
                s1, s2 = 0, 0
                if keep and 0 <= ramp < kept.size:
                    kept[ramp] = h
                    s1, s2 = 1 + 2 * ramp, 2 + 2 * ramp
                    ramp += 1
                elif keep:
                    ramp = -1
            half = 0.5 * h
            k1 = -(f_e + g_e * inv_mass * (p - p_e) - bias * om0 * om0)
            if first:
                out[2, r, seg] = k1
                first = False
            f_e, g_e = isolated_mean_drag(p + half * k1, om1, s1, args)
            k2 = -(f_e - bias * om1 * om1)
            if h * g_e * inv_mass > linear_step:
                k3 = -(isolated_mean_drag(p + half * k2, om1, s1, args)[0] - bias * om1 * om1)
            else:
                k3 = -(f_e + g_e * inv_mass * (half * (k2 - k1)) - bias * om1 * om1)
            p_e = p + h * k3
            f_e, g_e = isolated_mean_drag(p_e, om2, s2, args)
            k4 = -(f_e - bias * om2 * om2)
            y_int = y_int + h * (p + h * (k1 + k2 + k3) / 6.0)
            p = p + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
            om0 = om2
            step += 1
            if last:
                break
            t = t + h
        out[0, r, seg + 1] = p
        out[1, r, seg + 1] = y_int
    out[2, r, marks_r.size - 1] = 0.0


def isolated_transient_run(rows, marks, steps, qre, qim, x, f, coef, reslope, per_scale, linear_step, tab, work,
                           w, store, memo, idx, cross, kept, nl, out):
    """RK4 on dP/dt = -(<F>(P, omega_m(t)) - b omega_m^2) and int P dt through the sorted marks.

    rows : (N, N_IROW) the drive, the bodies, the mount, the steady orbit's drag slope and
    speed, its resonances; marks : (N, M) sorted times [s]; steps : (N, M - 1) RK4 steps of
    each piece at its longest step (``graded_rk4``); reslope : see isolated_mean_drag;
    per_scale : steps a local scale of <F>(omega_m) near a resonance crossing; linear_step :
    h <F'>/M up to which ``graded_rk4`` takes k3 from k2;
    qre, qim : (N, >= n/2) the rfft of q at unit drive speed on the turn's n time nodes
    (n a multiple of 4); x : the table's grid; f : (C, K) its forces, coef : (C, K - 1, 4) its
    pieces in power form (C = 1 or N). The bias b makes <F>
    vanish at the steady orbit. out : (3, N, M) P, int P dt at each mark and dP/dt at the
    start of the piece from each. Work arrays (the kernels allocate nothing, ``JIT_OPTIONS``):
    tab (2, n/2, n/4 + 1), work (4, n/4 + 1), w (n,), store (2 K + 2, n), memo (2 K + 2,) (the last
    slot the hold's on rows with ``I_NONLINEAR``),
    idx (n,) int64, cross (2, >= the most crossings of a row, h_last - h_first + 1) and kept
    (K,): the start-up ramp's steps and ripples kept for the stop ramp (``graded_rk4``); nl the
    work arrays of ``nonlinear_ripple``.
    """
    nd = rows.shape[0]
    n = w.size
    synthesis_tables(n, tab)
    fft_twiddles(n, nl[4])
    per_curve = f.shape[0] > 1
    k0 = x.size
    start = 0
    while start < k0 - 2 and x[start + 1] <= 0.0:
        start += 1
    for r in range(nd):
        cv = r if per_curve else 0
        row = rows[r]
        fr, cr = f[cv], coef[cv]
        qr, qi = qre[r], qim[r]
        omega_s = row[R_SPEED]
        idx[:] = start
        memo[:] = -1.0  # a new design: no ripple solved yet
        args = (row, qr, qi, tab, work, x, fr, cr, idx, w, store, memo, reslope, nl)
        if row[I_NONLINEAR] > 0.0 and not nonlinear_share(row, args) > row[I_SHARE]:
            row[I_NONLINEAR] = 0.0  # the linear ripple: the remainder moves <F> too little
        bias = isolated_mean_drag(row[I_ORBIT_SPEED] * row[I_MASS], omega_s, 0, args)[0] / (omega_s * omega_s)
        graded_rk4(row, marks[r], steps[r], bias, out, r, per_scale, linear_step, cross, kept, args)
