"""The isolated search's front against the rigid engineering front: docs/figures/isolator-fronts.png.

    vibroopt optimise configs/nsga2-13m-engineering.yaml --out RIGID
    vibroopt optimise configs/nsga2-13m-isolated.yaml --out ISOLATED
    python scripts/isolator_fronts.py RIGID ISOLATED [--out docs/figures/isolator-fronts.png]

Both fronts on the same efficiency, the towing power at the mean speed over the exact input
power: the isolated front's ``steady_eta_input``, the rigid front's F_id(V) V / <P_in> (its
eta_E x P_mav / P_in; over a period P_in = P_mav in the rigid model). eta_E over P_mav would
leave the mount's losses out. Each isolated design is also evaluated with its mount made
rigid (the same decision vector in the rigid search's space, run with the rigid config of
RIGID): the "rigid twins" show what the mount itself changes. Prints the twins' table.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from vibroopt import results
from vibroopt.config import validate_config
from vibroopt.plots.style import _figure, _save
from vibroopt.results import SEARCH_FILES
from vibroopt.search.problem import DesignProblem
from vibroopt.search.variables import design_space

FIGURE = Path(__file__).resolve().parents[1] / "docs" / "figures" / "isolator-fronts.png"
ETA_LABEL = "η = F_id(ẏ_m) ẏ_m / ⟨P_in⟩: towing power over the exact input power [-], maximised"
X_LABEL = "distance after the 40 s drive profile [m], maximised"


def eta_input(table: pd.DataFrame) -> np.ndarray:
    """Towing power at the mean speed over the exact input power, from a front's columns."""
    if "steady_eta_input" in table:
        return table["steady_eta_input"].to_numpy()
    return (table["steady_eta_effective"] * table["steady_power_mean_kW"]
            / table["steady_power_input_mean_kW"]).to_numpy()


def rigid_twins(rigid_dir: Path, mounted: pd.DataFrame) -> pd.DataFrame:
    """The isolated front's designs without the mount, evaluated with the rigid run's config."""
    cfg = validate_config(results.read_json(rigid_dir / "run.json")["config"])
    space = design_space(cfg)
    by_name = {c.split(":", 1)[1]: c for c in mounted.columns if c.startswith("x") and ":" in c}
    X = mounted[[by_name[c.split(":", 1)[1]] for c in space.x_columns()]].to_numpy()
    return DesignProblem(space, cfg.search).evaluate_table(X).table


def plot(rigid_dir: Path, isolated_dir: Path, path: Path) -> Path:
    from matplotlib.colors import LogNorm

    rigid = pd.read_csv(rigid_dir / SEARCH_FILES["pareto"]).sort_values("distance_m")
    mounted = pd.read_csv(isolated_dir / SEARCH_FILES["pareto"]).sort_values("distance_m")
    twins = rigid_twins(rigid_dir, mounted)
    n_eval = [results.read_json(d / SEARCH_FILES["metrics"]).get("info", {}).get("n_eval")
              for d in (rigid_dir, isolated_dir)]
    fig, axes = _figure(1, 1, (8.6, 5.6))
    ax = axes[0, 0]
    ax.plot(rigid["distance_m"], eta_input(rigid), "o-", color="0.35", ms=4, lw=1.0,
            label=f"rigid drive ({len(rigid)} on the front of {n_eval[0]} evaluated)")
    ax.plot(mounted["distance_m"], eta_input(mounted), "-", color="tab:blue", lw=0.8, alpha=0.6)
    sc = ax.scatter(mounted["distance_m"], eta_input(mounted), c=mounted["mount_frequency_ratio"],
                    cmap="coolwarm", norm=LogNorm(vmin=0.01, vmax=1.0), s=26, edgecolors="black",
                    linewidths=0.4, zorder=3,
                    label=f"on isolators ({len(mounted)} on the front of {n_eval[1]} evaluated)")
    ok = twins["status"].eq("ok").to_numpy()
    ax.scatter(twins["distance_m"][ok], eta_input(twins)[ok], marker="x", s=18, color="black", lw=0.7,
               zorder=4, label="the isolated front's designs with the mount made rigid")
    fig.colorbar(sc, ax=ax, label="mount frequency ratio r = ω_m / ω_n  (r → 0: rigid)")
    ax.set_xscale("log")
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel(ETA_LABEL, fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    fig.suptitle("The engineering search's front, rigid and on vibration isolators (same limits, the "
                 "engine's on ⟨P_in⟩; mount force ≤ 500 kN, stroke ≤ 20 mm)", fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = _save(fig, path)
    table = pd.DataFrame({
        "distance_m": mounted["distance_m"].to_numpy(), "eta_input": eta_input(mounted),
        "rigid_distance_m": twins["distance_m"].to_numpy(), "rigid_eta_input": eta_input(twins),
        "stiffness_N_m": mounted["isolator.stiffness_N_m"].to_numpy(),
        "frequency_ratio": mounted["mount_frequency_ratio"].to_numpy(),
        "dissipation_share": mounted["mount_dissipation_share"].to_numpy()})
    with pd.option_context("display.width", 160, "display.max_rows", 500):
        print(table.to_string(float_format=lambda v: f"{v:.4g}"))
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("rigid", type=Path, help="run folder of the rigid engineering search")
    parser.add_argument("isolated", type=Path, help="run folder of the isolated search")
    parser.add_argument("--out", type=Path, default=FIGURE)
    args = parser.parse_args(argv)
    print(plot(args.rigid, args.isolated, args.out))


if __name__ == "__main__":
    main()
