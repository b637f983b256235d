"""How the model scales: a 500 kg spacecraft with A arms of L revolute links (issue 10).

    python benchmarks/bench_scaling.py [--sizes 1x3 2x3 2x6 2x7 3x7 4x7 10x7] [--sim 4x7] [--fmu 4x7]
                                       [--reps 2000] [--skip-cold]

For each A x L (links 5-20 kg, 0.3-1 m, axes alternating z, y, x; the YAML is generated here,
:mod:`scaling_family`) and in a fresh, empty code cache:

* cold ``load_robot`` (derive + generate + compile) in a subprocess, with the peak RSS of the
  compiler processes; then warm ``load_robot`` (cache hit) in another subprocess;
* generated C: the size of the source of every entry point, as one file;
* per call from Python in this process, against Pinocchio on the robot's own URDF export:
  ``forward_dynamics`` vs ``pin.aba`` (thrusters as ``fext``), ``mass_matrix`` vs ``pin.crba``,
  and ``forward_dynamics_batch`` over 1000 states (per state);
* for ``--sim`` sizes: a 10 s simulation (joint torques at 2 % of their limits, sinusoidal)
  with the project's integrator (``Robot.integrate``, Dormand-Prince 5(4) in C) vs Pinocchio
  ABA + scipy DOP853, both rtol 1e-10, atol 1e-12;
* for ``--fmu`` sizes: the FMI 2.0 plant FMU build time, ``fmpy`` validation and a 1 s
  open-loop comparison against ``Robot.integrate``.

The C call extension (compiled once per machine) is copied into each fresh cache so the cold
figure is the model's.  Times are best-of-several wall clock; say when the machine was shared.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from scaling_family import family_robot  # noqa: E402
from timing import best_per_call, joint_torques, paired_per_call  # noqa: E402

T_SIM = 10.0

_CHILD = r"""
import json, resource, sys, time
t0 = time.perf_counter()
import freeflyer
t1 = time.perf_counter()
robot = freeflyer.load_robot(sys.argv[1])
t2 = time.perf_counter()
robot.forward_dynamics(robot.home_configuration(), robot.neutral_velocity(), __import__("numpy").zeros(robot.nu))
kids, me = resource.getrusage(resource.RUSAGE_CHILDREN), resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({"import": t1 - t0, "load": t2 - t1, "backend": robot.backend, "child_rss_mb": kids.ru_maxrss / 1024.0,
                  "cpu": kids.ru_utime + kids.ru_stime + me.ru_utime + me.ru_stime}))
