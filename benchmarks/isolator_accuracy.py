"""Accuracy and throughput of the isolated drive's vectorised simulator against its reference.

    python benchmarks/isolator_accuracy.py [--n 50] [--n-run 12] [--seed 13] [--processes 2]
                                           [--profile 1 2 1] [--no-cache] [--throughput-n 2000]
    python benchmarks/isolator_accuracy.py --run-ok 50 --profile 10 20 10

Random designs over the default search space (``accuracy.random_designs``) on random
isolators over their suggested bounds (``isolated_design.BOUNDS``: k log 1e5..1e10 N/m,
c log 1e2..1e6 N s/m, m_D 100..2000 kg), on a short profile (ramp up, hold, ramp down [s]);
``simulate_isolated_reference`` (cached under benchmarks/.cache) and ``isolated.evaluate``.
Prints the worst error per metric (the scales of ``accuracy.errors``, relative for the
mount's metrics): the steady metrics over all n designs (reference: periodic state only),
the window metrics and distance over the first n_run designs (the whole run), apart for
those whose mount's free vibration has decayed by the window (``mount_ringing_at_window``
< 1e-3) and the others.
Then the throughput of ``isolated.evaluate`` against ``steady.evaluate`` on the same designs.
``--run-ok N`` instead: the run (distance, window) and the steady state of the whole run's
reference on the first N random designs whose run the fast path gives (status "ok": neither
ringing at the window nor passing a resonance fast), on ``--profile`` (the shipped 10/20/10 s
takes ~18 s a reference run).
"""
from __future__ import annotations

import argparse
import hashlib
import multiprocessing as mp
import pickle
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from accuracy import CACHE, errors, random_designs  # noqa: E402

from vibroopt.physics import metrics  # noqa: E402
from vibroopt.simulate import isolated, steady  # noqa: E402
from vibroopt.simulate.design import NUMERIC_FIELDS  # noqa: E402
from vibroopt.simulate.isolated_design import BOUNDS, Isolator  # noqa: E402
from vibroopt.simulate.isolated_reference import (ISOLATED_METRIC_NAMES, ISOLATOR_METRICS,  # noqa: E402
                                                  simulate_isolated_reference)

RINGING = 1e-3


def random_isolators(n, seed):
    """n isolators drawn over BOUNDS (log-uniform where the bound says so)."""
    rng = np.random.default_rng(seed + 1)
    draw = {}
    for name, (lo, hi, log) in BOUNDS.items():
        draw[name] = np.exp(rng.uniform(np.log(lo), np.log(hi), n)) if log else rng.uniform(lo, hi, n)
    return Isolator(draw["isolator.stiffness_N_m"], draw["isolator.damping_N_s_m"], draw["isolator.device_mass_kg"])


def _one(args):
    design, mounts, i, steady_only = args
    r = simulate_isolated_reference(design.row(i), mounts.row(i), steady_only=steady_only)
    return i, r.metrics, r.status, r.info.get("wall_time_s", np.nan), r.info.get("energy_residual_J", np.nan) / max(
        abs(r.info.get("run_input_work_J", np.nan)), 1e-300)


def reference_table(design, mounts, processes, use_cache, steady_only=False):
    fields = {f: getattr(design, f) for f in NUMERIC_FIELDS}
    key = hashlib.sha1(pickle.dumps(fields) + pickle.dumps(design.drag.force)
                       + pickle.dumps(list(design.ramp_shape)) + pickle.dumps(mounts.to_config_columns())).hexdigest()[:16]
    path = CACHE / f"isolated_reference_{'steady_' if steady_only else ''}{key}.pkl"
    if use_cache and path.is_file():
        return pickle.loads(path.read_bytes())
    start = time.perf_counter()
    rows = {}
    with mp.get_context("fork").Pool(processes) as pool:
        for i, m, s, w, e in pool.imap_unordered(_one, [(design, mounts, i, steady_only) for i in range(design.n)]):
            rows[i] = dict(m, status=s, wall_time_s=w, energy_residual=e)
            print(f"  reference {len(rows)}/{design.n} ({time.perf_counter() - start:.0f} s)", file=sys.stderr,
                  flush=True)
    table = pd.DataFrame([rows[i] for i in range(design.n)])
    CACHE.mkdir(exist_ok=True)
    path.write_bytes(pickle.dumps(table))
    return table


