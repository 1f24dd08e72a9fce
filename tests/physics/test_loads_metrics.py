import numpy as np
import pytest

from vibroopt.physics import loads, metrics


def test_bearing_load_constant_speed():
    # circular drive: F_r = m_p r omega^2, the paper's 50 kg at 0.1 m and 3000 rpm ~ 493 kN
    w = 3000 * np.pi / 30
    fr = loads.bearing_load(w, 0.0, loads.part_mass(500.0, 20), 0.1)
    assert fr == pytest.approx(50 * 0.1 * w**2)
    assert loads.static_safety(600e3, fr) == pytest.approx(1.2158, rel=1e-3)


def test_life_and_equivalent_load():
    fr = np.array([1.0, 2.0, 3.0]) * 1e5
    fm = loads.equivalent_load(np.mean(fr**3))
    assert fm == pytest.approx(((1 + 8 + 27) / 3) ** (1 / 3) * 1e5)
    # C = F_m gives one million revolutions: at 1000 rpm that is 1e6/60000 h
    assert loads.rating_life_hours(2e5, 2e5, 1000.0) == pytest.approx(1e6 / 60000)
    assert loads.rating_life_hours(4e5, 2e5, 1000.0) == pytest.approx(2 ** (10 / 3) * 1e6 / 60000)


def test_motor_torque_and_paper_power():
    assert loads.motor_torque(10.0, 0.5) == 5.0
    assert loads.paper_power(2.0, 3.0, 100.0, 10.0) == pytest.approx(10 * 2 * 3 + 100 * 2)
    # Eq. 2 at rest: only the masses' own angular inertia 2 m r^2 theta''
    assert loads.crank_torque(0.3, 5.0, 0.0, 2.0, 0.5, 0.0) == pytest.approx(2 * 2.0 * 0.25 * 5.0)


def test_forward_pieces_window_and_periodic():
    # y' > 0 on (0,1), (2,3), (4,5) of [0, 5]
    roots = [1.0, 2.0, 3.0, 4.0]
    window = metrics.forward_pieces(roots, True, 0.0, 5.0)
    assert window == [[(0.0, 1.0)], [(2.0, 3.0)], [(4.0, 5.0)]]
    periodic = metrics.forward_pieces(roots, True, 0.0, 5.0, periodic=True)
    assert periodic == [[(4.0, 5.0), (0.0, 1.0)], [(2.0, 3.0)]]
    assert metrics.forward_pieces([1.0, 2.0], False, 0.0, 3.0) == [[(1.0, 2.0)]]
    assert metrics.forward_pieces([], True, 0.0, 1.0, periodic=True) == [[(0.0, 1.0)]]
    assert metrics.forward_pieces([], False, 0.0, 1.0) == []


def test_power_forward_is_plain_mean_of_piece_means():
    # pieces of 1 s at 10 W and 3 s at 2 W: plain mean (10 + 2)/2, not time-weighted 4
    assert metrics.power_forward([10.0, 6.0], [1.0, 3.0]) == pytest.approx(6.0)
    assert metrics.power_forward([], []) == 0.0


def test_efficiencies():
    assert metrics.eta_paper(2.0, 4.0) == 0.5
    assert metrics.eta_effective(100.0, 2.0, 400.0) == 0.5
    assert len(set(metrics.METRIC_NAMES)) == len(metrics.METRIC_NAMES)
