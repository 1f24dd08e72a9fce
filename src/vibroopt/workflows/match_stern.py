"""Phase 2 of the two-phase method (``vibroopt match-stern``): candidate sterns ranked against
the ideal curve, a geometry -> curve surrogate and the recommended stern (files in
``results.MATCH_STERN_FILES``; docs/design-workflow.md)."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from ..config import ConfigError
from ..results import MATCH_STERN_FILES, default_run_folder, warnings_line

PERF = ("steady_eta_effective", "steady_speed_mean_m_s", "distance_m", "steady_power_mean_kW")


class CandidateError(ConfigError):
    """A candidate index or drag table that cannot be used; the message is one line."""


# ---------------------------------------------------------------------------------------
# input at the edge


@dataclass
class Candidates:
    ids: list
    geometry: np.ndarray       # (n, d) config units
    names: list                # geometry column names
    curves: list               # DragCurve per candidate, as read
    on_grid: np.ndarray        # (n, K) resampled on the common grid
    resampled: np.ndarray      # (n,) bool: the table was not on the common grid
    frame: pd.DataFrame        # the index rows as read (strings)
    path: Path


def comparison_grid(velocity_range, step):
    lo, hi = velocity_range
    neg = -np.arange(0.0, -lo + 1e-9, step)[::-1]
    pos = np.arange(0.0, hi + 1e-9, step)
    g = np.unique(np.round(np.concatenate([neg, pos, [lo, hi]]), 10))
    return g[(g >= lo - 1e-12) & (g <= hi + 1e-12)]


def read_candidates(path, geometry, id_column="stern", table_column="table", grid=None, policy="resample"):
    """Read and check a candidate index; ``CandidateError`` naming file, row, column.

    Rows are numbered as lines of the file. Tables are resolved against the index's
    folder. Every table must cover the grid's range; one on another grid is resampled
    (PCHIP, ``physics.drag.resample``) with ``policy="resample"``, rejected otherwise.
    """
    from ..iotools import read_commented_csv
    from ..physics.drag import DragCurve, DragTableError, resample

    path = Path(path)
    name = str(path)
    head_n, cols, body = read_commented_csv(path, CandidateError, name)
    need = [id_column, table_column] + list(geometry)
    missing = [c for c in need if c not in cols]
    if missing:
        kind = "geometry column" if all(m in geometry for m in missing) else "column"
        raise CandidateError(f"{name}: line {head_n}: missing {kind}{'s' if len(missing) > 1 else ''} "
                             f"{', '.join(missing)} (the header has {', '.join(cols)})")
    if not body:
        raise CandidateError(f"{name}: no candidate rows")
    rows, ids, geo, tables, line_of = [], [], [], [], []
    for n, cells in body:
        row = dict(zip(cols, cells))
        sid = row[id_column]
        where = f"{name}: line {n} ({id_column} {sid!r})" if sid else f"{name}: line {n}"
        if not sid:
            raise CandidateError(f"{where}: {id_column}: empty")
        if sid in ids:
            raise CandidateError(f"{where}: {id_column}: {sid!r} appears twice")
        values = []
        for g in geometry:
            cell = row[g]
            try:
                x = float(cell)
            except ValueError:
                raise CandidateError(f"{where}: {g}: not a number ({cell!r})") from None
            if not math.isfinite(x):
                raise CandidateError(f"{where}: {g}: must be a finite number, got {cell!r}")
            values.append(x)
        tpath = Path(row[table_column]).expanduser()
        if not row[table_column]:
            raise CandidateError(f"{where}: {table_column}: empty")
        if not tpath.is_absolute():
            tpath = path.parent / tpath
        if not tpath.is_file():
            raise CandidateError(f"{where}: {table_column}: file {row[table_column]!r} not found in {path.parent}")
        try:
            curve = DragCurve.from_csv(tpath, source=sid)
        except DragTableError as exc:
            raise CandidateError(f"{where}: {exc}") from None
        rows.append(row)
        ids.append(sid)
        geo.append(values)
        tables.append(curve)
        line_of.append(n)
    G = np.array(geo, dtype=float)
    d = G.shape[1]
    for j, g in enumerate(geometry):
        if np.ptp(G[:, j]) <= 0:
            raise CandidateError(f"{name}: {g}: the same value ({G[0, j]:g}) for every candidate: "
                                 "a parameter that does not vary cannot be fitted; leave it out of match_stern.geometry")
    if len(ids) < d + 2:
        raise CandidateError(f"{name}: {len(ids)} candidates for {d} geometry parameters: the surrogate needs at "
                             f"least {d + 2} (and many more to be useful)")
    grid = np.asarray(grid, dtype=float)
    lo, hi = float(grid[0]), float(grid[-1])
    on_grid = np.empty((len(ids), grid.size))
    resampled = np.zeros(len(ids), dtype=bool)
    for i, (sid, curve) in enumerate(zip(ids, tables)):
        v = curve.velocity
        where = f"{name}: line {line_of[i]} ({id_column} {sid!r})"
        if v[0] > lo + 1e-9 or v[-1] < hi - 1e-9:
            raise CandidateError(f"{where}: table {rows[i][table_column]} spans {v[0]:g} .. {v[-1]:g} m/s, the "
                                 f"comparison needs {lo:g} .. {hi:g} m/s (match_stern.velocity_range_m_s); "
                                 "extend the table or narrow the range")
        inside = v[(v >= lo - 1e-9) & (v <= hi + 1e-9)]
        same = inside.size == grid.size and np.allclose(inside, grid, atol=1e-9, rtol=0)
        if not same:
            if policy == "reject":
                step = np.diff(v)
                raise CandidateError(
                    f"{where}: table {rows[i][table_column]} is on another speed grid ({v.size} points, steps "
                    f"{step.min():g} .. {step.max():g} m/s) than the comparison grid ({grid.size} points every "
                    f"{np.diff(grid).min():g} m/s from {lo:g} to {hi:g}); resample it or set "
                    "match_stern.grid_policy: resample")
            resampled[i] = True
        on_grid[i] = resample(curve, grid).force[0]
    frame = pd.DataFrame(rows)
    return Candidates(ids, G, list(geometry), tables, on_grid, resampled, frame, path)


# ---------------------------------------------------------------------------------------
# where the hull lives


class DissipationWeights(NamedTuple):
    """Shares of the steady motion on a velocity grid."""

    weight: np.ndarray         # (K,) share of the dissipated power, summing to 1
    time_share: np.ndarray     # (K,) share of the time
    outside: float             # share of the dissipated power outside the grid's range
    orbit: object              # design_flow.turn.Orbit
    speeds: np.ndarray         # hull speeds on the fine phase nodes [m/s]


def dissipation_weights(design, curve, grid, nodes=192, fine=4096) -> DissipationWeights:
    """Weights (K,) on ``grid``: the share of the power the steady motion dissipates at each
    velocity (time density x |F v|), with the share that falls outside the grid's range.

    The periodic orbit (``design_flow.turn.solve_orbit``) is resampled spectrally on
    ``fine`` phase nodes and its dissipated power binned onto the grid by linear hats.
    """
    from ..design_flow.turn import machine_params, solve_orbit, turn_geometry
    from ..simulate import _quadrature as quad

    orbit = solve_orbit(design, curve, nodes)
    if not orbit.converged:
        raise RuntimeError("the target design has no steady orbit: check the target curve and machine")
    p = machine_params(design)
    geo = turn_geometry(p, fine)
    r = quad.resample_periodic(orbit.ripple[None, :], fine)[0]
    V = orbit.speed - float(np.dot(orbit.weight, orbit.ripple - p["speed"] * turn_geometry(p, nodes)["q1"] / p["inertia"]))
    y = V + r - p["speed"] * geo["q1"] / p["inertia"]
    f = curve(y)
    power = geo["weight"] * np.abs(f * y)
    g = np.asarray(grid, dtype=float)
    w = np.zeros(g.size)
    inside = (y >= g[0]) & (y <= g[-1])
    j = np.clip(np.searchsorted(g, y[inside], side="right") - 1, 0, g.size - 2)
    t = (y[inside] - g[j]) / (g[j + 1] - g[j])
    np.add.at(w, j, power[inside] * (1 - t))
    np.add.at(w, j + 1, power[inside] * t)
    total = float(power.sum())
    outside = float(power[~inside].sum() / total) if total > 0 else 0.0
    time_w = np.zeros(g.size)
    np.add.at(time_w, j, geo["weight"][inside] * (1 - t))
    np.add.at(time_w, j + 1, geo["weight"][inside] * t)
    return DissipationWeights(w / w.sum(), time_w, outside, orbit, y)


# ---------------------------------------------------------------------------------------
# simulation


def simulate_curves(design, curves, transient=True):
    """Metrics (DataFrame) of the machine with each curve (DragCurve list; any grids)."""
    from ..physics.drag import DragCurve
    from ..simulate.steady import evaluate

    out = [None] * len(curves)
    groups = {}
    for i, c in enumerate(curves):
        groups.setdefault(tuple(np.round(c.velocity, 12)), []).append(i)
    for key, idx in groups.items():
        grid = np.array(key)
        force = np.vstack([curves[i].force for i in idx])
        batch = DragCurve(grid, force, validate=False)
        res = evaluate(design.take(np.zeros(len(idx), dtype=int)).replace(drag=batch), transient=transient)
        for k, i in enumerate(idx):
            out[i] = res.iloc[k]
    return pd.DataFrame(out).reset_index(drop=True)


class ValidCurve(NamedTuple):
    curve: object              # physics.drag.DragCurve
    repaired: bool


def valid_curve(grid, force, source) -> ValidCurve:
    """A DragCurve of ``force`` on ``grid``, made valid if a predicted curve is not quite
    (zero at v = 0, the sign of v, strictly increasing: a running maximum)."""
    from ..physics.drag import DragCurve, DragTableError

    f = np.asarray(force, dtype=float).copy()
    f[grid == 0] = 0.0
    try:
        return ValidCurve(DragCurve(grid, f, source=source), False)
    except DragTableError:
        pass
    f = np.where(grid < 0, np.minimum(f, -1e-9), np.where(grid > 0, np.maximum(f, 1e-9), 0.0))
    for k in range(1, f.size):
        f[k] = max(f[k], f[k - 1] + 1e-9 * max(abs(f[k - 1]), 1.0))
    f[grid == 0] = 0.0
    return ValidCurve(DragCurve(grid, f, source=source + " (repaired to a valid drag curve)", validate=False), True)


# ---------------------------------------------------------------------------------------
# the workflow


@dataclass
class MatchSternResult:
    out: Path
    candidates: pd.DataFrame
    recommendation: dict
    summary: dict
    text: str = ""
    extra: dict = field(default_factory=dict)


class Weighting(NamedTuple):
    """Where the target's steady motion dissipates its power, on the comparison grid."""

    weight: np.ndarray         # (K,) the mismatch weights, summing to 1
    time_share: np.ndarray     # (K,) the share of time at each grid velocity
    outside: float             # share of the dissipated power outside the grid
    reference_N: float         # the target's weighted RMS: the scale of a mismatch [N]


