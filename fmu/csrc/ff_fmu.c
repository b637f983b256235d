/* Co-simulation core of the freeflyer plant FMU (see ff_fmu.h).
 *
 * State x = (q, v) is advanced by ff_dopri5 -- the integrator file of the Python simulator,
 * included below so that its declarations are the real ones -- over ff_state_derivative, the
 * generated model (model.c).  Outputs are evaluated lazily from x when a tool asks for them.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#define FF_WITH_TABLES
#include "ff_fmu.h"

#include "ff_integrator.c" /* ff_dopri5, ff_casadi_mem, ff_int: shared with the Python plant */

#define FF_NX (FF_NQ + FF_NV)

/* Generated model functions (model.c, CasADi); every one takes the mass properties p last. */
typedef int (*ff_work_fn)(ff_int* sz_arg, ff_int* sz_res, ff_int* sz_iw, ff_int* sz_w);
int ff_state_derivative(const double** arg, double** res, ff_int* iw, double* w, int mem);
int ff_state_derivative_work(ff_int* sz_arg, ff_int* sz_res, ff_int* sz_iw, ff_int* sz_w);
int ff_body_poses(const double** arg, double** res, ff_int* iw, double* w, int mem);
int ff_body_poses_work(ff_int* sz_arg, ff_int* sz_res, ff_int* sz_iw, ff_int* sz_w);
int ff_end_effector_poses(const double** arg, double** res, ff_int* iw, double* w, int mem);
int ff_end_effector_poses_work(ff_int* sz_arg, ff_int* sz_res, ff_int* sz_iw, ff_int* sz_w);
int ff_momentum(const double** arg, double** res, ff_int* iw, double* w, int mem);
int ff_momentum_work(ff_int* sz_arg, ff_int* sz_res, ff_int* sz_iw, ff_int* sz_w);
int ff_fmu_jvp(const double** arg, double** res, ff_int* iw, double* w, int mem);
int ff_fmu_jvp_work(ff_int* sz_arg, ff_int* sz_res, ff_int* sz_iw, ff_int* sz_w);
int ff_fmu_vjp(const double** arg, double** res, ff_int* iw, double* w, int mem);
int ff_fmu_vjp_work(ff_int* sz_arg, ff_int* sz_res, ff_int* sz_iw, ff_int* sz_w);

const char* const ff_log_category_names[FF_N_LOG_CATEGORIES] = {"logStatusError", "logStatusWarning",
                                                                "logStatusInfo"};

/* Output groups (bit mask of what is up to date). */
#define FF_G_STATE 1u
#define FF_G_POSE 2u
#define FF_G_EE 4u
#define FF_G_MOMENTUM 8u
#define FF_G_DERIV 16u
#define FF_NZ (FF_NX + FF_NY) /* z = (x_dot, y): what ff_fmu_jvp differentiates */

/* Everything an FMU state snapshot holds. */
typedef struct {
  double r[FF_N_REAL]; /* Float64 variables by value reference */
  double x[FF_NX];     /* plant state (q, v) */
  double h;            /* integrator's next trial step, carried between doSteps (as the Python plant) */
  double time;
  double start_time;
  int max_steps;
  int saturate; /* saturate_inputs: clip u to +-ff_u_limit in doStep */
  int mode;
  unsigned valid; /* FF_G_* output groups up to date with x */
} ff_snapshot;

struct ff_instance {
  ff_snapshot s;
  char* name;
  void* host;
  ff_log_fn log;
  int logging_on;
  unsigned categories;
  ff_calloc_fn calloc_fn;
  ff_free_fn free_fn;
  /* The importer's tolerance (setupExperiment / enterInitializationMode), applied to rtol at
   * exitInitializationMode: after every start value, so that it overrides rtol in FMI 2 and FMI 3
   * alike (FMI 2 sets start values after setupExperiment, FMI 3 before enterInitializationMode). */
  int tolerance_defined;
  double tolerance;
  /* CasADi scratch, sized for the largest of the four functions */
  ff_casadi_mem mem;
  void* scratch;
  /* integrator work and output buffers */
  double x_try[FF_NX];
  double u_applied[FF_NU];
  int model_exchange;
  double seed_x[FF_NX], seed_u[FF_NU], seed_z[FF_NZ], sens_z[FF_NZ], sens_x[FF_NX], sens_u[FF_NU];
  double work[9 * FF_NX];
  double body_pos[3 * FF_NBODY], body_rot[9 * FF_NBODY];
  double ee_pos[3 * FF_NEE_ALLOC], ee_rot[9 * FF_NEE_ALLOC];
  double p_lin[3], l_ang[3];
};

static const char* mode_name(int mode) {
  switch (mode) {
    case FF_MODE_INSTANTIATED: return "instantiated (not initialized)";
    case FF_MODE_INIT: return "in initialization mode";
    case FF_MODE_STEP: return "in step mode";
    case FF_MODE_TERMINATED: return "terminated";
    default: return "in the error state after a failed call (reset it, or restore an FMU state)";
  }
}

/* ------------------------------------------------------------------------------- logging */

ff_status ff_log(ff_instance* c, ff_status status, const char* fmt, ...) {
  char buf[1024];
  va_list ap;
  unsigned bit = status >= FF_ERROR ? FF_LOG_ERROR : (status == FF_WARNING ? FF_LOG_WARNING : FF_LOG_INFO);
  const char* category = ff_log_category_names[status >= FF_ERROR ? 0 : (status == FF_WARNING ? 1 : 2)];
  if (!c || !c->log) return status;
  /* Errors and warnings always reach the importer; info only with debug logging on. */
  if (bit == FF_LOG_INFO && !(c->logging_on && (c->categories & FF_LOG_INFO))) return status;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  c->log(c->host, c->name, status, category, buf);
  return status;
}

ff_status ff_unsupported(ff_instance* c, const char* function) {
  return ff_log(c, FF_ERROR, "%s is not supported by this FMU (no events, no clocks)",
                function);
}

