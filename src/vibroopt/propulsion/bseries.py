"""Wageningen B-series open-water characteristics: the Oosterveld & van Oossanen polynomials.

K_T = sum C s,t,u,v J^s (P/D)^t (A_E/A_0)^u Z^v, likewise K_Q, at Rn = 2e6.

References
----------
Oosterveld, M.W.C. and van Oossanen, P. (1975), "Further computer-analyzed data of the
Wageningen B-screw series", International Shipbuilding Progress 22(251), 251-262, table 1.
Bernitsas, M.M., Ray, D. and Kinley, P. (1981), "K_T, K_Q and efficiency curves for the
Wageningen B-series propellers", University of Michigan, Dept. of Naval Architecture and
Marine Engineering, report 237, table 1 (the same coefficients, with charts).
"""
from __future__ import annotations

import numpy as np

# Ranges of the regression (Oosterveld & van Oossanen 1975).
BLADES_RANGE = (2, 7)
AREA_RATIO_RANGE = (0.30, 1.05)
PITCH_RATIO_RANGE = (0.5, 1.4)

# Columns: C, s (J), t (P/D), u (A_E/A_0), v (Z). Cross-checked term by term between two
# independent public transcriptions of the 1975 table (xdyn's WageningenControlledForceModel,
# Sirehna, and a second Python transcription citing Bernitsas et al. 1981 tables I-II).
KT_TERMS = np.array([
    (+0.00880496, 0, 0, 0, 0), (-0.204554, 1, 0, 0, 0), (+0.166351, 0, 1, 0, 0),
    (+0.158114, 0, 2, 0, 0), (-0.147581, 2, 0, 1, 0), (-0.481497, 1, 1, 1, 0),
    (+0.415437, 0, 2, 1, 0), (+0.0144043, 0, 0, 0, 1), (-0.0530054, 2, 0, 0, 1),
    (+0.0143481, 0, 1, 0, 1), (+0.0606826, 1, 1, 0, 1), (-0.0125894, 0, 0, 1, 1),
    (+0.0109689, 1, 0, 1, 1), (-0.133698, 0, 3, 0, 0), (+0.00638407, 0, 6, 0, 0),
    (-0.00132718, 2, 6, 0, 0), (+0.168496, 3, 0, 1, 0), (-0.0507214, 0, 0, 2, 0),
    (+0.0854559, 2, 0, 2, 0), (-0.0504475, 3, 0, 2, 0), (+0.010465, 1, 6, 2, 0),
    (-0.00648272, 2, 6, 2, 0), (-0.00841728, 0, 3, 0, 1), (+0.0168424, 1, 3, 0, 1),
    (-0.00102296, 3, 3, 0, 1), (-0.0317791, 0, 3, 1, 1), (+0.018604, 1, 0, 2, 1),
    (-0.00410798, 0, 2, 2, 1), (-0.000606848, 0, 0, 0, 2), (-0.0049819, 1, 0, 0, 2),
    (+0.0025983, 2, 0, 0, 2), (-0.000560528, 3, 0, 0, 2), (-0.00163652, 1, 2, 0, 2),
    (-0.000328787, 1, 6, 0, 2), (+0.000116502, 2, 6, 0, 2), (+0.000690904, 0, 0, 1, 2),
    (+0.00421749, 0, 3, 1, 2), (+0.0000565229, 3, 6, 1, 2), (-0.00146564, 0, 3, 2, 2),
])
KQ_TERMS = np.array([
    (+0.00379368, 0, 0, 0, 0), (+0.00886523, 2, 0, 0, 0), (-0.032241, 1, 1, 0, 0),
    (+0.00344778, 0, 2, 0, 0), (-0.0408811, 0, 1, 1, 0), (-0.108009, 1, 1, 1, 0),
    (-0.0885381, 2, 1, 1, 0), (+0.188561, 0, 2, 1, 0), (-0.00370871, 1, 0, 0, 1),
    (+0.00513696, 0, 1, 0, 1), (+0.0209449, 1, 1, 0, 1), (+0.00474319, 2, 1, 0, 1),
    (-0.00723408, 2, 0, 1, 1), (+0.00438388, 1, 1, 1, 1), (-0.0269403, 0, 2, 1, 1),
    (+0.0558082, 3, 0, 1, 0), (+0.0161886, 0, 3, 1, 0), (+0.00318086, 1, 3, 1, 0),
    (+0.015896, 0, 0, 2, 0), (+0.0471729, 1, 0, 2, 0), (+0.0196283, 3, 0, 2, 0),
    (-0.0502782, 0, 1, 2, 0), (-0.030055, 3, 1, 2, 0), (+0.0417122, 2, 2, 2, 0),
    (-0.0397722, 0, 3, 2, 0), (-0.00350024, 0, 6, 2, 0), (-0.0106854, 3, 0, 0, 1),
    (+0.00110903, 3, 3, 0, 1), (-0.000313912, 0, 6, 0, 1), (+0.0035985, 3, 0, 1, 1),
    (-0.00142121, 0, 6, 1, 1), (-0.00383637, 1, 0, 2, 1), (+0.0126803, 0, 2, 2, 1),
    (-0.00318278, 2, 3, 2, 1), (+0.00334268, 0, 6, 2, 1), (-0.00183491, 1, 1, 0, 2),
    (+0.000112451, 3, 2, 0, 2), (-0.0000297228, 3, 6, 0, 2), (+0.000269551, 1, 0, 1, 2),
    (+0.00083265, 2, 0, 1, 2), (+0.00155334, 0, 2, 1, 2), (+0.000302683, 0, 6, 1, 2),
    (-0.0001843, 0, 0, 2, 2), (-0.000425399, 0, 3, 2, 2), (+0.0000869243, 3, 3, 2, 2),
    (-0.0004659, 0, 6, 2, 2), (+0.0000554194, 1, 6, 2, 2),
])


