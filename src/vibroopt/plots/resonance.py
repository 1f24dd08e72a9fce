"""The resonance sweep's figure: the steady metrics against the frequency ratio, log axes."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .. import results
from ..results import RESONANCE_FILES
from matplotlib.lines import Line2D
from matplotlib.ticker import FormatStrFormatter, NullFormatter

from .style import _figure, _save

#: the efficiency panel's secondary series, drawn dashed behind steady_eta_input
_ETA_E = "steady_eta_effective"
_PANELS = (
    ("steady_eta_input", "solid: η_in = F_id(ẏ_m) ẏ_m / ⟨P_in⟩, true efficiency [-]\n"
                         "dashed: η_E = F_id(ẏ_m) ẏ_m / P_mav, no mount losses"),
    ("steady_speed_mean_m_s", "hull mean speed ẏ_m [m/s]"),
    ("mount_force_peak_N", "peak transmitted force |k x + c ẋ| [N]"),
    ("hull_accel_peak_m_s2", "peak hull acceleration [m/s²]"),
    ("bearing_load_peak_N", "peak bearing load [N]"),
    ("stroke_amplitude_m", "stroke amplitude [m]"),
)
_COLOURS = {"config": "black"}


def plot_resonance(run_dir, name=None) -> Path:
    """``resonance.png`` of a ``vibroopt resonance`` folder, from resonance.csv and run.json."""
    run_dir = Path(run_dir)
    table = pd.read_csv(run_dir / RESONANCE_FILES["table"])
    info = results.read_json(run_dir / RESONANCE_FILES["run"])
    return _save(resonance_figure(table, info, name), run_dir / RESONANCE_FILES["figure"])


def resonance_figure(table, info, name=None):
    """The sweep's figure (2 x 3 panels); each curve's gid is ``"metric:family"``, the rigid line's
    ``"metric:rigid"``."""
    rigid, own = info["rigid"], info["config_mount"]
    f_m = info["drive_frequency_Hz"]
    r_all = table["mount_frequency_ratio"].to_numpy(dtype=float)
    span = (np.nanmin(r_all), np.nanmax(r_all))
    fig, axes = _figure(2, 3, (14.0, 8.2), sharex=True)
    ok = table[table["status"] == "ok"]
    families = list(dict.fromkeys(table["family"]))
    cmap = ["tab:blue", "tab:orange", "tab:red", "tab:green", "tab:purple"]
    for ax, (metric, label) in zip(axes.ravel(), _PANELS):
        for i, fam in enumerate(families):
            rows = ok[ok["family"] == fam].sort_values("mount_frequency_ratio")
            y = rows[metric].to_numpy(dtype=float)
            keep = y > 0
            text = f"c = {rows['isolator.damping_N_s_m'].iloc[0]:.3g} N s/m (config)" if fam == "config" and len(rows) \
                else fam.replace("zeta", "ζ")
            colour = _COLOURS.get(fam, cmap[i % len(cmap)])
            ax.plot(rows["mount_frequency_ratio"][keep], y[keep], lw=1.4 if fam == "config" else 1.0,
                    color=colour, label=text, gid=f"{metric}:{fam}")
            if metric == "steady_eta_input" and _ETA_E in rows:
                y_e = rows[_ETA_E].to_numpy(dtype=float)
                ax.plot(rows["mount_frequency_ratio"][y_e > 0], y_e[y_e > 0], ls="--", lw=0.8, alpha=0.7,
                        color=colour, gid=f"{_ETA_E}:{fam}")
        if metric in rigid and np.isfinite(rigid[metric]) and rigid[metric] > 0:
            ax.axhline(rigid[metric], color="0.4", ls="-.", lw=1.0, label="rigid drive", gid=f"{metric}:rigid")
        if own.get(metric, 0) > 0:
            ax.plot(own["mount_frequency_ratio"], own[metric], marker="*", ms=11, color="gold", mec="black",
                    ls="none", label="config's mount", zorder=5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(True, which="major", alpha=0.35)
        ax.grid(True, which="minor", alpha=0.12)
        for n in info["harmonics"]:
            ax.axvline(1.0 / n, color="tab:gray", lw=0.8, ls=":")
    for ax in axes[0]:  # the resonances named on the first row, the mount's frequency on top
        for n in info["harmonics"]:
            ax.text(1.0 / n, 0.02, f"n={n}", transform=ax.get_xaxis_transform(),
                    ha="center", va="bottom", fontsize=7, color="0.3",
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
        top = ax.secondary_xaxis("top", functions=(lambda r: f_m / np.maximum(r, 1e-12),
                                                    lambda f: f_m / np.maximum(f, 1e-12)))
        top.set_xticks([t for t in (10, 20, 50, 100, 200, 500) if f_m / span[1] <= t <= f_m / span[0]])
        top.xaxis.set_major_formatter(FormatStrFormatter("%g"))
        top.xaxis.set_minor_formatter(NullFormatter())
        top.set_xlabel("mount natural frequency f_n [Hz]", fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("frequency ratio r = ω_m / ω_n [-]")
    axes[0, 1].legend(fontsize=7, loc="upper left")
    eta = axes[0, 0]
    low = min(np.min(line.get_ydata()) for line in eta.get_lines() if line.get_gid() and len(line.get_ydata()))
    eta.set_ylim(bottom=low / 100.0)  # room for the line styles' legend below the curves
    eta.legend(handles=[Line2D([], [], color="black", lw=1.4, label="η_in over ⟨P_in⟩ (mount losses in)"),
                        Line2D([], [], color="black", lw=0.8, ls="--", alpha=0.7,
                               label="η_E over P_mav (mount losses out)"),
                        Line2D([], [], color="0.4", lw=1.0, ls="-.", label="rigid drive (η_in = η_E)")],
               fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 0.07))
    head = f"{name}: " if name else ""
    fig.suptitle(f"{head}the drive on mounts swept through its resonances: drive {f_m:.1f} Hz, steady state, "
                 f"m_D = {table['isolator.device_mass_kg'].iloc[0]:g} kg\n(r → 0 rigid, r > √2 isolating; "
                 "dotted n: the resonance ω_n = n ω_m of harmonic n, the peaks further left are the gears' higher harmonics)",
                 fontsize=10)
    return fig


def plot_fronts(rigid_dir, isolated_dir, path, x="distance_m", y_rigid="steady_eta_effective",
                y_isolated="steady_eta_input", twins=None, y_label=None, x_label=None, title=None) -> Path:
    """The isolated search's front against the rigid one (two ``optimise`` folders) in one figure;
    the isolated designs coloured by their mount's frequency ratio r = omega_m / omega_n.

    ``y_rigid`` and ``y_isolated`` are each front's column: by default the towing power over the
    exact input power, ``steady_eta_input`` on mounts and eta_E for the rigid drive (equal there
    over a period). ``twins``, a table of designs evaluated without their mount, is drawn as crosses
    on ``y_rigid``; ``x`` is drawn on a log axis.
    """
    from matplotlib.colors import LogNorm

    from ..results import SEARCH_FILES
    from .style import _label

    rigid = pd.read_csv(Path(rigid_dir) / SEARCH_FILES["pareto"]).sort_values(x)
    mounted = pd.read_csv(Path(isolated_dir) / SEARCH_FILES["pareto"]).sort_values(x)
    fig, axes = _figure(1, 1, (8.6, 5.6))
    ax = axes[0, 0]
    n_eval = [results.read_json(Path(d) / SEARCH_FILES["metrics"]).get("info", {}).get("n_eval") for d in
              (rigid_dir, isolated_dir)]
    ax.plot(rigid[x], rigid[y_rigid], "o-", color="0.35", ms=4, lw=1.0, gid="rigid",
            label=f"rigid drive ({len(rigid)} on the front of {n_eval[0]} evaluated)")
    ax.plot(mounted[x], mounted[y_isolated], "-", color="tab:blue", lw=0.8, alpha=0.6, gid="isolated")
    if "mount_frequency_ratio" in mounted:
        sc = ax.scatter(mounted[x], mounted[y_isolated], c=mounted["mount_frequency_ratio"], cmap="coolwarm",
                        norm=LogNorm(vmin=0.01, vmax=1.0), s=26, edgecolors="black", linewidths=0.4, zorder=3,
                        label=f"on isolators ({len(mounted)} on the front of {n_eval[1]} evaluated)")
        fig.colorbar(sc, ax=ax, label="mount frequency ratio r = ω_m / ω_n  (r → 0: rigid)")
    if twins is not None:
        ok = twins["status"].eq("ok").to_numpy()
        ax.scatter(twins[x][ok], twins[y_rigid][ok], marker="x", s=18, color="black", lw=0.7, zorder=4,
                   label="the isolated front's designs with the mount made rigid")
    ax.set_xscale("log")
    ax.set_xlabel(x_label or _label(x, "max"))
    ax.set_ylabel(y_label or f"{_label(y_isolated, 'max')} (rigid: {y_rigid})", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    fig.suptitle(title or "The engineering search's front, rigid and on vibration isolators (same limits)",
                 fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _save(fig, path)


__all__ = ["plot_resonance", "resonance_figure", "plot_fronts"]
