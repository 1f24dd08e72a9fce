"""The paper's Table 3, side by side with vibroopt's figures.

The paper's values live in one data file (``data/paper_table3.csv``, with its source); the
14 cases are the paper's base boat (``data/paper_base.yaml``) with the case's m_A and drag
curve. Every vibroopt figure here is computed when the table is made, never typed in.
"""
from __future__ import annotations

import copy
from concurrent.futures import ProcessPoolExecutor

import pandas as pd
import yaml

from ..config import validate_config
from ..data import DATA_DIR
from ..physics.metrics import STEADY
from ..simulate.reference import simulate_reference

#: Table 3 rows -> vibroopt metric names
PAPER_METRICS = {"eta_paper": "eta", "distance_m": "y_40s", "speed_mean_m_s": "ydot_m", "power_mean_kW": "P_mav"}


def paper_table3() -> pd.DataFrame:
    """The paper's Table 3 (14 cases), one row per case, SI units in the column names."""
    return pd.read_csv(DATA_DIR / "paper_table3.csv", comment="#")


def base_config_dict() -> dict:
    """The paper's boat as a config mapping (``data/paper_base.yaml``)."""
    return yaml.safe_load((DATA_DIR / "paper_base.yaml").read_text(encoding="utf-8"))


def case_config_dict(case: pd.Series, base: dict | None = None) -> dict:
    """Config mapping of one Table 3 case: the base boat with the case's m_A and curve."""
    data = copy.deepcopy(base if base is not None else base_config_dict())
    data["vessel"]["mass"] = float(case["vessel_mass_kg"])
    data["rotor"]["mass"] = float(case["rotor_mass_kg"])
    data["drag"] = {"table": f"{case['curve']}.csv"}
    return data


def case_configs(base: dict | None = None):
    """Validated ``Config`` of every Table 3 case, in table order."""
    return [validate_config(case_config_dict(row, base), base_dir=DATA_DIR, source=f"paper case {row['case']}")
            for _, row in paper_table3().iterrows()]


def _reference_metrics(design):
    return simulate_reference(design).metrics


def simulate_cases(configs, method="reference", workers=2, progress=None) -> pd.DataFrame:
    """Metrics of each config's design, one row per config.

    ``method``: ``reference`` (the time-domain integrator, ``workers`` processes) or ``fast``
    (the vectorised steady-state simulator, all cases in one call).
    """
    designs = [c.to_design() for c in configs]
    if method == "fast":
        from ..simulate.steady import evaluate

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


def compare_table3(method="reference", workers=2, progress=None) -> pd.DataFrame:
    """Paper against vibroopt for every Table 3 case.

    Columns: case, curve, vessel_mass_kg, then for each Table 3 metric ``<name>_paper``,
    ``<name>`` (vibroopt, window state as the paper) and ``<name>_rel_diff``
    ((vibroopt - paper)/paper), then vibroopt's ``steady_`` twins and ``eta_effective``.
    """
    table = paper_table3()
    sim = simulate_cases(case_configs(), method=method, workers=workers, progress=progress)
    out = table[["case", "curve", "vessel_mass_kg"]].copy()
    for name in PAPER_METRICS:
        out[f"{name}_paper"] = table[name]
        out[name] = sim[name]
        out[f"{name}_rel_diff"] = (sim[name] - table[name]) / table[name]
    for name in ("speed_mean_m_s", "power_mean_kW", "eta_paper", "eta_effective"):
        out[STEADY + name] = sim[STEADY + name]
    out["eta_effective"] = sim["eta_effective"]
    return out


def markdown_table(df: pd.DataFrame) -> str:
    """Compact markdown of ``compare_table3``: paper / vibroopt pairs per metric."""
    head = ("| case | η paper | η vibroopt | y_40s paper [m] | y_40s vibroopt [m] | ẏ_m paper [m/s] "
            "| ẏ_m vibroopt [m/s] | P_mav paper [kW] | P_mav vibroopt [kW] | η_E vibroopt | steady ẏ_m [m/s] |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for _, r in df.iterrows():
        lines.append(
            f"| {r['case']} | {r['eta_paper_paper']:.3g} | {r['eta_paper']:.3g} | {r['distance_m_paper']:.1f} "
            f"| {r['distance_m']:.1f} | {r['speed_mean_m_s_paper']:.2f} | {r['speed_mean_m_s']:.2f} "
            f"| {r['power_mean_kW_paper']:.1f} | {r['power_mean_kW']:.1f} | {r['eta_effective']:.3f} "
            f"| {r['steady_speed_mean_m_s']:.2f} |")
    return "\n".join(lines)


__all__ = ["paper_table3", "case_configs", "case_config_dict", "simulate_cases", "compare_table3",
           "markdown_table", "PAPER_METRICS"]
