/* tick.h — the observer's estimate at a control tick (issue 14, item 3).
 *
 * A tick at time t reads the filter's newest instant carried forward to t.
 * Two forecasts of the chamber pressures are made there:
 *
 *  - the model's: obs_pred, the filter's state integrated forward.  Exact
 *    with a matched model, but with a +-15 % one the filter's state is only
 *    consistent with the measurements while it is corrected (its lifts run
 *    20 % off, its exhaust scales absorb it), and the open-loop forecast
 *    drifts: 0.8 % of gauge supply at the newest instant, 7 % 10 ms later;
 *  - the cycle's: in a periodic motion the pressure repeats, so the
 *    filter's own estimate one period (of the measures' frequency) before
 *    the tick, moved by what changed over the last period:
 *    p(n - N + d) + p(n) - p(n - N).  Its error does not grow with the
 *    reach, but it carries the cycle-to-cycle variation and the period's.
 *
 * Which is better depends on the rig, the model and how far the tick
 * reaches, so neither is assumed: every forecast is kept until the filter
 * reaches the tick's instant and scored against the filter's estimate
 * there, per bin of reach (bins doubling in width), and the tick reads the
 * two blended with the weight that minimises the scored error variance of
 * the blend (0: the model alone, until a bin has OTICK_MIN_N scores, or
 * when there is no period).  Pure C11, fixed size, no allocation; the cost
 * of the cycle's forecast and the scoring is a few dozen flops a tick next
 * to the model's RK4.
 */
#ifndef VIBRO_TICK_H
#define VIBRO_TICK_H

#include <stdint.h>

#include "observer/measure.h"
#include "observer/obs.h"

#define OTICK_HIST  2048 /* filter instants kept: 1 s at 2 kHz (periods up to that) */
#define OTICK_NBIN  8	 /* reach bins: [0,1), [1,3), [3,7) ... sample periods */
#define OTICK_NPEND 64	 /* forecasts waiting for the filter to reach them */
#define OTICK_MIN_N 8	 /* scores of a bin before its weight is used */
#define OTICK_TAU_N 256	 /* scores a bin's statistics average over (EMA) */

struct otick_bin {
	double mm[2], cc[2], mc[2]; /* mean e_m^2, e_c^2, e_m e_c per chamber [Pa^2] */
	double n;		    /* scores so far */
};

struct otick_pend {
	double at;	     /* filter instant (fractional) the forecast is of */
	unsigned bin;	     /* its reach bin */
	double pm[2], pc[2]; /* the model's and the cycle's pk [Pa] */
};

struct otick {
	double stale_s;
	struct obs_pred pred; /* the model's forecast carried to the last tick */
	int pred_ok;
	double hist[OTICK_HIST][2]; /* the filter's pk by instant [Pa] */
	uint64_t h_from, h_to;	    /* instants [h_from, h_to) held */
	uint32_t reinits;
	struct otick_bin bin[OTICK_NBIN];
	struct otick_pend pend[OTICK_NPEND];
	unsigned ph, pn;
	/* the last tick */
	double reach; /* how far it lay past the newest instant [s] */
	int stale;    /* beyond stale_s: held at stale_s */
	double w[2];  /* weight of the cycle's forecast it used */
	struct obs_estimate last;
	int last_ok;
	uint64_t last_samples;
	uint32_t last_reinits;
};

/* 0, or -EINVAL for a negative or non-finite stale_s. */
int otick_init(struct otick *k, double stale_s);
/* After every filter instant, in order (obs_update / obs_push completed
 * one): keeps the filter's pressures and scores the forecasts it reached. */
void otick_instant(struct otick *k, const struct obs *o);
/* The estimate reach seconds past the filter's newest instant (at most
 * stale_s: k->stale says whether beyond), period_s the motion's period
 * (0: none, the model alone).  0, or -EINVAL before the first instant. */
int otick_at(struct otick *k, const struct obs *o, double reach, double period_s,
	     struct obs_estimate *out);
/* The motion's period for otick_at from the online measures: that of the
 * element with the larger amplitude in motion, 0 when neither moves. */
double otick_period(const struct meas *m);

#endif
