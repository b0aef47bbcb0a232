/* integrate.h — fixed-step RK4 (real time) and adaptive Dormand–Prince 5(4)
 * (reference), allocation-free, for systems of at most INTEG_MAX_N states. */
#ifndef VIBRO_INTEGRATE_H
#define VIBRO_INTEGRATE_H

#include <stddef.h>

#include "model/model.h"

#define INTEG_MAX_N 8
/* Real-time step of the observer and of the plant [s] (docs/model.md):
 * 4 kHz, two steps per 2 kHz record sample, within 0.5 % in frequency and
 * 1 % in amplitude of the Dormand–Prince reference. */
#define INTEG_RT_STEP 2.5e-4

/* dx = f(t, x); returns 0 or a negative errno that aborts the step. */
typedef int (*integ_rhs_fn)(double t, const double *x, double *dx, void *ctx);

/* One classical RK4 step of size h, x updated in place.  0 or the rhs error
 * (x is then left unchanged). */
int integ_rk4_step(integ_rhs_fn f, void *ctx, double t, double *x, size_t n, double h);

struct integ_dp45 {
	double rtol, atol; /* error tolerances per component: atol + rtol*|x| */
	double h;	   /* next trial step (kept between calls) */
	double hmin, hmax; /* step limits */
	unsigned long accepted, rejected, evals;
};

/* Default tolerances for the reference solution of the vibroactuator. */
void integ_dp45_init(struct integ_dp45 *s, double rtol, double atol, double hmax);

/* Advance x from *t to t_end with error control; the last step lands on
 * t_end exactly.  0, -ERANGE if the step fell below hmin, or the rhs error.
 * atol applies per component scaled by scale[i] (NULL = 1): pressures and
 * lifts differ by 1e8, so one absolute tolerance cannot fit both. */
int integ_dp45_advance(struct integ_dp45 *s, integ_rhs_fn f, void *ctx, double *t, double *x,
		       size_t n, const double *scale, double t_end);

/* The vibroactuator model as an integ_rhs_fn: ctx points to this. */
struct integ_model_ctx {
	const struct model_params *p;
	double u[MODEL_NU]; /* supply pressures [Pa], held over a step */
};
int integ_model_rhs(double t, const double *x, double *dx, void *ctx);

/* Per-component scales of the model state for integ_dp45_advance. */
extern const double integ_model_scale[MODEL_NX];

/* ---- batch run of the model at constant supply, lifts recorded --------- */
enum integ_method { INTEG_RK4 = 0, INTEG_DP45 = 1 };

struct integ_run {
	enum integ_method method;
	double h;	 /* RK4 step [s] (also the DP45 maximum step) */
	double dt;	 /* sample period of the record [s], a multiple of h */
	double duration; /* simulated time [s] */
	double rtol;	 /* DP45 tolerance (atol = rtol scaled per component) */
	double *x1, *x2; /* caller buffers of cap samples each (x2 may be NULL) */
	size_t cap;
	size_t n;	     /* out: samples written */
	double x[MODEL_NX];  /* in: initial state (see model_rest_state), out: final */
	unsigned long evals; /* out: right-hand side evaluations */
};

/* Run from r->x at supply u for r->duration, recording x1, x2 every r->dt.
 * 0, -ENOSPC if cap is too small, or the integrator's error. */
int integ_model_run(const struct model_params *p, const double u[MODEL_NU], struct integ_run *r);
#endif
