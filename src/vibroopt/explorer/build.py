"""The data of a run folder's explorer page: its tables, columnar, plus the front's periods.

Everything comes from the folder (tables and ``run.json``): the front's designs are
rebuilt from their decision vectors through the run's own design space and their steady
period computed by ``period.steady_period``.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd

from .. import results

#: the tables the explorer reads, by role (every name from results.py)
FILES = {
    "run": results.RUN_FILE,
    **{k: results.SEARCH_FILES[k] for k in ("history", "pareto", "decisions", "verified", "paper_points")},
    "eps_front": results.IDEAL_DRAG_FILES["eps_front"],
    "propeller": results.PROPELLER_FILE,
    "explorer": results.EXPLORER_FILE,
}

#: samples per period sent to the page (uniform in the crank angle)
PERIOD_SAMPLES = 180
#: significant digits of the numbers in the page
DIGITS = 6
#: levels over a period's range, for its samples in the page (they are drawn, not read)
QUANTA = 4000
#: columns shown first in a design's card (when present)
HEADLINE = ("distance_m", "speed_mean_m_s", "eta_paper", "eta_effective", "power_mean_kW",
            "steady_speed_mean_m_s", "steady_eta_effective", "steady_eta_paper", "steady_power_mean_kW",
            "motor_torque_peak_Nm", "crank_speed_peak_rpm", "bearing_static_safety", "bearing_life_L10h",
            "time_outside_data_frac")
#: the propeller baseline's columns and the metrics they are comparable with
PROPELLER_AXES = {"speed_m_s": ("speed_mean_m_s", "steady_speed_mean_m_s"),
                  "eta_D": ("eta_effective", "steady_eta_effective"),
                  "power_delivered_kW": ("power_mean_kW", "steady_power_mean_kW")}

_UNITS = [("_m_s2", "m/s²"), ("_m_s", "m/s"), ("_kW", "kW"), ("_Nm", "N m"), ("_rpm", "rpm"), ("_L10h", "h"),
          ("_deg", "°"), ("_kg", "kg"), ("_frac", "-"), ("_N", "N"), ("_m", "m"), ("_s", "s")]
_NAMES = {
    "distance_m": "distance y_40s", "speed_mean_m_s": "mean speed ẏ_m (window)",
    "power_mean_kW": "P_mav (window)", "power_input_mean_kW": "input power (window)",
    "power_forward_kW": "P_md (window)", "eta_paper": "η paper (window)", "eta_effective": "η_E (window)",
    "hull_accel_peak_m_s2": "peak hull acceleration", "hull_speed_min_m_s": "min hull speed",
    "hull_speed_max_m_s": "max hull speed", "time_outside_data_frac": "time outside drag data",
    "crank_speed_peak_rpm": "peak crank speed", "motor_torque_peak_Nm": "peak motor torque",
    "bearing_load_peak_N": "peak bearing load", "bearing_load_mean_N": "mean bearing load",
    "bearing_load_equivalent_N": "equivalent bearing load", "bearing_static_safety": "bearing static safety s0",
    "bearing_life_L10h": "bearing life L10h", "mass_ratio": "mass ratio m_A/m", "vessel.mass_kg": "vessel mass m_A",
    "gear.eccentricity": "gear eccentricity e", "gear.phase_deg": "gear phase ψ", "rotor.phase_delta_deg": "crank phase Δ",
    "rotor.radius_m": "crank radius r", "rotor.mass_kg": "rotor mass m", "rotor.n_split": "parts n_p",
    "drive.speed_rpm": "drive speed", "drag.backward_multiplier": "backward drag multiplier",
    "drag.backward_cap_active_frac": "share of backward grid on the cap", "constraint_violation": "constraint violation",
    "generation": "generation", "eval_index": "evaluation",
}
#: axis labels of the parallel coordinates (short)
_SHORT = {"mass_ratio": "m_A/m", "vessel.mass_kg": "m_A [kg]", "rotor.phase_delta_deg": "Δ [°]",
          "gear.eccentricity": "e", "gear.phase_deg": "ψ [°]", "rotor.radius_m": "r [m]", "rotor.mass_kg": "m [kg]",
          "drive.speed_rpm": "n [rpm]", "rotor.n_split": "n_p", "drag.backward_multiplier": "backward mult."}
_DESIGN_PREFIXES = ("rotor.", "gear.", "drive.", "vessel.", "drag.", "window.", "bearing.")


def unit_of(name: str) -> str:
    """The unit a column's name ends with ("-" for none)."""
    if name.startswith(("eta", "steady_eta", "drag.backward_multiplier", "drag.cap_fraction")) or name in (
            "mass_ratio", "gear.eccentricity"):
        return "-"  # ratios (a speed in a multiplier's name is where it applies)
    if name.startswith("g:"):
        return "-"
    for suffix, unit in _UNITS:
        if name.endswith(suffix):
            return unit
    return "-"