ff_status ff_set_debug_logging(ff_instance* c, int logging_on, size_t n_categories,
                               const char* const categories[]) {
  size_t i;
  int k;
  unsigned mask = 0;
  if (n_categories > 0 && !categories) return ff_log(c, FF_ERROR, "setDebugLogging: categories is NULL");
  for (i = 0; i < n_categories; ++i) {
    int found = 0;
    for (k = 0; k < FF_N_LOG_CATEGORIES; ++k)
      if (categories[i] && strcmp(categories[i], ff_log_category_names[k]) == 0) {
        mask |= 1u << k;
        found = 1;
      }
    if (!found)
      return ff_log(c, FF_ERROR, "setDebugLogging: unknown log category \"%s\" (have logStatusError, "
                    "logStatusWarning, logStatusInfo)", categories[i] ? categories[i] : "(null)");
  }
  c->logging_on = logging_on ? 1 : 0;
  c->categories = n_categories ? mask : (FF_LOG_ERROR | FF_LOG_WARNING | FF_LOG_INFO);
  return FF_OK;
}

/* --------------------------------------------------------------------------- life cycle */

static void load_start_values(ff_snapshot* s) {
  memcpy(s->r, ff_start, sizeof s->r);
  memcpy(s->x, s->r + FF_VR_Q0, sizeof(double) * FF_NQ);
  memcpy(s->x + FF_NQ, s->r + FF_VR_V0, sizeof(double) * FF_NV);
  s->h = 0.0;
  s->time = s->start_time = 0.0;
  s->r[0] = 0.0;
  s->max_steps = FF_MAX_STEPS_START;
  s->saturate = FF_SATURATE_START;
  s->mode = FF_MODE_INSTANTIATED;
  s->valid = 0;
}

static void scratch_size(ff_work_fn f, ff_int sz[4]) {
  ff_int a = 0, r = 0, iw = 0, w = 0;
  f(&a, &r, &iw, &w);
  if (a > sz[0]) sz[0] = a;
  if (r > sz[1]) sz[1] = r;
  if (iw > sz[2]) sz[2] = iw;
  if (w > sz[3]) sz[3] = w;
}

ff_instance* ff_new(const char* instance_name, void* host, ff_log_fn log, int logging_on,
                    ff_calloc_fn calloc_fn, ff_free_fn free_fn) {
  ff_instance* c;
  ff_int sz[4] = {3, 2, 1, 1}; /* at least the arguments / results the core passes */
  size_t n_name, bytes;
  char* block;
  const char* name = instance_name ? instance_name : "";
  c = (ff_instance*)calloc_fn(1, sizeof(ff_instance));
  if (!c) {
    if (log) log(host, name, FF_ERROR, "logStatusError", "out of memory (instance)");
    return NULL;
  }
  c->host = host;
  c->log = log;
  c->logging_on = logging_on ? 1 : 0;
  c->categories = FF_LOG_ERROR | FF_LOG_WARNING | FF_LOG_INFO;
  c->calloc_fn = calloc_fn;
  c->free_fn = free_fn;
  n_name = strlen(name) + 1;
  c->name = (char*)calloc_fn(n_name, 1);
  scratch_size(ff_state_derivative_work, sz);
  scratch_size(ff_body_poses_work, sz);
  scratch_size(ff_end_effector_poses_work, sz);
  scratch_size(ff_momentum_work, sz);
  scratch_size(ff_fmu_jvp_work, sz);
  scratch_size(ff_fmu_vjp_work, sz);
  if (sz[0] < 5) sz[0] = 5;
  bytes = sizeof(double*) * (size_t)(sz[0] + sz[1]) + sizeof(ff_int) * (size_t)sz[2] + sizeof(double) * (size_t)sz[3];
  c->scratch = calloc_fn(1, bytes);
  if (!c->name || !c->scratch) {
    if (log) log(host, name, FF_ERROR, "logStatusError", "out of memory (model work arrays)");
    if (c->name) free_fn(c->name);
    if (c->scratch) free_fn(c->scratch);
    free_fn(c);
    return NULL;
  }
  memcpy(c->name, name, n_name);
  /* w (doubles) first, then the pointer arrays and iw: every part stays aligned */
  block = (char*)c->scratch;
  c->mem.w = (double*)block;
  block += sizeof(double) * (size_t)sz[3];
  c->mem.arg = (const double**)(void*)block;
  block += sizeof(double*) * (size_t)sz[0];
  c->mem.res = (double**)(void*)block;
  block += sizeof(double*) * (size_t)sz[1];
  c->mem.iw = (ff_int*)(void*)block;
  load_start_values(&c->s);
  return c;
}

void ff_free(ff_instance* c) {
  if (!c) return;
  c->free_fn(c->scratch);
  c->free_fn(c->name);
  c->free_fn(c);
}

void* ff_host(const ff_instance* c) { return c ? c->host : NULL; }
ff_mode ff_get_mode(const ff_instance* c) { return (ff_mode)c->s.mode; }
double ff_time(const ff_instance* c) { return c->s.time; }

ff_status ff_setup(ff_instance* c, int tolerance_defined, double tolerance, double start_time) {
  if (c->s.mode != FF_MODE_INSTANTIATED)
    return ff_log(c, FF_ERROR, "setupExperiment: only allowed after instantiation (the FMU is %s)",
                  mode_name(c->s.mode));
  if (!isfinite(start_time)) return ff_log(c, FF_ERROR, "startTime = %g is not finite", start_time);
  c->s.start_time = c->s.time = c->s.r[0] = start_time;
  c->tolerance_defined = 0;
  if (tolerance_defined) {
    if (!(tolerance > 0.0) || !isfinite(tolerance))
      return ff_log(c, FF_ERROR, "tolerance = %g: must be > 0", tolerance);
    c->tolerance_defined = 1;
    c->tolerance = tolerance;
  }
  return FF_OK;
}

