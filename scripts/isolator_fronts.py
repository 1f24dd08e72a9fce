"""The isolated search's front against the rigid engineering front: docs/figures/isolator-fronts.png.

    vibroopt optimise configs/nsga2-13m-engineering.yaml --out RIGID
    vibroopt optimise configs/nsga2-13m-isolated.yaml --out ISOLATED
    python scripts/isolator_fronts.py RIGID ISOLATED [--out docs/figures/isolator-fronts.png]

Both fronts on the same efficiency, the towing power at the mean speed over the exact input
power: the isolated front's ``steady_eta_input``, the rigid front's eta_E (over a period
P_in = P_mav in the rigid model, to 1e-5). eta_E over P_mav would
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
from vibroopt.plots.resonance import plot_fronts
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
    mounted = pd.read_csv(isolated_dir / SEARCH_FILES["pareto"]).sort_values("distance_m")
    twins = rigid_twins(rigid_dir, mounted)
    out = plot_fronts(rigid_dir, isolated_dir, path, y_rigid="steady_eta_effective", y_isolated="steady_eta_input",
                      twins=twins, y_label=ETA_LABEL, x_label=X_LABEL,
                      title="The engineering search's front, rigid and on vibration isolators (same limits, the "
                            "engine's on ⟨P_in⟩; mount force ≤ 500 kN, stroke ≤ 20 mm)")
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