class Ranking(NamedTuple):
    """candidates.csv, the target's own metrics and each candidate's mismatch (index order)."""

    table: pd.DataFrame
    target: pd.Series
    mismatch_N: np.ndarray     # (n,) weighted RMS against the target [N]


class SurrogateCheck(NamedTuple):
    """The fitted surrogate, its leave-one-out residuals and the held-out recovery."""

    surrogate: object          # design_flow.surrogate.CurveSurrogate
    options: dict
    residual: np.ndarray       # (n, K) own curve - leave-one-out prediction [N]
    loo_rms: np.ndarray        # (n,) weighted RMS of the residual [N]
    table: pd.DataFrame        # surrogate_loo.csv
    recovery_error: np.ndarray  # (n, d) held-out geometry error / range
    recovery_z: np.ndarray     # (n, d) the same in units of its uncertainty


class Recommended(NamedTuple):
    """The matched geometry, its predicted curve and the LOO spread of its performance."""

    match: object              # design_flow.surrogate.MatchResult
    curve: object              # the valid DragCurve of the prediction
    record: dict               # recommendation.json
    propagation: pd.DataFrame  # propagation.csv


def match_stern(config_path, out=None) -> MatchSternResult:
    """Run phase 2 on a config with a ``match_stern:`` section; write its run folder."""
    started = time.perf_counter()
    path = Path(config_path)
    cfg, out = _load(path, out)
    ms = cfg.match_stern
    design = cfg.to_design()
    grid = comparison_grid(ms.velocity_range_m_s, ms.grid_step_m_s)
    cand = _read_inputs(path, ms, design.drag, grid)
    t_grid = design.drag(grid)
    t_grid[grid == 0] = 0.0
    weighting = _weighting(design, grid, t_grid, ms)
    ranking = rank_candidates(design, cand, t_grid, weighting, ms)          # (a)
    check = check_surrogate(design, cand, grid, weighting, ms)              # (b)
    rec = recommend(design, cand, grid, t_grid, weighting, check, ranking, ms)
    summary = _summary(path, ms, cand, grid, weighting, ranking, check, rec)
    curves = pd.DataFrame({"velocity_m_s": grid, "target_N": t_grid, "recommended_N": rec.curve.force[0],
                           "recommended_band_lo_N": rec.match.curve + np.min(check.residual, axis=0),
                           "recommended_band_hi_N": rec.match.curve + np.max(check.residual, axis=0),
                           "recommended_loo_std_N": np.std(check.residual, axis=0, ddof=1)})
    for i, sid in enumerate(cand.ids):
        curves[f"candidate:{sid}"] = cand.on_grid[i]
    weights = pd.DataFrame({"velocity_m_s": grid, "target_N": t_grid, "weight": weighting.weight,
                            "time_share": weighting.time_share})
    tables = {"candidates": ranking.table, "weights": weights, "curves": curves, "surrogate_loo": check.table,
              "propagation": rec.propagation}
    _write(out, cfg, tables, rec.record, summary, started)
    res = MatchSternResult(out, ranking.table, rec.record, summary)
    res.text = summary_text(res)
    return res