def all_errors(fast, ref, design):
    err = errors(fast, ref, design)
    for name in ISOLATOR_METRICS:
        a, b = fast[name].to_numpy(dtype=float), ref[name].to_numpy(dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            err[name] = np.abs(a - b) / np.abs(b)
    return err


def print_worst(err, mask, names, design_ids, bar=1e-3):
    """The worst and median error of each metric over the rows of ``mask``, the design of the
    worst (``design_ids`` by row), how many were compared, and "over" past ``bar``."""
    print(f"{'metric':34s} {'worst':>9s} {'median':>9s} {'design':>6s} {'compared':>8s}  (the bar {bar:g})")
    for name in names:
        e = err[name][mask].dropna()
        if e.empty:
            print(f"{name:34s} {'-':>9s} {'-':>9s} {'-':>6s} {0:8d}")
            continue
        print(f"{name:34s} {e.max():9.1e} {e.median():9.1e} {int(design_ids[int(e.idxmax())]):6d} {e.size:8d}"
              + ("  over" if e.max() > bar else ""))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=50)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--profile", type=float, nargs=3, default=(1.0, 2.0, 1.0))
    ap.add_argument("--no-cache", action="store_true")
    ap.add_argument("--n-run", type=int, default=12, help="designs also compared over the run")
    ap.add_argument("--throughput-n", type=int, default=2000)
    ap.add_argument("--run-ok", type=int, default=0, metavar="N", help="only the run, on N designs the fast path runs")
    args = ap.parse_args(argv)
    if args.run_ok:
        return run_agreement(args.run_ok, args.seed, args.profile, args.processes, not args.no_cache)

    up, hold, down = args.profile
    design = random_designs(args.n, args.seed, ramp_up=up, steady=hold, ramp_down=down)
    mounts = random_isolators(args.n, args.seed)
    t = time.perf_counter()
    fast = isolated.evaluate(design, mounts)
    t_fast = time.perf_counter() - t
    run_metrics = ("distance_m",) + metrics.STATE_METRICS

    # the steady state and loads on all designs (reference: shooting from rest)
    ref = reference_table(design, mounts, args.processes, not args.no_cache, steady_only=True)
    # the steady state holds where the run is refused too (its status says why)
    kept = fast["status"].isin(["ok", isolated.RINGING, isolated.FAST_PASSAGE])
    ok = ((ref["status"] == "ok") & kept).to_numpy()
    err = all_errors(fast, ref, design)
    print(f"{args.n} designs (seed {args.seed}); steady reference ok {int((ref['status'] == 'ok').sum())}, "
          f"fast steady state kept {int(kept.sum())} (run ok {int((fast['status'] == 'ok').sum())}); "
          f"fast {t_fast:.2f} s with the run")
    print_worst(err, ok, [name for name in ISOLATED_METRIC_NAMES if name not in run_metrics], np.arange(args.n))

    # the run (distance and window) on the first n_run designs, by the free vibration left
    nr = min(args.n_run, args.n)
    d_r, m_r = design.take(slice(0, nr)), mounts.take(slice(0, nr))
    ref_r = reference_table(d_r, m_r, args.processes, not args.no_cache)
    fast_r = fast.iloc[:nr].reset_index(drop=True)
    ok = ((ref_r["status"] == "ok") & (fast_r["status"] == "ok")).to_numpy()
    err = all_errors(fast_r, ref_r, d_r)
    quiet = ok & (fast_r["mount_ringing_at_window"].to_numpy() < RINGING)
    print(f"run ({up:g}/{hold:g}/{down:g} s) on {nr} designs: reference ok {int((ref_r['status'] == 'ok').sum())}, "
          f"{int(quiet.sum())} with the free vibration decayed at the window; worst run energy residual "
          f"{np.nanmax(np.abs(ref_r['energy_residual'])):.1e} of the input work; reference "
          f"{ref_r['wall_time_s'].sum():.0f} s summed")
    print(f"{'metric':34s} {'decayed':>9s} {'ringing':>9s}")
    for name in run_metrics:
        a = err[name][quiet].max() if quiet.any() else np.nan
        b = err[name][ok & ~quiet].max() if (ok & ~quiet).any() else np.nan
        print(f"{name:34s} {a:9.1e} {b:9.1e}")
    with pd.option_context("display.width", 200):
        print(pd.DataFrame({"k": m_r.stiffness, "c": m_r.damping, "r": fast_r["mount_frequency_ratio"],
                            "zeta": fast_r["mount_damping_ratio"], "ringing": fast_r["mount_ringing_at_window"],
                            "err_distance": err["distance_m"], "err_speed": err["speed_mean_m_s"]}).to_string())

    # throughput on the same kind of designs (steady-only and with the run)
    nt = args.throughput_n
    d_t = random_designs(nt, args.seed + 7, ramp_up=up, steady=hold, ramp_down=down)
    m_t = random_isolators(nt, args.seed + 7)
    for transient in (False, True):
        times = {}
        for label, fn in (("rigid", lambda: steady.evaluate(d_t, transient=transient, chunk_size=2048)),
                          ("isolated", lambda: isolated.evaluate(d_t, m_t, transient=transient))):
            best = np.inf
            for _ in range(2):
                t = time.perf_counter()
                fn()
                best = min(best, time.perf_counter() - t)
            times[label] = best
        print(f"throughput ({'with the run' if transient else 'steady only'}), {nt} designs: rigid "
              f"{nt / times['rigid']:.0f}/s, isolated {nt / times['isolated']:.0f}/s, ratio "
              f"{times['isolated'] / times['rigid']:.2f}")
    return 0


