/* test_measure.c — the online measures (observer/measure.h) against the
 * offline ones of observer/waveform.h on the same synthetic signals. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "observer/measure.h"
#include "observer/waveform.h"
#include "tests/unit/signal_util.h"

#define FS 2000.0
#define N  4000 /* 2 s */
static double sig[N], work[N];

/* sig = the signal of signal_util.h's sig_synth over N samples at FS. */
static void synth(double off, double a, double f, double ph, double h2, double m, double fm,
		  double decay, double nz)
{
	sig_synth(sig, N, FS, off, a, f, ph, h2, m, fm, decay, nz);
}

/* Run the online measures over sig and the offline analysis beside them. */
static void both(struct meas_elem_result *on, struct wave_result *off)
{
	struct meas_cfg c;
	struct meas_elem e;
	assert_int_equal(meas_cfg_default(&c, FS), 0);
	assert_int_equal(meas_elem_init(&e, &c), 0);
	for (int i = 0; i < N; i++)
		assert_true(meas_elem_update(&e, sig[i]) >= 0);
	assert_int_equal(meas_elem_get(&e, on), 0);
	struct wave_limits lim = wave_limits_default();
	assert_int_equal(wave_analyse(sig, N, FS, &lim, work, off), 0);
}

static void test_sine_agrees_with_offline(void **st)
{
	(void)st;
	struct meas_elem_result on;
	struct wave_result off;
	synth(2e-3, 4e-3, 19.29, 0.0, 0.0, 0.0, 0.0, 0.0, 2e-5);
	both(&on, &off);
	assert_near(on.f, off.f, 0.005 * off.f);
	assert_near(on.a, off.a, 0.02 * off.a);
	assert_near(on.mean, off.mean, 1e-4);
	assert_true(on.thd < 0.05);
	assert_true(on.am < 0.05);
	assert_true(on.sustained);
	assert_int_equal(on.law, WAVE_HARMONIC);
	assert_int_equal(on.law, off.law);
	/* Noise of a sixth of the peak-to-peak swing adds no crossings:
	 * the hysteresis is a fraction of the cycle's own swing. */
	synth(2e-3, 3e-3, 19.29, 0.0, 0.0, 0.0, 0.0, 0.0, 1e-3);
	both(&on, &off);
	assert_near(on.f, 19.29, 0.01 * 19.29);
}

static void test_strong_second_harmonic_is_non_harmonic(void **st)
{
	(void)st;
	struct meas_elem_result on;
	struct wave_result off;
	/* f2/f1 = 2 at 0.8 of the fundamental: the tracker must not count the
	 * second hump as a cycle. */
	synth(0.0, 3e-3, 11.0, 0.0, 0.8, 0.0, 0.0, 0.0, 0.0);
	both(&on, &off);
	assert_near(on.f, 11.0, 0.05);
	assert_near(on.thd, off.thd, 0.1 * off.thd);
	assert_int_equal(off.law, WAVE_NON_HARMONIC);
	assert_int_equal(on.law, WAVE_NON_HARMONIC);
}

static void test_modulated_envelope_is_pulsating(void **st)
{
	(void)st;
	struct meas_elem_result on;
	struct wave_result off;
	synth(1e-3, 3e-3, 15.0, 0.0, 0.0, 0.5, 2.0, 0.0, 0.0);
	both(&on, &off);
	assert_near(on.f, 15.0, 0.3);
	assert_near(on.am, off.am, 0.25 * off.am);
	assert_int_equal(off.law, WAVE_PULSATING);
	assert_int_equal(on.law, WAVE_PULSATING);
}

/* Two frequencies that do not lock (23.7 and 16.1 Hz, the non-harmonic law
 * of a rig whose exciters differ): the cycles have no single period, so the
 * per-cycle THD is rarely taken; the period irregularity flags them, as the
 * offline THD does.  A periodic motion with noise stays far below it. */
