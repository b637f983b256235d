"""Main job: ``python -m pipelines.paper`` -- both papers' simulations, the uncertainty study,
Table I, the J* limit and the dynamics self-check, then the report, into ``reports/paper/``."""
from __future__ import annotations

import os
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path

import hydra
import yaml
from omegaconf import DictConfig
from freeflyer.pipelines import CONF_DIR
from freeflyer.pipelines.app_schemas import register_app_schemas

register_app_schemas()

SELF_CHECK_LIMITS = {  # what "passes" means, with the reason
    "H_asymmetry": 1e-12,       # round-off of a sum of J^T m J terms
    "eom_residual": 1e-10,      # Cholesky solve of an 8-9 DOF system
    "J_star_route_gap": 1e-9,   # two independent expressions of J*
    "momentum_drift": 1e-9,     # DOP853 at rtol 1e-12 over 15 s
    "energy_drift": 1e-9,       # same
}


def study_runs(study_file: Path, n_seeds: int) -> list[list[str]]:
    """The Monte-Carlo sweep of ``conf/experiment/uncertainty_study.yaml`` (its sweeper params),
    with the seed range cut to ``n_seeds``."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    params = yaml.safe_load(study_file.read_text())["hydra"]["sweeper"]["params"]
    parser = OverridesParser.create()
    axes = []
    for key, value in params.items():
        (ov,) = parser.parse_overrides([f"{key}={value}"])
        values = list(ov.sweep_string_iterator()) if ov.is_sweep_override() else [str(value)]
        if key == "uncertainty.seed":
            values = values[:n_seeds]
        axes.append([f"{key}={v}" for v in values])
    runs = [["scenario=pm_capture"]]
    for axis in axes:
        runs = [r + [a] for r in runs for a in axis]
    return runs


def _job(overrides: list[str], runs_dir: str) -> tuple[str, str, float]:
    """One run in a worker process (compose, run, record under ``runs_dir``; skipped when
    complete); returns (record, status, seconds)."""
    from hydra import compose, initialize_config_dir

    from freeflyer.pipelines.run import run_job
    from freeflyer.pipelines.schema import register
    from freeflyer.pipelines.watchdog import watch_parent

    watch_parent()  # the worker ends when the main job is killed (already running since _worker_start)
    register()
    t0 = time.perf_counter()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="run", overrides=overrides)
    info = run_job(cfg, Path(runs_dir), sweeping=True, overrides=overrides)
    status = "skipped" if info.get("skipped") else info["status"]
    return str(info["record"]), status, time.perf_counter() - t0


def resolve_study(study: str) -> Path:
    """The study file: a name in ``conf/experiment`` (the installed config tree) or a YAML path
    (relative to the current folder)."""
    named = Path(CONF_DIR) / "experiment" / f"{study}.yaml"
    path = named if named.is_file() else Path(study).expanduser()
    if not path.is_file():
        options = sorted(p.stem for p in (Path(CONF_DIR) / "experiment").glob("*.yaml"))
        raise ValueError(f"study={study}: no such study file (give a YAML path or one of {', '.join(options)})")
    try:
        params = yaml.safe_load(path.read_text())["hydra"]["sweeper"]["params"]
    except (yaml.YAMLError, TypeError, KeyError) as exc:
        raise ValueError(f"study={study}: {path} has no hydra.sweeper.params mapping ({type(exc).__name__})") from None
    if not isinstance(params, dict) or not params:
        raise ValueError(f"study={study}: {path} has no hydra.sweeper.params mapping")
    return path


def check_settings(cfg: DictConfig) -> Path:
    """One-line ValueError naming the key for a bad main-job setting; returns the study file.
    Runs before anything is written or compiled."""
    from freeflyer.model.robot import builtin_robot_names, parse_robot_file
    from freeflyer.pipelines.robots import is_robot_path

    known = builtin_robot_names()
    robots = cfg.robots
    if not isinstance(robots, Sequence) or isinstance(robots, str) or not len(robots):
        raise ValueError(f"robots: a list of robot names ({', '.join(known)}) or robot YAML/URDF files")
    for name in robots:
        if name in known:
            continue
        if not is_robot_path(str(name)):
            raise ValueError(f"robots: unknown robot {name!r} (built-ins: {', '.join(known)}; or a robot YAML/URDF file)")
        parse_robot_file(str(name))   # a one-line ValueError naming the file when it is not a robot
    for key, least in (("workers", 1), ("study_seeds", 0), ("fig7_seeds", 0), ("claim_seeds", 0), ("seed", 0)):
        value = cfg[key]
        if key == "workers" and value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            raise ValueError(f"{key}: must be an integer >= {least}{' or null (one per core)' if key == 'workers' else ''} "
                             f"(got {value!r})")
    arms = cfg.table1_arms
    if not isinstance(arms, Sequence) or isinstance(arms, str) or not len(arms) or \
            not all(isinstance(a, int) and not isinstance(a, bool) and a >= 1 for a in arms):
        raise ValueError(f"table1_arms: a list of arm counts >= 1 (got {arms!r})")
    spatial = cfg.table1_spatial_arms
    if not isinstance(spatial, Sequence) or isinstance(spatial, str) or not len(spatial) or \
            not all(isinstance(a, int) and not isinstance(a, bool) and a >= 1 for a in spatial):
        raise ValueError(f"table1_spatial_arms: a list of arm counts >= 1 (got {list(spatial)!r})")
    if isinstance(cfg.study, bool) or not str(cfg.study).strip():
        raise ValueError(f"study: a study name or YAML file (got {cfg.study!r})")
    for key in ("out_dir", "runs_dir"):
        blocker = next((p for p in [Path(str(cfg[key])), *Path(str(cfg[key])).parents] if p.exists()), None)
        if blocker is not None and not blocker.is_dir():
            raise ValueError(f"{key}={cfg[key]}: {blocker} is a file, not a folder")
    return resolve_study(str(cfg.study))


def check_config(cfg: DictConfig, *, choices=None, sweeping: bool = False) -> None:
    """The command's checks before Hydra runs (:func:`freeflyer.cli.check_command`)."""
    check_settings(cfg)


