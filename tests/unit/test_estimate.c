/* test_estimate.c — the observer inside the core (daemon/core/estimate.c)
 * against the plant's own CAN nodes: supplies from the regulators' actual
 * values, accelerations from the ADC frames, decoded by the codec. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "tests/unit/support.h"
#include "daemon/core/estimate.h"
#include "plant/deliver.h"
#include "plant/nodes.h"

struct bench {
	struct plant pl;
	struct est est;
	struct proto_config pc;
	double se[2];
	unsigned n;
};

static void to_est(void *ctx, double t, const struct canfd_frame *f, bool fd)
{
	struct bench *b = ctx;
	struct proto_event ev;
	if (proto_decode(&b->pc, f, fd, &ev) < 0)
		return;
	if (ev.kind == PROTO_K_ADC)
		est_adc(&b->est, &ev.u.adc, t);
	else if (ev.kind == PROTO_K_REG_ACTUAL)
		est_supply(&b->est, (unsigned)(ev.node - PROTO_NODE_REG1), ev.u.actual.actual_pa);
}

static void setup_bench(struct bench *b, double p1, double p2, unsigned chan_mask)
{
	struct plant_cfg pc;
	struct est_cfg ec;
	memset(b, 0, sizeof(*b));
	plant_cfg_default(&pc);
	pc.autostart = true;
	pc.master_timeout_s = 0;
	pc.adc_chan_mask = chan_mask;
	plant_init(&b->pl, &pc);
	for (int r = 0; r < 2; r++)
		b->pl.reg[r].control = PROTO_CW_ENABLE;
	b->pl.reg[0].sp_pa = p1;
	b->pl.reg[1].sp_pa = p2;
	b->pc = pc.proto;
	test_est_cfg(&ec);
	if (!(chan_mask & 1u))
		ec.chan_elem[0] = -1;
	assert_int_equal(est_init(&b->est, &ec), 0);
}

/* Runs to time t_end in 1 ms steps, accumulating the pressure error after
 * t_score. */
static void run(struct bench *b, double t_end, double t_score)
{
	while (b->pl.t < t_end - 1e-9) {
		assert_int_equal(plant_advance(&b->pl, b->pl.t + 0.001, to_est, b), 0);
		double pk[2];
		if (b->pl.t < t_score || !est_pk(&b->est, b->pl.t, pk))
			continue;
		for (int k = 0; k < 2; k++) {
			double e = pk[k] - (b->pl.x[MODEL_PK1 + k] - MODEL_PA);
			b->se[k] += e * e;
		}
		b->n++;
	}
}

static void test_pressures_tracked_in_autovibration(void **state)
{
	(void)state;
	static struct bench b;
	setup_bench(&b, 60e3, 100e3, 3u);
	run(&b, 4.0, 2.0);
	double rms1 = sqrt(b.se[0] / b.n), rms2 = sqrt(b.se[1] / b.n);
	/* Same model in plant and observer here: well inside the 3 %
	 * of the gauge supply (1.8 / 3.0 kPa); mismatch is obs-score's job. */
	assert_true(rms1 < 0.03 * 60e3);
	assert_true(rms2 < 0.03 * 100e3);
	struct mode_measures ms;
	assert_true(est_due(&b.est, b.pl.t, &ms));
	assert_true(ms.valid);
	assert_false(ms.observer_fault);
	assert_int_equal(ms.regime, PROTO_RG_HARMONIC);
	assert_true(ms.f_hz[1] > 12.0 && ms.f_hz[1] < 22.0);
	assert_true(ms.a_m[1] > 3e-3);
}

/* est_shed: a daemon behind its bus leaves the tick's forecast out, and
 * nothing else.  The filter and the measures see every instant as they
 * would have (bit for bit the run that never shed), the estimate at a tick
 * is still there and still tracks, the instants left out are counted, and
 * the forecast takes every instant again once the daemon caught up. */
