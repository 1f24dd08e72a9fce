"""The paper's Table 3, side by side with vibroopt's figures.

The paper's values live in one data file (``data/paper_table3.csv``, with its source); the
14 cases are the paper's base boat (``data/paper_base.yaml``) with the case's m_A and drag
curve; ``forward=METHOD`` replaces each curve's forward branch by that resistance method on the
base boat's hull, as the search configs do. Every vibroopt figure here is computed when the
table is made, never typed in.
"""
from __future__ import annotations

import copy
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pandas as pd
import yaml

from ..config import validate_config
from ..data import DATA_DIR, paper_table3
from ..physics.metrics import STEADY
from ..results import RUN_FILE, TABLE3_FILES, check_replaceable, run_folder, run_metadata, write_json, write_table

#: Table 3 rows -> vibroopt metric names
PAPER_METRICS = {"eta_paper": "eta", "distance_m": "y_40s", "speed_mean_m_s": "ydot_m", "power_mean_kW": "P_mav"}

#: forward speeds of ``drag.forward`` [m/s], the search configs' (configs/nsga2-13m.yaml): fine
#: below 1 m/s, where interpolating from 0 to the tables' 1 m/s point would overstate R
FORWARD_SPEEDS_M_S = (0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1, 1.25, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5,
                      5.5, 6, 7, 8)


def base_config_dict() -> dict:
    """The paper's boat as a config mapping (``data/paper_base.yaml``)."""
    return yaml.safe_load((DATA_DIR / "paper_base.yaml").read_text(encoding="utf-8"))


def case_config_dict(case: pd.Series, base: dict | None = None, forward: str | None = None) -> dict:
    """Config mapping of one Table 3 case: the base boat with the case's m_A and curve.

    ``forward``: a ``drag.forward`` method; the case's table then keeps only its backward
    branch, the forward one is the method's on the base boat's ``hull:`` (on
    ``FORWARD_SPEEDS_M_S``, the hull's displacement as its file says, as the search configs).
    """
    data = copy.deepcopy(base if base is not None else base_config_dict())
    data["vessel"]["mass"] = float(case["vessel_mass_kg"])
    data["rotor"]["mass"] = float(case["rotor_mass_kg"])
    data["drag"] = {"table": f"{case['curve']}.csv"}
    if forward is not None:
        data["drag"]["forward"] = {"method": forward, "velocity_m_s": list(FORWARD_SPEEDS_M_S)}
    return data


def case_configs(base: dict | None = None, forward: str | None = None):
    """Validated ``Config`` of every Table 3 case, in table order (``forward``: see
    ``case_config_dict``)."""
    base = base if base is not None else base_config_dict()
    return [validate_config(case_config_dict(row, base, forward), base_dir=DATA_DIR,
                            source=f"paper case {row['case']}")
            for _, row in paper_table3().iterrows()]


def _reference_metrics(design):
    from ..simulate.reference import simulate_reference

    return simulate_reference(design).metrics


def simulate_cases(configs, method="reference", workers=2, progress=None) -> pd.DataFrame:
    """Metrics of each config's design, one row per config.

    ``method``: ``reference`` (the time-domain integrator, ``workers`` processes) or ``fast``
    (the vectorised steady-state simulator, all cases in one call).
    """
    from ..simulate.steady import evaluate

    designs = [c.to_design() for c in configs]
    if method == "fast":
        rows = []
        for d in designs:  # cases differ in drag grid, so one call per case
            rows.append(evaluate(d).iloc[0])
            if progress:
                progress(1)
        return pd.DataFrame(rows).reset_index(drop=True)
    if method != "reference":
        raise ValueError(f"method must be 'reference' or 'fast', got {method!r}")
    out = []
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for m in pool.map(_reference_metrics, designs):
            out.append(m)
            if progress:
                progress(1)
    return pd.DataFrame(out)


