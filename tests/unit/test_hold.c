/* test_hold.c — the PI outer loop (daemon/core/hold.c) against static plant
 * maps y = a + b*u, the model of the rig's frequency/amplitude around a
 * regime's supplies (vibro-plant map), updated at the observer's rate. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "daemon/core/hold.h"

#define TS 0.25 /* update period: four measures per second */

static void make(struct hold *h, double b, double tau, double rate, double lo, double hi)
{
	struct hold_cfg c = { .rate_per_s = rate, .tol = 0.01, .dt_max = 2.0 };
	assert_int_equal(hold_tune(b, tau, 0.3, &c), 0);
	assert_int_equal(hold_init(h, &c), 0);
	assert_int_equal(hold_set_band(h, lo, hi), 0);
}

/* Runs n updates of the loop on y = a + b*u; returns the last y. */
static double run(struct hold *h, double a, double b, double target, double *t, int n)
{
	double u = h->u;
	for (int i = 0; i < n; i++) {
		double y = a + b * u;
		assert_int_equal(hold_update(h, target, y, *t, &u), 0);
		*t += TS;
	}
	return a + b * u;
}

static void test_tune_and_init_reject_bad_values(void **state)
{
	(void)state;
	struct hold_cfg c = { .rate_per_s = 1, .tol = 0, .dt_max = 1 };
	struct hold h;
	assert_int_equal(hold_tune(0.0, 1.0, 0.3, &c), -EINVAL);
	assert_int_equal(hold_tune(1.0, 0.0, 0.3, &c), -EINVAL);
	assert_int_equal(hold_tune(NAN, 1.0, 0.3, &c), -EINVAL);
	assert_int_equal(hold_tune(1.0, 1.0, -1, &c), -EINVAL);
	assert_int_equal(hold_tune(2.0, 4.0, 0.5, &c), 0);
	assert_true(fabs(c.ki - 0.125) < 1e-12);
	assert_true(fabs(c.kp - 0.25) < 1e-12);
	c.rate_per_s = 0;
	assert_int_equal(hold_init(&h, &c), -EINVAL);
	c.rate_per_s = 1;
	c.dt_max = 0;
	assert_int_equal(hold_init(&h, &c), -EINVAL);
	c.dt_max = 1;
	c.kp = INFINITY;
	assert_int_equal(hold_init(&h, &c), -EINVAL);
	c.kp = 0;
	assert_int_equal(hold_init(&h, &c), 0);
	assert_int_equal(hold_set_band(&h, 1, -1), -EINVAL);
	assert_int_equal(hold_update(&h, NAN, 1, 0, NULL), -EINVAL);
}

/* Frequency plant of the default rig: f = 16.3 Hz + 2.5e-6 Hz/Pa * u. */
static void test_converges_on_static_map_with_time_constant(void **state)
{
	(void)state;
	struct hold h;
	const double a = 16.3, b = 2.5e-6, tau = 3.0;
	make(&h, b, tau, 1e9, -50e3, 50e3);
	double t = 0, target = 16.35;
	/* After about one tau the integral has covered ~60 % of the step (the
	 * proportional kick adds a little), after 5 tau it is settled. */
	double y = run(&h, a, b, target, &t, (int)(tau / TS));
	double frac = (y - a) / (target - a);
	assert_in_range((long)(frac * 100), 50, 90);
	y = run(&h, a, b, target, &t, (int)(5 * tau / TS));
	assert_true(fabs(y - target) < 0.01 * (target - a));
	assert_true(h.settled);
	assert_false(h.saturated);
	assert_true(fabs(h.err) < 0.01);
}

static void test_negative_gain_plant_converges(void **state)
{
	(void)state;
	struct hold h;
	make(&h, -1e-7, 2.0, 1e9, -50e3, 50e3);
	double t = 0;
	double y = run(&h, 5e-3, -1e-7, 4e-3, &t, 200);
	assert_true(fabs(y - 4e-3) < 1e-5);
}

static void test_rate_limit_bounds_each_move(void **state)
{
	(void)state;
	struct hold h;
	const double rate = 20e3;
	make(&h, 2.5e-6, 0.5, rate, -100e3, 100e3);
	double t = 0, u = 0, prev = 0;
	for (int i = 0; i < 40; i++) {
		assert_int_equal(hold_update(&h, 16.5, 16.3 + 2.5e-6 * u, t, &u), 0);
		assert_true(fabs(u - prev) <= rate * TS * (1 + 1e-9) + (i == 0 ? 0 : 0));
		prev = u;
		t += TS;
	}
	assert_true(u > 0);
}

/* Anti-windup: a target outside the band saturates the output at the edge;
 * once the target is back in reach the output leaves the edge at once
 * instead of unwinding a huge integral. */
static void test_anti_windup_at_band_edge(void **state)
{
	(void)state;
	struct hold h;
	const double a = 16.3, b = 2.5e-6;
	make(&h, b, 3.0, 1e9, -20e3, 20e3);
	double t = 0;
	run(&h, a, b, 20.0, &t, 400); /* 100 s asking for the impossible */
	assert_true(h.saturated);
	assert_true(fabs(h.u - 20e3) < 1e-6);
	assert_true(h.integ <= 20e3 + 1e-6);
	run(&h, a, b, 16.30, &t, 4); /* one second later */
	assert_true(h.u < 20e3 - 1e3);
	assert_false(h.saturated);
}

static void test_gap_restarts_clock_and_reset_forgets(void **state)
{
	(void)state;
	struct hold h;
	make(&h, 1.0, 1.0, 1e9, -10, 10);
	double u;
	assert_int_equal(hold_update(&h, 1.0, 0.0, 0.0, &u), 0);
	double i0 = h.integ;
	assert_int_equal(hold_update(&h, 1.0, 0.0, 100.0, &u), 0); /* 100 s gap */
	assert_true(fabs(h.integ - i0) < 1e-12);		   /* not integrated over it */
	assert_int_equal(hold_update(&h, 1.0, 0.0, 100.5, &u), 0);
	assert_true(h.integ > i0);
	hold_reset(&h);
	assert_true(h.u == 0.0 && h.integ == 0.0 && !h.have_t);
	/* Narrowing the band clamps output and integral at once. */
	h.u = h.integ = 8;
	assert_int_equal(hold_set_band(&h, -2, 2), 0);
	assert_true(h.u == 2 && h.integ == 2);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_tune_and_init_reject_bad_values),
		cmocka_unit_test(test_converges_on_static_map_with_time_constant),
		cmocka_unit_test(test_negative_gain_plant_converges),
		cmocka_unit_test(test_rate_limit_bounds_each_move),
		cmocka_unit_test(test_anti_windup_at_band_edge),
		cmocka_unit_test(test_gap_restarts_clock_and_reset_forgets),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