static void test_shed_leaves_filter_and_measures_alone(void **state)
{
	(void)state;
	static struct bench a, b;
	setup_bench(&a, 60e3, 100e3, 3u);
	setup_bench(&b, 60e3, 100e3, 3u);
	run(&a, 2.0, 10.0);
	run(&b, 2.0, 10.0);
	uint64_t from = b.est.obs.samples;
	est_shed(&b.est, true);
	run(&a, 2.5, 2.0);
	run(&b, 2.5, 2.0);
	/* The forecast took no instant since: its history ends where the
	 * shedding began. */
	assert_true(b.est.tk.h_to <= from);
	est_shed(&b.est, false);
	assert_int_equal(b.est.shed_instants, b.est.obs.samples - from);
	assert_true(b.est.shed_instants > 900); /* 0.5 s at 2 kHz */
	assert_int_equal(a.est.shed_instants, 0);
	/* Shedding, the tick's estimate still tracked the chambers. */
	assert_true(b.n > 400);
	assert_true(sqrt(b.se[0] / b.n) < 0.03 * 60e3);
	assert_true(sqrt(b.se[1] / b.n) < 0.03 * 100e3);
	run(&a, 3.0, 10.0);
	run(&b, 3.0, 10.0);
	assert_memory_equal(a.est.obs.s, b.est.obs.s, sizeof(a.est.obs.s));
	assert_memory_equal(&a.est.meas, &b.est.meas, sizeof(a.est.meas));
	/* Caught up: every instant goes to the forecast again. */
	assert_int_equal(b.est.tk.h_to, b.est.obs.samples);
	assert_true(b.est.tk.h_to - b.est.tk.h_from > 900);
}

static void test_rest_gives_rest_and_no_pressure(void **state)
{
	(void)state;
	static struct bench b;
	setup_bench(&b, 0, 0, 3u);
	run(&b, 2.0, 1.0);
	double pk[2];
	assert_true(est_pk(&b.est, b.pl.t, pk));
	assert_true(fabs(pk[0]) < 2e3 && fabs(pk[1]) < 2e3);
	struct mode_measures ms;
	assert_true(est_due(&b.est, b.pl.t, &ms));
	assert_false(ms.observer_fault);
	assert_int_equal(ms.regime, PROTO_RG_REST);
}

static void test_measures_wait_for_warmup_and_period(void **state)
{
	(void)state;
	static struct bench b;
	struct mode_measures ms;
	setup_bench(&b, 60e3, 100e3, 2u);	 /* working body only */
	assert_false(est_due(&b.est, 0.0, &ms)); /* nothing received yet */
	run(&b, 0.5, 10.0);
	assert_false(est_due(&b.est, b.pl.t, &ms)); /* inside the 1 s warm-up */
	run(&b, 1.2, 10.0);
	assert_true(est_due(&b.est, b.pl.t, &ms));
	assert_false(est_due(&b.est, b.pl.t + 0.05, &ms)); /* 0.1 s period */
	assert_true(est_due(&b.est, b.pl.t + 0.1, &ms));
	assert_int_equal(b.est.samples_ignored, 0);
}

/* Every fifth ADC frame lost: the estimate survives with the gaps predicted
 * through, and the gaps are counted. */
static void drop_some(void *ctx, double t, const struct canfd_frame *f, bool fd)
{
	static unsigned k;
	struct bench *b = ctx;
	if ((f->can_id & CAN_SFF_MASK) == proto_cob_id(&b->pc, PROTO_F_ADC_SAMPLES) && ++k % 5 == 0)
		return;
	to_est(ctx, t, f, fd);
}

static void test_lost_frames_predicted_through(void **state)
{
	(void)state;
	static struct bench b;
	setup_bench(&b, 60e3, 100e3, 3u);
	while (b.pl.t < 4.0 - 1e-9) {
		assert_int_equal(plant_advance(&b.pl, b.pl.t + 0.001, drop_some, &b), 0);
		double pk[2];
		if (b.pl.t < 2.0 || !est_pk(&b.est, b.pl.t, pk))
			continue;
		for (int k = 0; k < 2; k++) {
			double e = pk[k] - (b.pl.x[MODEL_PK1 + k] - MODEL_PA);
			b.se[k] += e * e;
		}
		b.n++;
	}
	assert_true(b.est.seq_gaps > 1000);
	/* The observer's clock stayed the ADC's: 4 s at 2 kHz, less rounding. */
	assert_true(b.est.obs.samples > 7990 && b.est.obs.samples <= 8000);
	assert_true(sqrt(b.se[1] / b.n) < 0.03 * 100e3);
	/* So did the measures': the working body's frequency is the one of a
	 * run that lost nothing (a measure that skipped the lost instants
	 * would run 20 % slow and read the frequency 25 % high). */
	static struct bench ref;
	struct meas_result r, rr;
	setup_bench(&ref, 60e3, 100e3, 3u);
	assert_int_equal(plant_advance(&ref.pl, 4.0, to_est, &ref), 0);
	meas_get(&b.est.meas, &r);
	meas_get(&ref.est.meas, &rr);
	assert_true(rr.e[1].f > 5.0);
	if (!(fabs(r.e[1].f - rr.e[1].f) < 0.01 * rr.e[1].f))
		fail_msg("f2 %.3f Hz with lost frames, %.3f Hz without", r.e[1].f, rr.e[1].f);
}