ff_status ff_enter_init(ff_instance* c) {
  if (c->s.mode != FF_MODE_INSTANTIATED)
    return ff_log(c, FF_ERROR, "enterInitializationMode: the FMU is %s", mode_name(c->s.mode));
  c->s.mode = FF_MODE_INIT;
  c->s.valid = 0;
  return FF_OK;
}

/* rtol, atol, h_max, max_steps: checked at exitInitializationMode and before every step
 * (they are tunable). */
static ff_status check_tunables(ff_instance* c) {
  const double* r = c->s.r;
  if (!(r[FF_VR_RTOL] > 0.0) || !isfinite(r[FF_VR_RTOL]))
    return ff_log(c, FF_ERROR, "rtol = %g: must be > 0", r[FF_VR_RTOL]);
  if (!(r[FF_VR_ATOL] > 0.0) || !isfinite(r[FF_VR_ATOL]))
    return ff_log(c, FF_ERROR, "atol = %g: must be > 0", r[FF_VR_ATOL]);
  if (!(r[FF_VR_HMAX] >= 0.0) || !isfinite(r[FF_VR_HMAX]))
    return ff_log(c, FF_ERROR, "h_max = %g: must be >= 0 (0: no limit)", r[FF_VR_HMAX]);
  if (c->s.max_steps < 1) return ff_log(c, FF_ERROR, "max_steps = %d: must be >= 1", c->s.max_steps);
  return FF_OK;
}

/* Principal moments (ascending) of the symmetric tensor [[a, d, e], [d, b, f], [e, f, c]]
 * (closed form for symmetric 3x3 matrices: trigonometric solution of the characteristic cubic). */
static void principal_moments(double a, double b, double c, double d, double e, double f, double m[3]) {
  double p1 = d * d + e * e + f * f, q = (a + b + c) / 3.0, p2, p, r, phi, t;
  if (p1 == 0.0) {
    m[0] = a, m[1] = b, m[2] = c;
  } else {
    double ba, bb, bc, det;
    p2 = (a - q) * (a - q) + (b - q) * (b - q) + (c - q) * (c - q) + 2.0 * p1;
    p = sqrt(p2 / 6.0);
    ba = (a - q) / p, bb = (b - q) / p, bc = (c - q) / p;
    det = ba * (bb * bc - (f / p) * (f / p)) - (d / p) * ((d / p) * bc - (f / p) * (e / p)) +
          (e / p) * ((d / p) * (f / p) - bb * (e / p));
    r = det / 2.0;
    r = r < -1.0 ? -1.0 : (r > 1.0 ? 1.0 : r);
    phi = acos(r) / 3.0;
    m[2] = q + 2.0 * p * cos(phi);
    m[0] = q + 2.0 * p * cos(phi + 2.0943951023931957); /* + 2 pi / 3 */
    m[1] = 3.0 * q - m[0] - m[2];
  }
  /* ascending */
  if (m[0] > m[1]) t = m[0], m[0] = m[1], m[1] = t;
  if (m[1] > m[2]) t = m[1], m[1] = m[2], m[2] = t;
  if (m[0] > m[1]) t = m[0], m[0] = m[1], m[1] = t;
}

/* Body b's inertia must be physical, as the robot YAML reader requires: a tensor that is positive
 * definite and whose principal moments satisfy the triangle inequality (I1 + I2 >= I3).  Only
 * when the model depends on the whole tensor (spatial robots); a planar model depends on Izz
 * alone (the in-plane entries are constants), which must then be > 0. */
static ff_status check_inertia(ff_instance* c, int b) {
  int k0 = FF_VR_P + 7 * b, i, all_fixed = 1;
  const double* pb = c->s.r + k0;
  double m[3], scale = 0.0;
  for (i = 1; i < 7; ++i) {
    if (ff_kind[k0 + i] != FF_K_FIXED) all_fixed = 0;
    if (fabs(pb[i]) > scale) scale = fabs(pb[i]);
  }
  if (!all_fixed) {
    for (i = 1; i < 7; ++i)
      if ((i == 1 || i == 4 || i == 6) && ff_kind[k0 + i] == FF_K_FIXED && !(pb[i] > 0.0))
        return ff_log(c, FF_ERROR, "%s = %g: a principal moment of inertia must be > 0", ff_name[k0 + i], pb[i]);
    return FF_OK;
  }
  /* pb: m, Ixx, Ixy, Ixz, Iyy, Iyz, Izz */
  principal_moments(pb[1], pb[4], pb[6], pb[2], pb[3], pb[5], m);
  if (!(m[0] > 1e-12 * scale))
    return ff_log(c, FF_ERROR, "%s..%s: the inertia tensor is not positive definite (principal moments %g, %g, %g)",
                  ff_name[k0 + 1], ff_name[k0 + 6], m[0], m[1], m[2]);
  if (m[0] + m[1] < m[2] * (1.0 - 1e-12))
    return ff_log(c, FF_ERROR, "%s..%s: principal moments %g, %g, %g violate the triangle inequality (I1 + I2 >= I3)",
                  ff_name[k0 + 1], ff_name[k0 + 6], m[0], m[1], m[2]);
  return FF_OK;
}