def _load(path: Path, out):
    """The config (with a match_stern: section) and the run folder, checked replaceable."""
    from ..config import load_config
    from ..results import check_replaceable

    cfg = load_config(path)
    if cfg.match_stern is None:
        raise ConfigError(f"{path}: match_stern: missing required key (match-stern needs a match_stern: section)")
    out = Path(out) if out is not None else default_run_folder(path)
    check_replaceable(out)
    return cfg, out


def _read_inputs(path: Path, ms, target, grid) -> Candidates:
    """The candidates on the grid, after checking that the target spans the grid and that
    the config's column names are columns of the index (errors name the config key)."""
    from ..iotools import read_commented_csv

    if target.velocity[0] > grid[0] + 1e-9 or target.velocity[-1] < grid[-1] - 1e-9:
        raise ConfigError(f"{path}: drag.table: the target spans {target.velocity[0]:g} .. {target.velocity[-1]:g} m/s, "
                          f"match_stern.velocity_range_m_s needs {grid[0]:g} .. {grid[-1]:g}")
    _, cols, _ = read_commented_csv(ms.candidates, CandidateError)
    for key, names in (("match_stern.id_column", [ms.id_column]), ("match_stern.table_column", [ms.table_column]),
                       ("match_stern.geometry", ms.geometry)):
        bad = [c for c in names if c not in cols]
        if bad:  # the config names a column the index does not have: the config's key is wrong
            raise ConfigError(f"{path}: {key}: {bad[0]!r} is not a column of {ms.candidates} "
                              f"(its columns: {', '.join(cols)})")
    return read_candidates(ms.candidates, ms.geometry, ms.id_column, ms.table_column, grid, ms.grid_policy)


