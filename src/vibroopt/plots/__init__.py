"""Every figure, drawn from the tables of a run folder (never from live objects), by family:
``run`` (one simulation), ``search``, ``calibration`` (and Table 3), ``ideal_drag``,
``match_stern``, over the shared ``style``."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from .. import results
from ..results import CALIBRATION_FILES, IDEAL_DRAG_FILES, MATCH_STERN_FILES, SEARCH_FILES, TABLE3_FILES
from .calibration import plot_calibration, plot_table3
from .ideal_drag import plot_ideal_drag, plot_ideal_drag_curves, plot_ideal_drag_fronts
from .match_stern import plot_match_stern, plot_stern_candidates, plot_stern_surrogate
from .run import (plot_bearing_load, plot_drag_curve, plot_hull_motion, plot_kinematics, plot_run, plot_speed_drag,
                  plot_torque, revolution_mean_speed)
from .search import plot_convergence, plot_pareto, plot_picked_drag, plot_search


def plot_folder(run_dir, name=None, svg=False) -> list[Path]:
    """Redraw every figure of any vibroopt run folder from its tables; returns the paths.

    The kind of run is recognised by its files: a simulation (``series.parquet``), a search
    (``pareto.csv`` with ``convergence.csv``), an ideal-drag run (``eps_front.csv``), a
    stern matching (``surrogate_loo.csv``), a calibration (``residuals.csv``), a Table 3
    reproduction (``table3.csv``), a resistance (``resistance.csv``) or propeller run.
    ``svg``: a search's front as pareto.svg too.
    """
    run_dir = Path(run_dir)
    if (run_dir / results.SERIES_FILE).is_file():
        return plot_run(run_dir, name=name)
    if (run_dir / IDEAL_DRAG_FILES["eps_front"]).is_file():
        return plot_ideal_drag(run_dir, name=name)
    if (run_dir / MATCH_STERN_FILES["surrogate_loo"]).is_file():
        return plot_match_stern(run_dir, name=name)
    if (run_dir / SEARCH_FILES["pareto"]).is_file() and (run_dir / SEARCH_FILES["convergence"]).is_file():
        return plot_search(run_dir, name=name, svg=svg)
    if (run_dir / CALIBRATION_FILES["residuals"]).is_file():
        return [plot_calibration(run_dir, name=name)]
    if (run_dir / TABLE3_FILES["table"]).is_file():
        method = results.read_json(run_dir / results.RUN_FILE).get("config", {}).get("method", "reference") \
            if (run_dir / results.RUN_FILE).is_file() else "reference"
        return [plot_table3(pd.read_csv(run_dir / TABLE3_FILES["table"]), run_dir / TABLE3_FILES["figure"], method=method)]
    if (run_dir / results.RESONANCE_FILES["table"]).is_file():
        from .resonance import plot_resonance

        return [plot_resonance(run_dir, name=name)]
    if (run_dir / results.PROPULSION_FILES["resistance"]).is_file():
        from .propulsion import plot_resistance

        return [plot_resistance(run_dir, name=name)]
    if (run_dir / results.PROPULSION_FILES["propeller"]).is_file() and not (run_dir / results.METRICS_FILE).is_file():
        from .propulsion import plot_propeller

        return plot_propeller(run_dir, name=name)
    metrics = run_dir / results.METRICS_FILE
    if metrics.is_file():
        try:
            info = results.read_json(metrics).get("info", {})
        except (OSError, ValueError, AttributeError) as exc:
            raise results.OutputError(f"{metrics}: damaged, cannot be read as JSON ({' '.join(str(exc).split())})") from None
        if info.get("method") == "fast":
            raise results.OutputError(f"{run_dir}: a run of the fast simulator holds metrics only; "
                                      "simulate with --method reference for the time series and their plots")
        raise results.OutputError(f"{run_dir}: {results.SERIES_FILE} is missing: the run folder is incomplete")
    raise results.OutputError(f"{run_dir}: not a vibroopt run folder (no tables to draw from)")


__all__ = ["revolution_mean_speed", "plot_kinematics", "plot_hull_motion", "plot_torque", "plot_speed_drag",
           "plot_bearing_load", "plot_drag_curve", "plot_run", "plot_pareto", "plot_convergence", "plot_picked_drag",
           "plot_search", "plot_calibration", "plot_table3", "plot_ideal_drag_curves", "plot_ideal_drag_fronts",
           "plot_ideal_drag", "plot_stern_candidates", "plot_stern_surrogate", "plot_match_stern", "plot_folder"]
