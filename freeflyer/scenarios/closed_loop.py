"""Closed-loop simulation: controller at a fixed rate (zero-order hold), plant integrated
between updates by the adaptive Dormand-Prince 5(4) integrator of :meth:`Robot.integrate`."""
from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
from freeflyer.model.codegen import IntegrationError
from freeflyer.control.common import ControlError, allocate, saturate, state_in_model
from freeflyer.planning.chase import PlanningError

__all__ = ["ClosedLoopResult", "ControllerCrash", "run_closed_loop", "saturation_summary"]

_LOG = logging.getLogger("freeflyer.control")
_DIVERGED_SPEED = 1e3  # |v| beyond this (m/s or rad/s) is not a maneuver any more


class ControllerCrash(RuntimeError):
    """The controller raised something other than :class:`~freeflyer.control.common.ControlError`
    (or returned a wrongly sized command): a bug, not a property of the run -- recorded ``error``
    (rerun by the next sweep), never mistaken for a bad setting."""


def _command(controller, t, q, v, sel, ref, dt, nv):
    """``controller(...)`` with anything but a ControlError turned into a ControllerCrash."""
    try:
        Q, e = controller(t, q, v, sel, ref, dt)
    except (ControlError, PlanningError, FloatingPointError):
        raise
    except Exception as exc:  # noqa: BLE001 -- whatever a user's controller raises is recorded, not a setting
        raise ControllerCrash(f"controller {type(controller).__module__}.{type(controller).__qualname__} at "
                              f"t = {t:.3f} s: {type(exc).__name__}: {exc}".splitlines()[0]) from exc
    if np.shape(Q) != (nv,):
        raise ControllerCrash(f"controller {type(controller).__qualname__} returned Q of shape {np.shape(Q)}, "
                              f"not ({nv},) (generalized forces, one per velocity coordinate)")
    return Q, e


@dataclass
class ClosedLoopResult:
    """Output samples plus how the run ended (``status`` ok / diverged / failed)."""

    columns: dict[str, list] = field(default_factory=dict)
    status: str = "ok"
    message: str = ""
    saturation_counts: dict[str, int] = field(default_factory=dict)
    n_control_steps: int = 0

    def append(self, row: dict) -> None:
        for k, val in row.items():
            self.columns.setdefault(k, []).append(val)