ff_status ff_exit_init(ff_instance* c) {
  int i, b;
  ff_status status = FF_OK;
  const double* r = c->s.r;
  if (c->s.mode != FF_MODE_INIT)
    return ff_log(c, FF_ERROR, "exitInitializationMode: the FMU is %s, not in initialization mode",
                  mode_name(c->s.mode));
  for (i = FF_VR_Q0; i < FF_VR_V0 + FF_NV; ++i)
    if (!isfinite(r[i])) {
      c->s.mode = FF_MODE_ERROR;
      return ff_log(c, FF_ERROR, "%s = %g: the initial state must be finite", ff_name[i], r[i]);
    }
  for (b = 0; b < FF_NBODY; ++b) {
    const double* pb = r + FF_VR_P + 7 * b;
    if (!(pb[0] > 0.0) || !isfinite(pb[0])) {
      c->s.mode = FF_MODE_ERROR;
      return ff_log(c, FF_ERROR, "%s = %g: a mass must be > 0", ff_name[FF_VR_P + 7 * b], pb[0]);
    }
    for (i = 1; i < 7; ++i)
      if (!isfinite(pb[i]) || ((i == 1 || i == 4 || i == 6) && pb[i] < 0.0)) {
        c->s.mode = FF_MODE_ERROR;
        return ff_log(c, FF_ERROR, "%s = %g: inertia entries must be finite, moments >= 0",
                      ff_name[FF_VR_P + 7 * b + i], pb[i]);
      }
    if (check_inertia(c, b) != FF_OK) {
      c->s.mode = FF_MODE_ERROR;
      return FF_ERROR;
    }
  }
  if (c->tolerance_defined) {
    c->s.r[FF_VR_RTOL] = c->tolerance;
    ff_log(c, FF_OK, "rtol = %g from the experiment's tolerance", c->tolerance);
  }
  if (check_tunables(c) != FF_OK) {
    c->s.mode = FF_MODE_ERROR;
    return FF_ERROR;
  }
  memcpy(c->s.x, r + FF_VR_Q0, sizeof(double) * FF_NQ);
  memcpy(c->s.x + FF_NQ, r + FF_VR_V0, sizeof(double) * FF_NV);
#if FF_QUAT >= 0
  {
    double* quat = c->s.x + FF_QUAT;
    double norm = sqrt(quat[0] * quat[0] + quat[1] * quat[1] + quat[2] * quat[2] + quat[3] * quat[3]);
    if (!(norm > 1e-6)) {
      c->s.mode = FF_MODE_ERROR;
      return ff_log(c, FF_ERROR, "the initial attitude quaternion %s..%s has norm %g: give a unit quaternion",
                    ff_name[FF_VR_Q0 + FF_QUAT], ff_name[FF_VR_Q0 + FF_QUAT + 3], norm);
    }
    if (fabs(norm - 1.0) > 1e-12) {
      for (i = 0; i < 4; ++i) quat[i] /= norm;
      status = ff_log(c, FF_WARNING, "the initial attitude quaternion had norm %.17g; normalized", norm);
    }
  }
#endif
  c->s.h = 0.0;
  c->s.time = c->s.r[0] = c->s.start_time;
  c->s.valid = 0;
  c->s.mode = FF_MODE_STEP;
  return status;
}

ff_status ff_terminate(ff_instance* c) {
  if (c->s.mode == FF_MODE_INSTANTIATED)
    return ff_log(c, FF_ERROR, "terminate: the FMU has not been initialized");
  if (c->s.mode == FF_MODE_TERMINATED)
    return ff_log(c, FF_ERROR, "terminate: the FMU is already terminated (reset it or free it)");
  c->s.mode = FF_MODE_TERMINATED;
  return FF_OK;
}

ff_status ff_reset(ff_instance* c) {
  load_start_values(&c->s);
  c->tolerance_defined = 0;
  return FF_OK;
}

/* ------------------------------------------------------------------------------ outputs */

static int call2(int (*f)(const double**, double**, ff_int*, double*, int), ff_instance* c, const double* a0,
                 const double* a1, const double* a2, double* r0, double* r1) {
  c->mem.arg[0] = a0;
  c->mem.arg[1] = a1;
  c->mem.arg[2] = a2;
  c->mem.res[0] = r0;
  c->mem.res[1] = r1;
  return f(c->mem.arg, c->mem.res, c->mem.iw, c->mem.w, 0);
}

/* u as the model sees it: clipped to +-ff_u_limit with saturate_inputs = 1, as the closed loop
 * does; returns the index of a non-finite input, or -1. */
static int apply_inputs(ff_instance* c) {
  const double* u = c->s.r + FF_VR_U;
  int i;
  for (i = 0; i < FF_NU; ++i) {
    double lim = ff_u_limit[i];
    if (!isfinite(u[i])) return i;
    c->u_applied[i] = c->s.saturate ? (u[i] > lim ? lim : (u[i] < -lim ? -lim : u[i])) : u[i];
  }
  return -1;
}

/* Bring the output groups in `need` up to date with x. */
static ff_status refresh(ff_instance* c, unsigned need) {
  ff_snapshot* s = &c->s;
  const double* q = s->x;
  const double* v = s->x + FF_NQ;
  const double* p = s->r + FF_VR_P;
  int i, j;
  if (s->mode == FF_MODE_INSTANTIATED || s->mode == FF_MODE_INIT) {
    /* before exitInitializationMode the outputs follow the initial-state parameters */
    memcpy(s->x, s->r + FF_VR_Q0, sizeof(double) * FF_NQ);
    memcpy(s->x + FF_NQ, s->r + FF_VR_V0, sizeof(double) * FF_NV);
    s->valid = 0;
  }
  need &= ~s->valid;
  if (need & FF_G_STATE) memcpy(s->r + FF_VR_Q, s->x, sizeof(double) * FF_NX);
  if (need & FF_G_POSE) {
    /* body_poses: positions (n_body x 3), rotations (n_body x 9, each row a column-major 3x3),
     * both column-major; the spacecraft is body 0 */
    if (call2(ff_body_poses, c, q, p, NULL, c->body_pos, c->body_rot))
      return ff_log(c, FF_ERROR, "evaluation of the body poses failed");
    for (j = 0; j < 3; ++j) s->r[FF_VR_R0 + j] = c->body_pos[j * FF_NBODY];
    for (i = 0; i < 3; ++i)
      for (j = 0; j < 3; ++j) s->r[FF_VR_T0 + 3 * i + j] = c->body_rot[(3 * j + i) * FF_NBODY];
  }
  if (need & FF_G_EE) {
    if (call2(ff_end_effector_poses, c, q, p, NULL, c->ee_pos, c->ee_rot))
      return ff_log(c, FF_ERROR, "evaluation of the end-effector poses failed");
    for (i = 0; i < FF_NEE; ++i)
      for (j = 0; j < 3; ++j) s->r[FF_VR_EE + 3 * i + j] = c->ee_pos[j * FF_NEE + i];
  }
  if (need & FF_G_MOMENTUM) {
    if (call2(ff_momentum, c, q, v, p, c->p_lin, c->l_ang))
      return ff_log(c, FF_ERROR, "evaluation of the momentum failed");
    for (j = 0; j < 3; ++j) {
      s->r[FF_VR_PLIN + j] = c->p_lin[j];
      s->r[FF_VR_LANG + j] = c->l_ang[j];
    }
  }
  if (need & FF_G_DERIV) {
    int bad = apply_inputs(c);
    if (bad >= 0)
      return ff_log(c, FF_ERROR, "state derivatives at t = %.17g: input %s = %g is not finite", s->time,
                    ff_name[FF_VR_U + bad], s->r[FF_VR_U + bad]);
    if (call2(ff_state_derivative, c, s->x, c->u_applied, p, s->r + FF_VR_XDOT, NULL))
      return ff_log(c, FF_ERROR, "evaluation of the state derivative failed");
  }
  s->valid |= need & ~FF_G_DERIV; /* derivatives also depend on the inputs: evaluated every time */
  return FF_OK;
}

