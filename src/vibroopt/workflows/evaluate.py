"""``vibroopt evaluate``: a table of designs through the vectorised simulator.

Each row of the designs table is one design: its columns are dotted config keys in config
units (``gear.eccentricity``, ``vessel.mass``, ``drive.speed_rpm``, ``drag.backward_scale``
...), each overriding the base config. Every column is checked against the schema's own
ranges before anything runs; a design the physics cannot evaluate comes back with NaN
metrics and a reason in ``status``, and the batch goes on.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..config import ConfigError, check_design_column, load_config
from ..config.parameters import PARAMETERS
from ..physics.drag import scale_branches
from ..physics.metrics import METRIC_NAMES, warning_counts
from ..results import default_metrics_table, run_metadata, write_json, write_table
from ..simulate.isolated_design import CONFIG_NAMES, Isolator
from ..simulate.isolated_reference import ISOLATOR_METRICS
from ..simulate.steady import evaluate


def read_designs(path) -> pd.DataFrame:
    """Read a designs CSV (# comment lines allowed); checks every column and value."""
    path = Path(path)
    try:
        table = pd.read_csv(path, comment="#", dtype=str, keep_default_na=False)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ConfigError(f"{path}: cannot be read as CSV ({' '.join(str(exc).split())})") from None
    if table.empty:
        raise ConfigError(f"{path}: no designs (a header and at least one row are needed)")
    checked = {}
    for col in table.columns:
        checked[col] = check_design_column(col, table[col].str.strip().to_numpy(), source=str(path))
    return pd.DataFrame(checked)


def designs_from_table(cfg, table: pd.DataFrame, source="designs"):
    """The base config's design broadcast to every row, the table's columns overriding it."""
    base = cfg.to_design()
    n = len(table)
    changes = {"vessel_mass": np.repeat(base.vessel_mass, n)}  # N rows, whichever columns are given
    for col in table.columns:
        p = PARAMETERS.get(col)
        if p is not None and p.field is not None:
            changes[p.field] = p.to_si(table[col].to_numpy(dtype=float))
        elif col == "drive.ramp_shape":
            changes["ramp_shape"] = table[col].to_numpy(dtype=object)
    forward = table["drag.forward_scale"].to_numpy(float) if "drag.forward_scale" in table else 1.0
    backward = table["drag.backward_scale"].to_numpy(float) if "drag.backward_scale" in table else 1.0
    if np.any(forward != 1.0) or np.any(backward != 1.0):
        # factors multiply the config's curve (its own drag factors included)
        curve = scale_branches(base.drag, np.broadcast_to(forward, n), np.broadcast_to(backward, n))
        changes["drag"] = curve
    mounts = [name for name in CONFIG_NAMES.values() if name in table.columns]
    if mounts and base.isolator is None:
        # the mounts from the table alone: all three, or the base config's isolator: section
        missing = [name for name in CONFIG_NAMES.values() if name not in table.columns]
        if missing:
            raise ConfigError(f"{source}: {mounts[0]}: the base config has no isolator: section, so the table "
                              f"must give all three mount columns (missing: {', '.join(missing)})")
        changes["isolator"] = Isolator(*(changes.pop(f"isolator.{field}") for field in CONFIG_NAMES))
    design = base.replace(**changes)
    if cfg.window is None or cfg.window.start_s is None:
        design = design.replace(window_start=np.full(n, np.nan), window_end=np.full(n, np.nan))
    start, end = design.window_start, design.window_end
    hold_end = design.ramp_up + design.steady
    bad = np.flatnonzero((start < design.ramp_up) | (end > hold_end * (1 + 1e-12)) | (end <= start))
    if bad.size:
        i = bad[0]
        raise ConfigError(f"{source}: row {i + 1}: the window {start[i]:g}..{end[i]:g} s is not inside the hold "
                          f"{design.ramp_up[i]:g}..{hold_end[i]:g} s")
    return design


#: the isolated fast path's share of a free mount vibration left at the window (``isolated.evaluate``)
MOUNT_RINGING = "mount_ringing_at_window"
#: status codes of the fast simulator as words (a CSV reader would read "nan" as a number)
STATUS_WORDS = {"nan": "not_finite"}


def run_evaluate(designs_csv, config_path, out=None, transient=True, chunk_size=4096, progress=None, checked=None):
    """Evaluate every design of the table; write input columns, metrics and status.

    Returns (table, out path, wall time). ``out`` defaults to ``<designs stem>-metrics.csv``
    beside the designs; metadata (config, versions) go to ``<out>.meta.json``. ``checked``:
    (config, table, design) already read from these files (the CLI checks them first).
    """
    designs_csv = Path(designs_csv)
    if checked is None:
        cfg = load_config(config_path)
        table = read_designs(designs_csv)
        checked = cfg, table, designs_from_table(cfg, table, source=str(designs_csv))
    cfg, table, design = checked
    out = default_metrics_table(designs_csv) if out is None else Path(out)
    if out.suffix.lower() != ".csv":
        raise ConfigError(f"--out {out}: the metrics table is written as .csv")
    start = time.perf_counter()
    metrics = evaluate(design, transient=transient, chunk_size=chunk_size, progress=progress)
    wall = time.perf_counter() - start
    metrics = metrics.assign(status=metrics["status"].astype(str).replace(STATUS_WORDS))
    # on isolators also the mount's figures (docs/isolator.md)
    names = list(METRIC_NAMES) + (list(ISOLATOR_METRICS) + [MOUNT_RINGING] if design.isolator is not None else [])
    result = pd.concat([table.reset_index(drop=True), metrics[names + ["status", "warnings"]]], axis=1)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_table(out, result)
    meta = run_metadata(cfg.to_dict())
    meta.update({"designs": str(designs_csv.resolve()), "n_designs": len(result), "transient": transient,
                 "wall_time_s": wall, "status_counts": result["status"].value_counts().to_dict(),
                 "warning_counts": warning_counts(result["warnings"])})
    write_json(out.with_name(out.name + ".meta.json"), meta)
    return result, out, wall
