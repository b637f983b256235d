"""CPU time of the parts of one pm_capture sweep job, in a fresh process (what a sweep worker pays):
imports, compiled-model load, the worker's composition of a job (Hydra's load_sweep_config and the
launcher's compose_job), the maneuver (plan, closed loop) and the Parquet records.

    python benchmarks/bench_sweep_parts.py [repo root, default this one]
"""
import sys, time, os
from pathlib import Path
root = sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[1])
sys.path.insert(0, root)
T = time.process_time
c_start = T()
import freeflyer, pandas, pyarrow  # noqa
from freeflyer.pipelines.schema import register
from freeflyer.scenarios.maneuver import run_maneuver
from freeflyer.results import records
from omegaconf import OmegaConf
from hydra import compose, initialize_config_dir
c_import = T() - c_start
register()
with initialize_config_dir(config_dir=f"{root}/conf", version_base="1.3"):
    cfgs = [OmegaConf.to_container(compose(config_name="run", overrides=["scenario=pm_capture", f"controller={c}", "uncertainty.level=0.1", f"uncertainty.seed={s}"]), resolve=True) for c in ("mb1", "tj") for s in range(3)]
from freeflyer.model.robot import Robot, describe_robot
c0 = T(); Robot(describe_robot(cfgs[0]["robot"])); c_load = T() - c0
import freeflyer.scenarios.kinds as kinds, freeflyer.scenarios.closed_loop as cl
acc = {"plan": 0.0, "loop": 0.0}
orig_build, orig_loop = kinds.PlanarCapture.build, cl.run_closed_loop
def build(self, plant):
    c = T(); r = orig_build(self, plant); acc["plan"] += T() - c; return r
def loop(*a, **k):
    c = T(); r = orig_loop(*a, **k); acc["loop"] += T() - c; return r
kinds.PlanarCapture.build = build; cl.run_closed_loop = loop
import tempfile
tmp = tempfile.mkdtemp()
run_cpu = write_cpu = 0.0
for cfg in cfgs:
    c = T(); frame, info = run_maneuver(cfg); run_cpu += T() - c
    c = T(); records.write_run(tmp, cfg, frame, info, overrides=[], config_yaml=OmegaConf.to_yaml(OmegaConf.create(cfg))); write_cpu += T() - c
n = len(cfgs)
print(f"imports (freeflyer, pandas, pyarrow, hydra) {c_import:.3f} s once a worker; compiled model load {c_load:.3f} s once a worker")
print(f"per run: maneuver {run_cpu/n:.3f} s (plan {acc['plan']/n:.3f}, closed loop {acc['loop']/n:.3f}, other {(run_cpu-acc['plan']-acc['loop'])/n:.3f}); records (samples + record Parquet) {write_cpu/n:.3f} s")
from hydra._internal.hydra import Hydra
from hydra._internal.utils import create_config_search_path
from hydra.core.global_hydra import GlobalHydra
from hydra.types import RunMode

GlobalHydra.instance().clear()
hydra = Hydra.create_main_hydra2(task_name="run", config_search_path=create_config_search_path(f"{root}/conf"))
loader = hydra.config_loader
master = loader.load_configuration("run", ["hydra.sweep.dir=/tmp/unused"], RunMode.MULTIRUN)
jobs = [["scenario=pm_capture", "controller=mb1", "uncertainty.level=0.1", f"uncertainty.seed={s}"] for s in range(6)]
ways = [("Hydra load_sweep_config", lambda j: loader.load_sweep_config(master, j))]
try:
    from hydra_plugins.freeflyer_sweeper.joblib_launcher import compose_job
    bases = {}
    ways.append(("launcher compose_job", lambda j: compose_job(loader, master, j, bases)))
except ImportError:
    pass
for name, f in ways:
    f(jobs[0])
    c = T()
    for j in jobs[1:]:
        f(j)
    print(f"worker composition, {name}: {(T() - c) / (len(jobs) - 1):.3f} s a job")
