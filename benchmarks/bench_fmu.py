"""Cost of the plant FMU's doStep, in a C host and through FMPy.

    python benchmarks/bench_fmu.py [--robot pm_planar_3arm] [--quick]

Builds the robot's FMI 2.0 FMU (and the FMI 3.0 one for the FMPy figures) into a temporary
directory, then:

* C host: a small C program (compiled here) dlopens the FMU binary, instantiates it through
  the FMI 2.0 API and times 15000 doSteps of 1 ms -- once with constant inputs (doStep alone),
  once setting the inputs (sinusoids at 30 % of the actuator limits) and reading the state every
  step (what a co-simulation master does);
* FMPy: ``FMU2Slave.doStep`` alone, and :meth:`freeflyer.scenarios.fmu_plant.FMUPlant.step` (set inputs,
  doStep, read the state), per 1 ms step;
* a 15 s co-simulation at 1 ms steps through FMPy: the FMUPlant loop with time-varying inputs,
  and ``fmpy.simulate_fmu`` (which also records every output every step);
* for reference, the Python plant :meth:`Robot.integrate` per 1 ms step.

Integrator settings: the FMU's start values (rtol 1e-10, atol 1e-12), the same as Robot.integrate.
Each figure is the best of several runs (wall clock); the C host checks its final state against
the Python plant before any figure is printed.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import freeflyer  # noqa: E402
from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402
from freeflyer.fmu.builder import build_fmu, find_compiler  # noqa: E402
from freeflyer.scenarios.fmu_plant import FMUPlant  # noqa: E402

DT = 1e-3
T_SIM = 15.0

HOST_C = r"""
/* Minimal FMI 2.0 co-simulation master: dlopen the FMU binary and time doStep. */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
  va_list ap;
  (void)env; (void)name; (void)status;
  va_start(ap, message);
  fprintf(stderr, "[%s] ", category);
  vfprintf(stderr, message, ap);
  fputc('\n', stderr);
  va_end(ap);
}

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

#define LOAD(name) name##TYPE* name = (name##TYPE*)dlsym(lib, #name); if (!name) { fprintf(stderr, "no %s\n", #name); return 1; }

