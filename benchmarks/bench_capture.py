"""Wall time of a 15 s pm_capture run (issue target: <= 0.5 s with MB1, excluding interpreter start).

    python benchmarks/bench_capture.py
"""
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hydra import compose, initialize_config_dir  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from freeflyer.scenarios.maneuver import run_maneuver  # noqa: E402
from freeflyer.pipelines.schema import register  # noqa: E402

CONF = str(Path(__file__).resolve().parents[1] / "conf")


def main():
    register()
    for controller in ("mb1", "tj", "mb2"):
        for level in ("none", "ten_percent"):
            with initialize_config_dir(config_dir=CONF, version_base="1.3"):
                cfg = OmegaConf.to_container(compose(config_name="run", overrides=[
                    f"controller={controller}", f"uncertainty={level}", "sim.t_final=15.0"]), resolve=True)
            run_maneuver(cfg)  # warm the compiled-model cache
            times = []
            for _ in range(5):
                t0 = time.perf_counter()
                run_maneuver(cfg)  # includes loading the robot and building the plan
                times.append(time.perf_counter() - t0)
            print(f"pm_capture 15 s  controller={controller:3s} uncertainty={level:11s} "
                  f"median {statistics.median(times):.3f} s  (min {min(times):.3f} s, 1500 control steps at 100 Hz)")


if __name__ == "__main__":
    main()
