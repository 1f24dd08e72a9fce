"""Hydrodynamic drag curves F_id(v): tables, interpolation, extension, transforms.

See docs/model.md. A drag curve is a table of F_id [N] against hull velocity v [m/s] that
passes through F(0) = 0, has the sign of v and increases strictly. It is interpolated by a
monotone C1 cubic (PCHIP, Fritsch & Carlson 1980, the end-point rule of scipy's
``PchipInterpolator``) and extended beyond the table as F proportional to v|v|, matched at
the end point. A ``DragCurve`` holds one curve or a batch of N curves on a shared grid
(force of shape (N, K)): the vectorised simulator evaluates N designs at once and the
reference integrator one row of the same object, so both see the same numbers.

The transforms are the paper's recipes of section 3.1 (F_id2 ... F_id7).
"""
from __future__ import annotations

from bisect import bisect_right

import numpy as np

from ._xp import NUMPY

COLUMNS = ("velocity_m_s", "force_N")


class DragTableError(ValueError):
    """A drag table that is not a valid drag curve; the message is one line."""


def _pchip_slopes(x, y):
    """Node slopes of the monotone PCHIP interpolant, for y of shape (N, K)."""
    h = np.diff(x)
    delta = np.diff(y, axis=-1) / h
    d = np.zeros_like(y)
    if x.size == 2:
        d[:] = delta[..., :1]
        return d
    h0, h1 = h[:-1], h[1:]
    w1 = 2.0 * h1 + h0
    w2 = h1 + 2.0 * h0
    d0, d1 = delta[..., :-1], delta[..., 1:]
    same = (np.sign(d0) * np.sign(d1)) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        harm = (w1 + w2) / (w1 / d0 + w2 / d1)
    d[..., 1:-1] = np.where(same, harm, 0.0)
    d[..., 0] = _pchip_edge(h[0], h[1], delta[..., 0], delta[..., 1])
    d[..., -1] = _pchip_edge(h[-1], h[-2], delta[..., -1], delta[..., -2])
    return d


def _pchip_edge(h0, h1, m0, m1):
    d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    d = np.where(np.sign(d) != np.sign(m0), 0.0, d)
    d = np.where((np.sign(m0) != np.sign(m1)) & (np.abs(d) > 3.0 * np.abs(m0)), 3.0 * m0, d)
    return d


def _hermite(s, h, y0, y1, d0, d1):
    """Cubic Hermite on one interval at local coordinate s in [0, 1] (arrays or floats)."""
    s2 = s * s
    s3 = s2 * s
    return ((2.0 * s3 - 3.0 * s2 + 1.0) * y0 + (s3 - 2.0 * s2 + s) * h * d0
            + (-2.0 * s3 + 3.0 * s2) * y1 + (s3 - s2) * h * d1)


def _hermite_slope(s, h, y0, y1, d0, d1):
    s2 = s * s
    return ((6.0 * s2 - 6.0 * s) * (y0 - y1) / h + (3.0 * s2 - 4.0 * s + 1.0) * d0
            + (3.0 * s2 - 2.0 * s) * d1)


