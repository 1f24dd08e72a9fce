"""The drive on isolators: closed forms, energy balances, the rigid limit, both simulators."""
import numpy as np
import pytest

from vibroopt.physics import isolator as iso
from vibroopt.physics.drag import DragCurve
from vibroopt.simulate.design import Design
from vibroopt.simulate.isolated_design import Isolator
from vibroopt.simulate.isolated_reference import ISOLATED_METRIC_NAMES, simulate_isolated_reference
from vibroopt.simulate.reference import simulate_reference

W = 3000 * np.pi / 30
V17 = np.linspace(-8, 8, 17)
SHORT = dict(ramp_up=0.2, steady=0.2, ramp_down=0.2, ramp_shape="cosine")
MU = 1500.0 * 6500.0 / 8000.0  # reduced mass of the default bodies (m_D = 500 kg)


def curve(cf=250.0, cb=1000.0):
    return DragCurve(V17, np.where(V17 < 0, cb, cf) * V17 * np.abs(V17) + 20.0 * V17)


def design(**kw):
    base = dict(vessel_mass=7000.0, rotor_mass=500.0, radius=0.1, eccentricity=0.3,
                gear_phase=np.pi, speed=W, drag=curve(), **SHORT)
    base.update(kw)
    return Design(**base)


def stiff(k, c=2e3, m_d=500.0):
    """A stiff mount: its dissipation c x'^2 ~ c/k^2 vanishes faster than the 1/k of the hull."""
    return Isolator(k, c, m_d)


@pytest.fixture(scope="module")
def soft():
    """A mount near the drive frequency (r = 0.78), run through start-up and stop."""
    return simulate_isolated_reference(design(), Isolator(2e8, 2e4, 500.0))


# ---------------------------------------------------------------------------------------
# the reference

def test_linear_drag_closed_form():
    # e = 0, F = b v: the phasors of the two bodies at the drive frequency solve
    # [[i w M_D + Z, -Z], [-Z, i w M_H + Z + b]] [V_D, V_H] = [-i w Q, 0], Z = c + k/(i w)
    b, k, c, psi = 2000.0, 2e8, 2e4, 0.7
    v = np.linspace(-40, 40, 9)
    r = simulate_isolated_reference(design(eccentricity=0.0, gear_phase=psi, drag=DragCurve(v, b * v)),
                                    Isolator(k, c, 500.0), steady_only=True)
    assert r.status == "ok"
    md, mh = 1500.0, 6500.0
    z = c + k / (1j * W)
    big_q = 2 * 500.0 * 0.1 * W * np.exp(1j * psi)
    vd, vh = np.linalg.solve([[1j * W * md + z, -z], [-z, 1j * W * mh + z + b]], [-1j * W * big_q, 0])
    t = r.steady["time_s"].to_numpy()
    assert np.max(np.abs(r.steady["hull_speed_m_s"] - np.real(vh * np.exp(1j * W * t)))) < 1e-7 * abs(vh)
    assert np.max(np.abs(r.steady["device_speed_m_s"] - np.real(vd * np.exp(1j * W * t)))) < 1e-7 * abs(vd)
    assert r.metrics["stroke_amplitude_m"] == pytest.approx(abs(vd - vh) / W, rel=1e-6)
    assert r.metrics["mount_dissipation_kW"] * 1e3 == pytest.approx(0.5 * c * abs(vd - vh) ** 2, rel=1e-7)
    assert r.metrics["steady_power_mean_kW"] * 1e3 == pytest.approx(0.5 * b * abs(vh) ** 2, rel=1e-7)


def test_delta_pi_does_not_move_either_body():
    r = simulate_isolated_reference(design(phase_delta=np.pi), Isolator(2e8, 2e4, 500.0), steady_only=True)
    assert abs(r.metrics["steady_speed_mean_m_s"]) < 1e-9
    assert r.metrics["stroke_amplitude_m"] < 1e-12
    assert r.metrics["mount_force_peak_N"] < 1e-3


