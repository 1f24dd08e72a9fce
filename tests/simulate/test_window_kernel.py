"""The window's compiled reconstruction (``window_kernels``) against the numpy one it replaced."""
import numpy as np

from steady_numpy import _motion

from vibroopt.physics.drag import DragCurve
from vibroopt.physics.drive import drive_motion
from vibroopt.physics.gears import crank_kinematics
from vibroopt.physics.motion import hull_velocity, relative_momentum, relative_momentum_rate, slider_offset
from vibroopt.simulate import _quadrature as quad
from vibroopt.simulate import steady
from vibroopt.simulate import window_kernels as wk
from vibroopt.simulate.design import Design
from vibroopt.simulate.steady import _NodeData, _ripple, _rows_of, _turn, _window_layout


def numpy_window_motion(curve, par, design, drive, n, p_ab, y_ab, r_ab):
    """(_Motion, mean speed): the window's reconstruction in numpy, as steady.py had it (the yardstick)."""
    nd = design.n
    t_a, t_b = design.window_start, design.window_end
    (p_a, p_b), (y_a, y_b), (r_a, r_b) = p_ab.T, y_ab.T, r_ab.T
    lay = _window_layout(par, design, drive, n)
    u_a, cells, aligned, th_a, om_a = lay["u_a"], lay["cells"], lay["aligned"], lay["th_a"], lay["om_a"]
    step = 2.0 * np.pi / n
    idx = np.arange(int(cells.max()) + 1)[None, :]
    u = u_a[:, None] + np.minimum(idx, cells[:, None]) * lay["hw"][:, None]  # rows padded with u_b
    turn = _turn(par, n, offset=u_a)
    tiled = bool(lay["tiled"].all() and np.all(cells == cells[0]))
    if tiled:
        # the usual window, whole turns in the hold: tile the turn, constant speed
        reps = int(cells[0]) // n
        tile = lambda a: np.concatenate([np.tile(a, (1, reps)), a[:, :1]], axis=1)
        node = _NodeData(*(tile(getattr(turn, f)) for f in _NodeData.FIELDS))
        theta_m = tile(turn.theta_m) + 2.0 * np.pi * (idx // n)
        dthm = tile(turn.dthm)
        om = np.broadcast_to(design.speed[:, None], u.shape)
        al = np.zeros(u.shape)
        t = t_a[:, None] + (theta_m - th_a[:, None]) / om
        t[:, 0], t[:, -1] = t_a, t_b
    else:
        # whole-turn rows take the turn's nodes (theta_m advances 2 pi a turn), the others
        # get their nodes' kinematics computed
        j = np.broadcast_to(np.minimum(idx, cells[:, None]) % n, u.shape)
        rows = np.arange(nd)[:, None]
        node = _NodeData(*(getattr(turn, f)[rows, j] for f in _NodeData.FIELDS))
        theta_m = turn.theta_m[rows, j] + 2.0 * np.pi * (np.minimum(idx, cells[:, None]) // n)
        dthm = turn.dthm[rows, j]
        other = np.flatnonzero(~aligned)
        if other.size:
            po = _rows_of(par, other, nd)
            tm = quad.drive_angle(u[other], po.e_node)
            theta_m[other] = tm
            dthm[other] = quad.drive_angle_rate(u[other], po.e_node)
            th, rho, drho = crank_kinematics(tm, 1.0, 0.0, po.e, po.psi)
            vals = (th, rho, drho, relative_momentum(th, rho, po.m, po.r, po.delta),
                    relative_momentum_rate(th, rho, drho, po.m, po.r, po.delta))
            for f, val in zip(_NodeData.FIELDS, vals):
                getattr(node, f)[other] = val
        # node times: theta_m(t) inverted by Newton steps from the window's start
        t = t_a[:, None] + (theta_m - th_a[:, None]) / om_a[:, None]
        for _ in range(8):
            t = np.clip(t, t_a[:, None], t_b[:, None])
            t[:, 0] = t_a
            t = np.where(idx >= cells[:, None], t_b[:, None], t)
            th, om, al = drive(t)
            miss = np.abs(th - theta_m) > 1e-12 * (1.0 + np.abs(theta_m))
            if not miss.any():
                break
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(miss & (om > 0), t - (th - theta_m) / om, t)

    # the ripple: periodic solutions at the window's states at t_a and t_b (the ripple
    # follows the state: with the hull still accelerating, it changes over the window),
    # interpolated linearly in time
    span = t_b - t_a
    frac = (t - t_a[:, None]) / span[:, None]
    # (window_kernels.RIPPLE_PASSES from p~ = 0 at t_a, RIPPLE_PASSES_B from t_a's at t_b)
    pt_nodes = 0.0
    pt = np.zeros_like(turn.q1)
    for p_end, t_end, weight, passes in ((p_a, t_a, 1.0 - frac, wk.RIPPLE_PASSES),
                                         (p_b, t_b, frac, wk.RIPPLE_PASSES_B)):
        om_end = drive(t_end)[1][:, None]
        q_turn = om_end * turn.q1
        for _ in range(passes):
            y = (p_end[:, None] + pt - q_turn) / par.inertia
            force = curve(y)
            pt = _ripple(force, np.sum(turn.weight * force, axis=1), turn, om_end)
        if tiled:
            pt_end = tile(pt)
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                scale = np.where(om_end > 0, om / om_end, 0.0)
            pt_end = _periodic_interp(pt, (u - u_a[:, None]) / step) * scale
        pt_nodes = pt_nodes + weight * pt_end

    p_t = quad.hermite_value(frac, p_a[:, None], p_b[:, None], (r_a * span)[:, None], (r_b * span)[:, None])
    v = hull_velocity(p_t + pt_nodes, om * node.q1, par.inertia)
    with np.errstate(divide="ignore", invalid="ignore"):
        dt_du = np.where(om > 0, dthm / om, 0.0)
    h = np.diff(u, axis=1)
    mot, _ = _motion(curve, par, node, v, om, al, t, dt_du, h, last=cells, wrap=aligned)

    # mean speed from the distance identity y = [int p dt - (s - s_0)]/M_h
    int_pt = np.sum(0.5 * (pt_nodes[:, :-1] * dt_du[:, :-1] + pt_nodes[:, 1:] * dt_du[:, 1:]) * h, axis=1)
    s_a = slider_offset(node.theta[:, 0], par.m[:, 0], par.r[:, 0], par.delta[:, 0])
    s_b = slider_offset(node.theta[np.arange(nd), cells], par.m[:, 0], par.r[:, 0], par.delta[:, 0])
    speed_mean = (y_b - y_a + int_pt - (s_b - s_a)) / (par.inertia[:, 0] * span)
    return mot, speed_mean


def _periodic_interp(f, x):
    """Linear interpolation of periodic node samples f (N, n) at fractional node indices x (N, m)."""
    n = f.shape[1]
    i0 = np.floor(x).astype(int)
    s = x - i0
    rows = np.arange(f.shape[0])[:, None]
    return (1 - s) * f[rows, i0 % n] + s * f[rows, (i0 + 1) % n]


V13 = np.linspace(-3.0, 3.0, 13)
PROFILE = dict(ramp_up=1.0, steady=1.5, ramp_down=1.0)


def whole_turns_after(t_a, turns, d):
    """t_b with theta_m(t_b) = theta_m(t_a) + 2 pi turns (Newton on the drive's angle)."""
    args = (d.speed, d.ramp_up, d.steady, d.ramp_down)
    shape = d.ramp_shape[0]
    target = drive_motion(t_a, *args, shape)[0] + 2.0 * np.pi * turns
    t = t_a + 2.0 * np.pi * turns / drive_motion(t_a, *args, shape)[1]
    for _ in range(30):
        th, om, _ = drive_motion(t, *args, shape)
        t = t - (th - target) / om
    return t


def windows(n, seed):
    """n designs whose windows are whole turns in the hold, whole turns on the start-up ramp, or neither;
    e over the validated range (every node count), tables some rows' speeds leave."""
    rng = np.random.default_rng(seed)
    speed = rng.uniform(2700, 3300, n) * np.pi / 30
    kind = np.arange(n) % 3
    shape = rng.choice(np.array(["linear", "cosine"], dtype=object))
    d = Design(vessel_mass=rng.uniform(4000, 12000, n), rotor_mass=rng.uniform(100, 600, n),
               radius=rng.uniform(0.08, 0.12, n), eccentricity=rng.uniform(0.0, 0.95, n) ** 0.5 * 0.95 ** 0.5,
               gear_phase=rng.uniform(0, 2 * np.pi, n), phase_delta=rng.uniform(0, np.pi, n), speed=speed,
               ramp_shape=np.full(n, shape, dtype=object),
               drag=DragCurve.stack([DragCurve(V13, c * V13 * np.abs(V13) + 20.0 * V13)
                                     for c in rng.uniform(200, 2000, n)]), **PROFILE)
    period = 2 * np.pi / speed
    turns = rng.integers(1, 4, n)
    t_a = np.where(kind == 0, rng.uniform(1.05, 2.3, n), rng.uniform(0.3, 0.8, n))
    t_b = np.where(kind == 0, t_a + turns * period, t_a + rng.uniform(0.01, 0.08, n))
    t_b = np.where(kind == 1, whole_turns_after(t_a, turns, d), t_b)
    # arbitrary windows also across the ramp's corner and inside the hold
    t_a = np.where((kind == 2) & (np.arange(n) % 2 == 0), t_a + 0.5, t_a)
    t_b = np.where((kind == 2) & (np.arange(n) % 2 == 0), t_b + 0.5, t_b)
    d = d.replace(window_start=t_a, window_end=t_b)
    inertia = d.hull_inertia
    p_ab = inertia[:, None] * rng.uniform(0.0, 3.0, (n, 2))
    y_ab = np.sort(rng.uniform(0.0, 5.0, (n, 2)), axis=1) * inertia[:, None]
    r_ab = inertia[:, None] * rng.uniform(-0.5, 2.0, (n, 2))
    return d, p_ab, y_ab, r_ab


def close(a, b, rtol=1e-10):
    """Per row, |a - b| within rtol of the row's largest |b| (NaN where b is NaN)."""
    scale = np.nanmax(np.abs(b), axis=1, keepdims=True) + 1e-300
    return np.all((np.abs(a - b) <= rtol * scale) | (np.isnan(a) & np.isnan(b)))


def test_compiled_reconstruction_equals_numpy():
    d, p_ab, y_ab, r_ab = windows(600, seed=12)
    nodes = steady.node_count(d.eccentricity)
    assert np.unique(nodes).size >= 5
    seen = {"tiled": 0, "ramp": 0, "other": 0, "outside": 0}
    for k in np.unique(nodes):
        sub = np.flatnonzero(nodes == k)
        dk = d.take(sub)
        par, drive = steady._params(dk), steady._Drive.of(dk)
        lay = _window_layout(par, dk, drive, int(k))
        key = 2 * lay["cells"] + lay["tiled"]
        for g in np.unique(key):
            rows = np.flatnonzero(key == g)
            pr, dr, vr = _rows_of(par, rows, dk.n), dk.take(rows), _rows_of(drive, rows, dk.n)
            ends = p_ab[sub][rows], y_ab[sub][rows], r_ab[sub][rows]
            curve = dr.drag
            got, speed = steady._window_motion(curve, pr, dr, vr, int(k), *ends)
            want, speed_want = numpy_window_motion(curve, pr, dr, vr, int(k), *ends)
            for f in ("v", "accel", "force", "power_in", "q", "t", "dt_du", "h"):
                assert close(getattr(got, f), getattr(want, f)), (k, g, f)
            np.testing.assert_allclose(speed, speed_want, rtol=1e-10, atol=1e-12)
            np.testing.assert_array_equal(got.last, want.last)
            np.testing.assert_array_equal(got.wrap, want.wrap)
            tl, al = lay["tiled"][rows], lay["aligned"][rows]
            seen["tiled"] += tl.sum()
            seen["ramp"] += (al & ~tl).sum()
            seen["other"] += (~al).sum()
            seen["outside"] += np.any(np.abs(want.v) > V13[-1], axis=1).sum()
    assert min(seen.values()) >= 50, seen
