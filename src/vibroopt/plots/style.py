"""The figures' shared style: canvas, saving, titles, labels, axis limits and colours.

Figures are built on matplotlib's Agg canvas directly (no pyplot, no global backend
state) and written through ``results.atomic_path``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .. import results

PAPER = "Muscia 2016"
DPI = 130


def _figure(nrows, ncols, size, **kw):
    fig = Figure(figsize=size, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def _save(fig, path):
    path = Path(path)
    with results.atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    return path


def _title(fig, name, what, figures):
    head = f"{name}: " if name else ""
    fig.suptitle(f"{head}{what} (cf. {PAPER}, {figures})", fontsize=11)


def _shade_window(ax, window):
    """Mark the window [t_a, t_b] on a whole-run axis."""
    t = window["time_s"]
    ax.axvspan(t.iloc[0], t.iloc[-1], color="tab:orange", alpha=0.25, lw=0)


def _headroom(ax, frac=0.3):
    """Extend the y range upward so that a legend in the top corner covers no curve."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + frac * (hi - lo))


def _thin(ax, t, y, **kw):
    # the whole run holds ~10^5 samples of a 50 Hz oscillation: thin lines, rasterised
    ax.plot(t, y, lw=0.4, rasterized=True, **kw)


_LABELS = {
    "eta_paper": "η = P_md / P_mav (paper Eq. 5) [-]",
    "steady_eta_paper": "steady η = P_md / P_mav [-]",
    "eta_effective": "η_E = F_id(ẏ_m) ẏ_m / P_mav [-]",
    "steady_eta_effective": "steady η_E = F_id(ẏ_m) ẏ_m / P_mav [-]",
    "distance_m": "distance after the drive profile y(t_end) [m]",
    "power_mean_kW": "P_mav on the window [kW]",
    "steady_power_mean_kW": "steady P_mav [kW]",
    "speed_mean_m_s": "ẏ_m on the window [m/s]",
    "steady_speed_mean_m_s": "steady ẏ_m [m/s]",
}


def _label(metric, sense=None):
    text = _LABELS.get(metric, metric)
    return f"{text}, {'maximised' if sense == 'max' else 'minimised'}" if sense else text


def _save_as(fig, path, fmt):
    path = Path(path)
    with results.atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt)
    return path


def _save_formats(fig, targets):
    """Save one figure as several files [(path, format), ...]: the constrained layout is
    computed once (the first save) and then frozen, so the other formats only draw."""
    out = [_save_as(fig, *targets[0])]
    if len(targets) > 1:
        fig.set_layout_engine("none")
        out += [_save_as(fig, path, fmt) for path, fmt in targets[1:]]
    return out


def _set_limits(ax, lim_x, lim_y):
    """Apply axis limits from ``_limits`` (None leaves matplotlib's own)."""
    if lim_x:
        ax.set_xlim(*lim_x)
    if lim_y:
        ax.set_ylim(*lim_y)


def _limits(values, pad=0.06):
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None
    lo, hi = float(v.min()), float(v.max())
    span = hi - lo if hi > lo else max(abs(hi), 1.0) * 0.1
    return lo - pad * span, hi + pad * span


def _eta_colours(values, cmap="viridis"):
    from matplotlib import colormaps
    from matplotlib.colors import Normalize

    v = np.asarray(values, dtype=float)
    lo, hi = float(np.nanmin(v)), float(np.nanmax(v))
    if not hi > lo:
        lo, hi = lo - 1e-3, hi + 1e-3
    norm = Normalize(lo, hi)
    return norm, colormaps[cmap]