static void test_two_unlocked_frequencies_are_non_harmonic(void **st)
{
	(void)st;
	struct meas_elem_result on;
	struct wave_result off;
	for (int i = 0; i < N; i++) {
		double t = i / FS;
		sig[i] = 5e-3 + 3e-3 * sin(2 * M_PI * 16.1 * t) + 2e-3 * sin(2 * M_PI * 23.7 * t);
	}
	both(&on, &off);
	assert_int_equal(off.law, WAVE_NON_HARMONIC);
	assert_true(on.irr > 2 * MEAS_IRR_MAX);
	assert_int_equal(on.law, WAVE_NON_HARMONIC);
	double unlocked = on.irr;
	/* noise of a sixth of the swing (as test_sine_agrees_with_offline) */
	synth(2e-3, 3e-3, 19.29, 0.0, 0.0, 0.0, 0.0, 0.0, 1e-3);
	both(&on, &off);
	print_message("irregularity: unlocked %.3f, noisy sine %.3f (limit %.2f)\n", unlocked,
		      on.irr, MEAS_IRR_MAX);
	assert_true(on.irr < 0.5 * MEAS_IRR_MAX);
	assert_int_equal(on.law, WAVE_HARMONIC);
}

/* A start-up transient must not leave the crossing level behind: the
 * observer, restarted from a wrong state, gave a lift that first sank from
 * 3.5 to 1.6 mm and then swung 1.6..13.6 mm at 42 Hz; the level taken from
 * those first samples sat under the whole swing, no crossing ever came to
 * correct it, and the element read as air cushion for seconds. */
static void test_level_follows_a_swing_after_a_transient(void **st)
{
	(void)st;
	struct meas_cfg c;
	struct meas_elem e;
	struct meas_elem_result r;
	assert_int_equal(meas_cfg_default(&c, FS), 0);
	assert_int_equal(meas_elem_init(&e, &c), 0);
	int n0 = 15;
	for (int i = 0; i < N; i++) {
		double t = (double)(i - n0) / FS;
		double x =
		    i < n0 ? 3.5e-3 - 1.9e-3 * i / n0 : 7.6e-3 - 6.0e-3 * cos(2 * M_PI * 42.0 * t);
		assert_true(meas_elem_update(&e, x) >= 0);
		if (i == (int)(0.5 * FS)) {
			assert_int_equal(meas_elem_get(&e, &r), 0);
			assert_near(r.f, 42.0, 0.5);
		}
	}
	assert_int_equal(meas_elem_get(&e, &r), 0);
	assert_near(r.f, 42.0, 0.2);
	assert_int_equal(r.law, WAVE_HARMONIC);
}

/* Online as offline: a building-up motion is not pulsating. */
static void test_growing_sine_is_not_pulsating_online(void **st)
{
	(void)st;
	struct meas_elem_result on;
	struct wave_result off;
	synth(1e-3, 1e-3, 15.0, 0.0, 0.0, 0.0, 0.0, -0.8, 0.0);
	both(&on, &off);
	assert_true(on.sustained);
	assert_true(on.am < 0.05);
	assert_int_equal(off.law, WAVE_HARMONIC);
	assert_int_equal(on.law, WAVE_HARMONIC);
}

/* A lift swing the accelerometer does not show is not motion: a 1 mm,
 * 30 Hz wobble of the estimate over a still rig (the accelerometer reads
 * its noise) is an air cushion; with the sine's own acceleration beside it
 * (plus the same noise) it is harmonic. */
