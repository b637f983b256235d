"""The local launcher's composition from a worker's earlier one (issue 23,
hydra_plugins/freeflyer_sweeper/joblib_launcher.py) equals Hydra's composition of the job from
the files (``load_sweep_config``), the hydra node included: what the run sees, its record and
run id cannot differ."""
import pytest
from hydra._internal.hydra import Hydra
from hydra._internal.utils import create_config_search_path
from hydra.core.global_hydra import GlobalHydra
from hydra.types import RunMode
from omegaconf import OmegaConf

from freeflyer.pipelines import CONF_DIR
from freeflyer.pipelines.schema import register
from hydra_plugins.freeflyer_sweeper.joblib_launcher import compose_job

JOBS = [
    ["scenario=pm_capture", "controller=mb1", "uncertainty.level=0.1", "uncertainty.seed=0"],
    ["scenario=pm_capture", "controller=mb1", "uncertainty.level=0.1", "uncertainty.seed=7"],
    ["scenario=pm_capture", "controller=tj", "uncertainty.level=0", "uncertainty.seed=3"],
    ["scenario=pm_capture", "controller=tj", "uncertainty.level=0.2", "sim.t_final=2", "planner.a1=[0.3,0.1]"],
    ["controller=mb1", "sim.t_final=3.5", "controller.kp.arms=2"],        # a value of a group's node
    ["scenario=uy_capture", "sim.t_final=1"],             # a scenario that selects its robot and controller
]


@pytest.fixture(scope="module")
def loader_and_master():
    register()
    GlobalHydra.instance().clear()
    hydra = Hydra.create_main_hydra2(task_name="run", config_search_path=create_config_search_path(CONF_DIR))
    master = hydra.config_loader.load_configuration("run", ["hydra.sweep.dir=/tmp/unused"], RunMode.MULTIRUN)
    yield hydra.config_loader, master
    GlobalHydra.instance().clear()


def _plain(cfg):
    out = OmegaConf.to_container(cfg, resolve=False)
    out["hydra"]["runtime"].pop("cwd")   # the process's working folder: the same in both, not a job's
    return out


def test_compose_job_equals_hydra_composition(loader_and_master):
    loader, master = loader_and_master
    bases: dict = {}
    for job in JOBS + JOBS[:2]:   # the repeats come from the worker's earlier composition
        ours = compose_job(loader, master, job, bases)
        hydra_cfg = loader.load_sweep_config(master, list(job))
        assert _plain(ours) == _plain(hydra_cfg), job
        assert OmegaConf.to_yaml({k: ours[k] for k in ours if k != "hydra"}) == \
            OmegaConf.to_yaml({k: hydra_cfg[k] for k in hydra_cfg if k != "hydra"}), job
        assert OmegaConf.is_struct(ours) and not OmegaConf.is_readonly(ours.hydra)
    assert bases, "value-only jobs should reuse a composition"


def test_a_bad_value_fails_as_hydra_does(loader_and_master):
    loader, master = loader_and_master
    job = ["controller=mb1", "sim.output_rate=abc"]
    with pytest.raises(Exception) as hydra_exc:
        loader.load_sweep_config(master, job)
    with pytest.raises(type(hydra_exc.value)):
        compose_job(loader, master, job, {})
