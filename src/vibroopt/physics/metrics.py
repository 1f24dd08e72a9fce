"""Performance metrics of docs/model.md (paper Eqs. 5-9), and their names.

The simulators integrate; these functions turn their integrals into the named figures,
so that both simulators report the same formulas under the same names.
"""
from __future__ import annotations

import numpy as np

STEADY = "steady_"

#: metrics of one state (the window, or with the ``steady_`` prefix the periodic state)
STATE_METRICS = (
    "speed_mean_m_s",
    "power_mean_kW",
    "power_input_mean_kW",
    "power_forward_kW",
    "eta_paper",
    "eta_effective",
)

#: metrics of the steady periodic state only (machine loads and ranges)
STEADY_ONLY_METRICS = (
    "hull_accel_peak_m_s2",
    "hull_speed_min_m_s",
    "hull_speed_max_m_s",
    "time_outside_data_frac",
    "crank_speed_peak_rpm",
    "motor_torque_peak_Nm",
    "bearing_load_peak_N",
    "bearing_load_mean_N",
    "bearing_load_equivalent_N",
    "bearing_static_safety",
    "bearing_life_L10h",
)

#: every metric, in the order tables carry them
METRIC_NAMES = (
    ("distance_m",)
    + STATE_METRICS
    + tuple(STEADY + name for name in STATE_METRICS)
    + STEADY_ONLY_METRICS
)

RPM = 60.0 / (2.0 * np.pi)  # (rad/s) -> rpm


def forward_pieces(roots, start_positive, t_a, t_b, periodic=False):
    """The sub-intervals of [t_a, t_b] where y' > 0 (paper Eq. 7's [t_ai, t_bi]).

    Parameters
    ----------
    roots : sequence of float
        Sorted times in (t_a, t_b) where y' changes sign.
    start_positive : bool
        Whether y' > 0 just after t_a.
    periodic : bool
        [t_a, t_b] is one period: a forward interval that crosses the period boundary is
        one interval (docs/model.md); otherwise pieces are cut at the window's ends and
        each cut piece counts as one interval (Eq. 7 applied literally).

    Returns
    -------
    list of pieces, each a list of (start, end) spans (two spans for a wrapped piece).
    """
    edges = [t_a, *roots, t_b]
    spans = [(edges[i], edges[i + 1]) for i in range(len(edges) - 1)]
    forward = spans[0::2] if start_positive else spans[1::2]
    pieces = [[s] for s in forward]
    if periodic and len(pieces) > 1 and start_positive and forward[-1][1] == t_b:
        pieces = [pieces[-1] + pieces[0]] + pieces[1:-1]
    return pieces


def power_forward(piece_energy, piece_duration):
    """P_md [W] (paper Eq. 7): the plain mean over the forward pieces of their mean power.

    ``piece_energy`` [J] is the integral of P_d = F_id y' over each piece, ``piece_duration``
    [s] its length; pieces of zero length are left out. With no forward piece the hull
    never moves ahead and P_md = 0.
    """
    e = np.asarray(piece_energy, dtype=float)
    d = np.asarray(piece_duration, dtype=float)
    keep = d > 0  # a piece of zero length (a touching root) carries no power
    if not keep.any():
        return 0.0
    return float(np.mean(e[keep] / d[keep]))


def eta_paper(power_forward_w, power_mean_w):
    """eta = P_md / P_mav [-] (paper Eq. 5). Not an efficiency: it can exceed 1."""
    return power_forward_w / power_mean_w


def eta_effective(drag_at_mean_speed, speed_mean, power_mean_w):
    """eta_E = F_id(y'_m) y'_m / P_mav [-]: towing power at the mean speed over power in."""
    return drag_at_mean_speed * speed_mean / power_mean_w


