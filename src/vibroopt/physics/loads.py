"""Torque, power and bearing loads of the drive (docs/model.md).

Paper Eqs. 2 and 3 and Fig. 18; bearing life by the basic rating of ISO 281 (exponent 10/3
for roller, 3 for ball bearings), the fluctuating load weighted by revolutions.
"""
from __future__ import annotations

import numpy as np

from ._xp import NUMPY
from .motion import rotor_cos_sum


def crank_torque(theta, theta_ddot, hull_accel, rotor_mass, radius, phase_delta, xp=NUMPY):
    """M_v = m r [y'' (cos theta + cos(theta + Delta)) + 2 r theta''] [N m] (paper Eq. 2)."""
    return crank_torque_of_sum(rotor_cos_sum(theta, phase_delta, xp), theta_ddot, hull_accel, rotor_mass, radius)


def crank_torque_of_sum(cos_sum, theta_ddot, hull_accel, rotor_mass, radius):
    """``crank_torque`` from the rotor sum cos theta + cos(theta + Delta) [N m].

    Parameters
    ----------
    cos_sum : array_like
        cos theta + cos(theta + Delta) [-] (``motion.rotor_cos_sum``, or by angle addition
        from cos theta and sin theta without trigonometry).
    theta_ddot : array_like
        Crank angular acceleration theta'' [rad/s^2].
    hull_accel : array_like
        Acceleration y'' of the body carrying the cranks [m/s^2].
    rotor_mass : array_like
        Rotating mass m of one rotor [kg].
    radius : array_like
        Crank radius r [m].
    """
    return rotor_mass * radius * (hull_accel * cos_sum + 2.0 * radius * theta_ddot)


def input_power(crank_torque_nm, theta_dot):
    """Exact input power M_v theta' [W] (lossless gears)."""
    return crank_torque_nm * theta_dot


def motor_torque(crank_torque_nm, gear_ratio):
    """Torque on the driving gear M_m = rho M_v [N m] (lossless gears)."""
    return gear_ratio * crank_torque_nm


def paper_power(hull_speed, hull_accel, drag_force, inertia):
    """P_av = M_h y' y'' + F_id y' [W]: paper Eq. 3 times omega_m (Eq. 9)."""
    return inertia * hull_speed * hull_accel + drag_force * hull_speed


def bearing_load(theta_dot, theta_ddot, part_mass, radius, xp=NUMPY):
    """F_r = m_p r sqrt(theta'^4 + theta''^2) [N] on one reduced mass (paper Fig. 18)."""
    return part_mass * radius * xp.sqrt(theta_dot**4 + theta_ddot * theta_ddot)


def part_mass(rotor_mass, n_split):
    """m_p = 2 m / n_p [kg]: the rotating total split into n_p equal parts."""
    return 2.0 * rotor_mass / n_split


#: ISO 281 life exponent p of the basic rating life L10 = (C/P)^p, by bearing type
LIFE_EXPONENT = {"roller": 10.0 / 3.0, "ball": 3.0}


def equivalent_dynamic_load(load, revolution_weight, exponent, axis=-1):
    """P = (int F_r^p d theta_v / int d theta_v)^(1/p) [N]: the mean of a fluctuating load.

    Parameters
    ----------
    load : array
        F_r [N] at samples over whole turns of the bearing.
    revolution_weight : array
        The crank angle each sample stands for (d theta_v, any scale): ISO 281 weights
        the load by the bearing's revolutions, not by time.
    exponent : float or array
        p: 10/3 for roller bearings, 3 for ball bearings (``LIFE_EXPONENT``).

    Notes
    -----
    ISO 281:2007's mean load for a load and speed that fluctuate,
    F_m = (sum F_i^p n_i t_i / sum n_i t_i)^(1/p) (e.g. NSK, *Rolling bearings*, "Average
    of fluctuating load"), with n_i t_i the revolutions at load F_i.
    """
    w = revolution_weight
    mean = np.sum(w * load**exponent, axis=axis, keepdims=True) / np.sum(w, axis=axis, keepdims=True)
    return np.squeeze(mean ** (1.0 / np.asarray(exponent, dtype=float)), axis=axis)


def rating_life_hours(dynamic_load_rating, equivalent, speed_rpm, exponent=10.0 / 3.0):
    """L10h = 1e6 (C/P)^p / (60 n) [h], n the mean crank speed [rpm] (ISO 281 basic rating life)."""
    return 1e6 * (dynamic_load_rating / equivalent) ** exponent / (60.0 * speed_rpm)


def bearing_life_hours(dynamic_load_rating, equivalent, speed_rpm, exponent, static_safety):
    """L10h [h] where ISO 281's rating life applies, NaN where it does not.

    The basic rating life is that of a bearing not overloaded: NaN where s_0 < 1 (peak
    load above C_0) or P >= C (``rating_life_hours`` otherwise).
    """
    with np.errstate(invalid="ignore"):
        applies = (np.asarray(static_safety) >= 1.0) & (np.asarray(equivalent) < dynamic_load_rating)
    return np.where(applies, rating_life_hours(dynamic_load_rating, equivalent, speed_rpm, exponent), np.nan)


def static_safety(static_load_rating, peak_load):
    """s_0 = C_0 / peak F_r [-]."""
    return static_load_rating / peak_load
