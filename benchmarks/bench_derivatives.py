"""Forward- and inverse-dynamics derivatives: freeflyer's generated code against Pinocchio.

    python benchmarks/bench_derivatives.py [--quick] [--scaling] [--cpu]
    python benchmarks/bench_derivatives.py --build [ROBOT ...]

Per robot (built-ins; with ``--scaling`` also benchmarks/scaling_family.py robots), both
called from Python, warm code cache:

* ``robot.forward_dynamics_derivatives(q, v, u)`` (da/dq on the manifold, da/dv, da/du) vs
  ``pin.computeABADerivatives(model, data, q, v, tau, fext)`` (ddq/dq, ddq/dv, M^-1);
* the batch form per state (``forward_dynamics_derivatives_batch`` over 256 states);
* ``robot.inverse_dynamics_derivatives(q, v, a)`` vs ``pin.computeRNEADerivatives(model, data, q, v, a)``.

Timings are best-of-rounds per call (wall, ``time.perf_counter``; with ``--cpu`` the thread's
CPU clock, which a loaded machine disturbs less), alternating the two engines so machine load hits
both alike; the CPU time of the whole measurement (``time.process_time``) is printed beside it.
``--build`` measures the cold build instead (fresh cache, in a subprocess, CPU time of the process
and its compiler children): the model library alone, then + forward-dynamics derivatives, then +
every derivative entry point (each is its own library, built on its first call).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import freeflyer  # noqa: E402
from pinocchio_reference import PinocchioReference  # noqa: E402
from timing import paired_per_call  # noqa: E402


def paired_cpu_per_call(fn_a, fn_b, reps: int, rounds: int) -> tuple[float, float]:
    """As timing.paired_per_call, on this thread's CPU clock (time.thread_time): time the process
    spends waiting for a core on a loaded machine is not counted."""
    best_a = best_b = np.inf
    for _ in range(rounds):
        for k, fn in enumerate((fn_a, fn_b)):
            fn()
            t0 = time.thread_time()
            for _ in range(reps):
                fn()
            t = (time.thread_time() - t0) / reps
            best_a, best_b = (min(best_a, t), best_b) if k == 0 else (best_a, min(best_b, t))
    return best_a, best_b

BUILTINS = ["pm_planar_3arm", "uy_3dof", "pm_spatial_2arm"]
N_BATCH = 256


def bench_robot(label: str, robot, reps: int, rounds: int, paired=paired_per_call) -> dict:
    ref = PinocchioReference(robot)
    rng = np.random.default_rng(1)
    q, v = robot.random_state(rng)
    u = rng.uniform(-0.5, 0.5, robot.nu) * robot.actuator_limits
    a = robot.forward_dynamics(q, v, u)
    q_pin, v_pin = ref.to_pinocchio(q, v)
    tau, fext = ref.inputs_to_pinocchio(u)
    a_pin = pin.aba(ref.model, ref.data, q_pin, v_pin, tau, fext).copy()
    robot.forward_dynamics_derivatives(q, v, u)  # build / load the derivative library first
    cpu0 = time.process_time()
    ours, theirs = paired(lambda: robot.forward_dynamics_derivatives(q, v, u),
                                   lambda: pin.computeABADerivatives(ref.model, ref.data, q_pin, v_pin, tau, fext),
                                   reps, rounds)
    states = [robot.random_state(rng) for _ in range(N_BATCH)]
    Q = np.array([s[0] for s in states])
    V = np.array([s[1] for s in states])
    U = np.tile(u, (N_BATCH, 1))
    batch, _ = paired(lambda: robot.forward_dynamics_derivatives_batch(Q, V, U), lambda: None,
                               max(1, reps // N_BATCH), rounds)
    id_ours, id_theirs = paired(lambda: robot.inverse_dynamics_derivatives(q, v, a),
                                         lambda: pin.computeRNEADerivatives(ref.model, ref.data, q_pin, v_pin, a_pin),
                                         reps, rounds)
    cpu = time.process_time() - cpu0
    row = {"robot": label, "dof": robot.nv, "fd_ours_us": ours * 1e6, "fd_pin_us": theirs * 1e6,
           "fd_ratio": ours / theirs, "fd_batch_per_state_us": batch / N_BATCH * 1e6,
           "fd_batch_ratio": batch / N_BATCH / theirs, "id_ours_us": id_ours * 1e6, "id_pin_us": id_theirs * 1e6,
           "id_ratio": id_ours / id_theirs, "cpu_s": cpu}
    print(f"{label:>22} {robot.nv:4d} DOF | ABA derivs: ours {ours * 1e6:8.1f} us, Pinocchio {theirs * 1e6:8.1f} us, "
          f"ratio {ours / theirs:5.2f}; batch/state {batch / N_BATCH * 1e6:7.1f} us ({batch / N_BATCH / theirs:4.2f}x) | "
          f"RNEA derivs: ours {id_ours * 1e6:7.1f} us, Pinocchio {id_theirs * 1e6:7.1f} us, ratio "
          f"{id_ours / id_theirs:5.2f} | CPU {cpu:.1f} s", flush=True)
    return row


_BUILD_CHILD = """
import json, resource, sys, time
import numpy as np
def cpu():
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + ch.ru_utime + ch.ru_stime
t0 = cpu()
import freeflyer
robot = freeflyer.load_robot(sys.argv[1])
model = cpu() - t0
q, v = robot.random_state(np.random.default_rng(0))
robot.forward_dynamics_derivatives(q, v, np.zeros(robot.nu))
fd = cpu() - t0
robot.inverse_dynamics_derivatives(q, v, np.zeros(robot.nv))
robot.inverse_dynamics(q, v, np.zeros(robot.nv))
for ee in robot.end_effector_names:
    robot.end_effector_jdot_v(q, v, ee)
