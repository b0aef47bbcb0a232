/* obs_run.c — one scoring scenario of the observer against the simulated
 * plant (obs_run.h). */
#include "tests/bench/obs_run.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/core/estimate.h" /* EST_STALE_S only: the bench does not link the core */
#include "model/integrate.h"
#include "model/model_rigs.h"
#include "observer/waveform.h"

/* Parameters perturbed in the plant (the observer keeps the defaults).
 * Class 1: the constants that were calibrated, not measured (docs/model.md
 * Section 6).  Class 2 adds the masses and the face radii, which a rig's
 * owner would weigh and measure, but the issue asks for +-15 % on "the
 * plant's parameters". */
static const char *const osr_keys1[] = { "mu",	"mue", "beta", "c1",  "c2", "k1", "k2",
					 "rs1", "rs2", "rx1",  "rx2", "cc", "kc" };
static const char *const osr_keys2[] = { "m1", "m2", "rk1", "rk2", "ra1", "ra2" };

void osr_apply_row(struct osr_scn *s, int row)
{
	const struct model_case *mc = &model_cases[row - 1];
	s->p1 = mc->ch[0].p;
	s->p2 = mc->ch[1].p;
	s->lk1 = mc->ch[0].lk;
	s->lk2 = mc->ch[1].lk;
	s->lt1 = mc->ch[0].lt;
	s->lt2 = mc->ch[1].lt;
	s->m1 = mc->ch[0].m;
	s->m2 = mc->ch[1].m;
}

struct osr_scn osr_deliver_scn(int perturb, double burst_ms, double jitter_ms)
{
	struct osr_scn s = { .name = "default rig 1.75/2.15", .p1 = 1.75, .p2 = 2.15, .link = 1 };
	s.mask = 3;
	s.perturb = perturb;
	s.noise = 0.5;
	s.seed = 1;
	s.t_start = 1.0;
	s.duration = 5.0;
	s.fs = 2000;
	s.deliver.burst_s = burst_ms * 1e-3;
	s.deliver.jitter_s = jitter_ms * 1e-3;
	return s;
}

static uint64_t osr_rng(uint64_t *s)
{
	*s ^= *s << 13;
	*s ^= *s >> 7;
	*s ^= *s << 17;
	return *s;
}

int osr_rigs(const struct osr_scn *sc, const char *know, struct model_params *obs_p,
	     struct model_params *pl_p)
{
	struct model_params p;
	int rc = model_rig_preset(sc->rig ? sc->rig : "default", &p);
	if (!sc->link) {
		p.c3 = 0.0;
		p.k3 = 0.0;
	}
	if (sc->lk1 > 0)
		rc |= model_param_set(&p, "lk1", sc->lk1);
	if (sc->lk2 > 0)
		rc |= model_param_set(&p, "lk2", sc->lk2);
	if (sc->lt1 > 0)
		rc |= model_param_set(&p, "lt1", sc->lt1);
	if (sc->lt2 > 0)
		rc |= model_param_set(&p, "lt2", sc->lt2);
	if (sc->m1 > 0)
		rc |= model_param_set(&p, "m1", sc->m1);
	if (sc->m2 > 0)
		rc |= model_param_set(&p, "m2", sc->m2);
	*obs_p = p;
	uint64_t s = sc->seed * 0x9E3779B97F4A7C15ull + 1;
	for (int cls = 1; cls <= sc->perturb && cls <= 2; cls++) {
		const char *const *keys = cls == 1 ? osr_keys1 : osr_keys2;
		size_t n = cls == 1 ? sizeof(osr_keys1) / sizeof(*osr_keys1)
				    : sizeof(osr_keys2) / sizeof(*osr_keys2);
		for (size_t i = 0; i < n; i++) {
			double v;
			/* +15 % or -15 % by a seeded coin: the corners of the box,
			 * harder than uniform draws inside it. */
			double f = (osr_rng(&s) >> 40) & 1 ? 1.15 : 0.85;
			const struct model_param_desc *d = model_param_find(keys[i]);
			if (d && model_param_get(&p, keys[i], &v) == 0 && v > 0)
				rc |=
				    model_param_set(&p, keys[i], fmin(fmax(v * f, d->min), d->max));
		}
	}
	*pl_p = p;
	/* Constants the observer is told the plant's value of (experiments:
	 * which mismatch costs what). */
	for (const char *k = know; k && *k;) {
		char key[16];
		int n = 0;
		double v;
		if (sscanf(k, " %15[a-z0-9]%n", key, &n) != 1)
			break;
		if (!strcmp(key, "pre1") || !strcmp(key, "pre2")) {
			/* the spring preload c lt only, as a lift-off test gives it:
			 * the observer's lt so that its c lt is the plant's */
			int j = key[3] - '1';
			obs_p->ch[j].lt = p.ch[j].c * p.ch[j].lt / obs_p->ch[j].c;
		} else if (model_param_get(&p, key, &v) == 0) {
			rc |= model_param_set(obs_p, key, v);
		}
		k += n;
		while (*k == ' ' || *k == ',')
			k++;
	}
	return rc ? -1 : 0;
}

