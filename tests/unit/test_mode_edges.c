/* test_mode_edges.c — the mode machine's guards and monitors at their
 * boundaries: each test pins one comparison of daemon/core/mode.c at the
 * exact value where it turns (a limit, a tolerance, a timeout), so that
 * flipping < to <= there fails a test.  They come from the mutation check
 * (tests/sanitize/mutate.py, docs/reliability.md); times and pressures are
 * chosen exactly representable, so "exactly at" is exact. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "tests/unit/support.h"
#include "daemon/core/mode.h"
#include "protocol/proto.h"

static struct mode_cfg cfg(void)
{
	struct mode_cfg c;
	test_mode_cfg(&c);
	return c;
}

static struct mode_result res(void)
{
	struct mode_result r;
	memset(&r, 0, sizeof(r));
	r.row = -1;
	return r;
}

static uint8_t set(struct mode *m, const struct mode_cmd *c)
{
	struct mode_result r = res();
	mode_event(m, MODE_EV_SET, c, false, m->t, &r);
	return r.reply;
}

static void tick_at(struct mode *m, double t, const struct mode_regs *regs, struct mode_result *r)
{
	*r = res();
	mode_tick(m, regs, t, r);
}

static void measure_at(struct mode *m, double t, uint8_t regime, struct mode_result *r)
{
	struct mode_measures ms = { .valid = true, .regime = regime };
	*r = res();
	mode_on_measures(m, &ms, t, r);
}

/* Ramped to the target of c and waiting for confirmation, at time t. */
static void ramp_to(struct mode *m, const struct mode_cmd *c, double *t)
{
	struct mode_result r;
	assert_int_equal(set(m, c), PROTO_REPLY_ACCEPTED);
	for (int i = 0; i < 100 && m->st == MODE_S_RAMPING; i++) {
		*t += 0.25;
		tick_at(m, *t, NULL, &r);
	}
	assert_int_equal(m->st, MODE_S_CONFIRMING);
}

/* An override exactly at the regulator's limit is accepted, one pascal
 * above it is not (g_over_limit's > ). */
static void test_override_exactly_at_limit(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	assert_int_equal(mode_init(&m, &c, 0.0), 0);
	struct mode_cmd cmd = { .mode = PROTO_MODE_AIR_CUSHION,
				.p_valid = { true, true },
				.p_pa = { c.sp_max_pa[0], 10e3 } };
	assert_int_equal(set(&m, &cmd), PROTO_REPLY_ACCEPTED);
	cmd.p_pa[0] = c.sp_max_pa[0] + 1.0;
	assert_int_equal(set(&m, &cmd), PROTO_REPLY_PRESSURE_LIMIT);
	cmd.p_pa[0] = 10e3;
	cmd.p_pa[1] = c.sp_max_pa[1] + 1.0;
	assert_int_equal(set(&m, &cmd), PROTO_REPLY_PRESSURE_LIMIT);
	cmd.p_pa[1] = 0.0; /* 0 is a valid supply: the element just rests */
	assert_int_equal(set(&m, &cmd), PROTO_REPLY_ACCEPTED);
}

/* On a rig that can show it, the non-harmonic law is accepted
 * (g_law_unreachable's law > 2 is about laws beyond the enum only). */
static void test_non_harmonic_reachable(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	c.law_ok[PROTO_LAW_NON_HARMONIC] = true;
	assert_int_equal(mode_init(&m, &c, 0.0), 0);
	struct mode_cmd cmd = { .mode = PROTO_MODE_AUTOVIBRATION, .law = PROTO_LAW_NON_HARMONIC };
	assert_int_equal(set(&m, &cmd), PROTO_REPLY_ACCEPTED);
	assert_int_equal(m.law, PROTO_LAW_NON_HARMONIC);
}

/* Time that does not advance moves nothing: a tick at the same instant
 * (or earlier) ramps by 0, not by a step of some default length. */
static void test_tick_without_time_does_not_ramp(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	assert_int_equal(mode_init(&m, &c, 1.0), 0);
	struct mode_cmd cmd = { .mode = PROTO_MODE_AIR_CUSHION };
	assert_int_equal(set(&m, &cmd), PROTO_REPLY_ACCEPTED);
	struct mode_result r;
	tick_at(&m, 1.0, NULL, &r);
	assert_true(m.sp_pa[0] == 0.0 && m.sp_pa[1] == 0.0);
	tick_at(&m, 0.5, NULL, &r);
	assert_true(m.sp_pa[0] == 0.0 && m.sp_pa[1] == 0.0);
	tick_at(&m, 1.0 + 1.0 / 64, NULL, &r); /* 200 kPa/s * 1/64 s = 3125 Pa */
	assert_true(m.sp_pa[0] == 3125.0 && m.sp_pa[1] == 3125.0);
}

/* The core hands the tick's measures in before it ticks the modes, at the
 * same instant: the ramp still moves by ramp_pa_s times the time since the
 * last tick, however late the ticks come (a starved vibrod ticked 0.2-0.4 s
 * apart and ramped at a third of the rate). */
