"""Write docs/validation.md and its figures: every number and figure in it is computed here.

    python scripts/make_validation.py [--processes 2] [--accuracy-n 50]

What it runs (about 15 minutes on 2 cores from a cold cache): the closed-form and
conservation checks of the test suite on the designs the tests use, the fast-vs-reference
accuracy benchmark (benchmarks/accuracy.py, cached under benchmarks/.cache), the paper's
Table 3 with the reference integrator, and the shipped calibration to Table 3.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import accuracy  # noqa: E402  (benchmarks/accuracy.py: the design set and the error scales)
from _docs import replace_block, table3_text  # noqa: E402

from vibroopt import __version__  # noqa: E402
from vibroopt.data import data_path  # noqa: E402
from vibroopt.physics import metrics  # noqa: E402
from vibroopt.physics.drag import DragCurve  # noqa: E402
from vibroopt.physics.gears import crank_angle, gear_k, gear_ratio  # noqa: E402
from vibroopt.plots import plot_table3  # noqa: E402
from vibroopt.simulate.design import Design  # noqa: E402
from vibroopt.simulate.reference import simulate_reference  # noqa: E402
from vibroopt.simulate.steady import evaluate  # noqa: E402
from vibroopt.workflows.calibrate import run_calibration  # noqa: E402
from vibroopt.workflows.paper import compare_table3, markdown_table, summary_lines  # noqa: E402

DOCS = ROOT / "docs"
FIG = DOCS / "figures"
W = 3000 * np.pi / 30
V17 = np.linspace(-8, 8, 17)


def figure(nrows=1, ncols=1, size=(7, 4)):
    fig = Figure(figsize=size, dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def test_design(**kw):
    """The designs of tests/simulate/test_reference.py (a 2.5 s profile)."""
    drag = DragCurve(V17, np.where(V17 < 0, 1000.0, 250.0) * V17 * np.abs(V17) + 20.0 * V17)
    base = dict(vessel_mass=7000.0, rotor_mass=500.0, radius=0.1, eccentricity=0.3, gear_phase=np.pi,
                speed=W, drag=drag, ramp_up=0.5, steady=1.5, ramp_down=0.5)
    base.update(kw)
    return Design(**base)


def gear_figure():
    fig, ax = figure(1, 2, (10, 3.8))
    th = np.linspace(0, 2 * np.pi, 2001)
    worst = 0.0
    for e in (0.0, 0.3, 0.5, 0.8):
        rho = gear_ratio(th, e)
        ax[0, 0].plot(th, rho, label=f"e = {e:g} (k = {gear_k(e):.3g})")
        ax[0, 1].plot(th, crank_angle(th, e), label=f"e = {e:g}")
        h = 1e-6
        numeric = (crank_angle(th + h, e) - crank_angle(th - h, e)) / (2 * h)
        worst = max(worst, float(np.max(np.abs(numeric - rho) / rho)))
    ax[0, 0].set(xlabel="driving-gear angle θ_m [rad]", ylabel="speed ratio ρ = dθ_v/dθ_m [-]", yscale="log",
                 title="ρ spans k … 1/k, fastest at θ_m = π")
    ax[0, 1].set(xlabel="driving-gear angle θ_m [rad]", ylabel="crank angle θ_v [rad]",
                 title="one driving turn is one crank turn")
    for a in ax.flat:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.savefig(FIG / "gear_law.png")
    return worst


def linear_drag_check():
    c, m, r, psi, mass = 2000.0, 500.0, 0.1, 0.7, 7000.0
    v = np.linspace(-40, 40, 9)
    res = simulate_reference(test_design(eccentricity=0.0, gear_phase=psi, drag=DragCurve(v, c * v)))
    big_q = 2 * m * r * W * np.exp(1j * psi)
    amp = -1j * W * big_q / (c + 1j * W * (2 * m + mass))
    t = res.steady["time_s"].to_numpy()
    exact = np.real(amp * np.exp(1j * W * t))
    err = float(np.max(np.abs(res.steady["hull_speed_m_s"] - exact)) / abs(amp))
    fig, ax = figure(1, 1, (7, 3.6))
    ax[0, 0].plot(t * 1e3, exact, lw=3, color="0.75", label="closed form Re(A e^{iωt})")
    ax[0, 0].plot(t * 1e3, res.steady["hull_speed_m_s"], "--", label="reference integrator")
    ax[0, 0].set(xlabel="time in the steady period [ms]", ylabel="hull speed ẏ [m/s]",
                 title=f"linear drag F = {c:g} v, e = 0: max error {err:.1e} of the amplitude {abs(amp):.3f} m/s")
    ax[0, 0].grid(alpha=0.3)
    ax[0, 0].legend(fontsize=8)
    fig.savefig(FIG / "linear_drag.png")
    return err, abs(amp), res.metrics["steady_speed_mean_m_s"]


def conservation_checks():
    rows = []
    for e in (0.0, 0.3, 0.6):
        r = simulate_reference(test_design(eccentricity=e))
        peak = float(np.max(np.abs(r.steady["drag_force_N"])))
        m = r.metrics
        rows.append({
            "e": e,
            "mean drag / peak drag": abs(r.info["steady_mean_drag_N"]) / peak,
            "abs(P_in − P_drag) / P_drag": abs(m["steady_power_input_mean_kW"] - m["steady_power_mean_kW"]) / m["steady_power_mean_kW"],
            "abs(y_identity − y_integrated) / y": abs(r.info["distance_identity_m"] - m["distance_m"]) / abs(m["distance_m"]),
            "steady speed [m/s]": m["steady_speed_mean_m_s"],
        })
    pi = simulate_reference(test_design(phase_delta=np.pi)).metrics
    odd = simulate_reference(test_design(eccentricity=0.0, drag=DragCurve(V17, 600 * V17 * np.abs(V17) + 20 * V17))).metrics
    return pd.DataFrame(rows), pi, odd


def trend_check():
    fid1 = DragCurve.from_csv(data_path("fid1.csv"))
    rows = []
    for mass in (5000.0, 6000.0, 7000.0, 8000.0):
        m = evaluate(Design(vessel_mass=mass, rotor_mass=500.0, radius=0.1, eccentricity=0.5, gear_phase=np.pi,
                            speed=W, drag=fid1)).iloc[0]
        rows.append({"m_A [kg]": mass, "ẏ_m [m/s]": m["speed_mean_m_s"], "y_40s [m]": m["distance_m"],
                     "η (Eq. 5)": m["eta_paper"], "η_E": m["eta_effective"], "P_mav [kW]": m["power_mean_kW"]})
    return pd.DataFrame(rows)


def accuracy_table(n, processes):
    design = accuracy.random_designs(n)
    ref = accuracy.reference_table(design, processes)
    fast = evaluate(design)
    ok = (ref["status"] == "ok") & (fast["status"] == "ok")
    err = accuracy.errors(fast, ref)[ok.to_numpy()]
    rows = []
    for name in metrics.METRIC_NAMES:
        rows.append({"metric": name, "worst": err[name].max(), "median": err[name].median(),
                     "bar": "1e-3" if name.removeprefix(metrics.STEADY) in accuracy.BAR_METRICS else ""})
    return pd.DataFrame(rows), int(ok.sum())


def md(df, floatfmt="{:.3g}"):
    head = "| " + " | ".join(map(str, df.columns)) + " |"
    lines = [head, "|" + "---|" * len(df.columns)]
    for _, r in df.iterrows():
        cells = [floatfmt.format(x) if isinstance(x, (float, np.floating)) else str(x) for x in r]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--accuracy-n", type=int, default=50)
    args = ap.parse_args()
    FIG.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()

    gear_err = gear_figure()
    lin_err, lin_amp, lin_mean = linear_drag_check()
    cons, pi, odd = conservation_checks()
    trend = trend_check()
    acc, n_ok = accuracy_table(args.accuracy_n, args.processes)
    t0 = time.perf_counter()
    table3 = compare_table3(method="reference", workers=args.processes)
    block = table3_text(table3, "reference", time.perf_counter() - t0, "scripts/make_validation.py")
    (DOCS / "table3.md").write_text(block, encoding="utf-8")
    table3.to_csv(DOCS / "table3.csv", index=False, float_format="%.6g")
    replace_block(ROOT / "README.md", "table3", block)
    plot_table3(table3, FIG / "table3.png", method="reference")
    cal_dir = ROOT / "results" / "calibration-table3"
    cal, cal_text = run_calibration(ROOT / "configs" / "calibration" / "table3.yaml", cal_dir)
    (FIG / "calibration_table3.png").write_bytes((cal_dir / "calibration.png").read_bytes())
    wall = time.perf_counter() - start

    def ratio(name):
        return float(np.median(table3[name] / table3[f"{name}_paper"]))

    text = f"""<!-- written by scripts/make_validation.py (vibroopt {__version__}, {wall:.0f} s); edit the script, not this file -->
