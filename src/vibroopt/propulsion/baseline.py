"""The twin-screw propeller baseline: at each speed the best B-series screw for the thrust.

Per propeller T = R / (n (1 - t)) at V_A = V (1 - w); for each pitch ratio the advance
ratio J meets K_T / J^2 = T / (rho D^2 V_A^2), and the pitch ratio of highest eta_0 is
kept. eta_D = eta_0 eta_H eta_R and P_D = R V / eta_D (all propellers). The diameter is
bounded by the draught. Cavitation (blade area by Keller's criterion) is not checked:
the blade area ratio is an input.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import bseries
from .interaction import (hull_efficiency, relative_rotative_twin, thrust_deduction_twin,
                          wake_fraction_twin)

# Diameter rule: D = 0.7 T. Twin-screw ships are usually given D ~ 0.6-0.75 T so that
# the tips clear the keel line and stay immersed (e.g. MAN Energy Solutions, "Basic
# principles of ship propulsion", 2011); 0.7 T is our stated choice within that band.
DIAMETER_TO_DRAUGHT = 0.7
PITCH_RATIOS = np.linspace(bseries.PITCH_RATIO_RANGE[0], bseries.PITCH_RATIO_RANGE[1], 91)

COLUMNS = ("speed_m_s", "thrust_N", "pitch_ratio", "rpm", "eta_open_water", "eta_hull",
           "eta_relative_rotative", "eta_D", "power_delivered_kW")


@dataclass(frozen=True)
class PropellerBaseline:
    """The baseline at each speed: the table columns (``COLUMNS``) plus ``valid``, and the
    installation (diameter [m], blades, area ratio, number of propellers) with the
    intermediate w, t and J."""

    speed_m_s: np.ndarray
    thrust_N: np.ndarray
    pitch_ratio: np.ndarray
    rpm: np.ndarray
    eta_open_water: np.ndarray
    eta_hull: np.ndarray
    eta_relative_rotative: np.ndarray
    eta_D: np.ndarray
    power_delivered_kW: np.ndarray
    valid: np.ndarray
    diameter_m: float = 0.0
    blades: int = 4
    area_ratio: float = 0.55
    propellers: int = 2
    wake_fraction: np.ndarray = field(default=None, repr=False)
    thrust_deduction: np.ndarray = field(default=None, repr=False)
    advance_ratio: np.ndarray = field(default=None, repr=False)

    def table(self):
        """dict of the table's columns (``COLUMNS``, then ``valid``)."""
        return {**{c: getattr(self, c) for c in COLUMNS}, "valid": self.valid}


def advance_ratio_for_loading(loading, pitch_ratio, area_ratio, blades, j_max=1.6, iterations=44):
    """J with K_T(J) / J^2 = loading for a B-series screw [-] (NaN where none below j_max).

    K_T - loading J^2 decreases in J, so bisection on (0, j_max] finds the one root.

    Parameters
    ----------
    loading : array_like, T / (rho D^2 V_A^2) [-]
    pitch_ratio, area_ratio, blades : as ``bseries.open_water`` (broadcast with loading)
    """
    c = np.asarray(loading, dtype=float)
    bseries.check_ranges(pitch_ratio, area_ratio, blades)
    shape = np.broadcast_shapes(c.shape, np.shape(pitch_ratio))
    lo, hi = np.zeros(shape), np.full(shape, j_max)
    pd, ae, z = (np.asarray(x, dtype=float) for x in (pitch_ratio, area_ratio, blades))
    kt = bseries._j_coefficients(bseries.KT_TERMS, pd, ae, z)
    g = lambda j: bseries._cubic(kt, j) - c * j * j  # noqa: E731
    found = g(hi) < 0.0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        pos = g(mid) > 0.0
        lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
    return np.where(found, 0.5 * (lo + hi), np.nan)