def validate_drag_table(velocity, force, where="drag table"):
    """Check that a table is a drag curve; raise ``DragTableError`` naming the row.

    Rows are numbered from 1 in the order given. Rules: finite numbers, at least 3 rows,
    velocities strictly increasing, v = 0 present with F = 0, F of the sign of v,
    F strictly increasing, and both branches (v < 0 and v > 0) present.
    """
    v = np.asarray(velocity, dtype=float)
    f = np.asarray(force, dtype=float)
    if v.ndim != 1 or f.shape != v.shape:
        raise DragTableError(f"{where}: velocity and force must be two columns of equal length")
    if v.size < 3:
        raise DragTableError(f"{where}: needs at least 3 rows (a backward point, 0 and a forward point), got {v.size}")
    for name, arr in (("velocity_m_s", v), ("force_N", f)):
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise DragTableError(f"{where}: row {bad[0] + 1}: {name} is not a finite number")
    step = np.flatnonzero(np.diff(v) <= 0)
    if step.size:
        i = step[0] + 1
        raise DragTableError(f"{where}: row {i + 1}: velocity_m_s {v[i]:g} does not increase (previous {v[i - 1]:g})")
    zero = np.flatnonzero(v == 0.0)
    if zero.size == 0:
        raise DragTableError(f"{where}: no row with velocity_m_s = 0 (the curve must pass through F(0) = 0)")
    if f[zero[0]] != 0.0:
        raise DragTableError(f"{where}: row {zero[0] + 1}: force_N at velocity 0 must be 0, got {f[zero[0]]:g}")
    if v[0] >= 0.0 or v[-1] <= 0.0:
        raise DragTableError(f"{where}: needs both a backward (v < 0) and a forward (v > 0) branch")
    sign = np.flatnonzero((np.sign(f) != np.sign(v)))
    if sign.size:
        i = sign[0]
        raise DragTableError(f"{where}: row {i + 1}: force_N {f[i]:g} at velocity {v[i]:g} must have the sign of the velocity (drag opposes motion)")
    mono = np.flatnonzero(np.diff(f) <= 0)
    if mono.size:
        i = mono[0] + 1
        raise DragTableError(f"{where}: row {i + 1}: force_N {f[i]:g} does not increase with velocity (previous {f[i - 1]:g})")
    return v, f


