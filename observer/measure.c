/* measure.c — online frequency, amplitude, THD, AM depth and law (measure.h). */
#include "observer/measure.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <string.h>

int meas_cfg_default(struct meas_cfg *c, double fs)
{
	if (!c || !(fs > 0.0))
		return -EINVAL;
	memset(c, 0, sizeof(*c));
	c->fs = fs;
	c->lim = wave_limits_default();
	/* 0.45 of the half peak-to-peak: a second harmonic of 0.8 of the
	 * fundamental (the non-harmonic law) makes the signal dip back by less
	 * than that between its two humps, so it adds no crossing. */
	c->hyst = 0.45;
	/* Above the observer's lift noise in an air cushion (20-40 um
	 * half peak-to-peak at 0.5 m/s^2 accelerometer noise, obs-score), so
	 * that noise never counts as cycles; real motion is millimetres. */
	c->hyst_min = 60e-6;
	c->mean_tau = 0.25;
	return 0;
}

static void restart(struct meas_elem *e, double x)
{
	e->t_up = -1.0;
	e->t_span = e->t;
	e->period = 0.0;
	e->cmax = e->cmin = x;
	e->nring = e->head = 0;
	e->armed = 0;
	e->nsum = 0;
}

int meas_elem_init(struct meas_elem *e, const struct meas_cfg *c)
{
	if (!e || !c || !(c->fs > 0.0) || !(c->lim.fmax > c->lim.fmin) || !(c->lim.fmin > 0.0) ||
	    !(c->hyst >= 0.0 && c->hyst < 1.0))
		return -EINVAL;
	memset(e, 0, sizeof(*e));
	e->cfg = *c;
	e->t = -1.0 / c->fs;
	e->x_prev = NAN;
	e->law = WAVE_IDLE;
	return 0;
}

/* Time of the start of the span being watched: last crossing or restart. */
static double span_start(const struct meas_elem *e)
{
	return e->t_up >= 0.0 ? e->t_up : e->t_span;
}

static double acc_rms(const struct meas_elem *e)
{
	return sqrt(fmax(0.0, e->acc_ms - e->acc_m * e->acc_m));
}

/* The accelerometer shows the swing (or there is none to check with). */
static bool seen(const struct meas_elem *e)
{
	double w = 2.0 * M_PI * e->f;
	return !e->acc_on || acc_rms(e) >= MEAS_ACC_SEEN * w * w * e->a / M_SQRT2;
}

static void classify(struct meas_elem *e)
{
	const struct wave_limits *l = &e->cfg.lim;
	if (e->f <= 0.0 || !e->sustained || e->a < l->a_min || !seen(e))
		e->law = e->mean > l->lift_min ? WAVE_AIR_CUSHION : WAVE_IDLE;
	else if (e->am > l->am_max)
		e->law = WAVE_PULSATING;
	else if (e->thd > l->thd_max || e->irr > MEAS_IRR_MAX)
		e->law = WAVE_NON_HARMONIC;
	else
		e->law = WAVE_HARMONIC;
}

/* Envelope over the cycles of the last MEAS_SPAN seconds, as wave_analyse
 * looks at the last half of its input: AM depth of two-cycle peak-to-peak
 * windows that rise and fall, not just trend (wave_envelope_depth, as wave_am_depth),
 * and sustained = the newest quarter-span's
 * peak-to-peak against the quarter-span before it (wave_analyse's late and
 * early quarters). */
static void envelope(struct meas_elem *e)
{
	unsigned nq = (unsigned)lround(0.5 * MEAS_SPAN * e->f);
	if (nq < 2)
		nq = 2;
	if (nq > MEAS_NCYC / 2)
		nq = MEAS_NCYC / 2;
	unsigned n = e->nring < 2 * nq ? e->nring : 2 * nq;
	/* w zeroed: with fewer than two cycles nothing is written and GCC
	 * (-O1, ASan) cannot see that wave_envelope_depth then reads nothing. */
	double w[MEAS_NCYC] = { 0 };
	double older = 0.0, newer = 0.0, pmin = INFINITY, pmax = 0.0, psum = 0.0;
	unsigned nw = 0;
	for (unsigned i = 0; i < n; i++) {
		/* i = 0 is the oldest cycle of the span */
		const struct meas_cycle *c = &e->ring[(e->head + MEAS_NCYC - n + i) % MEAS_NCYC];
		if (i + 1 < n) {
			const struct meas_cycle *d =
			    &e->ring[(e->head + MEAS_NCYC - n + i + 1) % MEAS_NCYC];
			w[nw++] = fmax(c->max, d->max) - fmin(c->min, d->min);
			double p = d->t - c->t;
			pmin = fmin(pmin, p);
			pmax = fmax(pmax, p);
			psum += p;
		}
		if (i < n - nq)
			older = fmax(older, c->max - c->min);
		else
			newer = fmax(newer, c->max - c->min);
	}
	e->am = wave_envelope_depth(w, nw);
	/* Cycles of one period are a periodic motion; cycles whose periods
	 * differ widely are two frequencies that do not lock (the non-harmonic
	 * law of Section 4.4).  The per-cycle THD misses them: it is only taken
	 * when a cycle is as long as the one before. */
	e->irr = nw >= 3 && psum > 0.0 ? (pmax - pmin) * (double)nw / psum : 0.0;
	e->sustained = n == 2 * nq && older > 0.0 && newer / older >= e->cfg.lim.sustain;
}

