/* test_mode.c — the mode machine (daemon/core/mode.c) and the [program]
 * runner (daemon/core/prog.c).
 *
 * The transition table is checked against an independent, hand-written
 * expectation for EVERY (state, event) pair, including the pairs that must
 * be ignored, plus each guard's refusing variant; a last test asserts that
 * every row of mode_table[] was taken at least once, so a row added without
 * a test fails here.  docs/modes.md must contain the table as generated. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "tests/unit/support.h"
#include "daemon/core/mode.h"
#include "daemon/core/prog.h"
#include "gen/gen.h"
#include "protocol/proto.h"

static unsigned row_hits[64];

static struct mode_cfg cfg_default(void)
{
	struct mode_cfg c;
	test_mode_cfg(&c);
	c.confirm_timeout_s = 3.0; /* the timelines below step through 3 s attempts */
	return c;
}

static int ev(struct mode *m, enum mode_event e, const struct mode_cmd *c, bool ok,
	      struct mode_result *r)
{
	memset(r, 0, sizeof(*r));
	int row = mode_event(m, e, c, ok, m->t, r);
	if (row >= 0)
		row_hits[row]++;
	return row;
}

static const struct mode_cmd AC = { .mode = PROTO_MODE_AIR_CUSHION };

static void tick(struct mode *m, double dt, const struct mode_regs *regs, struct mode_result *r)
{
	memset(r, 0, sizeof(*r));
	r->row = -1;
	mode_tick(m, regs, m->t + dt, r);
	if (r->row >= 0 && r->row < 64)
		row_hits[r->row]++;
}

/* Advances time by dt and hands in one measure showing regime. */
static void measure_at(struct mode *m, double dt, uint8_t regime, bool valid, struct mode_result *r)
{
	struct mode_measures ms = { .valid = valid, .regime = regime };
	memset(r, 0, sizeof(*r));
	r->row = -1;
	mode_on_measures(m, &ms, m->t + dt, r);
	if (r->row >= 0 && r->row < 64)
		row_hits[r->row]++;
}

static void measures(struct mode *m, uint8_t regime, struct mode_result *r)
{
	measure_at(m, 0.0, regime, true, r);
}

/* Brings a fresh machine into state st (held states via a full transition). */
static void reach(struct mode *m, uint8_t st)
{
	struct mode_cfg c = cfg_default();
	c.law_ok[PROTO_LAW_NON_HARMONIC] = true;
	assert_int_equal(mode_init(m, &c, 0.0), 0);
	struct mode_result r;
	struct mode_cmd cmd = { .mode = st };
	switch (st) {
	case MODE_S_IDLE:
		return;
	case MODE_S_AIR_CUSHION:
	case MODE_S_AUTOVIBRATION:
	case MODE_S_PULSATING:
	case MODE_S_AIR_CUSHION_HIGH:
		assert_true(ev(m, MODE_EV_SET, &cmd, false, &r) >= 0);
		for (int i = 0; i < 300 && m->st == MODE_S_RAMPING; i++)
			tick(m, 0.01, NULL, &r);
		assert_int_equal(m->st, MODE_S_CONFIRMING);
		measures(m, mode_regime_of(st, m->law), &r);
		measures(m, mode_regime_of(st, m->law), &r);
		break;
	case MODE_S_RAMPING:
		assert_true(ev(m, MODE_EV_SET, &AC, false, &r) >= 0);
		break;
	case MODE_S_CONFIRMING:
		assert_true(ev(m, MODE_EV_SET, &AC, false, &r) >= 0);
		tick(m, 1.0, NULL, &r);
		break;
	case MODE_S_FAULT:
		ev(m, MODE_EV_FAULT, NULL, false, &r);
		break;
	case MODE_S_STOPPING:
		ev(m, MODE_EV_STOP, NULL, false, &r);
		break;
	}
	assert_int_equal(m->st, st);
}

#define SAME  (-1)
#define IGN   (-2) /* no row: ignored */
#define TGT   (-3) /* the target mode */
#define NOREP 0xFF

struct expect {
	int to;
	uint8_t reply;
};

/* Hand-written expectation per state and event (valid AIR_CUSHION command,
 * reset with the nodes back, first confirmation timeout). */
