"""Timing of freeflyer's generated dynamics against Pinocchio, both called from Python.

    python benchmarks/bench_dynamics.py [--quick]

For each built-in robot (one process, robots loaded once, warm code cache):

* forward dynamics: ``robot.forward_dynamics(q, v, u)`` vs ``pin.aba(model, data, q, v, tau, fext)``
  (Pinocchio's inputs prepared once, thruster force/torque as ``fext`` on the root joint);
* mass matrix: ``robot.mass_matrix(q)`` vs ``pin.crba(model, data, q)``;
* state derivative: ``robot.state_derivative(x, u)`` vs the Python RHS of the reference
  (ABA + configuration rate, :meth:`PinocchioReference.state_derivative_pin`);
* a 15 s free-floating simulation (zero thrusters, sinusoidal joint torques), scipy
  ``solve_ivp`` DOP853 rtol=1e-10 atol=1e-12 on each engine's own state.

Each figure is the best over several batches of many calls (``time.perf_counter``),
per call in microseconds; the simulation is the best of a few full runs.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

import freeflyer  # noqa: E402
from pinocchio_reference import PinocchioReference, wrap_angle  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
from timing import best_per_call, joint_torques, paired_per_call  # noqa: E402

ROBOTS = ["pm_planar_3arm", "uy_3dof"]
T_SIM = 15.0


def best_run(fn, runs: int):
    """(best wall time in s, last result) of ``runs`` full runs."""
    best, out = np.inf, None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _raw_note(robot, fn_name, args, reps, batches) -> str:
    """Time of the bare generated function (no argument checks), when reachable: how much
    of "ours" is the Python wrapper.  Uses private attributes, so it is best-effort."""
    try:
        raw = robot._raw[fn_name]
        params = robot.parameters
        raw(*args, params)
    except Exception:  # noqa: BLE001 - internals may change; the note is optional
        return ""
    t = best_per_call(lambda: raw(*args, params), reps, batches)
    return f"bare {robot.backend} call {t * 1e6:.2f} us"


def bench_robot(name: str, reps: int, batches: int, runs: int) -> list[tuple]:
    robot = freeflyer.load_robot(name)
    ref = PinocchioReference(robot)
    model, data = ref.model, ref.data
    rng = np.random.default_rng(1)
    q, v = robot.random_state(rng)
    u = rng.uniform(-1, 1, robot.nu) * robot.actuator_limits
    q_pin, v_pin = ref.to_pinocchio(q, v)
    tau, fext = ref.inputs_to_pinocchio(u)
    x = np.concatenate([q, v])
    x_pin = np.concatenate([q_pin, v_pin])

    # Same answer before timing anything.
    assert np.abs(robot.forward_dynamics(q, v, u) - ref.forward_dynamics(q, v, u)).max() < 1e-9

    rows = []
    t_ours, t_pin = paired_per_call(lambda: robot.forward_dynamics(q, v, u),
                                    lambda: pin.aba(model, data, q_pin, v_pin, tau, fext), reps, 3 * batches)
    rows.append((name, "forward dynamics / aba", t_ours, t_pin, _raw_note(robot, "forward_dynamics", (q, v, u), reps, batches)))
    n = 1000
    Q = np.array([robot.random_state(rng)[0] for _ in range(n)])
    V, U = rng.normal(size=(n, robot.nv)), rng.uniform(-1, 1, (n, robot.nu)) * robot.actuator_limits
    t_batch = best_per_call(lambda: robot.forward_dynamics_batch(Q, V, U), max(reps // n, 1), 3 * batches)
    rows.append((name, "forward_dynamics_batch (1000) / aba", t_batch / n, t_pin, "per state"))
    t_ours, t_pin = paired_per_call(lambda: robot.mass_matrix(q), lambda: pin.crba(model, data, q_pin), reps, 3 * batches)
    rows.append((name, "mass matrix / crba", t_ours, t_pin, _raw_note(robot, "mass_matrix", (q,), reps, batches)))
    t_ours, t_pin = paired_per_call(lambda: robot.state_derivative(x, u), lambda: ref.state_derivative_pin(x_pin, u),
                                    reps, 3 * batches)
    rows.append((name, "state derivative (RHS)", t_ours, t_pin, ""))

    # 15 s free-floating simulation, same integrator and settings on both sides.
    u_of = joint_torques(robot)
    q0 = robot.home_configuration()
    v0 = np.zeros(robot.nv)
    q0_pin, v0_pin = ref.to_pinocchio(q0, v0)
    opts = dict(method="DOP853", rtol=1e-10, atol=1e-12)
    sd = robot.state_derivative
    sd_pin = ref.state_derivative_pin

    def run_ours():
        return solve_ivp(lambda t, xx: sd(xx, u_of(t)), (0.0, T_SIM), np.concatenate([q0, v0]), **opts)

    def run_pin():
        return solve_ivp(lambda t, xx: sd_pin(xx, u_of(t)), (0.0, T_SIM), np.concatenate([q0_pin, v0_pin]), **opts)

    t_ours, sol = best_run(run_ours, runs)
    t_pin, sol_pin = best_run(run_pin, runs)
    assert sol.success and sol_pin.success
    q_end = sol.y[:robot.nq, -1]
    q_end_ref = ref.to_ours(sol_pin.y[:ref.nq, -1])
    k = 3 if robot.planar else 7
    d = np.concatenate([q_end[:3 if robot.planar else 7] - q_end_ref[:3 if robot.planar else 7],
                        wrap_angle(q_end[k:] - q_end_ref[k:])])
    if robot.planar:
        d[2] = wrap_angle(d[2])
    note = f"{sol.nfev}/{sol_pin.nfev} RHS calls, |dq(15 s)| {np.abs(d).max():.1e}"
    rows.append((name, f"simulation {T_SIM:g} s DOP853", t_ours, t_pin, note))
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    args = ap.parse_args(argv)
    reps, batches, runs = (500, 3, 1) if args.quick else (5000, 7, 3)

    print(f"freeflyer {freeflyer.__version__}, pinocchio {pin.__version__}, numpy {np.__version__}; "
          f"best of {batches} batches x {reps} calls (simulation: best of {runs} runs)")
    rows = []
    for name in ROBOTS:
        rows.extend(bench_robot(name, reps, batches, runs))
    header = f"{'robot':<16} {'quantity':<26} {'ours [us]':>12} {'pinocchio [us]':>15} {'ours/pin':>9}  notes"
    print(header)
    print("-" * len(header))
    for name, what, t_ours, t_pin, note in rows:
        print(f"{name:<16} {what:<26} {t_ours * 1e6:>12.2f} {t_pin * 1e6:>15.2f} {t_ours / t_pin:>9.2f}  {note}")


if __name__ == "__main__":
    main()