def propeller_baseline(speed, resistance_N, viscous_coeff, block_coeff, prismatic_coeff,
                       lcb_percent, beam, draught, density, diameter_m=None, blades=4,
                       area_ratio=0.55, propellers=2, resistance_valid=True,
                       pitch_ratios=PITCH_RATIOS):
    """The twin-screw B-series baseline at each speed (``PropellerBaseline``).

    Parameters
    ----------
    speed : array_like, ship speed V [m/s]
    resistance_N : array_like, total resistance R at V [N]
    viscous_coeff : array_like, C_V = (1 + k) C_F + C_A at V [-] (for the wake)
    block_coeff, prismatic_coeff : float [-]; lcb_percent : float, % L, + forward
    beam, draught : float, B, T [m]; density : float [kg/m^3]
    diameter_m : float, D [m]; ``DIAMETER_TO_DRAUGHT`` x T when None
    blades, area_ratio : B-series Z and A_E/A_0
    propellers : number of screws n (2: the boat's twin installation)
    resistance_valid : bool array, the resistance method's validity at V
    pitch_ratios : the P/D grid searched [-]
    """
    v = np.asarray(speed, dtype=float)
    r = np.asarray(resistance_N, dtype=float) * np.ones_like(v)
    d = DIAMETER_TO_DRAUGHT * draught if diameter_m is None else diameter_m
    w = wake_fraction_twin(block_coeff, viscous_coeff, d, beam, draught) * np.ones_like(v)
    t = thrust_deduction_twin(block_coeff, d, beam, draught) * np.ones_like(v)
    thrust = r / (propellers * (1.0 - t))
    va = v * (1.0 - w)
    moving = (va > 0.0) & (thrust > 0.0)
    loading = np.where(moving, thrust, 1.0) / (density * d * d * np.where(moving, va, 1.0) ** 2)
    pd = np.asarray(pitch_ratios, dtype=float)[None, :]
    j = advance_ratio_for_loading(loading[:, None], pd, area_ratio, blades)
    kt, kq = bseries.open_water(np.nan_to_num(j), pd, area_ratio, blades)
    eta0 = np.where(np.isfinite(j), bseries.efficiency(j, kt, kq), -np.inf)
    best = np.argmax(eta0, axis=1)
    rows = np.arange(v.size)
    ok = moving & np.isfinite(eta0[rows, best])
    pitch = np.where(ok, pd[0, best], np.nan)
    jb = np.where(ok, j[rows, best], np.nan)
    e0 = np.where(ok, eta0[rows, best], np.nan)
    eh = hull_efficiency(t, w)
    er = relative_rotative_twin(prismatic_coeff, lcb_percent, pitch)
    ed = e0 * eh * er
    rpm = 60.0 * va / (jb * d)
    power = r * v / ed / 1000.0
    valid = ok & np.asarray(resistance_valid, dtype=bool)
    return PropellerBaseline(v, thrust, pitch, rpm, e0, eh * np.ones_like(v), er, ed, power, valid,
                             diameter_m=d, blades=blades, area_ratio=area_ratio,
                             propellers=propellers, wake_fraction=w, thrust_deduction=t,
                             advance_ratio=jb)


def propeller_at(baseline, speed):
    """(eta_D, P_D [kW], valid) at arbitrary speeds [m/s], linear between the baseline's rows.

    NaN outside the baseline's speed range (no extrapolation); ``valid`` is True where
    both neighbouring rows are valid (the resistance method in range there).
    """
    s = np.asarray(speed, dtype=float)
    ok = np.isfinite(baseline.eta_D)
    x = baseline.speed_m_s[ok]
    if x.size < 2:
        nan = np.full(s.shape, np.nan)
        return nan, nan, np.zeros(s.shape, dtype=bool)
    inside = (s >= x.min()) & (s <= x.max())
    eta = np.where(inside, np.interp(s, x, baseline.eta_D[ok]), np.nan)
    power = np.where(inside, np.interp(s, x, baseline.power_delivered_kW[ok]), np.nan)
    v_ok = baseline.valid[ok].astype(float)
    k = np.clip(np.searchsorted(x, s), 1, x.size - 1)
    between_valid = (v_ok[k - 1] > 0) & (v_ok[k] > 0)
    at_valid_node = np.isin(s, x) & (np.interp(s, x, v_ok) == 1.0)
    return eta, power, inside & (between_valid | at_valid_node)


__all__ = ["DIAMETER_TO_DRAUGHT", "PITCH_RATIOS", "COLUMNS", "PropellerBaseline",
           "advance_ratio_for_loading", "propeller_baseline", "propeller_at"]