double osr_gauge(double ratio)
{
	return (fmax(ratio, 1.0) - 1.0) * MODEL_PA;
}

/* A window ends: the offline classifier on the true lift of the last
 * OSR_LABEL seconds (wave_analyse looks at its last half, as MEAS_SPAN) is
 * the label, the online law of the estimate is the answer. */
static void osr_window(struct osr_ctx *c)
{
	unsigned fs = (unsigned)c->sc->fs;
	uint64_t n = (uint64_t)(OSR_LABEL * fs);
	if (c->nh < n)
		return;
	struct wave_limits lim = wave_limits_default();
	struct meas_result mr, mt;
	meas_get(&c->ms, &mr);
	meas_get(&c->mt, &mt);
	for (int j = 0; j < 2; j++) {
		double seg[OSR_HIST];
		for (uint64_t i = 0; i < n; i++)
			seg[i] = c->xh[j][(c->nh - n + i) % OSR_HIST];
		struct wave_result wr;
		if (wave_analyse(seg, (size_t)n, c->sc->fs, &lim, c->work, &wr) != 0)
			continue;
		c->res->windows++;
		c->res->true_law[wr.law] += 1;
		if (mr.e[j].law == wr.law)
			c->res->windows_ok++;
		c->res->truth_agree += mt.e[j].law == wr.law;
		c->res->est_agree += mr.e[j].law == mt.e[j].law;
#ifdef OSR_DEBUG
		else fprintf(stderr,
			     "%s el%d: true %s (A %.3g mean %.3g thd %.3g am %.3g) est %s (A "
			     "%.3g mean %.3g thd %.3g am %.3g f %.3g s %d)\n",
			     c->sc->name, j + 1, wave_law_name(wr.law), wr.a, wr.mean, wr.thd,
			     wr.am, wave_law_name(mr.e[j].law), mr.e[j].a, mr.e[j].mean,
			     mr.e[j].thd, mr.e[j].am, mr.e[j].f, mr.e[j].sustained);
#endif
	}
}

