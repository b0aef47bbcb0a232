/* hold.c — PI outer loop with anti-windup and rate limit (see hold.h). */
#include "daemon/core/hold.h"

#include <errno.h>
#include <math.h>
#include <string.h>

static double clamp(double x, double lo, double hi)
{
	return x < lo ? lo : x > hi ? hi : x;
}

int hold_tune(double b, double tau_s, double kp_frac, struct hold_cfg *cfg)
{
	if (!cfg || !isfinite(b) || b == 0.0 || !(tau_s > 0.0) || !isfinite(tau_s) ||
	    !(kp_frac >= 0.0) || !isfinite(kp_frac))
		return -EINVAL;
	cfg->ki = 1.0 / (b * tau_s);
	cfg->kp = kp_frac / b;
	return 0;
}

int hold_init(struct hold *h, const struct hold_cfg *cfg)
{
	if (!h || !cfg || !isfinite(cfg->kp) || !isfinite(cfg->ki) || !(cfg->rate_per_s > 0.0) ||
	    !(cfg->tol >= 0.0) || !(cfg->dt_max > 0.0))
		return -EINVAL;
	memset(h, 0, sizeof(*h));
	h->cfg = *cfg;
	return 0;
}

void hold_reset(struct hold *h)
{
	h->integ = clamp(0.0, h->u_min, h->u_max);
	h->u = h->integ;
	h->err = 0.0;
	h->have_t = false;
	h->saturated = h->settled = false;
}

int hold_set_band(struct hold *h, double u_min, double u_max)
{
	if (!(u_min <= u_max) || !isfinite(u_min) || !isfinite(u_max))
		return -EINVAL;
	h->u_min = u_min;
	h->u_max = u_max;
	h->integ = clamp(h->integ, u_min, u_max);
	h->u = clamp(h->u, u_min, u_max);
	return 0;
}

int hold_update(struct hold *h, double target, double measured, double t, double *u_out)
{
	if (!isfinite(target) || !isfinite(measured) || !isfinite(t))
		return -EINVAL;
	double e = target - measured;
	double dt = h->have_t ? t - h->t_last : 0.0;
	/* A long gap (measures stopped, mode left and re-entered) or time
	 * running backwards: do not integrate over it, restart the clock. */
	if (dt < 0.0 || dt > h->cfg.dt_max)
		dt = 0.0;
	h->t_last = t;
	h->have_t = true;

	/* Conditional integration: not further into a saturated edge. */
	double di = h->cfg.ki * e * dt;
	bool into_top = h->u >= h->u_max && di > 0.0;
	bool into_bottom = h->u <= h->u_min && di < 0.0;
	double integ = (into_top || into_bottom) ? h->integ : h->integ + di;
	integ = clamp(integ, h->u_min, h->u_max);

	double want = clamp(integ + h->cfg.kp * e, h->u_min, h->u_max);
	double step = h->cfg.rate_per_s * dt;
	double u = clamp(want, h->u - step, h->u + step);
	/* Back-calculation: when the rate limit or the band cut the output,
	 * keep the integrator consistent with what was applied, so releasing
	 * the limit does not release a stored kick. */
	if (u != integ + h->cfg.kp * e)
		integ = clamp(u - h->cfg.kp * e, h->u_min, h->u_max);
	h->integ = integ;
	h->u = u;
	h->err = measured - target;
	h->saturated = u <= h->u_min || u >= h->u_max;
	h->settled = fabs(h->err) < h->cfg.tol;
	if (u_out)
		*u_out = u;
	return 0;
}

void hold_restart(struct hold *h, double u)
{
	h->integ = h->u = u;
	h->have_t = false;
}