static void test_measures_before_tick_do_not_slow_the_ramp(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	assert_int_equal(mode_init(&m, &c, 0.0), 0);
	struct mode_cmd cmd = { .mode = PROTO_MODE_AIR_CUSHION_HIGH };
	assert_int_equal(set(&m, &cmd), PROTO_REPLY_ACCEPTED);
	struct mode_result r;
	for (int i = 1; i <= 4; i++) {
		double t = 0.125 * i;
		measure_at(&m, t, PROTO_RG_AIR_CUSHION, &r);
		tick_at(&m, t, NULL, &r);
		double want = c.ramp_pa_s * t;
		assert_true(fabs(m.sp_pa[0] - want) < 1e-6 && fabs(m.sp_pa[1] - want) < 1e-6);
	}
}

/* Tracking: a regulator off by exactly track_tol_pa is following; off by
 * more for exactly track_time_s is a TRACK fault. */
static void test_track_tolerance_and_time_exact(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	double t = 0.0;
	assert_int_equal(mode_init(&m, &c, t), 0);
	struct mode_cmd cmd = { .mode = PROTO_MODE_AIR_CUSHION };
	ramp_to(&m, &cmd, &t); /* set points 10 / 10 kPa */
	struct mode_result r;
	struct mode_regs regs = { .fresh = { true, true },
				  .actual_pa = { 10e3 + c.track_tol_pa, 10e3 } };
	for (int i = 0; i < 8; i++) {
		t += 0.25;
		tick_at(&m, t, &regs, &r);
		assert_int_equal(r.fault, 0);
	}
	regs.actual_pa[0] = 10e3 + c.track_tol_pa + 1.0;
	double t0 = t += 0.25;
	tick_at(&m, t, &regs, &r); /* off since t0 */
	assert_int_equal(r.fault, 0);
	tick_at(&m, t0 + c.track_time_s - 0.25, &regs, &r);
	assert_int_equal(r.fault, 0);
	tick_at(&m, t0 + c.track_time_s, &regs, &r);
	assert_int_equal(r.fault, PROTO_FAULT_TRACK_REG1);
}

/* IDLE is confirmed by both regulators at exactly vent_tol_pa. */
static void test_idle_confirmed_at_vent_tolerance(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	double t = 0.0;
	assert_int_equal(mode_init(&m, &c, t), 0);
	struct mode_cmd ac = { .mode = PROTO_MODE_AIR_CUSHION }, idle = { .mode = PROTO_MODE_IDLE };
	ramp_to(&m, &ac, &t);
	ramp_to(&m, &idle, &t);
	struct mode_result r;
	struct mode_regs regs = { .fresh = { true, true },
				  .actual_pa = { c.vent_tol_pa, c.vent_tol_pa + 1.0 } };
	tick_at(&m, t += 0.25, &regs, &r);
	assert_int_equal(m.st, MODE_S_CONFIRMING); /* regulator 2 is not vented */
	regs.actual_pa[1] = c.vent_tol_pa;
	tick_at(&m, t += 0.25, &regs, &r);
	assert_int_equal(m.st, MODE_S_IDLE);
}

/* The confirmation timeout fires at exactly confirm_timeout_s, not one
 * tick later. */
static void test_confirm_timeout_exact(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	double t = 0.0;
	assert_int_equal(mode_init(&m, &c, t), 0);
	struct mode_cmd ac = { .mode = PROTO_MODE_AIR_CUSHION };
	ramp_to(&m, &ac, &t);
	double t0 = m.t_confirm;
	struct mode_result r;
	tick_at(&m, t0 + c.confirm_timeout_s - 0.25, NULL, &r);
	assert_int_equal(m.attempt, 1);
	tick_at(&m, t0 + c.confirm_timeout_s, NULL, &r);
	assert_int_equal(m.attempt, 2);
	assert_int_equal(m.pstate, PROTO_STATE_RETRYING);
}

/* A held regime contradicted for exactly lost_s is lost. */
static void test_regime_lost_exact(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	double t = 0.0;
	assert_int_equal(mode_init(&m, &c, t), 0);
	struct mode_cmd ac = { .mode = PROTO_MODE_AIR_CUSHION };
	ramp_to(&m, &ac, &t);
	struct mode_result r;
	for (unsigned i = 0; i < c.confirm_n; i++)
		measure_at(&m, t += 0.25, PROTO_RG_AIR_CUSHION, &r);
	assert_int_equal(m.st, MODE_S_AIR_CUSHION);
	double t0 = t += 0.25;
	measure_at(&m, t0, PROTO_RG_REST, &r);
	measure_at(&m, t0 + c.lost_s - 0.25, PROTO_RG_REST, &r);
	assert_int_equal(m.st, MODE_S_AIR_CUSHION);
	measure_at(&m, t0 + c.lost_s, PROTO_RG_REST, &r);
	assert_int_equal(m.st, MODE_S_CONFIRMING);
	assert_int_equal(m.pstate, PROTO_STATE_RETRYING);
}