static unsigned group_of(int kind) {
  switch (kind) {
    case FF_K_OUT_STATE: return FF_G_STATE;
    case FF_K_OUT_POSE: return FF_G_POSE;
    case FF_K_OUT_EE: return FF_G_EE;
    case FF_K_OUT_MOMENTUM: return FF_G_MOMENTUM;
    case FF_K_OUT_DERIV: return FF_G_DERIV;
    default: return 0;
  }
}

/* ------------------------------------------------------------------------------- values */

ff_status ff_get_real(ff_instance* c, const unsigned int vr[], size_t n, double value[]) {
  size_t i;
  unsigned need = 0;
  if (n == 0) return FF_OK;
  if (!vr || !value) return ff_log(c, FF_ERROR, "getReal/getFloat64: NULL array");
  for (i = 0; i < n; ++i) {
    if (vr[i] >= FF_N_REAL) return ff_log(c, FF_ERROR, "get: %u is not a Float64 value reference", vr[i]);
    need |= group_of(ff_kind[vr[i]]);
  }
  if (need && refresh(c, need) != FF_OK) return FF_ERROR;
  for (i = 0; i < n; ++i) value[i] = vr[i] == 0 ? c->s.time : c->s.r[vr[i]];
  return FF_OK;
}

ff_status ff_set_real(ff_instance* c, const unsigned int vr[], size_t n, const double value[]) {
  size_t i;
  int mode = c->s.mode, fixed_changed = 0;
  if (n == 0) return FF_OK;
  if (!vr || !value) return ff_log(c, FF_ERROR, "setReal/setFloat64: NULL array");
  for (i = 0; i < n; ++i) { /* check all first: a refused call changes nothing */
    int kind;
    if (vr[i] >= FF_N_REAL) return ff_log(c, FF_ERROR, "set: %u is not a Float64 value reference", vr[i]);
    kind = ff_kind[vr[i]];
    if (kind == FF_K_TIME || group_of(kind) || kind == FF_K_CONSTANT)
      return ff_log(c, FF_ERROR, "%s cannot be set (%s)", ff_name[vr[i]],
                    kind == FF_K_TIME ? "the independent variable"
                    : kind == FF_K_CONSTANT ? "a constant: the model does not depend on it"
                                            : "an output");
    if (kind == FF_K_FIXED && mode != FF_MODE_INSTANTIATED && mode != FF_MODE_INIT)
      return ff_log(c, FF_ERROR, "%s is a fixed parameter: set it before exitInitializationMode, or reset "
                    "(the FMU is %s)", ff_name[vr[i]], mode_name(mode));
    if (mode == FF_MODE_TERMINATED || mode == FF_MODE_ERROR)
      return ff_log(c, FF_ERROR, "%s cannot be set: the FMU is %s", ff_name[vr[i]], mode_name(mode));
  }
  for (i = 0; i < n; ++i) {
    c->s.r[vr[i]] = value[i];
    if (ff_kind[vr[i]] == FF_K_FIXED) fixed_changed = 1;
  }
  if (fixed_changed) c->s.valid = 0;
  return FF_OK;
}

ff_status ff_get_int(ff_instance* c, const unsigned int vr[], size_t n, int value[]) {
  size_t i;
  if (n == 0) return FF_OK;
  if (!vr || !value) return ff_log(c, FF_ERROR, "getInteger/getInt32: NULL array");
  for (i = 0; i < n; ++i) {
    if (vr[i] != FF_VR_MAX_STEPS && vr[i] != FF_VR_SATURATE)
      return ff_log(c, FF_ERROR, "get: %u is not an integer value reference", vr[i]);
    value[i] = vr[i] == FF_VR_MAX_STEPS ? c->s.max_steps : c->s.saturate;
  }
  return FF_OK;
}

