/* tick.c — the observer's estimate at a control tick (tick.h). */
#include "observer/tick.h"

#include <errno.h>
#include <math.h>
#include <string.h>

int otick_init(struct otick *k, double stale_s)
{
	if (!k || !(stale_s >= 0.0) || !isfinite(stale_s))
		return -EINVAL;
	memset(k, 0, sizeof(*k));
	k->stale_s = stale_s;
	k->cov = 1;
	return 0;
}

void otick_set_cov(struct otick *k, int on)
{
	if (k)
		k->cov = on != 0;
}

/* The filter's pk of chamber j at fractional instant x, linear between
 * instants; false when x is not inside the history. */
static int hist_at(const struct otick *k, double x, int j, double *v)
{
	if (!(x >= (double)k->h_from))
		return 0;
	double f = floor(x), a = x - f;
	uint64_t i = (uint64_t)f;
	if (i + 1 >= k->h_to) {
		if (i + 1 == k->h_to && a < 1e-9) {
			*v = k->hist[i % OTICK_HIST][j];
			return 1;
		}
		return 0;
	}
	*v = (1.0 - a) * k->hist[i % OTICK_HIST][j] + a * k->hist[(i + 1) % OTICK_HIST][j];
	return 1;
}

/* A forecast reached by the filter: the errors of its three forecasts
 * against the filter's estimate there go into its bin's running moments. */
static void score(struct otick *k, const struct otick_pend *p)
{
	struct otick_bin *b = &k->bin[p->bin];
	double f[2];
	if (!hist_at(k, p->at, 0, &f[0]) || !hist_at(k, p->at, 1, &f[1]))
		return;
	b->n += 1.0;
	double a = 1.0 / fmin(b->n, (double)OTICK_TAU_N);
	for (int j = 0; j < 2; j++) {
		double e[OTICK_NF];
		for (int u = 0; u < OTICK_NF; u++)
			e[u] = p->pk[u][j] - f[j];
		for (int u = 0; u < OTICK_NF; u++)
			for (int v = 0; v < OTICK_NF; v++)
				b->m[j][u][v] += a * (e[u] * e[v] - b->m[j][u][v]);
	}
}

/* The smoothed start at the newest instant: the last one carried over a
 * sample period, its lifts and velocities drawn towards the filter's by
 * T / OTICK_SMOOTH_S, the rest the filter's.  Restarted from the filter
 * after a gap in the instants or a re-initialisation. */
static void smooth(struct otick *k, const struct obs *o)
{
	int cont = k->zs_ok && k->zs.samples + 1 == o->samples && k->zs.reinits == o->reinits;
	if (cont && obs_pred_advance_state(o, &k->zs, o->T) == 0) {
		double a = fmin(o->T / OTICK_SMOOTH_S, 1.0);
		for (int i = 0; i < OBS_NX; i++)
			k->zs.s[i] =
			    i <= MODEL_V2 ? k->zs.s[i] + a * (o->s[i] - k->zs.s[i]) : o->s[i];
		memcpy(k->zs.P, o->P, sizeof(k->zs.P));
		k->zs.dt = 0.0;
		k->zs.samples = o->samples;
		return;
	}
	obs_pred_start(o, &k->zs);
	k->zs_ok = 1;
}

void otick_instant(struct otick *k, const struct obs *o)
{
	if (!k || !o || o->samples == 0)
		return;
	smooth(k, o);
	uint64_t i = o->samples - 1;
	/* A re-initialised filter, or an instant not handed in: what is held
	 * is no history of this estimate. */
	if (o->reinits != k->reinits || i != k->h_to) {
		k->reinits = o->reinits;
		k->h_from = i;
		k->pn = 0;
	}
	for (int j = 0; j < 2; j++) {
		double v = o->s[MODEL_PK1 + j];
		k->hist[i % OTICK_HIST][j] = isfinite(v) ? v : o->good[MODEL_PK1 + j];
	}
	k->h_to = i + 1;
	if (k->h_to - k->h_from > OTICK_HIST)
		k->h_from = k->h_to - OTICK_HIST;
	while (k->pn && k->pend[k->ph].at <= (double)i + 1e-9) {
		score(k, &k->pend[k->ph]);
		k->ph = (k->ph + 1) % OTICK_NPEND;
		k->pn--;
	}
}