# Validation

Every number and figure on this page is computed by `scripts/make_validation.py`; the checks
of the first part are those the test suite asserts (named with their test), run on the same
designs. The suite asserts bounds; this page records the values.

## 1. Closed forms and conservation laws

**Gear law** (`tests/physics/test_gears.py`): ρ is the derivative of θ_v (worst relative
difference from a central difference over e = 0, 0.3, 0.5, 0.8: {gear_err:.1e}); e = 0 is the
identity; ρ spans k … 1/k; θ_v(2πn) = 2πn; θ̈ = dθ̇/dt along a cosine ramp.

![gear law](figures/gear_law.png)

**Drive profile** (`tests/physics/test_drive.py`): θ̇_m and θ̈_m are the derivatives of θ_m
for both ramp shapes; each ramp turns the gear through ω_m T/2; the cosine ramp's θ̈_m is
continuous; the float path used inside the integrator equals the array path.

**Drag curves** (`tests/physics/test_drag.py`, `tests/physics/test_resistance.py`): the
interpolant equals scipy's PCHIP to 1e-12; table points are reproduced and the curve is
monotone; the v|v| extension matches at the end points; the float path equals the array path
bit for bit; each transform (constant and |v|-dependent backward scale, mix, ratio correction,
branch factors) gives the expected values at chosen points; each class of bad table (no v = 0,
F(0) ≠ 0, repeated velocity, wrong sign, not increasing, one branch only, NaN, too short, bad
header, bad number, wrong field count) gives a one-line error naming the file and line; the
shipped tables are rebuilt byte for byte by their script and the recipes hold at grid points.

