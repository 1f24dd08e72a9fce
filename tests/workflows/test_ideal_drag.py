"""Phase 1 of the two-phase method: the C2 curve family, the casadi model against the fast
simulator and the reference, the refinement (known optimum, never worse than its start),
the command end to end on a tiny config, and the config's one-line errors."""
from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from vibroopt.cli import main
from vibroopt.config import ConfigError, load_config
from vibroopt.data import data_path
from vibroopt.physics.drag import DragCurve
from vibroopt.physics.metrics import warning_counts
from vibroopt.design_flow.smooth_drag import MIN_SLOPE, SmoothDrag
from vibroopt.design_flow.turn import solve_orbit
from vibroopt.design_flow.turn_model import RefineResult, TurnModel
from vibroopt.simulate.design import Design
from vibroopt.simulate.steady import evaluate

K_CAP = 0.5 * 1025.9 * 1.42 * 1.364
KNOTS = [0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0]

IDEAL = {
    "objectives": [{"metric": "steady_eta_effective", "sense": "max"},
                   {"metric": "steady_speed_mean_m_s", "sense": "max"}],
    "machine": {"drive.speed_rpm": {"low": 1500.0, "high": 3000.0}},
    "backward": {"knot_speeds_m_s": KNOTS, "extend_to_m_s": 20.0, "table_step_m_s": 0.25,
                 "cap_fraction_mean_max": 0.6},
    "nsga2": {"population": 12, "generations": 4, "seed": 3},
    "refine": {"targets": 2, "nodes": 48, "max_iter": 150},
    "verify": "none",
}


@pytest.fixture(scope="module")
def drag():
    return SmoothDrag(DragCurve.from_csv(data_path("fid4")), KNOTS, K_CAP)


def paper_design(curve, **kw):
    base = dict(vessel_mass=7000.0, rotor_mass=500.0, radius=0.1, eccentricity=0.5, gear_phase=np.pi,
                speed=3000 * np.pi / 30, drag=curve, ramp_up=0.5, steady=1.0, ramp_down=0.5)
    base.update(kw)
    return Design(**base)


@pytest.fixture
def ideal_config(config_dict, write_config):
    data = copy.deepcopy(config_dict)
    data["drag"] = {"table": "fid4.csv"}
    data["ideal_drag"] = copy.deepcopy(IDEAL)
    return data


# ---------------------------------------------------------------------------------------
# the curve family


def test_family_is_c2_bounded_and_linear_in_its_parameters(drag):
    rng = np.random.default_rng(0)
    C = rng.random((5, drag.J))
    s = np.linspace(0.01, 19.9, 2000)
    for c in C:
        b = drag.backward(s, c)
        assert np.all(b >= drag.lower(s) - 1e-6) and np.all(b <= drag.cap(s) + 1e-6)
    # c = 0 is the lower bound at every speed, c = 1 the cap from the first knot speed on
    # (mu(0) = 0 keeps the curve C2 at v = 0: below s_1 it rises from the lower bound)
    assert np.allclose(drag.backward(s, np.zeros(drag.J)), drag.lower(s), rtol=1e-9, atol=1e-6)
    above = s >= KNOTS[0]
    assert np.allclose(drag.backward(s, np.ones(drag.J))[above], drag.cap(s)[above], rtol=1e-9, atol=1e-6)
    # linear in c: the tabulation is an affine map
    f = drag.tabulate(C)
    f0, f1 = drag.tabulate(np.zeros(drag.J)), drag.tabulate(np.eye(drag.J))
    assert np.allclose(f, f0 + C @ (f1 - f0), rtol=1e-10, atol=1e-6)
    # C2 across every breakpoint: v = 0, the knot speeds, the fit's knots, the end of mu
    c = C[0]
    points = np.concatenate([[0.0], -np.array(KNOTS), drag.forward.knots[drag.forward.knots < 19],
                             -drag.forward.knots[drag.forward.knots < 19]])
    h = 1e-4

    def second(y):
        f = drag.force(np.array([y - h, y, y + h]), c)
        return (f[0] - 2 * f[1] + f[2]) / h**2

    for x in points:
        # a jump of F'' at x would stay as the offset shrinks; for a C2 curve it shrinks with it
        jumps = [abs(second(x + d) - second(x - d)) for d in (20 * h, 10 * h)]
        scale = 1.0 + abs(second(x + 20 * h))
        assert jumps[1] <= 0.6 * jumps[0] + 1e-3 * scale + 5.0, f"F'' jumps at {x}: {jumps}"
    # the monotonicity margin is what the tabulation sees
    cm = np.full(drag.J, 0.5)
    assert drag.min_slope(cm[None])[0] >= MIN_SLOPE
    DragCurve(drag.grid, drag.tabulate(cm)[0])  # a valid drag curve