/* The model's forecasts, from the newest instant and from the smoothed
 * start, carried to reach (at most stale_s), continuing the last tick's
 * while no instant came in between (a tick costs its own period of model
 * time, not the whole gap). */
static int carry(struct otick *k, const struct obs *o, double reach, struct obs_estimate *e)
{
	if (!k->pred_ok || k->pred.samples != o->samples || k->pred.reinits != o->reinits ||
	    k->pred.dt > reach + 1e-9) {
		obs_pred_start(o, &k->pred);
		k->pred_ok = 1;
		k->spred_ok =
		    k->zs_ok && k->zs.samples == o->samples && k->zs.reinits == o->reinits;
		if (k->spred_ok)
			k->spred = k->zs;
	}
	k->reach = reach;
	k->stale = reach > k->stale_s;
	double want = fmin(fmax(reach, 0.0), k->stale_s);
	if (want > k->pred.dt &&
	    (k->cov ? obs_pred_advance(o, &k->pred, want - k->pred.dt)
		    : obs_pred_advance_state(o, &k->pred, want - k->pred.dt)) != 0) {
		/* The model failed on the way: the filter's own state, honestly
		 * flagged as not carried. */
		obs_pred_start(o, &k->pred);
		k->stale = 1;
		k->spred_ok = 0;
	}
	/* Its pressures only: the covariance is the model's forecast's. */
	if (k->spred_ok && want > k->spred.dt &&
	    obs_pred_advance_state(o, &k->spred, want - k->spred.dt) != 0)
		k->spred_ok = 0;
	return obs_pred_get(o, &k->pred, e);
}

/* Bins of reach d (in sample periods) doubling in width, [0,1), [1,3),
 * [3,7), ...: the forecasts' errors change fast near the newest instant
 * and slowly far from it, and wide bins far out fill (learn) quickly. */
static unsigned reach_bin(double d)
{
	unsigned b = 0;
	for (double edge = 1.0; d >= edge && b < OTICK_NBIN - 1; edge = 2.0 * edge + 1.0)
		b++;
	return b;
}

/* The blend's error variance with weights w from the moments m. */
static double blend_var(const double m[OTICK_NF][OTICK_NF], const double w[OTICK_NF])
{
	double v = 0.0;
	for (int a = 0; a < OTICK_NF; a++)
		for (int b = 0; b < OTICK_NF; b++)
			v += w[a] * w[b] * m[a][b];
	return v;
}

/* The weights of the three forecasts in bin b for chamber j (>= 0,
 * summing to 1) that minimise the blend's scored error variance: the best
 * of the interior minimum (w ~ m^-1 1, when all its weights are >= 0) and
 * each pair's.  The model alone until the bin has OTICK_MIN_N scores. */
static void weights(const struct otick_bin *b, int j, double w[OTICK_NF])
{
	const double(*m)[OTICK_NF] = b->m[j];
	double c[OTICK_NF], best;
	w[OTICK_FM] = 1.0;
	w[OTICK_FS] = w[OTICK_FC] = 0.0;
	if (b->n < OTICK_MIN_N)
		return;
	best = blend_var(m, w);
	for (int a = 0; a < OTICK_NF; a++)
		for (int d = a + 1; d < OTICK_NF; d++) {
			double den = m[a][a] + m[d][d] - 2.0 * m[a][d];
			double t =
			    den > 0.0 ? fmin(fmax((m[a][a] - m[a][d]) / den, 0.0), 1.0) : 0.0;
			memset(c, 0, sizeof(c));
			c[a] = 1.0 - t;
			c[d] = t;
			double v = blend_var(m, c);
			if (v < best) {
				best = v;
				memcpy(w, c, sizeof(c));
			}
		}
	/* m^-1 1 by the adjugate: each row's sum of cofactors. */
	double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
		     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
		     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
	if (!(fabs(det) > 0.0) || !isfinite(det))
		return;
	double x[OTICK_NF], sx = 0.0;
	x[0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) + (m[0][2] * m[2][1] - m[0][1] * m[2][2]) +
	       (m[0][1] * m[1][2] - m[0][2] * m[1][1]);
	x[1] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) + (m[0][0] * m[2][2] - m[0][2] * m[2][0]) +
	       (m[0][2] * m[1][0] - m[0][0] * m[1][2]);
	x[2] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) + (m[0][1] * m[2][0] - m[0][0] * m[2][1]) +
	       (m[0][0] * m[1][1] - m[0][1] * m[1][0]);
	for (int a = 0; a < OTICK_NF; a++)
		sx += x[a];
	if (!(fabs(sx) > 0.0))
		return;
	int ok = 1;
	for (int a = 0; a < OTICK_NF; a++) {
		c[a] = x[a] / sx;
		ok &= c[a] >= 0.0;
	}
	if (ok && blend_var(m, c) < best)
		memcpy(w, c, sizeof(c));
}

