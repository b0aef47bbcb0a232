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
 *    reach, but it carries the cycle-to-cycle variation and the period's;
 *  - the model's again, from a smoothed start: the filter's state with its
 *    lifts and velocities averaged with their own forecasts from the
 *    instants before (time constant OTICK_SMOOTH_S).  What grows with
 *    the reach in the model's forecast is the filter's lift and velocity
 *    noise carried forward; the average takes most of it out where the
 *    model is right, and drifts where it is not.
 *
 * Which is better depends on the rig, the model and how far the tick
 * reaches, so neither is assumed: every forecast is kept until the filter
 * reaches the tick's instant and scored against the filter's estimate
 * there, per bin of reach (bins doubling in width), and the tick reads the
 * three blended with the weights (>= 0, summing to 1) that minimise the
 * scored error variance of the blend (the model alone until a bin has
 * OTICK_MIN_N scores, or when there is no period).  Pure C11, fixed size,
 * no allocation; the smoothed start costs a state-only forecast over one
 * sample period per filter instant and the smoothed forecast about half
 * the model's per tick; the cycle's forecast and the scoring a few dozen
 * flops a tick.
 */
#ifndef VIBRO_TICK_H
#define VIBRO_TICK_H

#include <stdint.h>

#include "observer/measure.h"
#include "observer/obs.h"

#define OTICK_HIST     2048 /* filter instants kept: 1 s at 2 kHz (periods up to that) */
#define OTICK_NBIN     8    /* reach bins: [0,1), [1,3), [3,7) ... sample periods */
#define OTICK_NPEND    64   /* forecasts waiting for the filter to reach them */
#define OTICK_MIN_N    8    /* scores of a bin before its weight is used */
#define OTICK_TAU_N    256  /* scores a bin's statistics average over (EMA) */
#define OTICK_SMOOTH_S 8e-3 /* time constant of the smoothed start's lifts and velocities [s] */

enum { OTICK_FM, OTICK_FS, OTICK_FC, OTICK_NF }; /* model, smoothed start, cycle */

struct otick_bin {
	double m[2][OTICK_NF][OTICK_NF]; /* mean e_a e_b per chamber [Pa^2] */
	double n;			 /* scores so far */
};

struct otick_pend {
	double at;		/* filter instant (fractional) the forecast is of */
	unsigned bin;		/* its reach bin */
	double pk[OTICK_NF][2]; /* each forecast's pk [Pa] */
};

struct otick {
	double stale_s;
	int cov;	      /* carry the covariance too (otick_set_cov) */
	struct obs_pred pred; /* the model's forecast carried to the last tick */
	int pred_ok;
	struct obs_pred zs; /* the smoothed start at the newest instant */
	int zs_ok;
	struct obs_pred spred; /* the forecast from it carried to the last tick */
	int spred_ok;
	double hist[OTICK_HIST][2]; /* the filter's pk by instant [Pa] */
	uint64_t h_from, h_to;	    /* instants [h_from, h_to) held */
	uint32_t reinits;
	struct otick_bin bin[OTICK_NBIN];
	struct otick_pend pend[OTICK_NPEND];
	unsigned ph, pn;
	/* the last tick */
	double reach;	       /* how far it lay past the newest instant [s] */
	int stale;	       /* beyond stale_s: held at stale_s */
	double w[2][OTICK_NF]; /* the weights it used per chamber */
	struct obs_estimate last;
	int last_ok;
	uint64_t last_samples;
	uint32_t last_reinits;
};

/* 0, or -EINVAL for a negative or non-finite stale_s. */
int otick_init(struct otick *k, double stale_s);
/* Whether a tick carries the covariance with the state (on after
 * otick_init).  It is a third of a tick's cost (two sample periods of
 * covariance steps, callgrind on vibrod --replay) and only the estimate's
 * pk_sd reads it: off, pk_sd is the newest instant's, not grown by the
 * reach, and the pressures are the same to the bit. */
void otick_set_cov(struct otick *k, int on);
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