static struct expect expected(uint8_t st, enum mode_event e)
{
	bool held = st <= MODE_S_AIR_CUSHION_HIGH;
	bool live = held || st == MODE_S_RAMPING || st == MODE_S_CONFIRMING;
	switch (e) {
	case MODE_EV_SET:
		if (live)
			return (struct expect){ MODE_S_RAMPING, PROTO_REPLY_ACCEPTED };
		return (struct expect){ SAME, st == MODE_S_FAULT ? PROTO_REPLY_IN_FAULT
								 : PROTO_REPLY_BUSY };
	case MODE_EV_RESET:
		if (live)
			return (struct expect){ SAME, PROTO_REPLY_NOT_IN_FAULT };
		if (st == MODE_S_FAULT)
			return (struct expect){ MODE_S_IDLE, PROTO_REPLY_ACCEPTED };
		return (struct expect){ SAME, PROTO_REPLY_BUSY };
	case MODE_EV_RAMP_DONE:
		return (struct expect){ st == MODE_S_RAMPING ? MODE_S_CONFIRMING : IGN, NOREP };
	case MODE_EV_CONFIRMED:
		return (struct expect){ st == MODE_S_CONFIRMING ? TGT : IGN, NOREP };
	case MODE_EV_TIMEOUT:
		return (struct expect){ st == MODE_S_CONFIRMING ? MODE_S_CONFIRMING : IGN, NOREP };
	case MODE_EV_FAULT:
		return (struct expect){ st == MODE_S_STOPPING ? SAME : MODE_S_FAULT, NOREP };
	case MODE_EV_STOP:
		return (struct expect){ st == MODE_S_STOPPING ? IGN : MODE_S_STOPPING, NOREP };
	case MODE_EV_LOST: /* IDLE has no regime to lose: its vent check covers it */
		return (struct expect){ held && st != MODE_S_IDLE ? MODE_S_CONFIRMING : IGN,
					NOREP };
	default:
		return (struct expect){ IGN, NOREP };
	}
}

static void test_every_state_event_pair(void **state)
{
	(void)state;
	for (uint8_t st = 0; st < MODE_S_COUNT; st++)
		for (int e = 0; e < MODE_EV_COUNT; e++) {
			struct mode m;
			struct mode_result r;
			reach(&m, st);
			uint8_t target = m.target;
			struct expect x = expected(st, (enum mode_event)e);
			int row =
			    ev(&m, (enum mode_event)e, e == MODE_EV_SET ? &AC : NULL, true, &r);
			int want = x.to == SAME	 ? st
				   : x.to == TGT ? target
				   : x.to == IGN ? st
						 : x.to;
			if (m.st != want || (x.to == IGN) != (row < 0))
				fail_msg("state %s, event %s: got state %s (row %d), want %s%s",
					 mode_state_name(st), mode_event_name((uint8_t)e),
					 mode_state_name(m.st), row, mode_state_name((uint8_t)want),
					 x.to == IGN ? " (ignored)" : "");
			if (x.reply != NOREP && r.reply != x.reply)
				fail_msg("state %s, event %s: reply %u, want %u",
					 mode_state_name(st), mode_event_name((uint8_t)e), r.reply,
					 x.reply);
		}
}

static void expect_refused(uint8_t st, const struct mode_cmd *c, uint8_t reply, const char *why)
{
	struct mode m;
	struct mode_result r;
	reach(&m, st);
	m.cfg.law_ok[PROTO_LAW_NON_HARMONIC] = false;
	snprintf(m.cfg.law_why[PROTO_LAW_NON_HARMONIC], MODE_WHY_LEN, "needs lk1 != lk2");
	struct mode before = m;
	int row = ev(&m, MODE_EV_SET, c, false, &r);
	assert_true(row >= 0);
	assert_int_equal(r.reply, reply);
	assert_non_null(strstr(r.why, why));
	assert_false(r.changed);
	assert_int_equal(m.st, before.st);
	assert_int_equal(m.target, before.target);
	assert_true(m.sp_pa[0] == before.sp_pa[0] && m.sp_pa[1] == before.sp_pa[1]);
}