def _worker_start() -> None:
    """Initializer of the main job's workers: the watchdog from the start (a worker orphaned
    before its first task stops too), and Ctrl-C left to the main process, which stops them."""
    import signal

    from freeflyer.pipelines.watchdog import watch_parent

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    watch_parent(kernel_signal=True)  # the pool spawns its workers from this main thread


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel the queued runs and kill the running ones at once (Ctrl-C): a run is recorded
    atomically when it ends, so a killed run leaves nothing and the next start reruns it."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        try:
            proc.kill()
        except (OSError, AttributeError):
            pass
    for proc in processes:
        proc.join(timeout=1.0)


def run_all(jobs: list[list[str]], runs_dir: Path, workers: int) -> dict[str, int]:
    counts: dict[str, int] = {}
    t0 = time.perf_counter()
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"), initializer=_worker_start)
    try:
        futures = [pool.submit(_job, o, str(runs_dir)) for o in jobs]
        for k, fut in enumerate(as_completed(futures), 1):
            _, status, _ = fut.result()
            counts[status] = counts.get(status, 0) + 1
            elapsed = time.perf_counter() - t0
            eta = elapsed / k * (len(jobs) - k)
            bar = "#" * int(30 * k / len(jobs))
            print(f"\r[{bar:30s}] {k}/{len(jobs)} runs, {elapsed:.0f} s elapsed, ETA {eta:.0f} s",
                  end="", file=sys.stderr, flush=True)
    except BaseException:  # Ctrl-C (KeyboardInterrupt) or a failure: stop the workers now, not after the queue
        _stop_pool(pool)
        print(file=sys.stderr)
        raise
    pool.shutdown(wait=True)
    print(file=sys.stderr)
    return counts


def _stamp(out_dir: Path, runs_dir: Path, command: str, generated: str = "") -> None:
    """``out_dir/STAMP``: the commit and the command line (with its overrides) of this report."""
    from hydra.core.hydra_config import HydraConfig

    from freeflyer.report.stamp import stamp_report

    stamp_report(out_dir, runs_dir, " ".join(["freeflyer", command, *HydraConfig.get().overrides.task]), generated)


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="paper")
def main(cfg: DictConfig) -> None:
    from freeflyer.cli import one_line_errors

    with one_line_errors():  # an unwritable folder, a full disk, a bad file: one line and its exit status
        _main(cfg)