ff_status ff_set_int(ff_instance* c, const unsigned int vr[], size_t n, const int value[]) {
  size_t i;
  if (n == 0) return FF_OK;
  if (!vr || !value) return ff_log(c, FF_ERROR, "setInteger/setInt32: NULL array");
  for (i = 0; i < n; ++i) {
    if (vr[i] != FF_VR_MAX_STEPS && vr[i] != FF_VR_SATURATE)
      return ff_log(c, FF_ERROR, "set: %u is not an integer value reference", vr[i]);
    if (vr[i] == FF_VR_SATURATE && value[i] != 0 && value[i] != 1)
      return ff_log(c, FF_ERROR, "saturate_inputs = %d: must be 0 or 1", value[i]);
  }
  if (c->s.mode == FF_MODE_TERMINATED || c->s.mode == FF_MODE_ERROR)
    return ff_log(c, FF_ERROR, "integer parameters cannot be set: the FMU is %s", mode_name(c->s.mode));
  for (i = 0; i < n; ++i) {
    if (vr[i] == FF_VR_MAX_STEPS) c->s.max_steps = value[i];
    else c->s.saturate = value[i];
  }
  return FF_OK;
}

ff_status ff_no_variables(ff_instance* c, const char* type_name, const unsigned int vr[], size_t n) {
  if (n == 0) return FF_OK;
  return ff_log(c, FF_ERROR, "value reference %u: this FMU has no %s variables", vr ? vr[0] : 0u, type_name);
}

/* --------------------------------------------------------------------------------- step */

static const char* integrator_message(int code) {
  switch (code) {
    case 1: return "the state became non-finite";
    case 2: return "step size underflow";
    case 3: return "more than max_steps internal steps (raise max_steps or rtol/atol)";
    case 4: return "evaluation of the state derivative failed";
    default: return "unknown integrator failure";
  }
}

static ff_status step_error(ff_instance* c) {
  c->s.mode = FF_MODE_ERROR;
  return FF_ERROR;
}

ff_status ff_do_step(ff_instance* c, double t, double dt) {
  ff_snapshot* s = &c->s;
  const double* u = s->r + FF_VR_U;
  const double* p = s->r + FF_VR_P;
  double h = s->h, h_max, sub;

  int i, k, n_sub = 1, n_steps = 0, code;
  if (c->model_exchange) return ff_log(c, FF_ERROR, "doStep: this instance is a Model Exchange instance");
  if (s->mode != FF_MODE_STEP)
    return ff_log(c, FF_ERROR, "doStep: the FMU is %s, not in step mode", mode_name(s->mode));
  if (!(dt > 0.0) || !isfinite(dt)) {
    ff_log(c, FF_ERROR, "doStep: communicationStepSize = %g at t = %.17g; it must be > 0", dt, t);
    return step_error(c);
  }
  if (!isfinite(t) || fabs(t - s->time) > 1e-9 * (1.0 + fabs(s->time))) {
    ff_log(c, FF_ERROR, "doStep: currentCommunicationPoint = %.17g, but the FMU is at t = %.17g", t, s->time);
    return step_error(c);
  }
  for (i = 0; i < FF_NU; ++i)
    if (!isfinite(u[i])) {
      ff_log(c, FF_ERROR, "doStep at t = %.17g: input %s = %g is not finite", t, ff_name[FF_VR_U + i], u[i]);
      return step_error(c);
    }
  apply_inputs(c); /* the actuator limits, as the closed loop applies them (inputs checked finite above) */
  if (check_tunables(c) != FF_OK) return step_error(c);
  h_max = s->r[FF_VR_HMAX];
  if (h_max > 0.0 && dt > h_max) {
    if (dt / h_max > 1e7) {
      ff_log(c, FF_ERROR, "doStep: h_max = %g splits the step of %g s into more than 1e7 parts", h_max, dt);
      return step_error(c);
    }
    n_sub = (int)ceil(dt / h_max * (1.0 - 1e-12));
  }
  sub = dt / n_sub;
  memcpy(c->x_try, s->x, sizeof c->x_try); /* the state changes only when the whole step succeeds */
  for (k = 0; k < n_sub; ++k) {
    code = ff_dopri5(ff_state_derivative, FF_NX, c->u_applied, p, c->x_try, sub, s->r[FF_VR_RTOL], s->r[FF_VR_ATOL], &h,
                     s->max_steps, c->work, &c->mem, &n_steps);
    if (code) {
      ff_log(c, FF_ERROR, "doStep from t = %.17g over %g s: %s", t, dt, integrator_message(code));
      return step_error(c);
    }
  }
  memcpy(s->x, c->x_try, sizeof c->x_try);
  s->h = h;
  s->time = s->r[0] = t + dt;
  s->valid = 0;
  return FF_OK;
}

/* ----------------------------------------------------------------------- Model Exchange */

void ff_set_model_exchange(ff_instance* c, int model_exchange) { c->model_exchange = model_exchange ? 1 : 0; }
int ff_is_model_exchange(const ff_instance* c) { return c->model_exchange; }
size_t ff_me_n_states(void) { return FF_NX; }

static ff_status me_only(ff_instance* c, const char* what) {
  if (!c->model_exchange) return ff_log(c, FF_ERROR, "%s: only for Model Exchange instances", what);
  if (c->s.mode == FF_MODE_ERROR || c->s.mode == FF_MODE_TERMINATED)
    return ff_log(c, FF_ERROR, "%s: the FMU is %s", what, mode_name(c->s.mode));
  return FF_OK;
}

ff_status ff_me_set_time(ff_instance* c, double t) {
  if (me_only(c, "setTime") != FF_OK) return FF_ERROR;
  if (!isfinite(t)) return ff_log(c, FF_ERROR, "setTime: time = %g is not finite", t);
  c->s.time = c->s.r[0] = t;
  return FF_OK;
}

ff_status ff_me_set_states(ff_instance* c, const double x[], size_t n) {
  size_t i;
  if (me_only(c, "setContinuousStates") != FF_OK) return FF_ERROR;
  if (n != FF_NX || !x) return ff_log(c, FF_ERROR, "setContinuousStates: %lu states given, the FMU has %d",
                                      (unsigned long)n, FF_NX);
  if (c->s.mode != FF_MODE_STEP)
    return ff_log(c, FF_ERROR, "setContinuousStates: the FMU is %s", mode_name(c->s.mode));
  for (i = 0; i < n; ++i)
    if (!isfinite(x[i])) return ff_log(c, FF_ERROR, "setContinuousStates: %s = %g is not finite", ff_name[FF_VR_Q + i], x[i]);
  memcpy(c->s.x, x, sizeof(double) * FF_NX);
  c->s.valid = 0;
  return FF_OK;
}