/* Each refusing guard in each live state: reply, reason, state unchanged. */
static void test_invalid_commands_refused_in_every_live_state(void **state)
{
	(void)state;
	const uint8_t live[] = { MODE_S_IDLE,	   MODE_S_AIR_CUSHION,	    MODE_S_AUTOVIBRATION,
				 MODE_S_PULSATING, MODE_S_AIR_CUSHION_HIGH, MODE_S_RAMPING,
				 MODE_S_CONFIRMING };
	for (unsigned i = 0; i < sizeof(live); i++) {
		struct mode_cmd bad_mode = { .mode = PROTO_MODE_FAULT };
		struct mode_cmd bad_law = { .mode = PROTO_MODE_PULSATING,
					    .law = PROTO_LAW_HARMONIC };
		struct mode_cmd idle_p = { .mode = PROTO_MODE_IDLE, .p_valid = { true, false } };
		struct mode_cmd nonh = { .mode = PROTO_MODE_AUTOVIBRATION,
					 .law = PROTO_LAW_NON_HARMONIC };
		struct mode_cmd over = { .mode = PROTO_MODE_AIR_CUSHION,
					 .p_valid = { false, true },
					 .p_pa = { 0, 900e3 } };
		struct mode_cmd neg = { .mode = PROTO_MODE_AIR_CUSHION,
					.p_valid = { true, false },
					.p_pa = { -1, 0 } };
		expect_refused(live[i], &bad_mode, PROTO_REPLY_UNKNOWN_CMD, "not a commandable");
		expect_refused(live[i], &bad_law, PROTO_REPLY_UNKNOWN_CMD, "autovibration only");
		expect_refused(live[i], &idle_p, PROTO_REPLY_UNKNOWN_CMD, "override");
		expect_refused(live[i], &nonh, PROTO_REPLY_LAW_UNREACHABLE, "lk1 != lk2");
		expect_refused(live[i], &over, PROTO_REPLY_PRESSURE_LIMIT, "reg2_max_pa");
		expect_refused(live[i], &neg, PROTO_REPLY_PRESSURE_LIMIT, "reg1_max_pa");
	}
	/* A configured supply above the regulator limit is refused too. */
	struct mode m;
	struct mode_result r;
	reach(&m, MODE_S_IDLE);
	m.cfg.sp_max_pa[0] = 300e3;
	struct mode_cmd ach = { .mode = PROTO_MODE_AIR_CUSHION_HIGH };
	ev(&m, MODE_EV_SET, &ach, false, &r);
	assert_int_equal(r.reply, PROTO_REPLY_PRESSURE_LIMIT);
	assert_int_equal(m.st, MODE_S_IDLE);
}

static void test_reset_refused_while_cause_persists(void **state)
{
	(void)state;
	struct mode m;
	struct mode_result r;
	reach(&m, MODE_S_FAULT);
	ev(&m, MODE_EV_RESET, NULL, false, &r);
	assert_int_equal(r.reply, PROTO_REPLY_IN_FAULT);
	assert_int_equal(m.st, MODE_S_FAULT);
	assert_non_null(strstr(r.why, "still lost"));
	ev(&m, MODE_EV_RESET, NULL, true, &r);
	assert_int_equal(r.reply, PROTO_REPLY_ACCEPTED);
	assert_int_equal(m.st, MODE_S_IDLE);
}

static void test_ramp_moves_at_configured_rate(void **state)
{
	(void)state;
	struct mode m;
	struct mode_result r;
	reach(&m, MODE_S_IDLE);
	struct mode_cmd av = { .mode = PROTO_MODE_AUTOVIBRATION };
	ev(&m, MODE_EV_SET, &av, false, &r);
	assert_int_equal(r.reply, PROTO_REPLY_ACCEPTED);
	assert_int_equal(m.law, PROTO_LAW_HARMONIC); /* default law */
	assert_int_equal(mode_reported(&m), PROTO_MODE_RAMPING);
	assert_int_equal(m.pstate, PROTO_STATE_RAMPING);
	tick(&m, 0.1, NULL, &r); /* 200 kPa/s: 20 kPa each */
	assert_true(fabs(m.sp_pa[0] - 20e3) < 1e-6 && fabs(m.sp_pa[1] - 20e3) < 1e-6);
	assert_true(r.sp_changed);
	tick(&m, 0.2, NULL, &r); /* P1 stops at 60 kPa, P2 goes on to 60 */
	assert_true(fabs(m.sp_pa[0] - 60e3) < 1e-6 && fabs(m.sp_pa[1] - 60e3) < 1e-6);
	assert_int_equal(m.st, MODE_S_RAMPING);
	tick(&m, 0.2, NULL, &r);
	assert_true(m.sp_pa[1] == 100e3);
	assert_int_equal(m.st, MODE_S_CONFIRMING);
	assert_int_equal(mode_reported(&m), PROTO_MODE_RAMPING);
	assert_int_equal(m.pstate, PROTO_STATE_CONFIRMING);
	assert_int_equal(mode_control_word(&m), PROTO_CW_ENABLE);
	/* A new command mid-ramp continues from where the set points are. */
	reach(&m, MODE_S_IDLE);
	ev(&m, MODE_EV_SET, &av, false, &r);
	tick(&m, 0.1, NULL, &r);
	ev(&m, MODE_EV_SET, &AC, false, &r);
	assert_int_equal(m.from, PROTO_MODE_RAMPING);
	tick(&m, 0.025, NULL, &r);
	assert_true(fabs(m.sp_pa[0] - 15e3) < 1e-6);
}

