/* test_waveform.c — waveform measures on synthetic signals with known answers. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "observer/waveform.h"
#include "tests/unit/signal_util.h"

#define FS 2000.0
#define N  4000 /* 2 s */
static double sig[N], work[N];

/* sig = off + a (1 + m sin(2 pi fm t)) e^(-decay t) (sin(2 pi f t) + h2 sin(4 pi f t + 0.3)) */
static void synth(double off, double a, double f, double h2, double m, double fm, double decay)
{
	sig_synth(sig, N, FS, off, a, f, 0.0, h2, m, fm, decay, 0.0);
}

static void analyse(struct wave_result *r)
{
	struct wave_limits lim = wave_limits_default();
	assert_int_equal(wave_analyse(sig, N, FS, &lim, work, r), 0);
}

static void test_sine_measures(void **st)
{
	(void)st;
	struct wave_result r;
	synth(2e-3, 4e-3, 19.29, 0.0, 0.0, 0.0, 0.0);
	analyse(&r);
	assert_near(r.a, 4e-3, 4e-5);
	assert_near(r.f, 19.29, 0.02);
	assert_near(r.mean, 2e-3, 5e-5);
	assert_true(r.thd < 0.02);
	assert_true(r.am < 0.02);
	assert_true(r.sustained);
	assert_int_equal(r.law, WAVE_HARMONIC);
}

static void test_fundamental_with_strong_second_harmonic(void **st)
{
	(void)st;
	struct wave_result r;
	/* f2/f1 = 2 as in the non-harmonic law: the fundamental is the lower one. */
	synth(0.0, 3e-3, 11.0, 0.8, 0.0, 0.0, 0.0);
	analyse(&r);
	assert_near(r.f, 11.0, 0.02);
	assert_near(r.thd, 0.8, 0.03);
	assert_true(r.am < 0.05);
	assert_int_equal(r.law, WAVE_NON_HARMONIC);
}

static void test_thd_value(void **st)
{
	(void)st;
	synth(0.0, 1.0, 25.0, 0.3, 0.0, 0.0, 0.0);
	assert_near(wave_thd(sig, N, FS, 25.0), 0.3, 0.01);
}

static void test_am_depth_pulsating(void **st)
{
	(void)st;
	struct wave_result r;
	synth(0.0, 2e-3, 80.0, 0.0, 0.5, 4.0, 0.0);
	analyse(&r);
	assert_near(r.f, 80.0, 0.2);
	assert_near(r.am, 0.5, 0.06);
	assert_int_equal(r.law, WAVE_PULSATING);
}

/* A motion that builds up (a self-excitation starting, a supply ramp) has a
 * rising envelope but no modulation: harmonic, not pulsating.  Its envelope
 * grows by e^0.8 = 2.2 over the analysed second, which the raw
 * (hi - lo) / (hi + lo) would call a depth of 0.38. */
static void test_growing_sine_is_not_pulsating(void **st)
{
	(void)st;
	struct wave_result r;
	synth(0.0, 1e-3, 20.0, 0.0, 0.0, 0.0, -0.8);
	analyse(&r);
	assert_true(r.sustained);
	assert_true(r.am < 0.05);
	assert_int_equal(r.law, WAVE_HARMONIC);
	/* the same growth with a 4 Hz beat on top still is */
	synth(0.0, 1e-3, 20.0, 0.0, 0.5, 4.0, -0.8);
	analyse(&r);
	assert_int_equal(r.law, WAVE_PULSATING);
	const double w[5] = { 1, 2, 3, 4, 5 }, v[5] = { 1, 3, 1, 3, 1 };
	assert_near(wave_envelope_depth(w, 5), 0.0, 1e-12);
	assert_near(wave_envelope_depth(v, 5), 0.5, 1e-12);
}

static void test_fading_and_rest(void **st)
{
	(void)st;
	struct wave_result r;
	synth(0.0, 5e-3, 20.0, 0.0, 0.0, 0.0, 3.0);
	analyse(&r);
	assert_false(r.sustained);
	assert_near(r.f, 0.0, 0.0);
	assert_near(r.f_raw, 20.0, 0.2);
	assert_int_equal(r.law, WAVE_IDLE);
	synth(3e-3, 5e-3, 20.0, 0.0, 0.0, 0.0, 8.0);
	analyse(&r);
	assert_int_equal(r.law, WAVE_AIR_CUSHION);
	synth(0.0, 0.0, 20.0, 0.0, 0.0, 0.0, 0.0);
	analyse(&r);
	assert_int_equal(r.law, WAVE_IDLE);
	assert_near(r.a, 0.0, 0.0);
}

static void test_bad_arguments(void **st)
{
	(void)st;
	struct wave_result r;
	struct wave_limits lim = wave_limits_default();
	assert_int_equal(wave_analyse(sig, 4, FS, &lim, work, &r), -22);
	assert_int_equal(wave_analyse(NULL, N, FS, &lim, work, &r), -22);
	assert_string_equal(wave_law_name(WAVE_NON_HARMONIC), "non_harmonic");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sine_measures),
		cmocka_unit_test(test_fundamental_with_strong_second_harmonic),
		cmocka_unit_test(test_thd_value),
		cmocka_unit_test(test_am_depth_pulsating),
		cmocka_unit_test(test_growing_sine_is_not_pulsating),
		cmocka_unit_test(test_fading_and_rest),
		cmocka_unit_test(test_bad_arguments),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
