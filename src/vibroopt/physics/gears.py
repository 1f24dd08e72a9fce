"""Kinematics of two identical unilobe elliptical gears, each turning about a focus.

docs/model.md; the gear law is that of Kowalczyk & Urbanek (2003), cited by
Muscia (2016, section 3.2). The driving gear turns at theta_m, the driven gear (the crank
shaft) at theta_v. One driving turn is one crank turn; e = 0 is a circular drive.
"""
from __future__ import annotations

from ._xp import NUMPY


def gear_k(eccentricity):
    """Ratio k = (1 - e)/(1 + e): the slowest crank-speed ratio (the fastest is 1/k)."""
    return (1.0 - eccentricity) / (1.0 + eccentricity)


def crank_angle_of_half(theta_m, s, c, eccentricity, xp=NUMPY):
    """``crank_angle`` from s = sin(theta_m/2) and c = cos(theta_m/2) (computed once for many eccentricities)."""
    k = (1.0 - eccentricity) / (1.0 + eccentricity)
    return theta_m + 2.0 * xp.arctan2((k - 1.0) * s * c, c * c + k * s * s)


def crank_half_angle(s, c, eccentricity, xp=NUMPY):
    """sin and cos of theta_v/2 from s = sin(theta_m/2) and c = cos(theta_m/2), no trigonometry.

    The gear law is tan(theta_v/2) = k tan(theta_m/2): e^(i theta_v/2) = (c + i k s)/|c + i k s|
    exactly (for the continuous theta_v of ``crank_angle``, whatever the turn).
    """
    k = (1.0 - eccentricity) / (1.0 + eccentricity)
    norm = 1.0 / xp.sqrt(c * c + k * k * s * s)
    return k * s * norm, c * norm


def crank_sincos(s, c, eccentricity):
    """cos theta_v and sin theta_v from s = sin(theta_m/2) and c = cos(theta_m/2), no trigonometry:
    the double angles of ``crank_half_angle``, (c^2 - k^2 s^2, 2 k s c)/(c^2 + k^2 s^2)."""
    k = (1.0 - eccentricity) / (1.0 + eccentricity)
    ks = k * s
    inv = 1.0 / (c * c + ks * ks)
    return (c - ks) * (c + ks) * inv, 2.0 * ks * c * inv


def gear_ratio_of_cos(cos_m, eccentricity):
    """``gear_ratio`` from cos theta_m."""
    e = eccentricity
    return (1.0 - e * e) / (1.0 + e * e + 2.0 * e * cos_m)


def _gear_ratio_derivative_of_sincos(cos_m, sin_m, eccentricity):
    """``gear_ratio_derivative`` from cos theta_m and sin theta_m."""
    e = eccentricity
    den = 1.0 + e * e + 2.0 * e * cos_m
    return 2.0 * e * (1.0 - e * e) * sin_m / (den * den)


def crank_angle(theta_m, eccentricity, xp=NUMPY):
    """Driven-gear angle theta_v(theta_m) [rad], continuous, theta_v(0) = 0.

    Parameters
    ----------
    theta_m : array_like
        Driving-gear angle [rad].
    eccentricity : array_like
        Gear eccentricity e, 0 <= e < 1 [-].
    """
    half = 0.5 * theta_m
    return crank_angle_of_half(theta_m, xp.sin(half), xp.cos(half), eccentricity, xp)


def gear_ratio(theta_m, eccentricity, xp=NUMPY):
    """Speed ratio rho = d theta_v / d theta_m [-], between k and 1/k.

    rho = (1 - e^2) / (1 + e^2 + 2 e cos theta_m); slowest at theta_m = 0, fastest at pi.
    """
    return gear_ratio_of_cos(xp.cos(theta_m), eccentricity)


def gear_ratio_derivative(theta_m, eccentricity, xp=NUMPY):
    """d rho / d theta_m [1/rad] = 2 e (1 - e^2) sin theta_m / (1 + e^2 + 2 e cos theta_m)^2."""
    return _gear_ratio_derivative_of_sincos(xp.cos(theta_m), xp.sin(theta_m), eccentricity)


def crank_kinematics(theta_m, omega_m, alpha_m, eccentricity, gear_phase, xp=NUMPY):
    """Crank angle, speed and acceleration from the driving-gear motion.

    Parameters
    ----------
    theta_m, omega_m, alpha_m : array_like
        Driving-gear angle [rad], speed [rad/s] and acceleration [rad/s^2].
    eccentricity : array_like
        Gear eccentricity e [-].
    gear_phase : array_like
        psi [rad]: the crank angle at theta_m = 0.

    Returns
    -------
    theta, theta_dot, theta_ddot : crank angle [rad], speed [rad/s], acceleration [rad/s^2],
        with theta = theta_v + psi, theta_dot = rho omega_m,
        theta_ddot = rho alpha_m + rho' omega_m^2.
    """
    half = 0.5 * theta_m
    return crank_kinematics_of_half(theta_m, xp.sin(half), xp.cos(half), omega_m, alpha_m, eccentricity,
                                    gear_phase, xp)


def crank_kinematics_of_half(theta_m, s, c, omega_m, alpha_m, eccentricity, gear_phase, xp=NUMPY):
    """``crank_kinematics`` from s = sin(theta_m/2) and c = cos(theta_m/2) (``crank_half_angle`` gives
    them without trigonometry along a chain of gear laws)."""
    # the double angles: one sine and one cosine serve the angle, the ratio and its derivative
    cos_m, sin_m = (c - s) * (c + s), 2.0 * s * c
    rho = gear_ratio_of_cos(cos_m, eccentricity)
    drho = _gear_ratio_derivative_of_sincos(cos_m, sin_m, eccentricity)
    theta = crank_angle_of_half(theta_m, s, c, eccentricity, xp) + gear_phase
    return theta, rho * omega_m, rho * alpha_m + drho * omega_m * omega_m
