/* estimate.h — the observer as the control core uses it: the EKF of
 * observer/obs.h fed with the regulators' actual values and the ADC
 * samples, the online measures of observer/measure.h run on its estimated
 * lifts, and a struct mode_measures for the mode machine every
 * meas_period_s.  Pure, fixed-size, no allocation.
 *
 * The estimated chamber pressures are read every status frame (est_pk), so
 * the bus carries them at the status rate; the regime and its measures go
 * to the mode machine at the slower meas_period_s, after warmup_s (the
 * measures need about a second of cycles before they mean anything).
 *
 * Time (issue 14): every ADC sample sits on the ADC node's own clock, its
 * instant n (samples of the observer's channels so far, lost ones
 * included, over the channels), mapped to host time by the servo of
 * observer/sclock.h from the frames' arrival times.  What a tick at time t
 * reads (est_at, est_pk, est_due) is the filter's newest instant carried
 * forward to t (observer/tick.h: the model's forecast, blended with the
 * cycle's where that scored better), at most stale_s: beyond that the
 * estimate is held there and flagged stale (est.stale); the mode machine
 * then gets, to judge overpressure by, the larger of the held estimate and
 * each chamber's supply (an upper bound: air comes in only from there). */
#ifndef VIBRO_ESTIMATE_H
#define VIBRO_ESTIMATE_H

#include <stdbool.h>
#include <stdint.h>

#include "daemon/core/mode.h"
#include "observer/measure.h"
#include "observer/obs.h"
#include "observer/sclock.h"
#include "observer/tick.h"
#include "protocol/proto.h"

struct est_cfg {
	bool enabled;
	struct model_params rig; /* the observer's rig description ([rig]) */
	double fs;		 /* ADC samples per second and channel */
	int chan_elem[2];	 /* ADC channel of element 1 / element 2, -1: none */
	double meas_period_s;	 /* measures to the mode machine this often */
	double warmup_s;	 /* ... from this long after the first sample */
	double stale_s;		 /* farthest an estimate is carried forward [s] */
	bool tick_state_only;	 /* carry the tick's state, not its covariance: for a
				    caller that never reads pk_sd (--replay's CSV) */
};

struct est {
	struct est_cfg cfg;
	bool on;
	struct obs obs;
	struct meas meas;
	uint64_t seen;	/* obs sample instants already given to meas */
	double t_first; /* time of the first ADC sample, <0: none yet */
	double t_next;	/* next measures for the mode machine */
	bool seq_valid;
	uint8_t seq; /* last ADC frame counter */
	unsigned long seq_gaps, samples_ignored;
	double loss;		     /* fraction of the samples lost, EMA over EST_LOSS_TAU_S */
	struct sclock clk;	     /* the ADC node's clock on the host's */
	uint64_t node_samples;	     /* samples of the observer's channels, lost included */
	struct otick tk;	     /* the newest instant carried to the last tick */
	bool stale;		     /* the last tick was beyond stale_s from the newest instant */
	double reach;		     /* how far the last tick reached past the newest instant [s] */
	bool shed;		     /* behind the bus: the tick's forecast left out (est_shed) */
	unsigned long shed_instants; /* sample instants it was left out for */
};

/* Time constant of est.loss, the fraction of ADC samples lost [s]. */
#define EST_LOSS_TAU_S 1.0
/* Default stale_s: two and a half times the longest delivery burst the
 * observer is benchmarked with (10 ms, docs/observer.md). */
#define EST_STALE_S 0.025

/* 0, or -EINVAL for a configuration the observer refuses. */
int est_init(struct est *e, const struct est_cfg *cfg);
/* Regulator r (0, 1) reports its outlet pressure, gauge Pa. */
void est_supply(struct est *e, unsigned r, double gauge_pa);
/* One ADC frame, received at time t. */
void est_adc(struct est *e, const struct proto_adc *a, double t);
/* The shell is behind its receive queue (on), or caught up (off).  While
 * behind, the instants are filtered and measured as always, but not given
 * to the tick's forecast (observer/tick.h: its smoothed start is a third of
 * the observer's work), so that a starved daemon catches up sooner: until
 * it has, its ticks get the model's forecast from the newest instant
 * alone, and the forecast's history starts again after. */
void est_shed(struct est *e, bool on);
/* The ADC node announced a restart (its boot-up): the sample clock's
 * mapping starts again at its next frame, whose counter is not a gap. */
void est_node_restarted(struct est *e);
/* The estimate carried forward to time t (at most stale_s, est.stale says
 * whether t lies beyond); false before the first sample. */
bool est_at(struct est *e, double t, struct obs_estimate *out);
/* Estimated chamber pressures at time t, gauge Pa; false before the first
 * sample. */
bool est_pk(struct est *e, double t, double pk[2]);
/* The newest estimate without computing: the one the last est_at/est_pk
 * carried, if no sample came since, else the filter's latest update;
 * false before the first sample. */
bool est_pk_carried(const struct est *e, double pk[2]);
/* The sample clock's mapping (offset, drift, delivery delay). */
void est_clock(const struct est *e, struct sclock_state *s);
/* The same, and whether the last tick's estimate was stale, as STATUS_CLOCK
 * carries them. */
void est_clock_status(const struct est *e, struct proto_status_clock *sc);
/* When measures are due at time t, fill ms and return true. */
bool est_due(struct est *e, double t, struct mode_measures *ms);

/* The bus's regime (enum proto_regime) of the law the classifier saw: the
 * one place the observer's vocabulary meets the protocol's. */
uint8_t est_regime_of(enum wave_law law);

#endif
