"""The generated report (issue 5): a small real dataset (short runs of the run pipeline) ->
figures tested by their content (lines, data ranges, labels with units, captions), claims,
index.html / report.md / claims.json, and the command line."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hydra import compose, initialize_config_dir

import freeflyer
from freeflyer import report
from freeflyer.report import NotInDataset, claims, render_report
from pipelines import run as run_pipeline
from freeflyer.pipelines.schema import register

ROOT = Path(__file__).resolve().parents[1]
CONF = str(ROOT / "conf")
UNIT = re.compile(r"\(.+\)\s*$")   # every axis label ends with its unit in parentheses

# (label, overrides). All runs are recorded in one results folder (as a sweep's); runs are
# selected by their config values, never by where their files are.
RUNS = [
    ("scenario=pm_capture/controller=mb1/uncertainty.level=0.1",
     ["scenario=pm_capture", "controller=mb1", "uncertainty.level=0.1", "sim.t_final=15"]),
    ("scenario=pm_capture/controller=tj/uncertainty.level=0.1",
     ["scenario=pm_capture", "controller=tj", "uncertainty.level=0.1", "sim.t_final=15"]),
    ("misc/run_a", ["scenario=pm_capture", "controller=mb1", "uncertainty.level=0", "sim.t_final=15"]),
    # MB1 passes the singularity (nothing imposed): stopped at 5 s, past it, it is recorded missed
    ("scenario=pm_3d_singularity/controller=mb1", ["scenario=pm_3d_singularity", "controller=mb1", "sim.t_final=5"]),
    ("scenario=pm_3d_singularity/controller=mb2", ["scenario=pm_3d_singularity", "controller=mb2", "sim.t_final=9.5"]),
    ("scenario=uy_capture", ["scenario=uy_capture", "sim.t_final=10"]),
    # beyond the arm's reach: the run pipeline records it as failed (as in a sweep)
    ("scenario=uy_capture/scenario.target_offset=[20.0,0.0,0.0]",
     ["scenario=uy_capture", "sim.t_final=10", "scenario.target_offset=[20.0,0.0,0.0]"]),
]
TABLE1 = {"rows": [{"N": 2, "tj_us": 5.0, "mb1_us": 9.0}, {"N": 4, "tj_us": 8.0, "mb1_us": 30.0},
                   {"N": 8, "tj_us": 15.0, "mb1_us": 140.0}],   # input of the rendering, not a result
          "operations": [{"N": N, "family": "planar", "arms": 0, "table_tj_mul": 3 * N ** 2,
                          "table_tj_add": 3 * N ** 2 - 2 * N, "table_mb1_mul": 2 * N ** 3 + 7 * N ** 2,
                          "table_mb1_add": 2 * N ** 3 + 5 * N ** 2 - 4 * N, "law_tj_mul": 2 * N ** 2,
                          "law_tj_add": 2 * N ** 2, "law_mb1_mul": 2 * N ** 3 + 5 * N ** 2,
                          "law_mb1_add": 2 * N ** 3, "step_tj_mul": 10 * N ** 2, "step_tj_add": 10 * N ** 2,
                          "step_tj_other": 0, "step_mb1_mul": 4 * N ** 3, "step_mb1_add": 4 * N ** 3,
                          "step_mb1_other": 0} for N in (5, 9, 13)]}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    register()
    ids = {}
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        for label, overrides in RUNS:
            cfg = compose(config_name="run", overrides=overrides)
            ids[label] = run_pipeline.run_job(cfg, root, sweeping=True, overrides=overrides)["record"].stem
    (root / "table1.json").write_text(json.dumps(TABLE1))
    (root / "selfcheck.json").write_text("{not json")
    (root / "ids.json").write_text(json.dumps(ids))
    # a run that was interrupted between its samples and its run record
    (some,) = root.glob("samples/*/robot=uy_3dof/scenario=uy_capture/controller=rmrc/*.parquet")
    incomplete = some.parents[2] / "scenario=uy_deploy" / "controller=rmrc" / "0123456789ab.parquet"
    incomplete.parent.mkdir(parents=True)
    shutil.copy(some, incomplete)
    return root


@pytest.fixture(scope="module")
def ids(dataset):
    """label of RUNS -> run id"""
    return json.loads((dataset / "ids.json").read_text())


@pytest.fixture(scope="module")
def df(dataset):
    with pytest.warns(UserWarning, match="incomplete"):
        return freeflyer.load_results(dataset, on_error="skip")


@pytest.fixture(scope="module")
def extras(dataset):
    return report.load_extras(dataset)[0]


@pytest.fixture(scope="module")
def rendered(dataset, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return render_report(dataset, out, gif_frames=6), out


def _data_lines(ax):
    return [line for line in ax.get_lines() if not line.get_label().startswith("_")]


def _line(ax, label):
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)


def _run(df, **keys):
    return report.select_run(df, {k.replace("__", "."): v for k, v in keys.items()})


def _assert_units(fig):
    for ax in fig.axes:
        xlabel = ax.get_xlabel() or next((s.get_xlabel() for s in ax.get_shared_x_axes().get_siblings(ax)
                                          if s.get_xlabel()), "")   # stacked panels share the bottom's t axis
        for label in (xlabel, ax.get_ylabel()):
            assert UNIT.search(label), f"{fig.get_label()}: axis label {label!r} has no unit"


# ----------------------------------------------------------------------------- figures
def test_fig7_lines_are_the_runs_data(df):
    fig = report.fig_pm7_mb1_vs_tj(df)
    assert "P&M Fig. 7" in fig._suptitle.get_text()
    a, b, c = fig.axes
    _assert_units(fig)
    assert "mm" in a.get_ylabel() and "(N)" in b.get_ylabel() and "N m" in c.get_ylabel()
    assert [ln.get_label() for ln in _data_lines(a)] == ["MB1", "TJ", "capture start"]
    assert len(_data_lines(b)) == 4 and len(_data_lines(c)) == 4   # f_x, f_y / two joints, for each controller
    for ctrl, label in (("mb1", "MB1"), ("tj", "TJ")):
        run = _run(df, scenario__name="pm_capture", controller__name=ctrl, uncertainty__level=0.1)
        t, e_mm = _line(a, label)
        assert t[0] == 0.0 and t[-1] == pytest.approx(15.0)
        np.testing.assert_allclose(e_mm, run["ee_pos_err_arm1_ee"].to_numpy() * 1e3)
        t, fy = _line(b, f"{label}: f_y")
        np.testing.assert_allclose(fy, run["u_f_y"].to_numpy())
        assert np.abs(fy).max() <= 20.0 + 1e-9   # applied forces respect Table II-a's 20 N
        t, tau = _line(c, f"{label}: arm1_joint2")
        np.testing.assert_allclose(tau, run["u_arm1_joint2"].to_numpy())
        assert np.abs(tau).max() <= 5.0 + 1e-9   # Table II-b: 5 N m


def test_fig4a_arms_at_home_during_the_chase(df):
    fig = report.fig_pm4a_joint_angles(df)
    (ax,) = fig.axes
    assert "P&M Fig. 4(a)" in fig._suptitle.get_text()
    assert ax.get_ylabel() == "joint angle (deg)" and ax.get_xlabel() == "t (s)"
    robot = freeflyer.load_robot("pm_planar_3arm")
    assert [ln.get_label() for ln in _data_lines(ax)] == robot.joint_names + ["capture start"]
    run = _run(df, scenario__name="pm_capture", controller__name="mb1", uncertainty__level=0.1)
    t_cap = run.loc[run["phase"] == "capture", "t"].iloc[0]
    assert 11.0 < t_cap < 12.5   # the capture phase starts in the paper's 11 < t < 15 s window
    for name, home_deg in (("arm1_joint1", 45.0), ("arm1_joint2", 90.0), ("arm2_joint1", 135.0),
                           ("arm2_joint2", -90.0)):
        t, deg = _line(ax, name)
        chase = t < t_cap
        # P&M §IV.2: the arms stay at home during the chase (brake controller; 0.1 deg: 10 % model error)
        assert np.abs(deg[chase] - home_deg).max() < 0.1, name
        assert np.ptp(deg[~chase]) > 0.5, name   # and move during capture (1.5 s of it before t = 13 s)


def test_fig4b_snapshots_and_animation(df, tmp_path):
    fig = report.fig_pm4b_snapshots(df)
    assert "P&M Fig. 4(b)" in fig._suptitle.get_text()
    (ax,) = fig.axes
    _assert_units(fig)
    run = _run(df, scenario__name="pm_capture", controller__name="mb1", uncertainty__level=0.1)
    x, y = _line(ax, "target path")
    np.testing.assert_allclose(x, run["target_x"])
    np.testing.assert_allclose(y, run["target_y"])
    # links drawn to scale: every link of arm 1 of the first snapshot is 1.0 m (Table II-b: l + r)
    x, y = _line(ax, "t = 0.0 s")
    pts = np.stack([x, y], axis=1)
    np.testing.assert_allclose(np.linalg.norm(np.diff(pts, axis=0), axis=1), [1.0, 1.0], rtol=1e-9)
    gif = report.animate_pm4b(df, tmp_path / "a.gif", frames=5)
    from PIL import Image

    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 5


def test_fig2_attitude_error_through_the_singularity(df):
    fig = report.fig_pm2_singularity(df)
    assert "P&M Fig. 2" in fig._suptitle.get_text()
    a, b, c, d = fig.axes
    _assert_units(fig)
    assert a.get_ylabel() == "attitude error (deg)"
    assert [ln.get_label() for ln in _data_lines(a)] == ["MB1 (missed)", "MB2"]
    for ctrl, label in (("mb1", "MB1 (missed)"), ("mb2", "MB2")):
        t, deg = _line(a, label)
        run = _run(df, scenario__name="pm_3d_singularity", controller__name=ctrl)
        np.testing.assert_allclose(deg, np.maximum(np.degrees(run["sc_att_err"].to_numpy()), 1e-9))
        t, beta = _line(b, f"{label}: β actual")
        np.testing.assert_allclose(beta, np.degrees(run["beta"].to_numpy()))
        t, cond = _line(c, label)
        np.testing.assert_allclose(cond, run["S0_cond"].to_numpy())
    assert _line(a, "MB2")[0][-1] == pytest.approx(9.5)
    assert _line(a, "MB1 (missed)")[0][-1] == pytest.approx(5.0)   # MB1 ran past the singularity to its t_final
    t, ratio = _line(d, "MB1 (missed)")   # (d): MB1's peak command over its limit, before clipping
    np.testing.assert_allclose(ratio, np.maximum(_run(df, scenario__name="pm_3d_singularity",
                                                      controller__name="mb1")["u_cmd_peak_ratio"].to_numpy(), 1e-6))
    t, beta = _line(b, "β desired")
    assert beta[t < 4.7].max() < 90.0 < beta[t > 4.8].min()   # the slew crosses beta = 90 deg at 4.75 s


def test_uy_fig5_line_and_rates(df):
    fig = report.fig_uy5_capture(df)
    assert "U&Y Fig. 5" in fig._suptitle.get_text()
    assert len(fig.axes) == 6
    _assert_units(fig)
    b, c, d, e, f, a = fig.axes   # (a) is re-created in 3-D, so it comes last
    assert a.name == "3d" and a.get_zlabel() == "z (m)"
    run = _run(df, scenario__name="uy_capture")
    (line,) = [ln for ln in a.get_lines() if ln.get_label() == "end effector"]
    x, y, z = (np.asarray(v, float) for v in line.get_data_3d())
    np.testing.assert_allclose(x, run["ee_x"])
    np.testing.assert_allclose(z, run["ee_z"])
    (line,) = [ln for ln in a.get_lines() if ln.get_label() == "prescribed line"]
    xd, yd, zd = (np.asarray(v, float) for v in line.get_data_3d())
    assert np.sqrt((x - xd) ** 2 + (y - yd) ** 2 + (z - zd) ** 2).max() <= 1e-6   # U&Y B: on the line
    assert np.ptp(zd) > 0.01   # the line leaves the x-y plane, which a 2-D projection would hide
    t, speed = _line(b, "end effector")
    assert t[-1] == pytest.approx(10.0) and 0.0 < speed.max() < 1.0
    assert [ln.get_label() for ln in _data_lines(c)] == ["joint1", "joint2", "joint3"]
    assert c.get_ylabel() == "joint rate (deg/s)" and d.get_ylabel() == "base rotation (deg)"


def _with_more_seeds(df, factors=(1.5, 3.0, 7.0, 0.4)):
    """``df`` plus, for each recorded pm_capture run, copies as seeds 1, 2, ... with the EE error
    and the thrust scaled by ``factors``: several seeds a level, so the 95th percentile is not the
    median (the real runs are one seed a level)."""
    base = df[(df["scenario_name"] == "pm_capture") & (df["uncertainty_seed"] == 0)]
    extra = []
    for k, f in enumerate(factors, start=1):
        copy = base.copy()
        copy["run"] = copy["run"] + f"-seed{k}"
        copy["uncertainty_seed"] = k
        for col in ("ee_pos_err_arm1_ee", "u_f_x", "u_f_y"):
            copy[col] = copy[col] * f
        extra.append(copy)
    return pd.concat([df, *extra], ignore_index=True)


def test_monte_carlo_figure_and_table(df):
    many = _with_more_seeds(df)
    table = report.monte_carlo_table(many)
    mb1 = table[table["controller"] == "mb1"].sort_values("level")
    assert mb1["level"].tolist() == [0.0, 0.1] and mb1["ok"].tolist() == [5, 5]
    for level, row in zip(mb1["level"], mb1.itertuples()):
        peaks, efforts = [], []
        for seed in range(5):
            run = _run(many, scenario__name="pm_capture", controller__name="mb1", uncertainty__level=level,
                       uncertainty__seed=seed)
            peaks.append(run["ee_pos_err_arm1_ee"].max())
            efforts.append(np.trapezoid(np.hypot(run["u_f_x"], run["u_f_y"]).to_numpy(), run["t"].to_numpy()))
        assert row.peak_ee_err_median == pytest.approx(np.median(peaks))
        assert row.peak_ee_err_p95 == pytest.approx(np.percentile(peaks, 95))
        assert row.effort_median == pytest.approx(np.median(efforts))
        assert row.effort_p95 == pytest.approx(np.percentile(efforts, 95))
        assert row.peak_ee_err_p95 > 1.5 * row.peak_ee_err_median   # the data tells the two apart
    fig = report.fig_mc_uncertainty(many)
    a, b, c = fig.axes
    _assert_units(fig)
    x, y = _line(a, "MB1 median")
    np.testing.assert_allclose(x, [0.0, 10.0])
    np.testing.assert_allclose(y, mb1["peak_ee_err_median"].to_numpy() * 1e3)
    x, y = _line(a, "MB1 95th pct")
    np.testing.assert_allclose(y, mb1["peak_ee_err_p95"].to_numpy() * 1e3)
    assert len(_data_lines(a)) == 4   # median and 95th percentile of MB1 and TJ


def test_missing_figures_say_what_is_missing(df, extras):
    with pytest.raises(NotInDataset, match="planner.grasp_misalignment_deg"):
        report.fig_pm5_grasp_torque(df)
    with pytest.raises(NotInDataset, match="uy_deploy"):
        report.fig_uy3_deploy(df)
    with pytest.raises(NotInDataset, match="jstar_convergence.json"):
        report.fig_uy_jstar(df, extras)
    fig = report.fig_pm_table1_cost(df, extras)
    ax, axw = fig.axes
    assert "P&M Table I" in fig._suptitle.get_text() and "µs" in axw.get_ylabel()
    x, y = _line(ax, "MB1 law, planar")
    np.testing.assert_allclose(y, [r["law_mb1_mul"] for r in TABLE1["operations"]])
    x, y = _line(axw, "MB1")
    np.testing.assert_allclose(y, [9.0, 30.0, 140.0])


# ----------------------------------------------------------------------------- claims
def test_claims_are_measured_from_the_data(df, extras):
    cl = {c["id"]: c for c in claims(df, extras)}
    assert len(cl) == len(report.CLAIMS)
    for c in cl.values():
        assert set(c) == {"id", "paper", "claim", "paper_value", "measured", "holds", "note", "explanation"}
        assert c["paper"] in ("P&M", "U&Y") and "Rule:" in c["note"]
    # Fig. 7a needs >= 20 seeds: with one it is not judged, and says so
    assert cl["pm_fig7_ee_error_ratio"]["holds"] is None and "need 20" in cl["pm_fig7_ee_error_ratio"]["note"]
    # Fig. 7b is judged over >= 10 seeds: with one it is not judged either
    assert cl["pm_fig7_thrusters_same"]["holds"] is None and "need 10" in cl["pm_fig7_thrusters_same"]["note"]
    # change the data, the measurement follows (MB1 vs MB2 is not in this dataset: Fig. 7's thrusters,
    # with the one seed's runs standing for ten)
    ten = df[df["scenario_name"].eq("pm_capture") & df["uncertainty_level"].eq(0.1)]
    copies = [ten.assign(uncertainty_seed=k, run=ten["run"] + f"/{k}") for k in range(1, 10)]
    seeded = pd.concat([df, *copies], ignore_index=True)
    th = {c["id"]: c for c in claims(seeded, extras)}["pm_fig7_thrusters_same"]
    assert th["holds"] is not None and th["measured"]["seeds"] == 10
    doctored = seeded.copy()
    tj = doctored["controller_name"].eq("tj") & doctored["uncertainty_level"].eq(0.1)
    doctored.loc[tj, "u_f_x"] *= 3.0
    again = {c["id"]: c for c in claims(doctored, extras)}["pm_fig7_thrusters_same"]
    assert again["measured"]["peak_ratio_median"] != pytest.approx(th["measured"]["peak_ratio_median"])
    assert again["holds"] is False
    # P&M Fig. 2 judged by running the model with nothing imposed: MB1 passes the singularity (it does
    # not fail computationally), so the claim does not hold, and says so; U&Y B reproduced
    assert cl["pm_fig2_singularity"]["holds"] is False and "passes β = 90°" in cl["pm_fig2_singularity"]["explanation"]
    assert cl["uy_b_line_tracking"]["measured"]["max_line_error_m"] <= 1e-6
    # runs not in this dataset: no verdict, and the note says what is missing
    for cid in ("pm_fig5_symmetric_grasp", "uy_a1_momentum_conserved", "uy_jstar_fixed_base_limit"):
        assert cl[cid]["holds"] is None and cl[cid]["measured"] is None
        assert "Not in this dataset" in cl[cid]["note"]
    assert "grasp_misalignment_deg=5.0" in cl["pm_fig5_symmetric_grasp"]["note"]
    t1 = cl["pm_table1_cost_growth"]
    assert t1["holds"] is True and t1["measured"]["planar_step_mb1_over_tj"] == pytest.approx([0.4 * N for N in (5, 9, 13)])


# ----------------------------------------------------------------------------- rendering
def test_render_writes_the_report(rendered, dataset):
    res, out = rendered
    assert set(res.figures) == {"pm_fig2", "pm_fig4a", "pm_fig4b", "pm_fig7", "pm_fig7_seeds", "pm_table1", "mc_uncertainty",
                                "uy_fig5"}
    for fig_id in res.figures:
        assert (out / "figures" / f"{fig_id}.png").stat().st_size > 1000
        assert (out / "figures" / f"{fig_id}.svg").read_text().lstrip().startswith("<?xml")
    assert (out / "figures" / "pm_fig4b.gif").read_bytes()[:6] == b"GIF89a"
    html = (out / "index.html").read_text()
    md = (out / "report.md").read_text()
    for fig_id in res.figures:
        assert f"id='{fig_id}'" in html and f"figures/{fig_id}.png" in md
    assert html.count("data:image/png;base64,") == len(res.figures) + len(res.sweep_figures)   # self-contained
    for fig_id in ("pm_fig5", "pm_fig6", "uy_fig3", "uy_fig4", "uy_fig6", "uy_fig7", "uy_jstar"):
        assert fig_id in res.missing
        assert re.search(rf"{fig_id}.{{0,80}}not in this dataset", html)
        assert f"**{fig_id}**" in md
    assert "selfcheck.json: unusable" in html and "jstar_convergence.json: not in this dataset" in html
    parsed = json.loads((out / "claims.json").read_text())
    assert [c["id"] for c in parsed] == [c.id for c in report.CLAIMS]
    assert parsed == res.claims
    # no temporary files left behind (every file written to a temp name, then renamed)
    assert not [p for p in out.rglob("*") if p.name.startswith(".") or p.suffix == ".tmp"]


def test_runs_and_provenance_listed(rendered, ids):
    res, out = rendered
    html = (out / "index.html").read_text()
    md = (out / "report.md").read_text()
    status = {r["run"]: r["status"] for r in res.runs}
    assert status[ids["scenario=uy_capture/scenario.target_offset=[20.0,0.0,0.0]"]] == "failed"
    assert status["0123456789ab"] == "incomplete"
    assert status[ids["scenario=pm_3d_singularity/controller=mb1"]] == "missed"   # stopped at 5 s, before t_f
    assert sum(s == "ok" for s in status.values()) == 5
    for text in (html, md):
        assert "beyond the arm&#x27;s reach" in text or "beyond the arm's reach" in text   # the failure's message
        assert "scenario=uy_deploy" in text and "incomplete" in text
        assert "git" in text and "numpy" in text
    commit = next(r["git_commit"] for r in res.runs if r["status"] == "ok")
    assert commit in html
    cfgs = sorted(p.name for p in (out / "configs").glob("*.yaml"))
    assert len(cfgs) == 7 and f"{ids['misc/run_a']}.yaml" in cfgs
    assert "controller:" in (out / "configs" / f"{ids['misc/run_a']}.yaml").read_text()
    assert html.count("<details>") == len(res.runs)


# ----------------------------------------------------------------------------- command line
def test_cli_partial_dataset_and_missing_dir(dataset, tmp_path):
    partial = tmp_path / "partial"
    for tree in ("runs", "samples/*"):
        for src in dataset.glob(f"{tree}/robot=pm_spatial_2arm/scenario=pm_3d_singularity"):
            rel = src.relative_to(dataset)
            shutil.copytree(src, partial / rel)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "pipelines.report", f"hydra.run.dir={tmp_path / 'hydra'}"]
    proc = subprocess.run(cmd + [f"results={partial}", f"out={out}", "gif_frames=2"], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    cl = {c["id"]: c for c in json.loads((out / "claims.json").read_text())}
    assert cl["pm_fig2_singularity"]["holds"] is False   # MB1 passes the singularity (nothing imposed)
    assert cl["pm_fig7_ee_error_ratio"]["holds"] is None
    html = (out / "index.html").read_text()
    assert "id='pm_fig2'" in html and "pm_fig7" in html and "not in this dataset" in html
    assert not (out / "figures" / "pm_fig4b.gif").exists()
    proc = subprocess.run(cmd + [f"results={tmp_path / 'nope'}", f"out={out}"], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode != 0
    assert proc.stderr.strip().count("\n") == 0 and "not a results directory" in proc.stderr
