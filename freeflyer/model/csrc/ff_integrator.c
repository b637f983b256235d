/* Adaptive Dormand-Prince 5(4) integration of a CasADi-generated state derivative.
 *
 * Shared by the Python simulator (compiled next to the generated model) and by the FMU
 * (fmu/ compiles the same file), so both step the plant with one method.  This is a
 * numerical method only: the dynamics are the generated function passed in.
 *
 * Error control as Hairer, Norsett & Wanner, Solving ODEs I, II.4 (scaled RMS norm),
 * step factor 0.9 err^(-1/5) clipped to [0.2, 5]; FSAL.
 */
#include <math.h>
#include <string.h>

typedef long long int ff_int;
typedef int (*ff_casadi_fn)(const double** arg, double** res, ff_int* iw, double* w, int mem);

/* Scratch the generated code needs: its arg/res pointer arrays (sz_arg, sz_res entries,
 * beyond the first 3 / 1 used as scratch by compositions) and its iw, w work arrays. */
typedef struct {
  const double** arg;
  double** res;
  ff_int* iw;
  double* w;
} ff_casadi_mem;

/* The generated f(x, u, p) -> x_dot. */
static int ff_rhs(ff_casadi_fn f, const double* x, const double* u, const double* p, double* xdot,
                  const ff_casadi_mem* m) {
  m->arg[0] = x;
  m->arg[1] = u;
  m->arg[2] = p;
  m->res[0] = xdot;
  return f(m->arg, m->res, m->iw, m->w, 0);
}

/* Integrate x over [0, t_span] with constant u.
 * work: 9 * nx doubles; mem: the CasADi scratch of f (see ff_casadi_mem).
 * h_io: in, first trial step (<= 0: t_span); out, the next suggested step.
 * Returns 0 on success, 1 on a non-finite state, 2 on step-size underflow, 3 on too many steps,
 * 4 if f itself failed. */
int ff_dopri5(ff_casadi_fn f, int nx, const double* u, const double* p, double* x, double t_span,
              double rtol, double atol, double* h_io, int max_steps, double* work,
              const ff_casadi_mem* mem, int* n_steps) {
  static const double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  static const double a21 = 1.0 / 5;
  static const double a31 = 3.0 / 40, a32 = 9.0 / 40;
  static const double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  static const double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
  static const double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                      a65 = -5103.0 / 18656;
  static const double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
  static const double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                      e6 = 22.0 / 525, e7 = -1.0 / 40;
  double *k1 = work, *k2 = work + nx, *k3 = work + 2 * nx, *k4 = work + 3 * nx, *k5 = work + 4 * nx,
         *k6 = work + 5 * nx, *k7 = work + 6 * nx, *xs = work + 7 * nx, *xn = work + 8 * nx;
  double t = 0.0, h = (*h_io > 0.0 && *h_io < t_span) ? *h_io : t_span;
  int i, steps = 0;
  (void)c2; (void)c3; (void)c4; (void)c5;
  if (ff_rhs(f, x, u, p, k1, mem)) return 4;
  while (t < t_span) {
    int last = 0;
    double err = 0.0, h_try = h;
    if (steps++ >= max_steps) { *n_steps = steps; return 3; }
    if (t + h >= t_span * (1.0 - 1e-14)) { h = t_span - t; last = 1; }
    for (i = 0; i < nx; ++i) xs[i] = x[i] + h * a21 * k1[i];
    if (ff_rhs(f, xs, u, p, k2, mem)) return 4;
    for (i = 0; i < nx; ++i) xs[i] = x[i] + h * (a31 * k1[i] + a32 * k2[i]);
    if (ff_rhs(f, xs, u, p, k3, mem)) return 4;
    for (i = 0; i < nx; ++i) xs[i] = x[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    if (ff_rhs(f, xs, u, p, k4, mem)) return 4;
    for (i = 0; i < nx; ++i) xs[i] = x[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    if (ff_rhs(f, xs, u, p, k5, mem)) return 4;
    for (i = 0; i < nx; ++i)
      xs[i] = x[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    if (ff_rhs(f, xs, u, p, k6, mem)) return 4;
    for (i = 0; i < nx; ++i)
      xn[i] = x[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
    if (ff_rhs(f, xn, u, p, k7, mem)) return 4;
    for (i = 0; i < nx; ++i) {
      double ei = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
      double sc = atol + rtol * fmax(fabs(x[i]), fabs(xn[i]));
      if (!isfinite(xn[i])) return 1;
      err += (ei / sc) * (ei / sc);
    }
    err = sqrt(err / nx);
    if (err <= 1.0) {
      t = last ? t_span : t + h;
      memcpy(x, xn, sizeof(double) * nx);
      memcpy(k1, k7, sizeof(double) * nx);
    }
    {
      double fac = err > 0.0 ? 0.9 * pow(err, -0.2) : 5.0;
      fac = fac < 0.2 ? 0.2 : (fac > 5.0 ? 5.0 : fac);
      if (err <= 1.0 && last) { h = h_try > h ? h_try : h * fac; break; }
      h *= fac;
    }
    if (h < 1e-14 * t_span) { *n_steps = steps; return 2; }
  }
  *h_io = h;
  *n_steps = steps;
  return 0;
}