class DragCurve:
    """One drag curve, or N curves on a shared velocity grid.

    Parameters
    ----------
    velocity : array_like, shape (K,)
        Grid [m/s], strictly increasing, containing 0.
    force : array_like, shape (K,) or (N, K)
        F_id at the grid points [N].
    source : str
        Where the numbers come from (carried into results).
    validate : bool
        Check every row with ``validate_drag_table`` (default). Code that builds curves
        from already-valid ones may skip it.
    """

    def __init__(self, velocity, force, source="", validate=True):
        v = np.asarray(velocity, dtype=float)
        f = np.atleast_2d(np.asarray(force, dtype=float))
        if f.shape[-1] != v.size:
            raise DragTableError(f"{source or 'drag table'}: force has {f.shape[-1]} columns for {v.size} velocities")
        if validate:
            for i, row in enumerate(f):
                where = source or "drag table"
                if f.shape[0] > 1:
                    where = f"{where} (curve {i})"
                validate_drag_table(v, row, where)
        self.velocity = v
        self.force = f
        self.source = source
        self._slope = _pchip_slopes(v, f)
        self._h = np.diff(v)

    # construction -------------------------------------------------------------------
    @classmethod
    def from_points(cls, velocity, force, source="inline points"):
        return cls(velocity, force, source=source)

    @classmethod
    def from_csv(cls, path, source=None):
        """Read a drag table CSV (``vibroopt.iotools.read_drag_table``)."""
        from ..iotools import read_drag_table

        return read_drag_table(path, source)

    @classmethod
    def stack(cls, curves):
        """Batch single curves that share a grid into one (N, K) curve."""
        grid = curves[0].velocity
        for c in curves[1:]:
            if c.velocity.shape != grid.shape or not np.array_equal(c.velocity, grid):
                raise DragTableError("curves on different velocity grids cannot be stacked; resample them first")
        return cls(grid, np.vstack([c.force for c in curves]),
                   source="; ".join(dict.fromkeys(c.source for c in curves)), validate=False)

    def to_csv(self, path, header=""):
        """Write one curve as a drag table CSV (``vibroopt.iotools.write_drag_table``)."""
        from ..iotools import write_drag_table

        write_drag_table(self, path, header)

    # access --------------------------------------------------------------------------
    @property
    def n_curves(self):
        return self.force.shape[0]

    @property
    def velocity_range(self):
        return float(self.velocity[0]), float(self.velocity[-1])

    def row(self, i):
        """Curve i of a batch, as a single curve."""
        return self._rows_of(slice(i, i + 1) if isinstance(i, (int, np.integer)) else i)

    def take(self, index):
        """Rows ``index`` (an integer array) of the batch, as a batch."""
        return self._rows_of(np.asarray(index))

    def _rows_of(self, index):
        # the node slopes sliced, not recomputed: each curve's own (``_pchip_slopes`` is row-wise)
        out = DragCurve.__new__(DragCurve)
        out.velocity, out.source, out._h = self.velocity, self.source, self._h
        out.force = np.atleast_2d(self.force[index])
        out._slope = np.atleast_2d(self._slope[index])
        return out

    # evaluation ----------------------------------------------------------------------
    def _locate(self, v):
        x = self.velocity
        idx = np.minimum(np.maximum(np.searchsorted(x, v, side="right") - 1, 0), x.size - 2)
        s = (v - x[idx]) / self._h[idx]
        return idx, s

    def _rows(self, v):
        """v as an array, checked against the batch: shape (N, ...), or any shape for one curve."""
        v = np.asarray(v, dtype=float)
        n = self.n_curves
        if n > 1 and (v.ndim == 0 or v.shape[0] != n):
            raise ValueError(f"velocity array must have the batch size {n} as its first axis, got shape {v.shape}")
        return v

    def _nodes(self, v, idx):
        """F and F' at the nodes idx and idx + 1 of each v's own curve (flat takes, no 2-D fancy index)."""
        n, k = self.force.shape
        if n == 1:
            f, d = self.force[0], self._slope[0]
            at = idx
        else:
            f, d = self.force.ravel(), self._slope.ravel()
            at = idx + (k * np.arange(n)).reshape((n,) + (1,) * (v.ndim - 1))
        return f, d, at

    def __call__(self, v):
        """F_id(v) [N]. For a batch, v has shape (N, ...): row i of v uses curve i."""
        v = self._rows(v)
        idx, s = self._locate(v)
        f, d, at = self._nodes(v, idx)
        out = _hermite(s, self._h[idx], f.take(at), f.take(at + 1), d.take(at), d.take(at + 1))
        return self._extend(v, out, f, at, lambda end, x_end: end * (v / x_end) ** 2)

    def slope(self, v):
        """dF_id/dv [N s/m], same broadcasting as the call."""
        v = self._rows(v)
        idx, s = self._locate(v)
        f, d, at = self._nodes(v, idx)
        out = _hermite_slope(s, self._h[idx], f.take(at), f.take(at + 1), d.take(at), d.take(at + 1))
        return self._extend(v, out, f, at, lambda end, x_end: 2.0 * end * v / x_end**2)

    def value_and_slope(self, v):
        """(F_id(v), dF_id/dv) in one call: one search and one set of node values."""
        v = self._rows(v)
        idx, s = self._locate(v)
        f, d, at = self._nodes(v, idx)
        h = self._h[idx]
        nodes = (f.take(at), f.take(at + 1), d.take(at), d.take(at + 1))
        value = self._extend(v, _hermite(s, h, *nodes), f, at, lambda end, x_end: end * (v / x_end) ** 2)
        slope = self._extend(v, _hermite_slope(s, h, *nodes), f, at, lambda end, x_end: 2.0 * end * v / x_end**2)
        return value, slope

    def _extend(self, v, out, f, at, outside):
        """Beyond the table: ``outside(F at the end node, end velocity)``, the v|v| extension."""
        lo, hi = self.velocity[0], self.velocity[-1]
        below, above = v < lo, v > hi
        if below.any():
            first = at - self._index_in_row(at)  # each row's node 0 in the flat table
            out = np.where(below, outside(f.take(first), lo), out)
        if above.any():
            last = at - self._index_in_row(at) + self.velocity.size - 1
            out = np.where(above, outside(f.take(last), hi), out)
        return out

    def _index_in_row(self, at):
        return at % self.velocity.size if self.n_curves > 1 else at

    def scalar_function(self, i=0):
        """F_id of curve i as a function of one float: the reference integrator's drag.

        Same interpolant (same nodes, slopes and Hermite formula), evaluated with bisect
        and float arithmetic for speed.
        """
        x = self.velocity.tolist()
        y = self.force[i].tolist()
        dd = self._slope[i].tolist()
        h = self._h.tolist()
        lo, hi, flo, fhi = x[0], x[-1], y[0], y[-1]
        last = len(x) - 2

        def drag(v):
            if v < lo:
                return flo * (v / lo) ** 2
            if v > hi:
                return fhi * (v / hi) ** 2
            j = min(bisect_right(x, v) - 1, last)
            return _hermite((v - x[j]) / h[j], h[j], y[j], y[j + 1], dd[j], dd[j + 1])

        return drag

    def outside(self, v):
        """True where v lies outside the tabulated velocity range."""
        return (np.asarray(v) < self.velocity[0]) | (np.asarray(v) > self.velocity[-1])

    def __repr__(self):
        lo, hi = self.velocity_range
        return f"DragCurve({self.n_curves} curve(s), {self.velocity.size} points, {lo:g}..{hi:g} m/s, source={self.source!r})"


