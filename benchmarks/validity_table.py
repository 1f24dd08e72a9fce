"""Every design valid or flagged: a random designs table over the schema's accepted ranges.

    python benchmarks/validity_table.py [--n 10000] [--check 100] [--seed 10] [--processes 2] [--out DIR]

Writes a designs table (dotted config keys, config units) drawn over the accepted range of
every design key (open-ended ranges sampled over the stated spans below) on the base
``--config`` (default ``configs/paper/fid4-mA7000.yaml``, F_id4, without its window: section,
so that each design's window is five of its own periods from mid-hold), runs it through
``vibroopt evaluate`` (the CLI), then checks a random sample of ``--check`` rows with the
reference integrator's compiled engine on ``--processes`` workers and counts the rows within
1e-3 (benchmarks/accuracy.py's errors, on every metric of its bar) and the others by the
status or warning that says why; ``checked.csv`` in ``--out`` holds the sample's classes.
Both halves must run on the same code: on a tree others edit, run it from a snapshot
(``git archive``) with ``PYTHONPATH=<snapshot>/src``.
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

#: the spans sampled (config units); the schema's bounds where it has them
SPANS = {
    "vessel.mass": ("log", 200.0, 50000.0),          # kg (schema: > 0)
    "vessel.added_mass_coeff": ("lin", 0.0, 0.5),    # - (>= 0)
    "rotor.mass": ("log", 20.0, 2000.0),             # kg (> 0)
    "rotor.radius": ("log", 0.01, 0.3),              # m (> 0)
    "rotor.phase_delta": ("lin", 0.0, 360.0),        # deg (any; periodic)
    "rotor.n_split": ("int", 1, 40),                 # - (>= 1)
    "gear.eccentricity": ("lin", 0.0, 0.95),         # - (the schema's whole range)
    "gear.phase": ("lin", 0.0, 360.0),               # deg (any; periodic)
    "drive.speed_rpm": ("log", 100.0, 4000.0),       # rpm (> 0)
    "drive.ramp_up_s": ("log", 0.5, 10.0),           # s (> 0)
    "drive.steady_s": ("log", 1.0, 20.0),            # s (>= 0; the default window is mid-hold)
    "drive.ramp_down_s": ("log", 0.5, 10.0),         # s (> 0)
    "drive.ramp_shape": ("choice", "linear", "cosine"),
    "drag.forward_scale": ("log", 0.5, 4.0),         # - (> 0)
    "drag.backward_scale": ("log", 0.5, 4.0),        # - (> 0)
    "bearing.dynamic_load_rating_N": ("log", 5e4, 5e6),
    "bearing.static_load_rating_N": ("log", 5e4, 5e6),
    "bearing.limiting_speed_rpm": ("log", 1000.0, 10000.0),
}


def random_table(n, seed):
    rng = np.random.default_rng(seed)
    cols = {}
    for key, (kind, a, b) in SPANS.items():
        if kind == "log":
            cols[key] = np.exp(rng.uniform(np.log(a), np.log(b), n))
        elif kind == "lin":
            cols[key] = rng.uniform(a, b, n)
        elif kind == "int":
            cols[key] = rng.integers(a, b + 1, n)
        else:
            cols[key] = rng.choice(np.array([a, b], dtype=object), n)
    # a tenth of the rows at Delta within 0.1 deg of 180 (the cancelling forcing), some exactly
    near = rng.random(n) < 0.1
    cols["rotor.phase_delta"] = np.where(near, 180.0 - rng.uniform(0.0, 0.1, n) * (rng.random(n) < 0.8),
                                         cols["rotor.phase_delta"])
    # the default window (five periods from mid-hold) must lie in the hold: hold >= 12 periods
    cols["drive.steady_s"] = np.maximum(cols["drive.steady_s"], 12 * 60.0 / cols["drive.speed_rpm"])
    return pd.DataFrame(cols)


def windowless_base(config, out):
    """``config`` without its window: section, written into ``out`` (relative files resolved)."""
    import yaml

    config = Path(config)
    data = yaml.safe_load(config.read_text(encoding="utf-8"))
    data.pop("window", None)
    if isinstance(data.get("hull"), str) and (config.parent / data["hull"]).is_file():
        data["hull"] = str((config.parent / data["hull"]).resolve())
    table = (data.get("drag") or {}).get("table")
    if isinstance(table, str) and (config.parent / table).is_file():
        data["drag"]["table"] = str((config.parent / table).resolve())
    base = out / "base.yaml"
    base.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return base


def explains(code, name):
    """Whether a warning code says why metric ``name`` need not meet the bar."""
    from vibroopt.physics import metrics

    if code == "beyond_validated_range":
        return True
    if code == "degenerate_forcing":  # the powers are round-off, the etas NaN
        return name in metrics.ETA_METRICS or "power" in name
    if code == "window_not_steady":  # the run never settles: the window and the distance are the transient's,
        return name in metrics.STATE_METRICS or name == "distance_m"  # whose bias is set at the steady orbit
    return False


def _reference(args):
    row, i = args  # one row: the whole 10 000-row design would be pickled for every task
    from vibroopt.simulate.reference import simulate_reference

    start = time.process_time()
    r = simulate_reference(row, engine="compiled")
    return i, r.metrics, r.status, time.process_time() - start


def classify(fast, ref, design):
    """Per checked row: 'within 1e-3', 'refused: <status>', 'flagged: <codes>' or 'UNEXPLAINED ...'."""
    from accuracy import BAR, BAR_METRICS, errors
    from vibroopt.physics import metrics

    err = errors(fast, ref, design)
    bar = [n for n in metrics.METRIC_NAMES if n.removeprefix(metrics.STEADY) in BAR_METRICS]
    out = []
    for k in range(len(fast)):
        codes = [c for c in str(fast["warnings"].iloc[k]).split(";") if c and c != "nan"]
        if fast["status"].iloc[k] != "ok":
            out.append(f"refused: {fast['status'].iloc[k]}")
            continue
        if ref["status"].iloc[k] != "ok":
            out.append(f"reference failed: {ref['status'].iloc[k]}")
            continue
        both_nan = fast[bar].iloc[k].isna().to_numpy() & ref[bar].iloc[k].isna().to_numpy()
        bad = [n for j, n in enumerate(bar) if not both_nan[j] and not err[n].iloc[k] <= BAR]
        unexplained = [n for n in bad if not any(explains(c, n) for c in codes)]
        if not bad:
            out.append("within 1e-3")
        elif unexplained:
            out.append("UNEXPLAINED " + ", ".join(f"{n} {err[n].iloc[k]:.1e}" for n in unexplained))
        else:
            out.append("flagged: " + ";".join(c for c in codes if any(explains(c, n) for n in bad)))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--check", type=int, default=100)
    ap.add_argument("--seed", type=int, default=10)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--config", default=str(ROOT / "configs" / "paper" / "fid4-mA7000.yaml"))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / ".cache" / "validity"))
    args = ap.parse_args(argv)

    from accuracy import BAR_METRICS, errors
    from vibroopt.config import load_config
    from vibroopt.physics import metrics
    from vibroopt.workflows.evaluate import designs_from_table, read_designs

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    designs_csv, metrics_csv = out / "designs.csv", out / "designs-metrics.csv"
    base = windowless_base(args.config, out)
    random_table(args.n, args.seed).to_csv(designs_csv, index=False)
    commit = subprocess.run(["git", "-C", str(ROOT), "describe", "--always", "--dirty"], capture_output=True,
                            text=True).stdout.strip()
    print(f"code {commit or 'not a git checkout'} at {ROOT}; base {args.config} without its window")
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "vibroopt.cli", "evaluate", str(designs_csv), "--config", str(base),
                    "--out", str(metrics_csv), "--force"], check=True)
    wall = time.perf_counter() - start  # (its CPU is not countable here: the fork server reaps the workers)
    fast = pd.read_csv(metrics_csv, keep_default_na=False, na_values=[""])
    fast["warnings"] = fast["warnings"].fillna("").astype(str)
    print(f"{args.n} designs through vibroopt evaluate in {wall:.0f} s wall; status "
          f"{fast['status'].value_counts().to_dict()}; warnings {metrics.warning_counts(fast['warnings'])}")

    design = designs_from_table(load_config(base), read_designs(designs_csv))
    sample = np.sort(np.random.default_rng(args.seed + 1).choice(args.n, args.check, replace=False))
    rows, cpu = {}, 0.0
    start = time.perf_counter()
    with mp.get_context("fork").Pool(args.processes) as pool:
        for i, m, s, c in pool.imap_unordered(_reference, [(design.row(int(i)), int(i)) for i in sample]):
            rows[i], cpu = dict(m, status=s), cpu + c
    ref = pd.DataFrame([rows[int(i)] for i in sample])
    checked_fast = fast.iloc[sample].reset_index(drop=True)
    classes = pd.Series(classify(checked_fast, ref, design.take(sample)))
    err = errors(checked_fast, ref, design.take(sample))[[n for n in metrics.METRIC_NAMES
                                                           if n.removeprefix(metrics.STEADY) in BAR_METRICS]]
    pd.DataFrame({"row": sample, "class": classes, "warnings": checked_fast["warnings"],
                  "reference_status": ref["status"], "worst_metric": err.fillna(0.0).idxmax(axis=1),
                  "worst_error": err.max(axis=1)}).to_csv(out / "checked.csv", index=False)
    print(f"checked {args.check} rows against the reference (compiled engine, {args.processes} workers) in "
          f"{time.perf_counter() - start:.0f} s wall, {cpu:.0f} s CPU:")
    print(classes.value_counts().to_string())
    return 0 if not classes.str.startswith("UNEXPLAINED").any() else 1


if __name__ == "__main__":
    sys.exit(main())