static void osr_instant(struct osr_ctx *c)
{
	/* The filter just processed one sample instant: score it.  Its count
	 * follows the ADC's clock, lost frames included (osr_lost). */
	const struct osr_scn *sc = c->sc;
	uint64_t k = c->k0 + (c->ob.samples - c->s0) - 1; /* the instant just completed */
	obs_update(&c->ol, (const double[OBS_NCH]){ 0.0, 0.0 }, 0);
	otick_instant(&c->tk, &c->ob);
	const double *tx = c->truth[k % OSR_TRUTH];
	struct obs_estimate e, eo;
	obs_get(&c->ob, &e);
	obs_get(&c->ol, &eo);
	double xs[2] = { e.x[MODEL_X1], e.x[MODEL_X2] };
	meas_update(&c->ms, xs);
	meas_update(&c->mt, (double[2]){ tx[MODEL_X1], tx[MODEL_X2] });
	double t = (double)k / sc->fs - sc->t_start;
	if (c->hk->on_instant)
		c->hk->on_instant(c->hk->arg, c, k, t);
	c->xh[0][c->nh % OSR_HIST] = tx[MODEL_X1];
	c->xh[1][c->nh % OSR_HIST] = tx[MODEL_X2];
	c->nh++;
	for (int j = 0; j < 2; j++)
		c->res->over_supply[j] =
		    fmax(c->res->over_supply[j], tx[MODEL_PK1 + j] - c->ob.u[j]);
	double e1 = e.x[MODEL_PK1] - tx[MODEL_PK1], e2 = e.x[MODEL_PK2] - tx[MODEL_PK2];
	double b = (e1 / c->res->gauge[0]) * (e1 / c->res->gauge[0]) +
		   (e2 / c->res->gauge[1]) * (e2 / c->res->gauge[1]);
	c->blk_se += 0.5 * b;
	c->blk_n += 1;
	if (t - c->blk_t0 >= OSR_BLOCK) {
		/* Converged at the end of the first block within the band that
		 * is followed by OSR_HOLD more blocks within it. */
		if (sqrt(c->blk_se / c->blk_n) > c->band)
			c->run = 0;
		else if (c->run++ == 0)
			c->t_in = t;
		if (c->run == OSR_HOLD + 1 && c->t_conv < 0)
			c->t_conv = c->t_in;
		c->blk_se = c->blk_n = 0;
		c->blk_t0 = t;
	}
	if (t >= OSR_SETTLE) {
		for (int j = 0; j < 2; j++) {
			double ej = e.x[MODEL_PK1 + j] - tx[MODEL_PK1 + j];
			double oj = eo.x[MODEL_PK1 + j] - tx[MODEL_PK1 + j];
			c->se[j] += ej * ej;
			c->se_ol[j] += oj * oj;
			c->sdsum[j] += e.pk_sd[j];
		}
		c->nse++;
	}
	if (t >= c->next_win) {
		osr_window(c);
		c->next_win += OSR_WIN;
	}
}

/* The plant samples at most once per RK4 step (fs <= 4 kHz) and moves its
 * next_sample on after it has sent the frame the sample completes: a frame
 * callback therefore records the instant being sampled now, and the check
 * after every step records the instants that sent no frame. */
static void osr_record(struct osr_ctx *c, uint64_t inst)
{
	if (inst < c->rec_upto)
		return;
	memcpy(c->truth[inst % OSR_TRUTH], c->pl->x, sizeof(c->truth[0]));
	c->rec_upto = inst + 1;
}

static void osr_sync_truth(struct osr_ctx *c)
{
	if (c->pl->next_sample == c->last_next)
		return;
	c->last_next = c->pl->next_sample;
	osr_record(c, c->instant++);
}

/* n samples lost (a gap in the ADC frame counter), as the daemon's core
 * handles them (daemon/core/estimate.c): the instants obs_gap says they
 * cover are predicted through and scored. */
static void osr_lost(struct osr_ctx *c, uint64_t n)
{
	c->nsamp += n;
	if (!c->started)
		return;
	uint64_t before = c->ob.samples;
	long whole = obs_gap(&c->ob, (unsigned long)n);
	if (c->ob.samples != before)
		osr_instant(c);
	for (long k = 0; k < whole; k++) {
		obs_update(&c->ob, (const double[OBS_NCH]){ 0.0, 0.0 }, 0);
		osr_instant(c);
	}
}