static int cycle_end(struct meas_elem *e, double tc, double x)
{
	const struct wave_limits *l = &e->cfg.lim;
	double P = e->t_up >= 0.0 ? tc - e->t_up : 0.0;
	if (e->t_up >= 0.0 && P < 1.0 / l->fmax)
		return 0; /* a spurious crossing inside the cycle: keep going */
	int done = 0;
	if (e->t_up >= 0.0 && P <= 1.0 / l->fmin) {
		/* THD of the cycle if its harmonic sums were taken at the right
		 * frequency (the previous period, within 10 %). */
		if (e->period > 0.0 && fabs(P - e->period) < 0.1 * e->period && e->nsum > 8) {
			double h1 = hypot(e->re[0], e->im[0]), hs = 0.0;
			for (int k = 1; k < MEAS_NH; k++)
				hs += e->re[k] * e->re[k] + e->im[k] * e->im[k];
			e->thd = h1 > 0.0 ? sqrt(hs) / h1 : 0.0;
		}
		e->ring[e->head] = (struct meas_cycle){ e->cmax, e->cmin, tc };
		e->head = (e->head + 1) % MEAS_NCYC;
		if (e->nring < MEAS_NCYC)
			e->nring++;
		e->period = P;
		/* Frequency over the last MEAS_NF cycles: the crossing time of
		 * a noisy signal jitters, the average of a few periods much less. */
		unsigned k = e->nring - 1 < MEAS_NF ? e->nring - 1 : MEAS_NF;
		double t0 = e->ring[(e->head + MEAS_NCYC - 1 - k) % MEAS_NCYC].t;
		e->f = k > 0 && tc > t0 ? (double)k / (tc - t0) : 1.0 / P;
		e->a = 0.5 * (e->cmax - e->cmin);
		e->cycles++;
		envelope(e);
		done = 1;
	} else if (e->t_up >= 0.0) {
		/* Longer than the slowest period: the motion restarted. */
		e->nring = e->head = 0;
		e->period = 0.0;
	}
	if (e->cmax > e->cmin) {
		e->level = 0.5 * (e->cmax + e->cmin);
		e->band = fmax(e->cfg.hyst * 0.5 * (e->cmax - e->cmin), e->cfg.hyst_min);
	}
	e->t_up = tc;
	e->cmax = e->cmin = x;
	memset(e->re, 0, sizeof(e->re));
	memset(e->im, 0, sizeof(e->im));
	e->nsum = 0;
	if (e->period > 0.0) {
		double w = 2.0 * M_PI / e->period;
		e->rot_c = cos(w / e->cfg.fs);
		e->rot_s = -sin(w / e->cfg.fs);
		e->zc = cos(w * (e->t - tc));
		e->zs = -sin(w * (e->t - tc));
	}
	classify(e);
	return done;
}

