"""The figures of a design search: the Pareto front, convergence, backward drag of the picks."""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pandas as pd

from .. import results
from ..config.search import constraint_text
from .style import PAPER, _figure, _label, _limits, _save_as, _save_formats, _set_limits
from ..results import PROPELLER_FILE, SEARCH_FIGURES, SEARCH_FILES
from .propulsion import eta_speed_columns, plot_eta_against_propeller


#: the picked designs' markers: the knee filled at the bottom, every other pick hollow above
#: it in its own shape and colour, so picks on the same design all stay visible
PICK_MARKERS = [("D", 150, "tab:orange"), ("s", 110, "tab:blue"), ("o", 110, "tab:purple"), ("^", 110, "tab:brown"),
                ("v", 110, "tab:cyan"), ("P", 110, "tab:olive"), ("X", 110, "tab:pink")]


def pick_style(role: str, i: int):
    """(marker, size, colour, filled, zorder) of the ``i``-th non-knee pick or the knee."""
    if role.startswith("knee"):
        return "*", 300, "tab:red", True, 5
    mk, size, col = PICK_MARKERS[i % len(PICK_MARKERS)]
    return mk, size, col, False, 6


_OFFSETS = [(3, 3), (3, -9), (-9, 3), (-9, -9), (8, -3), (-14, -3), (-3, 8), (-3, -14),
            (12, 6), (-18, 6), (12, -12), (-18, -12), (0, 16), (0, -20), (18, 0), (-24, 0)]


def place_labels(ax, points, texts, colors=None, drawn=False, **kw):
    """Annotate ``points`` (data coordinates) with ``texts`` so that no two labels overlap:
    each label takes the first offset around its point whose box is free (greedy).
    ``drawn``: the figure's layout is final already (``freeze_layout``)."""
    fig = ax.figure
    colors = colors or [None] * len(texts)
    if not drawn:
        fig.draw_without_rendering()  # the layout, so that display coordinates are final
    renderer = fig.canvas.get_renderer()
    placed = []
    out = []
    for (x, y), text, color in zip(points, texts, colors):
        if color is not None:
            kw["color"] = color
        best = None
        for dx, dy in _OFFSETS:
            ann = ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points", **kw)
            ann.set_in_layout(False)
            box = ann.get_window_extent(renderer).expanded(1.05, 1.1)
            if not any(box.overlaps(b) for b in placed):
                best = (ann, box)
                break
            ann.remove()
        if best is None:  # crowded: the last ring, even if it touches
            ann = ax.annotate(text, (x, y), xytext=_OFFSETS[-1], textcoords="offset points", **kw)
            ann.set_in_layout(False)
            best = (ann, ann.get_window_extent(renderer))
        placed.append(best[1])
        out.append(best[0])
    return out


def freeze_layout(fig):
    """Lay the figure out once (constrained layout, legends at "best") and keep it: the
    next draws (the labels placed, each file saved) only render. The "best" place of a
    legend over thousands of points is a search of its own at every draw."""
    fig.draw_without_rendering()
    fig.set_layout_engine("none")
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None and legend._loc in (0, "best"):
            box = legend.get_window_extent().transformed(ax.transAxes.inverted())
            legend._set_loc((box.x0, box.y0))