/* A frame as received at rx (after the delivery's regrouping). */
static void osr_frame(struct osr_ctx *c, const struct canfd_frame *f, bool fd, double rx)
{
	struct proto_event ev;
	if (proto_decode(&c->pc, f, fd, &ev) < 0)
		return;
	if (ev.frame == PROTO_F_REG1_ACTUAL || ev.frame == PROTO_F_REG2_ACTUAL) {
		unsigned j = ev.frame == PROTO_F_REG1_ACTUAL ? 0 : 1;
		obs_set_supply_gauge(&c->ob, j, ev.u.actual.actual_pa);
		obs_set_supply_gauge(&c->ol, j, ev.u.actual.actual_pa);
		return;
	}
	if (ev.kind != PROTO_K_ADC)
		return;
	if (c->seq_valid && (uint8_t)(ev.u.adc.seq - c->seq) != 1)
		osr_lost(c, (uint64_t)(uint8_t)(ev.u.adc.seq - c->seq - 1) * ev.u.adc.n);
	c->seq = ev.u.adc.seq;
	c->seq_valid = 1;
	for (unsigned i = 0; i < ev.u.adc.n; i++) {
		uint64_t g = c->nsamp++;
		uint64_t inst = g / c->nch; /* 0-based sample instant of this sample */
		if (!c->started) {
			/* Start at the first whole instant after t_start, from a
			 * state 50 % wrong: lifts, velocities and gauge pressures
			 * halved.  The open-loop baseline starts from the truth. */
			if (g % c->nch != 0 || (double)(inst + 1) / c->sc->fs < c->sc->t_start)
				continue;
			double x0[MODEL_NX];
			/* The filter predicts to the instant before correcting, so
			 * it starts from the previous instant's state. */
			const double *tp = c->truth[(inst + OSR_TRUTH - 1) % OSR_TRUTH];
			double xp[MODEL_NX];
			memcpy(xp, tp, sizeof(xp));
			for (int m = 0; m < 4; m++)
				x0[m] = 0.5 * tp[m];
			for (int m = 4; m < 6; m++)
				x0[m] = MODEL_PA + 0.5 * (tp[m] - MODEL_PA);
			obs_reset(&c->ob, x0);
			obs_reset(&c->ol, xp);
			c->started = 1;
			c->k0 = inst;
			c->s0 = c->ob.samples;
		}
		int chan = ev.u.adc.chan[i];
		uint64_t before = c->ob.samples;
		if (chan >= 0 && chan < 2)
			meas_elem_accel(&c->ms.e[chan], ev.u.adc.accel[i]);
		if (chan >= 0 && chan < 2)
			meas_elem_accel(&c->mt.e[chan], ev.u.adc.accel[i]);
		obs_push(&c->ob, (unsigned)chan, ev.u.adc.accel[i]);
		if (c->ob.samples != before)
			osr_instant(c);
	}
	/* The frame left the node at its newest sample's instant. */
	if (c->nsamp)
		sclock_arrival_seq(&c->clk, (double)((c->nsamp - 1) / c->nch), rx,
				   256.0 * ev.u.adc.n / (double)c->nch);
}

/* A frame the nodes send at t: its truth recorded now, itself queued until
 * its receive time. */
static void osr_emit(void *ctx, double t, const struct canfd_frame *f, bool fd)
{
	struct osr_ctx *c = ctx;
	if ((f->can_id & CAN_SFF_MASK) == proto_cob_id(&c->pc, PROTO_F_ADC_SAMPLES) ||
	    (f->can_id & CAN_SFF_MASK) == proto_cob_id(&c->pc, PROTO_F_ADC_SAMPLES_FD))
		osr_record(c, c->instant); /* the instant of the frame's last sample */
	if (c->qn == OSR_QLEN) {
		c->res->err = -3; /* more in flight than the queue holds */
		return;
	}
	unsigned i = (c->qh + c->qn++) % OSR_QLEN;
	c->q[i].f = *f;
	c->q[i].fd = fd;
	c->q[i].rx = plant_deliver_rx(&c->dl, t);
}

