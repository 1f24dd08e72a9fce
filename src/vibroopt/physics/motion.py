"""Equation of motion of the hull (paper Eq. 1) in momentum form.

See docs/model.md. With q the momentum of the rotating masses relative to the hull and p the
total momentum, Eq. 1 becomes dp/dt = -F_id(y'), y' = (p - q)/M_h, which needs no crank
acceleration and is far better conditioned than Eq. 1 itself. M_h = (1 + a_m) m_tot: an
added mass a_m augments the hull's own momentum only, not that of the rotating masses.
"""
from __future__ import annotations

from ._xp import NUMPY


def total_mass(rotor_mass, vessel_mass):
    """m_tot = 2 m + m_A [kg] (paper Eq. 4); m is ONE of the two rotating masses."""
    return 2.0 * rotor_mass + vessel_mass


def hull_inertia(rotor_mass, vessel_mass, added_mass_coeff=0.0):
    """M_h = (1 + a_m) m_tot [kg]: the inertia multiplying y' in the total momentum."""
    return (1.0 + added_mass_coeff) * total_mass(rotor_mass, vessel_mass)


def _rotor_mid_angle(theta, phase_delta, xp):
    """theta + Delta/2 and 2 cos(Delta/2): the sums below as one sine or cosine (sum to product)."""
    return theta + 0.5 * phase_delta, 2.0 * xp.cos(0.5 * phase_delta)


def rotor_cos_sum(theta, phase_delta, xp=NUMPY):
    """cos theta + cos(theta + Delta) = 2 cos(Delta/2) cos(theta + Delta/2) [-].

    Parameters
    ----------
    theta : array_like
        Crank angle [rad].
    phase_delta : array_like
        Phase Delta of the second rotating mass [rad].
    """
    mid, amplitude = _rotor_mid_angle(theta, phase_delta, xp)
    return amplitude * xp.cos(mid)


def rotor_sin_sum(theta, phase_delta, xp=NUMPY):
    """sin theta + sin(theta + Delta) = 2 cos(Delta/2) sin(theta + Delta/2) [-] (see ``rotor_cos_sum``)."""
    mid, amplitude = _rotor_mid_angle(theta, phase_delta, xp)
    return amplitude * xp.sin(mid)


def rotor_shift(gear_phase, phase_delta, xp=NUMPY):
    """cos and sin of psi + Delta/2 and 2 cos(Delta/2): a design's part of ``rotor_sums_of_crank``."""
    shift = gear_phase + 0.5 * phase_delta
    return xp.cos(shift), xp.sin(shift), 2.0 * xp.cos(0.5 * phase_delta)


def rotor_sums_of_crank(cos_v, sin_v, cos_shift, sin_shift, amplitude):
    """``rotor_cos_sum`` and ``rotor_sin_sum`` at theta = theta_v + psi from cos theta_v and sin theta_v [-].

    Angle addition: theta + Delta/2 = theta_v + (psi + Delta/2), whose cosine, sine and
    amplitude are ``rotor_shift``'s (computed once a design, no trigonometry a node).
    """
    return (amplitude * (cos_v * cos_shift - sin_v * sin_shift),
            amplitude * (sin_v * cos_shift + cos_v * sin_shift))


def relative_momentum(theta, theta_dot, rotor_mass, radius, phase_delta, xp=NUMPY):
    """q = m r theta' [cos theta + cos(theta + Delta)] [kg m/s]."""
    return relative_momentum_of_sums(rotor_cos_sum(theta, phase_delta, xp), theta_dot, rotor_mass, radius)


def relative_momentum_of_sums(cos_sum, theta_dot, rotor_mass, radius):
    """``relative_momentum`` from cos theta + cos(theta + Delta) [kg m/s]."""
    return rotor_mass * radius * theta_dot * cos_sum


def relative_momentum_rate(theta, theta_dot, theta_ddot, rotor_mass, radius, phase_delta, xp=NUMPY):
    """dq/dt [N]: the bracket of paper Eq. 1 times m r."""
    mid, amplitude = _rotor_mid_angle(theta, phase_delta, xp)
    c = amplitude * xp.cos(mid)
    s = amplitude * xp.sin(mid)
    return relative_momentum_rate_of_sums(c, s, theta_dot, theta_ddot, rotor_mass, radius)


def relative_momentum_rate_of_sums(cos_sum, sin_sum, theta_dot, theta_ddot, rotor_mass, radius):
    """``relative_momentum_rate`` from cos theta + cos(theta + Delta) and sin theta + sin(theta + Delta) [N]."""
    return rotor_mass * radius * (theta_ddot * cos_sum - theta_dot * theta_dot * sin_sum)


def slider_offset(theta, rotor_mass, radius, phase_delta, xp=NUMPY):
    """m r [sin theta + sin(theta + Delta)] [kg m]: the integral of q over time."""
    return rotor_mass * radius * rotor_sin_sum(theta, phase_delta, xp)


def hull_velocity(momentum, relative, inertia):
    """y' = (p - q)/M_h [m/s]."""
    return (momentum - relative) / inertia


def hull_acceleration(drag_force, relative_rate, inertia):
    """y'' = -(F_id + dq/dt)/M_h [m/s^2]: paper Eq. 1 solved for y''."""
    return -(drag_force + relative_rate) / inertia


def hull_displacement(momentum_integral, theta, theta0, rotor_mass, radius, phase_delta, inertia, xp=NUMPY):
    """Exact distance identity: y(t) = [int_0^t p dt - (s(t) - s(0))]/M_h [m], y(0) = 0.

    s is ``slider_offset``; ``momentum_integral`` is int_0^t p dt [kg m].
    """
    s = slider_offset(theta, rotor_mass, radius, phase_delta, xp)
    s0 = slider_offset(theta0, rotor_mass, radius, phase_delta, xp)
    return (momentum_integral - (s - s0)) / inertia