def plot_pareto(run_dir, paths=None, name=None, svg=False):
    """The front of a search run: objective 1 (y) against objective 2 (x), coloured by a
    third quantity, with every feasible design evaluated behind it, the picked designs
    marked, and the paper's Table 3 designs when the run compared them (paper_points.csv):
    the published values as open circles, this model's figures for the same designs as
    filled triangles. Reads the run folder only; writes pareto.png (and, ``svg``, pareto.svg;
    the evaluated designs rasterised in it)."""
    run_dir = Path(run_dir)
    name = run_dir.name if name is None else name
    summary = results.read_json(run_dir / SEARCH_FILES["run"])["summary"]
    objectives = [(o["metric"], o["sense"]) for o in summary["objectives"]]
    (ym, ys), (xm, xs) = objectives[0], objectives[1]
    color = summary.get("plot_color") or (objectives[2][0] if len(objectives) > 2 else "power_mean_kW")
    front = results.read_table(run_dir / SEARCH_FILES["pareto"])
    history = results.read_table(run_dir / SEARCH_FILES["history"])
    picks_path = run_dir / SEARCH_FILES["decisions"]
    picks = results.read_table(picks_path) if picks_path.is_file() else pd.DataFrame()
    paper_path = run_dir / SEARCH_FILES["paper_points"]
    paper = results.read_table(paper_path) if paper_path.is_file() else None

    propeller_path = run_dir / PROPELLER_FILE
    propeller = results.read_table(propeller_path) if propeller_path.is_file() else None
    eta_panel = eta_speed_columns(front) if (propeller is not None and len(front)) else None
    if eta_panel:  # beside the front: eta_E against mean speed under the propellers' eta_D(V)
        fig, axes = _figure(1, 2, (15.0, 5.8), width_ratios=[1.4, 1.0])
    else:
        fig, axes = _figure(1, 1, (8.4, 5.8))
    ax = axes[0, 0]
    feas = history[history["feasible"].astype(bool)]
    infeas = history[~history["feasible"].astype(bool)]
    n_eval = len(history)
    # the evaluated designs are thousands of points: rasterised in the SVG (the front stays vector)
    ax.scatter(feas[xm], feas[ym], s=6, color="0.75", lw=0, zorder=1, rasterized=True,
               label=f"feasible designs evaluated ({len(feas)} of {n_eval})")
    xs_all, ys_all = [front[xm], feas[xm]], [front[ym], feas[ym]]
    if len(infeas) and infeas[[xm, ym]].notna().all(axis=1).any():
        ok = infeas[[xm, ym]].notna().all(axis=1)
        lim_x, lim_y = _limits(pd.concat(xs_all)), _limits(pd.concat(ys_all))
        sub = infeas[ok]
        if lim_x and lim_y:
            sub = sub[sub[xm].between(*lim_x) & sub[ym].between(*lim_y)]
        ax.scatter(sub[xm], sub[ym], s=6, marker="x", color="tab:red", alpha=0.25, lw=0.6, zorder=1,
                   rasterized=True, label=f"infeasible designs ({len(infeas)} of {n_eval}; in view: {len(sub)})")
    if len(front):
        order = front.sort_values(xm)
        ax.plot(order[xm], order[ym], color="k", lw=0.7, zorder=2)
        cvals = front[color] if color in front else None
        sc = ax.scatter(front[xm], front[ym], c=cvals, cmap="viridis", s=30, edgecolor="k", lw=0.4, zorder=3,
                        label=f"Pareto front ({len(front)} designs)")
        if "time_outside_data_frac" in front:
            out = front[front["time_outside_data_frac"] > 0]
            if len(out):
                ax.scatter(out[xm], out[ym], s=46, facecolor="none", edgecolor="tab:red", lw=0.8, zorder=3,
                           label=f"… of which outside the drag table part of a period ({len(out)})")
        if cvals is not None:
            bar = fig.colorbar(sc, ax=ax, pad=0.01)
            bar.set_label(_label(color))
    others = 0
    for _, p in picks.iterrows():
        role = str(p["role"])
        mk, size, col, filled, z = pick_style(role, others)
        others += not role.startswith("knee")
        ax.scatter([p[xm]], [p[ym]], marker=mk, s=size, facecolor=col if filled else "none",
                   edgecolor="k" if filled else col, lw=0.8 if filled else 1.6, zorder=z, label=role)
    if paper is not None and len(paper):
        xs_all.append(paper[xm])
        ys_all.append(paper[ym])
        feasible = paper["feasible"].astype(bool) if "feasible" in paper else pd.Series(True, index=paper.index)
        what = "paper's Table 3 designs, this model (e = 0.5, ψ = 180°)"
        if feasible.any():
            ax.scatter(paper.loc[feasible, xm], paper.loc[feasible, ym], marker="^", s=34, color="k", zorder=4,
                       label=what + (", feasible here" if not feasible.all() else ""))
        if not feasible.all():
            ax.scatter(paper.loc[~feasible, xm], paper.loc[~feasible, ym], marker="^", s=34, facecolor="none",
                       edgecolor="k", zorder=4, label=what + ", infeasible under these constraints")
        published = f"paper:{xm}" in paper and f"paper:{ym}" in paper
        if published:
            ax.scatter(paper[f"paper:{xm}"], paper[f"paper:{ym}"], marker="o", s=40, facecolor="none",
                       edgecolor="k", lw=1.0, zorder=4, label=f"paper's Table 3, published ({PAPER})")
            xs_all.append(paper[f"paper:{xm}"])
            ys_all.append(paper[f"paper:{ym}"])
            for _, r in paper.iterrows():
                ax.plot([r[xm], r[f"paper:{xm}"]], [r[ym], r[f"paper:{ym}"]], color="0.5", lw=0.5, ls=":", zorder=2)
        key = [f"{k} {str(r['case']).replace('-mA', ' m_A ')}" for k, (_, r) in enumerate(paper.iterrows(), start=1)]
        labels = [(r[xm], r[ym], str(k), "0.2") for k, (_, r) in enumerate(paper.iterrows(), start=1)]
        if published:
            labels += [(r[f"paper:{xm}"], r[f"paper:{ym}"], str(k), "0.45")
                       for k, (_, r) in enumerate(paper.iterrows(), start=1)]

        # wrapped here, not by matplotlib (its wrap lays the text out again for every word at every draw)
        ax.text(1.0, -0.11, textwrap.fill("Table 3 cases: " + ", ".join(key), 110), transform=ax.transAxes, fontsize=6,
                ha="right", va="top", color="0.25")
    _set_limits(ax, _limits(pd.concat(xs_all)), _limits(pd.concat(ys_all)))
    ax.set_xlabel(_label(xm, xs))
    ax.set_ylabel(_label(ym, ys))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best", framealpha=0.85)
    cons = summary.get("constraints") or {}
    con_text = textwrap.fill("; ".join(constraint_text(k, v) for k, v in cons.items()) or "none", 120)
    fig.suptitle(f"{name}: Pareto front ({summary['algorithm'].upper()}, {summary['n_eval']} designs, "
                 f"seed {results.read_json(run_dir / SEARCH_FILES['run']).get('seed')})", fontsize=11)
    ax.set_title(f"constraints: {con_text}", fontsize=7)
    if eta_panel:
        speed, eta = eta_panel
        plot_eta_against_propeller(axes[0, 1], front, propeller, speed, eta, picks if len(picks) else None)
        axes[0, 1].set_title("the Pareto front's η_E against its mean speed, the twin-screw baseline's η_D(V) "
                             "over it\n(propeller.csv; dashed: the resistance method outside its validity)", fontsize=7)
    freeze_layout(fig)
    if paper is not None and len(paper):  # last: the layout is final, the labels avoid each other
        place_labels(ax, [(x, y) for x, y, _, _ in labels], [t for _, _, t, _ in labels], fontsize=6,
                     colors=[c for _, _, _, c in labels], drawn=True)
    paths = paths or {"png": run_dir / SEARCH_FIGURES["pareto_png"], "svg": run_dir / SEARCH_FIGURES["pareto_svg"]}
    return _save_formats(fig, [(paths["png"], "png")] + ([(paths["svg"], "svg")] if svg else []))