def label_of(name: str) -> str:
    """A readable name for a column."""
    if name in _NAMES:
        return _NAMES[name]
    if name.startswith("steady_") and name[7:] in _NAMES:
        return _NAMES[name[7:]].replace(" (window)", "") + " (steady)"
    if name.startswith("g:"):
        return f"constraint {name[2:]} (g > 0 violates)"
    m = re.match(r"drag\.backward_multiplier_at_(.+)_m_s$", name)
    if m:
        return f"backward multiplier at {m.group(1)} m/s"
    m = re.match(r"drag\.cap_fraction_(.+)_m_s$", name)
    if m:
        return f"cap fraction at {m.group(1)} m/s"
    return name


def short_label_of(name: str) -> str:
    """A short axis label for a decision variable."""
    if name in _SHORT:
        return _SHORT[name]
    m = re.match(r"drag\.(backward_multiplier_at|cap_fraction)_(.+)_m_s$", name)
    if m:
        return ("mult." if m.group(1).startswith("backward") else "cap frac.") + f" at {m.group(2)} m/s"
    return label_of(name)


def _round(values):
    """A column as a JSON-ready list: DIGITS significant digits, NaN/inf as None, bools and
    strings as they are."""
    a = np.asarray(values)
    if a.dtype == bool:
        return a.tolist()
    if a.dtype.kind in "iu":
        return a.tolist()
    if a.dtype.kind != "f":
        return ["" if (v is None or (isinstance(v, float) and math.isnan(v))) else str(v) for v in a.tolist()]
    out = []
    for v in a.tolist():
        out.append(None if not math.isfinite(v) else float(f"{v:.{DIGITS}g}"))
    return out


def _quantised(values, levels=QUANTA):
    """A series as integers on a uniform grid over its range: {"lo", "step", "q"}; the page
    reads lo + q step (within half a step, 1/(2 levels) of the range, of the value)."""
    a = np.asarray(values, dtype=float)
    lo, hi = float(np.min(a)), float(np.max(a))
    step = (hi - lo) / levels if hi > lo else 1.0
    return {"lo": lo, "step": step, "q": np.rint((a - lo) / step).astype(int).tolist()}


def _read(run_dir: Path, role: str):
    path = run_dir / FILES[role]
    return results.read_table(path) if path.is_file() else None


def _is_variable(name: str) -> bool:
    return name == "mass_ratio" or (name.startswith(_DESIGN_PREFIXES) and not name.endswith("_cap_active_frac"))


def _space(config: dict):
    """The run's design space (``decode(X)``, ``x_columns()``), from its resolved config."""
    from ..config import validate_config

    cfg = validate_config(config, source="run.json")
    if getattr(cfg, "ideal_drag", None) is not None and getattr(cfg, "search", None) is None:
        from ..design_flow.space import IdealDragSpace

        return IdealDragSpace(cfg.to_design(), cfg.ideal_drag)
    from ..search.variables import design_space

    return design_space(cfg)


def period_jobs(design, guess, samples: int = PERIOD_SAMPLES, parts: int = 1) -> list:
    """``period.steady_period`` of ``design`` cut into ``parts`` row blocks, as (fn, args)
    jobs for a worker pool (a design's period does not depend on its block);
    ``join_periods`` puts the results back together."""
    from .period import steady_period

    guess = np.asarray(guess, dtype=float)
    guess = np.where(np.isfinite(guess), guess, 0.0)
    edges = np.unique(np.linspace(0, design.n, max(int(parts), 1) + 1).astype(int))
    return [(steady_period, (design.take(slice(a, b)), guess[a:b], samples)) for a, b in zip(edges[:-1], edges[1:])]


def join_periods(parts: list) -> dict:
    """One ``steady_period`` dict from the dicts of consecutive row blocks."""
    out = {}
    for key, first in parts[0].items():
        out[key] = first if key == "crank_angle_deg" else np.concatenate([p[key] for p in parts], axis=0)
    return out