static void test_confirmation_needs_consecutive_matching_measures(void **state)
{
	(void)state;
	struct mode m;
	struct mode_result r;
	reach(&m, MODE_S_CONFIRMING);
	measures(&m, PROTO_RG_AIR_CUSHION, &r);
	measures(&m, PROTO_RG_REST, &r); /* breaks the run */
	measures(&m, PROTO_RG_AIR_CUSHION, &r);
	assert_int_equal(m.st, MODE_S_CONFIRMING);
	struct mode_measures inval = { .valid = false, .regime = PROTO_RG_AIR_CUSHION };
	mode_on_measures(&m, &inval, m.t, &r); /* not valid: breaks it too */
	measures(&m, PROTO_RG_AIR_CUSHION, &r);
	assert_int_equal(m.st, MODE_S_CONFIRMING);
	measures(&m, PROTO_RG_AIR_CUSHION, &r);
	assert_int_equal(m.st, MODE_S_AIR_CUSHION);
	assert_int_equal(m.pstate, PROTO_STATE_CONFIRMED);
	assert_true(r.changed);
	assert_non_null(strstr(r.why, "confirmed"));
	/* Measures in a held state change nothing. */
	measures(&m, PROTO_RG_HARMONIC, &r);
	assert_int_equal(m.st, MODE_S_AIR_CUSHION);
	/* Held autovibration:non_harmonic needs the non-harmonic regime. */
	assert_int_equal(mode_regime_of(PROTO_MODE_AUTOVIBRATION, PROTO_LAW_NON_HARMONIC),
			 PROTO_RG_NON_HARMONIC);
	assert_int_equal(mode_regime_of(PROTO_MODE_AIR_CUSHION_HIGH, 0), PROTO_RG_AIR_CUSHION);
	assert_int_equal(mode_regime_of(PROTO_MODE_FAULT, 0), PROTO_RG_UNKNOWN);
}

/* No observer: retry after one timeout, the fault after the second, with the
 * reason; the machine itself does not enter FAULT (the caller does). */
static void test_no_measures_retry_then_confirm_timeout(void **state)
{
	(void)state;
	struct mode m;
	struct mode_result r;
	reach(&m, MODE_S_IDLE);
	ev(&m, MODE_EV_SET, &AC, false, &r);
	tick(&m, 0.1, NULL, &r);
	assert_int_equal(m.st, MODE_S_CONFIRMING);
	tick(&m, 2.9, NULL, &r);
	assert_int_equal(m.pstate, PROTO_STATE_CONFIRMING);
	tick(&m, 0.11, NULL, &r);
	assert_int_equal(m.pstate, PROTO_STATE_RETRYING);
	assert_int_equal(m.attempt, 2u);
	assert_true(r.sp_changed);
	assert_int_equal(r.fault, 0);
	tick(&m, 2.9, NULL, &r);
	assert_int_equal(r.fault, 0);
	tick(&m, 0.11, NULL, &r);
	assert_int_equal(r.fault, PROTO_FAULT_CONFIRM_TIMEOUT);
	assert_non_null(strstr(r.why, "no measures from the observer"));
	assert_int_equal(m.st, MODE_S_CONFIRMING);
	ev(&m, MODE_EV_FAULT, NULL, false, &r);
	assert_int_equal(m.st, MODE_S_FAULT);
	assert_true(m.sp_pa[0] == 0 && m.sp_pa[1] == 0);
	assert_int_equal(mode_control_word(&m), PROTO_CW_VENT);
	/* With measures that show something else, the reason names it. */
	reach(&m, MODE_S_CONFIRMING);
	measures(&m, PROTO_RG_REST, &r);
	tick(&m, 3.1, NULL, &r); /* first timeout: retry */
	assert_int_equal(r.fault, 0);
	tick(&m, 3.1, NULL, &r);
	assert_int_equal(r.fault, PROTO_FAULT_CONFIRM_TIMEOUT);
	assert_non_null(strstr(r.why, "rest"));
}

