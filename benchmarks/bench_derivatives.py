"""Forward- and inverse-dynamics derivatives: freeflyer's generated code against Pinocchio.

    python benchmarks/bench_derivatives.py [--quick] [--scaling] [--build]

Per robot (built-ins; with ``--scaling`` also benchmarks/scaling_family.py robots), both
called from Python, warm code cache:

* ``robot.forward_dynamics_derivatives(q, v, u)`` (da/dq on the manifold, da/dv, da/du) vs
  ``pin.computeABADerivatives(model, data, q, v, tau, fext)`` (ddq/dq, ddq/dv, M^-1);
* the batch form per state (``forward_dynamics_derivatives_batch`` over 256 states);
* ``robot.inverse_dynamics_derivatives(q, v, a)`` vs ``pin.computeRNEADerivatives(model, data, q, v, a)``.

Timings are best-of-rounds per call (wall, ``time.perf_counter``), alternating the two engines
so machine load hits both alike; the CPU time of the whole measurement (``time.process_time``)
is printed beside it.  ``--build`` measures the cold build (fresh cache, in a subprocess, CPU
time of the process and its compiler children) of the model library alone and of the model
plus the derivative library.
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

BUILTINS = ["pm_planar_3arm", "uy_3dof", "pm_spatial_2arm"]
N_BATCH = 256


def bench_robot(label: str, robot, reps: int, rounds: int) -> dict:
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
    ours, theirs = paired_per_call(lambda: robot.forward_dynamics_derivatives(q, v, u),
                                   lambda: pin.computeABADerivatives(ref.model, ref.data, q_pin, v_pin, tau, fext),
                                   reps, rounds)
    states = [robot.random_state(rng) for _ in range(N_BATCH)]
    Q = np.array([s[0] for s in states])
    V = np.array([s[1] for s in states])
    U = np.tile(u, (N_BATCH, 1))
    batch, _ = paired_per_call(lambda: robot.forward_dynamics_derivatives_batch(Q, V, U), lambda: None,
                               max(1, reps // N_BATCH), rounds)
    id_ours, id_theirs = paired_per_call(lambda: robot.inverse_dynamics_derivatives(q, v, a),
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
t0 = time.process_time()
import freeflyer
robot = freeflyer.load_robot(sys.argv[1])
ch = resource.getrusage(resource.RUSAGE_CHILDREN)
model = time.process_time() - t0 + ch.ru_utime + ch.ru_stime
q, v = robot.random_state(np.random.default_rng(0))
robot.forward_dynamics_derivatives(q, v, np.zeros(robot.nu))
ch = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"model_cpu_s": model, "with_derivatives_cpu_s": time.process_time() - t0 + ch.ru_utime + ch.ru_stime}))
"""


def bench_build(name: str) -> dict:
    """CPU seconds of a cold build in a fresh cache: model library, then + derivative library."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "FREEFLYER_CACHE_DIR": cache}
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", _BUILD_CHILD, name], capture_output=True, text=True, env=env,
                             check=True, cwd=ROOT).stdout
        wall = time.perf_counter() - t0
    row = json.loads(out.strip().splitlines()[-1])
    row.update(robot=name, wall_s=wall, ratio=row["with_derivatives_cpu_s"] / row["model_cpu_s"])
    print(f"cold build {name}: model library {row['model_cpu_s']:.1f} s CPU; model + derivative library "
          f"{row['with_derivatives_cpu_s']:.1f} s CPU ({row['ratio']:.2f}x; the derivative library is built on first "
          f"use, so a robot that never asks for derivatives pays 1.00x); wall {wall:.1f} s", flush=True)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    ap.add_argument("--scaling", action="store_true", help="also the scaling family (9-34 DOF members)")
    ap.add_argument("--build", action="store_true", help="measure the cold build (uy_3dof, fresh cache)")
    args = ap.parse_args(argv)
    reps, rounds = (200, 3) if args.quick else (2000, 5)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (timings under load are upper bounds)")
    rows = [bench_robot(name, freeflyer.load_robot(name), reps, rounds) for name in BUILTINS]
    if args.scaling:
        from scaling_family import family_robot

        for n_arms, n_links in ((2, 3), (4, 7)):
            robot = freeflyer.load_robot(family_robot(n_arms, n_links), source="scaling")
            rows.append(bench_robot(f"family {n_arms}x{n_links}", robot, reps, rounds))
    if args.build:
        bench_build("uy_3dof")
    return 0


if __name__ == "__main__":
    sys.exit(main())
