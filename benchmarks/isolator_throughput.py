"""Throughput of the isolated fast path against the rigid one, measured side by side.

    python benchmarks/isolator_throughput.py [--sizes 80 4096] [--repeat 2] [--profile]
                                             [--mount K C M_D] [--cli N]

The designs of configs/designs-10k.csv on the paper's fid4-mA7000 base (as
benchmarks/throughput.py: the 40 s profile), the first N of them, on random isolators over
``isolated_design.BOUNDS`` (``isolator_accuracy.random_isolators``, seed 13), or all on one
``--mount`` (k [N/m], c [N s/m], m_D [kg]). For each block
size N, steady-only and with the run: the CPU time per design of one block in process, the
rigid path's ``steady._evaluate_chunk`` and ``isolated.evaluate`` (which runs in process,
one block a node count), measured alternately (rigid, isolated, rigid, ...) so that both see
the same load; the best of ``--repeat``. Compiled kernels are loaded first. Prints the
markdown table (ms CPU a design, the ratio isolated/rigid) and with ``--profile`` the
cProfile of the isolated block with the run. ``--cli N``: also ``vibroopt evaluate`` as a
user runs it on N of those designs (the table repeated), rigid and with the mount columns
(``isolator.stiffness_N_m``, ...), with the run and ``--steady-only``: wall and CPU of the
whole command (its workers included) and the evaluation's own time as it prints it.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from isolator_accuracy import random_isolators  # noqa: E402

from vibroopt.config import load_config  # noqa: E402
from vibroopt.simulate import isolated, steady  # noqa: E402
from vibroopt.simulate.isolated_design import Isolator  # noqa: E402
from vibroopt.workflows.evaluate import designs_from_table, read_designs  # noqa: E402

BASE = ROOT / "configs/paper/fid4-mA7000.yaml"
DESIGNS = ROOT / "configs/designs-10k.csv"


def _cpu(fn):
    start = time.process_time()
    out = fn()
    return out, time.process_time() - start


def _cli_run(args):
    """One ``vibroopt`` command: (wall s, CPU s with its children, the evaluation's s as printed)."""
    usage = lambda: sum(getattr(resource.getrusage(who), f) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
                        for f in ("ru_utime", "ru_stime"))
    wall, cpu = time.perf_counter(), usage()
    res = subprocess.run([sys.executable, "-m", "vibroopt.cli", *args], capture_output=True, text=True, cwd=ROOT)
    wall, cpu = time.perf_counter() - wall, usage() - cpu
    if res.returncode != 0:
        raise RuntimeError(f"vibroopt {' '.join(args)}: exit {res.returncode}\n{res.stderr[-2000:]}")
    said = re.search(r"designs in ([0-9.]+) s", res.stdout)
    return wall, cpu, float(said.group(1)) if said else float("nan")


def cli_table(n, repeat):
    """``vibroopt evaluate`` on n designs, rigid and on the random mounts: markdown rows (best of ``repeat``
    by wall, the two alternated)."""
    import pandas as pd

    table = read_designs(DESIGNS)
    big = pd.concat([table] * -(-n // len(table)), ignore_index=True).iloc[:n]
    mounts = random_isolators(n, 13)
    tmp = Path(tempfile.mkdtemp(prefix="vibroopt-iso-cli-"))
    rigid, mounted = tmp / "rigid.csv", tmp / "isolated.csv"
    big.to_csv(rigid, index=False)
    big.assign(**{"isolator.stiffness_N_m": mounts.stiffness, "isolator.damping_N_s_m": mounts.damping,
                  "isolator.device_mass_kg": mounts.device_mass}).to_csv(mounted, index=False)
    lines = [f"| `vibroopt evaluate`, {n:,} designs | rigid | isolated | isolated / rigid |", "| --- | ---: | ---: | ---: |"]
    for extra, label in (([], "with the run"), (["--steady-only"], "steady only")):
        best = {}
        for _ in range(repeat):
            for kind, path in (("rigid", rigid), ("isolated", mounted)):
                got = _cli_run(["evaluate", str(path), "--config", str(BASE), "--out", str(tmp / f"{kind}-m.csv"),
                                "--force", *extra])
                best[kind] = min(best.get(kind, got), got)
        cell = lambda w, c, e: f"{n / w:,.0f}/s wall, {c / n * 1e3:.3f} ms CPU/design (evaluation {n / e:,.0f}/s)"
        lines.append(f"| {label} | {cell(*best['rigid'])} | {cell(*best['isolated'])} | "
                     f"{best['isolated'][0] / best['rigid'][0]:.2f} wall, {best['isolated'][1] / best['rigid'][1]:.2f} CPU |")
        print(lines[-1], file=sys.stderr, flush=True)
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[80, 4096])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--mount", type=float, nargs=3, default=None, help="one mount for all: k c m_D")
    ap.add_argument("--cli", type=int, default=0, metavar="N", help="also vibroopt evaluate on N designs")
    args = ap.parse_args(argv)

    design = designs_from_table(load_config(BASE), read_designs(DESIGNS))
    mounts = random_isolators(design.n, 13) if args.mount is None else Isolator(*args.mount).broadcast(design.n)
    small = slice(0, 16)
    for transient in (False, True):  # load the kernels
        steady._evaluate_chunk(design.take(small), transient)
        isolated.evaluate(design.take(small), mounts.take(small), transient=transient)

    lines = ["| block | run | rigid (ms CPU/design) | isolated (ms CPU/design) | isolated / rigid | isolated status |",
             "| ---: | --- | ---: | ---: | ---: | --- |"]
    for size in args.sizes:
        d, m = design.take(slice(0, size)), mounts.take(slice(0, size))
        for transient in (False, True):
            best = {"rigid": float("inf"), "isolated": float("inf")}
            frame = None
            for _ in range(args.repeat):
                _, cpu = _cpu(lambda: steady._evaluate_chunk(d, transient))
                best["rigid"] = min(best["rigid"], cpu)
                frame, cpu = _cpu(lambda: isolated.evaluate(d, m, transient=transient, chunk_size=size))
                best["isolated"] = min(best["isolated"], cpu)
            counts = ", ".join(f"{k} {v}" for k, v in frame["status"].value_counts().items())
            lines.append(f"| {size} | {'with the run' if transient else 'steady only'} | "
                         f"{1e3 * best['rigid'] / size:.3f} | {1e3 * best['isolated'] / size:.3f} | "
                         f"{best['isolated'] / best['rigid']:.2f} | {counts} |")
            print(lines[-1], file=sys.stderr, flush=True)
    print("\n".join(lines))
    if args.cli:
        print("\n" + "\n".join(cli_table(args.cli, args.repeat)))
    if args.profile:
        for size in args.sizes:
            d, m = design.take(slice(0, size)), mounts.take(slice(0, size))
            prof = cProfile.Profile()
            prof.enable()
            isolated.evaluate(d, m, transient=True, chunk_size=size)
            prof.disable()
            text = io.StringIO()
            pstats.Stats(prof, stream=text).sort_stats("cumulative").print_stats(25)
            print(f"\n### cProfile, isolated block of {size} with the run\n```\n{text.getvalue()}```")
    return 0


if __name__ == "__main__":
    sys.exit(main())