def check_ranges(pitch_ratio, area_ratio, blades):
    """Raise ValueError (one line) if P/D, A_E/A_0 or Z is outside the regression's ranges."""
    checks = (("pitch_ratio", pitch_ratio, PITCH_RATIO_RANGE),
              ("area_ratio", area_ratio, AREA_RATIO_RANGE),
              ("blades", blades, BLADES_RANGE))
    for name, value, (lo, hi) in checks:
        x = np.asarray(value, dtype=float)
        if np.any(~np.isfinite(x)) or np.any(x < lo - 1e-12) or np.any(x > hi + 1e-12):
            raise ValueError(f"B-series {name} {np.min(x):g}..{np.max(x):g} outside the "
                             f"Oosterveld & van Oossanen range [{lo:g}, {hi:g}]")


def _j_coefficients(terms, pd, ae, z):
    """The polynomial as a cubic in J: its coefficients [a_0, a_1, a_2, a_3] at these P/D,
    A_E/A_0 and Z (a root search in J then costs a cubic a step)."""
    # powers once per argument: s <= 3, t <= 6, u <= 2, v <= 2
    pp = [pd ** k for k in range(7)]
    ap = [np.ones_like(ae), ae, ae * ae]
    zp = [np.ones_like(z), z, z * z]
    a = [0.0, 0.0, 0.0, 0.0]
    for ci, si, ti, ui, vi in terms:
        a[int(si)] = a[int(si)] + ci * pp[int(ti)] * (ap[int(ui)] * zp[int(vi)])
    return a


def _cubic(a, j):
    return a[0] + j * (a[1] + j * (a[2] + j * a[3]))


def _polynomial(terms, j, pd, ae, z):
    out = _cubic(_j_coefficients(terms, pd, ae, z), j)
    return out * np.ones(np.broadcast_shapes(j.shape, pd.shape, ae.shape, z.shape))


def _coefficients(J, pitch_ratio, area_ratio, blades):
    j = np.asarray(J, dtype=float)
    pd, ae, z = (np.asarray(x, dtype=float) for x in (pitch_ratio, area_ratio, blades))
    return _polynomial(KT_TERMS, j, pd, ae, z), _polynomial(KQ_TERMS, j, pd, ae, z)


def open_water(J, pitch_ratio, area_ratio, blades):
    """Open-water thrust and torque coefficients (K_T, K_Q) of a B-series screw [-].

    K_T = T / (rho n^2 D^4), K_Q = Q / (rho n^2 D^5), Oosterveld & van Oossanen (1975)
    at Rn = 2e6; arguments broadcast together (vectorised over any of them). K_T is
    returned as the polynomial gives it, negative past the zero-thrust advance ratio.

    Parameters
    ----------
    J : array_like, advance ratio V_A / (n D) [-], >= 0
    pitch_ratio : array_like, P/D [-], 0.5 ... 1.4
    area_ratio : array_like, expanded blade area ratio A_E/A_0 [-], 0.30 ... 1.05
    blades : array_like, number of blades Z, 2 ... 7

    Raises
    ------
    ValueError : J < 0 or any parameter outside the regression's ranges (one line).
    """
    j = np.asarray(J, dtype=float)
    if np.any(j < 0.0) or np.any(~np.isfinite(j)):
        raise ValueError("B-series advance ratio J must be finite and >= 0")
    check_ranges(pitch_ratio, area_ratio, blades)
    return _coefficients(j, pitch_ratio, area_ratio, blades)


def efficiency(J, kt, kq):
    """Open-water efficiency eta_0 = J K_T / (2 pi K_Q) [-]."""
    return np.asarray(J, dtype=float) * np.asarray(kt, dtype=float) / (2.0 * np.pi * np.asarray(kq, dtype=float))


def ideal_efficiency(kt, J):
    """Ideal actuator-disc efficiency 2 / (1 + sqrt(1 + C_T)), C_T = 8 K_T / (pi J^2) [-].

    Froude's momentum theory (e.g. Carlton, "Marine Propellers and Propulsion", ch. 8):
    the upper bound of any propeller's open-water efficiency at the same thrust loading.
    """
    ct = 8.0 * np.asarray(kt, dtype=float) / (np.pi * np.asarray(J, dtype=float) ** 2)
    return 2.0 / (1.0 + np.sqrt(1.0 + ct))


__all__ = ["BLADES_RANGE", "AREA_RATIO_RANGE", "PITCH_RATIO_RANGE", "KT_TERMS", "KQ_TERMS",
           "check_ranges", "open_water", "efficiency", "ideal_efficiency"]
