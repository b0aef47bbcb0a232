/* estimate.c — the observer inside the control core (see estimate.h). */
#include "daemon/core/estimate.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

int est_init(struct est *e, const struct est_cfg *cfg)
{
	struct obs_cfg oc;
	struct meas_cfg mc;
	struct sclock_cfg kc;
	memset(e, 0, sizeof(*e));
	e->cfg = *cfg;
	e->t_first = -1.0;
	if (!cfg->enabled)
		return 0;
	unsigned mask = (cfg->chan_elem[0] >= 0 ? 1u : 0u) | (cfg->chan_elem[1] >= 0 ? 2u : 0u);
	if (mask == 0 || obs_cfg_default(&oc, &cfg->rig, cfg->fs, mask) != 0 ||
	    obs_init(&e->obs, &oc) != 0 || meas_cfg_default(&mc, cfg->fs) != 0 ||
	    meas_init(&e->meas, &mc) != 0)
		return -EINVAL;
	sclock_cfg_default(&kc, 1.0 / cfg->fs);
	if (sclock_init(&e->clk, &kc) != 0 || otick_init(&e->tk, cfg->stale_s) != 0)
		return -EINVAL;
	otick_set_cov(&e->tk, !cfg->tick_state_only);
	e->on = true;
	return 0;
}

void est_supply(struct est *e, unsigned r, double gauge_pa)
{
	if (e->on && r < 2)
		obs_set_supply_gauge(&e->obs, r, gauge_pa);
}

static int elem_of(const struct est *e, unsigned chan)
{
	for (int k = 0; k < 2; k++)
		if (e->cfg.chan_elem[k] == (int)chan)
			return k;
	return -1;
}

/* The newest sample instant's estimated lifts to the measures, so that
 * they see every instant of the ADC's clock, predicted ones included. */
static void to_meas(struct est *e)
{
	struct obs_estimate est;
	if (e->obs.samples == e->seen || obs_get(&e->obs, &est) != 0)
		return;
	double x[2] = { est.x[MODEL_X1], est.x[MODEL_X2] };
	uint64_t n = e->obs.samples - e->seen;
	for (; e->seen < e->obs.samples; e->seen++)
		meas_update(&e->meas, x);
	if (e->shed)
		e->shed_instants += (unsigned long)n;
	else
		otick_instant(&e->tk, &e->obs);
}

void est_shed(struct est *e, bool on)
{
	e->shed = on;
}

/* Channels the observer uses: the samples of one ADC instant it counts. */
static uint64_t nchan(const struct est *e)
{
	return (uint64_t)((e->cfg.chan_elem[0] >= 0) + (e->cfg.chan_elem[1] >= 0));
}

/* Weight of one sample in est.loss: a time constant of EST_LOSS_TAU_S at
 * the ADC's rate over the observer's channels. */
static double loss_alpha(const struct est *e)
{
	double nch = (e->cfg.chan_elem[0] >= 0) + (e->cfg.chan_elem[1] >= 0);
	return 1.0 / (EST_LOSS_TAU_S * e->cfg.fs * nch);
}

/* n samples lost (a gap in the frame counter): the instants they cover
 * (obs_gap) are predicted without correction and measured on the
 * predicted lifts, so the filter's and the measures' clock stays the
 * ADC's (each obs_update covers exactly one sample period).  The samples
 * are taken to be all of the observer's channels. */
static void est_lost(struct est *e, unsigned long n)
{
	const double none[OBS_NCH] = { 0, 0 };
	/* The loss fraction moves toward 1 by one sample's weight per lost
	 * sample (toward 0 per received one, est_adc). */
	e->loss = 1.0 - (1.0 - e->loss) * pow(1.0 - loss_alpha(e), (double)n);
	long whole = obs_gap(&e->obs, n);
	to_meas(e);
	for (long k = 0; k < whole; k++) {
		obs_update(&e->obs, none, 0);
		to_meas(e);
	}
}

void est_adc(struct est *e, const struct proto_adc *a, double t)
{
	if (!e->on)
		return;
	if (e->t_first < 0) {
		e->t_first = t;
		e->t_next = t + e->cfg.warmup_s;
	}
	/* A gap in the frame counter: est_lost. */
	if (e->seq_valid && (uint8_t)(a->seq - e->seq) != 1) {
		unsigned lost = (uint8_t)(a->seq - e->seq - 1);
		e->seq_gaps++;
		est_lost(e, (unsigned long)lost * a->n);
		e->node_samples += (uint64_t)lost * a->n;
	}
	e->seq = a->seq;
	e->seq_valid = true;
	for (unsigned i = 0; i < a->n; i++) {
		int k = elem_of(e, a->chan[i]);
		if (k < 0) {
			e->samples_ignored++;
			continue;
		}
		obs_push(&e->obs, (unsigned)k, a->accel[i]);
		e->node_samples++;
		e->loss *= 1.0 - loss_alpha(e);
		meas_elem_accel(&e->meas.e[k], a->accel[i]);
		to_meas(e);
	}
	/* The frame left the node at its newest sample's instant. */
	if (e->node_samples)
		sclock_arrival_seq(&e->clk, (double)((e->node_samples - 1) / nchan(e)), t,
				   256.0 * a->n / (double)nchan(e)); /* the 8-bit seq's period */
}

/* The filter's newest instant on the host's clock: its instants are the
 * node's, counted from the first frame's (the first is instant 0). */
static double newest_t(const struct est *e)
{
	return sclock_host(&e->clk, (double)e->obs.samples - 1.0);
}