#: warning codes, in the order a ``warnings`` cell lists them (joined by ";")
WARNINGS = (
    "outside_drag_data",          # part of the steady period outside the drag table (extrapolated drag)
    "crank_over_limiting_speed",  # peak crank speed above the bearing's limiting speed
    "static_overload",            # s_0 < 1: peak bearing load above C_0; no rating life
    "dynamic_overload",           # equivalent load P >= C; no rating life
    "degenerate_forcing",         # steady input power below DEGENERATE_POWER of the drive's scale: etas NaN
    "window_not_steady",          # window and steady mean speeds differ by more than WINDOW_STEADY_TOL: the
                                  # window metrics and the distance are those of a run that never settles
    "beyond_validated_range",     # outside the range where the fast path is checked against the reference
                                  # (e > 0.95: refused; ramps under 10 crank turns; tables finer than 5 mm/s;
                                  # the hull's rate times the crank period above 0.03)
    "mount_ringing",              # isolator: the mount still rings at the window from a resonance passed on the
                                  # start-up ramp; the fast path's window and distance miss it (status too)
    "mount_fast_passage",         # isolator: the start-up ramp passes a forced resonance faster than the mode
                                  # settles; the fast path's quasi-static run is off (status too)
    "mount_dissipation_dominant", # isolator: the mount takes all but 1e-4 of the input power (isolated.py);
                                  # the window's P_mav is a residual of it: it and its two etas NaN
)
#: steady mean input power below which the forcing counts as cancelled (Delta -> 180 deg), as a
#: share of the drive's power scale m r^2 omega_m^3 (1.6e8 W for the paper's drive: 0.16 uW) [-]
DEGENERATE_POWER = 1e-15
#: relative gap between the window's and the steady mean speed that flags an unsettled
#: window [-]. No absolute floor: the window's powers and etas are ratios with no speed
#: scale, and near rest (drag ~ v^2 gives the hull no damping) they are off by > 1e-3 at
#: gaps of 6e-4, 4e-8 and 8e-9 m/s (docs/model.md)
WINDOW_STEADY_TOL = 0.05
#: the ratios of the input power: NaN under degenerate forcing
ETA_METRICS = ("eta_paper", "eta_effective", STEADY + "eta_paper", STEADY + "eta_effective")


def power_scale(rotor_mass, radius, speed):
    """m r^2 omega_m^3 [W]: the scale of the power the masses exchange with the drive each turn."""
    return rotor_mass * radius**2 * speed**3


def warning_flags(values, limiting_speed_rpm, dynamic_load_rating, power_scale_w=None):
    """Which warnings apply to each design, from its metrics: {code: bool array}.

    ``values`` maps metric names to arrays (the window's may be missing or NaN: then
    ``window_not_steady`` is not raised); the limits are per design or scalars [rpm], [N];
    ``power_scale_w`` is ``power_scale`` of each design [W] (None: the forcing is not judged).
    ``beyond_validated_range`` and the three ``mount_`` codes are the fast simulators' own and
    False here.
    """
    get = lambda name: np.asarray(values[name], dtype=float)
    steady_speed = get(STEADY + "speed_mean_m_s")
    window_speed = get("speed_mean_m_s") if "speed_mean_m_s" in values else np.full_like(steady_speed, np.nan)
    gap = np.abs(window_speed - steady_speed)
    with np.errstate(invalid="ignore"):
        return {
            "outside_drag_data": get("time_outside_data_frac") > 0,
            "crank_over_limiting_speed": get("crank_speed_peak_rpm") > limiting_speed_rpm,
            "static_overload": get("bearing_static_safety") < 1.0,
            "dynamic_overload": get("bearing_load_equivalent_N") >= dynamic_load_rating,
            "degenerate_forcing": (get(STEADY + "power_mean_kW") * 1e3 < DEGENERATE_POWER * power_scale_w)
            if power_scale_w is not None else np.zeros(steady_speed.shape, dtype=bool),
            "window_not_steady": gap > WINDOW_STEADY_TOL * np.abs(steady_speed),
            "beyond_validated_range": np.zeros(steady_speed.shape, dtype=bool),
            "mount_ringing": np.zeros(steady_speed.shape, dtype=bool),
            "mount_fast_passage": np.zeros(steady_speed.shape, dtype=bool),
            "mount_dissipation_dominant": np.zeros(steady_speed.shape, dtype=bool),
        }


def warning_text(flags):
    """The ``warnings`` cell of each design: its codes in ``WARNINGS`` order, joined by ";"."""
    codes = [c for c in WARNINGS if c in flags]
    on = np.atleast_2d(np.stack([np.asarray(flags[c], dtype=bool) for c in codes], axis=-1))
    # one text per combination of codes that occurs (a few), not per design
    key = on.astype(np.int64) @ (np.int64(1) << np.arange(len(codes), dtype=np.int64))
    combos, which = np.unique(key, return_inverse=True)
    text = np.array([";".join(c for k, c in enumerate(codes) if combo >> k & 1) for combo in combos.tolist()],
                    dtype=object)
    return text[which.reshape(-1)]


def warning_counts(cells):
    """{code: number of designs} over ``warnings`` cells, in ``WARNINGS`` order (codes met only)."""
    found = [c for cell in cells for c in str(cell).split(";") if c]
    return {c: found.count(c) for c in WARNINGS if c in found}
