"""A run covers ``sim.t_final``: its last sample is at t_final (the first control step at or past
it when t_final is not a whole number of control steps), whatever the output rate; the samples
before it stay on the output grid. Checked on the cheapest runs of both kinds -- a few control
steps of the closed loop (pm_capture, MB1) and of the rate-level model (uy_deploy) -- at
non-round t_final values (0.29 / 0.01 is 28.999999999999996 in floating point)."""
import copy
import math

import numpy as np
import pytest

from freeflyer.scenarios.maneuver import run_maneuver
from freeflyer.scenarios.rate_control import sample_times
from run_config import compose_run

T_FINALS = (0.29, 0.285, 0.455)   # 0.285: 28.499999999999996 steps of 0.01 s; 0.455: not whole


@pytest.fixture(scope="module")
def configs():
    return {"closed_loop": compose_run(["controller=mb1"]), "rate": compose_run(["scenario=uy_deploy"])}


def _expected_end(t_final, step):
    """The first whole number of steps at or past t_final."""
    return step * max(math.ceil(round(t_final / step, 9)), 0)


@pytest.mark.parametrize("kind", ["closed_loop", "rate"])
def test_last_sample_is_at_t_final(configs, kind):
    base = configs[kind]
    rate_key = "control_rate" if kind == "closed_loop" else "output_rate"
    step = 1.0 / float(base["sim"][rate_key])
    out_dt = 1.0 / float(base["sim"]["output_rate"])
    for t_final in T_FINALS:
        cfg = copy.deepcopy(base)
        cfg["sim"]["t_final"] = t_final
        frame, info = run_maneuver(cfg)
        assert info["status"] in ("ok", "missed"), info
        t = frame["t"].to_numpy(float)
        end = _expected_end(t_final, step) if kind == "closed_loop" else t_final
        assert t[-1] == pytest.approx(end, abs=1e-12), (t_final, t[-1])
        assert t_final - 1e-12 <= t[-1] < t_final + step
        assert np.all(np.diff(t) > 0)
        np.testing.assert_allclose(t[:-1], out_dt * np.arange(len(t) - 1), atol=1e-12)   # the output grid
        assert t[-1] - t[-2] <= out_dt + 1e-12   # no grid sample missing before the end


def test_sample_times_end_at_t_final_on_the_grid_before():
    for t_final in (0.29, 0.3, 20.0, 1e-3, 7.31):
        for dt in (0.05, 0.01, 0.1):
            t = sample_times(t_final, dt)
            assert t[0] == 0.0 and t[-1] == t_final and np.all(np.diff(t) > 0)
            np.testing.assert_allclose(t[:-1], dt * np.arange(len(t) - 1), rtol=0, atol=1e-12)
            assert t[-1] - t[-2] <= dt * (1 + 1e-9)