def compare_table3(method="reference", workers=2, progress=None, forward=None) -> pd.DataFrame:
    """Paper against vibroopt for every Table 3 case.

    Columns: case, curve, vessel_mass_kg, then for each Table 3 metric ``<name>_paper``,
    ``<name>`` (vibroopt, window state as the paper) and ``<name>_rel_diff``
    ((vibroopt - paper)/paper); the same against the converged state (``steady_<name>``,
    ``steady_<name>_rel_diff``, where the metric has a steady twin), and ``eta_effective``
    and ``steady_eta_effective``, which the paper does not report. ``forward``: the cases'
    forward branch by that method (``case_config_dict``), then a last column
    ``forward_branch`` names it.
    """
    table = paper_table3()
    configs = case_configs(forward=forward)
    sim = simulate_cases(configs, method=method, workers=workers, progress=progress)
    out = table[["case", "curve", "vessel_mass_kg"]].copy()
    for name in PAPER_METRICS:
        out[f"{name}_paper"] = table[name]
        out[name] = sim[name]
        out[f"{name}_rel_diff"] = (sim[name] - table[name]) / table[name]
    for name in PAPER_METRICS:
        if STEADY + name in sim:
            out[STEADY + name] = sim[STEADY + name]
            out[f"{STEADY}{name}_rel_diff"] = (sim[STEADY + name] - table[name]) / table[name]
    out["eta_effective"] = sim["eta_effective"]
    out[STEADY + "eta_effective"] = sim[STEADY + "eta_effective"]
    # the twin propellers at each case's mean speed (the base boat's hull:), beside eta_E and P_mav
    from .propulsion import comparison_baseline, with_propeller

    b, _ = comparison_baseline(configs[0])
    if b is not None:
        cols = ["propeller_speed_m_s", "propeller_eta_D", "propeller_power_delivered_kW", "propeller_valid"]
        out[cols] = with_propeller(sim.reset_index(drop=True), b)[cols].to_numpy()
        out["propeller_valid"] = out["propeller_valid"].astype(bool)
    if forward is not None:
        out["forward_branch"] = forward
    return out


def table3_observations(rel_sigma=0.1) -> pd.DataFrame:
    """Table 3 as an observations table for ``vibroopt calibrate`` (``<metric>_sigma`` =
    ``rel_sigma`` times the value): ``configs/calibration/table3-observations.csv``."""
    t = paper_table3()
    out = pd.DataFrame({"case": t["case"], "vessel.mass": t["vessel_mass_kg"],
                        "drag.table": t["curve"] + ".csv"})
    for name in PAPER_METRICS:
        out[name] = t[name]
        out[name + "_sigma"] = rel_sigma * t[name]
    return out


def forward_line(forward: str, configs) -> str:
    """The summary line naming the forward branch and where it leaves its method's validity."""
    outside = sorted({v for c in configs for v, ok in zip(c.drag.forward_validity["speed_m_s"],
                                                          c.drag.forward_validity["valid"]) if not ok})
    n = len(FORWARD_SPEEDS_M_S)
    where = (f"outside the method's validity at {len(outside)} of {n} speeds ({min(outside):g}-{max(outside):g} m/s)"
             if outside else f"inside the method's validity at all {n} speeds")
    return (f"forward branch (v > 0): {forward} on the hull (hull-13m.yaml), as the search configs; "
            f"backward branch (v < 0): each case's own table; {where}")


def summary_lines(df: pd.DataFrame) -> list[str]:
    """Median and worst relative difference per metric, window and steady state."""
    lines = []
    for prefix, label in (("", "window (as the paper)"), (STEADY, "converged steady state")):
        lines.append(f"{label}: relative difference vibroopt/paper - 1")
        for name, short in PAPER_METRICS.items():
            col = f"{prefix}{name}_rel_diff"
            if col not in df:
                continue
            worst = df.loc[df[col].abs().idxmax()]
            lines.append(f"  {short:<7} median |.| {df[col].abs().median():7.1%}   worst {worst[col]:+8.1%} ({worst['case']})")
    if "propeller_eta_D" in df:
        ratio = df["propeller_eta_D"] / df[STEADY + "eta_effective"]
        flagged = int((~df["propeller_valid"].astype(bool)).sum())
        lines.append(f"twin propellers at each case's steady mean speed: eta_D {df['propeller_eta_D'].min():.3f}-"
                     f"{df['propeller_eta_D'].max():.3f} against steady eta_E {df[STEADY + 'eta_effective'].min():.3f}-"
                     f"{df[STEADY + 'eta_effective'].max():.3f} (x{ratio.min():.1f}-x{ratio.max():.1f}); P_D "
                     f"{df['propeller_power_delivered_kW'].min():.3g}-{df['propeller_power_delivered_kW'].max():.3g} kW "
                     f"against steady P_mav {df[STEADY + 'power_mean_kW'].min():.3g}-{df[STEADY + 'power_mean_kW'].max():.3g} kW "
                     "(P_D on the hull's resistance by propeller.resistance_method, P_mav on "
                     + ("each case's drag table)" if "forward_branch" not in df else
                        f"the {df['forward_branch'].iloc[0]} forward branch and each case's backward branch)")
                     + (f"; {flagged} of {len(df)} cases with the resistance method outside its validity" if flagged else ""))
    return lines