def test_energy_balance_over_the_run(soft):
    i = soft.info
    assert soft.status == "ok"
    assert i["run_dissipated_work_J"] > 0.1 * i["run_input_work_J"]  # the mount matters here
    assert abs(i["energy_residual_J"]) < 1e-8 * i["run_input_work_J"]


def test_energy_balance_over_the_steady_period(soft):
    i, m = soft.info, soft.metrics
    assert i["steady_input_work_J"] == pytest.approx(i["steady_drag_work_J"] + i["steady_dissipated_work_J"],
                                                     rel=1e-8)
    assert m["steady_power_input_mean_kW"] == pytest.approx(m["steady_power_mean_kW"] + m["mount_dissipation_kW"],
                                                            rel=1e-7)
    # no mean force through the mount on the periodic orbit: the drag's mean is zero
    assert abs(i["steady_mean_drag_N"]) < 1e-6 * np.max(np.abs(soft.steady["drag_force_N"]))
    assert abs(np.mean(soft.steady["mount_force_N"].to_numpy()[:-1])) < 1e-6 * m["mount_force_peak_N"]


def test_metric_names_and_mount_figures(soft):
    m = soft.metrics
    assert list(m) == list(ISOLATED_METRIC_NAMES)
    # no rating life where the bearing is overloaded (ISO 281); every other figure is there
    assert np.isnan(m["bearing_life_L10h"]) == (m["bearing_static_safety"] < 1.0)
    assert all(np.isfinite(v) for k, v in m.items() if k != "bearing_life_L10h")
    wn = iso.natural_frequency(2e8, MU)
    assert m["mount_natural_frequency_Hz"] == pytest.approx(wn / (2 * np.pi))
    assert m["mount_frequency_ratio"] == pytest.approx(W / wn)
    assert m["mount_dissipation_share"] == pytest.approx(m["mount_dissipation_kW"] / m["steady_power_mean_kW"])


STATE = ("speed_mean_m_s", "power_mean_kW", "power_input_mean_kW", "eta_effective")


@pytest.fixture(scope="module")
def rigid_limit_reference():
    d = design(eccentricity=0.0)
    rigid = simulate_reference(d).metrics
    return rigid, {k: simulate_isolated_reference(d, stiff(k)).metrics for k in (1e10, 1e11)}


def test_rigid_limit_of_the_reference(rigid_limit_reference):
    # the stroke's correction to the hull goes like (omega_m / omega_n)^2 ~ 1/k: 10x per decade
    # (from k = 1e10 on: at 1e9 the mount's 144 Hz is the third harmonic's resonance)
    rigid, isolated = rigid_limit_reference
    names = ("distance_m",) + STATE + tuple("steady_" + n for n in STATE) + ("hull_accel_peak_m_s2",)
    for name in names:
        d10, d11 = (abs(isolated[k][name] - rigid[name]) / abs(rigid[name]) for k in (1e10, 1e11))
        assert d11 < 5e-3, name
        assert 7.0 < d10 / d11, (name, d10, d11)


# ---------------------------------------------------------------------------------------
# the vectorised path

from vibroopt.simulate import isolated, steady  # noqa: E402

BAR = 1e-3
STEADY_ONLY = tuple(n for n in ISOLATED_METRIC_NAMES if n.startswith("steady_")) + tuple(
    n for n in ISOLATED_METRIC_NAMES if not n.startswith("steady_") and n not in ("distance_m",) + (
        "speed_mean_m_s", "power_mean_kW", "power_input_mean_kW", "power_forward_kW", "eta_paper", "eta_effective"))


def relative(a, b, floor=0.0):
    if np.isnan(a) and np.isnan(b):  # both say "does not apply" (a bearing life beyond ISO 281)
        return 0.0
    return abs(a - b) / max(abs(b), floor) if max(abs(b), floor) > 0 else abs(a - b)


