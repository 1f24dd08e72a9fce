"""The figures of an ideal-drag run: the front's drag curves and the fronts."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .. import results
from .style import _eta_colours, _figure, _label, _limits, _save_as, _set_limits
from ..results import IDEAL_DRAG_FIGURES, IDEAL_DRAG_FILES, PROPULSION_FILES


def plot_ideal_drag_curves(run_dir, path=None, name=None):
    """The front's drag curves coloured by the first objective (an efficiency), with the
    forward branch (table points and its C2 fit), the lower bound and the physical cap:
    forces over the whole speed range (left) and the backward branches as a share of the
    way from the lower bound to the cap (right), each design's deepest backward hull
    speed marked. Reads curves.csv, pareto.csv, eps_front.csv, run.json."""
    from matplotlib.cm import ScalarMappable

    run_dir = Path(run_dir)
    name = run_dir.name if name is None else name
    summary = results.read_json(run_dir / IDEAL_DRAG_FILES["run"])["summary"]
    m1 = summary["objectives"][0]["metric"]
    curves = results.read_table(run_dir / IDEAL_DRAG_FILES["curves"])
    front = results.read_table(run_dir / IDEAL_DRAG_FILES["pareto"])
    eps = results.read_table(run_dir / IDEAL_DRAG_FILES["eps_front"])
    v = curves["velocity_m_s"].to_numpy()
    back = v < 0
    s = -v[back]
    cap, low = -curves["cap_N"].to_numpy()[back], -curves["lower_N"].to_numpy()[back]
    gap = np.where(cap - low > 0, cap - low, np.nan)
    vals = np.concatenate([front[m1].to_numpy(float), eps[m1].to_numpy(float)])
    norm, cmap = _eta_colours(vals)
    fig, axes = _figure(1, 2, (12.4, 5.0))
    left, right = axes[0]
    vmin = min(float(np.nanmin(front["hull_speed_min_m_s"])), float(np.nanmin(eps["hull_speed_min_m_s"])))
    lo_v = max(float(v[0]), 1.15 * vmin)
    hi_v = min(float(v[-1]), max(8.0, 1.1 * float(np.nanmax(eps["hull_speed_max_m_s"]))))
    view = (v >= lo_v) & (v <= hi_v)
    left.fill_between(v[back & view], -cap[view[back]] / 1e3, -1.05 * np.nanmax(cap[view[back]]) / 1e3,
                      color="tab:red", alpha=0.10, lw=0, label="beyond the cap")
    left.plot(v[back & view], -cap[view[back]] / 1e3, color="tab:red", lw=1.4, ls=(0, (4, 2)), zorder=6,
              label="cap (bluff body + hull resistance)")
    left.plot(v[back & view], -low[view[back]] / 1e3, color="k", ls="--", lw=1.0, label="lower bound")
    fwd = (v >= 0) & view
    left.plot(v[fwd], curves["forward_fit_N"].to_numpy()[fwd] / 1e3, color="k", lw=1.6, label="forward branch (C2 fit)")
    table = curves["table_N"].to_numpy()
    tab = np.isfinite(table) & view
    left.plot(v[tab], table[tab] / 1e3, "o", ms=2.5, color="0.35", label="drag table (forward kept, backward replaced)")
    for k, (_, row) in enumerate(front.iterrows(), start=1):
        f = curves[f"nsga2:{k}"].to_numpy()
        col = cmap(norm(row[m1]))
        left.plot(v[back & view], f[back & view] / 1e3, color=col, lw=0.6, alpha=0.5)
        right.plot(s, (-f[back] - low) / gap, color=col, lw=0.6, alpha=0.5)
    for k, (_, row) in enumerate(eps.iterrows(), start=1):
        f = curves[f"eps:{k}"].to_numpy()
        col = cmap(norm(row[m1]))
        left.plot(v[back & view], f[back & view] / 1e3, color=col, lw=2.0)
        right.plot(s, (-f[back] - low) / gap, color=col, lw=2.0)
        right.plot([-row["hull_speed_min_m_s"]], [1.06], marker="v", color=col, ms=6)
        right.annotate(str(row["target_id"]).replace("target_", ""), (-row["hull_speed_min_m_s"], 1.08),
                       fontsize=6, ha="center", va="bottom", color=col)
    left.plot([], [], color="0.4", lw=0.6, label=f"NSGA-II front ({len(front)} curves)")
    left.plot([], [], color="0.4", lw=2.0, label=f"epsilon-constraint (IPOPT) front ({len(eps)}, exported)")
    left.axhline(0, color="0.6", lw=0.5)
    left.axvline(0, color="0.6", lw=0.5)
    left.set_xlim(lo_v, hi_v)
    left.set_xlabel("hull velocity ẏ [m/s] (negative: stern first)")
    left.set_ylabel("drag force F_id [kN]")
    left.set_title("drag curves of the fronts", fontsize=9)
    left.legend(fontsize=7, loc="lower right")
    right.set_xlim(0, min(float(s.max()), 1.15 * -vmin))
    right.set_ylim(-0.02, 1.14)
    right.axhline(1.0, color="tab:red", lw=1.0, ls=(0, (4, 2)))
    right.axhline(0.0, color="k", lw=0.8, ls="--")
    right.set_xlabel("backward speed |ẏ| [m/s]")
    right.set_ylabel("(|F_id| − lower bound) / (cap − lower bound) [-]")
    right.set_title("backward branch between the lower bound (0) and the cap (1); ▼ deepest backward hull speed",
                    fontsize=8)
    knots = summary.get("knot_speeds_m_s") or []
    for k in knots:
        right.axvline(k, color="0.85", lw=0.6, zorder=0)
    for ax in (left, right):
        ax.grid(alpha=0.3)
    sm = ScalarMappable(norm=norm, cmap=cmap)
    bar = fig.colorbar(sm, ax=[left, right], pad=0.01, fraction=0.03)
    bar.set_label(_label(m1))
    budget = summary.get("cap_fraction_mean_max")
    free = ", ".join(summary.get("free_machine") or []) or "fixed machine"
    fig.suptitle(f"{name}: ideal drag curves (phase 1; {free}"
                 + (f"; stern budget: mean cap fraction ≤ {budget:g}" if budget is not None else "") + ")",
                 fontsize=11)
    return _save_as(fig, path or run_dir / IDEAL_DRAG_FIGURES["curves"], "png")


def plot_ideal_drag_fronts(run_dir, path=None, name=None):
    """NSGA-II's front against the epsilon-constraint (IPOPT) front on the same objectives,
    every feasible design evaluated behind them, an arrow from each refinement's start to
    its result (grey when the result was not better and the start was returned), the
    hypervolumes in the legend; with propeller.csv (a config with ``hull:``) the twin
    propellers' eta_D(v) over the fronts, dashed where its resistance method is outside its
    validity. Reads history.parquet, pareto.csv, refined.csv, eps_front.csv, run.json
    (and propeller.csv)."""
    run_dir = Path(run_dir)
    name = run_dir.name if name is None else name
    summary = results.read_json(run_dir / IDEAL_DRAG_FILES["run"])["summary"]
    (m1, s1), (m2, s2) = [(o["metric"], o["sense"]) for o in summary["objectives"]]
    history = results.read_table(run_dir / IDEAL_DRAG_FILES["history"])
    front = results.read_table(run_dir / IDEAL_DRAG_FILES["pareto"])
    refined = results.read_table(run_dir / IDEAL_DRAG_FILES["refined"])
    eps = results.read_table(run_dir / IDEAL_DRAG_FILES["eps_front"])
    hv = summary["hypervolume"]
    fig, axes = _figure(1, 1, (8.2, 5.6))
    ax = axes[0, 0]
    feas = history[history["feasible"].astype(bool)]
    ax.scatter(feas[m2], feas[m1], s=5, color="0.78", lw=0, label=f"feasible designs NSGA-II evaluated ({len(feas)})")
    for table, style, label in (
            (front, dict(color="tab:blue", marker="o", ms=4), f"NSGA-II front ({len(front)}), hypervolume {hv['nsga2']:.4f}"),
            (eps, dict(color="tab:red", marker="*", ms=10),
             f"epsilon-constraint front (IPOPT, {len(eps)}), hypervolume {hv['epsilon_constraint']:.4f}")):
        x, y = _staircase(table[m2].to_numpy(float), table[m1].to_numpy(float), s2, s1)
        ax.plot(x, y, color=style["color"], lw=0.8, alpha=0.8)
        ax.plot(table[m2], table[m1], ls="none", label=label, mec="k" if style["marker"] == "*" else style["color"],
                mew=0.4, **style)
    for _, r in refined.iterrows():
        x0, y0 = r["start_" + m2], r["start_" + m1]
        x1, y1 = r["result_" + m2], r["result_" + m1]
        kept = bool(r["accepted"])
        if np.all(np.isfinite([x0, y0, x1, y1])):
            ax.annotate("", (x1, y1), (x0, y0), arrowprops=dict(arrowstyle="->", lw=0.8,
                                                                color="tab:red" if kept else "0.55",
                                                                ls="-" if kept else ":"))
        if np.isfinite(r["target"]):
            ax.axvline(r["target"], color="tab:red", lw=0.4, alpha=0.35, ls="--", zorder=0)
    for _, r in eps.iterrows():
        ax.annotate(str(r["target_id"]).replace("target_", ""), (r[m2], r[m1]), fontsize=7,
                    xytext=(4, 4), textcoords="offset points", color="tab:red")
    ax.plot([], [], color="tab:red", lw=0.8, label="start → IPOPT result (kept)")
    ax.plot([], [], color="0.55", lw=0.8, ls=":", label="start → result not better (start returned)")
    ax.plot([], [], color="tab:red", lw=0.4, ls="--", alpha=0.5, label="epsilon targets")
    xs = pd.concat([front[m2], eps[m2]])
    ys = pd.concat([front[m1], eps[m1]])
    lim_x = _limits(xs, 0.08)
    prop_path = run_dir / PROPULSION_FILES["propeller"]
    over = prop_path.is_file() and m2 in _SPEEDS and lim_x is not None
    if over:
        ys = pd.concat([ys, _plot_propeller(ax, results.read_table(prop_path), lim_x, summary)])
    _set_limits(ax, lim_x, _limits(ys, 0.1))
    ax.set_xlabel(_label(m2, s2))
    ax.set_ylabel(_label(m1, s1) + ("\nand η_D of the twin propellers [-]" if over else ""))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best", framealpha=0.9)
    ref = summary["hypervolume"].get("reference_point")
    ax.set_title("hypervolume normalised by the union's ideal and nadir; reference point "
                 + (", ".join(f"{m} = {v:.4g}" for m, v in zip((m1, m2), ref)) if ref else "-"), fontsize=7)
    fig.suptitle(f"{name}: NSGA-II against the gradient-based epsilon-constraint front", fontsize=11)
    return _save_as(fig, path or run_dir / IDEAL_DRAG_FIGURES["fronts"], "png")


#: mean-speed metrics: the fronts' axis the propellers' eta_D(v) can be drawn against
_SPEEDS = ("steady_speed_mean_m_s", "speed_mean_m_s")


def _plot_propeller(ax, propeller: pd.DataFrame, lim_x, summary) -> pd.Series:
    """The propellers' eta_D(v) over the fronts' x range (and one row beyond each end), the
    refined knee's eta_E against it; returns the eta_D values drawn (for the limits)."""
    from .propulsion import plot_validity

    v = propeller["speed_m_s"].to_numpy(float)
    inside = np.flatnonzero((v >= lim_x[0]) & (v <= lim_x[1]))
    if not inside.size:
        return pd.Series(dtype=float)
    shown = propeller.iloc[max(inside[0] - 1, 0):inside[-1] + 2]
    method = ((summary.get("propeller") or {}).get("installation") or {}).get("resistance_method") or "its method"
    valid = shown["valid"].to_numpy(bool)
    state = ("dashed where " if valid.any() else "dashed: ") + f"{method} is outside its validity"
    if valid.all():
        state = f"{method} inside its validity"
    plot_validity(ax, shown["speed_m_s"].to_numpy(float), shown["eta_D"].to_numpy(float), valid,
                  "k", f"twin propellers η_D(V) on {method} (propeller.csv;\n{state})", lw=2.0)
    for label, rec in ((summary.get("propeller") or {}).get("designs") or {}).items():
        if "(knee)" in label and np.isfinite(rec["propeller_eta_D"]):
            x, e, d = rec["speed_m_s"], rec["eta_E"], rec["propeller_eta_D"]
            ax.plot([x, x], [e, d], color="tab:red", lw=0.9, ls=":")
            ax.annotate(f"knee {label.split()[0].replace('target_', '')} at {x:.2f} m/s:\nη_E {e:.3f}, "
                        f"propellers η_D {d:.3f} (×{d / e:.1f})", (x, 0.5 * (e + d)), xytext=(-6, 0),
                        textcoords="offset points", fontsize=7, color="tab:red", va="center", ha="right")
    return shown["eta_D"][np.isfinite(shown["eta_D"].to_numpy(float))]


def _staircase(x, y, sx, sy):
    """The attainment boundary of a 2-D front with x maximised (the edge of the region it
    dominates): the points sorted along x, a vertical then a horizontal step between
    neighbours. ``sy`` does not change the construction."""
    order = np.argsort(x if sx == "max" else -x)
    xs, ys = x[order], y[order]
    px, py = [], []
    for i in range(len(xs)):
        if i:
            px.append(xs[i - 1])
            py.append(ys[i])
        px.append(xs[i])
        py.append(ys[i])
    return np.array(px), np.array(py)


def plot_ideal_drag(run_dir, name=None) -> list[Path]:
    """Every figure of an ideal-drag run folder, from its files."""
    return [plot_ideal_drag_curves(run_dir, name=name), plot_ideal_drag_fronts(run_dir, name=name)]
