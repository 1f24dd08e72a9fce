"""The isolated steady state's node count: what the rule gives against what each design needs.

    python benchmarks/isolator_nodes.py [--n 2000] [--tol 1e-3]

The first N designs of configs/designs-10k.csv on the fid4-mA7000 base, on random mounts
(as benchmarks/isolator_throughput.py: ``isolator_accuracy.random_isolators``, seed 13), steady
state only, at 1024 time-uniform nodes a turn (the yardstick), at the rule's
(``isolated.node_count``), at half the rule's and at every power of two from 32 to 512
(``isolated.evaluate(nodes=...)``). Prints markdown tables: the mean nodes and the rows over
``--tol`` of each; by eccentricity band the rule's mean nodes against the least a design
needs (the smallest power of two from which every steady metric stays within tol of the
yardstick: what a rule that knew each design's answer would give, a bound on any node rule);
and the rows over tol at half the rule, by metric. The steady metrics compared are
``all_errors``' (isolator_accuracy.py) on the steady state.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from isolator_accuracy import all_errors, random_isolators  # noqa: E402

from vibroopt.config import load_config  # noqa: E402
from vibroopt.simulate import isolated  # noqa: E402
from vibroopt.workflows.evaluate import designs_from_table, read_designs  # noqa: E402

BASE = ROOT / "configs/paper/fid4-mA7000.yaml"
DESIGNS = ROOT / "configs/designs-10k.csv"
SIZES = (32, 64, 128, 256, 512)
BANDS = ((0.0, 0.3), (0.3, 0.55), (0.55, 0.75), (0.75, 1.0))


def steady_errors(frame, yardstick, design):
    """(N, metrics) relative errors of the steady metrics against the yardstick; inf where
    only the yardstick is ok."""
    names = [k for k in isolated.ISOLATED_METRIC_NAMES if k not in isolated.RUN_METRICS]
    for f in (frame, yardstick):  # all_errors' scales want every metric
        for k in isolated.RUN_METRICS:
            f[k] = 0.0
    err = all_errors(frame, yardstick, design)[names].fillna(0.0)
    lost = ((frame["status"] != "ok") & (yardstick["status"] == "ok")).to_numpy()
    err.loc[lost, :] = np.inf
    return err


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--tol", type=float, default=1e-3)
    args = ap.parse_args(argv)
    design = designs_from_table(load_config(BASE), read_designs(DESIGNS)).take(slice(0, args.n))
    mounts = random_isolators(design.n, 13)
    run = lambda nodes: isolated.evaluate(design, mounts, transient=False, nodes=nodes)
    yardstick = run(1024)
    rule = isolated.node_count(design, mounts)
    counts = {"rule": rule, "half the rule": np.maximum(rule // 2, 16), **{str(n): np.full(design.n, n) for n in SIZES}}
    errors = {label: steady_errors(run(nodes), yardstick, design) for label, nodes in counts.items()}

    print("| nodes a turn | mean nodes | rows over tol | worst error |\n| --- | ---: | ---: | ---: |")
    for label, nodes in counts.items():
        worst = errors[label].max(axis=1).to_numpy()
        print(f"| {label} | {nodes.mean():.1f} | {(worst > args.tol).sum()} | {worst.max():.1e} |")

    # the least each design needs: from there up every size stays within tol
    need = np.full(design.n, 1024)
    for n in reversed(SIZES):
        fine = (errors[str(n)].max(axis=1).to_numpy() <= args.tol) & (need <= 2 * n)
        need = np.where(fine, n, need)
    e = np.nan_to_num(np.asarray(design.eccentricity, dtype=float))
    print("\n| e | designs | rule's mean nodes | least needed, mean | least needed, most |\n| --- | ---: | ---: | ---: | ---: |")
    for lo, hi in BANDS:
        rows = (e > lo) & (e <= hi) if lo > 0 else (e <= hi)
        if rows.any():
            print(f"| {lo}–{hi} | {rows.sum()} | {rule[rows].mean():.0f} | {need[rows].mean():.0f} | {need[rows].max()} |")
    print(f"| all | {design.n} | {rule.mean():.0f} | {need.mean():.0f} | {need.max()} |")

    over = errors["half the rule"] > args.tol
    print("\n| metric over tol at half the rule | rows | worst |\n| --- | ---: | ---: |")
    for name in over.columns[over.any(axis=0)]:
        print(f"| {name} | {over[name].sum()} | {errors['half the rule'][name].max():.1e} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
