"""Throughput of the isolated fast path against the rigid one, measured side by side.

    python benchmarks/isolator_throughput.py [--sizes 80 4096] [--repeat 2] [--profile]
                                             [--mount K C M_D]

The designs of configs/designs-10k.csv on the paper's fid4-mA7000 base (as
benchmarks/throughput.py: the 40 s profile), the first N of them, on random isolators over
``isolated_design.BOUNDS`` (``isolator_accuracy.random_isolators``, seed 13), or all on one
``--mount`` (k [N/m], c [N s/m], m_D [kg]). For each block
size N, steady-only and with the run: the CPU time per design of one block in process, the
rigid path's ``steady._evaluate_chunk`` and ``isolated.evaluate`` (which runs in process,
one block a node count), measured alternately (rigid, isolated, rigid, ...) so that both see
the same load; the best of ``--repeat``. Compiled kernels are loaded first. Prints the
markdown table (ms CPU a design, the ratio isolated/rigid) and with ``--profile`` the
cProfile of the isolated block with the run.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[80, 4096])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--mount", type=float, nargs=3, default=None, help="one mount for all: k c m_D")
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