"""


def child_load(yaml_path: Path, cache: Path) -> dict:
    env = dict(os.environ, FREEFLYER_CACHE_DIR=str(cache))
    out = subprocess.run([sys.executable, "-c", _CHILD, str(yaml_path)], env=env, capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def write_yaml(A: int, L: int, folder: Path) -> Path:
    import yaml

    path = folder / f"servicer_{A}x{L}.yaml"
    path.write_text(yaml.safe_dump(family_robot(A, L), sort_keys=False))
    return path


def per_call(robot, reps: int) -> dict:
    import pinocchio as pin
    from pinocchio_reference import PinocchioReference

    ref = PinocchioReference(robot)
    model, data = ref.model, ref.data
    rng = np.random.default_rng(1)
    q, v = robot.random_state(rng)
    u = rng.uniform(-1, 1, robot.nu) * robot.actuator_limits
    q_pin, v_pin = ref.to_pinocchio(q, v)
    tau, fext = ref.inputs_to_pinocchio(u)
    err = np.abs(robot.forward_dynamics(q, v, u) - ref.forward_dynamics(q, v, u)).max()
    scale = np.abs(ref.forward_dynamics(q, v, u)).max()
    out = {"fd_err_rel": err / scale}
    out["fd"], out["aba"] = paired_per_call(lambda: robot.forward_dynamics(q, v, u),
                                            lambda: pin.aba(model, data, q_pin, v_pin, tau, fext), reps, 21)
    out["H"], out["crba"] = paired_per_call(lambda: robot.mass_matrix(q), lambda: pin.crba(model, data, q_pin), reps, 21)
    n = 1000
    Q = np.array([robot.random_state(rng)[0] for _ in range(n)])
    V = rng.normal(size=(n, robot.nv))
    U = rng.uniform(-1, 1, (n, robot.nu)) * robot.actuator_limits
    out["fd_batch"] = best_per_call(lambda: robot.forward_dynamics_batch(Q, V, U), 3, 5) / n
    return out


def simulation(robot) -> dict:
    from pinocchio_reference import PinocchioReference, wrap_angle
    from scipy.integrate import solve_ivp

    ref = PinocchioReference(robot)
    # 2 % of the joint limits (1 N m): at 30 % the 28 links whirl chaotically within seconds and two
    # runs of one engine at rtol 1e-10 and 1e-12 end radians apart, which would compare nothing.
    u_of = joint_torques(robot, amplitude=0.02)
    q0, v0 = robot.home_configuration(), np.zeros(robot.nv)
    dt = 0.01  # inputs held over 10 ms (the Python plant's control step), the same on both sides
    n_steps = int(round(T_SIM / dt))

    def ours(rtol=1e-10, atol=1e-12):
        x, h = np.concatenate([q0, v0]), 0.0
        for k in range(n_steps):
            x, h = robot.integrate(x, u_of(k * dt), dt, rtol=rtol, atol=atol, h=h)
        return x

    q0_pin, v0_pin = ref.to_pinocchio(q0, v0)
    sd_pin = ref.state_derivative_pin

    def pinocchio():
        x = np.concatenate([q0_pin, v0_pin])
        for k in range(n_steps):
            uk = u_of(k * dt)
            x = solve_ivp(lambda t, xx: sd_pin(xx, uk), (0.0, dt), x, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
        return x

    t0 = time.perf_counter()
    x = ours()
    t_ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    x_pin = pinocchio()
    t_pin = time.perf_counter() - t0
    def dq(a, b):
        return float(np.abs(np.concatenate([a[:7] - b[:7], wrap_angle(a[7:robot.nq] - b[7:robot.nq])])).max())

    # The same integrator at 100x tighter tolerances: how far apart 1e-10 runs may be at all.
    x_tight = ours(1e-12, 1e-14)
    return {"sim_ours": t_ours, "sim_pin": t_pin, "sim_dq": dq(x, ref.to_ours(x_pin[:ref.nq])),
            "sim_dq_tight": dq(x, x_tight), "sim_dq_pin_tight": dq(x_tight, ref.to_ours(x_pin[:ref.nq]))}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", default=["1x3", "2x3", "2x6", "2x7", "3x7", "4x7"])
    ap.add_argument("--sim", nargs="*", default=["4x7"])
    ap.add_argument("--fmu", nargs="*", default=["4x7"])
    ap.add_argument("--reps", type=int, default=2000)
    ap.add_argument("--skip-cold", action="store_true", help="reuse $FREEFLYER_CACHE_DIR instead of a fresh cache")
    args = ap.parse_args(argv)

    import freeflyer
    from freeflyer.model import codegen

    freeflyer.load_robot("uy_3dof")  # the call extension, to seed the fresh caches
    ext = sorted(codegen.cache_dir().glob("_ff_call_*"))
    work = Path(tempfile.mkdtemp(prefix="ff-bench-scaling-"))
    rows = []
    try:
        for size in args.sizes:
            A, L = (int(x) for x in size.split("x"))
            yaml_path = write_yaml(A, L, work)
            row = {"size": size, "dof": 6 + A * L}
            if not args.skip_cold:
                cache = work / f"cache_{size}"
                cache.mkdir()
                for f in ext:
                    shutil.copy2(f, cache / f.name)
                cold = child_load(yaml_path, cache)
                warm = min((child_load(yaml_path, cache) for _ in range(3)), key=lambda r: r["load"])
                row.update(cold=cold["load"], cold_cpu=cold["cpu"], gcc_rss_mb=cold["child_rss_mb"], warm=warm["load"],
                           backend=cold["backend"])
                os.environ["FREEFLYER_CACHE_DIR"] = str(cache)
            robot = freeflyer.load_robot(yaml_path)
            row["c_mb"] = len(codegen.generate_source(robot.symbolic, "ff_size")) / 1e6
            row.update(per_call(robot, args.reps))
            if size in args.sim:
                row.update(simulation(robot))
            if size in args.fmu:
                row.update(fmu_check(robot, work))
            rows.append(row)
            print(json.dumps({k: (round(v, 9) if isinstance(v, float) else v) for k, v in row.items()}), flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print()
    print("| robot (AxL) | DOF | cold load_robot (CPU) | gcc peak RSS | generated C | warm load | FD vs ABA (us) | "
          "H vs CRBA (us) | FD batch per state |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['size']} | {r['dof']} | {r.get('cold', float('nan')):.1f} s ({r.get('cold_cpu', float('nan')):.0f} s) "
              f"| {r.get('gcc_rss_mb', float('nan')):.0f} MB "
              f"| {r['c_mb']:.2f} MB | {r.get('warm', float('nan')):.3f} s "
              f"| {r['fd'] / r['aba']:.2f}x ({r['fd'] * 1e6:.1f} / {r['aba'] * 1e6:.1f}) "
              f"| {r['H'] / r['crba']:.2f}x ({r['H'] * 1e6:.1f} / {r['crba'] * 1e6:.1f}) "
              f"| {r['fd_batch'] / r['aba']:.2f}x ABA ({r['fd_batch'] * 1e6:.2f} us) |")
    for r in rows:
        if "sim_ours" in r:
            print(f"{r['size']}: {T_SIM:g} s simulation: Robot.integrate {r['sim_ours']:.2f} s, Pinocchio ABA + scipy "
                  f"DOP853 {r['sim_pin']:.2f} s ({r['sim_ours'] / r['sim_pin']:.2f}x); max |q difference| at 10 s: "
                  f"ours-Pinocchio {r['sim_dq']:.1e}, ours-ours(rtol 1e-12) {r['sim_dq_tight']:.1e}, "
                  f"ours(rtol 1e-12)-Pinocchio {r['sim_dq_pin_tight']:.1e}")
        if "fmu_build" in r:
            print(f"{r['size']}: FMU build {r['fmu_build']:.1f} s, fmpy validation problems: {r['fmu_problems']}, "
                  f"open-loop |x_fmu - x_python| after 1 s: {r['fmu_open_loop']:.1e}")


def fmu_check(robot, work: Path) -> dict:
    """Build the FMI 2.0 FMU, validate it with fmpy, and compare 1 s open loop with Robot.integrate."""
    from fmpy.validation import validate_fmu
    from freeflyer.fmu.builder import build_fmu
    from freeflyer.scenarios.fmu_plant import FMUPlant

    path = work / f"{robot.name}.fmu"
    t0 = time.perf_counter()
    build_fmu(robot, path, version=2)
    t_build = time.perf_counter() - t0
    problems = validate_fmu(str(path))
    u_of = joint_torques(robot)
    dt = 0.01
    x = np.concatenate([robot.home_configuration(), np.zeros(robot.nv)])
    x_fmu, h = x.copy(), 0.0
    with FMUPlant(path) as plant:
        for k in range(100):
            u = u_of(k * dt)
            x_fmu = plant.step(x_fmu, u, dt)
            x, h = robot.integrate(x, u, dt, h=h)
    return {"fmu_build": t_build, "fmu_problems": len(problems),
            "fmu_open_loop": float(np.abs(np.asarray(x_fmu) - x).max())}


if __name__ == "__main__":
    main()
