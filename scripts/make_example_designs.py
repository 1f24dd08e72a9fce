"""Write configs/designs-10k.csv: 10,000 random designs for `vibroopt evaluate`.

    python scripts/make_example_designs.py [--n 10000] [--seed 2016]
    vibroopt evaluate configs/designs-10k.csv --config configs/paper/fid4-mA7000.yaml

Columns are dotted config keys in config units, drawn uniformly over the default search
space around the paper's boat: m_A from 8 to 30 times m = 500 kg, e in [0, 0.8], psi a full
turn, Delta in [0, 180] deg, a factor of 1 to 4 on the backward drag, both ramp shapes.
"""
import argparse
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--n", type=int, default=10_000)
ap.add_argument("--seed", type=int, default=2016)
ap.add_argument("--out", type=Path, default=ROOT / "configs" / "designs-10k.csv")
args = ap.parse_args()

rng = np.random.default_rng(args.seed)
n = args.n
table = pd.DataFrame({
    "vessel.mass": np.round(500.0 * rng.uniform(8.0, 30.0, n), 1),
    "gear.eccentricity": np.round(rng.uniform(0.0, 0.8, n), 4),
    "gear.phase": np.round(rng.uniform(0.0, 360.0, n), 2),
    "rotor.phase_delta": np.round(rng.uniform(0.0, 180.0, n), 2),
    "drag.backward_scale": np.round(rng.uniform(1.0, 4.0, n), 3),
    "drive.ramp_shape": rng.choice(["linear", "cosine"], n),
})
header = (f"# {n} random designs (scripts/make_example_designs.py --n {n} --seed {args.seed}) for\n"
          "# vibroopt evaluate configs/designs-10k.csv --config configs/paper/fid4-mA7000.yaml\n")
args.out.write_text(header + table.to_csv(index=False), encoding="utf-8")
print(f"written {args.out} ({n} designs)")
