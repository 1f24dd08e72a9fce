"""Run the paper's 14 Table 3 cases with the reference integrator; write docs/table3.md and
the table in README.md (between its table3 markers).

Usage: python scripts/paper_table3.py [--workers 2] [--method reference|fast]
The table is computed from the shipped (reconstructed) drag curves and data/paper_base.yaml.
"""
import argparse
import time
from pathlib import Path

from _docs import replace_block, table3_text
from tqdm import tqdm

from vibroopt.workflows.paper import compare_table3, markdown_table

ROOT = Path(__file__).resolve().parents[1]

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--workers", type=int, default=2)
parser.add_argument("--method", default="reference")
args = parser.parse_args()

start = time.perf_counter()
with tqdm(total=14, desc="Table 3 cases") as bar:
    table = compare_table3(method=args.method, workers=args.workers, progress=bar.update)
wall = time.perf_counter() - start
md = markdown_table(table)
text = table3_text(table, args.method, wall, "scripts/paper_table3.py")
out = ROOT / "docs" / "table3.md"
out.parent.mkdir(exist_ok=True)
out.write_text(text, encoding="utf-8")
table.to_csv(ROOT / "docs" / "table3.csv", index=False, float_format="%.6g")
replace_block(ROOT / "README.md", "table3", text)  # the README shows the same table
print(md)
print(f"\nwritten {out} and the README's table in {wall:.0f} s")
