"""Quadrature over crank turns for the vectorised steady-state simulator (``steady.py``).

Phase nodes
-----------
The crank-speed ratio rho(theta_m) of the elliptical gears peaks sharply at theta_m = pi
as e -> 1 (width ~ (1 - e)/sqrt(e) rad): uniform nodes in theta_m (uniform time) leave
the spike, where the hull's velocity swings, to a few nodes. The gear law (docs/model.md)
is tan(theta_v/2) = k tan(theta_m/2), k = gear_k(e), so any share a of it is the gear law
with the eccentricity e_n, gear_k(e_n) = k^a: theta_m(u) = crank_angle(u, -e_n),
d theta_m/du = gear_ratio(u, -e_n), u(theta_m) = crank_angle(theta_m, e_n). a = 1
(``STEP_FRACTION``) puts the nodes uniform in the crank angle theta_v itself: q and the
velocity are then smooth trigonometric functions of the node variable and the time weight
d theta_m/d theta_v = 1/rho is a Poisson kernel (Fourier coefficients ~ e^n), dense in the
spike and sparse on the slow half. Measured over the search space, a = 1 beats a = 1/2 (a
"half step", where the time weight and the crank speed are both Poisson kernels of a
smaller eccentricity) and a = 0 at equal cost.

Error sources and their corrections
-----------------------------------
The trapezoidal rule on a turn is spectrally accurate for smooth integrands. The drag
table's PCHIP interpolant is only C1 (F'' jumps at the table's nodes, most at v = 0 where
the branches meet) and its v|v| extension beyond the table breaks F' (a C0 kink): each
crossing of a node by y'(u) costs O(h^3), resp. O(h^2). ``Crossings.kink_error`` removes
the leading term from the rule's periodic Peano kernel (a Bernoulli polynomial of the
crossing's position in its interval): over 200 random designs at 64 nodes, the worst
error of the steady speed falls from 2.4e-4 to 5.6e-5, of the mean power from 2.8e-4 to
2.2e-5. Where the table's nodes are closer than the velocity change between phase nodes
(tables resampled to 0.1 ... 0.005 m/s), F''' ~ F''/(node spacing) and the third-order term
carries the correction: the steady eta_E error of such tables falls from 7e-4 to 1.3e-4.
Forward pieces (Eq. 7) end inside intervals: their energies integrate the local cubic of
the (smooth, double-zero) drag power F y' between the Hermite roots of y'
(``cell_integrals``), their durations come from the Hermite of t(u).

Every array here is (N designs, n nodes); "closed" arrays of a periodic turn repeat the
first node at the end, so one interval routine serves a turn and a window.
"""
from __future__ import annotations

import numpy as np

from ..physics import metrics
from ..physics._xp import NUMPY
from ..physics.gears import crank_angle, gear_k, gear_ratio


#: the node variable's share of the gear law: 0 = theta_m (time), 1 = theta_v (the crank angle)
STEP_FRACTION = 1.0


def node_eccentricity(eccentricity, fraction=None):
    """e_n with gear_k(e_n) = gear_k(e)^fraction: the gear law from theta_m to the phase [-]."""
    fraction = STEP_FRACTION if fraction is None else fraction
    s = gear_k(eccentricity) ** fraction
    return (1.0 - s) / (1.0 + s)


def turn_nodes(n):
    """n uniform phase nodes u_j = 2 pi j / n on one turn [rad], shape (n,)."""
    return 2.0 * np.pi * np.arange(n) / n


def drive_angle(u, e_node, xp=NUMPY):
    """theta_m(u) [rad]: the driving-gear angle at phase u (continuous, theta_m(0) = 0)."""
    return crank_angle(u, -e_node, xp)


def drive_angle_rate(u, e_node, xp=NUMPY):
    """d theta_m / du [-]: the time weight of a phase node (dt = d theta_m/du du / omega_m)."""
    return gear_ratio(u, -e_node, xp)


def phase_of(theta_m, e_node):
    """u(theta_m) [rad], continuous (the inverse of ``drive_angle``)."""
    return crank_angle(theta_m, e_node)