ff_status ff_me_get_states(ff_instance* c, double x[], size_t n) {
  if (!c->model_exchange) return ff_log(c, FF_ERROR, "getContinuousStates: only for Model Exchange instances");
  if (n != FF_NX || !x) return ff_log(c, FF_ERROR, "getContinuousStates: %lu states asked, the FMU has %d",
                                      (unsigned long)n, FF_NX);
  if (refresh(c, FF_G_STATE) != FF_OK) return FF_ERROR;
  memcpy(x, c->s.x, sizeof(double) * FF_NX);
  return FF_OK;
}

ff_status ff_me_get_derivatives(ff_instance* c, double dx[], size_t n) {
  if (me_only(c, "getDerivatives") != FF_OK) return FF_ERROR;
  if (n != FF_NX || !dx) return ff_log(c, FF_ERROR, "getDerivatives: %lu derivatives asked, the FMU has %d",
                                       (unsigned long)n, FF_NX);
  if (refresh(c, FF_G_DERIV) != FF_OK) return FF_ERROR;
  memcpy(dx, c->s.r + FF_VR_XDOT, sizeof(double) * FF_NX);
  return FF_OK;
}

ff_status ff_me_get_nominals(ff_instance* c, double nominals[], size_t n) {
  size_t i;
  if (n != FF_NX || !nominals) return ff_log(c, FF_ERROR, "getNominalsOfContinuousStates: %lu asked, the FMU has %d",
                                             (unsigned long)n, FF_NX);
  for (i = 0; i < n; ++i) nominals[i] = 1.0;
  return FF_OK;
}

/* -------------------------------------------------------------- directional derivatives */

/* Unknown vr -> (0: index into z = (x_dot, y); 1: a state output, index into x); -1 if not an unknown. */
static int unknown_slot(unsigned int vr, int* is_state) {
  if (vr >= FF_VR_XDOT && vr < FF_VR_XDOT + FF_NX) return *is_state = 0, (int)(vr - FF_VR_XDOT);
  if (vr >= FF_VR_R0 && vr < FF_VR_R0 + FF_NY) return *is_state = 0, FF_NX + (int)(vr - FF_VR_R0);
  if (vr >= FF_VR_Q && vr < FF_VR_Q + FF_NX) return *is_state = 1, (int)(vr - FF_VR_Q);
  return -1;
}

/* Known vr -> (0: a state, index into x; 1: an input, index into u); -1 if not a known. */
static int known_slot(unsigned int vr, int* is_input) {
  if (vr >= FF_VR_Q && vr < FF_VR_Q + FF_NX) return *is_input = 0, (int)(vr - FF_VR_Q);
  if (vr >= FF_VR_U && vr < FF_VR_U + FF_NU) return *is_input = 1, (int)(vr - FF_VR_U);
  return -1;
}

static ff_status derivative_checks(ff_instance* c, const char* what, const unsigned int unknowns[], size_t n_unknown,
                                   const unsigned int knowns[], size_t n_known) {
  size_t i;
  int flag;
  if (c->s.mode == FF_MODE_INSTANTIATED || c->s.mode == FF_MODE_ERROR || c->s.mode == FF_MODE_TERMINATED)
    return ff_log(c, FF_ERROR, "%s: the FMU is %s", what, mode_name(c->s.mode));
  if ((n_unknown && !unknowns) || (n_known && !knowns)) return ff_log(c, FF_ERROR, "%s: NULL array", what);
  for (i = 0; i < n_unknown; ++i)
    if (unknown_slot(unknowns[i], &flag) < 0)
      return ff_log(c, FF_ERROR, "%s: value reference %u is not an unknown (der(*), q_*, v_*, pose and momentum "
                    "outputs)", what, unknowns[i]);
  for (i = 0; i < n_known; ++i)
    if (known_slot(knowns[i], &flag) < 0)
      return ff_log(c, FF_ERROR, "%s: value reference %u is not a known (the states q_*, v_* and inputs u_*)", what,
                    knowns[i]);
  if (refresh(c, FF_G_STATE) != FF_OK) return FF_ERROR;
  flag = apply_inputs(c);
  if (flag >= 0)
    return ff_log(c, FF_ERROR, "%s: input %s = %g is not finite", what, ff_name[FF_VR_U + flag],
                  c->s.r[FF_VR_U + flag]);
  return FF_OK;
}

/* d u_applied / d u: 0 for an input clipped at its limit, else 1 */
static double input_gain(ff_instance* c, int i) {
  double u = c->s.r[FF_VR_U + i];
  return c->s.saturate && fabs(u) > ff_u_limit[i] ? 0.0 : 1.0;
}

ff_status ff_directional(ff_instance* c, const unsigned int unknowns[], size_t n_unknown, const unsigned int knowns[],
                         size_t n_known, const double seed[], double sensitivity[]) {
  size_t i;
  int k, flag;
  const double* p = c->s.r + FF_VR_P;
  if (derivative_checks(c, "getDirectionalDerivative", unknowns, n_unknown, knowns, n_known) != FF_OK) return FF_ERROR;
  if ((n_known && !seed) || (n_unknown && !sensitivity)) return ff_log(c, FF_ERROR, "getDirectionalDerivative: NULL array");
  memset(c->seed_x, 0, sizeof c->seed_x);
  memset(c->seed_u, 0, sizeof c->seed_u);
  for (i = 0; i < n_known; ++i) {
    k = known_slot(knowns[i], &flag);
    if (flag) c->seed_u[k] += seed[i] * input_gain(c, k);
    else c->seed_x[k] += seed[i];
  }
  c->mem.arg[0] = c->s.x;
  c->mem.arg[1] = c->u_applied;
  c->mem.arg[2] = c->seed_x;
  c->mem.arg[3] = c->seed_u;
  c->mem.arg[4] = p;
  c->mem.res[0] = c->sens_z;
  if (ff_fmu_jvp(c->mem.arg, c->mem.res, c->mem.iw, c->mem.w, 0))
    return ff_log(c, FF_ERROR, "getDirectionalDerivative: evaluation failed");
  for (i = 0; i < n_unknown; ++i) {
    k = unknown_slot(unknowns[i], &flag);
    sensitivity[i] = flag ? c->seed_x[k] : c->sens_z[k];
  }
  return FF_OK;
}