int otick_at(struct otick *k, const struct obs *o, double reach, double period_s,
	     struct obs_estimate *out)
{
	if (!k || !o || !out || o->samples == 0 || !isfinite(reach))
		return -EINVAL;
	if (carry(k, o, reach, out) != 0)
		return -EINVAL;
	for (int j = 0; j < 2; j++) {
		k->w[j][OTICK_FM] = 1.0;
		k->w[j][OTICK_FS] = k->w[j][OTICK_FC] = 0.0;
	}
	double d = k->pred.dt / o->T; /* instants past the newest */
	uint64_t i = o->samples - 1;
	double np = period_s > 0.0 ? period_s / o->T : 0.0, pc[2];
	/* The cycle's forecast needs a whole period of history behind the
	 * newest instant, and a period longer than the reach (else it would
	 * read an instant the filter has not reached). */
	int have = np > d && k->h_to == i + 1 && o->reinits == k->reinits;
	for (int j = 0; have && j < 2; j++) {
		double then = 0.0, ago = 0.0;
		have =
		    hist_at(k, (double)i + d - np, j, &then) && hist_at(k, (double)i - np, j, &ago);
		if (have)
			pc[j] = then + k->hist[i % OTICK_HIST][j] - ago;
	}
	if (have) {
		unsigned b = reach_bin(d);
		double f[OTICK_NF][2];
		for (int j = 0; j < 2; j++) {
			f[OTICK_FM][j] = k->pred.s[MODEL_PK1 + j];
			/* No smoothed start (just restarted): the model's again,
			 * which the weights then cannot tell from it. */
			f[OTICK_FS][j] = k->spred_ok ? k->spred.s[MODEL_PK1 + j] : f[OTICK_FM][j];
			f[OTICK_FC][j] = pc[j];
			weights(&k->bin[b], j, k->w[j]);
			double v = 0.0;
			for (int u = 0; u < OTICK_NF; u++)
				v += k->w[j][u] * f[u][j];
			out->x[MODEL_PK1 + j] = v;
			out->pk_gauge[j] = v - MODEL_PA;
		}
		/* Scored when the filter gets there; a full queue drops its
		 * oldest (a tick rate far above the sample rate). */
		if (d > 0.0 && !k->stale) {
			if (k->pn == OTICK_NPEND) {
				k->ph = (k->ph + 1) % OTICK_NPEND;
				k->pn--;
			}
			struct otick_pend *p = &k->pend[(k->ph + k->pn++) % OTICK_NPEND];
			p->at = (double)i + d;
			p->bin = b;
			memcpy(p->pk, f, sizeof(p->pk));
		}
	}
	k->last = *out;
	k->last_ok = 1;
	k->last_samples = o->samples;
	k->last_reinits = o->reinits;
	return 0;
}

double otick_period(const struct meas *m)
{
	if (!m)
		return 0.0;
	int j = m->e[1].a > m->e[0].a ? 1 : 0;
	if (!(m->e[j].f > 0.0))
		j = 1 - j;
	return m->e[j].f > 0.0 ? 1.0 / m->e[j].f : 0.0;
}