# transforms (paper section 3.1) -------------------------------------------------------

def resample(curve, velocity):
    """The same curve(s) tabulated on another grid (which must contain 0)."""
    v = np.asarray(velocity, dtype=float)
    f = curve(np.broadcast_to(v, (curve.n_curves, v.size)) if curve.n_curves > 1 else v)
    f = np.where(v == 0.0, 0.0, f)
    return DragCurve(v, f, source=curve.source, validate=False)


def scale_branches(curve, forward=1.0, backward=1.0, source=None):
    """Forward (v > 0) and backward (v < 0) branches multiplied by factors > 0.

    ``forward`` and ``backward`` are scalars or arrays of shape (N,), one factor per curve
    of a batch (a single curve is broadcast to N curves).
    """
    fw = np.asarray(forward, dtype=float).reshape(-1, 1)
    bw = np.asarray(backward, dtype=float).reshape(-1, 1)
    f = np.where(curve.velocity < 0, curve.force * bw, curve.force * fw)
    if source is None:
        source = curve.source if fw.size == bw.size == 1 and fw[0, 0] == bw[0, 0] == 1.0 else (
            f"{curve.source} scaled" if fw.size > 1 or bw.size > 1
            else f"{curve.source} x{fw[0, 0]:g} forward x{bw[0, 0]:g} backward")
    return DragCurve(curve.velocity, f, source=source, validate=False)


def scale_backward(curve, factor, source=None):
    """Backward branch (v < 0) multiplied by a constant factor > 0 (the paper's F_id2)."""
    if source is None and np.size(factor) == 1:
        source = f"{curve.source} x{float(np.ravel(factor)[0]):g} backward"
    return scale_branches(curve, backward=factor, source=source)


def scale_backward_by(curve, multiplier, source=None):
    """Backward branch multiplied at each grid point by multiplier(|v|) > 0 (the paper's F_id3).

    ``multiplier`` is a function of speed |v| [m/s]; the result is tabulated on the
    curve's own grid and interpolated like any table.
    """
    v = curve.velocity
    m = np.where(v < 0, np.asarray(multiplier(np.abs(v)), dtype=float), 1.0)
    return DragCurve(v, curve.force * m, source=source or f"{curve.source} x m(|v|) backward")


def mix(forward, backward, source=None):
    """Forward branch (v >= 0) of one curve with the backward branch (v < 0) of another.

    The paper's "mixed" curves F_id4, F_id6, F_id7. The grid is the union of the two
    branches' own points.
    """
    if forward.n_curves != 1 or backward.n_curves != 1:
        raise ValueError("mix takes single curves")
    vb = backward.velocity[backward.velocity < 0]
    vf = forward.velocity[forward.velocity >= 0]
    v = np.concatenate([vb, vf])
    f = np.concatenate([backward.force[0, backward.velocity < 0], forward.force[0, forward.velocity >= 0]])
    return DragCurve(v, f, source=source or f"forward {forward.source}; backward {backward.source}")