/* Over-pressure: an estimate exactly at the limit is not a fault, above is. */
static void test_overpressure_exact(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	assert_int_equal(mode_init(&m, &c, 0.0), 0);
	struct mode_measures ms = { .valid = true,
				    .regime = PROTO_RG_REST,
				    .pk_valid = true,
				    .pk_pa = { c.overpressure_pa[0], c.overpressure_pa[1] } };
	struct mode_result r = res();
	mode_on_measures(&m, &ms, 0.25, &r);
	assert_int_equal(r.fault, 0);
	ms.pk_pa[1] += 1.0;
	r = res();
	mode_on_measures(&m, &ms, 0.5, &r);
	assert_int_equal(r.fault, PROTO_FAULT_OVERPRESSURE2);
}

/* The hold band of a chamber supplied with 0 is 0..0: a negative offset
 * never gives it a set point (band_of's lower bound 0). */
static void test_hold_band_of_unsupplied_chamber(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	c.supply_pa[MODE_SUP_HARMONIC][0] = 0.0;
	double t = 0.0;
	assert_int_equal(mode_init(&m, &c, t), 0);
	struct mode_cmd av = { .mode = PROTO_MODE_AUTOVIBRATION };
	ramp_to(&m, &av, &t);
	struct mode_result r;
	for (unsigned i = 0; i < c.confirm_n; i++)
		measure_at(&m, t += 0.25, PROTO_RG_HARMONIC, &r);
	assert_true(mode_holding(&m));
	r = res();
	assert_int_equal(mode_set_offset(&m, -5e3, &r), 0);
	assert_true(m.sp_pa[0] == 0.0);
	assert_true(m.sp_pa[1] == c.supply_pa[MODE_SUP_HARMONIC][1] - 5e3);
	r = res();
	assert_int_equal(mode_set_offset(&m, 5e3, &r), 0);
	assert_true(m.sp_pa[0] == 0.0); /* 0 * (1 + band) */
	double lo, hi;
	assert_int_equal(mode_offset_band(&m, &lo, &hi), 0);
	assert_true(lo == 0.0 && hi == 0.0); /* chamber 1 allows no offset at all */
}

/* The regulators follow (ENABLE) as soon as either set point is above 0,
 * even by less than a pascal; with both at 0 they vent.  Pulsating
 * supplies only chamber 2 (P1 = 0): it must not vent. */
static void test_control_word_enables_on_any_supply(void **state)
{
	(void)state;
	struct mode m;
	struct mode_cfg c = cfg();
	assert_int_equal(mode_init(&m, &c, 0.0), 0);
	assert_int_equal(mode_control_word(&m), PROTO_CW_VENT);
	struct mode_cmd pu = { .mode = PROTO_MODE_PULSATING };
	assert_int_equal(set(&m, &pu), PROTO_REPLY_ACCEPTED);
	struct mode_result r;
	tick_at(&m, 1.0 / 262144, NULL, &r); /* 200 kPa/s for 2^-18 s: 0.76 Pa */
	assert_true(m.sp_pa[0] == 0.0 && m.sp_pa[1] > 0.0 && m.sp_pa[1] < 1.0);
	assert_int_equal(mode_control_word(&m), PROTO_CW_ENABLE);
	double t = m.t;
	for (int i = 0; i < 20 && m.st == MODE_S_RAMPING; i++)
		tick_at(&m, t += 0.25, NULL, &r);
	assert_true(m.sp_pa[0] == 0.0 && m.sp_pa[1] == c.supply_pa[MODE_SUP_PULSATING][1]);
	assert_int_equal(mode_control_word(&m), PROTO_CW_ENABLE);
	/* The other way round: chamber 1 only, its first sub-pascal step. */
	struct mode n;
	assert_int_equal(mode_init(&n, &c, 0.0), 0);
	struct mode_cmd one = { .mode = PROTO_MODE_AIR_CUSHION,
				.p_valid = { false, true },
				.p_pa = { 0.0, 0.0 } };
	assert_int_equal(set(&n, &one), PROTO_REPLY_ACCEPTED);
	tick_at(&n, 1.0 / 262144, NULL, &r);
	assert_true(n.sp_pa[0] > 0.0 && n.sp_pa[0] < 1.0 && n.sp_pa[1] == 0.0);
	assert_int_equal(mode_control_word(&n), PROTO_CW_ENABLE);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_override_exactly_at_limit),
		cmocka_unit_test(test_non_harmonic_reachable),
		cmocka_unit_test(test_tick_without_time_does_not_ramp),
		cmocka_unit_test(test_measures_before_tick_do_not_slow_the_ramp),
		cmocka_unit_test(test_track_tolerance_and_time_exact),
		cmocka_unit_test(test_idle_confirmed_at_vent_tolerance),
		cmocka_unit_test(test_confirm_timeout_exact),
		cmocka_unit_test(test_regime_lost_exact),
		cmocka_unit_test(test_overpressure_exact),
		cmocka_unit_test(test_hold_band_of_unsupplied_chamber),
		cmocka_unit_test(test_control_word_enables_on_any_supply),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
