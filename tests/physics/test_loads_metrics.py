import numpy as np
import pytest

from vibroopt.physics import loads, metrics


def test_bearing_load_constant_speed():
    # circular drive: F_r = m_p r omega^2, the paper's 50 kg at 0.1 m and 3000 rpm ~ 493 kN
    w = 3000 * np.pi / 30
    fr = loads.bearing_load(w, 0.0, loads.part_mass(500.0, 20), 0.1)
    assert fr == pytest.approx(50 * 0.1 * w**2)
    assert loads.static_safety(600e3, fr) == pytest.approx(1.2158, rel=1e-3)


def test_motor_torque_and_paper_power():
    assert loads.motor_torque(10.0, 0.5) == 5.0
    assert loads.paper_power(2.0, 3.0, 100.0, 10.0) == pytest.approx(10 * 2 * 3 + 100 * 2)
    # Eq. 2 at rest: only the masses' own angular inertia 2 m r^2 theta''
    assert loads.crank_torque(0.3, 5.0, 0.0, 2.0, 0.5, 0.0) == pytest.approx(2 * 2.0 * 0.25 * 5.0)


def test_crank_torque_of_sum_is_paper_eq2():
    th, d, acc, a, m, r = np.linspace(-4, 4, 17), 1.3, 30.0 * np.cos(np.linspace(0, 9, 17)), 2e3, 40.0, 0.12
    direct = m * r * (acc * (np.cos(th) + np.cos(th + d)) + 2 * r * a)
    assert np.allclose(loads.crank_torque_of_sum(np.cos(th) + np.cos(th + d), a, acc, m, r), direct, rtol=1e-13,
                       atol=1e-12)
    assert np.allclose(loads.crank_torque(th, a, acc, m, r, d), direct, rtol=1e-13, atol=1e-12)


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


def test_equivalent_load_is_weighted_by_revolutions():
    fr = np.array([1.0, 2.0, 3.0]) * 1e5
    # equal revolutions at each load: the p-mean of the loads (ISO 281's mean load)
    assert loads.equivalent_dynamic_load(fr, np.ones(3), 3.0) == pytest.approx(((1 + 8 + 27) / 3) ** (1 / 3) * 1e5)
    # a load held for no revolutions does not count
    p = loads.LIFE_EXPONENT["roller"]
    assert loads.equivalent_dynamic_load(fr, np.array([2.0, 2.0, 0.0]), p) == pytest.approx(((1 + 2**p) / 2) ** (1 / p) * 1e5)
    # a constant load is its own equivalent, with either exponent
    for p in loads.LIFE_EXPONENT.values():
        assert loads.equivalent_dynamic_load(np.full(5, 7e4), np.arange(1.0, 6.0), p) == pytest.approx(7e4)


def test_rating_life_iso281():
    # C = P gives one million revolutions: at 1000 rpm that is 1e6/60000 h
    assert loads.rating_life_hours(2e5, 2e5, 1000.0) == pytest.approx(1e6 / 60000)
    assert loads.rating_life_hours(4e5, 2e5, 1000.0, loads.LIFE_EXPONENT["roller"]) == pytest.approx(
        2 ** (10 / 3) * 1e6 / 60000)
    assert loads.rating_life_hours(4e5, 2e5, 1000.0, loads.LIFE_EXPONENT["ball"]) == pytest.approx(8 * 1e6 / 60000)


def test_no_rating_life_for_an_overloaded_bearing():
    # s_0 < 1 (peak above C_0) or P >= C: the rating-life formula does not apply
    life = loads.bearing_life_hours(5e5, np.array([2e5, 2e5, 5e5, 6e5]), 1000.0, 10 / 3,
                                    np.array([1.5, 0.9, 2.0, 2.0]))
    assert life[0] == pytest.approx(2.5 ** (10 / 3) * 1e6 / 60000)
    assert np.isnan(life[1:]).all()