/* A confirmed regime that the measures contradict for lost_s goes back to
 * confirmation as a retry; shorter dips, invalid measures and IDLE do not. */
static void test_lost_regime_retried_then_confirm_timeout(void **state)
{
	(void)state;
	struct mode m;
	struct mode_result r;
	reach(&m, MODE_S_AUTOVIBRATION);
	assert_int_equal(m.pstate, PROTO_STATE_CONFIRMED);
	assert_int_equal(mode_set_offset(&m, 10e3, &r), 0);
	/* 2.9 s of air cushion, then harmonic again: no loss (lost_s 3 s) */
	for (int i = 0; i < 29; i++)
		measure_at(&m, 0.1, PROTO_RG_AIR_CUSHION, true, &r);
	measure_at(&m, 0.1, PROTO_RG_HARMONIC, true, &r);
	assert_int_equal(m.st, MODE_S_AUTOVIBRATION);
	/* invalid measures showing rest for 5 s: not judged */
	for (int i = 0; i < 50; i++)
		measure_at(&m, 0.1, PROTO_RG_REST, false, &r);
	assert_int_equal(m.st, MODE_S_AUTOVIBRATION);
	/* 3 s of valid air cushion: lost (the 31st or 32nd measure, 0.1 s apart) */
	int n = 0;
	while (n < 40 && m.st == MODE_S_AUTOVIBRATION) {
		measure_at(&m, 0.1, PROTO_RG_AIR_CUSHION, true, &r);
		n++;
	}
	assert_in_range(n, 31, 32);
	assert_int_equal(m.st, MODE_S_CONFIRMING);
	assert_int_equal(m.pstate, PROTO_STATE_RETRYING);
	assert_int_equal(m.attempt, 2u);
	assert_true(m.offset_pa == 0 && m.sp_pa[0] == m.goal_pa[0] && m.sp_pa[1] == m.goal_pa[1]);
	assert_int_equal(r.fault, 0);
	/* it does not come back: CONFIRM_TIMEOUT names what was seen */
	tick(&m, 3.1, NULL, &r);
	assert_int_equal(r.fault, PROTO_FAULT_CONFIRM_TIMEOUT);
	assert_non_null(strstr(r.why, "air_cushion"));
	assert_non_null(strstr(r.why, "lost and not back"));
	/* ... or it does: confirmed again, watched again */
	reach(&m, MODE_S_AIR_CUSHION_HIGH);
	for (int i = 0; i < 32 && m.st == MODE_S_AIR_CUSHION_HIGH; i++)
		measure_at(&m, 0.1, PROTO_RG_HARMONIC, true, &r);
	assert_int_equal(m.st, MODE_S_CONFIRMING);
	assert_non_null(strstr(r.why, "lost"));
	measure_at(&m, 0.1, PROTO_RG_AIR_CUSHION, true, &r);
	measure_at(&m, 0.1, PROTO_RG_AIR_CUSHION, true, &r);
	assert_int_equal(m.st, MODE_S_AIR_CUSHION_HIGH);
	assert_int_equal(m.pstate, PROTO_STATE_CONFIRMED);
	/* IDLE: motion measures never make it "lost" */
	reach(&m, MODE_S_IDLE);
	for (int i = 0; i < 60; i++)
		measure_at(&m, 0.1, PROTO_RG_HARMONIC, true, &r);
	assert_int_equal(m.st, MODE_S_IDLE);
}

static void test_idle_confirmed_by_vented_regulators(void **state)
{
	(void)state;
	struct mode m;
	struct mode_result r;
	reach(&m, MODE_S_AIR_CUSHION);
	struct mode_cmd idle = { .mode = PROTO_MODE_IDLE };
	ev(&m, MODE_EV_SET, &idle, false, &r);
	struct mode_regs regs = { .fresh = { true, true }, .actual_pa = { 9e3, 1e3 } };
	tick(&m, 0.1, &regs, &r);
	assert_int_equal(m.st, MODE_S_CONFIRMING); /* REG1 still above 5 kPa */
	regs.actual_pa[0] = 4e3;
	tick(&m, 0.01, &regs, &r);
	assert_int_equal(m.st, MODE_S_IDLE);
	assert_int_equal(mode_control_word(&m), PROTO_CW_VENT);
	/* Stale values do not confirm. */
	ev(&m, MODE_EV_SET, &idle, false, &r);
	regs.fresh[1] = false;
	tick(&m, 0.01, &regs, &r);
	tick(&m, 0.01, &regs, &r);
	assert_int_equal(m.st, MODE_S_CONFIRMING);
}