def test_casadi_model_agrees_with_the_fast_simulator_and_the_reference(drag):
    from vibroopt.simulate.reference import simulate_reference

    c = np.array([0.2, 0.9, 1.0, 0.7, 0.5, 0.3, 0.2])
    curve = drag.curve(c)
    design = paper_design(curve)
    model = TurnModel(design, drag, n=96)
    z, ok = model.orbit(c)
    assert ok
    speed, power, eta = model.metrics(z, c)
    # the same equations in numpy, same nodes: identical
    o = solve_orbit(design, lambda y: drag.force(y, c), 96)
    assert speed == pytest.approx(o.speed, rel=1e-9)
    assert power == pytest.approx(o.power, rel=1e-9)
    fast = evaluate(design, transient=False).iloc[0]
    assert speed == pytest.approx(fast["steady_speed_mean_m_s"], rel=2e-3)
    assert eta == pytest.approx(fast["steady_eta_effective"], rel=3e-3)
    ref = simulate_reference(design).metrics
    assert speed == pytest.approx(ref["steady_speed_mean_m_s"], rel=1e-3)
    assert power / 1e3 == pytest.approx(ref["steady_power_mean_kW"], rel=1e-3)
    assert eta == pytest.approx(ref["steady_eta_effective"], rel=2e-3)


# ---------------------------------------------------------------------------------------
# the refinement


def test_refinement_finds_the_known_optimum_on_the_bounds(drag):
    """Mean speed rises with backward drag at every speed: its maximum is the cap itself,
    every cap fraction at its upper bound."""
    design = paper_design(drag.curve(np.full(drag.J, 0.3)))
    model = TurnModel(design, drag, n=48)
    res = model.refine(np.full(drag.J, 0.3), objective="steady_speed_mean_m_s")
    assert res.success
    assert np.all(res.c > 1 - 1e-6), res.c
    z, ok = model.orbit(np.ones(drag.J))
    assert res.speed == pytest.approx(model.metrics(z, np.ones(drag.J))[0], rel=1e-8)
    assert res.speed > res.start_speed


def test_refinement_is_never_worse_than_its_start(ideal_config, write_config):
    from vibroopt.search import front as fr
    from vibroopt.workflows.ideal_drag import prepare, refine_front

    prep = prepare(write_config(ideal_config))
    X = prep.space.sample(40, np.random.default_rng(5))
    table, _, _ = prep.problem.evaluate_table(X)
    front = fr.pareto_front(table.assign(eval_index=np.arange(len(table))), prep.problem.objectives,
                            prep.space.x_columns()).reset_index(drop=True)
    assert len(front) >= 1
    targets = [float(front["steady_speed_mean_m_s"].median())]

    def worse(c0, m0, **kw):  # a "solver" that returns the lower bound: slower and worse
        return RefineResult(c=np.zeros_like(c0), machine=np.asarray(m0), speed=np.nan, eta=np.nan,
                            power_kW=np.nan, success=True, status="fake", iterations=0, wall_time_s=0.0)

    bad = refine_front(prep, front, targets=targets, solve=worse)
    assert not bad.rows["accepted"].any()
    for k, row in bad.rows.iterrows():
        start = front.iloc[int(row["start_index"])]
        assert bad.designs.iloc[k]["steady_eta_effective"] == start["steady_eta_effective"]
        assert np.array_equal(bad.X[k], start[prep.space.x_columns()].to_numpy(float))

    good = refine_front(prep, front, targets=targets)
    for k, row in good.rows.iterrows():
        if row["kind"] == "epsilon":
            assert row["returned_steady_eta_effective"] >= row["start_steady_eta_effective"]
        else:
            assert row["returned_steady_speed_mean_m_s"] >= row["start_steady_speed_mean_m_s"]
    assert good.rows["accepted"].any()  # IPOPT does improve on a random front