@pytest.mark.parametrize("e, overstated", [(0.2, 1.5), (0.4, 2.5), (0.5, 3.3), (0.6, 4.5)])
def test_time_weighted_cube_overstated_the_roller_life(e, overstated):
    # F_r of one reduced mass at constant drive speed, sampled uniformly in time: the old
    # (time mean of F_r^3)^(1/3) against ISO 281's revolution-weighted 10/3-mean
    from vibroopt.physics.gears import crank_kinematics

    w = 3000 * np.pi / 30
    theta_m = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    _, thd, thdd = crank_kinematics(theta_m, w, 0.0, e, 0.0)
    fr = loads.bearing_load(thd, thdd, 50.0, 0.1)
    p = loads.LIFE_EXPONENT["roller"]
    old = np.mean(fr**3) ** (1 / 3)
    new = loads.equivalent_dynamic_load(fr, thd, p)  # d theta_v = theta_v' dt
    assert (new / old) ** p == pytest.approx(overstated, abs=0.05)


def test_warnings_from_the_metrics():
    n = 4
    values = {
        "time_outside_data_frac": np.array([0.0, 0.1, 0.0, 0.0]),
        "crank_speed_peak_rpm": np.array([3000.0, 3000.0, 4000.0, 3000.0]),
        "bearing_static_safety": np.array([2.0, 0.5, 2.0, 2.0]),
        "bearing_load_equivalent_N": np.array([1e5, 1e5, 6e5, 1e5]),
        "steady_power_mean_kW": np.array([10.0, 10.0, 10.0, 1e-15]),  # the last: 1e-12 W of a 1.6e8 W drive
        "steady_speed_mean_m_s": np.array([2.0, 2.0, 2.0, 0.0]),
        "speed_mean_m_s": np.array([1.95, 1.5, np.nan, 0.0]),
    }
    scale = metrics.power_scale(500.0, 0.1, 3000 * np.pi / 30)
    flags = metrics.warning_flags(values, 3200.0, 5e5, scale)
    assert set(flags) == set(metrics.WARNINGS)
    text = metrics.warning_text(flags).tolist()
    assert text == ["", "outside_drag_data;static_overload;window_not_steady",
                    "crank_over_limiting_speed;dynamic_overload", "degenerate_forcing"]
    assert len(text) == n
    # without a window (the steady-only path) nothing is said about it
    del values["speed_mean_m_s"]
    assert not metrics.warning_flags(values, 3200.0, 5e5, scale)["window_not_steady"].any()


def test_warning_counts():
    cells = ["", "static_overload;outside_drag_data", "static_overload"]
    assert metrics.warning_counts(cells) == {"outside_drag_data": 1, "static_overload": 2}
    assert list(metrics.warning_counts(cells)) == ["outside_drag_data", "static_overload"]  # WARNINGS order
    assert metrics.warning_counts(["", ""]) == {}


def test_window_not_steady_has_no_speed_floor():
    # near rest a window at a quarter of the steady speed is unsettled however small the gap
    # (the window's etas are ratios: off by > 1e-3 at a 0.6 mm/s gap, tests/simulate/test_validity_rules.py);
    # within WINDOW_STEADY_TOL, or both at rest, it is not
    steady = np.array([8e-4, 8e-4, 1e-8, 2.0, 0.0])
    window = np.array([2e-4, 7.8e-4, 1.5e-9, 1.95, 0.0])
    values = {"time_outside_data_frac": np.zeros(5), "crank_speed_peak_rpm": np.full(5, 3000.0),
              "bearing_static_safety": np.full(5, 2.0), "bearing_load_equivalent_N": np.full(5, 1e5),
              "steady_power_mean_kW": np.full(5, 10.0), "steady_speed_mean_m_s": steady, "speed_mean_m_s": window}
    flags = metrics.warning_flags(values, 3200.0, 5e5)["window_not_steady"]
    assert flags.tolist() == [True, False, True, False, False]