int meas_elem_update(struct meas_elem *e, double x)
{
	if (!e)
		return -EINVAL;
	if (!isfinite(x))
		return -EINVAL;
	const double dt = 1.0 / e->cfg.fs;
	e->t += dt;
	if (isnan(e->x_prev)) {
		e->mean = e->level = x;
		e->band = e->cfg.hyst_min;
		e->t_cross = e->t;
		restart(e, x);
		e->x_prev = x;
		return 0;
	}
	e->mean += (x - e->mean) * dt / e->cfg.mean_tau;
	e->cmax = fmax(e->cmax, x);
	e->cmin = fmin(e->cmin, x);
	if (e->period > 0.0) {
		/* Harmonic sums against the previous cycle's frequency: one complex
		 * rotation per harmonic per sample. */
		double pc = e->zc, ps = e->zs, xv = x - e->level;
		for (int k = 0; k < MEAS_NH; k++) {
			e->re[k] += xv * pc;
			e->im[k] += xv * ps;
			double nc = pc * e->zc - ps * e->zs;
			ps = pc * e->zs + ps * e->zc;
			pc = nc;
		}
		double nc = e->zc * e->rot_c - e->zs * e->rot_s;
		e->zs = e->zc * e->rot_s + e->zs * e->rot_c;
		e->zc = nc;
		e->nsum++;
	}
	int rc = 0;
	/* Before the first whole cycle, and whenever the cycle in progress has
	 * run past two periods, the level is the middle of what the cycle has
	 * seen.  A level left over from a start-up transient (2 mm under a
	 * 1..15 mm swing) would otherwise put the arming threshold below the
	 * whole swing, and no crossing would ever come to correct it. */
	bool stale = (e->period <= 0.0 || e->t - e->t_up > 2.0 * e->period) &&
		     e->cmax - e->cmin > 4.0 * e->cfg.hyst_min; /* motion, not noise */
	if (e->t_up < 0.0 || stale)
		e->level = 0.5 * (e->cmax + e->cmin);
	/* Hysteresis from the extremes of the cycle in progress (its peak
	 * arms, its trough triggers), so that it follows a fast-changing
	 * envelope (pulsating law) within one cycle. */
	double lo = e->level - fmax(e->cfg.hyst * (e->cmax - e->level), e->cfg.hyst_min);
	double hi = e->level + fmax(e->cfg.hyst * (e->level - e->cmin), e->cfg.hyst_min);
	if (x < lo)
		e->armed = 1;
	if (e->armed && e->x_prev < e->level && x >= e->level)
		e->t_cross = e->t - dt * (x - e->level) / (x - e->x_prev);
	if (e->armed && x > hi) {
		e->armed = 0;
		rc = cycle_end(e, e->t_cross, x);
	}
	/* No crossing for longer than the slowest period: no motion.  The
	 * amplitude is then that of the span watched, so a fading motion is
	 * still measured until it is gone. */
	const double tmo = 1.2 / e->cfg.lim.fmin;
	if (e->t - span_start(e) > tmo) {
		e->a = 0.5 * (e->cmax - e->cmin);
		e->f = 0.0;
		e->sustained = 0;
		e->thd = e->am = e->irr = 0.0;
		e->level = 0.5 * (e->cmax + e->cmin);
		e->band = fmax(e->cfg.hyst * e->a, e->cfg.hyst_min);
		e->t_cross = e->t;
		restart(e, x);
		classify(e);
	} else if (e->f == 0.0) {
		classify(e); /* follows the mean lift while there is no motion */
	}
	e->x_prev = x;
	return rc;
}

int meas_elem_accel(struct meas_elem *e, double a)
{
	if (!e || !isfinite(a))
		return -EINVAL;
	/* The time constant of the mean lift: the check looks at the same
	 * stretch of motion as the law. */
	double k = 1.0 / (e->cfg.mean_tau * e->cfg.fs);
	if (!e->acc_on) {
		e->acc_m = a;
		e->acc_ms = a * a;
		e->acc_on = 1;
	}
	e->acc_m += k * (a - e->acc_m);
	e->acc_ms += k * (a * a - e->acc_ms);
	return 0;
}

int meas_elem_get(const struct meas_elem *e, struct meas_elem_result *r)
{
	if (!e || !r)
		return -EINVAL;
	r->f = e->f;
	r->a = e->a;
	r->mean = e->mean;
	r->thd = e->thd;
	r->am = e->am;
	r->irr = e->irr;
	r->acc_rms = e->acc_on ? acc_rms(e) : 0.0;
	r->sustained = e->sustained;
	r->law = e->law;
	return 0;
}

int meas_init(struct meas *m, const struct meas_cfg *c)
{
	if (!m)
		return -EINVAL;
	memset(m, 0, sizeof(*m));
	for (int j = 0; j < 2; j++) {
		int rc = meas_elem_init(&m->e[j], c);
		if (rc < 0)
			return rc;
	}
	return 0;
}

int meas_update(struct meas *m, const double x[2])
{
	if (!m || !x)
		return -EINVAL;
	int rc = meas_elem_update(&m->e[0], x[0]);
	int r2 = meas_elem_update(&m->e[1], x[1]);
	if (rc < 0 || r2 < 0)
		return -EINVAL;
	const struct meas_elem *a = &m->e[0], *b = &m->e[1];
	if (a->f > 0.0 && b->f > 0.0) {
		m->ratio = a->f / b->f;
		m->locked = fabs(m->ratio - 1.0) < 0.02;
		if (r2 == 1 || rc == 1) {
			/* Element 1 crossing earlier = leading = positive. */
			double ph = 2.0 * M_PI * (b->t_up - a->t_up) / b->period;
			m->phase = remainder(ph, 2.0 * M_PI);
		}
	} else {
		m->ratio = 0.0;
		m->locked = 0;
		m->phase = 0.0;
	}
	return 0;
}

int meas_get(const struct meas *m, struct meas_result *r)
{
	if (!m || !r)
		return -EINVAL;
	for (int j = 0; j < 2; j++)
		meas_elem_get(&m->e[j], &r->e[j]);
	r->ratio = m->ratio;
	r->phase = m->phase;
	r->locked = m->locked;
	return 0;
}
