"""The two-body formulas of the isolated drive against independent closed forms."""
import numpy as np
import pytest

from vibroopt.physics import isolator as iso
from vibroopt.physics import loads
from vibroopt.physics.motion import hull_inertia


def test_the_two_bodies_make_the_rigid_inertia():
    m, m_a, m_d, a_m = 500.0, 7000.0, 800.0, 0.07
    md = iso.device_inertia(m, m_d)
    mh = iso.isolated_hull_inertia(m, m_a, m_d, a_m)
    assert md + mh == pytest.approx(hull_inertia(m, m_a, a_m), rel=1e-15)
    assert md == 2 * m + m_d


def test_natural_frequency_is_the_eigenvalue_of_the_free_two_mass_system():
    md, mh, k = 1500.0, 6500.0, 3.7e8
    mass = np.diag([md, mh])
    stiff = k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(mass, stiff)).real)
    assert w2[0] == pytest.approx(0.0, abs=1e-6)  # the rigid-body mode
    wn = iso.natural_frequency(k, iso.reduced_mass(md, mh))
    assert wn == pytest.approx(np.sqrt(w2[1]), rel=1e-12)
    mu = iso.reduced_mass(md, mh)
    assert iso.damping_ratio(k, 2 * np.sqrt(k * mu), mu) == pytest.approx(1.0)  # critical damping
    assert iso.frequency_ratio(2 * wn, wn) == 2.0


def test_stroke_receptance_static_resonant_and_mass_line():
    k, c, mu = 1e8, 3e3, 1200.0
    wn = np.sqrt(k / mu)
    assert iso.stroke_receptance(k, c, mu, 0.0) == pytest.approx(1 / k)
    assert iso.stroke_receptance(k, c, mu, wn) == pytest.approx(1 / (1j * wn * c))
    assert abs(iso.stroke_receptance(k, c, mu, 1e3 * wn)) == pytest.approx(1 / (mu * 1e6 * wn**2), rel=1e-5)


def test_bearing_load_on_a_resting_device_is_the_papers():
    th = np.linspace(0, 2 * np.pi, 50)
    w, a = 300.0 + 20 * np.sin(th), 4e3 * np.cos(th)
    mine = iso.bearing_load_on_device(th, w, a, 0.0, 50.0, 0.1)
    assert np.allclose(mine, loads.bearing_load(w, a, 50.0, 0.1), rtol=1e-13)
    # a device accelerating along y adds its acceleration to the mass's: at theta = 0 with
    # theta'' = 0 the crank's acceleration r theta'^2 is across y, so |a| = sqrt(r^2 w^4 + ay^2)
    ay = 700.0
    assert iso.bearing_load_on_device(0.0, 300.0, 0.0, ay, 50.0, 0.1) == pytest.approx(
        50.0 * np.hypot(0.1 * 300.0**2, ay))


def test_bearing_load_of_sincos_is_the_direct_formula():
    rng = np.random.default_rng(5)
    th, w, a, ay = rng.uniform(-7, 7, 40), rng.uniform(100, 400, 40), rng.uniform(-5e3, 5e3, 40), rng.normal(0, 500, 40)
    r, mp = 0.1, 50.0
    direct = mp * np.hypot(ay + r * (a * np.cos(th) - w**2 * np.sin(th)), r * (a * np.sin(th) + w**2 * np.cos(th)))
    assert np.allclose(iso.bearing_load_on_device_of_sincos(np.cos(th), np.sin(th), w, a, ay, mp, r), direct,
                       rtol=1e-14)
    # the second crank's from the first's sine and cosine by angle addition
    d = 2.1
    c1, s1 = np.cos(th) * np.cos(d) - np.sin(th) * np.sin(d), np.sin(th) * np.cos(d) + np.cos(th) * np.sin(d)
    assert np.allclose(iso.bearing_load_on_device_of_sincos(c1, s1, w, a, ay, mp, r),
                       iso.bearing_load_on_device(th + d, w, a, ay, mp, r), rtol=1e-13)