def plot_convergence(run_dir, path=None, name=None):
    """Normalised hypervolume per generation (of all feasible designs evaluated so far),
    the feasible share beside it, and the reference point stated. Writes convergence.png."""
    run_dir = Path(run_dir)
    name = run_dir.name if name is None else name
    summary = results.read_json(run_dir / SEARCH_FILES["run"])["summary"]
    conv = results.read_table(run_dir / SEARCH_FILES["convergence"])
    fig, axes = _figure(1, 1, (7.6, 4.6))
    ax = axes[0, 0]
    ax.plot(conv["generation"], conv["hypervolume"], "o-", ms=3, color="tab:blue", label="normalised hypervolume")
    ax.set_xlabel("generation")
    ax.set_ylabel("hypervolume / volume of the reference box [-]", color="tab:blue")
    top = float(conv["hypervolume"].max()) if len(conv) else 1.0
    ax.set_ylim(0, min(1.0, max(0.05, 1.2 * top)))
    ax.grid(alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(conv["generation"], 100 * conv["feasible_share"], "--", color="tab:green", label="feasible share (cumulative)")
    ax2.set_ylabel("feasible share of designs evaluated [%]", color="tab:green")
    ax2.set_ylim(0, 105)
    ref = summary.get("hypervolume_reference_point") or {}
    norm = summary.get("hypervolume_normalisation") or {}
    objectives = [o["metric"] for o in summary["objectives"]]

    def point(values):
        return ", ".join(f"{m} = {v:.4g}" for m, v in zip(objectives, values)) if values else "-"

    text = (f"reference point: {', '.join(f'{k} = {v:.4g}' for k, v in ref.items()) or '-'}\n"
            f"(10 % beyond the final front's nadir; objectives normalised by its ideal {point(norm.get('ideal'))}\n"
            f"and nadir {point(norm.get('nadir'))}; 1 = the whole box from the ideal to the reference point)")
    ax.set_title(text, fontsize=7)
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=8, loc="lower right")
    fig.suptitle(f"{name}: convergence ({summary['algorithm'].upper()}, population {summary['population']})", fontsize=11)
    return _save_as(fig, path or run_dir / SEARCH_FIGURES["convergence"], "png")