/* Frames received by time t, in order. */
static void osr_release(struct osr_ctx *c, double t)
{
	while (c->qn && c->q[c->qh].rx <= t + 1e-9) {
		unsigned i = c->qh;
		c->qh = (c->qh + 1) % OSR_QLEN;
		c->qn--;
		osr_frame(c, &c->q[i].f, c->q[i].fd, c->q[i].rx);
	}
}

/* A control tick at t: the filter's newest instant carried to t as the
 * daemon's core does (daemon/core/estimate.c: carry), and held, each
 * against the true state now. */
static void osr_tick(struct osr_ctx *c, double t)
{
	if (!c->started || c->ob.samples == c->s0 || t - c->sc->t_start < OSR_SETTLE)
		return;
	uint64_t k = c->k0 + (c->ob.samples - c->s0) - 1;
	double reach = t - sclock_host(&c->clk, (double)k) + c->hk->reach_offset;
	struct obs_estimate ep, eh;
	if (otick_at(&c->tk, &c->ob, reach, otick_period(&c->ms), &ep) != 0)
		obs_get(&c->ob, &ep);
	obs_get(&c->ob, &eh);
	for (int j = 0; j < 2; j++) {
		double tr = c->pl->x[MODEL_PK1 + j];
		double a = ep.x[MODEL_PK1 + j] - tr, b = eh.x[MODEL_PK1 + j] - tr;
		c->se_tick[j] += a * a;
		if (c->res->ticks < OSR_MAXTICK)
			c->e_tick[j][c->res->ticks] = fabs(a);
		c->se_held[j] += b * b;
	}
	c->res->ticks++;
	c->res->stale_ticks += c->tk.stale != 0;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* RMS of the n errors e without the largest OSR_TAIL share (e is sorted). */
static double rms_body(double *e, unsigned long n)
{
	qsort(e, n, sizeof(*e), cmp_double);
	unsigned long keep = n - (unsigned long)floor(OSR_TAIL * (double)n);
	double s = 0.0;
	for (unsigned long i = 0; i < keep; i++)
		s += e[i] * e[i];
	return keep ? sqrt(s / (double)keep) : 0.0;
}

/* The run in c and pl, both zeroed. */
static int osr_run_in(struct osr_ctx *c, struct plant *pl, const struct osr_scn *sc,
		      const struct osr_hooks *hk, struct osr_result *res)
{
	struct plant_cfg cfg;
	struct model_params op;
	c->sc = sc;
	c->hk = hk;
	c->res = res;
	c->pl = pl;
	c->nch = sc->mask == 3 ? 2 : 1;
	plant_cfg_default(&cfg);
	if (osr_rigs(sc, hk->know, &op, &cfg.model) < 0 || sc->fs > OSR_MAXFS)
		return res->err = -1;
	cfg.adc_rate_hz = sc->fs;
	cfg.adc_chan_mask = sc->mask;
	cfg.faults.noise = sc->noise;
	cfg.faults.drop_rate = sc->drop;
	cfg.seed = sc->seed + 1;
	/* Ideal regulators as plant_record_run. */
	cfg.autostart = true;
	cfg.master_timeout_s = 0;
	cfg.reg_tau_s = INTEG_RT_STEP;
	cfg.reg_rate_pa_s = 1e12;
	cfg.reg_max_pa = 1e7;
	c->pc = cfg.proto;
	plant_init(pl, &cfg);
	plant_deliver_init(&c->dl, &sc->deliver, sc->seed + 2);
	struct sclock_cfg kc;
	sclock_cfg_default(&kc, 1.0 / sc->fs);
	if (sclock_init(&c->clk, &kc) != 0 || otick_init(&c->tk, EST_STALE_S) != 0)
		return res->err = -2;
	struct obs_cfg oc;
	obs_cfg_default(&oc, &op, sc->fs, sc->mask);
	if (hk->tune)
		hk->tune(&oc);
	if (obs_init(&c->ob, &oc) < 0)
		return res->err = -2;
	oc.open_loop = 1;
	if (obs_init(&c->ol, &oc) < 0)
		return res->err = -2;
	struct meas_cfg mc;
	meas_cfg_default(&mc, sc->fs);
	meas_init(&c->ms, &mc);
	meas_init(&c->mt, &mc);
	res->gauge[0] = osr_gauge(sc->p1);
	res->gauge[1] = osr_gauge(sc->p2);
	/* A shut supply has no scale of its own: use the other one's. */
	for (int j = 0; j < 2; j++)
		if (res->gauge[j] <= 0.0)
			res->gauge[j] = fmax(res->gauge[1 - j], 0.1 * MODEL_PA);
	/* The band is twice the RMSE target: 6 % (12 % with one accelerometer). */
	c->band = sc->mask == 3 ? 0.06 : 0.12;
	c->t_conv = -1.0;
	c->next_win = OSR_LABEL;
	for (int j = 0; j < 2; j++)
		pl->reg[j].control = PROTO_CW_ENABLE;
	pl->next_sample = 1.0 / sc->fs; /* what the first plant_advance sets */
	long steps = lround(sc->duration / INTEG_RT_STEP);
	long per_tick = lround(1.0 / (OSR_TICK_HZ * INTEG_RT_STEP));
	c->last_next = pl->next_sample;
	for (long k = 0; k < steps; k++) {
		pl->reg[0].sp_pa = osr_gauge(sc->p1);
		pl->reg[1].sp_pa = osr_gauge(sc->p2);
		double t = (double)(k + 1) * INTEG_RT_STEP;
		int rc = plant_advance(pl, t, osr_emit, c);
		if (rc != 0)
			return res->err = rc;
		osr_sync_truth(c);
		osr_release(c, t);
		if (res->err)
			return res->err;
		if ((k + 1) % per_tick == 0)
			osr_tick(c, t);
	}
	for (int j = 0; j < 2; j++) {
		double n = c->nse ? (double)c->nse : 1.0;
		res->rmse[j] = sqrt(c->se[j] / n);
		res->rmse_ol[j] = sqrt(c->se_ol[j] / n);
		res->sd[j] = c->sdsum[j] / n;
		double nt = res->ticks ? (double)res->ticks : 1.0;
		res->rmse_tick[j] = sqrt(c->se_tick[j] / nt);
		res->rmse_held[j] = sqrt(c->se_held[j] / nt);
		res->rmse_tick_body[j] =
		    rms_body(c->e_tick[j], res->ticks < OSR_MAXTICK ? res->ticks : OSR_MAXTICK);
	}
	res->t_conv = c->t_conv >= 0.0 ? c->t_conv : INFINITY;
	struct obs_estimate e;
	obs_get(&c->ob, &e);
	res->faults = e.faults;
	res->reinits = e.reinits;
#ifdef OSR_DEBUG
	obs_get(&c->ol, &e);
	fprintf(stderr, "open loop: reinits %u faults %x\n", e.reinits, e.faults);
#endif
	return 0;
}

int osr_run(const struct osr_scn *sc, const struct osr_hooks *hk, struct osr_result *res)
{
	static const struct osr_hooks none;
	memset(res, 0, sizeof(*res));
	res->over_supply[0] = res->over_supply[1] = -INFINITY;
	/* A few hundred KB each: on the heap, so that runs may nest or overlap. */
	struct osr_ctx *c = calloc(1, sizeof(*c));
	struct plant *pl = calloc(1, sizeof(*pl));
	int rc = c && pl ? osr_run_in(c, pl, sc, hk ? hk : &none, res) : (res->err = -ENOMEM);
	free(c);
	free(pl);
	return rc;
}