def _weighting(design, grid, t_grid, ms) -> Weighting:
    """The dissipated-power weights (or uniform ones) and the target's weighted RMS."""
    dw = dissipation_weights(design, design.drag, grid, ms.nodes)
    W = np.full(grid.size, 1.0 / grid.size) if ms.weighting == "uniform" else dw.weight
    return Weighting(W, dw.time_share, dw.outside, float(np.sqrt(np.sum(W * t_grid**2))))


def rank_candidates(design, cand: Candidates, t_grid, weighting: Weighting, ms) -> Ranking:
    """Every candidate simulated with the machine, its mismatch to the target and its rank
    by eta_E and by mismatch."""
    from ..design_flow.surrogate import weighted_rms

    sims = simulate_curves(design, cand.curves, ms.transient)
    tgt = simulate_curves(design, [design.drag], ms.transient).iloc[0]
    mis = weighted_rms(cand.on_grid - t_grid, weighting.weight)
    table = pd.DataFrame({"stern": cand.ids})
    for j, g in enumerate(cand.names):
        table[g] = cand.geometry[:, j]
    table["resampled"] = cand.resampled
    if "source" in cand.frame:
        table["source"] = cand.frame["source"].to_numpy()
    table["mismatch_N"] = mis
    table["mismatch_rel"] = mis / weighting.reference_N
    for m in PERF + ("status", "warnings"):
        table[m] = sims[m].to_numpy()
    for m in PERF:
        table[f"{m}_minus_target"] = table[m] - float(tgt[m])
    # a stern the simulator cannot follow (status not "ok", NaN metrics) ranks last
    table["rank_eta"] = table["steady_eta_effective"].rank(ascending=False, method="min", na_option="bottom").astype(int)
    table["rank_match"] = table["mismatch_N"].rank(ascending=True, method="min", na_option="bottom").astype(int)
    return Ranking(table.sort_values(["rank_eta", "rank_match"]).reset_index(drop=True), tgt, mis)


