"""``TurnModel``: its casadi equations against the numpy turn and the fast simulator, the
refinement's guarantees (a true orbit, the constraints met, never worse than a feasible
start) and failed solves reported as failed."""
from __future__ import annotations

import numpy as np
import pytest

from vibroopt.design_flow.smooth_drag import SmoothDrag
from vibroopt.design_flow.turn import machine_params, solve_orbit, turn_geometry
from vibroopt.design_flow.turn_model import TurnModel
from vibroopt.physics.drag import DragCurve
from vibroopt.simulate.design import Design
from vibroopt.simulate.steady import evaluate

#: 1/2 rho C_D A [N s^2/m^2] of a flat-plate cap (sea water, C_D 1.42, 1.364 m^2)
K_CAP = 0.5 * 1025.9 * 1.42 * 1.364
#: a quadratic hull: F = 500 v^2 forward, twice that backward [N]
TABLE_V = np.linspace(-8.0, 8.0, 17)
TABLE_F = np.where(TABLE_V > 0, 500.0, 1000.0) * TABLE_V * np.abs(TABLE_V)
KNOTS = [1.0, 3.0, 6.0]
NODES = 24
C = np.array([0.6, 0.8, 0.4])
RPM = np.pi / 30.0


@pytest.fixture(scope="module")
def drag():
    return SmoothDrag(DragCurve(TABLE_V, TABLE_F), KNOTS, K_CAP)


def paper_design(curve, **kw):
    base = dict(vessel_mass=7000.0, rotor_mass=500.0, radius=0.1, eccentricity=0.5, gear_phase=np.pi,
                speed=3000 * RPM, drag=curve, ramp_up=0.5, steady=1.0, ramp_down=0.5)
    base.update(kw)
    return Design(**base)


@pytest.fixture(scope="module")
def free_model(drag):
    """Drive speed and mass ratio free: the machine enters through the model's symbols."""
    return TurnModel(paper_design(drag.curve(C)), drag, free=("speed", "mass_ratio"),
                     bounds=[(1500 * RPM, 3000 * RPM), (10.0, 20.0)], n=NODES)


def test_casadi_equations_vanish_on_the_numpy_orbit(drag, free_model):
    """The numpy orbit of the same machine, built independently as a Design, solves the
    model's n + 1 equations with the machine passed as free values."""
    m = np.array([2500 * RPM, 16.0])
    design = paper_design(drag.curve(C), speed=2500 * RPM, vessel_mass=16.0 * 500.0)
    o = solve_orbit(design, lambda y: drag.force(y, C), NODES)
    assert o.converged
    p = machine_params(design)
    q1 = turn_geometry(p, NODES)["q1"]
    V = o.y - o.ripple + p["speed"] * q1 / p["inertia"]  # y = V + r - omega q1 / M_h on every node
    assert np.ptp(V) < 1e-9 * (1 + abs(V[0]))
    z = np.concatenate([[V.mean()], o.ripple])
    residual = np.asarray(free_model._res_fn(z, C, m)).ravel()
    assert np.max(np.abs(residual)) < 1e-8
    speed, power, _ = free_model.metrics(z, C, m)
    assert speed == pytest.approx(o.speed, rel=1e-10)
    assert power == pytest.approx(o.power, rel=1e-10)
    # and the model's own Newton solve lands on the same orbit
    z2, ok = free_model.orbit(C, m)
    assert ok
    assert free_model.metrics(z2, C, m)[0] == pytest.approx(o.speed, rel=1e-9)


def test_turn_average_agrees_with_the_fast_simulator(drag, free_model):
    """The fast simulator's steady metrics (96 nodes and peak refinement) on the tabulated
    curve: the same steady state, the model within the error of its coarser nodes."""
    m = np.array([3000 * RPM, 14.0])
    design = paper_design(drag.curve(C), vessel_mass=14.0 * 500.0)
    fast = evaluate(design, transient=False).iloc[0]
    fine = solve_orbit(design, lambda y: drag.force(y, C), 96)
    assert fine.speed == pytest.approx(fast["steady_speed_mean_m_s"], rel=1e-3)
    assert fine.power / 1e3 == pytest.approx(fast["steady_power_mean_kW"], rel=1e-3)
    z, ok = free_model.orbit(C, m)
    assert ok
    speed, power, eta = free_model.metrics(z, C, m)
    assert speed == pytest.approx(fast["steady_speed_mean_m_s"], rel=5e-3)
    assert power / 1e3 == pytest.approx(fast["steady_power_mean_kW"], rel=5e-3)
    assert eta == pytest.approx(fast["steady_eta_effective"], rel=1e-2)


