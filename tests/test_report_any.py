"""The report of any results folder (issue 16): a small sweep written through the run-record
writer (configs composed by Hydra as in a sweep, samples made here so the folder takes well
under a second) -> summary counts, swept parameters, metric and time-series figures, the page's
contents/viewport/anchors; a damaged or empty folder is a one-line error per problem."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import freeflyer
from freeflyer.report import CLAIMS, FIGURES, render_report
from freeflyer.report.sweep import analyse_sweep, fig_metric, swept_parameters
from freeflyer.results import records
from freeflyer.pipelines.schema import register

ROOT = Path(__file__).resolve().parents[1]
CONF = str(ROOT / "conf")
CONTROLLERS, LEVELS, SEEDS = ("mb1", "tj"), (0.0, 0.1), (0, 1, 2)
MISSED = ("tj", 0.1, 2)   # this run is recorded "missed", with a message


def _samples(controller: str, level: float, seed: int) -> pd.DataFrame:
    """Samples with the columns of a planar capture run (README "Results schema"): an error that
    grows with the level and the seed (TJ ten times MB1's), thrust, torques, attitude."""
    t = np.linspace(0.0, 2.0, 41)
    scale = (10.0 if controller == "tj" else 1.0) * (1e-5 + level * (1 + seed) * 1e-3)
    bump = np.sin(np.pi * t / 2.0) ** 2
    return pd.DataFrame({"t": t, "phase": ["chase"] * len(t), "ee_pos_err_arm1_ee": scale * bump,
                         "ee_pos_err_arm2_ee": 0.5 * scale * bump, "u_f_x": 3.0 * bump, "u_f_y": 4.0 * bump,
                         "u_n_z": -(1.0 + seed) * bump, "u_arm1_joint1": 0.2 * bump, "u_arm1_joint2": -0.7 * bump,
                         "u_arm2_joint1": 0.1 * bump, "u_arm2_joint2": 0.0 * t, "u_antenna_joint": 0.0 * t,
                         "sc_att_err": 1e-3 * bump})


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    """2 controllers x 2 levels x 3 seeds; planner.decel_ratio=0.5 in every run (a constant that is
    not the default: not swept, and the papers' nominal runs are not there)."""
    root = tmp_path_factory.mktemp("sweep")
    register()
    base = {}
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        for c in CONTROLLERS:   # one composition per controller; level and seed set as an override would
            base[c] = OmegaConf.to_container(compose(config_name="run", overrides=[
                "scenario=pm_capture", f"controller={c}", "planner.decel_ratio=0.5", "sim.t_final=2"]), resolve=True)
    for c in CONTROLLERS:
        for level in LEVELS:
            for seed in SEEDS:
                cfg = {**base[c], "uncertainty": {**base[c]["uncertainty"], "level": level, "seed": seed}}
                overrides = ["scenario=pm_capture", f"controller={c}", f"uncertainty.level={level}",
                             f"uncertainty.seed={seed}", "planner.decel_ratio=0.5", "sim.t_final=2"]
                missed = (c, level, seed) == MISSED
                info = {"status": "missed" if missed else "ok",
                        "message": "arm1_ee 0.142 m from its grasp point at the end" if missed else ""}
                records.write_run(root, cfg, _samples(c, level, seed), info, overrides=overrides)
    return root


@pytest.fixture(scope="module")
def rendered(sweep_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return render_report(sweep_dir, out, gif_frames=2, formats=("png",)), out


def test_swept_parameters_detected(sweep_dir):
    table = freeflyer.load_run_table(sweep_dir)
    axes, replications, follows = swept_parameters(table)
    assert axes == ["controller_name", "uncertainty_level"]
    assert replications == ["uncertainty_seed"]
    # each controller's own gains (mb1 and tj differ in these groups): they follow it, not an axis
    gains = [c for c in follows if c.startswith("controller_kp_")]
    assert gains and all(follows[c] == ("controller_name",) for c in gains), follows
    for constant in ("sim_t_final", "planner_decel_ratio"):   # the same in every run: not swept
        assert constant not in axes and constant not in follows
    # a constant column stays constant when only one controller is left; seeds alone are no axis
    one = table[table["controller_name"] == "mb1"]
    assert swept_parameters(one)[0] == ["uncertainty_level"]


def test_groups_statistics_and_representatives(sweep_dir):
    table = freeflyer.load_run_table(sweep_dir)
    sweep = analyse_sweep(table)
    assert len(sweep.groups) == len(CONTROLLERS) * len(LEVELS)
    for _, g in sweep.groups.iterrows():
        runs = table[(table["controller_name"] == g["controller_name"]) &
                     np.isclose(table["uncertainty_level"], g["uncertainty_level"])]
        ok = runs[runs["status"] == "ok"]
        assert g["runs"] == len(runs) and g["ok"] == len(ok)
        assert g["peak_ee_err_median"] == pytest.approx(np.median(ok["peak_ee_err"]))
        assert g["peak_ee_err_q1"] == pytest.approx(np.percentile(ok["peak_ee_err"], 25))
        assert g["peak_ee_err_max"] == pytest.approx(ok["peak_ee_err"].max())
        rep = table.set_index("run").loc[g["representative"]]
        assert rep["status"] == "ok"   # an ok run preferred over the missed one
        ranks = np.sort(ok["peak_ee_err"].to_numpy())
        assert rep["peak_ee_err"] == ranks[(len(ranks) - 1) // 2]   # the median run (lower middle)
    # the metric figure draws those medians: one line per controller over the levels
    fig = fig_metric(sweep, "peak_ee_err", "m", "peak error")
    (ax,) = [a for a in fig.axes if a.get_visible()]
    lines = {ln.get_label(): ln for ln in ax.get_lines() if not ln.get_label().startswith("_")}
    assert set(lines) == set(CONTROLLERS)
    for c, line in lines.items():
        want = sweep.groups[sweep.groups["controller_name"] == c]["peak_ee_err_median"].to_numpy()
        assert np.asarray(line.get_ydata(), float) == pytest.approx(want)
    assert ax.get_yscale() == "log"   # min 1e-5 (MB1 exact), max 3.1e-3 (TJ, 10 %, seed 2)


def test_report_figures_per_controller(rendered):
    res, out = rendered
    assert "sweep_peak_ee_err" in res.sweep_figures and "sweep_thrust_impulse" in res.sweep_figures
    for c in CONTROLLERS:
        assert f"sweep_runs_controller_name_{c}" in res.sweep_figures
    for fid in res.sweep_figures:
        assert (out / "figures" / f"{fid}.png").stat().st_size > 5000


def test_summary_counts_match_the_run_table(rendered, sweep_dir):
    res, out = rendered
    table = freeflyer.load_run_table(sweep_dir)
    page = (out / "index.html").read_text()
    for status, n in table["status"].value_counts().items():
        assert re.search(rf"<tr><td>{status}</td><td>{n}</td>", page), status
    assert "arm1_ee 0.142 m from its grasp point" in page   # the missed run's message, grouped
    assert (table["status"] == "missed").sum() == 1


def test_page_has_contents_viewport_scrolling_and_claim_anchors(rendered):
    res, out = rendered
    page = (out / "index.html").read_text()
    assert "<meta name='viewport' content='width=device-width, initial-scale=1'>" in page
    assert "<nav class='toc'>" in page
    for anchor in re.findall(r"<li><a href='#([^']+)'>", page.split("</nav>")[0]):
        assert f"id='{anchor}'" in page, anchor   # every entry of the contents leads somewhere
    for c in CLAIMS:
        assert f"id='claim-{c.id}'" in page
    assert "<div class='scroll'><table" in page and ".scroll{overflow-x:auto" in page
    assert "<table" not in re.sub(r"<div class='scroll'><table.*?</table></div>", "", page, flags=re.S)


def test_every_claim_links_to_a_figure():
    shown = {cid for spec in FIGURES for cid in spec.shows}
    ids = {c.id for c in CLAIMS}
    assert shown <= ids   # no link to a claim that does not exist
    assert ids <= shown   # every claim has its figure


def _report(args, tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "pipelines.report", *args], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300, env=env)


def test_empty_or_damaged_folder_is_one_line_per_problem(sweep_dir, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    proc = _report([f"results={empty}", f"out={tmp_path / 'o1'}"], tmp_path)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "no run records" in proc.stderr
    assert not (tmp_path / "o1").exists()

    damaged = tmp_path / "damaged"
    shutil.copytree(sweep_dir, damaged)
    (record,) = [p for p in sorted((damaged / "runs").rglob("*.parquet"))][:1]
    record.write_bytes(record.read_bytes()[:100])   # a truncated run record
    proc = _report([f"results={damaged}", f"out={tmp_path / 'o2'}"], tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and record.name in proc.stderr and "corrupt run record" in proc.stderr
    assert not (tmp_path / "o2").exists()


@pytest.mark.slow
def test_readme_report_of_your_sweep_runs_verbatim(tmp_path):
    """The README's "Report of your sweep" block, run as written (a real 8-run sweep, 0.5 s each)."""
    text = (ROOT / "README.md").read_text()
    m = re.search(r"<!-- test: report-sweep -->\s*```bash\n(.*?)```", text, re.S)
    assert m, "README has no block marked test: report-sweep"
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "PYTHONPATH": str(ROOT)}
    proc = subprocess.run(["bash", "-e", "-c", m.group(1)], cwd=tmp_path, capture_output=True, text=True,
                          timeout=900, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    table = freeflyer.load_run_table(tmp_path / "my_sweep")
    assert len(table) == 8
    page = (tmp_path / "my_report" / "index.html").read_text()
    for c in CONTROLLERS:
        assert f"id='sweep_runs_controller_name_{c}'" in page
    assert "id='sweep_peak_ee_err'" in page