def check_surrogate(design, cand: Candidates, grid, weighting: Weighting, ms) -> SurrogateCheck:
    """The surrogate fitted on every candidate; its leave-one-out error as curves and as
    performance; each candidate held out and its geometry recovered from its own curve."""
    from ..design_flow.surrogate import CurveSurrogate, holdout_recovery, leave_one_out, weighted_rms

    so, W = ms.surrogate, weighting.weight
    opts = dict(energy=so.energy, components=so.components, kernel=so.kernel, smoothing=so.smoothing,
                epsilon=so.epsilon, degree=so.degree)
    sur = CurveSurrogate.fit(cand.geometry, cand.on_grid, **opts)
    loo = leave_one_out(cand.geometry, cand.on_grid, **opts)
    resid = cand.on_grid - loo
    loo_rms = weighted_rms(resid, W)
    loo_curves = [valid_curve(grid, loo[i], f"LOO {cand.ids[i]}")[0] for i in range(len(cand.ids))]
    own = [valid_curve(grid, cand.on_grid[i], cand.ids[i])[0] for i in range(len(cand.ids))]
    loo_sim = simulate_curves(design, loo_curves, ms.transient)
    own_sim = simulate_curves(design, own, ms.transient)
    loo_table = pd.DataFrame({"stern": cand.ids, "loo_mismatch_N": loo_rms,
                              "loo_mismatch_rel": loo_rms / weighting.reference_N,
                              "loo_max_abs_error_N": np.max(np.abs(resid), axis=1)})
    for m in ("steady_eta_effective", "distance_m", "steady_speed_mean_m_s"):
        loo_table[f"{m}_own"] = own_sim[m].to_numpy()
        loo_table[f"{m}_loo"] = loo_sim[m].to_numpy()
        loo_table[f"{m}_loo_error"] = loo_table[f"{m}_loo"] - loo_table[f"{m}_own"]
    held = holdout_recovery(cand.geometry, cand.on_grid, W, starts=min(5, ms.starts), **opts)
    for j, g in enumerate(cand.names):
        loo_table[f"{g}_recovered"] = held.recovered[:, j]
        loo_table[f"{g}_recovery_error_rel_range"] = held.error_rel_range[:, j]
        loo_table[f"{g}_recovery_z"] = held.z[:, j]
    return SurrogateCheck(sur, opts, resid, loo_rms, loo_table, held.error_rel_range, held.z)


