import numpy as np
import pytest

from vibroopt.physics.drive import drive_motion
from vibroopt.physics.gears import (crank_angle, crank_half_angle, crank_kinematics, crank_kinematics_of_half,
                                    crank_sincos, gear_k, gear_ratio, gear_ratio_derivative)

E = [0.0, 0.1, 0.3, 0.6, 0.8, 0.95]


@pytest.mark.parametrize("e", E)
def test_ratio_is_derivative_of_crank_angle(e):
    th = np.linspace(-7.0, 13.0, 4001)
    h = 1e-6
    numeric = (crank_angle(th + h, e) - crank_angle(th - h, e)) / (2 * h)
    assert np.allclose(numeric, gear_ratio(th, e), rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("e", E)
def test_ratio_derivative(e):
    th = np.linspace(-7.0, 13.0, 4001)
    h = 1e-6
    numeric = (gear_ratio(th + h, e) - gear_ratio(th - h, e)) / (2 * h)
    assert np.allclose(numeric, gear_ratio_derivative(th, e), rtol=1e-5, atol=1e-5 * (1 + 1 / gear_k(e) ** 2))


def test_circular_gear_is_identity():
    th = np.linspace(-10, 10, 101)
    assert np.array_equal(crank_angle(th, 0.0), th)
    assert np.all(gear_ratio(th, 0.0) == 1.0)
    assert np.all(gear_ratio_derivative(th, 0.0) == 0.0)


@pytest.mark.parametrize("e", E)
def test_ratio_spans_k_to_inverse_k(e):
    th = np.linspace(0, 2 * np.pi, 100001)
    rho = gear_ratio(th, e)
    k = gear_k(e)
    assert rho.min() == pytest.approx(k, rel=1e-9)
    assert rho.max() == pytest.approx(1 / k, rel=1e-9)
    assert gear_ratio(0.0, e) == pytest.approx(k) and gear_ratio(np.pi, e) == pytest.approx(1 / k)


@pytest.mark.parametrize("e", E)
def test_driving_turn_is_crank_turn(e):
    for n in range(-3, 4):
        assert crank_angle(2 * np.pi * n, e) == pytest.approx(2 * np.pi * n, abs=1e-12)
    th = np.linspace(0, 6 * np.pi, 3001)
    assert np.all(np.diff(crank_angle(th, e)) > 0)  # continuous and increasing
    assert crank_angle(0.0, e) == 0.0
    assert crank_angle(np.pi, e) == pytest.approx(np.pi)


def test_crank_kinematics_consistent_along_a_ramp():
    e, psi = 0.5, 1.0
    t = np.linspace(0.2, 0.8, 20001)
    th_m, w_m, a_m = drive_motion(t, 300.0, 1.0, 1.0, 1.0, "cosine")
    th, w, a = crank_kinematics(th_m, w_m, a_m, e, psi)
    dt = t[1] - t[0]
    assert np.allclose(np.gradient(th, dt)[1:-1], w[1:-1], rtol=1e-4, atol=1e-3)
    assert np.allclose(np.gradient(w, dt)[2:-2], a[2:-2], rtol=1e-3, atol=1.0)
    assert th[0] == pytest.approx(crank_angle(th_m[0], e) + psi)


@pytest.mark.parametrize("e", E + [-0.6, -0.95])
def test_half_angles_follow_the_gear_law(e):
    # e^(i theta_v/2) from the half angles of theta_m, over several turns (both signs of cos)
    th = np.linspace(-9.0, 15.0, 2001)
    s, c = np.sin(0.5 * th), np.cos(0.5 * th)
    v = crank_angle(th, e)
    sv, cv = crank_half_angle(s, c, e)
    assert np.allclose(sv, np.sin(0.5 * v), rtol=0, atol=4e-15)
    assert np.allclose(cv, np.cos(0.5 * v), rtol=0, atol=4e-15)
    cos_v, sin_v = crank_sincos(s, c, e)
    assert np.allclose(cos_v, np.cos(v), rtol=0, atol=4e-15)
    assert np.allclose(sin_v, np.sin(v), rtol=0, atol=4e-15)


@pytest.mark.parametrize("e", E)
def test_crank_kinematics_of_half_angles(e):
    # fed the exact half angles it is crank_kinematics, bit for bit
    th = np.linspace(-7.0, 13.0, 501)
    direct = crank_kinematics(th, 2.0, 0.5, e, 0.3)
    halves = crank_kinematics_of_half(th, np.sin(0.5 * th), np.cos(0.5 * th), 2.0, 0.5, e, 0.3)
    for a, b in zip(direct, halves):
        assert np.array_equal(a, b)