static void test_swing_the_accelerometer_does_not_see(void **st)
{
	(void)st;
	const double f = 30.0, a = 1e-3, w = 2.0 * M_PI * f;
	synth(4e-3, a, f, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
	for (int still = 1; still >= 0; still--) {
		struct meas_cfg c;
		struct meas_elem e;
		struct meas_elem_result r;
		uint32_t rng = 7;
		assert_int_equal(meas_cfg_default(&c, FS), 0);
		assert_int_equal(meas_elem_init(&e, &c), 0);
		for (int i = 0; i < N; i++) {
			double acc = still ? 0.0 : -w * w * a * sin(w * i / FS);
			rng = rng * 1664525u + 1013904223u; /* uniform, 0.5 m/s^2 RMS */
			acc += sqrt(12.0) * 0.5 * ((double)(rng >> 8) / 16777216.0 - 0.5);
			assert_int_equal(meas_elem_accel(&e, acc), 0);
			meas_elem_update(&e, sig[i]);
		}
		assert_int_equal(meas_elem_get(&e, &r), 0);
		assert_near(r.f, f, 0.01 * f);
		assert_int_equal(r.law, still ? WAVE_AIR_CUSHION : WAVE_HARMONIC);
		assert_near(r.acc_rms, still ? 0.5 : w * w * a / M_SQRT2, still ? 0.1 : 2.0);
	}
	struct meas_elem e;
	struct meas_cfg c;
	assert_int_equal(meas_cfg_default(&c, FS), 0);
	assert_int_equal(meas_elem_init(&e, &c), 0);
	assert_int_equal(meas_elem_accel(&e, NAN), -EINVAL);
}

static void test_fading_rest_and_cushion(void **st)
{
	(void)st;
	struct meas_elem_result on;
	struct wave_result off;
	/* Fading on the seat: idle; fading lifted: air cushion. */
	synth(0.0, 3e-3, 18.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
	both(&on, &off);
	assert_int_equal(off.law, WAVE_IDLE);
	assert_int_equal(on.law, WAVE_IDLE);
	assert_false(on.sustained);
	synth(2e-3, 3e-3, 18.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
	both(&on, &off);
	assert_int_equal(off.law, WAVE_AIR_CUSHION);
	assert_int_equal(on.law, WAVE_AIR_CUSHION);
	/* Floating still with estimate-like noise (100 um peak-to-peak): no
	 * cycles, no frequency. */
	synth(3e-3, 0.0, 18.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e-4);
	both(&on, &off);
	assert_near(on.f, 0.0, 0.0);
	assert_int_equal(on.law, WAVE_AIR_CUSHION);
	synth(0.0, 0.0, 18.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e-4);
	both(&on, &off);
	assert_int_equal(on.law, WAVE_IDLE);
}

static void test_sync_ratio_and_phase(void **st)
{
	(void)st;
	struct meas_cfg c;
	struct meas m;
	struct meas_result r;
	assert_int_equal(meas_cfg_default(&c, FS), 0);
	assert_int_equal(meas_init(&m, &c), 0);
	/* Element 1 leads element 2 by 0.6 rad at one frequency. */
	for (int i = 0; i < N; i++) {
		double t = i / FS;
		double x[2] = { 4e-3 * sin(2 * M_PI * 16.26 * t + 0.6),
				3e-3 * sin(2 * M_PI * 16.26 * t) };
		assert_int_equal(meas_update(&m, x), 0);
	}
	assert_int_equal(meas_get(&m, &r), 0);
	assert_near(r.ratio, 1.0, 0.005);
	assert_true(r.locked);
	assert_near(r.phase, 0.6, 0.03);
	/* Two frequencies: not locked, ratio f1/f2. */
	assert_int_equal(meas_init(&m, &c), 0);
	for (int i = 0; i < N; i++) {
		double t = i / FS;
		double x[2] = { 4e-3 * sin(2 * M_PI * 18.45 * t),
				8e-3 * sin(2 * M_PI * 15.13 * t) };
		meas_update(&m, x);
	}
	meas_get(&m, &r);
	assert_near(r.ratio, 18.45 / 15.13, 0.01);
	assert_false(r.locked);
}

static void test_bad_input(void **st)
{
	(void)st;
	struct meas_cfg c;
	struct meas_elem e;
	assert_int_equal(meas_cfg_default(&c, 0.0), -EINVAL);
	assert_int_equal(meas_cfg_default(&c, FS), 0);
	c.hyst = 1.5;
	assert_int_equal(meas_elem_init(&e, &c), -EINVAL);
	assert_int_equal(meas_cfg_default(&c, FS), 0);
	assert_int_equal(meas_elem_init(&e, &c), 0);
	assert_int_equal(meas_elem_update(&e, NAN), -EINVAL);
	assert_int_equal(meas_elem_update(&e, 1e-3), 0);
	struct meas_elem_result r;
	assert_int_equal(meas_elem_get(&e, &r), 0);
	assert_true(isfinite(r.mean));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sine_agrees_with_offline),
		cmocka_unit_test(test_strong_second_harmonic_is_non_harmonic),
		cmocka_unit_test(test_modulated_envelope_is_pulsating),
		cmocka_unit_test(test_growing_sine_is_not_pulsating_online),
		cmocka_unit_test(test_two_unlocked_frequencies_are_non_harmonic),
		cmocka_unit_test(test_level_follows_a_swing_after_a_transient),
		cmocka_unit_test(test_swing_the_accelerometer_does_not_see),
		cmocka_unit_test(test_fading_rest_and_cushion),
		cmocka_unit_test(test_sync_ratio_and_phase),
		cmocka_unit_test(test_bad_input),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
