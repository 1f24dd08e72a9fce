"""Throughput of the vectorised steady-state simulator, its memory, and the reference's speed.

    python benchmarks/throughput.py [--n-steady 200000] [--n-transient 20000]
                                    [--n-memory 1000000] [--n-reference 2] [--profile]

Prints, for random designs over the default search space (``accuracy.random_designs``):
designs per second for the steady metrics alone (``transient=False``) and with the
distance and window state (the default 40 s profile), on all workers and on one process;
the peak memory of a run of ``--n-memory`` designs (the steady path; resident set of the
parent and of its worker processes, and the traced working memory of one chunk); the
reference integrator's seconds per design measured in the same run and the speed-up;
and, with --profile, where the time goes (cProfile of one chunk of each path).
Timings are the best of two runs; the machine is shared, so the load average is printed.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import platform
import pstats
import resource
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from accuracy import random_designs  # noqa: E402

from vibroopt.simulate import steady  # noqa: E402
from vibroopt.simulate.reference import simulate_reference  # noqa: E402


def machine():
    model = ""
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        model = next((line.split(":", 1)[1].strip() for line in out.splitlines() if line.startswith("Model name")), "")
    except OSError:
        pass
    return {"cpu": model or platform.processor(), "cpus": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "load": os.getloadavg()}


def rate(design, transient, repeat=2):
    """Designs per second, best of `repeat` runs."""
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        df = steady.evaluate(design, transient=transient)
        best = min(best, time.perf_counter() - start)
    return design.n / best, float((df["status"] == "ok").mean())


def with_workers(n, fn, *args):
    old = os.environ.get("VIBROOPT_WORKERS")
    os.environ["VIBROOPT_WORKERS"] = str(n)
    try:
        return fn(*args)
    finally:
        if old is None:
            os.environ.pop("VIBROOPT_WORKERS", None)
        else:
            os.environ["VIBROOPT_WORKERS"] = old


def _status_kb(field, pid="self"):
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    return 0


def memory_child(n, transient):
    """Run in a fresh process: the resident memory of N designs and one chunk's traced peak."""
    design = random_designs(n, seed=11)
    rss_inputs = _status_kb("VmRSS")
    try:  # reset the peak (VmHWM), so that it measures the evaluation alone
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        pass
    start = time.perf_counter()
    df = steady.evaluate(design, transient=transient)
    wall = time.perf_counter() - start
    peak = _status_kb("VmHWM")
    child_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    chunk = design.take(slice(0, 4096))
    tracemalloc.start()
    steady._evaluate_chunk(chunk, transient)
    traced = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(json.dumps({"n": n, "transient": transient, "wall_s": wall, "ok": float((df["status"] == "ok").mean()),
                      "rss_inputs_MB": rss_inputs / 1024, "rss_peak_MB": peak / 1024,
                      "rss_worker_MB": child_kb / 1024, "chunk_traced_MB": traced / 1e6,
                      "table_MB": df.memory_usage(deep=False).sum() / 1e6}))


def profile(design, transient, top=12):
    prof = cProfile.Profile()
    prof.enable()
    steady._evaluate_chunk(design, transient)
    prof.disable()
    s = io.StringIO()
    stats = pstats.Stats(prof, stream=s)
    stats.sort_stats("tottime").print_stats(top)
    total = sum(v[2] for v in stats.stats.values())
    lines = [line for line in s.getvalue().splitlines()
             if line.strip() and line.strip()[0].isdigit() and "function calls" not in line]
    print(f"  total {total:.2f} s for {design.n} designs")
    for line in lines:
        parts = line.split(None, 5)
        if len(parts) == 6:
            where = parts[5].replace(str(Path(steady.__file__).parents[1]), "vibroopt")
            print(f"  {float(parts[1]):7.3f} s {100 * float(parts[1]) / total:5.1f} %  {parts[0]:>6s} calls  {where}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-steady", type=int, default=200_000)
    ap.add_argument("--n-transient", type=int, default=20_000)
    ap.add_argument("--n-memory", type=int, default=1_000_000)
    ap.add_argument("--n-reference", type=int, default=2)
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--memory-child", nargs=2, metavar=("N", "TRANSIENT"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.memory_child:
        memory_child(int(args.memory_child[0]), args.memory_child[1] == "1")
        return 0

    info = machine()
    print(f"machine: {info['cpu']}, {info['cpus']} CPUs; Python {info['python']}, numpy {info['numpy']}; "
          f"load average {info['load'][0]:.2f} {info['load'][1]:.2f} {info['load'][2]:.2f}")
    print(f"workers: {steady.workers()} (VIBROOPT_WORKERS), chunks <= 4096 designs; "
          f"nodes a turn {steady.N_STEADY}, transient {steady.N_TRANSIENT}")
    steady.evaluate(random_designs(64, seed=1))  # warm up

    d_steady = random_designs(args.n_steady, seed=1)
    d_trans = random_designs(args.n_transient, seed=2)
    results = {}
    for label, n_workers in (("all workers", steady.workers()), ("1 process", 1)) if args.n_steady > 0 else ():
        s_rate, s_ok = with_workers(n_workers, rate, d_steady, False)
        t_rate, t_ok = with_workers(n_workers, rate, d_trans, True)
        results[label] = (s_rate, t_rate)
        print(f"{label:12s}: steady metrics {s_rate:9.0f} designs/s ({d_steady.n} designs, ok {s_ok:.4f}); "
              f"with distance {t_rate:8.0f} designs/s ({d_trans.n} designs, ok {t_ok:.4f})")

    if args.n_reference > 0 and results:
        d_ref = random_designs(args.n_reference, seed=3)
        start = time.perf_counter()
        for i in range(d_ref.n):
            simulate_reference(d_ref.row(i))
        per_design = (time.perf_counter() - start) / d_ref.n
        s_all, t_all = results["all workers"]
        s_one, t_one = results["1 process"]
        print(f"reference: {per_design:.1f} s a design (one process, default 40 s profile, {d_ref.n} designs)")
        print(f"speed-up over the reference: with distance {t_all * per_design:,.0f}x on all workers, "
              f"{t_one * per_design:,.0f}x on one process; steady metrics alone {s_all * per_design:,.0f}x, "
              f"{s_one * per_design:,.0f}x")

    if args.n_memory > 0:
        for n, transient in ((args.n_memory, False), (min(args.n_memory, 100_000), True)):
            out = subprocess.run([sys.executable, __file__, "--memory-child", str(n), "1" if transient else "0"],
                                 capture_output=True, text=True, check=True).stdout
            m = json.loads(out.strip().splitlines()[-1])
            print(f"memory, N = {m['n']:,} ({'with distance' if transient else 'steady metrics'}; {m['wall_s']:.0f} s, "
                  f"ok {m['ok']:.4f}): resident before {m['rss_inputs_MB']:.0f} MB (Python, libraries, the "
                  f"N designs), peak during the evaluation {m['rss_peak_MB']:.0f} MB (with the result table, "
                  f"{m['table_MB']:.0f} MB); largest worker {m['rss_worker_MB']:.0f} MB resident (shares the "
                  f"parent's pages); one chunk of 4096 designs traces {m['chunk_traced_MB']:.0f} MB")

    if args.profile:
        for transient in (False, True):
            print(f"profile of one chunk ({'with distance' if transient else 'steady metrics'}, in process):")
            profile(random_designs(4096, seed=4), transient)
    return 0


if __name__ == "__main__":
    sys.exit(main())