def correct_backward(curve, numerator, denominator, source=None):
    """Backward branch multiplied, at each |v|, by numerator(|v|)/denominator(|v|).

    The paper's F_id5: the CFD backward branch corrected by the ratio of two forward
    curves (semi-empirical over CFD). ``numerator`` and ``denominator`` are curves whose
    forward branches are used.
    """
    v = curve.velocity
    speed = np.abs(v[v < 0])
    ratio = numerator(speed) / denominator(speed)
    f = curve.force.copy()
    f[:, v < 0] *= ratio
    return DragCurve(v, f, source=source or f"{curve.source} backward x ({numerator.source})/({denominator.source})")


def bluff_body_drag(velocity, area, drag_coefficient, density=1025.0, xp=NUMPY):
    """Quadratic drag 1/2 rho C_D A v|v| [N] of a bluff body (e.g. an immersed transom).

    Parameters
    ----------
    velocity : array_like [m/s]
    area : float, frontal area [m^2]
    drag_coefficient : float, C_D [-]
    density : float, water density [kg/m^3], sea water by default
    """
    return 0.5 * density * drag_coefficient * area * velocity * xp.abs(velocity)




# parametric backward branches (vectorised over N designs) -----------------------------
#
# The search varies the backward (stern-first) branch of the drag curve while keeping a
# forward branch from a table. Every function below is vectorised over N designs and
# returns arrays (or a DragCurve) of N rows on ONE shared velocity grid, so that the
# vectorised simulator sees a single (N, K) table. The physical cap keeps the optimiser
# from asking for more drag than a bluff body of the hull's immersed section can make.


def backward_grid(curve, step=0.25, extra_speeds=()):
    """A shared velocity grid for parametric backward branches [m/s].

    The forward points of ``curve`` (v >= 0) as they are, and on the backward side the
    curve's own backward range refined to ``step`` plus ``-extra_speeds`` (e.g. the
    multiplier knots), so that the knots are grid points.
    """
    v = curve.velocity
    lo = float(v[0])
    n = max(int(np.ceil(-lo / step - 1e-9)), 1)
    back = np.concatenate([np.linspace(lo, 0.0, n + 1), v[v < 0],
                           -np.asarray(extra_speeds, dtype=float)])
    back = back[(back < 0) & (back >= lo)]
    grid = np.unique(np.concatenate([np.round(back, 12), v[v >= 0], [0.0]]))
    return grid


def mirrored_forward(curve, velocity):
    """Forces [N] of the forward branch of ``curve`` mirrored onto v < 0: F(v) = -F(|v|).

    ``velocity`` is a grid containing 0; the result has shape (curve.n_curves, K), the
    forward branch (v >= 0) evaluated as it is.
    """
    v = np.asarray(velocity, dtype=float)
    speed = np.abs(v)
    batch = np.broadcast_to(speed, (curve.n_curves, v.size)) if curve.n_curves > 1 else speed
    f = np.atleast_2d(curve(batch))
    return np.where(v < 0, -f, np.where(v == 0, 0.0, f))


def knot_multiplier(speed, knot_speeds, multipliers):
    """Multiplier m(|v|) through knots: linear between them, constant beyond the ends.

    Parameters
    ----------
    speed : array (K,), |v| [m/s]
    knot_speeds : array (J,), strictly increasing [m/s]
    multipliers : array (N, J) (or (J,)), the multiplier at each knot [-]

    Returns an (N, K) array.
    """
    s = np.asarray(speed, dtype=float)
    xk = np.asarray(knot_speeds, dtype=float)
    m = np.atleast_2d(np.asarray(multipliers, dtype=float))
    if m.shape[-1] != xk.size:
        raise ValueError(f"{m.shape[-1]} multipliers for {xk.size} knot speeds")
    if xk.size == 1:
        return np.broadcast_to(m, (m.shape[0], s.size)).copy()
    j = np.clip(np.searchsorted(xk, s, side="right") - 1, 0, xk.size - 2)
    w = np.clip((s - xk[j]) / (xk[j + 1] - xk[j]), 0.0, 1.0)
    return m[:, j] * (1.0 - w) + m[:, j + 1] * w


