"""Throughput of the main jobs, before and after a change, measured in one run (BENCHMARKS.md).

    python benchmarks/throughput.py [--before REV] [--after REV] [--n 20000] [--n-steady 100000]
                                    [--optimise] [--cold] [--profile]

Runs the same measurements on two versions of the code, each in a fresh process with its
own ``src/`` on the path: ``--before`` (a git revision, checked out into a temporary
``git worktree``; default ``BEFORE``, this round's starting commit) and this checkout (or
``--after``, another revision). Measured: ``vibroopt evaluate`` through the CLI on
configs/designs-10k.csv itself and on N designs (the table repeated; the paper's
fid4-mA7000 base), with the distance and ``--steady-only``; the same
through the API (``steady.evaluate``: the first call with the pool's start, then on the
started pool); the per-design CPU cost of one vectorised block of 80 designs (a search
generation) and of 4096 (best of three); the 40 s paper run by the reference integrator;
with ``--optimise`` ``vibroopt optimise configs/nsga2-13m.yaml`` (and -engineering) end to end.
Prints the whole markdown table: wall and CPU seconds (the process and its workers) and
the ratios; a CLI row's rate is the whole command's (start-up, reading, writing included), with
the evaluation's own, as the command reports it, in brackets. On a shared machine compare CPU times and ratios; wall times hold when quiet.
``--cold``: also the first compiled-reference run with an empty kernel cache (numba compiles).
``--profile``: where the time goes now (cProfile of one block of 80 and one of 4096, with
the distance: the stages of a chunk and the functions by own time). The load average is
printed at the start and the end of each version's run.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the code before the compiled steady state, window and faster reference (third round)
BEFORE = "f3e5fd0"
BASE = "configs/paper/fid4-mA7000.yaml"
DESIGNS = "configs/designs-10k.csv"


def _children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _self_cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _timed(fn):
    """(result, wall s, CPU s of this process and every child it waited for)."""
    wall, cpu = time.perf_counter(), _self_cpu() + _children_cpu()
    out = fn()
    return out, time.perf_counter() - wall, _self_cpu() + _children_cpu() - cpu


def _cli(args, cwd, env):
    """One ``vibroopt`` command (``python -m vibroopt.cli``): wall and CPU (with its workers)."""
    res, wall, cpu = _timed(lambda: subprocess.run([sys.executable, "-m", "vibroopt.cli", *args], cwd=cwd, env=env,
                                                   capture_output=True, text=True))
    if res.returncode != 0:
        raise RuntimeError(f"vibroopt {' '.join(args)} failed ({res.returncode}):\n{res.stderr[-2000:]}")
    out = {"wall": wall, "cpu": cpu}
    said = re.search(r"designs in ([0-9.]+) s", res.stdout)  # evaluate's own line: the evaluation alone
    if said:
        out["reported"] = float(said.group(1))
    return out


# ------------------------------------------------------------------------------------------
# in a child process: one version's measurements, as JSON

def child(n, n_steady, tmp, optimise, cold, profile):
    import numpy as np
    import pandas as pd

    from vibroopt.config import load_config
    from vibroopt.simulate import reference, steady
    from vibroopt.workflows.evaluate import designs_from_table, read_designs

    root = Path.cwd()
    env = dict(os.environ)
    table = read_designs(DESIGNS)
    reps = -(-n // len(table))
    big = pd.concat([table] * reps, ignore_index=True).iloc[:n]
    csv = Path(tmp) / f"designs-{n}.csv"
    big.to_csv(csv, index=False)
    cfg = load_config(BASE)
    design = designs_from_table(cfg, big)
    design = design[0] if isinstance(design, tuple) else design
    out = {"version": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                     cwd=root).stdout.strip(), "load_start": os.getloadavg()[0]}

    # the reference's 40 s paper run (the compiled engine's kernels loaded first, when there)
    one = cfg.to_design()
    if cold and "engine" in reference.simulate_reference.__code__.co_varnames:
        cache = tempfile.mkdtemp(prefix="vibroopt-cold-")
        code = ("import time; from vibroopt.config import load_config; from vibroopt.simulate.reference import "
                f"simulate_reference as s; d = load_config({BASE!r}).to_design(); t = time.process_time(); "
                "s(d); print(time.process_time() - t)")
        start = time.perf_counter()
        res = subprocess.run([sys.executable, "-c", code], env={**env, "VIBROOPT_CACHE_DIR": cache},
                             capture_output=True, text=True, check=True)
        out["reference_cold"] = {"wall": time.perf_counter() - start, "cpu": float(res.stdout.split()[-1])}
        shutil.rmtree(cache, ignore_errors=True)
    short = one.replace(ramp_up=0.1, steady=0.1, ramp_down=0.1, window_start=0.1, window_end=0.2)
    reference.simulate_reference(short)  # loads the kernels (or does nothing)
    r, wall, cpu = _timed(lambda: reference.simulate_reference(one))
    out["reference"] = {"wall": wall, "cpu": cpu, "status": r.status}

    # blocks: CPU per design of one vectorised chunk, in process
    steady._evaluate_chunk(design.take(slice(0, 80)), True)
    for size in (80, 4096):  # the best of three: one block of 80 is 30 ms, a page fault's worth
        sub = design.take(slice(0, size))
        best = min((_timed(lambda: steady._evaluate_chunk(sub, True))[1:] for _ in range(3)), key=lambda x: x[1])
        out[f"block_{size}"] = {"wall": best[0], "cpu": best[1], "n": size}

    # the API on all workers
    steady.evaluate(design.take(slice(0, 64)))
    try:  # the pool's workers' CPU: reaped on stop
        from vibroopt.simulate.pool import stop
    except ImportError:  # before the pool had a module of its own
        stop = getattr(steady, "_stop_pool", lambda: None)

    _, wall, cpu = _timed(lambda: (steady.evaluate(design, transient=True), stop()))
    out["api_distance"] = {"wall": wall, "cpu": cpu, "n": n}
    tiled = design.take(np.arange(n_steady) % n)
    _, wall, cpu = _timed(lambda: (steady.evaluate(tiled, transient=False), stop()))
    out["api_steady"] = {"wall": wall, "cpu": cpu, "n": n_steady}
    # the pool started (and its kernels loaded) by a first batch: wall only (the workers'
    # CPU is counted when they are reaped, at the stop)
    steady.evaluate(design.take(np.arange(4096) % n), transient=False)
    for key, d, tr in (("api_warm_distance", design, True), ("api_warm_steady", tiled, False)):
        _, wall, _ = _timed(lambda: steady.evaluate(d, transient=tr))
        out[key] = {"wall": wall, "cpu": float("nan"), "n": d.n}
    stop()

    # the CLI as a user runs it
    for key, path, size in (("cli10k", DESIGNS, len(table)), ("cli", str(csv), n)):
        out[f"{key}_distance"] = dict(_cli(["evaluate", path, "--config", BASE,
                                            "--out", str(Path(tmp) / f"{key}-distance.csv")], root, env), n=size)
        out[f"{key}_steady"] = dict(_cli(["evaluate", path, "--config", BASE, "--steady-only",
                                          "--out", str(Path(tmp) / f"{key}-steady.csv")], root, env), n=size)
    if optimise:
        for name in ("nsga2-13m", "nsga2-13m-engineering"):
            out[f"optimise_{name}"] = _cli(["optimise", f"configs/{name}.yaml", "--out", str(Path(tmp) / name)],
                                           root, env)
    if profile:
        import cProfile
        import io
        import pstats

        for size in (80, 4096):
            prof = cProfile.Profile()
            sub = design.take(slice(0, size))
            prof.enable()
            steady._evaluate_chunk(sub, True)
            prof.disable()
            s = io.StringIO()
            stats = pstats.Stats(prof, stream=s)
            stats.sort_stats("tottime").print_stats(12)
            out[f"profile_{size}"] = s.getvalue().replace(str(root), ".")
            total = stats.total_tt
            out[f"stages_{size}"] = {name: cum / total for (_, _, name), (_, _, _, cum, _) in stats.stats.items()
                                     if name in STAGES}
    out["load_end"] = os.getloadavg()[0]
    print("RESULT " + json.dumps(out))


#: the stages of a chunk with the distance (steady.py), for the profile's summary
STAGES = ("_solve_orbit", "_steady_metrics", "_run", "_window_metrics")


# ------------------------------------------------------------------------------------------
# the parent: both versions, one table

def run_version(src_root, args, tmp, label):
    tmp = str(Path(tmp) / label)
    os.makedirs(tmp)
    env = dict(os.environ, PYTHONPATH=str(Path(src_root) / "src"))
    env.pop("VIBROOPT_WORKERS", None)
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "--n", str(args.n), "--n-steady", str(args.n_steady),
           "--tmp", tmp] + ["--optimise"] * args.optimise + ["--cold"] * args.cold + ["--profile"] * args.profile
    res = subprocess.run(cmd, cwd=src_root, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"measurement in {src_root} failed:\n{res.stderr[-3000:]}")
    line = next(x for x in res.stdout.splitlines() if x.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


ROWS = [  # key, label, per-design rate (designs/s) or seconds
    ("cli10k_distance", f"`vibroopt evaluate {DESIGNS}`, with the distance", "rate"),
    ("cli10k_steady", f"`vibroopt evaluate {DESIGNS} --steady-only`", "rate"),
    ("cli_distance", "`vibroopt evaluate` on N designs, with the distance", "rate"),
    ("cli_steady", "`vibroopt evaluate` on N designs, `--steady-only`", "rate"),
    ("api_distance", "`steady.evaluate(transient=True)`", "rate"),
    ("api_steady", "`steady.evaluate(transient=False)`", "rate"),
    ("api_warm_distance", "`steady.evaluate(transient=True)`, pool already started", "rate"),
    ("api_warm_steady", "`steady.evaluate(transient=False)`, pool already started", "rate"),
    ("block_80", "one block of 80 designs, with the distance (in process)", "cost"),
    ("block_4096", "one block of 4096 designs, with the distance (in process)", "cost"),
    ("reference", "reference integrator, 40 s paper run (kernels loaded)", "time"),
    ("reference_cold", "reference, first run with an empty kernel cache", "time"),
    ("optimise_nsga2-13m", "`vibroopt optimise configs/nsga2-13m.yaml`", "time"),
    ("optimise_nsga2-13m-engineering", "`vibroopt optimise configs/nsga2-13m-engineering.yaml`", "time"),
]


def _cell(m, kind):
    if m is None:
        return "-"
    if kind == "rate":
        said = f" (evaluation {m['n'] / m['reported']:,.0f}/s)" if "reported" in m else ""
        cpu = f", {m['n'] / m['cpu']:,.0f}/s CPU" if m["cpu"] == m["cpu"] else ""
        return f"{m['n'] / m['wall']:,.0f}/s wall{cpu}{said}"
    if kind == "cost":
        return f"{1e3 * m['cpu'] / m['n']:.2f} ms CPU/design"
    return f"{m['wall']:.1f} s wall, {m['cpu']:.1f} s CPU"


def _ratio(a, b, kind):
    """Speed-up after/before on wall and CPU (the quantity that holds on a shared machine)."""
    if a is None or b is None:
        return "-"
    if kind == "cost":
        return f"{a['cpu'] / a['n'] / (b['cpu'] / b['n']):.2f}x"
    cpu = f", {a['cpu'] / b['cpu']:.2f}x CPU" if a["cpu"] == a["cpu"] and b["cpu"] == b["cpu"] else ""
    return f"{a['wall'] / b['wall']:.2f}x wall{cpu}"


def table(before, after):
    lines = [f"| measurement | before ({before['version']}) | after ({after['version']}) | speed-up |",
             "| --- | ---: | ---: | ---: |"]
    for key, label, kind in ROWS:
        a, b = before.get(key), after.get(key)
        if a is None and b is None:
            continue
        lines.append(f"| {label} | {_cell(a, kind)} | {_cell(b, kind)} | {_ratio(a, b, kind)} |")
    for v, m in (("before", before), ("after", after)):
        lines.append(f"| blocks: cost of 80 / cost of 4096 a design ({v}) | | | "
                     f"{(m['block_80']['cpu'] / 80) / (m['block_4096']['cpu'] / 4096):.2f} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", default=BEFORE, help="git revision of the 'before' column")
    ap.add_argument("--after", help="git revision of the 'after' column (default: this checkout)")
    ap.add_argument("--n", type=int, default=20_000, help="designs with the distance")
    ap.add_argument("--n-steady", type=int, default=100_000, help="designs, steady metrics only (API)")
    ap.add_argument("--optimise", action="store_true", help="also the two optimise configs end to end")
    ap.add_argument("--cold", action="store_true", help="also the reference with an empty kernel cache")
    ap.add_argument("--profile", action="store_true", help="cProfile of one block of 80 and of 4096 (after)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--tmp", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(args.n, args.n_steady, args.tmp, args.optimise, args.cold, args.profile)
        return 0

    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="vibroopt-bench-") as tmp:
        profile = args.profile
        results = {}
        for label, rev in (("before", args.before), ("after", args.after)):
            args.profile = profile and label == "after"
            if rev is None:
                results[label] = run_version(ROOT, args, tmp, label)
                continue
            wt = Path(tmp) / f"{label}-src"
            subprocess.run(["git", "worktree", "add", "--detach", "-q", str(wt), rev], cwd=ROOT, check=True)
            try:
                results[label] = run_version(wt, args, tmp, label)
            finally:
                subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=ROOT, check=False)
        before, after = results["before"], results["after"]
    cpu = ""
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        cpu = next((x.split(":", 1)[1].strip() for x in lscpu.splitlines() if x.startswith("Model name")), "")
    except OSError:
        pass
    load1 = os.getloadavg()
    print(f"Machine: {cpu or platform.processor()}, {os.cpu_count()} CPUs, Python {platform.python_version()}; "
          f"load average {load0[0]:.1f} at the start, {load1[0]:.1f} at the end. N = {args.n:,} designs with the "
          f"distance ({DESIGNS} repeated, base {BASE}), {args.n_steady:,} for the steady API row; every core "
          f"(CLI and API default). CPU = the process and its workers. Load average during the before run "
          f"{before['load_start']:.1f} -> {before['load_end']:.1f}, the after run {after['load_start']:.1f} -> "
          f"{after['load_end']:.1f}.\n")
    print(table(before, after))
    for size in (80, 4096):
        if f"profile_{size}" in after:
            shares = ", ".join(f"{k} {100 * v:.0f} %" for k, v in after[f"stages_{size}"].items())
            print(f"\nWhere the time goes now, one block of {size} designs with the distance (cProfile): {shares}; "
                  "by own time:\n")
            print("```\n" + after[f"profile_{size}"].strip() + "\n```")
    return 0


if __name__ == "__main__":
    sys.exit(main())
