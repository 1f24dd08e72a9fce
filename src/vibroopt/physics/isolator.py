"""The drive on vibration isolators: hull and device as two bodies joined by a linear mount.

Derived from Lagrange's equations in ``docs/isolator.md``. The device (the frame carrying
the rotors, mass m_D, with the two rotating masses 2m) moves at y_D, the hull at y_H; the
mount (stiffness k, damping c) carries k x + c x' with the stroke x = y_D - y_H:

    d/dt[M_D y_D' + q] = -k x - c x',     M_H y_H'' = k x + c x' - F_id(y_H'),

M_D = m_D + 2 m, M_H = m_A - m_D + a_m m_tot (the added mass on the hull only, in kg as in
the rigid model), q the rotors' momentum relative to the device (``motion.relative_momentum``).
M_D + M_H is the rigid model's M_h, so k -> infinity is the rigid model exactly.
"""
from __future__ import annotations

from ._xp import NUMPY
from .motion import hull_inertia


def device_inertia(rotor_mass, device_mass):
    """M_D = m_D + 2 m [kg]: the device frame and both rotating masses."""
    return device_mass + 2.0 * rotor_mass


def isolated_hull_inertia(rotor_mass, vessel_mass, device_mass, added_mass_coeff=0.0):
    """M_H = (1 + a_m) m_tot - M_D [kg]: the hull alone with the whole added mass a_m m_tot."""
    return hull_inertia(rotor_mass, vessel_mass, added_mass_coeff) - device_inertia(rotor_mass, device_mass)


def reduced_mass(device_inertia_kg, hull_inertia_kg):
    """mu = M_D M_H / (M_D + M_H) [kg]: the inertia of the stroke's free oscillation."""
    return device_inertia_kg * hull_inertia_kg / (device_inertia_kg + hull_inertia_kg)


def natural_frequency(stiffness, reduced_mass_kg, xp=NUMPY):
    """omega_n = sqrt(k/mu) [rad/s]: the undamped mount mode of the free two-body system."""
    return xp.sqrt(stiffness / reduced_mass_kg)


def damping_ratio(stiffness, damping, reduced_mass_kg, xp=NUMPY):
    """zeta = c / (2 sqrt(k mu)) [-] of the mount mode."""
    return damping / (2.0 * xp.sqrt(stiffness * reduced_mass_kg))


def frequency_ratio(drive_speed, natural_frequency_rad_s):
    """r = omega_m / omega_n [-]: drive over mount frequency (r -> 0 is rigid, r > sqrt 2 isolates)."""
    return drive_speed / natural_frequency_rad_s


def device_velocity(device_momentum, relative, device_inertia_kg):
    """y_D' = (p_D - q)/M_D [m/s], p_D = M_D y_D' + q the device's total momentum."""
    return (device_momentum - relative) / device_inertia_kg


def mount_force(stiffness, damping, stroke, stroke_rate):
    """k x + c x' [N]: the force of the mount on the hull (on the device it is the opposite)."""
    return stiffness * stroke + damping * stroke_rate


def mount_dissipation(damping, stroke_rate):
    """c x'^2 [W]: the power the mount's damper dissipates."""
    return damping * stroke_rate * stroke_rate


def spring_energy(stiffness, stroke):
    """k x^2 / 2 [J]."""
    return 0.5 * stiffness * stroke * stroke


def device_acceleration(mount_force_n, relative_rate, device_inertia_kg):
    """y_D'' = -(k x + c x' + dq/dt)/M_D [m/s^2]."""
    return -(mount_force_n + relative_rate) / device_inertia_kg


def isolated_hull_acceleration(mount_force_n, drag_force, hull_inertia_kg):
    """y_H'' = (k x + c x' - F_id)/M_H [m/s^2]."""
    return (mount_force_n - drag_force) / hull_inertia_kg


def stroke_receptance(stiffness, damping, reduced_mass_kg, omega):
    """x / f = 1 / (k - mu omega^2 + i omega c) [m/N] at angular frequency omega [rad/s].

    The stroke's equation, from the two bodies' (docs/isolator.md):
    mu x'' + c x' + k x = -(M_H/(M_D + M_H)) dq/dt + (M_D/(M_D + M_H)) F_id.
    """
    return 1.0 / (stiffness - reduced_mass_kg * omega * omega + 1j * omega * damping)


def bearing_load_on_device(theta, theta_dot, theta_ddot, device_accel, part_mass, radius, xp=NUMPY):
    """m_p |a| [N]: a reduced mass on a crank at angle theta on the accelerating device.

    The absolute acceleration of the mass is the device's y_D'' plus the crank's, along
    y: r (theta'' cos theta - theta'^2 sin theta), across: -r (theta'' sin theta +
    theta'^2 cos theta). With y_D'' = 0 this is ``loads.bearing_load`` (paper Fig. 18).
    """
    return bearing_load_on_device_of_sincos(xp.cos(theta), xp.sin(theta), theta_dot, theta_ddot, device_accel,
                                            part_mass, radius, xp)


def bearing_load_on_device_of_sincos(cos_theta, sin_theta, theta_dot, theta_ddot, device_accel, part_mass, radius,
                                     xp=NUMPY):
    """``bearing_load_on_device`` from cos theta and sin theta [N] (no trigonometry: the second
    crank's by angle addition from the first's).

    Parameters
    ----------
    cos_theta, sin_theta : array_like
        Cosine and sine of the crank angle theta [-].
    theta_dot, theta_ddot : array_like
        Crank angular speed theta' [rad/s] and acceleration theta'' [rad/s^2].
    device_accel : array_like
        The device's acceleration y_D'' [m/s^2].
    part_mass : array_like
        Reduced mass m_p on the crank pin [kg].
    radius : array_like
        Crank radius r [m].
    """
    ay = device_accel + radius * (theta_ddot * cos_theta - theta_dot * theta_dot * sin_theta)
    ax = radius * (theta_ddot * sin_theta + theta_dot * theta_dot * cos_theta)
    return part_mass * xp.sqrt(ay * ay + ax * ax)
