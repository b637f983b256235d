"""Time limits through the packed Submitit launcher (issue 19; issue 22's "every run of a packed
element that times out is recorded timeout"): Submitit's local executor sends its real USR2
checkpoint signal before the limit, requeues the element once, and at the last signal the run in
progress is left without a record and recorded ``timeout`` by the sweeper with the rest of the
chunk -- replacing an older ``error`` record, never kept as complete. (No requeue here, to keep
the test near 20 s: ``max_num_timeout=0`` makes the first signal the last.)"""
import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from freeflyer.results import records
from freeflyer.results.dataset import load_run_table

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))
from run_config import compose_run  # noqa: E402


@pytest.mark.skipif(os.environ.get("FREEFLYER_SKIP_SUBMITIT") == "1", reason="explicitly disabled")
def test_time_limit_of_a_packed_element_records_timeout(tmp_path):
    # one element of 3 runs: a short one, one far longer than the limit, a short one whose record
    # says `error` (an earlier element crashed on it): the limit must end it `timeout`, not keep `error`
    base = ["scenario=pm_capture", "controller=mb1"]
    stale_cfg = compose_run(base + ["sim.t_final=0.4"])
    stale = records.write_failure(tmp_path, base + ["sim.t_final=0.4"], "error", "earlier element crashed", stale_cfg)
    cmd = [sys.executable, "-m", "pipelines.run", "-m", "hydra/launcher=submitit_local_small", *base,
           "sim.t_final=0.3,5000,0.4", "hydra.launcher.runs_per_job=3", "hydra.launcher.timeout_min=0.25",
           "hydra.launcher.max_num_timeout=0", f"hydra.sweep.dir={tmp_path}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=180)
    assert proc.returncode == 1, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert "submitted 3 runs as 1 array element (3 runs each)" in proc.stderr
    (line,) = [ln for ln in proc.stdout.splitlines() if ln.startswith("sweep: ")]
    table = load_run_table(tmp_path).set_index("sim_t_final")
    assert table.loc[5000.0, "status"] == "timeout" and "time limit" in table.loc[5000.0, "message"]
    assert table.loc[0.4, "status"] == "timeout"          # the newer outcome replaced the stale error
    assert stale.exists() and records.read_record(stale)["status"] == "timeout"
    # every run of the element that did not finish is timeout, none error (an ok run stays ok)
    assert set(table.status) <= {"ok", "missed", "timeout"} and "0 error" in line   # missed: shorter than t_f
    assert f"{(table.status == 'timeout').sum()} timeout" in line
    # the element's logs name its runs; the last signal (no requeue left) was Submitit's
    submitit_logs = "".join(p.read_text(errors="replace") for p in tmp_path.glob(".submitit/*/*.log*"))
    assert "[freeflyer] run 1/3" in submitit_logs and "Job not requeued because: timed-out too many times" in submitit_logs
    for row in table.itertuples():
        if row.status in ("ok", "missed"):      # its own log, naming it; the element's .err linked beside it
            assert Path(row.log_path).exists() and "sim.t_final=0.3" in Path(row.log_path).read_text()
            assert row.element_log.endswith("_log.err") and Path(row.element_log).exists()
        else:
            assert row.log_path.endswith("_log.err")    # where the element's traceback is
    assert not (tmp_path / ".submitit" / "array.json").exists()    # the launcher's claim is released


def test_signal_delay_follows_the_time_limit():
    from hydra_plugins.freeflyer_sweeper.launcher import derived_signal_delay_s

    for minutes in (0.1, 1, 5, 20, 600):
        delay = derived_signal_delay_s(minutes)
        assert 2 <= delay <= 120 and delay <= max(2, 0.1 * 60 * minutes) + 0.5
    assert derived_signal_delay_s(1) < 60 * 0.5       # a 1-minute limit leaves most of the minute to work


def test_second_launcher_for_the_same_folder_is_refused_in_one_line(tmp_path, capsys):
    from hydra_plugins.freeflyer_sweeper.launcher import MARKER, PackedLocalLauncher

    marker = tmp_path / ".submitit" / MARKER
    marker.parent.mkdir(parents=True)
    marker.write_text(json.dumps({"job_id": "4242", "pid": os.getpid(), "host": socket.gethostname()}))
    launcher = PackedLocalLauncher(submitit_folder=str(tmp_path / ".submitit" / "%j"))
    with pytest.raises(SystemExit) as exc:
        launcher._claim(tmp_path)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and "4242" in err
    marker.write_text(json.dumps({"job_id": "4242", "pid": 2 ** 22 + 7, "host": socket.gethostname()}))
    assert launcher._claim(tmp_path) == marker     # that launcher is gone: the folder is free


def test_a_requeue_moves_the_run_in_progress_to_the_end_of_its_element():
    # a run longer than the limit restarts at each requeue; first in the chunk, it would keep the
    # element's other runs from ever starting (seen on slurm-wlm 22.05 with sim.t_final=3,5000,4)
    from hydra_plugins.freeflyer_sweeper.launcher import PackedLocalLauncher

    launcher = PackedLocalLauncher(submitit_folder="unused")
    chunk = [(["sim.t_final=3"], "k", 0, "a"), (["sim.t_final=5000"], "k", 1, "b"), (["sim.t_final=4"], "k", 2, "c")]
    launcher._in_progress = 1
    again = launcher.checkpoint(chunk, {})
    assert [c[2] for c in again.args[0]] == [0, 2, 1] and again.args[1] == {}
    launcher._in_progress = 2                      # already last: unchanged
    assert launcher.checkpoint(chunk, {}).args[0] == chunk


def test_last_time_limit_says_which_run_was_in_progress_and_which_had_not_started(tmp_path):
    from types import SimpleNamespace

    from freeflyer.pipelines.sweep import TIME_LIMIT_IN_PROGRESS, _timeout_like
    from hydra_plugins.freeflyer_sweeper.launcher import PackedLocalLauncher, _time_limit_file

    stdout = tmp_path / "7_0_log.out"
    _time_limit_file(stdout).write_text(json.dumps({"in_progress": 4, "not_started": [5]}))
    job = SimpleNamespace(paths=SimpleNamespace(stdout=stdout))
    chunk = [([], "k", 3, "a"), ([], "k", 4, "b"), ([], "k", 5, "c")]
    cause = RuntimeError("Job not requeued because: timed-out too many times.")
    done, running, waiting = PackedLocalLauncher._unfinished(job, chunk, cause)
    assert done is cause                          # its record exists: the sweeper keeps it
    assert _timeout_like(running) and _timeout_like(waiting)
    assert f"reached the time limit: {running}".startswith(TIME_LIMIT_IN_PROGRESS)
    assert str(waiting).startswith("not started") and "#4" in str(waiting)


def test_the_sweeper_launches_runs_that_hit_a_time_limit_last(tmp_path):
    from types import SimpleNamespace

    from freeflyer.pipelines.sweep import TIME_LIMIT_IN_PROGRESS, in_progress_at_time_limit

    cfg = compose_run(["sim.t_final=1"])
    hit = records.write_failure(tmp_path, ["a=1"], "timeout", f"{TIME_LIMIT_IN_PROGRESS} (Submitit)", cfg)
    waited = records.write_failure(tmp_path, ["a=2"], "timeout", "reached the time limit: not started (job #1 ...)",
                                   compose_run(["sim.t_final=2"]))
    plans = [SimpleNamespace(record=hit), SimpleNamespace(record=waited), SimpleNamespace(record=tmp_path / "none"),
             SimpleNamespace(record=None)]
    assert [in_progress_at_time_limit(p) for p in plans] == [True, False, False, False]
    assert sorted(plans, key=in_progress_at_time_limit)[-1] is plans[0]


@pytest.mark.parametrize("line, state", [
    ("slurmstepd-n1: error: *** JOB 11 ON n1 CANCELLED AT 2026-12-18T03:35:17 ***", "CANCELLED"),
    ("slurmstepd-n1: error: *** JOB 12 ON n1 CANCELLED AT 2026-12-18T03:35:17 DUE TO TIME LIMIT ***", "TIMEOUT"),
    ("srun: error: n1: task 0: Killed", ""),
])
def test_without_accounting_an_element_that_left_the_queue_says_why(tmp_path, monkeypatch, line, state):
    # on slurm-wlm 22.05 without slurmdbd, `scontrol show job` had forgotten a cancelled element
    # (MinJobAge) by the time the launcher asked: its state is asked when it leaves the queue, and
    # read from slurmstepd's line in the element's .err when scontrol does not know it
    from types import SimpleNamespace

    from hydra_plugins.freeflyer_sweeper.launcher import PackedSlurmLauncher

    err = tmp_path / "99999999_0_0_log.err"
    err.write_text(f"[freeflyer] run 1/2 (job #0): a=1 -> x\n{line}\nsrun: forcing job termination\n")
    job = SimpleNamespace(job_id="99999999_0", paths=SimpleNamespace(stderr=err))
    monkeypatch.setenv("PATH", str(tmp_path))     # no scontrol (as when it has forgotten the job)
    assert PackedSlurmLauncher._slurm_state(job) == state