def run_closed_loop(plant, controller, scenario, t_final: float, control_dt: float, output_dt: float,
                    rtol: float = 1e-9, atol: float = 1e-11, stepper=None) -> ClosedLoopResult:
    """Simulate ``scenario`` with ``controller`` (its own model) on ``plant``.

    Parameters
    ----------
    plant : Robot -- the true robot
    controller : a torque-level controller (:class:`freeflyer.control.protocol.Controller`):
        ``model`` and ``(t, q, v, selection, reference, dt) -> (Q, e)``
    scenario : object with ``initial_state()``, ``reference(t, q, v)`` -> (selection, reference, phase)
        and ``sample(t, q, v, plant)`` -> dict of extra columns (errors)
    control_dt, output_dt : s; output_dt must be a whole multiple of control_dt
    stepper : optional ``(x, u, dt) -> x_next`` advancing the true plant instead of
        ``plant.integrate`` (e.g. :meth:`freeflyer.scenarios.fmu_plant.FMUPlant.step`; its own tolerances
        apply); it raises IntegrationError when it cannot step
    """
    ratio = output_dt / control_dt
    if control_dt <= 0 or output_dt <= 0 or abs(ratio - round(ratio)) > 1e-9:
        raise ValueError(f"sim.output_rate must divide sim.control_rate (control_dt={control_dt}, output_dt={output_dt})")
    every = int(round(ratio))
    # enough control steps to reach t_final (the last may pass it by less than one step); the
    # 1e-9 absorbs the rounding of t_final / control_dt (0.29 / 0.01 = 28.999999999999996)
    n_steps = max(int(np.ceil(t_final / control_dt - 1e-9)), 0)
    q, v = scenario.initial_state()
    x = np.concatenate([q, v])
    nq = plant.nq
    limits = plant.actuator_limits
    names = plant.actuator_names
    # the sample columns' names, fixed for the run (the properties build their lists on every read)
    q_cols = [f"q_{n}" for n in plant.coordinate_names]
    v_cols = [f"v_{n}" for n in plant.velocity_names]
    u_cols = [f"u_{n}" for n in names]
    result = ClosedLoopResult(saturation_counts={n: 0 for n in names})
    model = controller.model
    h = 0.0
    first_saturation = None  # (t, actuator) of the first clipped command: the one log line names it
    saturated_steps = 0
    cmd_peak, sat_since = 0.0, 0  # peak |u_cmd| / limit and clipped steps since the previous sample row
    for k in range(n_steps + 1):
        t = k * control_dt
        q, v = x[:nq], x[nq:]
        try:
            if not np.isfinite(x).all():
                raise FloatingPointError("non-finite state")
            if np.abs(v).max() > _DIVERGED_SPEED:
                result.status, result.message = "diverged", f"speed above {_DIVERGED_SPEED:g} at t = {t:.3f} s"
                break
            sel, ref, phase = scenario.reference(t, q, v)
            q_m, v_m = state_in_model(plant, model, q, v)
            Q, _e = _command(controller, t, q_m, v_m, sel, ref, control_dt, plant.nv)
            u_cmd = allocate(model, q_m, Q)
            if not np.isfinite(u_cmd).all():
                raise ControlError("actuator command is not finite")
            u, clipped = saturate(u_cmd, limits)
        except (ControlError, PlanningError) as exc:
            result.status, result.message = "failed", f"t = {t:.3f} s: {exc}"
            break
        except FloatingPointError as exc:
            result.status, result.message = "diverged", f"t = {t:.3f} s: {exc}"
            break
        cmd_peak = max(cmd_peak, float(np.max(np.abs(u_cmd) / limits)))
        sat_since += int(clipped.any())
        if clipped.any():
            saturated_steps += 1
            if first_saturation is None:
                first_saturation = (t, names[int(np.argmax(clipped))])
            for name, c in zip(names, clipped):
                result.saturation_counts[name] += int(c)
        if k % every == 0 or k == n_steps:   # the final state is always a sample: the run's end
            row = {"t": t, "phase": phase}
            row.update(zip(q_cols, q))
            row.update(zip(v_cols, v))
            row.update(zip(u_cols, u))
            row["n_saturated"] = int(clipped.sum())
            # over the control steps since the previous row: the largest command relative to its limit
            # (before clipping) and how many steps clipped any actuator (P&M Fig. 2 diagnostics)
            row["u_cmd_peak_ratio"], row["saturated_steps"] = cmd_peak, sat_since
            cmd_peak, sat_since = 0.0, 0
            row.update(scenario.sample(t, q, v, plant))
            result.append(row)
        if k == n_steps:
            break
        try:
            if stepper is None:
                x, h = plant.integrate(x, u, control_dt, rtol=rtol, atol=atol, h=h)
            else:
                x = stepper(x, u, control_dt)
        except IntegrationError as exc:
            result.status, result.message = "diverged", f"t = {t:.3f} s: {exc}"
            break
        result.n_control_steps = k + 1
    summary = saturation_summary(result.saturation_counts, saturated_steps, first_saturation)
    if summary:
        _LOG.info(summary)
    return result


def saturation_summary(counts: dict[str, int], saturated_steps: int,
                       first: tuple[float, str] | None) -> str | None:
    """One line for a run's actuator saturation (None when nothing saturated): how many control
    steps clipped a command, per actuator, and the first occurrence — instead of a line per step.

    Parameters
    ----------
    counts : actuator name -> control steps at which that actuator was clipped
    saturated_steps : control steps at which any actuator was clipped
    first : (t in s, actuator name) of the first clipped command
    """
    if not saturated_steps or first is None:
        return None
    per_actuator = ", ".join(f"{name} {n}" for name, n in counts.items() if n)
    return (f"actuators saturated at {saturated_steps} control step(s) ({per_actuator}); "
            f"first at t = {first[0]:.3f} s: {first[1]}")