/* argv: library guid resources n_steps reps nu vr_u0 nx vr_x0 amp[nu] */
int main(int argc, char** argv) {
  void* lib;
  fmi2Component c;
  fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
  int n, reps, nu, nx, i, k, r, mode;
  unsigned vr_u0, vr_x0;
  fmi2ValueReference vr_u[64], vr_x[128];
  double amp[64], u[64], x[128], best[2] = {1e30, 1e30};
  if (argc < 10) { fprintf(stderr, "usage\n"); return 2; }
  n = atoi(argv[4]); reps = atoi(argv[5]); nu = atoi(argv[6]); vr_u0 = (unsigned)atoi(argv[7]);
  nx = atoi(argv[8]); vr_x0 = (unsigned)atoi(argv[9]);
  if (argc < 10 + nu || nu > 64 || nx > 128) { fprintf(stderr, "bad arguments\n"); return 2; }
  for (i = 0; i < nu; ++i) { amp[i] = atof(argv[10 + i]); vr_u[i] = vr_u0 + i; }
  for (i = 0; i < nx; ++i) vr_x[i] = vr_x0 + i;
  lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 1; }
  {
    LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2GetReal) LOAD(fmi2DoStep)
    LOAD(fmi2Reset) LOAD(fmi2Terminate) LOAD(fmi2FreeInstance)
    c = fmi2Instantiate("bench", fmi2CoSimulation, argv[2], argv[3], &cb, fmi2False, fmi2False);
    if (!c) { fprintf(stderr, "instantiation failed\n"); return 1; }
    for (mode = 0; mode < 2; ++mode) {   /* 0: doStep alone (constant u); 1: set u, doStep, get x */
      for (r = 0; r < reps; ++r) {
        double t0, t1, t;
        if (fmi2Reset(c) || fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) ||
            fmi2EnterInitializationMode(c) || fmi2ExitInitializationMode(c)) return 1;
        for (i = 0; i < nu; ++i) u[i] = 0.5 * amp[i];
        if (fmi2SetReal(c, vr_u, nu, u)) return 1;
        t0 = now();
        for (k = 0; k < n; ++k) {
          t = k * 1e-3; /* as the Python side computes its inputs */
          if (mode == 1) {
            for (i = 0; i < nu; ++i) u[i] = amp[i] * sin((0.4 + 0.3 * i) * t + 0.9 * i);
            fmi2SetReal(c, vr_u, nu, u);
          }
          if (fmi2DoStep(c, t, 1e-3, fmi2True) != fmi2OK) { fprintf(stderr, "doStep failed\n"); return 1; }
          if (mode == 1) fmi2GetReal(c, vr_x, nx, x);
        }
        t1 = now();
        if (t1 - t0 < best[mode]) best[mode] = t1 - t0;
      }
      fmi2GetReal(c, vr_x, nx, x);
      printf("mode%d_us %.6f\n", mode, best[mode] / n * 1e6);
      printf("mode%d_x", mode);
      for (i = 0; i < nx; ++i) printf(" %.17g", x[i]);
      printf("\n");
    }
    fmi2Terminate(c);
    fmi2FreeInstance(c);
  }
  dlclose(lib);
  return 0;
}
"""


def best_of(fn, runs: int) -> float:
    best = np.inf
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def inputs(robot, t):
    k = np.arange(robot.nu)
    return 0.3 * robot.actuator_limits * np.sin((0.4 + 0.3 * k) * t + 0.9 * k)


def c_host(robot, fmu_path: Path, work: Path, n_steps: int, reps: int) -> dict[str, float]:
    unzip = Path(extract(str(fmu_path), unzipdir=work / "unzipped"))
    md = read_model_description(str(fmu_path))
    lib = next((unzip / "binaries").glob("*/*"))
    names = {v.name: v.valueReference for v in md.modelVariables}
    vr_u0 = names[f"u_{robot.actuator_names[0]}"]
    vr_x0 = names[f"q_{robot.coordinate_names[0]}"]
    src = work / "host.c"
    src.write_text(HOST_C)
    exe = work / "host"
    cc = find_compiler()
    subprocess.run([*cc, "-O2", "-std=c99", "-D_POSIX_C_SOURCE=200112L", "-I", str(unzip / "sources"), str(src),
                    "-o", str(exe), "-ldl", "-lm"], check=True)
    amp = 0.3 * robot.actuator_limits
    args = [str(exe), str(lib), md.guid, (unzip / "resources").as_uri(), str(n_steps), str(reps), str(robot.nu),
            str(vr_u0), str(robot.nq + robot.nv), str(vr_x0), *[repr(float(a)) for a in amp]]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    vals = {}
    for line in out.splitlines():
        key, *rest = line.split()
        vals[key] = np.array([float(r) for r in rest]) if key.endswith("_x") else float(rest[0])
    # same answer as the Python plant (mode 1: time-varying inputs, ZOH at the 1 ms steps)
    x, h = np.concatenate([robot.home_configuration(), np.zeros(robot.nv)]), 0.0
    for k in range(n_steps):
        x, h = robot.integrate(x, inputs(robot, k * DT), DT, rtol=1e-10, atol=1e-12, h=h)
    gap = np.abs(vals["mode1_x"] - x).max()
    if gap > 1e-9:
        raise SystemExit(f"C host and Python plant disagree by {gap:.3e} after {n_steps} steps")
    return {"doStep": vals["mode0_us"], "step_io": vals["mode1_us"], "gap": gap}


def fmpy_figures(robot, fmu_path: Path, n_steps: int, runs: int) -> dict[str, float]:
    x0 = np.concatenate([robot.home_configuration(), np.zeros(robot.nv)])
    us = [inputs(robot, k * DT) for k in range(n_steps)]
    out = {}
    with FMUPlant(fmu_path) as plant:
        plant.initialize(x0)
        plant.set({f"u_{n}": 0.5 * a for n, a in zip(robot.actuator_names, 0.3 * robot.actuator_limits)})
        slave = plant.fmu

        def raw():
            plant.initialize(x0)
            t = 0.0
            for _ in range(n_steps):
                slave.doStep(t, DT)
                t += DT

        out["doStep"] = best_of(raw, runs) / n_steps * 1e6

        def cosim():
            plant.initialize(x0)
            plant.t = 0.0
            x = x0
            for u in us:
                x = plant.step(x, u, DT)
            return x

        out["step"] = best_of(cosim, runs) / n_steps * 1e6
        out["cosim_s"] = out["step"] * 1e-6 * n_steps * (T_SIM / (n_steps * DT))
    out["simulate_fmu_s"] = best_of(lambda: simulate_fmu(str(fmu_path), stop_time=T_SIM, step_size=DT,
                                                         output_interval=DT), max(1, runs // 2))
    return out


def python_plant(robot, n_steps: int, runs: int) -> float:
    x0 = np.concatenate([robot.home_configuration(), np.zeros(robot.nv)])
    us = [inputs(robot, k * DT) for k in range(n_steps)]

    def run():
        x, h = x0, 0.0
        for u in us:
            x, h = robot.integrate(x, u, DT, rtol=1e-10, atol=1e-12, h=h)

    return best_of(run, runs) / n_steps * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="pm_planar_3arm")
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = ap.parse_args()
    runs = 2 if args.quick else 5
    n_steps = int(round(T_SIM / DT))  # 15000
    robot = freeflyer.load_robot(args.robot)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        fmu2 = build_fmu(robot, work / "plant_fmi2.fmu", 2)
        fmu3 = build_fmu(robot, work / "plant_fmi3.fmu", 3)
        host = c_host(robot, fmu2, work, n_steps, runs)
        f2 = fmpy_figures(robot, fmu2, n_steps, runs)
        f3 = fmpy_figures(robot, fmu3, n_steps, runs)
    py = python_plant(robot, n_steps, runs)
    print(f"{robot.name}: {robot.nv} DOF, 1 ms communication steps, rtol 1e-10 atol 1e-12, "
          f"best of {runs} runs of {n_steps} steps")
    print(f"  C host (FMI 2.0), doStep alone               {host['doStep']:8.2f} us/step   (goal <= 5 us)")
    print(f"  C host (FMI 2.0), set u + doStep + get x     {host['step_io']:8.2f} us/step   "
          f"(final state vs Python plant {host['gap']:.1e})")
    for label, f in (("FMI 2.0", f2), ("FMI 3.0", f3)):
        print(f"  FMPy ({label}), FMU*Slave.doStep             {f['doStep']:8.2f} us/step")
        print(f"  FMPy ({label}), FMUPlant.step (set/do/get)    {f['step']:8.2f} us/step")
        print(f"  FMPy ({label}), 15 s co-simulation, FMUPlant  {f['cosim_s']:8.3f} s        (goal <= 0.5 s)")
        print(f"  FMPy ({label}), 15 s simulate_fmu (records)   {f['simulate_fmu_s']:8.3f} s")
    print(f"  Python plant, Robot.integrate                 {py:8.2f} us/step")


if __name__ == "__main__":
    main()
