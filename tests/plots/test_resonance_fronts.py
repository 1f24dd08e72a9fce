"""plot_fronts draws each front on its own column: the series, not pixels."""
from __future__ import annotations

import matplotlib.figure
import numpy as np
import pandas as pd

from vibroopt import results
from vibroopt.plots.resonance import plot_fronts


def _front(folder, table, n_eval):
    folder.mkdir()
    results.write_table(folder / results.SEARCH_FILES["pareto"], table)
    results.write_json(folder / results.SEARCH_FILES["metrics"], {"info": {"n_eval": n_eval}})
    return folder


def test_plot_fronts_takes_a_y_column_per_front(tmp_path, monkeypatch):
    figures = []
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", lambda self, *a, **k: figures.append(self))
    rigid = _front(tmp_path / "rigid", pd.DataFrame({
        "distance_m": [3.0, 1.0, 2.0], "steady_eta_effective": [0.1, 0.3, 0.2]}), 40)
    mounted = pd.DataFrame({"distance_m": [1.5, 2.5], "steady_eta_effective": [0.9, 0.8],
                            "steady_eta_input": [0.25, 0.15], "mount_frequency_ratio": [0.02, 0.3]})
    mounted_dir = _front(tmp_path / "mounted", mounted, 50)
    twins = pd.DataFrame({"distance_m": [1.4, 2.4], "steady_eta_effective": [0.26, 0.16], "status": ["ok", "ok"]})
    plot_fronts(rigid, mounted_dir, tmp_path / "fronts.png", twins=twins)
    (fig,) = figures
    ax = fig.axes[0]
    lines = {line.get_gid(): line for line in ax.get_lines()}
    np.testing.assert_array_equal(lines["rigid"].get_xdata(), [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(lines["rigid"].get_ydata(), [0.3, 0.2, 0.1])
    # the isolated front on steady_eta_input (the mount's losses counted), not its eta_E
    np.testing.assert_array_equal(lines["isolated"].get_ydata(), [0.25, 0.15])
    points, crosses = ax.collections
    np.testing.assert_array_equal(points.get_offsets(), [[1.5, 0.25], [2.5, 0.15]])
    np.testing.assert_array_equal(crosses.get_offsets(), [[1.4, 0.26], [2.4, 0.16]])
    assert ax.get_xscale() == "log"