def antiderivative(g):
    """Zero-mean (in u) periodic antiderivative of samples g on uniform nodes over 2 pi.

    Spectral: divide the Fourier coefficients by i k. ``g`` must have zero mean in u up to
    the caller's tolerance (its mean is dropped). Shape (N, n) -> (N, n).
    """
    n = g.shape[-1]
    c = np.fft.rfft(g, axis=-1)
    k = np.arange(c.shape[-1], dtype=float)
    k[0] = 1.0
    c = c / (1j * k)
    c[..., 0] = 0.0  # drops the mean
    if n % 2 == 0:
        c[..., -1] = 0.0  # the Nyquist term has no antiderivative on the grid
    return np.fft.irfft(c, n=n, axis=-1)


def resample_periodic(f, n):
    """Trigonometric interpolation of periodic samples (N, m) onto n >= m uniform nodes."""
    m = f.shape[-1]
    if n == m:
        return f
    c = np.fft.rfft(f, axis=-1)
    if m % 2 == 0:
        c[..., -1] *= 0.5  # split the Nyquist term evenly (real interpolant)
    out = np.zeros(f.shape[:-1] + (n // 2 + 1,), dtype=complex)
    out[..., : c.shape[-1]] = c
    return np.fft.irfft(out, n=n, axis=-1) * (n / m)


def closed(a):
    """Append the first node of a periodic turn at the end: (N, n) -> (N, n + 1)."""
    return np.concatenate([a, a[:, :1]], axis=1)


def periodic_peak(f):
    """max_j f_j refined by the quartic through the largest sample and two neighbours a side.

    f: samples of a smooth periodic function on uniform nodes, (N, n) -> (N,). The
    quartic's maximum near the largest sample is found by Newton steps from the parabola's.
    """
    j = np.argmax(f, axis=1)
    n = f.shape[1]
    rows = np.arange(f.shape[0])
    fm2, fm1, f0, fp1, fp2 = (f[rows, (j + k) % n] for k in (-2, -1, 0, 1, 2))
    # f(x) = f0 + c1 x + c2 x^2 + c3 x^3 + c4 x^4 through x = -2..2
    c1 = (8.0 * (fp1 - fm1) - (fp2 - fm2)) / 12.0
    c2 = (16.0 * (fp1 + fm1) - (fp2 + fm2) - 30.0 * f0) / 24.0
    c3 = ((fp2 - fm2) - 2.0 * (fp1 - fm1)) / 12.0
    c4 = ((fp2 + fm2) - 4.0 * (fp1 + fm1) + 6.0 * f0) / 24.0
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(c2 < 0, -c1 / (2.0 * c2), 0.0)
        x = np.clip(np.nan_to_num(x), -0.5, 0.5)
        for _ in range(3):
            d1 = c1 + 2.0 * c2 * x + 3.0 * c3 * x * x + 4.0 * c4 * x**3
            d2 = 2.0 * c2 + 6.0 * c3 * x + 12.0 * c4 * x * x
            x = np.clip(x - np.where(d2 < 0, d1 / d2, 0.0), -1.0, 1.0)
    peak = f0 + c1 * x + c2 * x * x + c3 * x**3 + c4 * x**4
    return np.maximum(peak, f0)


def periodic_peak_hermite(f, df, h):
    """max f over a turn from node samples f and df/du (N, n), uniform spacing h [rad].

    The largest sample and, on the side where f still rises, the maximum of the cubic
    Hermite through the two nodes (its derivative is a quadratic in s).
    """
    n = f.shape[1]
    rows = np.arange(f.shape[0])
    j = np.argmax(f, axis=1)
    right = df[rows, j] > 0
    i0 = np.where(right, j, (j - 1) % n)
    i1 = (i0 + 1) % n
    y0, y1 = f[rows, i0], f[rows, i1]
    h = np.broadcast_to(np.asarray(h, dtype=float).reshape(-1), (f.shape[0],))
    d0, d1 = df[rows, i0] * h, df[rows, i1] * h
    # H'(s) = a s^2 + b s + c
    a = 6.0 * (y0 - y1) + 3.0 * (d0 + d1)
    b = -6.0 * (y0 - y1) - 4.0 * d0 - 2.0 * d1
    c = d0
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(b * b - 4.0 * a * c, 0.0))
        # the root where H' falls through zero (a maximum): stable quadratic formula
        qq = -0.5 * (b + np.copysign(disc, b))
        r1, r2 = qq / a, c / qq
    best = f[rows, j]
    for r in (r1, r2):
        ok = np.isfinite(r) & (r > 0) & (r < 1)
        rr = np.where(ok, r, 0.0)
        val = hermite_value(rr, y0, y1, d0, d1)
        best = np.where(ok, np.maximum(best, val), best)
    return best


def hermite_root(y0, y1, d0, d1, iterations=3):
    """Root s in [0, 1] of the cubic Hermite with values y0, y1 and end slopes d0, d1 (per unit s).

    For intervals where y0 and y1 have opposite signs: start at the secant root, then
    Newton steps on the cubic, clipped to [0, 1].
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        gap = y0 - y1
        s = np.where(gap != 0, y0 / np.where(gap != 0, gap, 1.0), 0.5)
        s = np.clip(s, 0.0, 1.0)
        for _ in range(iterations):
            h = hermite_value(s, y0, y1, d0, d1)
            dh = hermite_slope(s, y0, y1, d0, d1)
            s = np.clip(s - np.where(dh != 0, h / np.where(dh != 0, dh, 1.0), 0.0), 0.0, 1.0)
    return s


def hermite_value(s, y0, y1, d0, d1):
    """The cubic Hermite with end values y0, y1 and end slopes d0, d1 (per unit s) at s."""
    s2 = s * s
    s3 = s2 * s
    return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * d0
            + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * d1)


# Lagrange antiderivatives on the stencil s = -1, 0, 1, 2 (interval [0, 1] in the middle):
# int_0^x L_k(s) ds, as polynomial coefficients in x (highest power first)
_CENTRED = np.array([
    [-1 / 24, 1 / 6, -1 / 6, 0.0, 0.0],         # L_-1 = -s (s - 1)(s - 2)/6
    [1 / 8, -1 / 3, -1 / 4, 1.0, 0.0],          # L_0  = (s + 1)(s - 1)(s - 2)/2
    [-1 / 8, 1 / 6, 1 / 2, 0.0, 0.0],           # L_1  = -(s + 1) s (s - 2)/2
    [1 / 24, 0.0, -1 / 12, 0.0, 0.0],           # L_2  = (s + 1) s (s - 1)/6
])


def _antiderivative_weights(x, shift):
    """int_0^x of the cubic through the 4 nodes at s = shift - 1 ... shift + 2, weights (4, ...)."""
    # the stencil shifted by `shift` nodes: int_0^x L_k(s - shift) ds = A_k(x - shift) - A_k(-shift)
    z, z0 = x - shift, -shift
    out = []
    for c in _CENTRED:
        a = ((c[0] * z + c[1]) * z + c[2]) * z + c[3]
        a0 = ((c[0] * z0 + c[1]) * z0 + c[2]) * z0 + c[3]
        out.append(a * z - a0 * z0)
    return np.stack(out)


#: weights of the four stencil nodes for a whole interval, for stencil shifts -1, 0, +1
_WHOLE = np.stack([_antiderivative_weights(np.float64(1.0), np.float64(s)) for s in (-1.0, 0.0, 1.0)])


def cell_integrals(g, h, a, b, wrap, last=None):
    """int_a^b (in units of the interval) of the local cubic of g over each interval, (N, m).

    The cubic through the four nearest nodes, two on each side. On rows that ``wrap`` (a
    turn, or a window of whole turns, whose closed arrays start and end at the same phase)
    the stencil wraps around, and on whole intervals the sum is the trapezoidal rule; on the
    other rows it is one-sided at the ends and the sum carries the Gregory end terms. A
    sub-range ending anywhere inside an interval (a forward piece) is integrated to O(h^4)
    for smooth g.

    g : closed node samples (N, m + 1); h : (N, m); a, b : (N, m) in [0, 1], a <= b;
    wrap : bool or (N,) bool; last : (N,) index of each row's last node (default m).
    """
    n_rows, m = h.shape
    last = np.full(n_rows, m) if last is None else np.asarray(last)
    wrap = np.broadcast_to(np.asarray(wrap, dtype=bool), (n_rows,))
    if m >= 4 and np.all(last == m) and (wrap.all() or not wrap.any()):
        return _cell_integrals_uniform(g, h, a, b, bool(wrap[0]))
    i = np.arange(m)[None, :]
    rows = np.arange(n_rows)[:, None]
    lc = last[:, None]
    # interval i uses nodes i-1 .. i+2: modulo the row's turn(s) when it wraps, else moved
    # inside [0, last]
    start = np.where(wrap[:, None], i - 1, np.clip(i - 1, 0, np.maximum(lc - 3, 0)))
    shift = np.clip(start - (i - 1), -1, 1)  # 0 centred, +1 at the start, -1 at the end
    stencil = [g[rows, np.where(wrap[:, None], (start + k) % np.maximum(lc, 1), np.minimum(start + k, m))]
               for k in range(4)]
    whole = _WHOLE[shift + 1]  # (N, m, 4)
    out = sum(stencil[k] * whole[..., k] for k in range(4))
    part = (a > 0) | (b < 1)
    if part.any():
        r, c = np.nonzero(part)
        sh = shift[r, c].astype(float)
        w = _antiderivative_weights(b[r, c], sh) - _antiderivative_weights(a[r, c], sh)
        out[r, c] = sum(stencil[k][r, c] * w[k] for k in range(4))
    return out * h


def _cell_integrals_uniform(g, h, a, b, wrap):
    """``cell_integrals`` when every row has all m intervals and wraps (or none does)."""
    m = h.shape[1]
    w = _WHOLE[1]  # the centred stencil's weights (-1/24, 13/24, 13/24, -1/24)
    if wrap:
        gp = np.concatenate([g[:, m - 1:m], g[:, :m], g[:, 0:2]], axis=1)  # nodes -1 .. m + 1 (mod m)
        out = w[0] * gp[:, 0:m] + w[1] * gp[:, 1:m + 1] + w[2] * gp[:, 2:m + 2] + w[3] * gp[:, 3:m + 3]
        stencil = lambda r, c, k: gp[r, c + k]
        shift = None
    else:
        out = np.empty(h.shape)
        out[:, 1:m - 1] = (w[0] * g[:, 0:m - 2] + w[1] * g[:, 1:m - 1] + w[2] * g[:, 2:m]
                           + w[3] * g[:, 3:m + 1])
        out[:, 0] = g[:, 0:4] @ _WHOLE[2]            # one-sided: nodes 0..3
        out[:, m - 1] = g[:, m - 3:m + 1] @ _WHOLE[0]  # nodes m-3..m
        start = lambda c: np.clip(c - 1, 0, m - 3)
        stencil = lambda r, c, k: g[r, start(c) + k]
        shift = lambda c: np.clip(c - 1, 0, m - 3) - (c - 1)
    part = (a > 0) | (b < 1)
    if part.any():
        r, c = np.nonzero(part)
        sh = np.zeros(r.size) if shift is None else shift(c).astype(float)
        wts = _antiderivative_weights(b[r, c], sh) - _antiderivative_weights(a[r, c], sh)
        out[r, c] = sum(stencil(r, c, k) * wts[k] for k in range(4))
    return out * h


_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)


def _partial_energy(curve, v, dv, t, d, h, r, c, lo, hi):
    """Drag energy int F y' dt over [lo, hi] of the intervals (r, c) (flat), by Gauss points.

    y'(s) is the cubic Hermite of the interval (nodes and slopes), dt/du the derivative of
    the Hermite of t(u): the part of an interval next to a root of y', where F y' has its
    double zero, is integrated to the accuracy of that Hermite (a local cubic of F y' over
    four nodes would not be: the pieces cut at a window's end can be tiny).
    """
    n_rows = v.shape[0]
    if r.size == 0:
        return np.zeros(0)
    hh = h[r, c]
    v0, v1, d0, d1 = v[r, c], v[r, c + 1], dv[r, c] * hh, dv[r, c + 1] * hh
    t0, t1, e0, e1 = t[r, c], t[r, c + 1], d[r, c] * hh, d[r, c + 1] * hh
    s = lo[:, None] + (hi - lo)[:, None] * 0.5 * (1.0 + _GAUSS_X[None, :])  # (k, 4)
    vs = hermite_value(s, v0[:, None], v1[:, None], d0[:, None], d1[:, None])
    ts = hermite_slope(s, t0[:, None], t1[:, None], e0[:, None], e1[:, None])  # dt/ds
    # the curve of each row: a (rows, slots) layout for a batch of curves
    if curve.n_curves > 1:
        slot = np.zeros(r.size, dtype=int)
        order = np.argsort(r, kind="stable")
        rs = r[order]
        first = np.searchsorted(rs, rs)
        slot[order] = np.arange(r.size) - first
        width = int(slot.max()) + 1
        grid = np.zeros((n_rows, width, _GAUSS_X.size))
        grid[r, slot] = vs
        force = curve(grid)[r, slot]
    else:
        force = curve(vs)
    return 0.5 * (hi - lo) * np.sum(_GAUSS_W[None, :] * force * vs * ts, axis=1)


def forward_power(v, dv, g, t, d, h, energy_error, periodic, last=None, curve=None):
    """P_md [W] (paper Eq. 7) from node samples over a turn or a window; and the piece count.

    Parameters
    ----------
    v, dv : (N, m + 1)
        Hull speed y' [m/s] and dy'/du [m/s] at the nodes (closed arrays for a turn).
    g : (N, m + 1)
        The drag power density F y' dt/du [W s] at the nodes (>= 0, smooth across y' = 0
        where it has a double zero).
    t, d : (N, m + 1)
        Node times [s] and the time density dt/du [s].
    h : (N, m)
        Phase length of each interval [rad].
    energy_error : (N, m)
        Kink error of each interval's rule (drag-table nodes crossed at y' > 0).
    periodic : bool
        One turn with wrap-around (a forward interval across the period boundary is one
        interval), else the window with pieces cut at its ends (docs/model.md).
    last : (N,), for a window
        Index of the window's last node (rows are padded with zero-length intervals).
    curve : DragCurve, optional
        F_id: the parts of intervals next to a root are then integrated by Gauss points on
        the Hermite of y' (``_partial_energy``), else by the local cubic of g.

    The forward pieces are those of ``metrics.forward_pieces``: the spans where y' > 0
    between its sign changes, located per interval as the cubic Hermite root of y'. Each
    piece's drag energy is the integral of the local cubic of g over each of its whole
    intervals (``cell_integrals``) and over the forward part of an interval with a root,
    its duration follows from the node times and, at a root, from the cubic Hermite of t(u). The plain mean of their ratios is
    ``metrics.power_forward``.
    """
    n_rows, n = h.shape
    pos = v > 0
    p0, p1 = pos[:, :-1], pos[:, 1:]
    cross = p0 != p1
    duration = np.where(p0 & p1, t[:, 1:] - t[:, :-1], 0.0)
    dur, s = _positive_time(v, dv, t, d, h, cross)
    duration[cross] = dur
    # the forward part [lo, hi] of each interval (in units of the interval)
    root = np.zeros(h.shape)
    root[cross] = s
    lo = np.where(cross & ~p0, root, np.where(p0, 0.0, 1.0))
    hi = np.maximum(np.where(cross & p0, root, np.where(p0 | p1, 1.0, 0.0)), lo)
    part = cross & (hi > lo)
    energy = cell_integrals(g, h, np.where(part, 0.0, lo), np.where(part, 0.0, hi), periodic, last)
    energy = energy - np.where(p0 | p1, energy_error, 0.0)
    if curve is not None:
        # intervals with a root and their neighbours (whose local cubics would reach over
        # the root, where F y' is only C2): Gauss points on the Hermite of y'
        near = cross.copy()
        if periodic:
            near |= np.roll(cross, 1, axis=1) | np.roll(cross, -1, axis=1)
        else:
            near[:, 1:] |= cross[:, :-1]
            near[:, :-1] |= cross[:, 1:]
        near &= (hi > lo) & (h > 0)
        r, c = np.nonzero(near)
        energy[r, c] = (_partial_energy(curve, v, dv, t, d, h, r, c, lo[r, c], hi[r, c])
                        - np.where((p0 | p1)[r, c], energy_error[r, c], 0.0))
    else:
        energy[part] = cell_integrals(g, h, lo, hi, periodic, last)[part]

    # piece labels: a piece starts where y' turns positive (and, in a window, at t_a)
    starts = cross & p1
    if not periodic:
        starts = starts.copy()
        starts[:, 0] |= p0[:, 0]
    label = np.cumsum(starts, axis=1) - 1  # the piece an interval's positive part belongs to
    count = label[:, -1] + 1
    if periodic:
        # intervals before the first start belong to the last piece (wrap-around); a turn
        # that never changes sign is one piece if it is forward, none otherwise
        label = np.where(label < 0, count[:, None] - 1, label)
        whole = (count == 0) & pos[:, 0]
        label = np.where(whole[:, None], 0, label)
        count = np.where(whole, 1, count)
    has = (p0 | p1) & (label >= 0)
    width = int(max(count.max(initial=0), 1))
    flat = (np.arange(n_rows)[:, None] * width + np.clip(label, 0, None))[has]
    e_piece = np.bincount(flat, weights=energy[has], minlength=n_rows * width).reshape(n_rows, width)
    t_piece = np.bincount(flat, weights=duration[has], minlength=n_rows * width).reshape(n_rows, width)
    # a piece of no duration (a root on a node, or at the window's edge) is no piece
    real = (t_piece > 0) & (np.arange(width)[None, :] < count[:, None])
    out = np.empty(n_rows)
    for i in range(n_rows):
        keep = real[i]
        out[i] = metrics.power_forward(e_piece[i, keep], t_piece[i, keep])
    return out, real.sum(axis=1)


def hermite_slope(s, y0, y1, d0, d1):
    """Derivative (per unit s) of the cubic Hermite of ``hermite_root`` at s."""
    s2 = s * s
    return (6 * s2 - 6 * s) * (y0 - y1) + (3 * s2 - 4 * s + 1) * d0 + (3 * s2 - 2 * s) * d1


def _bernoulli2(x):
    return x * x - x + 1.0 / 6.0


def _bernoulli3(x):
    return x * (x - 0.5) * (x - 1.0)


def _bernoulli4(x):
    return x * x * (x - 1.0) ** 2 - 1.0 / 30.0


def hermite_curvature(s, y0, y1, d0, d1):
    """Second derivative (per unit s squared) of the cubic Hermite of ``hermite_root`` at s."""
    return (12 * s - 6) * (y0 - y1) + (6 * s - 4) * d0 + (6 * s - 2) * d1


def kink_jumps(curve):
    """Jumps of F', F'' and F''' across the drag table's nodes, each (n_curves, K).

    The PCHIP interpolant is a cubic Hermite on each interval of the table, C1 at its nodes
    (F'' and F''' jump there); outside the table the v|v| extension F_end (v/v_end)^2 also
    breaks F' at the ends. Exact, from the nodes' values and slopes.
    """
    x = curve.velocity
    f = np.broadcast_to(curve.force, (curve.n_curves, x.size))
    d = np.broadcast_to(curve._slope, f.shape)  # F' at the nodes: the PCHIP node slopes
    h = np.diff(x)
    secant = np.diff(f, axis=1) / h
    d0, d1 = d[:, :-1], d[:, 1:]
    # F'' at the left and right end of each interval, F''' on it
    curv_left = 2.0 * (3.0 * secant - 2.0 * d0 - d1) / h
    curv_right = 2.0 * (-3.0 * secant + d0 + 2.0 * d1) / h
    third = 6.0 * (d0 + d1 - 2.0 * secant) / h**2
    # the extension beyond each end: F' = 2 F_end v/v_end^2, F'' = 2 F_end/v_end^2, F''' = 0
    lo, hi = f[:, :1], f[:, -1:]
    slope_out = (2.0 * lo / x[0], 2.0 * hi / x[-1])
    curv_out = (2.0 * lo / x[0] ** 2, 2.0 * hi / x[-1] ** 2)
    zero = np.zeros_like(lo)
    jump1 = d - np.concatenate([slope_out[0], d[:, 1:]], axis=1)
    jump1[:, -1:] = slope_out[1] - d[:, -1:]
    jump2 = np.concatenate([curv_left, curv_out[1]], axis=1) - np.concatenate([curv_out[0], curv_right], axis=1)
    jump3 = np.concatenate([third, zero], axis=1) - np.concatenate([zero, third], axis=1)
    return jump1, jump2, jump3


class Crossings:
    """Where closed node samples v(u) (N, m + 1) cross the levels (K,), interval by interval.

    Sparse: one entry per crossing (row, interval, level index, Hermite fraction s in the
    interval, dv/du there); several levels may be crossed in one interval.
    """

    def __init__(self, v, dv, h, levels):
        self.shape = h.shape
        v0, v1 = v[:, :-1], v[:, 1:]
        lo = np.searchsorted(levels, np.minimum(v0, v1), side="right")
        hi = np.searchsorted(levels, np.maximum(v0, v1), side="left")
        count = hi - lo
        r, i = np.nonzero(count > 0)
        c = count[r, i]
        group = np.repeat(np.arange(r.size), c)
        offset = np.arange(group.size) - np.repeat(np.cumsum(c) - c, c)
        self.row, self.interval = r[group], i[group]
        self.level = lo[r, i][group] + offset
        rr, ii = self.row, self.interval
        hh = h[rr, ii]
        y0, y1 = v0[rr, ii], v1[rr, ii]
        d0, d1 = dv[rr, ii] * hh, dv[rr, ii + 1] * hh
        x = levels[self.level]
        self.s = hermite_root(y0 - x, y1 - x, d0, d1)
        safe = np.where(hh > 0, hh, 1.0)
        self.slope = hermite_slope(self.s, y0, y1, d0, d1) / safe
        self.curvature = hermite_curvature(self.s, y0, y1, d0, d1) / safe**2
        self.h = hh

    def at(self, a):
        """Closed node samples a (N, m + 1) interpolated (linearly) at the crossings."""
        rr, ii = self.row, self.interval
        return a[rr, ii] + self.s * (a[rr, ii + 1] - a[rr, ii])

    def per_interval(self, values):
        """Sum of per-crossing values in each interval, (N, m)."""
        n_rows, m = self.shape
        flat = self.row * m + self.interval
        return np.bincount(flat, weights=values, minlength=n_rows * m).reshape(n_rows, m)

    def kink_error(self, a, jump1, jump2, jump3=None):
        """Trapezoid-rule error of int G(v(u)) a(u) du from G's kinks at the levels, per interval.

        The rule on uniform nodes is exact to high order for smooth integrands; where v(u)
        crosses a node of the drag table, G', G'' or G''' jumps. A jump J_k of the k-th
        derivative of the integrand at fractional position s of an interval adds
        (-1)^k h^(k+1)/(k+1)! B_(k+1)(s) J_k to the rule (the periodic Peano kernels of the
        rule; B_k the Bernoulli polynomials). Along u, with sigma = sign(v'), the jumps are
        J1 = [G'] |v'|, J2 = [G''] v'|v'| + sigma [G'] v'', J3 = [G'''] |v'|^3 +
        3 sigma [G''] v' v'' (times a; the terms in a' and v''' are left out). The third
        order matters when the table's nodes are closer than the velocity change between
        phase nodes: over a PCHIP piece F''' ~ F''/(node spacing).

        a : closed node samples (N, m + 1) of the smooth factor
        jump1, jump2, jump3 : (N or 1, K) jumps of G', G'', G''' at the levels (jump3
        optional)
        Returns (N, m): subtract from each interval's trapezoid.
        """
        if self.row.size == 0:
            return np.zeros(self.shape)
        rows = self.row if jump1.shape[0] > 1 else np.zeros_like(self.row)
        j1 = jump1[rows, self.level]
        j2 = jump2[rows, self.level]
        s, h, g, g2 = self.s, self.h, self.slope, self.curvature
        sign = np.sign(g)
        k1 = j1 * np.abs(g)
        k2 = j2 * g * np.abs(g) + sign * j1 * g2
        e = h**3 / 6.0 * _bernoulli3(s) * k2 - h**2 / 2.0 * _bernoulli2(s) * k1
        if jump3 is not None:
            k3 = jump3[rows, self.level] * np.abs(g) ** 3 + 3.0 * sign * j2 * g * g2
            e = e - h**4 / 24.0 * _bernoulli4(s) * k3
        return self.per_interval(e * self.at(a))


def _positive_time(x, dx, t, d, h, cross):
    """Time with x > 0 in the intervals ``cross`` (a mask of sign changes), flat.

    The root is the cubic Hermite root of x (dx = dx/du at the nodes), its time the cubic
    Hermite of t(u) with the time density d = dt/du.
    """
    r, i = np.nonzero(cross)
    hh = h[r, i]
    x0, x1 = x[r, i], x[r, i + 1]
    s = hermite_root(x0, x1, dx[r, i] * hh, dx[r, i + 1] * hh)
    t0, t1 = t[r, i], t[r, i + 1]
    t_s = hermite_value(s, t0, t1, d[r, i] * hh, d[r, i + 1] * hh)
    return np.where(x0 > 0, t_s - t0, t1 - t_s), s


def positive_fraction(x, dx, t, d, h):
    """Share of the time where x > 0, from closed node samples (N, m + 1) (see ``_positive_time``)."""
    p = x > 0
    p0, p1 = p[:, :-1], p[:, 1:]
    cross = p0 != p1
    dur = np.where(p0 & p1, t[:, 1:] - t[:, :-1], 0.0)
    dur[cross] = _positive_time(x, dx, t, d, h, cross)[0]
    return np.sum(dur, axis=1) / (t[:, -1] - t[:, 0])