/* Frames held as a 10 ms burst adapter would, from a node whose clock runs
 * 100 ppm fast. */
struct late_bench {
	struct bench b;
	struct plant_deliver dl;
	struct {
		struct canfd_frame f;
		bool fd;
		double rx;
	} q[256];
	unsigned qh, qn;
	bool silent;
};

static void to_queue(void *ctx, double t, const struct canfd_frame *f, bool fd)
{
	struct late_bench *lb = ctx;
	if (lb->silent || lb->qn == 256)
		return;
	unsigned i = (lb->qh + lb->qn++) % 256;
	lb->q[i].f = *f;
	lb->q[i].fd = fd;
	lb->q[i].rx = plant_deliver_rx(&lb->dl, t);
}

static void late_step(struct late_bench *lb)
{
	assert_int_equal(plant_advance(&lb->b.pl, lb->b.pl.t + 0.001, to_queue, lb), 0);
	while (lb->qn && lb->q[lb->qh].rx <= lb->b.pl.t + 1e-9) {
		to_est(&lb->b, lb->q[lb->qh].rx, &lb->q[lb->qh].f, lb->q[lb->qh].fd);
		lb->qh = (lb->qh + 1) % 256;
		lb->qn--;
	}
}

/* The core's estimate at its ticks under 10 ms bursts from a node 100 ppm
 * fast: the clock's drift is found, every tick reads the state carried to
 * it (within 3 % of gauge supply, as test_pressures_tracked_in_autovibration
 * as sent), not the newest instant's, never stale. */
static void test_tick_estimate_bursts_and_drift(void **state)
{
	(void)state;
	static struct late_bench lb;
	memset(&lb, 0, sizeof(lb));
	setup_bench(&lb.b, 60e3, 100e3, 3u);
	lb.b.pl.cfg.adc_clock_ppm = 100.0;
	struct plant_deliver_cfg dc = { .burst_s = 0.01 };
	plant_deliver_init(&lb.dl, &dc, 3);
	double se_held = 0;
	unsigned stale = 0;
	while (lb.b.pl.t < 6.0 - 1e-9) {
		late_step(&lb);
		double pk[2];
		if (lb.b.pl.t < 3.0 || !est_pk(&lb.b.est, lb.b.pl.t, pk))
			continue;
		stale += lb.b.est.stale;
		struct obs_estimate held;
		obs_get(&lb.b.est.obs, &held);
		for (int k = 0; k < 2; k++) {
			double truth = lb.b.pl.x[MODEL_PK1 + k] - MODEL_PA;
			lb.b.se[k] += (pk[k] - truth) * (pk[k] - truth);
			se_held += (held.pk_gauge[k] - truth) * (held.pk_gauge[k] - truth);
		}
		lb.b.n++;
	}
	struct sclock_state cs;
	est_clock(&lb.b.est, &cs);
	assert_true(cs.locked);
	/* The plant samples on its 0.25 ms steps and the bursts are
	 * commensurate with the frames: +-250 us of offset noise over the 3 s
	 * this run's line has, so +-40 ppm (test_sclock pins the clean case). */
	if (fabs(cs.drift_ppm - 100.0) > 40.0)
		fail_msg("drift %.1f ppm, 100 expected", cs.drift_ppm);
	assert_int_equal(cs.steps, 0);
	assert_int_equal(stale, 0);
	double rms1 = sqrt(lb.b.se[0] / lb.b.n), rms2 = sqrt(lb.b.se[1] / lb.b.n);
	double rms_held = sqrt(se_held / (2.0 * lb.b.n));
	if (!(rms1 < 0.03 * 60e3 && rms2 < 0.03 * 100e3))
		fail_msg("at the tick: pk1 %.2f kPa, pk2 %.2f kPa", rms1 / 1e3, rms2 / 1e3);
	assert_true(rms_held > 3.0 * fmax(rms1, rms2));
	struct proto_status_clock sc;
	est_clock_status(&lb.b.est, &sc);
	assert_true(sc.clock_flags & PROTO_CLOCK_LOCKED);
	assert_false(sc.clock_flags & PROTO_CLOCK_STALE);
}

