/* Version-independent co-simulation core of the freeflyer plant FMU.
 *
 * fmi2_functions.c and fmi3_functions.c map the FMI 2.0 / 3.0 C API onto these calls; the core
 * holds one instance's variables and state, steps the plant with ff_dopri5 (the same
 * Dormand-Prince 5(4) file the Python simulator compiles) over the generated model (model.c),
 * and reports problems through the logger the wrapper passes in.  No global mutable data:
 * instances are independent.
 *
 * The variable layout (value references, kinds, start values, names) is the generated
 * ff_model_config.h, written by fmu/builder.py for one robot.
 */
#ifndef FF_FMU_H
#define FF_FMU_H

/* Every internal function of the FMU is hidden: only the fmi2* / fmi3* functions, declared
 * with FMI2_Export / FMI3_Export (visibility "default") by the standard headers included
 * before this one, are exported. Stated in the source, not as a compiler flag, so that a
 * binary rebuilt from sources/ (fmpy compile, an importer's own build) hides them too and two
 * FMUs loaded in one process never bind to each other's ff_* functions. No pop: it covers the
 * whole translation unit after this point (ff_integrator.c included by ff_fmu.c too). */
#include <math.h> /* the C library's declarations first: they keep their default visibility */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

/* glibc baseline: bind pow and memcpy to their oldest x86-64 versions (GLIBC_2.2.5) rather than
 * the ones a new toolchain picks (pow@GLIBC_2.29, memcpy@GLIBC_2.14), so the binary loads on
 * glibc >= 2.2.5 systems (RHEL 7/8 era).  Every other libc/libm symbol the FMU uses is already
 * GLIBC_2.2.5.  Same text in the head of model.c (fmu/builder.py).  Only when the builder asks
 * (-DFF_PIN_GLIBC_BASELINE, linking -lm): a rebuild that does not link libm cannot bind them. */
#if defined(FF_PIN_GLIBC_BASELINE) && defined(__GLIBC__) && defined(__x86_64__) && !defined(__ILP32__)
__asm__(".symver pow,pow@GLIBC_2.2.5");
__asm__(".symver memcpy,memcpy@GLIBC_2.2.5");
#endif

#include <stddef.h>

/* Kind of each Float64 value reference (ff_kind[] in ff_model_config.h). */
#define FF_K_TIME 0        /* independent variable */
#define FF_K_INPUT 1       /* u_<actuator> */
#define FF_K_OUT_STATE 2   /* q_<coordinate>, v_<velocity> */
#define FF_K_OUT_POSE 3    /* spacecraft position r0_*, attitude T0_* */
#define FF_K_OUT_EE 4      /* end-effector positions r_<ee>_* */
#define FF_K_OUT_MOMENTUM 5 /* linear P_*, angular L_* momentum */
#define FF_K_FIXED 6       /* initial state, masses and inertias */
#define FF_K_TUNABLE 7     /* integrator settings */
#define FF_K_CONSTANT 8    /* mass-property entries the model does not depend on */
#define FF_K_OUT_DERIV 9   /* der(q_*), der(v_*): the state derivatives (Model Exchange) */

#include "ff_model_config.h"

/* Same values as fmi2Status and fmi3Status. */
typedef enum { FF_OK = 0, FF_WARNING = 1, FF_DISCARD = 2, FF_ERROR = 3, FF_FATAL = 4 } ff_status;

typedef enum {
  FF_MODE_INSTANTIATED = 0,
  FF_MODE_INIT = 1,
  FF_MODE_STEP = 2,
  FF_MODE_TERMINATED = 3,
  FF_MODE_ERROR = 4
} ff_mode;

/* Log categories (bit mask), declared in modelDescription.xml in this order. */
#define FF_LOG_ERROR 1u
#define FF_LOG_WARNING 2u
#define FF_LOG_INFO 4u
#define FF_N_LOG_CATEGORIES 3
extern const char* const ff_log_category_names[FF_N_LOG_CATEGORIES];

/* The wrapper's logger: message is plain text (no format directives). */
typedef void (*ff_log_fn)(void* host, const char* instance_name, ff_status status, const char* category,
                          const char* message);