def recommend(design, cand: Candidates, grid, t_grid, weighting: Weighting, check: SurrogateCheck,
              ranking: Ranking, ms) -> Recommended:
    """The geometry whose predicted curve best matches the target (multi-start from the
    best-matching candidates), simulated, and simulated again with each LOO residual added."""
    from ..design_flow.surrogate import match

    sur, resid, names = check.surrogate, check.residual, cand.names
    table, tgt = ranking.table, ranking.target
    order = np.argsort(ranking.mismatch_N)
    starts = np.vstack([sur.scale(cand.geometry[order[: ms.starts]]), np.full((1, len(names)), 0.5)])
    rec = match(sur, t_grid, weighting.weight, starts, scale=weighting.reference_N)
    rec_curve, repaired = valid_curve(grid, rec.curve, "recommended stern (surrogate prediction)")
    rec_sim = simulate_curves(design, [rec_curve], ms.transient).iloc[0]
    # the surrogate's error spread into performance: recommended + each LOO residual
    pert = [valid_curve(grid, rec.curve + resid[i], f"recommended + LOO residual {cand.ids[i]}")[0]
            for i in range(len(cand.ids))]
    pert_sim = simulate_curves(design, pert, ms.transient)
    prop = pd.DataFrame({"residual_of": cand.ids})
    for m in PERF:
        prop[m] = pert_sim[m].to_numpy()
    prop["status"] = pert_sim["status"].to_numpy()
    prop["warnings"] = pert_sim["warnings"].to_numpy()
    nearest = int(np.argmin(np.linalg.norm(sur.scale(cand.geometry) - rec.scaled, axis=1)))

    def spread(m):
        v = prop[m].to_numpy(dtype=float)
        v = v[np.isfinite(v)]
        return {"predicted": float(rec_sim[m]), "std": float(np.std(v, ddof=1)) if v.size > 1 else float("nan"),
                "min": float(v.min()) if v.size else float("nan"), "max": float(v.max()) if v.size else float("nan"),
                "target": float(tgt[m])}

    record = {
        "geometry": dict(zip(names, rec.geometry.tolist())),
        "geometry_scaled": dict(zip(names, rec.scaled.tolist())),
        "at_box_bound": dict(zip(names, rec.at_bound.tolist())),
        "mismatch_N": rec.mismatch, "mismatch_rel": rec.mismatch / weighting.reference_N,
        "curve_repaired": bool(repaired), "nearest_candidate": cand.ids[nearest],
        "status": str(rec_sim["status"]), "warnings": str(rec_sim["warnings"]),
        "performance": {m: spread(m) for m in PERF},
        "starts": rec.starts,
        "best_candidate_by_match": table.sort_values("rank_match").iloc[0]["stern"],
        "best_candidate_by_eta": table.iloc[0]["stern"],
    }
    return Recommended(rec, rec_curve, record, prop)


