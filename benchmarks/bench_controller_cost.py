"""Controller cost per step as the DOF N grows, against P&M Table I (TJ 3N^2, MB1 2N^3 + 7N^2).

    python benchmarks/bench_controller_cost.py
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from freeflyer.control.costs import controller_cost_table  # noqa: E402


def main():
    rows = controller_cost_table((1, 2, 3, 4, 5, 6))
    for r in rows:
        print(f"N = {r['N']:2d}: TJ {r['tj_us']:7.1f} us   MB1 {r['mb1_us']:7.1f} us   measured ratio "
              f"{r['mb1_us'] / r['tj_us']:5.2f}   Table I ratio {r['mb1_mults'] / r['tj_mults']:5.2f}")
    N = np.array([r["N"] for r in rows], float)
    for key in ("tj_us", "mb1_us"):
        slope = np.polyfit(np.log(N), np.log([r[key] for r in rows]), 1)[0]
        print(f"{key[:-3].upper()}: fitted exponent d log t / d log N = {slope:.2f}")


if __name__ == "__main__":
    main()