@pytest.fixture(scope="module")
def limited(drag):
    """Efficiency against a speed target, under a power limit and a budget on the mean
    cap fraction."""
    design = paper_design(drag.curve(C))
    probe = TurnModel(design, drag, n=NODES)
    z, ok = probe.orbit(C)
    assert ok
    speed, power, eta = probe.metrics(z, C)
    limit_kW = 1.3 * power / 1e3
    model = TurnModel(design, drag, free=("speed",), bounds=[(1500 * RPM, 3000 * RPM)], n=NODES,
                      constraints={"engine_power_max_kW": limit_kW}, margin=0.005)
    model.add_linear_constraint(np.full(drag.J, 1.0 / drag.J), -np.inf, 0.7)
    return model, speed, eta, limit_kW


def test_refinement_is_a_true_orbit_within_its_constraints_and_never_worse(limited):
    model, speed0, eta0, limit_kW = limited
    target = 0.9 * speed0  # the start (mean c 0.6, power 1/1.3 of the limit) is feasible
    res = model.refine(C, [3000 * RPM], target=target, objective="steady_eta_effective", max_iter=200)
    assert res.success, res.status
    assert res.start_eta == pytest.approx(eta0, rel=1e-9)
    assert res.eta >= res.start_eta - 1e-9
    assert res.speed >= target * (1 - 1e-7)
    assert res.power_kW <= limit_kW * (1 - 0.005) * (1 + 1e-7)
    assert res.c.mean() <= 0.7 + 1e-9 and np.all((res.c >= 0) & (res.c <= 1))
    assert 1500 * RPM - 1e-9 <= res.machine[0] <= 3000 * RPM + 1e-9
    # the reported figures are those of the orbit of the returned parameters
    z, ok = model.orbit(res.c, res.machine)
    assert ok
    s, pw, e = model.metrics(z, res.c, res.machine)
    assert (s, pw / 1e3, e) == pytest.approx((res.speed, res.power_kW, res.eta), rel=1e-6)


def test_an_unfinished_solve_is_reported_as_failed(limited):
    model, speed0, _, _ = limited
    res = model.refine(C, [3000 * RPM], target=0.9 * speed0, max_iter=1)
    assert not res.success
    assert res.status == "Maximum_Iterations_Exceeded"
    assert res.iterations == 1


def test_an_error_inside_the_solver_keeps_the_start_and_is_failed(limited):
    model, _, _, _ = limited

    def broken(**kw):
        raise RuntimeError("Error in Function::call for 'refine' [IpoptInterface] at .../casadi/core/function.cpp")

    key = ("steady_eta_effective", 7, 1e-8)
    model._solver(*key)
    model._solvers[key] = (broken, *model._solvers[key][1:])
    c0 = np.array([0.6, 1.4, -0.2])  # clipped into [0, 1] first
    res = model.refine(c0, [2800 * RPM], max_iter=7, tol=1e-8)
    assert not res.success and res.status.startswith("error: ") and res.iterations == -1
    np.testing.assert_array_equal(res.c, np.clip(c0, 0.0, 1.0))
    np.testing.assert_array_equal(res.machine, [2800 * RPM])
    assert res.eta == pytest.approx(res.start_eta, rel=1e-9)


def test_the_stop_hook_ends_the_solve_at_the_iteration_it_asks_and_changes_nothing_else(drag, limited):
    model, speed0, _, limit_kW = limited
    design = paper_design(drag.curve(C))
    asked = []

    def stop_after(k):
        return lambda: asked.append(1) or len(asked) > k

    kw = dict(free=("speed",), bounds=[(1500 * RPM, 3000 * RPM)], n=NODES,
              constraints={"engine_power_max_kW": limit_kW}, margin=0.005)
    args = dict(target=0.9 * speed0, objective="steady_eta_effective", max_iter=200)
    free_run = model.refine(C, [3000 * RPM], **args)
    never = TurnModel(design, drag, stop=lambda: False, **kw)
    never.add_linear_constraint(np.full(drag.J, 1.0 / drag.J), -np.inf, 0.7)
    same = never.refine(C, [3000 * RPM], **args)
    assert same.status == free_run.status and same.iterations == free_run.iterations
    np.testing.assert_array_equal(same.c, free_run.c)
    stopping = TurnModel(design, drag, stop=stop_after(2), **kw)
    stopping.add_linear_constraint(np.full(drag.J, 1.0 / drag.J), -np.inf, 0.7)
    res = stopping.refine(C, [3000 * RPM], **args)
    assert free_run.iterations > 2
    # asked after iterations 0, 1, 2: the third answer stops it
    assert res.status == "User_Requested_Stop" and not res.success and res.iterations == 2 and len(asked) == 3