def _summary(path, ms, cand: Candidates, grid, weighting: Weighting, ranking: Ranking, check: SurrogateCheck,
             rec: Recommended) -> dict:
    """run.json's summary (its wall time is added when the folder is written)."""
    from ..results import warning_counts_of

    so, sur, loo_rms, ref = ms.surrogate, check.surrogate, check.loo_rms, weighting.reference_N
    tgt = ranking.target
    loo_table = check.table
    return {
        "config": str(path), "candidates": str(cand.path), "n_candidates": len(cand.ids),
        "resampled": int(cand.resampled.sum()), "geometry": cand.names,
        "grid": {"range_m_s": [float(grid[0]), float(grid[-1])], "step_m_s": ms.grid_step_m_s, "points": grid.size},
        "weighting": ms.weighting, "dissipated_power_outside_grid": weighting.outside,
        "target": {m: float(tgt[m]) for m in PERF}, "target_weighted_rms_N": ref,
        "surrogate": {"components": sur.basis.size, "energy": sur.basis.energy, "kernel": so.kernel,
                      "smoothing": so.smoothing,
                      "loo_mismatch_N_mean": float(loo_rms.mean()), "loo_mismatch_N_max": float(loo_rms.max()),
                      "loo_mismatch_rel_mean": float(loo_rms.mean() / ref),
                      "loo_mismatch_rel_max": float(loo_rms.max() / ref),
                      "loo_eta_abs_error_mean": float(np.nanmean(np.abs(loo_table["steady_eta_effective_loo_error"]))),
                      "loo_eta_abs_error_max": float(np.nanmax(np.abs(loo_table["steady_eta_effective_loo_error"]))),
                      "loo_distance_abs_error_mean_m": float(np.nanmean(np.abs(loo_table["distance_m_loo_error"]))),
                      "loo_distance_abs_error_max_m": float(np.nanmax(np.abs(loo_table["distance_m_loo_error"])))},
        "holdout_recovery": {g: {"max_abs_error_rel_range": float(np.max(np.abs(check.recovery_error[:, j]))),
                                 "median_abs_error_rel_range": float(np.median(np.abs(check.recovery_error[:, j]))),
                                 "max_abs_z": float(np.max(np.abs(check.recovery_z[:, j])))}
                             for j, g in enumerate(cand.names)},
        "recommendation": {k: v for k, v in rec.record.items() if k != "starts"},
        "warning_counts": warning_counts_of(target=pd.DataFrame([tgt]), candidates=ranking.table,
                                            recommended=pd.DataFrame([rec.record])),
        "transient": ms.transient,
    }


def _write(out: Path, cfg, tables: dict, recommendation: dict, summary: dict, started: float):
    """The run folder: the tables, recommendation.json, run.json and the figures."""
    from .. import plots
    from ..results import finish_run, run_folder, run_metadata, write_json, write_table

    meta = run_metadata(cfg.to_dict(), None)
    with run_folder(out) as run_dir:
        for key, frame in tables.items():
            write_table(run_dir / MATCH_STERN_FILES[key], frame)
        write_json(run_dir / MATCH_STERN_FILES["recommendation"], recommendation)
        finish_run(run_dir, meta, summary, started, lambda: plots.plot_match_stern(run_dir, name=out.name))


