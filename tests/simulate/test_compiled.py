"""The compiled reference engine against the DOP853 yardstick (simulate_reference's two engines)."""
import math

import numpy as np
import pytest

pytest.importorskip("numba")

from vibroopt.physics.drag import DragCurve
from vibroopt.physics.metrics import METRIC_NAMES
from vibroopt.simulate import reference
from vibroopt.simulate.design import Design

DATA = "src/vibroopt/data"
W = 600 * np.pi / 30  # 600 rpm: few periods, so that the scipy yardstick stays fast
RTOL = 1e-7
FLOOR = 1e-9  # absolute, in each metric's own unit (m, m/s, kW, -, N, h)
#: A mean of a signed oscillating quantity (speed, input power) is a small difference of large
#: integrals: its error scales with the quantity's mean magnitude, not with the mean. Such
#: metrics get a floor of CANCEL times that magnitude (mean |M_v theta'| is ~2e4 times the mean
#: input power at e = 0.6).
CANCEL = 1e-10
#: both engines integrate at this tolerance: at the shipped 1e-10 the DOP853 yardstick moves
#: by up to 1e-5 (window P_mav at e = 0.6) when tightened to 1e-12, so it cannot judge 1e-7 there
TIGHT = 1e-12
#: the yardstick's tolerance from e = 0.85 (the step cap's switch, ``_Model.max_step``): there the
#: hull speed sweeps the drag table's nodes (jumps of F_id'') at 1e4 m/s^2 and scipy's error
#: estimate passes steps across a node up to 2e-8 off in p/M_h, which leaves window and steady
#: powers up to 7e-7 off at 1e-12 (against integrations restarted at every node: 4e-8 at 3e-14,
#: but 1.3e-7 at e = 0.95, hence e = 0.95 in test_steady_period_across_the_drag_nodes alone); the
#: compiled engine bounds those steps by the 5th-order estimate (compiled_kernels.dop853)
TIGHT_HIGH_E = 3e-14

CASES = [  # (eccentricity, phase Delta [deg], drag table)
    (0.0, 0.0, "fid4"),
    (0.3, 90.0, "fid0"),
    (0.6, 0.0, "fid0"),
    (0.9, 90.0, "fid4"),
]


def design(e, delta_deg, table):
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    return Design(vessel_mass=7000.0, rotor_mass=500.0, radius=0.1, eccentricity=e, gear_phase=np.pi,
                  phase_delta=math.radians(delta_deg), speed=W,
                  drag=DragCurve.from_csv(root / DATA / f"{table}.csv"),
                  ramp_up=0.3, steady=0.6, ramp_down=0.3, window_start=0.4, window_end=0.4 + 2 * 2 * np.pi / W)


def floors(ref):
    """Absolute floor of each metric: FLOOR, or CANCEL x the oscillating quantity's magnitude."""
    out = dict.fromkeys(METRIC_NAMES, FLOOR)
    run_span = ref.series["time_s"].iloc[-1]
    out["distance_m"] += CANCEL * run_span * np.abs(ref.series["hull_speed_m_s"]).mean()
    for prefix, frame in (("", ref.window), ("steady_", ref.steady)):
        speed = CANCEL * np.abs(frame["hull_speed_m_s"]).mean()
        power = CANCEL * np.abs(frame["power_input_W"]).mean() / 1e3  # kW
        out[prefix + "speed_mean_m_s"] += speed
        out[prefix + "power_mean_kW"] += power
        out[prefix + "power_input_mean_kW"] += power
        out[prefix + "power_forward_kW"] += CANCEL * np.abs(frame["power_drag_W"]).mean() / 1e3
        # an eta divides by P_mav: its floor is its value times P_mav's relative floor
        p_mav = abs(ref.metrics[prefix + "power_mean_kW"])
        for eta in ("eta_paper", "eta_effective"):
            out[prefix + eta] += abs(ref.metrics[prefix + eta]) * power / p_mav
    return out


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"e{c[0]}-d{c[1]:g}-{c[2]}")
def pair(request):
    mp = pytest.MonkeyPatch()
    try:
        d = design(*request.param)
        mp.setattr(reference, "RTOL", TIGHT_HIGH_E if request.param[0] >= 0.85 else TIGHT)
        ref = reference.simulate_reference(d, engine="dop853")
        mp.setattr(reference, "RTOL", TIGHT)
        yield ref, reference.simulate_reference(d, engine="compiled")
    finally:
        mp.undo()


def test_every_metric_agrees_with_dop853(pair):
    ref, comp = pair
    assert ref.status == comp.status == "ok"
    floor = floors(ref)
    # NaN in both is agreement (bearing_life_L10h where the static safety is below 1)
    bad = {name: (ref.metrics[name], comp.metrics[name]) for name in METRIC_NAMES
           if not (abs(comp.metrics[name] - ref.metrics[name]) <= RTOL * abs(ref.metrics[name]) + floor[name]
                   or math.isnan(ref.metrics[name]) and math.isnan(comp.metrics[name]))}
    assert not bad