print(json.dumps({"model_cpu_s": model, "with_fd_derivatives_cpu_s": fd, "with_all_derivatives_cpu_s": cpu() - t0}))
"""


def bench_build(name: str) -> dict:
    """CPU seconds of a cold build in a fresh cache (the process and its compiler children): the
    model library; + forward_dynamics_derivatives (what linearize needs); + every derivative entry point."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "FREEFLYER_CACHE_DIR": cache}
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", _BUILD_CHILD, name], capture_output=True, text=True, env=env,
                             check=True, cwd=ROOT).stdout
        wall = time.perf_counter() - t0
    row = json.loads(out.strip().splitlines()[-1])
    row.update(robot=name, wall_s=wall, fd_ratio=row["with_fd_derivatives_cpu_s"] / row["model_cpu_s"],
               all_ratio=row["with_all_derivatives_cpu_s"] / row["model_cpu_s"])
    print(f"cold build {name}: model library {row['model_cpu_s']:.1f} s CPU; + forward-dynamics derivatives "
          f"{row['with_fd_derivatives_cpu_s']:.1f} s ({row['fd_ratio']:.2f}x); + every derivative entry point "
          f"{row['with_all_derivatives_cpu_s']:.1f} s ({row['all_ratio']:.2f}x); each entry point is built on its "
          f"first call, so a robot that asks for none pays 1.00x; wall {wall:.1f} s", flush=True)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--scaling", nargs="*", metavar="AxL",
                    help="also these members of the scaling family (default 1x3 2x3 4x7: 9, 12, 34 DOF; 10x7 is 76)")
    ap.add_argument("--cpu", action="store_true", help="time on the thread's CPU clock instead of the wall clock")
    ap.add_argument("--build", nargs="*", metavar="ROBOT",
                    help="measure the cold build of these robots (default uy_3dof) in a fresh cache, "
                         "instead of the per-call timings")
    args = ap.parse_args(argv)
    reps, rounds = (200, 3) if args.quick else (2000, 5)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (timings under load are upper bounds)")
    if args.build is not None:
        for name in args.build or ["uy_3dof"]:
            bench_build(name)
        return 0
    paired = paired_cpu_per_call if args.cpu else paired_per_call
    rows = [bench_robot(name, freeflyer.load_robot(name), reps, rounds, paired) for name in BUILTINS]
    if args.scaling is not None:
        from scaling_family import family_robot

        for size in args.scaling or ["1x3", "2x3", "4x7"]:
            n_arms, n_links = (int(k) for k in size.split("x"))
            robot = freeflyer.load_robot(family_robot(n_arms, n_links), source="scaling")
            rows.append(bench_robot(f"family {size}", robot, reps, rounds, paired))
    return 0


if __name__ == "__main__":
    sys.exit(main())