/* The core's ticks against a plant whose springs are 15 % stiffer and
 * whose seat radii 15 % smaller than the observer's rig (a model that is
 * not exact, as a real rig's is not): under 10 ms bursts through est, the
 * RMSE at the ticks from 3 s to 6 s is within 1.2x of the same run as
 * sent (docs/observer.md 10: the model's forecast blended with the
 * cycle's; with the model's alone it read 1.89 against 1.07 kPa in pk1).
 * rms: the RMSE of each chamber at the ticks [Pa]. */
static void mismatch_run(double burst_s, double rms[2])
{
	static struct late_bench lb;
	memset(&lb, 0, sizeof(lb));
	setup_bench(&lb.b, 60e3, 100e3, 3u);
	static const char *const keys[] = { "c1", "c2", "k1", "k2" };
	for (size_t i = 0; i < sizeof(keys) / sizeof(keys[0]); i++) {
		double v;
		assert_int_equal(model_param_get(&lb.b.pl.cfg.model, keys[i], &v), 0);
		assert_int_equal(model_param_set(&lb.b.pl.cfg.model, keys[i], 1.15 * v), 0);
	}
	for (int j = 0; j < 2; j++)
		lb.b.pl.cfg.model.ch[j].rs *= 0.85;
	struct plant_deliver_cfg dc = { .burst_s = burst_s };
	plant_deliver_init(&lb.dl, &dc, 3);
	while (lb.b.pl.t < 6.0 - 1e-9) {
		late_step(&lb);
		double pk[2];
		if (lb.b.pl.t < 3.0 || !est_pk(&lb.b.est, lb.b.pl.t, pk))
			continue;
		for (int k = 0; k < 2; k++) {
			double e = pk[k] - (lb.b.pl.x[MODEL_PK1 + k] - MODEL_PA);
			lb.b.se[k] += e * e;
		}
		lb.b.n++;
	}
	for (int k = 0; k < 2; k++)
		rms[k] = sqrt(lb.b.se[k] / lb.b.n);
}

static void test_tick_estimate_mismatch_bursts(void **state)
{
	(void)state;
	double sent[2], burst[2];
	mismatch_run(0.0, sent);
	mismatch_run(0.01, burst);
	for (int k = 0; k < 2; k++)
		if (burst[k] > 1.2 * sent[k])
			fail_msg("pk%d: %.2f kPa at the ticks under 10 ms bursts, %.2f kPa as sent",
				 k + 1, burst[k] / 1e3, sent[k] / 1e3);
}

/* The bench at 60 / 100 kPa, frames delivered as sent, run 1.5 s: the
 * filter settled, for the tests of what a silence does. */
static void settled_bench(struct late_bench *lb)
{
	memset(lb, 0, sizeof(*lb));
	setup_bench(&lb->b, 60e3, 100e3, 3u);
	struct plant_deliver_cfg dc = { 0 };
	plant_deliver_init(&lb->dl, &dc, 3);
	while (lb->b.pl.t < 1.5 - 1e-9)
		late_step(lb);
}

/* The ADC goes silent: once a tick lies stale_s past the newest instant
 * the estimate is flagged stale, held where the prediction stopped, and the
 * mode machine gets no pressure; data again, and it is fresh. */