def test_rigid_limit_of_the_vectorised_path():
    # e = 0: the difference from the rigid path falls 10x per decade of k (from 1e10 on)
    d = design(eccentricity=0.0)
    rigid = steady.evaluate(d).iloc[0]
    ks = (1e10, 1e11, 1e12)
    rows = isolated.evaluate(design(eccentricity=np.zeros(3)), Isolator(np.array(ks), 2e3, 500.0))
    assert (rows["status"] == "ok").all()
    names = ("distance_m",) + STATE + tuple("steady_" + n for n in STATE) + ("hull_accel_peak_m_s2",)
    for name in names:
        diff = [relative(rows[name].iloc[i], rigid[name]) for i in range(3)]
        assert diff[2] < 5e-4, name
        for a, b in zip(diff, diff[1:]):
            assert 7.0 < a / b < 14.0, (name, diff)


def test_vectorised_agrees_with_the_reference_on_a_soft_mount(soft):
    # steady state and loads (the short run rings: its window is compared on a damped mount below)
    fast = isolated.evaluate(design(), Isolator(2e8, 2e4, 500.0), transient=False).iloc[0]
    assert fast["status"] == "ok"
    # with the run, the ringing window is flagged, not "ok"
    assert isolated.evaluate(design(), Isolator(2e8, 2e4, 500.0))["status"][0] == isolated.RINGING
    for name in STEADY_ONLY:
        floor = 1.0 if name.endswith("_m_s") else 0.0
        assert relative(fast[name], soft.metrics[name], floor) < BAR, name


def test_vectorised_energy_balance_over_the_steady_period():
    r = isolated.evaluate(design(eccentricity=np.array([0.0, 0.5, 0.75])), Isolator(2e8, 2e4, 500.0),
                          transient=False)
    assert (r["status"] == "ok").all()
    balance = r["steady_power_mean_kW"] + r["mount_dissipation_kW"]
    assert np.allclose(r["steady_power_input_mean_kW"], balance, rtol=1e-6)


