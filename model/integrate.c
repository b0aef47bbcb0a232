/* integrate.c — RK4 and Dormand–Prince 5(4), no allocation. */
#include "model/integrate.h"

#include <errno.h>
#include <math.h>
#include <string.h>

const double integ_model_scale[MODEL_NX] = { 1e-3, 1e-1, 1e-3, 1e-1, 1e5, 1e5 };

int integ_model_rhs(double t, const double *x, double *dx, void *ctx)
{
	const struct integ_model_ctx *c = ctx;
	return model_deriv(c->p, t, x, c->u, dx);
}

static void axpy(double *out, const double *x, double a, const double *k, size_t n)
{
	for (size_t i = 0; i < n; i++)
		out[i] = x[i] + a * k[i];
}

int integ_rk4_step(integ_rhs_fn f, void *ctx, double t, double *x, size_t n, double h)
{
	double k1[INTEG_MAX_N], k2[INTEG_MAX_N], k3[INTEG_MAX_N], k4[INTEG_MAX_N];
	double y[INTEG_MAX_N];
	int rc;
	if (n > INTEG_MAX_N)
		return -EINVAL;
	if ((rc = f(t, x, k1, ctx)) < 0)
		return rc;
	axpy(y, x, 0.5 * h, k1, n);
	if ((rc = f(t + 0.5 * h, y, k2, ctx)) < 0)
		return rc;
	axpy(y, x, 0.5 * h, k2, n);
	if ((rc = f(t + 0.5 * h, y, k3, ctx)) < 0)
		return rc;
	axpy(y, x, h, k3, n);
	if ((rc = f(t + h, y, k4, ctx)) < 0)
		return rc;
	for (size_t i = 0; i < n; i++)
		x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
	return 0;
}

void integ_dp45_init(struct integ_dp45 *s, double rtol, double atol, double hmax)
{
	memset(s, 0, sizeof(*s));
	s->rtol = rtol;
	s->atol = atol;
	s->hmax = hmax;
	s->hmin = 1e-12;
	s->h = hmax < 1e-5 ? hmax : 1e-5;
}

/* Dormand–Prince 5(4) tableau (Hairer, Norsett, Wanner, Table II.5.2). */
static const double dp_c[7] = { 0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0 };
static const double dp_a[7][6] = {
	{ 0 },
	{ 1.0 / 5 },
	{ 3.0 / 40, 9.0 / 40 },
	{ 44.0 / 45, -56.0 / 15, 32.0 / 9 },
	{ 19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729 },
	{ 9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656 },
	{ 35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84 },
};
/* 5th-order weights are row 6 of dp_a; e = b5 - b4. */
static const double dp_e[7] = { 71.0 / 57600,	   0.0,	       -71.0 / 16695, 71.0 / 1920,
				-17253.0 / 339200, 22.0 / 525, -1.0 / 40 };

/* One trial step: y5 = 5th-order solution, returns scaled error norm in *err. */
static int dp_trial(integ_rhs_fn f, void *ctx, double t, const double *x, size_t n, double h,
		    const struct integ_dp45 *s, const double *scale, double *y5, double *err)
{
	double k[7][INTEG_MAX_N], y[INTEG_MAX_N];
	int rc;
	if ((rc = f(t, x, k[0], ctx)) < 0)
		return rc;
	for (int st = 1; st < 7; st++) {
		for (size_t i = 0; i < n; i++) {
			double acc = 0.0;
			for (int j = 0; j < st; j++)
				acc += dp_a[st][j] * k[j][i];
			y[i] = x[i] + h * acc;
		}
		if ((rc = f(t + dp_c[st] * h, y, k[st], ctx)) < 0)
			return rc;
	}
	memcpy(y5, y, n * sizeof(*y5));
	double e2 = 0.0;
	for (size_t i = 0; i < n; i++) {
		double e = 0.0;
		for (int st = 0; st < 7; st++)
			e += dp_e[st] * k[st][i];
		e *= h;
		double sc =
		    s->atol * (scale ? scale[i] : 1.0) + s->rtol * fmax(fabs(x[i]), fabs(y5[i]));
		e2 += (e / sc) * (e / sc);
	}
	*err = sqrt(e2 / (double)n);
	return 0;
}

int integ_dp45_advance(struct integ_dp45 *s, integ_rhs_fn f, void *ctx, double *t, double *x,
		       size_t n, const double *scale, double t_end)
{
	double y5[INTEG_MAX_N];
	if (n > INTEG_MAX_N)
		return -EINVAL;
	while (*t < t_end) {
		double h = fmin(fmin(s->h, s->hmax), t_end - *t);
		int clipped = h < fmin(s->h, s->hmax);
		double err;
		int rc = dp_trial(f, ctx, *t, x, n, h, s, scale, y5, &err);
		s->evals += 7;
		/* A failing rhs (e.g. a pressure driven negative by a too long
		 * step) is treated as a rejected step, not as an error. */
		if (rc < 0)
			err = 1e3;
		if (err <= 1.0) {
			*t = (h == t_end - *t) ? t_end : *t + h;
			memcpy(x, y5, n * sizeof(*x));
			s->accepted++;
		} else {
			s->rejected++;
		}
		double fac = err > 0.0 ? 0.9 * pow(err, -0.2) : 5.0;
		/* A step shortened to land on t_end says nothing about the
		 * step size the solution allows: keep the proposal. */
		if (!(clipped && err <= 1.0))
			s->h = h * fmin(5.0, fmax(0.2, fac));
		if (s->h < s->hmin)
			return rc < 0 ? rc : -ERANGE;
	}
	return 0;
}

static int run_interval(struct integ_model_ctx *ctx, struct integ_run *r, struct integ_dp45 *dp,
			double *t, double t_end)
{
	if (r->method == INTEG_DP45) {
		int rc = integ_dp45_advance(dp, integ_model_rhs, ctx, t, r->x, MODEL_NX,
					    integ_model_scale, t_end);
		r->evals = dp->evals;
		return rc;
	}
	long steps = lround((t_end - *t) / r->h);
	for (long i = 0; i < steps; i++) {
		int rc = integ_rk4_step(integ_model_rhs, ctx, *t, r->x, MODEL_NX, r->h);
		if (rc < 0)
			return rc;
		*t += r->h;
		r->evals += 4;
	}
	*t = t_end;
	return 0;
}

int integ_model_run(const struct model_params *p, const double u[MODEL_NU], struct integ_run *r)
{
	struct integ_model_ctx ctx = { .p = p, .u = { u[0], u[1] } };
	struct integ_dp45 dp;
	size_t ns = (size_t)lround(r->duration / r->dt);
	double t = 0.0;
	if (!(r->h > 0.0) || !(r->dt >= r->h) || !r->x1)
		return -EINVAL;
	/* RK4 takes whole steps per sample: a fractional ratio would stretch
	 * the time base of the record. */
	if (fabs(r->dt / r->h - round(r->dt / r->h)) > 1e-9)
		return -EINVAL;
	if (ns > r->cap)
		return -ENOSPC;
	integ_dp45_init(&dp, r->rtol, r->rtol, r->h);
	r->n = 0;
	r->evals = 0;
	for (size_t k = 0; k < ns; k++) {
		int rc = run_interval(&ctx, r, &dp, &t, (double)(k + 1) * r->dt);
		if (rc < 0)
			return rc;
		r->x1[k] = r->x[MODEL_X1];
		if (r->x2)
			r->x2[k] = r->x[MODEL_X2];
		r->n = k + 1;
	}
	return 0;
}