def plot_picked_drag(run_dir, path=None, name=None):
    """Backward drag of the picked designs against the physical cap (picked_drag.csv):
    the branches themselves (left) and their ratio to the cap (right), with the base branch
    and, when the run compared the paper, the shipped F_id4 and F_id7 for reference."""
    run_dir = Path(run_dir)
    name = run_dir.name if name is None else name
    table = results.read_table(run_dir / SEARCH_FILES["picked_drag"])
    back = table[table["velocity_m_s"] < 0].sort_values("velocity_m_s")
    v = back["velocity_m_s"].to_numpy()
    cap = back["cap_N"].to_numpy()
    fig, axes = _figure(1, 2, (11.5, 4.6))
    left, right = axes[0]
    left.fill_between(v, -cap / 1e3, -cap.max() / 1e3 * 1.08, color="tab:red", alpha=0.12, lw=0,
                      label="beyond the cap: no stern can make it")
    left.plot(v, -cap / 1e3, color="tab:red", lw=2.4, alpha=0.35, zorder=1, label="cap −(½ρC_DA v² + hull resistance)")
    curves = [("base_N", "base branch (multiplier 1)", dict(color="k", ls="--", lw=1.0))]
    styles = [":", "-.", (0, (5, 1, 1, 1, 1, 1))]
    curves += [(c, c.removeprefix("reference:") + " (shipped table)", dict(color="0.4", ls=styles[i % 3], lw=1.4))
               for i, c in enumerate(c for c in table.columns if c.startswith("reference:"))]
    # picks often share the cap: drawn above it, each with its own colour, dashes and markers
    picked = [c for c in table.columns if c.startswith("design:")]
    marks, dashes = ["o", "s", "^", "D", "v", "P"], ["-", "--", "-.", ":"]
    curves += [(c, c.removeprefix("design:"),
                dict(lw=1.4, zorder=3 + i, color=f"C{i}", ls=dashes[i % len(dashes)], marker=marks[i % len(marks)],
                     ms=4, mfc="none", markevery=(i, max(2, len(picked)))))
               for i, c in enumerate(picked)]
    for col, label, style in curves:
        f = back[col].to_numpy()
        left.plot(v, f / 1e3, label=label, **style)
        right.plot(-v, np.abs(f) / cap, label=label, **style)
    right.axhline(1.0, color="tab:red", lw=2.4, alpha=0.35, zorder=1, label="cap")
    left.set_xlabel("hull velocity ẏ [m/s] (stern first)")
    left.set_ylabel("drag force F_id [kN]")
    left.set_title("backward branches", fontsize=9)
    left.legend(fontsize=7, loc="lower right")
    right.set_xlabel("backward speed |ẏ| [m/s]")
    right.set_ylabel("|F_id| / cap [-]")
    right.set_title("share of the physical cap (1 = a stern making the most drag a bluff body can)", fontsize=9)
    ratios = [np.nanmax(np.abs(back[c].to_numpy()) / cap) for c, _, _ in curves]
    right.set_ylim(0, max(1.1, 1.05 * float(np.nanmax(ratios))))
    for ax in (left, right):
        ax.grid(alpha=0.3)
    fig.suptitle(f"{name}: backward drag of the picked designs (cf. {PAPER}, Figs. 14–15)", fontsize=11)
    return _save_as(fig, path or run_dir / SEARCH_FIGURES["picked_drag"], "png")


def plot_search(run_dir, name=None, svg=False) -> list[Path]:
    """Every figure of a search run folder, from its files (``svg``: the front as
    pareto.svg too); returns the paths."""
    run_dir = Path(run_dir)
    out = plot_pareto(run_dir, name=name, svg=svg)
    out.append(plot_convergence(run_dir, name=name))
    if (run_dir / SEARCH_FILES["picked_drag"]).is_file():
        out.append(plot_picked_drag(run_dir, name=name))
    return out