@pytest.fixture(scope="module")
def random_pairs():
    """4 random designs on random isolators over the bounds: steady state by both simulators."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from isolator_accuracy import random_designs, random_isolators
    d = random_designs(4, 5, ramp_up=0.3, steady=0.4, ramp_down=0.3)
    m = random_isolators(4, 5)
    fast = isolated.evaluate(d, m, transient=False)
    ref = [simulate_isolated_reference(d.row(i), m.row(i), steady_only=True) for i in range(4)]
    return fast, ref


def test_both_simulators_agree_on_random_mounts(random_pairs):
    fast, ref = random_pairs
    for i, r in enumerate(ref):
        assert r.status == "ok" and fast["status"].iloc[i] == "ok"
        for name in STEADY_ONLY:
            floor = 1.0 if name.endswith("_m_s") else 0.0
            if name == "time_outside_data_frac":
                assert abs(fast[name].iloc[i] - r.metrics[name]) < BAR, (i, name)
            else:
                assert relative(fast[name].iloc[i], r.metrics[name], floor) < BAR, (i, name)


def test_window_and_distance_of_a_damped_mount():
    # zeta = 0.3: the free vibration of the start-up has decayed by the window; the
    # quasi-static run lags the mount's response by its group delay (~1/(zeta omega_n)):
    # the error goes like the ramp's rate, ~2e-3 on 1 s ramps (see docs/isolator.md)
    d = design(ramp_up=1.0, steady=1.5, ramp_down=1.0)
    mount = Isolator(2e8, 3e5, 500.0)
    fast = isolated.evaluate(d, mount).iloc[0]
    assert fast["mount_ringing_at_window"] < 1e-3
    ref = simulate_isolated_reference(d, mount).metrics
    assert relative(fast["distance_m"], ref["distance_m"], 1.0 * 3.5) < 3e-3
    for name in ("speed_mean_m_s", "power_mean_kW", "power_input_mean_kW", "power_forward_kW", "eta_paper"):
        assert relative(fast[name], ref[name], 1.0 if name.endswith("_m_s") else 0.0) < 3e-3, name


def test_undamped_mount_at_resonance_is_a_status_not_a_crash():
    # c = 0 and omega_n = omega_m exactly: the drag alone damps the mount mode
    k = MU * W**2
    fast = isolated.evaluate(design(), Isolator(k, 0.0, 500.0)).iloc[0]
    assert fast["mount_frequency_ratio"] == pytest.approx(1.0)
    # (passed on a 0.2 s ramp, its run is not quasi-static: the steady state is kept)
    assert fast["status"] in ("ok", "diverged", isolated.FAST_PASSAGE)
    ref = simulate_isolated_reference(design(), Isolator(k, 0.0, 500.0), steady_only=True)
    assert isinstance(ref.status, str)
    if fast["status"] != "diverged" and ref.status == "ok":
        assert relative(fast["steady_speed_mean_m_s"], ref.metrics["steady_speed_mean_m_s"], 1.0) < BAR


def test_bad_isolators_are_data():
    r = isolated.evaluate(design(eccentricity=np.full(4, 0.3)),
                          Isolator(np.array([2e8, -1.0, 2e8, 2e8]), np.array([2e4, 2e4, -5.0, 2e4]),
                                   np.array([500.0, 500.0, 500.0, 7000.0])), transient=False)
    assert r["status"].tolist() == ["ok", "invalid", "invalid", "invalid"]
    assert r.iloc[1:][list(STEADY_ONLY[:6])].isna().all(axis=None)
    bad = simulate_isolated_reference(design(), Isolator(-1.0, 0.0, 500.0), steady_only=True)
    assert bad.status.startswith("failed")


# ---------------------------------------------------------------------------------------
# bearings (ISO 281) and warnings

BEARING = ("bearing_load_peak_N", "bearing_load_mean_N", "bearing_load_equivalent_N", "bearing_static_safety",
           "bearing_life_L10h")


@pytest.mark.parametrize("exponent", [10.0 / 3.0, 3.0])
def test_bearing_life_closed_form_at_constant_load(exponent):
    # e = 0 and Delta = pi: q = 0, the device does not move, F_r = m_p r omega^2 on every crank;
    # P = F_r and L10h = (C/P)^p 1e6/(60 n) with n the crank speed in rpm (ISO 281)
    d = design(eccentricity=0.0, phase_delta=np.pi, bearing_life_exponent=exponent)
    load = 2.0 * 500.0 / 20.0 * 0.1 * W**2
    life = (540e3 / load) ** exponent * 1e6 / (60.0 * 3000.0)
    fast = isolated.evaluate(d, Isolator(2e8, 2e4, 500.0), transient=False).iloc[0]
    ref = simulate_isolated_reference(d, Isolator(2e8, 2e4, 500.0), steady_only=True).metrics
    for m in (fast, ref):
        assert m["bearing_load_equivalent_N"] == pytest.approx(load, rel=1e-9)
        assert m["bearing_load_peak_N"] == pytest.approx(load, rel=1e-9)
        assert m["bearing_life_L10h"] == pytest.approx(life, rel=1e-9)


def test_bearing_life_is_nan_where_iso_281_does_not_apply():
    # P >= C (C below the constant load) and s0 < 1 (C0 below it): no rating life
    load = 2.0 * 500.0 / 20.0 * 0.1 * W**2
    d = design(eccentricity=np.zeros(3), phase_delta=np.pi, dynamic_load_rating=np.array([540e3, 0.9 * load, 540e3]),
               static_load_rating=np.array([600e3, 600e3, 0.9 * load]))
    fast = isolated.evaluate(d, Isolator(2e8, 2e4, 500.0), transient=False)
    assert np.isfinite(fast["bearing_life_L10h"][0]) and fast["bearing_life_L10h"][1:].isna().all()
    assert "dynamic_overload" in fast["warnings"][1] and "static_overload" in fast["warnings"][2]
    ref = simulate_isolated_reference(d.row(1), Isolator(2e8, 2e4, 500.0), steady_only=True)
    assert np.isnan(ref.metrics["bearing_life_L10h"]) and "dynamic_overload" in ref.warnings


def test_rigid_limit_of_the_bearing_columns():
    # k -> infinity: the rigid orbit's loads on a frame that moves with the hull,
    # m_p |(y'' + r(theta'' cos - theta'^2 sin), -r(theta'' sin + theta'^2 cos))|, the worse crank,
    # revolution-weighted (the rigid path's Fig. 18 load is the same with y'' = 0)
    from vibroopt.physics import loads
    d = design(eccentricity=0.3, dynamic_load_rating=2e7, static_load_rating=2e7)  # a life to compare
    s = simulate_reference(d).steady.iloc[:-1]
    th, w, a, acc = (s[c].to_numpy() for c in ("crank_angle_rad", "crank_speed_rad_s", "crank_accel_rad_s2",
                                                 "hull_accel_m_s2"))
    b = [iso.bearing_load_on_device(th + ph, w, a, acc, 50.0, 0.1) for ph in (0.0, d.phase_delta[0])]
    p = max(loads.equivalent_dynamic_load(x, w, 10.0 / 3.0) for x in b)
    fast = isolated.evaluate(d, stiff(1e12), transient=False).iloc[0]
    # (the mount's 1/k correction: ~2e-4 at k = 1e12; the y'' term is 5 % here)
    assert fast["bearing_load_equivalent_N"] == pytest.approx(p, rel=1e-3)
    assert fast["bearing_load_mean_N"] == pytest.approx(max(x.mean() for x in b), rel=1e-3)
    assert fast["bearing_load_peak_N"] == pytest.approx(max(x.max() for x in b), rel=1e-3)
    life = loads.bearing_life_hours(2e7, p, 3000.0, 10.0 / 3.0, 2e7 / max(x.max() for x in b))
    assert fast["bearing_life_L10h"] == pytest.approx(life, rel=4e-3)
    # and with y'' = 0 the rigid path's column
    b0 = loads.bearing_load(w, a, 50.0, 0.1)
    assert steady.evaluate(d, transient=False)["bearing_load_equivalent_N"][0] == pytest.approx(
        loads.equivalent_dynamic_load(b0, w, 10.0 / 3.0), rel=1e-4)


def test_degenerate_forcing_is_a_warning_and_nan_etas():
    # Delta = pi at e = 0: the masses' momenta cancel, the input power is round-off
    d = design(eccentricity=0.0, phase_delta=np.pi)
    fast = isolated.evaluate(d, Isolator(2e8, 2e4, 500.0)).iloc[0]
    ref = simulate_isolated_reference(d, Isolator(2e8, 2e4, 500.0), steady_only=True)
    assert "degenerate_forcing" in fast["warnings"] and "degenerate_forcing" in ref.warnings
    for name in ("steady_eta_effective", "steady_eta_paper"):
        assert np.isnan(fast[name]) and np.isnan(ref.metrics[name])


def test_fast_path_never_says_ok_to_a_run_it_cannot_follow():
    # soft, lightly damped mounts passed on the start-up ramp: where the mount still rings
    # at the window or the ramp passes a forced resonance faster than the mode settles, the
    # status and the warnings say so; no "ok" row is either, and every such code is documented
    from vibroopt.physics import metrics
    k = np.array([3.3e6, 2e7, 2e8, 2e8, 1e10, 5e7])
    c = np.array([2150.0, 5.0, 2e4, 3e5, 2e3, 300.0])
    d = design(eccentricity=np.array([0.2, 0.0, 0.3, 0.3, 0.3, 0.5]), ramp_up=1.0, steady=1.5, ramp_down=1.0)
    m = Isolator(k, c, 500.0)
    r = isolated.evaluate(d, m)
    flagged = (r["mount_ringing_at_window"] > isolated.RINGING_MAX).to_numpy()
    assert {isolated.RINGING, isolated.FAST_PASSAGE} <= set(metrics.WARNINGS)
    for i in range(len(r)):
        st, warn = r["status"][i], r["warnings"][i].split(";")
        if st in (isolated.RINGING, isolated.FAST_PASSAGE):
            # refused: no run, the steady state kept
            assert st in warn
            assert r.loc[i, list(isolated.RUN_METRICS)].isna().all()
            assert np.isfinite(r.loc[i, ["steady_speed_mean_m_s", "steady_eta_effective", "mount_force_peak_N"]]
                               .to_numpy(dtype=float)).all()
        if st == "ok":
            assert not flagged[i] and isolated.RINGING not in warn and isolated.FAST_PASSAGE not in warn
    assert set(r["status"]) == {isolated.RINGING, isolated.FAST_PASSAGE, "ok"}


def test_window_power_is_refused_where_the_mount_takes_nearly_all_the_input():
    # a soft, heavily damped mount: the device shakes against the damper, the drag gets a
    # part in 1e4 or less of <P_in>; the window's P_mav (a residual) and its etas are NaN with
    # the warning, the rest of the window and the steady state kept; a stiff mount is untouched
    from vibroopt.physics import metrics
    m = Isolator(np.array([5e6, 1e10]), np.array([3e5, 2e5]), 500.0)
    r = isolated.evaluate(design(eccentricity=np.full(2, 0.3)), m)
    share = (r["steady_power_mean_kW"] / r["steady_power_input_mean_kW"]).to_numpy()
    assert share[0] < isolated.MOUNT_RESIDUAL_SHARE < share[1]
    assert isolated.DISSIPATION_DOMINANT in metrics.WARNINGS
    soft, stiff = r.iloc[0], r.iloc[1]
    assert isolated.DISSIPATION_DOMINANT in soft["warnings"].split(";")
    assert isolated.DISSIPATION_DOMINANT not in stiff["warnings"].split(";")
    window = ["power_mean_kW", "eta_paper", "eta_effective"]
    assert soft["status"] == "ok" and soft[window].isna().all()
    assert np.isfinite(soft[["distance_m", "speed_mean_m_s", "power_input_mean_kW"]].to_numpy(dtype=float)).all()
    assert np.isfinite(soft[["steady_power_mean_kW", "steady_eta_effective", "steady_eta_input"]]
                       .to_numpy(dtype=float)).all()
    assert stiff["status"] == "ok" and np.isfinite(stiff[window].to_numpy(dtype=float)).all()


def test_eta_input_counts_the_mount_losses():
    # towing power over the exact input power: eta_E P_mav / P_in, and P_in = P_mav + c<x'^2>;
    # on a stiff mount (no dissipation) it is eta_E
    r = isolated.evaluate(design(eccentricity=np.full(2, 0.3)), Isolator(np.array([2e8, 1e12]), 2e4, 500.0),
                          transient=False)
    assert (r["status"] == "ok").all()
    expected = r["steady_eta_effective"] * r["steady_power_mean_kW"] / r["steady_power_input_mean_kW"]
    assert np.allclose(r["steady_eta_input"], expected, rtol=1e-12)
    # the energy balance: P_in = P_mav (1 + share); this mount near resonance loses 92x P_mav
    share = r["mount_dissipation_share"]
    assert np.allclose(r["steady_eta_input"], r["steady_eta_effective"] / (1 + share), rtol=1e-3)
    assert share[0] > 10
    assert r["steady_eta_input"][1] == pytest.approx(r["steady_eta_effective"][1], rel=1e-3)


def test_slowly_contracting_orbit_converges(monkeypatch):
    # rows 2509 and 3541 of benchmarks/isolator_throughput.py's 4096: 3000 rpm 0.2 % and
    # 0.13 % below almost undamped mounts (zeta 7e-4, 3e-4; the drag the mode's real
    # damping): the ripple's fixed point contracts by ~0.9 an iteration, past MAX_ITER;
    # the converged orbits close the energy balance P_in = P_mav + c<x'^2>
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from isolator_throughput import BASE, DESIGNS, random_isolators

    from vibroopt.config import load_config
    from vibroopt.workflows.evaluate import designs_from_table, read_designs
    rows = [2509, 3541]
    table = designs_from_table(load_config(BASE), read_designs(DESIGNS))
    d, mount = table.take(rows), random_isolators(table.n, 13).take(rows)
    assert np.allclose(mount.natural_frequency(d) / d.speed, [1.002, 1.0013], atol=1e-4)
    r = isolated.evaluate(d, mount, transient=False)
    assert (r["status"] == "ok").all()
    balance = r["steady_power_mean_kW"] + r["mount_dissipation_kW"]
    # (1e-5: GW of input, hull ripples of hundreds of m/s, far outside the drag table)
    assert np.allclose(r["steady_power_input_mean_kW"], balance, rtol=1e-5)
    monkeypatch.setattr(isolated, "MAX_ITER_SLOW", isolated.MAX_ITER)
    assert (isolated.evaluate(d, mount, transient=False)["status"] == "diverged").all()


def test_ramp_steps_around_the_resonance_converge(monkeypatch):
    # f_n 64 Hz, zeta 0.05: harmonic 2 crosses the mount at 0.64 omega on each 10 s ramp,
    # slowly enough for the quasi-static run; 8x finer steps change the run by < 1e-4 (at
    # zeta 0.02 the passage is too fast: distance off by up to 1.7e-2 against the reference)
    d = design(ramp_up=10.0, steady=20.0, ramp_down=10.0, eccentricity=np.array([0.1, 0.3, 0.5]))
    assert (isolated.evaluate(d, Isolator(2e8, 2e4, 500.0))["status"] == isolated.FAST_PASSAGE).all()
    mount = Isolator(2e8, 5e4, 500.0)
    coarse = isolated.evaluate(d, mount)
    assert (coarse["status"] == "ok").all()
    monkeypatch.setattr(isolated, "RAMP_STEPS_PER_SCALE", 8.0 * isolated.RAMP_STEPS_PER_SCALE)
    fine = isolated.evaluate(d, mount)
    assert np.allclose(coarse["distance_m"], fine["distance_m"], rtol=1e-4)
    assert np.allclose(coarse["speed_mean_m_s"], fine["speed_mean_m_s"], rtol=1e-4)


def test_rk4_stages_taken_along_the_drag_slope_keep_the_run(monkeypatch):
    # k3 from k2 along <F'> (``LINEAR_STEP``) against k3 solved at every step: the same run
    # to ~1e-6 on a mount whose second harmonic crosses it on the ramps
    d = design(ramp_up=10.0, steady=20.0, ramp_down=10.0, eccentricity=np.array([0.1, 0.3, 0.5]))
    mount = Isolator(2e8, 5e4, 500.0)
    linear = isolated.evaluate(d, mount)
    assert (linear["status"] == "ok").all()
    monkeypatch.setattr(isolated, "LINEAR_STEP", 0.0)
    solved = isolated.evaluate(d, mount)
    for name in isolated.RUN_METRICS:
        assert np.allclose(linear[name], solved[name], rtol=1e-5, atol=0), name
    assert not np.array_equal(linear["distance_m"], solved["distance_m"])  # the rule was in force


def test_stiff_lightly_damped_mounts_get_the_nodes_they_need():
    # rows of benchmarks/isolator_accuracy.py's random designs (seed 13) on stiff mounts
    # (omega_n/omega_m 2.6..3.0, zeta 2.9e-3..1.7e-2), e 0.2..0.27: on the 64 nodes of e alone
    # the harmonics near omega_n/omega_m alias (eta_paper 1.4e-2, time outside 1.3e-2, the
    # motor torque's peak 8e-3, eta_input 6e-3); on node_count's every steady metric is
    # within 1e-3 of 1024 nodes
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from isolator_accuracy import all_errors, random_designs, random_isolators

    rows = [196, 199, 831, 1731]
    d, m = random_designs(2000, 13).take(rows), random_isolators(2000, 13).take(rows)
    ratio = m.natural_frequency(d) / d.speed
    assert (ratio > isolated.STIFF_RATIO).all() and (ratio < 8.0).all()
    assert (m.reduced_mass(d) > 0).all() and (iso.damping_ratio(m.stiffness, m.damping, m.reduced_mass(d)) < 0.02).all()
    by_e = isolated._by_eccentricity(d.eccentricity, isolated.N_NODES)
    nodes = isolated.node_count(d, m)
    assert (nodes > by_e).all()
    steady_names = [k for k in ISOLATED_METRIC_NAMES if k not in isolated.RUN_METRICS]
    fast = isolated.evaluate(d, m, transient=False)
    converged = isolated.evaluate(d, m, transient=False, nodes=1024)
    old = isolated.evaluate(d, m, transient=False, nodes=by_e)
    assert (fast["status"] == "ok").all() and (converged["status"] == "ok").all()
    for name in isolated.RUN_METRICS:  # all_errors' scales want every metric
        fast[name] = converged[name] = old[name] = 0.0
    assert (all_errors(old, converged, d)[steady_names].max(axis=1) > 1e-3).all()
    assert (all_errors(fast, converged, d)[steady_names].max(axis=1) < 1e-3).all()


def test_nodes_other_than_powers_of_two_are_refused():
    d = design(eccentricity=np.array([0.5, 0.2]))
    m = Isolator(2e8, 2e4, 500.0).broadcast(d.n)
    for bad in (24, 8, 8192, 64.0, [64, 64, 64]):
        with pytest.raises(ValueError, match="nodes must be"):
            isolated.evaluate(d, m, transient=False, nodes=bad)
    mixed = isolated.evaluate(d, m, transient=False, nodes=[128, 64])
    one = [isolated.evaluate(d.take([i]), m.take([i]), transient=False, nodes=n) for i, n in ((0, 128), (1, 64))]
    assert mixed["steady_speed_mean_m_s"].tolist() == [r["steady_speed_mean_m_s"].iloc[0] for r in one]


def test_a_mount_ringing_in_power_is_refused():
    # benchmarks/isolator_accuracy.py's random design 58 (seed 13, the 40 s profile): a stiff,
    # almost undamped mount (zeta 2.6e-5) whose free vibration left at the window is 1.1e-5 of
    # the forced one, below RINGING_MAX, but whose input power swings 3.7e5 times its mean:
    # against the reference its window's P_in was off by 0.94 when it ran
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from isolator_accuracy import random_designs, random_isolators

    d = random_designs(200, 13, ramp_up=10.0, steady=20.0, ramp_down=10.0).take([58])
    m = random_isolators(200, 13).take([58])
    r = isolated.evaluate(d, m).iloc[0]
    assert r["mount_ringing_at_window"] < isolated.RINGING_MAX and r["mount_damping_ratio"] < 1e-4
    assert r["status"] == isolated.RINGING and np.isnan(r["distance_m"]) and np.isfinite(r["steady_power_mean_kW"])
    values = {k: np.array([r[k]]) for k in ("motor_torque_peak_Nm", "steady_power_input_mean_kW")}
    assert isolated.ringing_power(np.array([r["mount_ringing_at_window"]]), values, d)[0] > isolated.RINGING_POWER_MAX