static void test_stale_flag(void **state)
{
	(void)state;
	static struct late_bench lb;
	settled_bench(&lb);
	double pk[2], pk_at[2];
	assert_true(est_pk(&lb.b.est, lb.b.pl.t, pk));
	assert_false(lb.b.est.stale);
	lb.silent = true;
	double t_quiet = lb.b.pl.t;
	while (lb.b.pl.t < t_quiet + 0.02 - 1e-9)
		late_step(&lb);
	assert_true(est_pk(&lb.b.est, lb.b.pl.t, pk));
	assert_false(lb.b.est.stale); /* 20 ms: inside the 25 ms bound */
	while (lb.b.pl.t < t_quiet + 0.05 - 1e-9)
		late_step(&lb);
	assert_true(est_pk(&lb.b.est, lb.b.pl.t, pk));
	assert_true(lb.b.est.stale);
	assert_true(est_pk(&lb.b.est, lb.b.pl.t + 0.1, pk_at));
	assert_memory_equal(pk, pk_at, sizeof(pk)); /* held at the bound */
	struct mode_measures ms;
	assert_true(est_due(&lb.b.est, lb.b.pl.t, &ms));
	/* Stale: the pressures to judge are the upper bound, supply at least. */
	assert_true(ms.pk_valid);
	assert_true(ms.pk_pa[0] >= 60e3 - 200.0 && ms.pk_pa[1] >= 100e3 - 200.0);
	lb.silent = false;
	for (int i = 0; i < 150; i++)
		late_step(&lb);
	assert_true(est_pk(&lb.b.est, lb.b.pl.t, pk));
	assert_false(lb.b.est.stale);
	assert_true(est_due(&lb.b.est, lb.b.pl.t, &ms));
	assert_true(ms.pk_valid);
}

/* The ADC's frames are lost for 0.5 s, more than its 8-bit counter's
 * period (256 frames, 0.19 s): the counter reads the gap 512 frames short.
 * The sample clock restarts once the frames after it have come at the
 * node's pace for 25 ms (host time says the first cannot be the counter's
 * next, and no backlog follows it), so 50 ms later the estimate is fresh
 * again, carried a few ms at most, and no step of the node's clock is
 * counted (before: every arrival read 0.38 s late, the estimate stale for
 * the hold time, 1 s, then a step). */
static void test_silence_longer_than_counter_period(void **state)
{
	(void)state;
	static struct late_bench lb;
	settled_bench(&lb);
	lb.silent = true;
	double t_quiet = lb.b.pl.t;
	while (lb.b.pl.t < t_quiet + 0.5 - 1e-9)
		late_step(&lb);
	lb.silent = false;
	for (int i = 0; i < 50; i++)
		late_step(&lb);
	double pk[2];
	assert_true(est_pk(&lb.b.est, lb.b.pl.t, pk));
	struct sclock_state s;
	est_clock(&lb.b.est, &s);
	if (lb.b.est.stale || !(lb.b.est.reach < 5e-3))
		fail_msg("50 ms after the silence: %s, carried %.1f ms",
			 lb.b.est.stale ? "stale" : "fresh", 1e3 * lb.b.est.reach);
	assert_int_equal(s.steps, 0);
	assert_int_equal(s.gaps, 1);
}

/* The overpressure check is not skipped while the estimate is stale: the
 * ADC goes silent in autovibration at 60 / 100 kPa with limits of 90 kPa,
 * which the chambers (about 20 kPa on average) never reach but the supply
 * of chamber 2 exceeds.  Fresh: no fault; stale: OVERPRESSURE2, since the
 * chamber may be anywhere up to its supply; fresh again: none. */
