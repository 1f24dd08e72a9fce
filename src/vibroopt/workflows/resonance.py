"""``vibroopt resonance``: the config's design on mounts swept through the drive's resonances.

The mount's stiffness is swept so that the frequency ratio r = omega_m/omega_n runs over
``RATIOS`` (log-spaced, refined around the harmonics' resonances r = 1/n, n = 1..3), at a
few damping ratios and at the config's own damping; the steady state of each (``isolated``,
the vectorised path) against the config's rigid drive. The efficiency is ``steady_eta_input``,
the towing power over the exact input power (the mount's losses counted); eta_E, over P_mav,
is kept as a secondary column.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..config import ConfigError, load_config
from ..results import RESONANCE_FILES, check_replaceable, run_folder, run_metadata, write_json, write_table
from ..simulate import steady

#: frequency ratios r = omega_m/omega_n of the sweep: 0.1 (stiff) .. 3 (isolating)
RATIO_RANGE = (0.1, 3.0)
N_RATIOS = 161
#: points added around each resonance (a lightly damped peak is 2 zeta wide in r)
REFINE = 21
#: harmonics whose resonances (omega_n = n omega_m) are refined and marked
HARMONICS = (1, 2, 3)
#: damping ratios zeta of the swept families (besides the config's own damping)
DAMPING_RATIOS = (0.01, 0.05, 0.2)
#: mount dissipation over the exact input power <c x'^2>/<P_in> [-]
INPUT_SHARE = "mount_dissipation_input_frac"
#: the figures' metrics (steady state); eta_E is drawn dashed behind steady_eta_input
METRICS = ("steady_eta_input", "steady_eta_effective", "steady_speed_mean_m_s", "mount_force_peak_N",
           "hull_accel_peak_m_s2", "bearing_load_peak_N", "stroke_amplitude_m")


def ratios(low=None, high=None, n=None):
    """The swept r: log-spaced, with ``REFINE`` more points within +-10 % of each resonance 1/n."""
    low, high = RATIO_RANGE if low is None else (low, high)
    r = [np.geomspace(low, high, N_RATIOS if n is None else n)]
    r += [(1.0 / h) * np.geomspace(0.9, 1.1, REFINE) for h in HARMONICS] + [1.0 / np.array(HARMONICS)]
    r = np.unique(np.concatenate(r))
    return r[(r >= low) & (r <= high)]


def resonance_sweep(design, r=None, damping_ratios=None):
    """The steady metrics of ``design`` (N = 1, with an isolator) across mount stiffness.

    Returns a table: one row per (damping family, r), with the mount (config units), its
    figures and the metrics; the family "config" keeps the config's damping c (its zeta
    varies with k), the others hold zeta fixed.
    """
    r = ratios() if r is None else np.asarray(r, dtype=float)
    damping_ratios = DAMPING_RATIOS if damping_ratios is None else damping_ratios
    mount = design.isolator
    mu = float(mount.reduced_mass(design)[0])
    omega = float(design.speed[0])
    k = mu * (omega / r) ** 2  # omega_n = omega_m / r
    families = [("config", np.full(r.size, float(mount.damping[0])))]
    families += [(f"zeta={z:g}", 2.0 * z * np.sqrt(k * mu)) for z in damping_ratios]
    label = np.concatenate([np.full(r.size, name, dtype=object) for name, _ in families])
    stiffness = np.tile(k, len(families))
    damping = np.concatenate([c for _, c in families])
    n = stiffness.size
    many = design.take(np.zeros(n, dtype=int)).replace(**{"isolator.stiffness": stiffness,
                                                          "isolator.damping": damping})
    metrics = steady.evaluate(many, transient=False)
    table = pd.DataFrame({"family": label, "isolator.stiffness_N_m": stiffness, "isolator.damping_N_s_m": damping,
                          "isolator.device_mass_kg": float(mount.device_mass[0])})
    cols = ["mount_frequency_ratio", "mount_natural_frequency_Hz", "mount_damping_ratio", *METRICS,
            "steady_power_input_mean_kW", "steady_power_mean_kW", "mount_dissipation_kW", "mount_dissipation_share",
            "time_outside_data_frac", "status", "warnings"]
    table = pd.concat([table, metrics[cols].reset_index(drop=True)], axis=1)
    # the share of the input power the mount burns (mount_dissipation_share is over P_mav and exceeds 1
    # near a resonance); over a period <P_in> = <F y_H'> + <c x'^2>
    table.insert(table.columns.get_loc("mount_dissipation_share") + 1, INPUT_SHARE,
                 table["mount_dissipation_kW"] / table["steady_power_input_mean_kW"])
    return table


def rigid_values(design):
    """The rigid drive's steady metrics (the lines of the figures)."""
    row = steady.evaluate(design.replace(isolator=None), transient=False).iloc[0]
    values = {m: float(row[m]) for m in METRICS if m in row.index}
    # the rigid path has no mount: its eta over <P_in> is eta_E x P_mav / P_in (equal over a period)
    values["steady_power_input_mean_kW"] = float(row["steady_power_input_mean_kW"])
    values["steady_eta_input"] = float(row["steady_eta_effective"] * row["steady_power_mean_kW"]
                                       / row["steady_power_input_mean_kW"])
    return values | {"status": str(row["status"])}


