"""The generated C itself, without Python: time of one forward-dynamics and one state-derivative
evaluation called from a C loop (the floor under robot.forward_dynamics from Python).

    python benchmarks/bench_c_floor.py
"""
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import freeflyer  # noqa: E402
from freeflyer.model import codegen  # noqa: E402

HARNESS = r"""
#include <stdio.h>
#include <time.h>
typedef long long int ff_int;
int ff_forward_dynamics(const double** arg, double** res, ff_int* iw, double* w, int mem);
int ff_forward_dynamics_work(ff_int*, ff_int*, ff_int*, ff_int*);
int ff_mass_matrix(const double** arg, double** res, ff_int* iw, double* w, int mem);
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(void) {
  static double q[64], v[64], u[64], p[512], out[4096], w[200000]; static ff_int iw[1000];
  const double* arg[16]; double* res[16];
  for (int i = 0; i < 64; ++i) { q[i] = 0.1 * i; v[i] = 0.01 * i; u[i] = 0.3; }
  q[3] = 0; q[4] = 0; q[5] = 0; q[6] = 1;
  P_INIT
  const int n = 200000;
  arg[0] = q; arg[1] = v; arg[2] = u; arg[3] = p; res[0] = out;
  double t0 = now();
  for (int k = 0; k < n; ++k) { v[0] = 1e-9 * k; ff_forward_dynamics(arg, res, iw, w, 0); }
  double t1 = now();
  arg[1] = p; res[0] = out;
  for (int k = 0; k < n; ++k) { q[0] = 1e-9 * k; ff_mass_matrix(arg, res, iw, w, 0); }
  double t2 = now();
  printf("%.3f %.3f %g\n", 1e6 * (t1 - t0) / n, 1e6 * (t2 - t1) / n, out[0]);
  return 0;
}
"""


def main():
    for name in ("pm_planar_3arm", "uy_3dof"):
        robot = freeflyer.load_robot(name)
        src = codegen.generate_source(robot.symbolic)
        p_init = " ".join(f"p[{i}] = {float(x)!r};" for i, x in enumerate(robot.parameters))
        with tempfile.TemporaryDirectory() as tmp:
            Path(tmp, "model.c").write_text(src)
            Path(tmp, "main.c").write_text(HARNESS.replace("P_INIT", p_init))
            exe = Path(tmp, "bench")
            subprocess.run(["cc", "-O2", "-fno-math-errno", str(Path(tmp, "model.c")), str(Path(tmp, "main.c")),
                            "-o", str(exe), "-lm"], check=True)
            fd_us, mm_us, _ = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
        print(f"{name:15s} generated C, called from C: forward dynamics {fd_us} us, mass matrix {mm_us} us")


if __name__ == "__main__":
    main()