static void test_stale_estimate_still_judged_for_overpressure(void **state)
{
	(void)state;
	static struct late_bench lb;
	struct mode_cfg mc;
	struct mode m;
	struct mode_measures ms;
	struct mode_result r = { 0 };
	memset(&lb, 0, sizeof(lb));
	setup_bench(&lb.b, 60e3, 100e3, 3u);
	struct plant_deliver_cfg dc = { 0 };
	plant_deliver_init(&lb.dl, &dc, 3);
	test_mode_cfg(&mc);
	mc.overpressure_pa[0] = mc.overpressure_pa[1] = 90e3;
	assert_int_equal(mode_init(&m, &mc, 0.0), 0);
	while (lb.b.pl.t < 1.5 - 1e-9)
		late_step(&lb);
	assert_true(est_due(&lb.b.est, lb.b.pl.t, &ms));
	mode_on_measures(&m, &ms, lb.b.pl.t, &r);
	assert_int_equal(r.fault, 0);
	lb.silent = true;
	double t_quiet = lb.b.pl.t;
	/* 0.1 s: fewer frames than the 8-bit counter wraps after (0.19 s). */
	while (lb.b.pl.t < t_quiet + 0.1 - 1e-9)
		late_step(&lb);
	assert_true(est_due(&lb.b.est, lb.b.pl.t, &ms));
	assert_true(lb.b.est.stale);
	memset(&r, 0, sizeof(r));
	mode_on_measures(&m, &ms, lb.b.pl.t, &r);
	assert_int_equal(r.fault, PROTO_FAULT_OVERPRESSURE2);
	lb.silent = false;
	for (int i = 0; i < 150; i++)
		late_step(&lb);
	assert_true(est_due(&lb.b.est, lb.b.pl.t, &ms));
	assert_false(lb.b.est.stale);
	memset(&r, 0, sizeof(r));
	mode_on_measures(&m, &ms, lb.b.pl.t, &r);
	assert_int_equal(r.fault, 0);
}

/* The plant's ADC node clock (--clock-ppm, --clock-jitter): 1000 ppm fast
 * sends 0.1 % more frames in the same time; jitter moves the frames' send
 * times but not their number. */
struct adc_count {
	struct proto_config pc;
	unsigned long n;
	double t[4096];
};

static void count_adc(void *ctx, double t, const struct canfd_frame *f, bool fd)
{
	struct adc_count *c = ctx;
	(void)fd;
	if ((f->can_id & CAN_SFF_MASK) == proto_cob_id(&c->pc, PROTO_F_ADC_SAMPLES)) {
		if (c->n < 4096)
			c->t[c->n] = t;
		c->n++;
	}
}

static unsigned long adc_frames(double ppm, double jitter_s, struct adc_count *c)
{
	static struct plant pl;
	struct plant_cfg cfg;
	plant_cfg_default(&cfg);
	cfg.autostart = true;
	cfg.master_timeout_s = 0;
	cfg.adc_clock_ppm = ppm;
	cfg.adc_clock_jitter_s = jitter_s;
	memset(c, 0, sizeof(*c));
	c->pc = cfg.proto;
	plant_init(&pl, &cfg);
	assert_int_equal(plant_advance(&pl, 3.0, count_adc, c), 0);
	return c->n;
}

static void test_plant_adc_clock(void **state)
{
	(void)state;
	static struct adc_count a, b, j;
	unsigned long n0 = adc_frames(0, 0, &a), n1 = adc_frames(1000, 0, &b);
	unsigned long nj = adc_frames(0, 2e-4, &j);
	assert_true(n0 >= 3999 && n0 <= 4000); /* 3 s x 2 kHz x 2 channels / 3 */
	if (!(fabs((double)n1 / (double)n0 - 1.001) < 3e-4))
		fail_msg("1000 ppm: %lu frames against %lu", n1, n0);
	assert_true(nj + 1 >= n0 && nj <= n0 + 1);
	unsigned moved = 0;
	for (unsigned i = 0; i < 4000 && i < nj; i++)
		moved += fabs(j.t[i] - a.t[i]) > 1e-9;
	assert_true(moved > 1000);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_pressures_tracked_in_autovibration),
		cmocka_unit_test(test_shed_leaves_filter_and_measures_alone),
		cmocka_unit_test(test_rest_gives_rest_and_no_pressure),
		cmocka_unit_test(test_measures_wait_for_warmup_and_period),
		cmocka_unit_test(test_lost_frames_predicted_through),
		cmocka_unit_test(test_tick_estimate_bursts_and_drift),
		cmocka_unit_test(test_tick_estimate_mismatch_bursts),
		cmocka_unit_test(test_stale_flag),
		cmocka_unit_test(test_silence_longer_than_counter_period),
		cmocka_unit_test(test_stale_estimate_still_judged_for_overpressure),
		cmocka_unit_test(test_plant_adc_clock),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