typedef void* (*ff_calloc_fn)(size_t n, size_t size);
typedef void (*ff_free_fn)(void* p);

typedef struct ff_instance ff_instance;

/* Instantiation; returns NULL (after logging) when memory is short. */
ff_instance* ff_new(const char* instance_name, void* host, ff_log_fn log, int logging_on,
                    ff_calloc_fn calloc_fn, ff_free_fn free_fn);
void ff_free(ff_instance* c);
void* ff_host(const ff_instance* c);
ff_status ff_set_debug_logging(ff_instance* c, int logging_on, size_t n_categories, const char* const categories[]);

/* Logs (errors and warnings always, info only with logging on) and returns status. */
ff_status ff_log(ff_instance* c, ff_status status, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
ff_status ff_unsupported(ff_instance* c, const char* function);

/* Life cycle. */
ff_status ff_setup(ff_instance* c, int tolerance_defined, double tolerance, double start_time);
ff_status ff_enter_init(ff_instance* c);
ff_status ff_exit_init(ff_instance* c);
ff_status ff_terminate(ff_instance* c);
ff_status ff_reset(ff_instance* c);
ff_mode ff_get_mode(const ff_instance* c);
double ff_time(const ff_instance* c);

/* Values by value reference (Float64: 0 .. FF_N_REAL-1; Int32: FF_VR_MAX_STEPS). */
ff_status ff_get_real(ff_instance* c, const unsigned int vr[], size_t n, double value[]);
ff_status ff_set_real(ff_instance* c, const unsigned int vr[], size_t n, const double value[]);
ff_status ff_get_int(ff_instance* c, const unsigned int vr[], size_t n, int value[]);
ff_status ff_set_int(ff_instance* c, const unsigned int vr[], size_t n, const int value[]);
/* Error unless n == 0: for the variable types this model has none of. */
ff_status ff_no_variables(ff_instance* c, const char* type_name, const unsigned int vr[], size_t n);

/* Advance from t to t + dt with the inputs held constant. */
ff_status ff_do_step(ff_instance* c, double t, double dt);

/* Model Exchange (the same instance type; ff_set_model_exchange at instantiation).  The
 * continuous states are x = (q, v) in the q_*, v_* order; their derivatives der(q_*), der(v_*). */
void ff_set_model_exchange(ff_instance* c, int model_exchange);
int ff_is_model_exchange(const ff_instance* c);
ff_status ff_me_set_time(ff_instance* c, double t);
ff_status ff_me_set_states(ff_instance* c, const double x[], size_t n);
ff_status ff_me_get_states(ff_instance* c, double x[], size_t n);
ff_status ff_me_get_derivatives(ff_instance* c, double dx[], size_t n);
ff_status ff_me_get_nominals(ff_instance* c, double nominals[], size_t n);
size_t ff_me_n_states(void);

/* Directional (forward) and adjoint (reverse) derivatives of the unknowns (der(*), q_*, v_*, the
 * pose and momentum outputs) with respect to the knowns (the states q_*, v_* and the inputs u_*),
 * from the generated derivative code (ff_fmu_jvp / ff_fmu_vjp): sensitivity = J seed (nUnknown)
 * or sensitivity = J^T seed (nKnown). */
ff_status ff_directional(ff_instance* c, const unsigned int unknowns[], size_t n_unknown, const unsigned int knowns[],
                         size_t n_known, const double seed[], double sensitivity[]);
ff_status ff_adjoint(ff_instance* c, const unsigned int unknowns[], size_t n_unknown, const unsigned int knowns[],
                     size_t n_known, const double seed[], double sensitivity[]);

/* FMU state snapshots (get/set/free, serialization). */
ff_status ff_get_state(ff_instance* c, void** state);
ff_status ff_set_state(ff_instance* c, const void* state);
ff_status ff_free_state(ff_instance* c, void** state);
size_t ff_serialized_size(void);
ff_status ff_serialize(ff_instance* c, const void* state, unsigned char* buffer, size_t size);
ff_status ff_deserialize(ff_instance* c, const unsigned char* buffer, size_t size, void** state);

#endif