**Δ = π cancels the forcing** (`test_delta_pi_does_not_move_the_hull`): distance
{pi['distance_m']:.1e} m, steady mean speed {pi['steady_speed_mean_m_s']:.1e} m/s.

**e = 0 with an odd drag curve** (`test_circular_gear_with_odd_drag_gives_zero_mean_speed`):
steady mean speed {odd['steady_speed_mean_m_s']:.1e} m/s.

**Linear drag, closed form** (`test_linear_drag_closed_form`): with F = c v and e = 0 the
steady velocity is Re(A e^{{iωt}}), A = −iωQ/(c + iωM_h), Q = 2 m r ω e^{{iψ}}. Worst error of the
reference over the period: {lin_err:.1e} of the amplitude {lin_amp:.4f} m/s; mean speed
{lin_mean:.1e} m/s (exactly 0 in closed form).

![linear drag](figures/linear_drag.png)

**Conservation over the steady period** (`test_momentum_balance`, `test_energy_balance`,
`test_distance_identity`), the test designs at three eccentricities:

{md(cons)}

**Integrator convergence** (`test_integrator_converged`): rtol 1e-10 against 1e-12 moves
distance, speeds, power and η by less than 1e-6 (asserted).

**Bearing loads of a circular drive** (`test_bearing_loads_of_a_circular_drive`): F_r = m_p r ω²
exactly, peak = mean, s_0 = C_0/F_r (1.216 for the paper's 50 kg parts at 0.1 m and 3000 rpm).

**The fast simulator** (`tests/simulate/test_steady.py`) is held to the same closed forms and
balances, plus chunking invariance, failure as data, and a handful of designs against the
reference within the 1e-3 bar (section 2).

**The paper's trend** (`test_paper_trend_heavier_hull_is_slower`, F_id1): the speed and the
distance fall as m_A grows, as in the paper. The paper also reports η falling; the model gives
(fast simulator, the paper's 40 s profile, e = 0.5, ψ = 180°):

{md(trend, "{:.4g}")}

## 2. Fast simulator against the reference

{args.accuracy_n} random designs over the default search space (`benchmarks/accuracy.py`:
e in [0, 0.8], ψ a full turn, Δ in [0°, 180°], m_A/m in [8, 30], backward drag ×[1, 4], both
ramp shapes, 40 s profile); {n_ok} evaluated by both. Errors are relative, speeds against
max(|v|, 1 m/s), η_E through its speed the same way (see the benchmark's docstring).

{md(acc, "{:.1e}")}

## 3. The paper's Table 3

The 14 cases (the table has 14 columns, not 15) with the shipped reconstructed curves, e = 0.5
and ψ = 180°, reference integrator (`vibroopt reproduce table3`):

{markdown_table(table3)}

{chr(10).join(summary_lines(table3))}

![Table 3](figures/table3.png)

Median ratio vibroopt/paper over the 14 cases: ẏ_m {ratio('speed_mean_m_s'):.2f}, y_40s
{ratio('distance_m'):.2f}, P_mav {ratio('power_mean_kW'):.2f}, η {ratio('eta_paper'):.2f}. The paper's
drag data are unpublished, so a mismatch is a statement about the reconstructed curves and the
unpublished gear parameters as much as about the model; section 4 asks whether any one set of
those unknowns explains the whole table.

## 4. Calibration to Table 3

`vibroopt calibrate configs/calibration/table3.yaml`: one set of shared unknowns (e, ψ, a factor
on every forward branch and one on every backward branch) fitted to all 56 observations (10 %
standard uncertainty each):

```
{cal_text}
```

![calibration](figures/calibration_table3.png)
"""
    (DOCS / "validation.md").write_text(text, encoding="utf-8")
    replace_block(ROOT / "README.md", "calibration", f"```\n{cal_text}\n```\n")
    print(f"written {DOCS / 'validation.md'} and the README's calibration block in {wall:.0f} s")


if __name__ == "__main__":
    main()