def _fmt(v, digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    a = abs(v)
    return f"{v:.{digits}g}" if (a == 0 or 1e-3 <= a < 1e6) else f"{v:.3e}"


def summary_text(res: MatchSternResult) -> str:
    s = res.summary
    t = s["target"]
    sur = s["surrogate"]
    rec = res.recommendation
    geo = s["geometry"]
    lines = [
        f"{Path(s['config']).name}: {s['n_candidates']} candidate sterns from {Path(s['candidates']).name} "
        f"({s['resampled']} resampled onto the common grid, {s['grid']['points']} points every "
        f"{s['grid']['step_m_s']:g} m/s over {s['grid']['range_m_s'][0]:g} .. {s['grid']['range_m_s'][1]:g} m/s)",
        f"target with this machine: steady eta_E {_fmt(t['steady_eta_effective'])}, steady speed "
        f"{_fmt(t['steady_speed_mean_m_s'])} m/s, distance {_fmt(t['distance_m'])} m, P_mav {_fmt(t['steady_power_mean_kW'])} kW",
        f"mismatch weighted by the target motion's dissipated power ({s['weighting']}); "
        f"{100 * s['dissipated_power_outside_grid']:.1f} % of it lies outside the grid",
        "",
        "(a) candidates ranked by achieved eta_E (mismatch: power-weighted RMS, relative to the target's):",
        f"  {'rank':>4} {'stern':<6} " + " ".join(f"{g:>18}" for g in geo)
        + f" {'eta_E':>8} {'d eta':>8} {'dist [m]':>9} {'d dist':>8} {'mismatch':>9} {'match rank':>10}",
    ]
    for _, r in res.candidates.head(10).iterrows():
        lines.append(f"  {int(r['rank_eta']):>4} {r['stern']:<6} " + " ".join(f"{r[g]:>18.4g}" for g in geo)
                     + f" {r['steady_eta_effective']:>8.4f} {r['steady_eta_effective_minus_target']:>+8.4f}"
                     f" {r['distance_m']:>9.1f} {r['distance_m_minus_target']:>+8.1f} {r['mismatch_rel']:>9.3f}"
                     f" {int(r['rank_match']):>10}")
    if len(res.candidates) > 10:
        lines.append(f"  ... {len(res.candidates) - 10} more in candidates.csv")
    lines += [
        "",
        f"(b) surrogate: {sur['components']} principal curves ({100 * sur['energy']:.3f} % of the variance), "
        f"RBF {sur['kernel']}; leave-one-out mismatch {_fmt(sur['loo_mismatch_N_mean'])} N mean, "
        f"{_fmt(sur['loo_mismatch_N_max'])} N max ({100 * sur['loo_mismatch_rel_mean']:.2f} % / "
        f"{100 * sur['loo_mismatch_rel_max']:.2f} % of the target); in eta_E {_fmt(sur['loo_eta_abs_error_mean'])} mean, "
        f"{_fmt(sur['loo_eta_abs_error_max'])} max; in distance {_fmt(sur['loo_distance_abs_error_mean_m'])} m mean, "
        f"{_fmt(sur['loo_distance_abs_error_max_m'])} m max",
        "held-out check (each candidate left out, its geometry recovered from its own curve): error / range "
        + ", ".join(f"{g} median {_fmt(h['median_abs_error_rel_range'], 2)} max {_fmt(h['max_abs_error_rel_range'], 2)}"
                    for g, h in s["holdout_recovery"].items())
        + "; largest error in units of the uncertainty the LOO error implies: "
        + f"{max(h['max_abs_z'] for h in s['holdout_recovery'].values()):.2f} sigma",
        "recommended geometry: " + ", ".join(
            f"{g} = {_fmt(v)}" + (" (at the candidates' bound)" if rec["at_box_bound"][g] else "")
            for g, v in rec["geometry"].items())
        + f"; nearest candidate {rec['nearest_candidate']}",
        f"  predicted mismatch {100 * rec['mismatch_rel']:.2f} % of the target"
        + (" (the predicted curve needed repair to be a valid drag curve)" if rec["curve_repaired"] else ""),
    ]
    for m in ("steady_eta_effective", "steady_speed_mean_m_s", "distance_m"):
        p = rec["performance"][m]
        lines.append(f"  {m}: predicted {_fmt(p['predicted'])} (target {_fmt(p['target'])}); with the surrogate's "
                     f"LOO errors {_fmt(p['min'])} .. {_fmt(p['max'])} (std {_fmt(p['std'], 2)})")
    lines.append(warnings_line(s["warning_counts"]))
    lines.append("")
    lines.append(f"wall time {s['wall_time_s']:.1f} s; results in {res.out}/")
    return "\n".join(lines)


__all__ = ["CandidateError", "Candidates", "read_candidates", "comparison_grid", "dissipation_weights",
           "DissipationWeights", "simulate_curves", "valid_curve", "ValidCurve", "match_stern", "MatchSternResult",
           "summary_text", "rank_candidates", "Ranking", "check_surrogate", "SurrogateCheck", "recommend",
           "Recommended", "Weighting"]