def reproduce_table3(out=None, method="reference", workers=2, progress=None, forward=None) -> str:
    """``vibroopt reproduce table3``: the side-by-side table, written and summarised.

    ``forward``: a ``drag.forward`` method for every case's forward branch (None: the cases'
    own tables), named in the summary, the table's ``forward_branch`` column and run.json.
    """
    out = Path("results") / "table3" if out is None else Path(out)
    check_replaceable(out)
    start = time.perf_counter()
    df = compare_table3(method=method, workers=workers, progress=progress, forward=forward)
    wall = time.perf_counter() - start
    md = markdown_table(df)
    with run_folder(out) as run_dir:
        write_table(run_dir / TABLE3_FILES["table"], df)
        (run_dir / TABLE3_FILES["markdown"]).write_text(md + "\n", encoding="utf-8")
        from ..plots import plot_table3

        plot_table3(df, run_dir / TABLE3_FILES["figure"], method=method)
        from ..results import PROPELLER_FILE
        from .propulsion import comparison_baseline, propeller_table

        b, _ = comparison_baseline(case_configs()[0])
        if b is not None:
            write_table(run_dir / PROPELLER_FILE, propeller_table(b))
        inputs = {"base": base_config_dict(), "method": method}
        if forward is not None:
            inputs["forward"] = {"method": forward, "velocity_m_s": list(FORWARD_SPEEDS_M_S)}
        write_json(run_dir / RUN_FILE, {**run_metadata(inputs), "wall_time_s": wall})
    head = [] if forward is None else [forward_line(forward, case_configs(forward=forward))]
    return "\n".join([md, "", *head, *summary_lines(df), "",
                      f"{len(df)} cases ({method}) in {wall:.0f} s; results in {out}/"])


def markdown_table(df: pd.DataFrame) -> str:
    """Compact markdown of ``compare_table3``: paper / vibroopt pairs per metric."""
    head = ("| case | η paper | η vibroopt | y_40s paper [m] | y_40s vibroopt [m] | ẏ_m paper [m/s] "
            "| ẏ_m vibroopt [m/s] | P_mav paper [kW] | P_mav vibroopt [kW] | η_E vibroopt | steady ẏ_m [m/s] |")
    with_propeller = "propeller_eta_D" in df
    if with_propeller:
        head += " η_D propellers | P_D propellers [kW] |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for _, r in df.iterrows():
        lines.append(
            f"| {r['case']} | {r['eta_paper_paper']:.3g} | {r['eta_paper']:.3g} | {r['distance_m_paper']:.1f} "
            f"| {r['distance_m']:.1f} | {r['speed_mean_m_s_paper']:.2f} | {r['speed_mean_m_s']:.2f} "
            f"| {r['power_mean_kW_paper']:.1f} | {r['power_mean_kW']:.1f} | {r['eta_effective']:.3f} "
            f"| {r['steady_speed_mean_m_s']:.2f} |"
            + (f" {r['propeller_eta_D']:.3f}{'' if r['propeller_valid'] else '*'} | {r['propeller_power_delivered_kW']:.1f} |"
               if with_propeller else ""))
    if with_propeller:
        lines.append("")
        lines.append("η_D, P_D: the twin-screw B-series baseline at the steady ẏ_m (vibroopt propeller); "
                     "* the resistance method outside its validity there.")
    if "forward_branch" in df:
        lines.append("")
        lines.append(f"vibroopt columns: forward branch {df['forward_branch'].iloc[0]} on the hull (hull-13m.yaml), "
                     "backward branch each case's own table.")
    return "\n".join(lines)


__all__ = ["paper_table3", "case_configs", "case_config_dict", "simulate_cases", "compare_table3",
           "markdown_table", "table3_observations", "reproduce_table3", "forward_line", "PAPER_METRICS",
           "FORWARD_SPEEDS_M_S"]