/* Carry the newest instant to t (observer/tick.h), with the period of the
 * motion the measures see. */
static int carry(struct est *e, double t, struct obs_estimate *out)
{
	int rc = otick_at(&e->tk, &e->obs, t - newest_t(e), otick_period(&e->meas), out);
	e->reach = e->tk.reach;
	e->stale = e->tk.stale != 0;
	return rc;
}

bool est_at(struct est *e, double t, struct obs_estimate *out)
{
	if (!e->on || e->t_first < 0 || e->obs.samples == 0)
		return false;
	return carry(e, t, out) == 0;
}

void est_node_restarted(struct est *e)
{
	if (!e->on)
		return;
	/* Its counter starts again: no gap to count against the last frame. */
	e->seq_valid = false;
	sclock_node_restarted(&e->clk);
}

void est_clock(const struct est *e, struct sclock_state *s)
{
	sclock_get(&e->clk, s);
}

void est_clock_status(const struct est *e, struct proto_status_clock *sc)
{
	struct sclock_state s;
	memset(sc, 0, sizeof(*sc));
	if (!e->on)
		return;
	sclock_get(&e->clk, &s);
	sc->offset_s = s.offset_s;
	sc->drift_ppm = s.drift_ppm;
	sc->late_s = s.late_s > 0 ? s.late_s : 0.0;
	sc->clock_flags =
	    (uint8_t)((s.locked ? PROTO_CLOCK_LOCKED : 0u) | (e->stale ? PROTO_CLOCK_STALE : 0u));
	sc->steps = (uint8_t)(s.steps & 63u);
}

bool est_pk(struct est *e, double t, double pk[2])
{
	struct obs_estimate est;
	if (!est_at(e, t, &est))
		return false;
	pk[0] = est.pk_gauge[0];
	pk[1] = est.pk_gauge[1];
	return true;
}

bool est_pk_carried(const struct est *e, double pk[2])
{
	struct obs_estimate est;
	if (!e->on || e->t_first < 0 || e->obs.samples == 0)
		return false;
	/* The newest there is, computing nothing: the prediction if it was
	 * carried from the filter's latest update, else that update itself
	 * (at the last sample instant, under a sample period old). */
	const struct otick *k = &e->tk;
	if (k->last_ok && k->last_samples == e->obs.samples && k->last_reinits == e->obs.reinits)
		est = k->last;
	else
		obs_get(&e->obs, &est);
	pk[0] = est.pk_gauge[0];
	pk[1] = est.pk_gauge[1];
	return true;
}

/* A pressure carried too far is no estimate of the chamber now, but the
 * overpressure check must not go blind with it (the ADC silent, or its
 * frames held back past stale_s): it judges an upper bound instead, the
 * larger of the held estimate and the chamber's supply.  Air reaches a
 * chamber only through its supply orifice, so its pressure stays below the
 * supply's (`obs-score --supply-bound`, docs/observer.md 10). */
static void stale_bound(const struct est *e, double pk[2])
{
	for (int k = 0; k < 2; k++)
		pk[k] = fmax(pk[k], e->obs.u[k] - MODEL_PA);
}

static void fill(struct est *e, double t, struct mode_measures *ms)
{
	struct obs_estimate est;
	struct meas_result mr;
	memset(ms, 0, sizeof(*ms));
	if (!est_at(e, t, &est))
		obs_get(&e->obs, &est);
	meas_get(&e->meas, &mr);
	/* Divergence is the observer's fault; a gated stretch or a refused
	 * input alone is not (the filter re-initialises and goes on). */
	uint32_t bad = est.faults & (OBS_FAULT_NAN | OBS_FAULT_COV | OBS_FAULT_CHI2);
	ms->valid = true;
	ms->observer_fault = bad != 0;
	if (bad)
		snprintf(ms->why, sizeof(ms->why), "observer diverged (faults 0x%02X, %u re-inits)",
			 (unsigned)bad, (unsigned)est.reinits);
	obs_clear_faults(&e->obs);
	for (int k = 0; k < 2; k++) {
		ms->regime_el[k] = e->cfg.chan_elem[k] >= 0 || k == 0 ? est_regime_of(mr.e[k].law)
								      : PROTO_RG_UNKNOWN;
		ms->f_hz[k] = mr.e[k].f;
		ms->a_m[k] = mr.e[k].a;
		ms->pk_pa[k] = est.pk_gauge[k];
	}
	/* The working body's regime: the livelier of the two elements. */
	ms->regime = ms->regime_el[0] > ms->regime_el[1] ? ms->regime_el[0] : ms->regime_el[1];
	ms->pk_valid = true;
	if (e->stale)
		stale_bound(e, ms->pk_pa);
}

bool est_due(struct est *e, double t, struct mode_measures *ms)
{
	if (!e->on || e->t_first < 0 || t < e->t_next)
		return false;
	e->t_next = t + e->cfg.meas_period_s;
	fill(e, t, ms);
	return true;
}

uint8_t est_regime_of(enum wave_law law)
{
	switch (law) {
	case WAVE_IDLE:
		return PROTO_RG_REST;
	case WAVE_AIR_CUSHION:
		return PROTO_RG_AIR_CUSHION;
	case WAVE_HARMONIC:
		return PROTO_RG_HARMONIC;
	case WAVE_NON_HARMONIC:
		return PROTO_RG_NON_HARMONIC;
	case WAVE_PULSATING:
		return PROTO_RG_PULSATING;
	}
	return PROTO_RG_UNKNOWN;
}
