import numpy as np
import pytest

from vibroopt.physics.motion import (relative_momentum, relative_momentum_of_sums, relative_momentum_rate,
                                     relative_momentum_rate_of_sums, rotor_cos_sum, rotor_shift, rotor_sin_sum,
                                     rotor_sums_of_crank)


@pytest.mark.parametrize("delta", [0.0, 0.7, np.pi / 2, 2.5, np.pi])
def test_rotor_sums_by_angle_addition(delta):
    # the sums at theta = theta_v + psi from cos, sin theta_v and the design's shift
    theta_v = np.linspace(-8.0, 14.0, 1001)
    psi = 1.3
    cos_sum, sin_sum = rotor_sums_of_crank(np.cos(theta_v), np.sin(theta_v), *rotor_shift(psi, delta))
    direct_cos = np.cos(theta_v + psi) + np.cos(theta_v + psi + delta)
    direct_sin = np.sin(theta_v + psi) + np.sin(theta_v + psi + delta)
    assert np.allclose(cos_sum, direct_cos, rtol=0, atol=1e-14)
    assert np.allclose(sin_sum, direct_sin, rtol=0, atol=1e-14)
    assert np.allclose(cos_sum, rotor_cos_sum(theta_v + psi, delta), rtol=0, atol=1e-14)
    assert np.allclose(sin_sum, rotor_sin_sum(theta_v + psi, delta), rtol=0, atol=1e-14)


def test_momentum_of_sums_is_the_momentum():
    theta = np.linspace(0.0, 7.0, 301)
    m, r, delta, w, a = 120.0, 0.1, 2.2, 310.0, -40.0
    c, s = rotor_cos_sum(theta, delta), rotor_sin_sum(theta, delta)
    assert np.array_equal(relative_momentum_of_sums(c, w, m, r), relative_momentum(theta, w, m, r, delta))
    assert np.array_equal(relative_momentum_rate_of_sums(c, s, w, a, m, r),
                          relative_momentum_rate(theta, w, a, m, r, delta))
    # against the direct formula: q = m r theta' (cos theta + cos(theta + Delta))
    direct = m * r * w * (np.cos(theta) + np.cos(theta + delta))
    assert np.allclose(relative_momentum_of_sums(c, w, m, r), direct, rtol=1e-13, atol=1e-12)