def decoded(meta: dict, table: pd.DataFrame):
    """The designs of ``table`` (rows with the decision vector) through the run's space; None without one."""
    space = _space(meta["config"])
    cols = space.x_columns()
    if table.empty or not set(cols) <= set(table.columns):
        return None
    return space.decode(table[cols].to_numpy(dtype=float))[0]


def periods_of(run_dir: Path, meta: dict, table: pd.DataFrame, samples: int = PERIOD_SAMPLES, reference=(),
               computed: dict | None = None):
    """(crank angle [deg], {eval_index: series}, drag grid [m/s], {eval_index: drag [kN]}) of
    the designs in ``table``, by the steady period of ``period.steady_period``; the designs
    whose eval_index is in ``reference`` also by ``period.reference_period`` (key "ref").

    ``computed``: what a workflow already computed for these rows on its worker pool,
    ``{"fast": steady_period dict of table's rows in order, "reference": {eval_index:
    reference_period dict}}`` (either may be missing: then it is computed here)."""
    from .period import reference_period, steady_period

    design = decoded(meta, table)
    if design is None:
        return None
    computed = computed or {}
    guess = table["steady_speed_mean_m_s"].to_numpy(dtype=float)
    ok = np.isfinite(guess)
    per = computed.get("fast")
    if per is None or per["hull_speed_m_s"].shape != (design.n, samples + 1):
        per = steady_period(design, np.where(ok, guess, 0.0), samples=samples)
    ref_done = computed.get("reference") or {}
    series, drag = {}, {}
    force = np.broadcast_to(design.drag.force, (design.n, design.drag.velocity.size)) / 1e3
    for i, idx in enumerate(table["eval_index"].astype(int)):
        drag[int(idx)] = _round(force[i])
        if not (ok[i] and per["converged"][i]):
            continue
        series[int(idx)] = {
            "v": _quantised(per["hull_speed_m_s"][i]), "F": _quantised(per["drag_force_kN"][i]),
            "P": _quantised(per["power_paper_kW"][i]), "w": _quantised(per["crank_speed_rpm"][i]),
            "v_mean": float(per["speed_mean_m_s"][i]), "P_mean": float(per["power_mean_kW"][i]),
        }
        if int(idx) in reference:
            r = ref_done.get(int(idx))
            if r is None:
                try:
                    r = reference_period(design.row(i), guess[i], samples=samples)
                except (FloatingPointError, ValueError, RuntimeError, AttributeError):
                    continue  # the fast period stands alone
            elif isinstance(r, Exception):
                continue
            series[int(idx)]["ref"] = {"v": _quantised(r["hull_speed_m_s"]), "F": _quantised(r["drag_force_kN"]),
                                       "P": _quantised(r["power_paper_kW"]), "w": _quantised(r["crank_speed_rpm"])}
    return _round(per["crank_angle_deg"]), series, _round(design.drag.velocity), drag


def _columns_meta(names):
    return {c: {"label": label_of(c), "unit": unit_of(c), "short": short_label_of(c)} for c in names}


def _records(df: pd.DataFrame | None):
    if df is None or df.empty:
        return None
    return {c: _round(df[c].to_numpy()) for c in df.columns}


