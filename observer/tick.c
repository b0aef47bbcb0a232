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
	return 0;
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

/* A forecast reached by the filter: its errors against the filter's
 * estimate there go into its bin's running moments. */
static void score(struct otick *k, const struct otick_pend *p)
{
	struct otick_bin *b = &k->bin[p->bin];
	double f[2];
	if (!hist_at(k, p->at, 0, &f[0]) || !hist_at(k, p->at, 1, &f[1]))
		return;
	b->n += 1.0;
	double a = 1.0 / fmin(b->n, (double)OTICK_TAU_N);
	for (int j = 0; j < 2; j++) {
		double em = p->pm[j] - f[j], ec = p->pc[j] - f[j];
		b->mm[j] += a * (em * em - b->mm[j]);
		b->cc[j] += a * (ec * ec - b->cc[j]);
		b->mc[j] += a * (em * ec - b->mc[j]);
	}
}

void otick_instant(struct otick *k, const struct obs *o)
{
	if (!k || !o || o->samples == 0)
		return;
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

/* The model's forecast: the newest instant carried to reach (at most
 * stale_s), continuing the last tick's while no instant came in between
 * (a tick costs its own period of model time, not the whole gap). */
static int carry(struct otick *k, const struct obs *o, double reach, struct obs_estimate *e)
{
	if (!k->pred_ok || k->pred.samples != o->samples || k->pred.reinits != o->reinits ||
	    k->pred.dt > reach + 1e-9) {
		obs_pred_start(o, &k->pred);
		k->pred_ok = 1;
	}
	k->reach = reach;
	k->stale = reach > k->stale_s;
	double want = fmin(fmax(reach, 0.0), k->stale_s);
	if (want > k->pred.dt && obs_pred_advance(o, &k->pred, want - k->pred.dt) != 0) {
		/* The model failed on the way: the filter's own state, honestly
		 * flagged as not carried. */
		obs_pred_start(o, &k->pred);
		k->stale = 1;
	}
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

/* The weight of the cycle's forecast in bin b for chamber j that
 * minimises the blend's error variance, from the scored moments. */
static double weight(const struct otick_bin *b, int j)
{
	if (b->n < OTICK_MIN_N)
		return 0.0;
	double den = b->mm[j] + b->cc[j] - 2.0 * b->mc[j];
	if (!(den > 0.0))
		return 0.0;
	return fmin(fmax((b->mm[j] - b->mc[j]) / den, 0.0), 1.0);
}

int otick_at(struct otick *k, const struct obs *o, double reach, double period_s,
	     struct obs_estimate *out)
{
	if (!k || !o || !out || o->samples == 0 || !isfinite(reach))
		return -EINVAL;
	if (carry(k, o, reach, out) != 0)
		return -EINVAL;
	k->w[0] = k->w[1] = 0.0;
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
		for (int j = 0; j < 2; j++) {
			double pm = out->x[MODEL_PK1 + j];
			k->w[j] = weight(&k->bin[b], j);
			out->x[MODEL_PK1 + j] = pm + k->w[j] * (pc[j] - pm);
			out->pk_gauge[j] = out->x[MODEL_PK1 + j] - MODEL_PA;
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
			for (int j = 0; j < 2; j++) {
				p->pm[j] = k->pred.s[MODEL_PK1 + j];
				p->pc[j] = pc[j];
			}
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
