"""Wall time of a 100-run pm_capture sweep through the CLI (issue target: <= 30 s on 2 cores).

    python benchmarks/bench_sweep.py
"""
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "pipelines.run", "-m", "scenario=pm_capture", "controller=mb1,tj",
               "uncertainty.level=0.1", "uncertainty.seed=range(50)", f"hydra.sweep.dir={tmp}"]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode:
            sys.exit(proc.stderr[-2000:])
        n = len(list(Path(tmp).rglob("results.parquet")))
        print(f"{n}-run pm_capture sweep (20 s maneuvers, joblib, 1 worker per core): {wall:.1f} s wall, "
              "including interpreter start and Hydra composition")


if __name__ == "__main__":
    main()