static void test_tracking_monitor(void **state)
{
	(void)state;
	struct mode m;
	struct mode_result r;
	reach(&m, MODE_S_AIR_CUSHION); /* set points 10/10 kPa */
	struct mode_regs regs = { .fresh = { true, true }, .actual_pa = { 10e3, 40e3 } };
	tick(&m, 0.01, &regs, &r);
	tick(&m, 0.98, &regs, &r);
	assert_int_equal(r.fault, 0); /* 0.98 s out of tolerance: not yet */
	regs.actual_pa[1] = 25e3;     /* back within 20 kPa: timer restarts */
	tick(&m, 0.01, &regs, &r);
	regs.actual_pa[1] = 40e3;
	tick(&m, 0.5, &regs, &r); /* out again from here */
	tick(&m, 0.49, &regs, &r);
	tick(&m, 0.49, &regs, &r);
	assert_int_equal(r.fault, 0);
	tick(&m, 0.03, &regs, &r);
	assert_int_equal(r.fault, PROTO_FAULT_TRACK_REG2);
	assert_non_null(strstr(r.why, "regulator 2"));
	/* Not judged in FAULT, nor without fresh values. */
	ev(&m, MODE_EV_FAULT, NULL, false, &r);
	tick(&m, 2.0, &regs, &r);
	assert_int_equal(r.fault, 0);
	reach(&m, MODE_S_AIR_CUSHION);
	regs.fresh[1] = false;
	tick(&m, 2.0, &regs, &r);
	tick(&m, 2.0, &regs, &r);
	assert_int_equal(r.fault, 0);
}

static void test_overpressure_and_observer_faults(void **state)
{
	(void)state;
	struct mode m;
	struct mode_result r = { 0 };
	reach(&m, MODE_S_AIR_CUSHION_HIGH);
	struct mode_measures ms = { .valid = true,
				    .regime = PROTO_RG_AIR_CUSHION,
				    .pk_valid = true,
				    .pk_pa = { 500e3, 950e3 } };
	mode_on_measures(&m, &ms, m.t, &r);
	assert_int_equal(r.fault, PROTO_FAULT_OVERPRESSURE2);
	assert_non_null(strstr(r.why, "pk2_max_pa"));
	ms.pk_valid = false; /* estimates not valid: not judged */
	memset(&r, 0, sizeof(r));
	mode_on_measures(&m, &ms, m.t, &r);
	assert_int_equal(r.fault, 0);
	ms.observer_fault = true;
	snprintf(ms.why, sizeof(ms.why), "diverged");
	mode_on_measures(&m, &ms, m.t, &r);
	assert_int_equal(r.fault, PROTO_FAULT_OBSERVER);
	assert_non_null(strstr(r.why, "diverged"));
}

static void test_hold_offset_only_when_holding_and_clamped(void **state)
{
	(void)state;
	struct mode m;
	struct mode_result r = { 0 };
	double lo, hi;
	reach(&m, MODE_S_AIR_CUSHION);
	assert_int_equal(mode_set_offset(&m, 1e3, &r), -EINVAL);
	assert_int_equal(mode_offset_band(&m, &lo, &hi), -EINVAL);
	reach(&m, MODE_S_AUTOVIBRATION); /* 60 / 100 kPa, band +-25 % */
	assert_true(mode_holding(&m));
	assert_int_equal(mode_offset_band(&m, &lo, &hi), 0);
	assert_true(fabs(lo + 15e3) < 1e-6 && fabs(hi - 15e3) < 1e-6);
	assert_int_equal(mode_set_offset(&m, 10e3, &r), 0);
	assert_true(r.sp_changed);
	assert_true(fabs(m.sp_pa[0] - 70e3) < 1e-6 && fabs(m.sp_pa[1] - 110e3) < 1e-6);
	assert_int_equal(mode_set_offset(&m, 40e3, &r), 0); /* clamped per regulator */
	assert_true(fabs(m.sp_pa[0] - 75e3) < 1e-6 && fabs(m.sp_pa[1] - 125e3) < 1e-6);
	assert_int_equal(mode_set_offset(&m, NAN, &r), -EINVAL);
}