ff_status ff_adjoint(ff_instance* c, const unsigned int unknowns[], size_t n_unknown, const unsigned int knowns[],
                     size_t n_known, const double seed[], double sensitivity[]) {
  size_t i;
  int k, flag;
  const double* p = c->s.r + FF_VR_P;
  if (derivative_checks(c, "getAdjointDerivative", unknowns, n_unknown, knowns, n_known) != FF_OK) return FF_ERROR;
  if ((n_unknown && !seed) || (n_known && !sensitivity)) return ff_log(c, FF_ERROR, "getAdjointDerivative: NULL array");
  memset(c->seed_z, 0, sizeof c->seed_z);
  memset(c->seed_x, 0, sizeof c->seed_x); /* the state outputs' direct part: d q_i / d q_i = 1 */
  for (i = 0; i < n_unknown; ++i) {
    k = unknown_slot(unknowns[i], &flag);
    if (flag) c->seed_x[k] += seed[i];
    else c->seed_z[k] += seed[i];
  }
  c->mem.arg[0] = c->s.x;
  c->mem.arg[1] = c->u_applied;
  c->mem.arg[2] = c->seed_z;
  c->mem.arg[3] = p;
  c->mem.res[0] = c->sens_x;
  c->mem.res[1] = c->sens_u;
  if (ff_fmu_vjp(c->mem.arg, c->mem.res, c->mem.iw, c->mem.w, 0))
    return ff_log(c, FF_ERROR, "getAdjointDerivative: evaluation failed");
  for (i = 0; i < n_known; ++i) {
    k = known_slot(knowns[i], &flag);
    sensitivity[i] = flag ? c->sens_u[k] * input_gain(c, k) : c->sens_x[k] + c->seed_x[k];
  }
  return FF_OK;
}

/* --------------------------------------------------------------------------- FMU states */

ff_status ff_get_state(ff_instance* c, void** state) {
  if (!state) return ff_log(c, FF_ERROR, "getFMUState: NULL pointer");
  if (!*state) {
    *state = c->calloc_fn(1, sizeof(ff_snapshot));
    if (!*state) return ff_log(c, FF_ERROR, "getFMUState: out of memory");
  }
  memcpy(*state, &c->s, sizeof(ff_snapshot));
  return FF_OK;
}

ff_status ff_set_state(ff_instance* c, const void* state) {
  if (!state) return ff_log(c, FF_ERROR, "setFMUState: NULL state");
  memcpy(&c->s, state, sizeof(ff_snapshot));
  return FF_OK;
}

ff_status ff_free_state(ff_instance* c, void** state) {
  if (state && *state) {
    c->free_fn(*state);
    *state = NULL;
  }
  return FF_OK;
}

/* Serialized form: "FFS1", the snapshot size (4 bytes), a hash of the instantiation token
 * (8 bytes), then the snapshot; only this build of this FMU on this platform reads it back. */
#define FF_SER_HEADER 16

static unsigned long long token_hash(void) {
  unsigned long long h = 1469598103934665603ull; /* FNV-1a */
  const unsigned char* s = (const unsigned char*)FF_INSTANTIATION_TOKEN;
  while (*s) h = (h ^ *s++) * 1099511628211ull;
  return h;
}

size_t ff_serialized_size(void) { return FF_SER_HEADER + sizeof(ff_snapshot); }

ff_status ff_serialize(ff_instance* c, const void* state, unsigned char* buffer, size_t size) {
  unsigned int n = (unsigned int)sizeof(ff_snapshot);
  unsigned long long hash = token_hash();
  if (!state || !buffer) return ff_log(c, FF_ERROR, "serializeFMUState: NULL pointer");
  if (size < ff_serialized_size())
    return ff_log(c, FF_ERROR, "serializeFMUState: buffer of %lu bytes, need %lu", (unsigned long)size,
                  (unsigned long)ff_serialized_size());
  memcpy(buffer, "FFS1", 4);
  memcpy(buffer + 4, &n, 4);
  memcpy(buffer + 8, &hash, 8);
  memcpy(buffer + FF_SER_HEADER, state, sizeof(ff_snapshot));
  return FF_OK;
}

ff_status ff_deserialize(ff_instance* c, const unsigned char* buffer, size_t size, void** state) {
  unsigned int n;
  unsigned long long hash;
  if (!buffer || !state) return ff_log(c, FF_ERROR, "deserializeFMUState: NULL pointer");
  if (size != ff_serialized_size() || memcmp(buffer, "FFS1", 4) != 0)
    return ff_log(c, FF_ERROR, "deserializeFMUState: not a state of this FMU (size %lu)", (unsigned long)size);
  memcpy(&n, buffer + 4, 4);
  memcpy(&hash, buffer + 8, 8);
  if (n != sizeof(ff_snapshot) || hash != token_hash())
    return ff_log(c, FF_ERROR, "deserializeFMUState: the state was saved by another FMU or build");
  if (!*state) {
    *state = c->calloc_fn(1, sizeof(ff_snapshot));
    if (!*state) return ff_log(c, FF_ERROR, "deserializeFMUState: out of memory");
  }
  memcpy(*state, buffer + FF_SER_HEADER, sizeof(ff_snapshot));
  return FF_OK;
}