def run_agreement(n_ok, seed, profile, processes, use_cache):
    """Worst error of every metric over the first ``n_ok`` designs whose run the fast path gives."""
    up, hold, down = profile
    n_draw = 4 * n_ok
    design = random_designs(n_draw, seed, ramp_up=up, steady=hold, ramp_down=down)
    mounts = random_isolators(n_draw, seed)
    fast = isolated.evaluate(design, mounts)
    rows = np.flatnonzero(fast["status"].to_numpy() == "ok")[:n_ok]
    counts = ", ".join(f"{k} {v}" for k, v in fast["status"].iloc[: rows[-1] + 1].value_counts().items())
    d, m = design.take(rows), mounts.take(rows)
    ref = reference_table(d, m, processes, use_cache)
    fast = fast.iloc[rows].reset_index(drop=True)
    both = ((ref["status"] == "ok") & (fast["status"] == "ok")).to_numpy()
    err = all_errors(fast, ref, d)
    print(f"run ({up:g}/{hold:g}/{down:g} s, seed {seed}): the first {rows.size} of {rows[-1] + 1} random designs "
          f"the fast path runs ({counts}); reference ok {int(both.sum())}, {ref['wall_time_s'].sum():.0f} s summed; "
          f"worst run energy residual {np.nanmax(np.abs(ref['energy_residual'])):.1e} of the input work")
    print_worst(err, both, ISOLATED_METRIC_NAMES, rows)
    # the numbers the fast path refuses (NaN with a warning) where the reference has one
    refused = {name: int((both & fast[name].isna().to_numpy() & ref[name].notna().to_numpy()).sum())
               for name in ISOLATED_METRIC_NAMES}
    refused = {k: v for k, v in refused.items() if v}
    if refused:
        codes = metrics.warning_counts(fast["warnings"][both])
        print("refused by the fast path (NaN, the reference's number not compared): "
              + ", ".join(f"{k} {v}" for k, v in refused.items()) + f"; warnings {codes}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