def _main(cfg: DictConfig) -> None:
    import freeflyer
    from freeflyer.control.costs import controller_cost_table, operation_count_table
    from freeflyer.control.free_floating import jstar_fixed_base_gap
    from freeflyer.results.writer import write_json_atomic
    from freeflyer.model.selfcheck import dynamics_self_check

    t_start = time.perf_counter()
    try:
        study_file = check_settings(cfg)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    from freeflyer.results.dataset import DatasetError, find_runs

    out_dir, runs_dir = Path(cfg.out_dir), Path(cfg.runs_dir)
    runs_dir.mkdir(parents=True, exist_ok=True)
    try:
        find_runs(runs_dir)   # refuses a runs folder of the layout before issue 9, saying how to convert it
    except DatasetError as exc:
        raise SystemExit(f"error: runs_dir: {exc}") from None
    workers = cfg.workers or os.cpu_count() or 1

    for name in cfg.robots:  # build (and cache) the compiled models once, before the workers start
        print(freeflyer.load_robot(name).summary())
    checks = {name: dynamics_self_check(freeflyer.load_robot(name), seed=cfg.seed) for name in cfg.robots}
    failed_checks = [f"{n}.{k}" for n, c in checks.items() for k, lim in SELF_CHECK_LIMITS.items() if c[k] > lim]
    for name, check in checks.items():
        print(f"  self-check {name}: " + ", ".join(f"{k} {v:.1e}" for k, v in check.items()))
    write_json_atomic(runs_dir / "selfcheck.json", {"checks": checks, "limits": SELF_CHECK_LIMITS, "failed": failed_checks})

    jobs = [list(o) for o in cfg.runs] + study_runs(study_file, int(cfg.study_seeds))
    # Fig. 7a's ratio over seeds: MB1 and TJ at 10 % for the seeds the study does not run
    jobs += [["scenario=pm_capture", f"controller={c}", "uncertainty.level=0.1", f"uncertainty.seed={k}"]
             for c in ("mb1", "tj") for k in range(int(cfg.study_seeds), int(cfg.fig7_seeds))]
    # Fig. 5 (5 deg misaligned grasp), Fig. 6 (a2 = a1) and the spatial capture at 10 % over seeds: the
    # claims judge the distribution, not one draw (the symmetric / a2 = 0.2 a1 runs are the study's)
    pm10 = ["uncertainty.level=0.1"]
    for k in range(int(cfg.claim_seeds)):
        jobs += [["scenario=pm_capture", "controller=mb1", *pm10, f"uncertainty.seed={k}", "planner.grasp_misalignment_deg=5"],
                 ["scenario=pm_capture", "controller=mb1", *pm10, f"uncertainty.seed={k}", "planner.decel_ratio=1.0"],
                 *[["scenario=pm_spatial_capture", f"controller={c}", *pm10, f"uncertainty.seed={k}"] for c in ("mb1", "tj")]]
    # the figures' runs are also study runs (MB1/TJ/MB2 at 10 %, seed 0): run each once
    jobs = [list(o) for o in dict.fromkeys(tuple(sorted(o)) for o in jobs)]
    counts = run_all(jobs, runs_dir, workers)
    print(f"runs: {sum(counts.values())} ({', '.join(f'{k} {v}' for k, v in sorted(counts.items()))})")

    uy = freeflyer.load_robot("uy_3dof")
    scales = [1.0, 10.0, 100.0, 1000.0]
    write_json_atomic(runs_dir / "jstar_convergence.json",
                {"robot": "uy_3dof", "scales": scales,
                 "gaps": jstar_fixed_base_gap(uy, uy.home_configuration(), "hand", scales)})
    write_json_atomic(runs_dir / "table1.json", {  # operation counts (Table I's measure) and wall time (secondary)
        "rows": controller_cost_table(tuple(cfg.table1_arms)),
        "operations": operation_count_table(tuple(cfg.table1_arms), tuple(cfg.table1_spatial_arms))})

    try:
        from freeflyer.report import render_report
    except ImportError:
        print("report: freeflyer.report is not available", file=sys.stderr)
    else:
        rendered = render_report(runs_dir, out_dir)
        _stamp(out_dir, runs_dir, "paper", rendered.generated)
        print(f"report: {out_dir / 'index.html'}")
    print(f"main job done in {time.perf_counter() - t_start:.0f} s")
    if failed_checks:
        raise SystemExit(f"dynamics self-check failed: {', '.join(failed_checks)}")


if __name__ == "__main__":  # python -m pipelines.paper: the same checks as `freeflyer paper`
    from freeflyer.cli import main as cli_main

    cli_main(["paper", *sys.argv[1:]])