def cap_backward(force, velocity, cap_force):
    """Backward forces limited in magnitude by ``cap_force`` (>= 0) [N].

    ``force`` (N, K) on ``velocity`` (K,); ``cap_force`` broadcasts against ``force``
    (e.g. ``bluff_body_drag`` magnitudes on the grid, (K,)). Returns (capped force,
    boolean (N, K) mask of the points where the cap was active). The forward branch is
    left as it is.
    """
    f = np.atleast_2d(np.asarray(force, dtype=float))
    v = np.asarray(velocity, dtype=float)
    cap = np.broadcast_to(np.abs(np.asarray(cap_force, dtype=float)), f.shape)
    active = (v < 0) & (-f > cap)
    return np.where(active, -cap, f), active


def strictly_increasing_backward(force, velocity, rel_step=1e-9):
    """The smallest strictly increasing backward branch above the given one in magnitude.

    A multiplier that falls with |v| can make |F| fall with |v| too (more drag at low
    backward speed than at a higher one), which is no drag curve. Walking from v = 0
    outwards, each |F| is raised to at least the previous one times (1 + rel_step): a
    running maximum, so a valid branch is returned unchanged. ``force`` (N, K).
    """
    f = np.atleast_2d(np.asarray(force, dtype=float)).copy()
    v = np.asarray(velocity, dtype=float)
    back = np.flatnonzero(v < 0)[::-1]  # from the point nearest 0 outwards
    prev = np.zeros(f.shape[0])
    for k in back:
        mag = np.maximum(-f[:, k], prev * (1.0 + rel_step) + (prev == 0) * 1e-12)
        f[:, k] = -mag
        prev = mag
    return f


def backward_multiplier_branch(forward_curve, velocity, multipliers, knot_speeds=None,
                               cap_force=None, mirror=True, source=None):
    """N drag curves: the forward branch of a table, a parametric backward branch.

    backward F(v) = m(|v|) B(v), v < 0, with B the mirrored forward branch
    (``mirror=True``, B(v) = -F_fwd(|v|)) or the table's own backward branch, and m

    - a constant per design (``knot_speeds=None``, ``multipliers`` of shape (N,)), the
      paper's F_id2 idea, or
    - piecewise linear in |v| through knots (``multipliers`` (N, J) at ``knot_speeds``
      (J,)), the paper's F_id3/F_id7 idea when m falls with |v|.

    Then, if ``cap_force`` is given (magnitudes on the grid, (K,) or (N, K)), |F| is
    limited to it (``cap_backward``), and finally made strictly increasing
    (``strictly_increasing_backward``), so every row is a valid drag curve through 0.

    Returns (DragCurve of N rows on ``velocity``, (N, K) mask where the cap was active).
    """
    v = np.asarray(velocity, dtype=float)
    if mirror:
        base = mirrored_forward(forward_curve, v)
    else:
        base = np.atleast_2d(resample(forward_curve, v).force)
    m = np.asarray(multipliers, dtype=float)
    if knot_speeds is None:
        mult = np.broadcast_to(m.reshape(-1, 1), (m.size, v.size))
    else:
        mult = knot_multiplier(np.abs(v), knot_speeds, m)
    f = np.where(v < 0, mult * base, base)
    if cap_force is not None:
        f, active = cap_backward(f, v, cap_force)
    else:
        active = np.zeros(f.shape, dtype=bool)
    f = strictly_increasing_backward(f, v)
    f[:, v == 0] = 0.0
    what = "mirrored forward" if mirror else "table backward"
    src = source or f"forward {forward_curve.source}; backward: parametric multiplier x {what}"
    return DragCurve(v, f, source=src, validate=False), active


__all__ = [
    "COLUMNS", "DragCurve", "DragTableError", "validate_drag_table", "resample",
    "scale_branches", "scale_backward", "scale_backward_by", "mix", "correct_backward", "bluff_body_drag",
    "backward_grid", "mirrored_forward", "knot_multiplier", "cap_backward", "strictly_increasing_backward",
    "backward_multiplier_branch",
]