def explorer_data(run_dir, samples: int = PERIOD_SAMPLES, reference: bool = True, periods: dict | None = None) -> dict:
    """Everything the page shows, JSON-ready, from a search or ideal-drag run folder.

    ``reference``: the picked designs' periods by the reference integrator too (a fraction
    of a second each), beside the fast ones. ``periods``: the front's periods already
    computed (``periods_of``'s ``computed``)."""
    run_dir = Path(run_dir)
    meta = results.read_json(run_dir / FILES["run"])
    summary = meta.get("summary", {})
    history = _read(run_dir, "history")
    front = _read(run_dir, "pareto")
    if history is None or front is None:
        raise FileNotFoundError(f"{run_dir}: not a search run folder (needs {FILES['history']} and {FILES['pareto']})")
    history = history.reset_index(drop=True)
    front_idx = set(front["eval_index"].astype(int))
    history["on_front"] = history["eval_index"].astype(int).isin(front_idx)
    if "feasible" not in history:
        history["feasible"] = True
    numeric = [c for c in history.columns if pd.api.types.is_numeric_dtype(history[c])
               and history[c].dtype != bool and not re.match(r"x\d+:", c)]
    # the decision variables: the decision vector's columns by their decoded names (a knot
    # encoding by the decoded multipliers)
    searched = [m.group(1) for m in (re.match(r"x\d+:(.+)", c) for c in front.columns) if m]
    decoded = [c for c in searched if c in front.columns]
    if any(c.startswith("drag.backward_knots.") for c in searched):
        decoded += [c for c in front.columns if c.startswith("drag.backward_multiplier_at_")]
    variables = [c for c in dict.fromkeys(decoded or [c for c in front.columns if _is_variable(c)])
                 if c in history.columns and pd.api.types.is_numeric_dtype(front[c]) and front[c].nunique() > 1]
    if "mass_ratio" in variables and "rotor.mass_kg" not in variables and "vessel.mass_kg" in variables:
        variables.remove("vessel.mass_kg")  # proportional to the ratio: one axis is enough
    constraints = [c for c in history.columns if c.startswith("g:")]
    text_cols = [c for c in ("status", "failure", "warnings") if c in history.columns]
    keep = list(dict.fromkeys(numeric + ["feasible", "on_front"] + text_cols))

    picks = _read(run_dir, "decisions")
    verified = _read(run_dir, "verified")
    pick_rows = []
    if picks is not None and "eval_index" in picks:
        for _, r in picks.iterrows():
            ver = verified[verified["eval_index"] == r["eval_index"]] if verified is not None and "eval_index" in verified else None
            pick_rows.append({"role": str(r.get("role", "")), "eval_index": int(r["eval_index"]),
                              "verified": _records(ver[["metric", "fast", "reference", "rel_error"]])
                              if ver is not None and len(ver) else None})
    elif "pick" in front:  # ideal-drag: the picks are marked on the front
        for _, r in front[front["pick"].fillna("").astype(str) != ""].iterrows():
            pick_rows.append({"role": str(r["pick"]), "eval_index": int(r["eval_index"]), "verified": None})

    periods = periods_of(run_dir, meta, front, samples,
                         reference={p["eval_index"] for p in pick_rows} if reference else (), computed=periods)
    paper = _read(run_dir, "paper_points")
    if paper is None:
        paper = _paper_published()
    propeller = _read(run_dir, "propeller")

    objectives = summary.get("objectives") or []
    return {
        "title": run_dir.name,
        "config": str(summary.get("config", "")),
        "summary": dict({k: summary.get(k) for k in ("algorithm", "population", "generations", "hypervolume")},
                        n_eval=len(history), n_feasible=int(history["feasible"].astype(bool).sum()), front_size=len(front)),
        "objectives": objectives,
        "constraint_limits": summary.get("constraints") or {},
        "plot_color": summary.get("plot_color") or next(
            (c for c in ("steady_power_mean_kW", "power_mean_kW") if c in history.columns), None),
        "columns": _columns_meta(keep + (list(paper.columns) if paper is not None else [])),
        "numeric": numeric,
        "variables": variables,
        "constraints": constraints,
        "headline": [c for c in HEADLINE if c in history.columns],
        "design_columns": [c for c in history.columns if _is_variable(c)],
        "history": _records(history[keep]),
        "picks": pick_rows,
        "period": None if periods is None else {"angle_deg": periods[0], "series": periods[1],
                                                "drag_velocity": periods[2], "drag_kN": periods[3],
                                                "source": "vectorised periodic-orbit shooting (vibroopt.explorer.period)"
                                                + ("; picked designs also by the reference integrator" if reference else "")},
        "paper": _records(paper),
        "propeller": _records(propeller),
        "propeller_axes": PROPELLER_AXES,
        "vibroopt_version": meta.get("vibroopt_version"),
        "created_utc": meta.get("created_utc"),
    }


def _paper_published() -> pd.DataFrame | None:
    """The paper's Table 3 (published values only), named as the metrics they compare with."""
    try:
        from ..data import paper_table3
    except ImportError:  # pragma: no cover
        return None
    table = paper_table3()
    out = pd.DataFrame({"case": table["case"]})
    for name in ("eta_paper", "distance_m", "speed_mean_m_s", "power_mean_kW"):
        if name in table:
            out[f"paper:{name}"] = table[name].to_numpy(dtype=float)
    return out


__all__ = ["FILES", "explorer_data", "periods_of", "period_jobs", "join_periods", "decoded", "unit_of", "label_of"]
