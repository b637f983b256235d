"""CPU time of one pm_capture run's closed loop (issue 23 target: <= 0.1 s a run), split into the
plant's integration (compiled) and the rest (references, controller, allocation, samples: Python).

    python benchmarks/bench_closed_loop.py [--reps 5]

CPU time (``time.process_time``), not wall time: the machine may be shared.
"""
import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hydra import compose, initialize_config_dir  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from freeflyer.model.robot import Robot  # noqa: E402
from freeflyer.pipelines.schema import register  # noqa: E402
from freeflyer.scenarios import closed_loop  # noqa: E402
from freeflyer.scenarios.maneuver import run_maneuver  # noqa: E402

CONF = str(Path(__file__).resolve().parents[1] / "conf")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    register()
    spent = {"loop": 0.0, "integrate": 0.0}
    original_loop, original_integrate = closed_loop.run_closed_loop, Robot.integrate

    def timed_loop(*a, **k):
        c0 = time.process_time()
        try:
            return original_loop(*a, **k)
        finally:
            spent["loop"] += time.process_time() - c0

    def timed_integrate(self, *a, **k):
        c0 = time.process_time()
        try:
            return original_integrate(self, *a, **k)
        finally:
            spent["integrate"] += time.process_time() - c0

    closed_loop.run_closed_loop = timed_loop
    Robot.integrate = timed_integrate
    print(f"{'controller':10s} {'run CPU s':>10s} {'closed loop':>12s} {'integrate':>10s} {'rest (Python)':>14s}")
    for controller in ("mb1", "tj", "mb2"):
        with initialize_config_dir(config_dir=CONF, version_base="1.3"):
            cfg = OmegaConf.to_container(compose(config_name="run", overrides=[
                "scenario=pm_capture", f"controller={controller}", "uncertainty.level=0.1",
                "uncertainty.seed=3"]), resolve=True)
        run_maneuver(cfg)  # warm: compiled model loaded, imports done
        spent.update(loop=0.0, integrate=0.0)
        c0 = time.process_time()
        for _ in range(args.reps):
            run_maneuver(cfg)
        run = (time.process_time() - c0) / args.reps
        loop, integ = spent["loop"] / args.reps, spent["integrate"] / args.reps
        print(f"{controller:10s} {run:10.3f} {loop:12.3f} {integ:10.3f} {loop - integ:14.3f}")


if __name__ == "__main__":
    main()
