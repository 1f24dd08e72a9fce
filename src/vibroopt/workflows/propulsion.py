"""The conventional side as commands: ``vibroopt resistance``, ``vibroopt propeller``, the
propeller beside every vibrating design, and the knee's sensitivity to the astern drag.

The files are named in ``results.PROPULSION_FILES``; the physics is ``vibroopt.propulsion``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .. import propulsion as pr
from ..results import PROPULSION_FILES

#: the design sections: a config with any of them is validated as a whole design config
_DESIGN_KEYS = ("rotor", "gear", "drive", "drag", "window", "bearing", "search", "algorithm")


@dataclass
class Propulsion:
    """What the conventional side is computed from (one config)."""

    path: Path
    config: object
    hull: pr.Hull
    water: pr.Water
    planing: object  # pr.Planing or None
    propeller: object  # config.hull.PropellerConfig


def load_propulsion(path) -> Propulsion:
    """Read a config with a ``hull:`` section: only hull:/water: (+ planing:, propeller:), or a
    whole design config. Raises ``ConfigError`` (one line)."""
    from ..config import ConfigError, load_config, validate_config
    from ..config.hull import PropellerConfig, hull_objects
    from ..config.propulsion import PropulsionConfig
    from ..config.loader import _read_yaml

    path = Path(path)
    data = _read_yaml(path)
    if isinstance(data, dict) and any(k in data for k in _DESIGN_KEYS):
        cfg = load_config(path)
    else:
        cfg = validate_config(data, base_dir=path.parent, source=str(path), model=PropulsionConfig)
    if getattr(cfg, "hull", None) is None:
        raise ConfigError(f"{path}: hull: missing required key (the resistance and propeller need the hull's "
                          "particulars; e.g. hull: hull-13m.yaml)")
    try:
        hull, water, planing = hull_objects(cfg)
    except ValueError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    return Propulsion(path, cfg, hull, water, planing, cfg.propeller or PropellerConfig())


def methods_for(p: Propulsion) -> list[str]:
    """Every method the config can run (Savitsky needs planing:)."""
    return [m for m in pr.METHODS if m != "savitsky_1964" or p.planing is not None]


# ---------------------------------------------------------------------------------------
# resistance


def resistance_table(p: Propulsion, speeds) -> pd.DataFrame:
    """One row per speed per method: ``method`` then ``propulsion.COLUMNS`` (SI)."""
    frames = []
    for m in methods_for(p):
        r = pr.resistance(m, p.hull, p.water, speeds, p.planing)
        frames.append(pd.DataFrame({"method": m, **r}))
    out = pd.concat(frames, ignore_index=True)
    out["valid"] = out["valid"].astype(bool)
    return out


def astern_table(p: Propulsion, speeds) -> pd.DataFrame:
    """The transom-first band (low/central/high C_D) and its parts, one row per speed."""
    a = pr.resistance_astern(p.hull, p.water, speeds)
    cols = {"speed_m_s": np.asarray(speeds, dtype=float)}
    cols.update({k: np.asarray(v) * np.ones(len(cols["speed_m_s"])) for k, v in a.items()
                 if np.ndim(v) <= 1 and k != "speed_m_s"})
    return pd.DataFrame(cols)


def drag_table(forward: pd.DataFrame, astern: pd.DataFrame):
    """A drag curve (``DragCurve``) from a method's forward rows and the astern central branch,
    or (None, reason) when the forward resistance does not increase with speed."""
    from ..physics.drag import DragCurve, DragTableError

    v = forward["speed_m_s"].to_numpy(float)
    f = forward["total_N"].to_numpy(float)
    keep = v > 0
    v, f = v[keep], f[keep]
    falls = np.flatnonzero(np.diff(f) <= 0)
    if falls.size:
        return None, (f"R_T falls with speed from {v[falls[0]]:g} m/s "
                      f"(outside validity: {not bool(forward['valid'].to_numpy()[keep][falls[0] + 1])})")
    va = astern["speed_m_s"].to_numpy(float)
    fa = astern["central_N"].to_numpy(float)
    back = va > 0
    vel = np.concatenate([-va[back][::-1], [0.0], v])
    force = np.concatenate([-fa[back][::-1], [0.0], f])
    try:
        return DragCurve(vel, force, source=f"{forward['method'].iloc[0]} ahead, transom-first bluff body astern"), None
    except DragTableError as exc:
        return None, str(exc)


def run_resistance(config, speeds=None, out=None, progress=None):
    """``vibroopt resistance``: tables, drag tables and the figure; returns (out, text)."""
    from ..plots.propulsion import plot_resistance
    from ..results import check_replaceable, run_folder, run_metadata, write_json, write_table

    started = time.perf_counter()
    p = load_propulsion(config)
    out = Path("results") / f"{Path(config).stem}-resistance" if out is None else Path(out)
    check_replaceable(out)
    v = np.asarray(speeds if speeds is not None else p.propeller.speeds(), dtype=float)
    if v.size < 2 or np.any(v <= 0) or np.any(np.diff(v) <= 0):
        raise ValueError("--speeds must be at least two increasing speeds > 0 [m/s]")
    table = resistance_table(p, v)
    astern = astern_table(p, v)
    _step(progress)
    notes, written = [], []
    with run_folder(out) as run_dir:
        write_table(run_dir / PROPULSION_FILES["resistance"], table)
        write_table(run_dir / PROPULSION_FILES["astern"], astern)
        for m, rows in table.groupby("method", sort=False):
            curve, why = drag_table(rows, astern)
            name = PROPULSION_FILES["drag_table"].format(method=m)
            if curve is None:
                notes.append(f"{name}: not written: {why}")
                continue
            bad = rows.loc[~rows["valid"], "speed_m_s"]
            header = (f"vibroopt drag table {name}: forward branch {m} on the hull of {Path(config).name}; "
                      f"backward branch the transom-first bluff body (C_D central, docs/propulsion.md)\n"
                      f"outside {m}'s validity at {len(bad)} of {len(rows)} speeds"
                      + (f" ({bad.min():g}-{bad.max():g} m/s)" if len(bad) else "")
                      + "\nUnits: velocity m/s, force N; use as drag: {table: " + name + "}")
            curve.to_csv(run_dir / name, header=header)
            written.append(name)
        _step(progress)
        meta = run_metadata(p.config.model_dump(mode="json"))
        write_json(run_dir / PROPULSION_FILES["run"], dict(meta, kind="resistance", methods=methods_for(p),
                                                          drag_tables=written, notes=notes))
        figures = [plot_resistance(run_dir, name=out.name)]
        _step(progress)
    wall = time.perf_counter() - started
    return out, "\n".join(resistance_text(table, v) + notes + [
        f"drag tables (forward branch by method, astern central): {', '.join(written) or 'none'}",
        f"{len(table)} rows ({len(methods_for(p))} methods x {v.size} speeds) in {wall:.2f} s; "
        f"figures {', '.join(f.name for f in figures)}; results in {out}/"])


def resistance_text(table: pd.DataFrame, speeds) -> list[str]:
    """R_T [kN] per method at a few speeds, * outside the method's validity."""
    show = [s for s in (1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0) if np.any(np.isclose(speeds, s))] or list(speeds[:: max(1, len(speeds) // 6)])
    methods = list(dict.fromkeys(table["method"]))
    lines = ["R_T [kN] (* outside the method's validity)",
             f"{'V [m/s]':>8} " + " ".join(f"{m:>20}" for m in methods)]
    for s in show:
        cells = []
        for m in methods:
            r = table[(table["method"] == m) & np.isclose(table["speed_m_s"], s)].iloc[0]
            cells.append(f"{r['total_N'] / 1e3:>19.2f}{'*' if not r['valid'] else ' '}")
        lines.append(f"{s:>8g} " + " ".join(cells))
    for m in methods:
        rows = table[table["method"] == m]
        ok = rows.loc[rows["valid"], "speed_m_s"]
        lines.append(f"{m}: valid at {len(ok)} of {len(rows)} speeds"
                     + (f" ({ok.min():g}-{ok.max():g} m/s)" if len(ok) else ""))
    return lines


# ---------------------------------------------------------------------------------------
# propeller


def baseline(p: Propulsion):
    """The B-series twin-screw baseline of a config (``propulsion.PropellerBaseline``)."""
    c = p.propeller
    if c.resistance_method == "savitsky_1964" and p.planing is None:
        raise ValueError("propeller.resistance_method savitsky_1964 needs a planing: section")
    return pr.propeller(p.hull, p.water, c.speeds(), method=c.resistance_method, planing=p.planing,
                        diameter_m=c.diameter_m, blades=c.blades, area_ratio=c.area_ratio, propellers=c.propellers)


def propeller_table(b) -> pd.DataFrame:
    """``propeller.csv``: the baseline's columns, valid, and J, w, t."""
    t = pd.DataFrame(b.table())
    t["valid"] = t["valid"].astype(bool)
    t["advance_ratio"] = b.advance_ratio
    t["wake_fraction"] = b.wake_fraction * np.ones(len(t))
    t["thrust_deduction"] = b.thrust_deduction * np.ones(len(t))
    return t


def installation(b, p: Propulsion) -> dict:
    return {"diameter_m": b.diameter_m, "blades": b.blades, "area_ratio": b.area_ratio,
            "propellers": b.propellers, "resistance_method": p.propeller.resistance_method}


def run_propeller(config, out=None, progress=None):
    """``vibroopt propeller``: propeller.csv and the figures; returns (out, text)."""
    from ..plots.propulsion import plot_propeller
    from ..results import check_replaceable, run_folder, run_metadata, write_json, write_table

    started = time.perf_counter()
    p = load_propulsion(config)
    out = Path("results") / f"{Path(config).stem}-propeller" if out is None else Path(out)
    check_replaceable(out)
    b = baseline(p)
    table = propeller_table(b)
    _step(progress)
    with run_folder(out) as run_dir:
        write_table(run_dir / PROPULSION_FILES["propeller"], table)
        meta = run_metadata(p.config.model_dump(mode="json"))
        write_json(run_dir / PROPULSION_FILES["run"], dict(meta, kind="propeller", installation=installation(b, p)))
        figures = plot_propeller(run_dir, name=out.name)
        _step(progress)
    wall = time.perf_counter() - started
    return out, "\n".join(propeller_text(table, installation(b, p)) + [
        f"{len(table)} speeds in {wall:.2f} s; figures {', '.join(f.name for f in figures)}; results in {out}/"])


def propeller_text(table: pd.DataFrame, inst: dict) -> list[str]:
    lines = [f"{inst['propellers']} x B{inst['blades']}-{round(100 * inst['area_ratio'])} screws, D = "
             f"{inst['diameter_m']:.3g} m, on {inst['resistance_method']} (* outside its validity)",
             f"{'V [m/s]':>8} {'V [kn]':>7} {'P/D':>5} {'rpm':>6} {'eta_0':>6} {'eta_H':>6} {'eta_R':>6} "
             f"{'eta_D':>6} {'P_D [kW]':>9}"]
    rows = table.iloc[:: max(1, len(table) // 8)]
    if len(table) and table.index[-1] not in rows.index:
        rows = pd.concat([rows, table.iloc[[-1]]])
    for _, r in rows.iterrows():
        lines.append(f"{r['speed_m_s']:>8.2f} {r['speed_m_s'] / KNOT:>7.1f} {r['pitch_ratio']:>5.2f} {r['rpm']:>6.0f} "
                     f"{r['eta_open_water']:>6.3f} {r['eta_hull']:>6.3f} {r['eta_relative_rotative']:>6.3f} "
                     f"{r['eta_D']:>6.3f} {r['power_delivered_kW']:>9.1f}{'' if r['valid'] else '*'}")
    return lines


KNOT = 1852.0 / 3600.0  # m/s


# ---------------------------------------------------------------------------------------
# the comparison beside a vibrating design


def comparison_baseline(cfg, path=None):
    """(baseline, installation) of a loaded design config with ``hull:``, else (None, None)."""
    if getattr(cfg, "hull", None) is None:
        return None, None
    from ..config.hull import PropellerConfig, hull_objects

    hull, water, planing = hull_objects(cfg)
    p = Propulsion(Path(path or "."), cfg, hull, water, planing, cfg.propeller or PropellerConfig())
    b = baseline(p)
    return b, installation(b, p)


#: (speed, eta_E, P_mav) metric names of a design, converged state first
EFFICIENCY_METRICS = (("steady_speed_mean_m_s", "steady_eta_effective", "steady_power_mean_kW"),
                      ("speed_mean_m_s", "eta_effective", "power_mean_kW"))


def design_speed_metrics(metrics) -> tuple[str, str, str]:
    """The (speed, eta_E, P_mav) names a design's comparison uses: steady when finite."""
    for names in EFFICIENCY_METRICS:
        if all(n in metrics and np.isfinite(float(metrics[n])) for n in names):
            return names
    return EFFICIENCY_METRICS[1]


def propeller_columns(b, speeds) -> dict:
    """``propeller_eta_D``, ``propeller_power_delivered_kW``, ``propeller_valid`` at ``speeds``."""
    s = np.abs(np.asarray(speeds, dtype=float))
    eta, power, valid = pr.propeller_at(b, s)
    return {"propeller_eta_D": eta, "propeller_power_delivered_kW": power, "propeller_valid": valid}


def comparison_line(b, metrics, label="design", method=None) -> str:
    """One summary line: the design's eta_E and P_mav beside the propeller at its mean speed."""
    vs, es, ps = design_speed_metrics(metrics)
    v, e, pw = (float(metrics[n]) for n in (vs, es, ps))
    c = propeller_columns(b, [v])
    eta, pd_kw, ok = float(c["propeller_eta_D"][0]), float(c["propeller_power_delivered_kW"][0]), bool(c["propeller_valid"][0])
    if not np.isfinite(eta):
        return (f"{label}: eta_E {e:.3g}, P_mav {pw:.4g} kW at {v:.3g} m/s; the propeller baseline has no "
                f"figure at this speed (its grid {b.speed_m_s.min():g}-{b.speed_m_s.max():g} m/s)")
    on = f" on {method}" if method else ""
    flag = f" ({method or 'the resistance method'} outside its validity here)" if not ok else ""
    return (f"{label}: eta_E {e:.3g}, P_mav {pw:.4g} kW at {v:.3g} m/s ({vs}); twin propellers at the same speed: "
            f"eta_D {eta:.3g}, P_D {pd_kw:.4g} kW{on}{flag}")


def comparison_record(b, inst, metrics) -> dict:
    """The propeller at a design's mean speed, for metrics.json / run.json."""
    vs, es, ps = design_speed_metrics(metrics)
    c = propeller_columns(b, [float(metrics[vs])])
    return {"speed_metric": vs, "speed_m_s": float(metrics[vs]), "eta_E_metric": es, "eta_E": float(metrics[es]),
            "power_metric": ps, "power_mean_kW": float(metrics[ps]),
            **{k: (bool(v[0]) if k == "propeller_valid" else float(v[0])) for k, v in c.items()},
            "installation": inst}


def add_comparison(run_dir, cfg, metrics, label="design"):
    """For a run folder of one design whose config has ``hull:``: write propeller.csv, add
    ``comparison`` (the propeller's eta_D, P_D at the design's mean speed) to metrics.json and
    return the summary line; None (nothing written) without ``hull:``."""
    from ..results import METRICS_FILE, read_json, write_json, write_table

    b, inst = comparison_baseline(cfg)
    if b is None:
        return None
    run_dir = Path(run_dir)
    write_table(run_dir / PROPULSION_FILES["propeller"], propeller_table(b))
    doc = read_json(run_dir / METRICS_FILE)
    doc["comparison"] = comparison_record(b, inst, metrics)
    doc["drag_forward_validity"] = cfg.drag.forward_validity  # None: the drag table's own forward branch
    write_json(run_dir / METRICS_FILE, doc)
    return comparison_line(b, metrics, label, inst["resistance_method"])


def with_propeller(table: pd.DataFrame, b) -> pd.DataFrame:
    """A copy of a table of designs (metric columns) with the propeller at each one's mean
    speed: ``propeller_speed_m_s`` and the ``propeller_columns``."""
    out = table.copy()
    if out.empty:
        return out
    speed = np.array([float(r[design_speed_metrics(r)[0]]) for _, r in out.iterrows()])
    out["propeller_speed_m_s"] = speed
    for k, v in propeller_columns(b, speed).items():
        out[k] = v
    return out


def verified_with_propeller(verified: pd.DataFrame, picks: pd.DataFrame, b) -> pd.DataFrame:
    """verified.csv (long format) with the propeller at each pick's mean speed as the
    reference integrator found it (the fast figure where there is none)."""
    out = verified.copy()
    if out.empty:
        return out
    cols = {k: [] for k in ("propeller_speed_m_s", "propeller_eta_D", "propeller_power_delivered_kW",
                            "propeller_valid")}
    for _, row in out.iterrows():
        pick = picks[picks["role"] == row["role"]].iloc[0]
        vs = design_speed_metrics(pick)[0]
        ref = out[(out["role"] == row["role"]) & (out["metric"] == vs)]
        v = float(ref["reference"].iloc[0]) if len(ref) and np.isfinite(ref["reference"].iloc[0]) else float(pick[vs])
        c = propeller_columns(b, [v])
        cols["propeller_speed_m_s"].append(v)
        for k in c:
            cols[k].append(c[k][0])
    for k, v in cols.items():
        out[k] = v
    return out


def search_comparison(cfg, space, front, picks, verified, sensitivity=None):
    """The propeller beside a search's designs and the knee's astern sensitivity.

    ``sensitivity``: the fast simulator's metrics of the knee's ``astern_designs`` computed
    elsewhere (an exception there is reported as not computed), else computed here.
    Returns a dict: front, picks, verified (with the propeller columns when the config has
    ``hull:``), baseline, installation, propeller (propeller.csv table or None), records
    (per pick, ``comparison_record``), lines (summary lines per role), sensitivity (table
    or None) and its line.
    """
    b, inst = comparison_baseline(cfg)
    out = {"front": front, "picks": picks, "verified": verified, "baseline": b, "installation": inst,
           "propeller": None, "records": {}, "lines": {}, "sensitivity": None, "sensitivity_line": None}
    if b is not None:
        out["front"] = with_propeller(front, b)
        out["picks"] = with_propeller(picks, b)
        out["verified"] = verified_with_propeller(verified, picks, b)
        out["propeller"] = propeller_table(b)
        for _, pick in picks.iterrows():
            out["records"][pick["role"]] = comparison_record(b, inst, pick)
            out["lines"][pick["role"]] = comparison_line(b, pick, "  vs propellers", inst["resistance_method"])
    if len(picks):
        try:  # a side result: it must not cost the search it comes after
            if isinstance(sensitivity, BaseException):
                raise sensitivity
            table = astern_sensitivity(knee_design(space, picks), metrics=sensitivity)
            out["sensitivity"] = table
            out["sensitivity_line"] = astern_sensitivity_line(table)
        except Exception as exc:  # noqa: BLE001
            out["sensitivity_line"] = f"astern sensitivity of the knee: not computed ({type(exc).__name__}: {exc})"
    return out


def forward_warning(cfg):
    """The warning line of a forward branch computed by a method (None without one)."""
    from ..config.hull import validity_note

    drag = getattr(cfg, "drag", None)
    note = validity_note(getattr(drag, "forward_validity", None)) if drag is not None else None
    return note


# ---------------------------------------------------------------------------------------
# astern sensitivity of a design

#: the bluff-body band as ratios to the central astern drag coefficient (Hoerner 1965)
def astern_band_ratios(n: int = 7) -> np.ndarray:
    from ..propulsion.astern import DRAG_COEFFICIENT_TRANSOM_FIRST as cd

    lo, mid, hi = (cd[k] for k in ("low", "central", "high"))
    return np.unique(np.concatenate([np.linspace(lo / mid, hi / mid, n), [1.0]]))


def knee_design(space, picks):
    """The first pick (the knee) as a design (N = 1)."""
    X = picks[space.x_columns()].to_numpy(dtype=float)[:1]
    return space.decode(X)[0].row(0)


def astern_designs(design, factors=None):
    """(factors, designs): ``design`` (N = 1) with its backward branch scaled by each factor
    (default ``astern_band_ratios``), as one Design."""
    from ..physics.drag import scale_backward
    from ..simulate.design import concat_designs

    k = astern_band_ratios() if factors is None else np.asarray(factors, dtype=float)
    return k, concat_designs([design.replace(drag=scale_backward(design.drag, float(f))) for f in k])


def astern_sensitivity(design, factors=None, metrics=None) -> pd.DataFrame:
    """eta_E, distance and speed of ``design`` (N = 1) with its backward branch scaled by each
    factor (fast simulator, transient run for the distance); one row per factor.
    ``metrics``: the fast simulator's table of ``astern_designs`` computed elsewhere."""
    from ..simulate.steady import evaluate

    k, designs = astern_designs(design, factors)
    m = (evaluate(designs, transient=True) if metrics is None else metrics).reset_index(drop=True)
    base = int(np.argmin(np.abs(k - 1.0)))
    out = pd.DataFrame({"backward_scale": k})
    for col in ("steady_eta_effective", "eta_effective", "distance_m", "steady_speed_mean_m_s", "speed_mean_m_s",
                "steady_power_mean_kW", "power_mean_kW", "status"):
        if col in m:
            out[col] = m[col].to_numpy()
    for col in ("steady_eta_effective", "eta_effective", "distance_m"):
        if col in out:
            out[f"{col}_rel_change"] = out[col] / out[col].iloc[base] - 1.0
    return out


def astern_sensitivity_line(table: pd.DataFrame) -> str:
    lo, hi = table.iloc[0], table.iloc[-1]
    e = "steady_eta_effective" if "steady_eta_effective" in table else "eta_effective"
    return (f"astern sensitivity of the knee (backward branch x{lo['backward_scale']:.3g}..x{hi['backward_scale']:.3g}, "
            f"the transom-first C_D band 0.60-1.17 about 0.80): eta_E {lo[e]:.3g}..{hi[e]:.3g} "
            f"({100 * lo[e + '_rel_change']:+.1f} %..{100 * hi[e + '_rel_change']:+.1f} %), distance "
            f"{lo['distance_m']:.4g}..{hi['distance_m']:.4g} m ({100 * lo['distance_m_rel_change']:+.1f} %.."
            f"{100 * hi['distance_m_rel_change']:+.1f} %)")


def _step(progress):
    if progress:
        progress(1)


__all__ = ["Propulsion", "load_propulsion", "methods_for", "resistance_table", "astern_table", "drag_table",
           "run_resistance", "resistance_text", "baseline", "propeller_table", "run_propeller", "propeller_text",
           "comparison_baseline", "design_speed_metrics", "propeller_columns", "comparison_line",
           "comparison_record", "add_comparison", "forward_warning", "with_propeller", "verified_with_propeller",
           "search_comparison", "knee_design",
           "astern_band_ratios", "astern_designs", "astern_sensitivity", "astern_sensitivity_line", "KNOT"]