# ---------------------------------------------------------------------------------------
# the command


def test_ideal_drag_command_writes_targets_that_simulate(ideal_config, write_config, tmp_path, capsys):
    path = write_config(ideal_config)
    out = tmp_path / "run"
    assert main(["ideal-drag", str(path), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "hypervolume" in text and "epsilon-constraint" in text
    for name in ("run.json", "history.parquet", "pareto.csv", "refined.csv", "eps_front.csv", "curves.csv",
                 "ideal_drag_curves.png", "ideal_drag_fronts.png"):
        assert (out / name).is_file(), name
    # no hull: no propeller baseline, in the folder, the summary or the explorer page
    assert not (out / "propeller.csv").exists() and "eta_D" not in text
    assert '"propeller":null' in (out / "explorer.html").read_text(encoding="utf-8")
    # the warnings line counts the codes of every evaluated design, of the front and of the targets
    [line] = [row for row in text.splitlines() if row.startswith("warnings (")]
    tables = [pd.read_parquet(out / "history.parquet"), pd.read_csv(out / "pareto.csv", keep_default_na=False),
              pd.read_csv(out / "eps_front.csv", keep_default_na=False)]
    counts = [warning_counts(t["warnings"]) for t in tables]
    assert line.startswith("warnings (evaluated / front / eps_front): ")
    assert line.endswith("none") == (not counts[0])
    for code in counts[0]:
        assert f"{code}: " + " / ".join(str(c.get(code, 0)) for c in counts) in line
    eps = pd.read_csv(out / "eps_front.csv")
    target = out / "targets" / f"{eps['target_id'].iloc[0]}.yaml"
    cfg = load_config(target)  # the exported design config, with its exported drag table
    curve = DragCurve.from_csv(out / "targets" / f"{eps['target_id'].iloc[0]}.csv")
    assert curve.velocity[0] == -20.0 and curve.velocity[-1] == 20.0
    m = evaluate(cfg.to_design(), transient=False).iloc[0]
    assert m["steady_eta_effective"] == pytest.approx(eps["steady_eta_effective"].iloc[0], rel=1e-6)
    # a rerun is refused without --force and replaces the folder with it
    assert main(["ideal-drag", str(path), "--out", str(out)]) == 2
    assert main(["ideal-drag", str(path), "--out", str(out), "--force"]) == 0


@pytest.mark.parametrize("change, message", [
    (lambda d: d["ideal_drag"]["backward"].update(knot_speeds_m_s=[1.0, 2.0, 3.0]),
     "ideal_drag.backward.knot_speeds_m_s: "),
    (lambda d: d["ideal_drag"]["backward"].update(knot_speeds_m_s=[0.5, 1, 3, 2, 4, 6]),
     "ideal_drag.backward.knot_speeds_m_s[3]: knot speeds must increase"),
    (lambda d: d["ideal_drag"]["objectives"][1].update(metric="distance_m"),
     "ideal_drag.objectives[1].metric: must be a steady-state metric"),
    (lambda d: d["ideal_drag"]["machine"].update({"rotor.n_split": {"low": 1, "high": 4}}),
     "ideal_drag.machine.rotor.n_split: not a free machine parameter"),
    (lambda d: d["ideal_drag"]["machine"].update({"gear.eccentricity": {"low": 0.2, "high": 1.2}}),
     "ideal_drag.machine.gear.eccentricity.high: must be <= 0.95"),
    (lambda d: d["ideal_drag"].update(colour="red"), "ideal_drag.colour: unknown key"),
])
def test_config_errors_are_one_line_with_the_key(ideal_config, write_config, change, message):
    change(ideal_config)
    with pytest.raises(ConfigError) as err:
        load_config(write_config(ideal_config))
    assert message in str(err.value)
    assert "\n" not in str(err.value)


# ---------------------------------------------------------------------------------------
# the propeller beside the fronts


def _propeller_lines(ax, propeller):
    """The axes' lines whose points are rows of propeller.csv's (speed, eta_D), each >= 2 points."""
    speed, eta = propeller["speed_m_s"].to_numpy(float), propeller["eta_D"].to_numpy(float)
    found = []
    for line in ax.get_lines():
        x, y = (np.asarray(d, dtype=float) for d in line.get_data())
        if x.size < 2 or not np.all(np.isin(x, speed)):
            continue
        if np.allclose(y, eta[np.searchsorted(speed, x)], rtol=0, atol=0, equal_nan=True):
            found.append(x)
    return found


def test_with_hull_the_run_writes_the_propeller_and_draws_its_eta_d_over_the_fronts(
        ideal_config, write_config, tmp_path, capsys, monkeypatch):
    import matplotlib.figure

    from vibroopt.plots.ideal_drag import plot_ideal_drag_fronts

    ideal_config["hull"] = "hull-13m.yaml"  # not beside the config: the shipped one
    ideal_config["ideal_drag"]["nsga2"].update(population=8, generations=2)
    out = tmp_path / "run"
    assert main(["ideal-drag", str(write_config(ideal_config)), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    propeller = pd.read_csv(out / "propeller.csv")
    assert {"speed_m_s", "eta_D", "power_delivered_kW", "valid"} <= set(propeller.columns)
    assert np.all(np.diff(propeller["speed_m_s"]) > 0)
    ok = np.isfinite(propeller["eta_D"])
    assert ok.any() and np.all((propeller["eta_D"][ok] > 0) & (propeller["eta_D"][ok] < 1))

    # the summary: each refined target's eta_E beside eta_D at its own mean speed, interpolated in propeller.csv
    eps = pd.read_csv(out / "eps_front.csv")
    for _, row in eps.iterrows():
        [line] = [ln for ln in text.splitlines() if ln.strip().startswith(row["target_id"]) and "eta_D" in ln]
        v = row["steady_speed_mean_m_s"]
        d = np.interp(v, propeller["speed_m_s"][ok], propeller["eta_D"][ok])
        assert f"eta_E {row['steady_eta_effective']:.3g}" in line and f"eta_D {d:.3g}" in line
    assert any(ln.strip().startswith("NSGA-II knee") and "eta_D" in ln for ln in text.splitlines())
    # the fronts' forward branch is the table's, not the propeller's resistance method: said so
    assert "forward branch: the config's drag table (fid4.csv), not holtrop_1984" in text
    # with both resistances at the knee's speed: the table's and Holtrop's (from their own modules)
    from vibroopt import propulsion as pr
    from vibroopt.config.hull import hull_objects

    at = __import__("json").loads((out / "run.json").read_text())["summary"]["propeller"]["forward_resistance_at_knee"]
    hull, water, _ = hull_objects(load_config(write_config(ideal_config)))
    v = at["speed_m_s"]
    assert at["table_N"] == pytest.approx(DragCurve.from_csv(data_path("fid4"))(np.array([v]))[0], rel=1e-12)
    assert at["method_N"] == pytest.approx(pr.resistance("holtrop_1984", hull, water, np.array([v]))["total_N"][0],
                                           rel=1e-12)
    # and P_D = R V / eta_D of all the screws at that speed (propeller.csv, between its rows)
    p_d = np.interp(v, propeller["speed_m_s"][ok], propeller["power_delivered_kW"][ok])
    eta_d = np.interp(v, propeller["speed_m_s"][ok], propeller["eta_D"][ok])
    assert p_d == pytest.approx(at["method_N"] * v / eta_d / 1e3, rel=0.03)

    # the fronts figure: a line on the propeller's (speed, eta_D) rows, over the fronts' speed range
    figures = []
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", lambda self, *a, **k: figures.append(self))
    plot_ideal_drag_fronts(out, path=tmp_path / "fronts.png")
    [ax] = figures[0].axes
    drawn = _propeller_lines(ax, propeller)
    assert drawn, "no line with propeller.csv's eta_D"
    x = np.concatenate(drawn)
    lo, hi = eps["steady_speed_mean_m_s"].min(), eps["steady_speed_mean_m_s"].max()
    assert x.min() <= lo and x.max() >= hi

    # the explorer page carries the propeller rows
    page = (out / "explorer.html").read_text(encoding="utf-8")
    assert '"propeller":{"speed_m_s":[' in page