def run_resonance(config, out=None, r=None, damping_ratios=None, progress=None):
    """``vibroopt resonance``: resonance.csv, run.json and the figure; returns (out, text)."""
    from ..plots.resonance import plot_resonance

    started = time.perf_counter()
    cfg = load_config(config)
    if cfg.isolator is None:
        raise ConfigError(f"{config}: isolator: missing: the sweep needs the mount's device_mass_kg "
                          "(its stiffness and damping are marked on the figure)")
    out = Path("results") / f"{Path(config).stem}-resonance" if out is None else Path(out)
    check_replaceable(out)
    design = cfg.to_design()
    damping_ratios = DAMPING_RATIOS if damping_ratios is None else damping_ratios
    table = resonance_sweep(design, r, damping_ratios)
    rigid = rigid_values(design)
    own = steady.evaluate(design, transient=False).iloc[0]
    if progress is not None:
        progress(1)
    omega = float(design.speed[0])
    info = {"kind": "resonance", "drive_frequency_Hz": omega / (2 * np.pi), "harmonics": list(HARMONICS),
            "damping_ratios": list(damping_ratios), "rigid": rigid,
            "config_mount": {m: float(own[m]) for m in ("mount_frequency_ratio", "mount_damping_ratio", *METRICS,
                                                        "steady_power_input_mean_kW", "mount_dissipation_kW")},
            "reduced_mass_kg": float(design.isolator.reduced_mass(design)[0])}
    with run_folder(out) as run_dir:
        write_table(run_dir / RESONANCE_FILES["table"], table)
        write_json(run_dir / RESONANCE_FILES["run"], dict(run_metadata(cfg.to_dict()), **info))
        figure = plot_resonance(run_dir, name=out.name)
    if progress is not None:
        progress(1)
    wall = time.perf_counter() - started
    return out, "\n".join(resonance_text(table, rigid, info) + [
        f"{len(table)} mounts ({table['status'].eq('ok').sum()} ok) in {wall:.1f} s; figure {figure.name}; "
        f"results in {out}/"])


def resonance_text(table, rigid, info):
    """Summary lines: the best efficiency over the input power of each family against the rigid drive's,
    and the fastest mount."""
    lines = [f"drive {info['drive_frequency_Hz']:.1f} Hz; rigid: eta_in {rigid['steady_eta_input']:.4g} "
             f"(eta_E {rigid['steady_eta_effective']:.4g}), "
             f"mean speed {rigid['steady_speed_mean_m_s']:.4g} m/s, "
             f"hull accel {rigid['hull_accel_peak_m_s2']:.4g} m/s^2, "
             f"bearing load {rigid['bearing_load_peak_N']:.4g} N"]
    ok = table[table["status"] == "ok"]
    for family, rows in ok.groupby("family", sort=False):
        best = rows.loc[rows["steady_eta_input"].idxmax()]
        fast = rows.loc[rows["steady_speed_mean_m_s"].idxmax()]
        for what, row in (("best eta_in", best), ("fastest", fast)):
            lines.append(f"{family}: {what}: eta_in {row['steady_eta_input']:.4g} "
                         f"({row['steady_eta_input'] / rigid['steady_eta_input']:.3g}x rigid; eta_E "
                         f"{row['steady_eta_effective']:.4g}), mean speed {row['steady_speed_mean_m_s']:.4g} m/s "
                         f"({row['steady_speed_mean_m_s'] / rigid['steady_speed_mean_m_s']:.3g}x) at r = "
                         f"{row['mount_frequency_ratio']:.3g} (k = {row['isolator.stiffness_N_m']:.3g} N/m), "
                         f"P_in {row['steady_power_input_mean_kW']:.4g} kW ({row[INPUT_SHARE]:.1%} in the mount), "
                         f"mount force {row['mount_force_peak_N']:.3g} N, "
                         f"outside the drag data {row['time_outside_data_frac']:.0%} of the period")
    return lines


__all__ = ["ratios", "resonance_sweep", "rigid_values", "run_resonance", "RATIO_RANGE", "DAMPING_RATIOS", "HARMONICS",
           "INPUT_SHARE"]