static void test_init_rejects_bad_config(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg_default();
	c.ramp_pa_s = 0;
	assert_int_equal(mode_init(&m, &c, 0), -EINVAL);
	c = cfg_default();
	c.default_law = PROTO_LAW_DEFAULT;
	assert_int_equal(mode_init(&m, &c, 0), -EINVAL);
	c = cfg_default();
	c.confirm_n = 0;
	assert_int_equal(mode_init(&m, &c, 0), -EINVAL);
	c = cfg_default();
	c.band_frac = 1.0;
	assert_int_equal(mode_init(&m, &c, 0), -EINVAL);
	c = cfg_default();
	c.lost_s = 0;
	assert_int_equal(mode_init(&m, &c, 0), -EINVAL);
}

/* ---- program ---------------------------------------------------------------------- */

static void confirm_now(struct mode *m)
{
	struct mode_result r;
	for (int i = 0; i < 400 && m->st == MODE_S_RAMPING; i++)
		tick(m, 0.01, NULL, &r);
	measures(m, mode_regime_of(m->target, m->law), &r);
	measures(m, mode_regime_of(m->target, m->law), &r);
}

static void prog_apply(struct prog *p, struct mode *m, struct prog_action *a)
{
	memset(a, 0, sizeof(*a));
	prog_tick(p, m, m->t, a);
	if (a->cmd) {
		struct mode_result r;
		ev(m, MODE_EV_SET, &a->mode, false, &r);
		assert_int_equal(r.reply, PROTO_REPLY_ACCEPTED);
	}
}

static void test_program_walks_steps_and_loops(void **state)
{
	(void)state;
	struct prog_cfg pc = { .n = 3, .loop = true };
	pc.step[0] = (struct prog_step){ .mode = PROTO_MODE_AIR_CUSHION, .until_confirmed = true };
	pc.step[1] = (struct prog_step){ .mode = PROTO_MODE_AUTOVIBRATION,
					 .law = PROTO_LAW_HARMONIC,
					 .duration_s = 2.0,
					 .freq_hz = 16.5 };
	pc.step[2] = (struct prog_step){ .mode = PROTO_MODE_IDLE, .until_confirmed = true };
	struct prog p;
	struct mode m;
	struct prog_action a;
	struct mode_result r;
	assert_int_equal(prog_init(&p, &pc), 0);
	reach(&m, MODE_S_IDLE);
	prog_apply(&p, &m, &a);
	assert_false(a.cmd); /* not started */
	assert_int_equal(prog_start(&p), 0);
	prog_apply(&p, &m, &a);
	assert_true(a.cmd);
	assert_int_equal(a.mode.mode, PROTO_MODE_AIR_CUSHION);
	prog_apply(&p, &m, &a);
	assert_false(a.cmd); /* waiting for the confirmation */
	confirm_now(&m);
	prog_apply(&p, &m, &a); /* until_confirmed: next step at once */
	assert_true(a.cmd);
	assert_int_equal(a.mode.mode, PROTO_MODE_AUTOVIBRATION);
	assert_true(a.target);
	assert_true(a.freq_hz == 16.5 && a.amp_m == 0);
	confirm_now(&m);
	prog_apply(&p, &m, &a);
	assert_false(a.cmd);
	tick(&m, 1.9, NULL, &r);
	prog_apply(&p, &m, &a);
	assert_false(a.cmd); /* 2 s after confirmation */
	tick(&m, 0.2, NULL, &r);
	prog_apply(&p, &m, &a);
	assert_true(a.cmd);
	assert_int_equal(a.mode.mode, PROTO_MODE_IDLE);
	confirm_now(&m);
	prog_apply(&p, &m, &a);
	assert_true(a.cmd); /* looped */
	assert_int_equal(a.mode.mode, PROTO_MODE_AIR_CUSHION);
	assert_int_equal(p.loops, 1u);
	/* Without loop it ends after the last step. */
	pc.loop = false;
	pc.n = 1;
	assert_int_equal(prog_init(&p, &pc), 0);
	prog_start(&p);
	prog_apply(&p, &m, &a);
	confirm_now(&m);
	prog_apply(&p, &m, &a);
	assert_true(a.ended);
	assert_false(prog_running(&p));
	assert_int_equal(p.run, PROG_DONE);
}