def test_same_result_shape(pair):
    ref, comp = pair
    assert set(comp.metrics) == set(ref.metrics) == set(METRIC_NAMES)
    assert set(comp.info) == set(ref.info)
    assert (ref.info["engine"], comp.info["engine"]) == ("dop853", "compiled")
    for a, b in ((ref.series, comp.series), (ref.window, comp.window), (ref.steady, comp.steady)):
        assert list(a.columns) == list(b.columns) and a.shape == b.shape
    np.testing.assert_allclose(comp.window["hull_speed_m_s"], ref.window["hull_speed_m_s"], rtol=0, atol=1e-7)
    assert comp.info["window_forward_intervals"] == ref.info["window_forward_intervals"]
    assert comp.info["steady_forward_intervals"] == ref.info["steady_forward_intervals"]


def test_distance_identity(pair):
    # y(t_end) from the integrated y' against int p dt minus the slider offset (motion.hull_displacement)
    _, comp = pair
    assert comp.info["distance_identity_m"] == pytest.approx(comp.metrics["distance_m"], rel=1e-9, abs=1e-9)


def test_run_grid_matches_integration_stopped_there():
    # between the steps' stops the run's grid is the dense output (CompiledEngine.grid): each
    # sample against an integration 1000x tighter that ends exactly at it (linear interpolation
    # between neighbouring samples is up to 3e-4 off here; the 7th-order dense output, 1e-8)
    from vibroopt.simulate.compiled import CompiledEngine

    model = reference._Model(design(0.6, 0.0, "fid0"))
    engine = CompiledEngine(model)
    t = np.linspace(0.0, model.duration, 481)
    states = engine.grid(t, np.zeros(3))
    for k in (37, 160, 299, 480):
        exact = engine.state(0.0, np.zeros(3), t[k], tighten=1e-3)
        np.testing.assert_allclose(states[k], exact, rtol=0, atol=1e-7)


def node_restarted(model, s0, t1, rtol=1e-13):
    """The steady states at t1 by scipy's DOP853 restarted at every node of the (uniform) drag
    table that y' crosses: no step spans a jump of F_id'', the right-hand side is smooth on each."""
    from scipy.integrate import solve_ivp

    x = model.curve.velocity
    assert np.allclose(np.diff(x), x[1] - x[0])

    def crossing(t, s):  # zero at every node (and beyond the table, harmlessly)
        v = model.speed(np.array([t]), np.array([s[0]]), True)[0]
        return math.sin(math.pi * (v - x[0]) / (x[1] - x[0]))

    crossing.terminal = True
    t, s = 0.0, np.asarray(s0, dtype=float)
    while t < t1:
        sol = solve_ivp(model.rhs(True), (t, t1), s, method="DOP853", rtol=rtol, atol=rtol,
                        max_step=model.max_step(), events=crossing)
        if sol.t[-1] - t < 1e-9:  # the node just left behind: past it without the event
            sol = solve_ivp(model.rhs(True), (t, min(t + 1e-8, t1)), s, method="DOP853", rtol=rtol, atol=rtol)
        t, s = sol.t[-1], sol.y[:, -1]
    return s


@pytest.mark.parametrize("case", [(0.95, 0.0, "fid0"), (0.95, 90.0, "fid4")], ids=str)
def test_steady_period_across_the_drag_nodes(case):
    # at e = 0.95 the hull speed sweeps the table's nodes 70 times a period, at up to 4e4 m/s^2:
    # one period at 1e-12 against restarts at each node; DOP853's 8th-order estimate on every
    # step left p/M_h 3.3e-10 and 1.2e-9 off here, the node-aware control 1.8e-11 and 7.2e-11
    from vibroopt.simulate.compiled import CompiledEngine

    model = reference._Model(design(*case))
    mp = pytest.MonkeyPatch()
    mp.setattr(reference, "RTOL", TIGHT)
    try:
        got = CompiledEngine(model).state(0.0, [2.0, 0.0, 0.0], model.period, steady=True)
    finally:
        mp.undo()
    np.testing.assert_allclose(got, node_restarted(model, [2.0, 0.0, 0.0], model.period), rtol=0, atol=2e-10)


def test_failure_is_reported_not_raised():
    d = design(0.3, 0.0, "fid4").replace(speed=np.array([np.nan]))
    r = reference.simulate_reference(d, engine="compiled")
    assert r.status.startswith("failed") and all(math.isnan(v) for v in r.metrics.values())


def test_progress_rises_to_one():
    seen = []
    reference.simulate_reference(design(0.3, 0.0, "fid4"), progress=seen.append, engine="compiled")
    assert seen[-1] == 1.0 and all(b >= a for a, b in zip(seen, seen[1:])) and len(seen) > 10


def test_unknown_engine_is_an_error():
    with pytest.raises(ValueError, match="engine"):
        reference.simulate_reference(design(0.3, 0.0, "fid4"), engine="rk4")