static void test_program_stops_on_fault_and_outside_command(void **state)
{
	(void)state;
	struct prog_cfg pc = { .n = 1 };
	pc.step[0] =
	    (struct prog_step){ .mode = PROTO_MODE_AIR_CUSHION, .duration_s = 5, .line = 7 };
	struct prog p;
	struct mode m;
	struct prog_action a;
	struct mode_result r;
	assert_int_equal(prog_init(&p, &pc), 0);
	reach(&m, MODE_S_IDLE);
	prog_start(&p);
	prog_apply(&p, &m, &a);
	ev(&m, MODE_EV_FAULT, NULL, false, &r);
	prog_apply(&p, &m, &a);
	assert_true(a.ended);
	assert_int_equal(p.run, PROG_ABORTED);
	assert_non_null(strstr(a.why, "line 7"));
	assert_non_null(strstr(a.why, "FAULT"));
	prog_start(&p);
	memset(&a, 0, sizeof(a));
	prog_stop(&p, "a mode command came from the bus", &a);
	assert_true(a.ended);
	assert_false(prog_running(&p));
	/* Bad programs are refused at init, an empty one at start. */
	pc.step[0].duration_s = 0; /* neither a duration nor until_confirmed */
	assert_int_equal(prog_init(&p, &pc), -EINVAL);
	pc.step[0].duration_s = 1;
	pc.step[0].mode = PROTO_MODE_FAULT;
	assert_int_equal(prog_init(&p, &pc), -EINVAL);
	pc.n = 0;
	assert_int_equal(prog_init(&p, &pc), 0);
	assert_int_equal(prog_start(&p), -ENOENT);
}

/* ---- table coverage and docs --------------------------------------------------------- */

static void test_every_row_taken(void **state)
{
	(void)state;
	for (unsigned i = 0; i < mode_table_len; i++)
		if (row_hits[i] == 0)
			fail_msg("row %u of mode_table (%s on %s) never taken by a test", i,
				 mode_table[i].action_name, mode_event_name(mode_table[i].event));
}

static void test_docs_match_table(void **state)
{
	(void)state;
	static struct test_text t;
	static char doc[65536];
	gen_mode_table(test_put_text, &t);
	const char *gen = t.buf;
	size_t n = t.n;
	FILE *f = fopen("docs/modes.md", "r");
	if (!f)
		fail_msg("docs/modes.md not found: run the unit tests from the top of the tree");
	size_t len = fread(doc, 1, sizeof(doc) - 1, f);
	fclose(f);
	doc[len] = '\0';
	const char *begin = strstr(doc, "<!-- mode table begin -->\n");
	const char *end = strstr(doc, "<!-- mode table end -->");
	if (!begin || !end)
		fail_msg("docs/modes.md: markers <!-- mode table begin/end --> missing");
	begin += strlen("<!-- mode table begin -->\n");
	if ((size_t)(end - begin) != n || memcmp(begin, gen, n) != 0)
		fail_msg("docs/modes.md: the transition table differs from mode_table[]; "
			 "regenerate it: build/vibro-gen modes-table");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_every_state_event_pair),
		cmocka_unit_test(test_invalid_commands_refused_in_every_live_state),
		cmocka_unit_test(test_reset_refused_while_cause_persists),
		cmocka_unit_test(test_ramp_moves_at_configured_rate),
		cmocka_unit_test(test_confirmation_needs_consecutive_matching_measures),
		cmocka_unit_test(test_no_measures_retry_then_confirm_timeout),
		cmocka_unit_test(test_lost_regime_retried_then_confirm_timeout),
		cmocka_unit_test(test_idle_confirmed_by_vented_regulators),
		cmocka_unit_test(test_tracking_monitor),
		cmocka_unit_test(test_overpressure_and_observer_faults),
		cmocka_unit_test(test_hold_offset_only_when_holding_and_clamped),
		cmocka_unit_test(test_init_rejects_bad_config),
		cmocka_unit_test(test_program_walks_steps_and_loops),
		cmocka_unit_test(test_program_stops_on_fault_and_outside_command),
		cmocka_unit_test(test_every_row_taken),
		cmocka_unit_test(test_docs_match_table),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
