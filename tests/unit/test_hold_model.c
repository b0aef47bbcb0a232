/* test_hold_model.c — the hold loop (daemon/core/hold.c) closed around the
 * real model of the rig (model/model.c, RK4 at the real-time step), with
 * the amplitude (half peak-to-peak) and the frequency (YIN, wave_fundamental)
 * of the working body measured over each 0.25 s window (a stand-in for the
 * observer's measures).
 *
 * The plant gain b = dA/dp or df/dp is measured first, open loop, and the PI
 * is tuned from it exactly as the daemon does (hold_tune).  A step of the
 * target must then be held within 2 %.  When the model changes (it is being re-worked), this test
 * tells whether the loop still works; the default gains in test_core_cfg() may then need the new
 * b printed here.  Links all archives (no TEST_LIBS line). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cmocka.h>

#include "tests/unit/support.h"
#include "daemon/core/hold.h"
#include "model/integrate.h"
#include "model/model.h"
#include "observer/waveform.h"

#define WIN  0.25 /* measure window [s] */
#define NWIN 1000 /* samples per window at INTEG_RT_STEP */

struct sim {
	struct model_params p;
	struct integ_model_ctx ctx;
	double x[MODEL_NX];
	double t;
	double f2; /* fundamental of x2 over the last window [Hz] */
	double buf[NWIN], work[NWIN];
};

static void sim_init(struct sim *s)
{
	s->p = model_params_default();
	s->ctx.p = &s->p;
	model_rest_state(s->x);
	s->t = 0;
}

/* Runs one window at gauge supplies p1, p2; returns A2 over it and leaves
 * its fundamental in s->f2. */
static double sim_window(struct sim *s, double p1, double p2)
{
	s->ctx.u[0] = MODEL_PA + p1;
	s->ctx.u[1] = MODEL_PA + p2;
	double lo = INFINITY, hi = -INFINITY;
	int n = (int)lround(WIN / INTEG_RT_STEP);
	assert_int_equal(n, NWIN);
	for (int i = 0; i < n; i++) {
		assert_int_equal(
		    integ_rk4_step(integ_model_rhs, &s->ctx, s->t, s->x, MODEL_NX, INTEG_RT_STEP),
		    0);
		s->t += INTEG_RT_STEP;
		lo = fmin(lo, s->x[MODEL_X2]);
		hi = fmax(hi, s->x[MODEL_X2]);
		s->buf[i] = s->x[MODEL_X2];
	}
	s->f2 = wave_fundamental(s->buf, NWIN, 1.0 / INTEG_RT_STEP, 3.0, 200.0, s->work);
	return 0.5 * (hi - lo);
}

static double settle(struct sim *s, double p1, double p2, double secs)
{
	double a = 0;
	for (int i = 0; i < (int)(secs / WIN); i++)
		a = sim_window(s, p1, p2);
	return a;
}

static void test_amplitude_step_held_on_the_model(void **state)
{
	(void)state;
	const double P1 = 60e3, P2 = 100e3, D = 10e3;
	struct sim s;
	sim_init(&s);
	double a0 = settle(&s, P1, P2, 2.0);
	double a1 = settle(&s, P1 + D, P2 + D, 1.5);
	double b = (a1 - a0) / D;
	print_message("model: A2 = %.3f mm at %.0f/%.0f kPa, dA/dp = %.3g m/Pa\n", a0 * 1e3,
		      P1 / 1e3, P2 / 1e3, b);
	if (!(a0 > 1e-3) || !(fabs(b) > 1e-9))
		fail_msg("the model shows no usable autovibration at %.0f/%.0f kPa (A2 %.3g m, "
			 "dA/dp %.3g m/Pa): re-check the [modes] harmonic supplies with "
			 "vibro-plant map",
			 P1 / 1e3, P2 / 1e3, a0, b);

	struct hold h;
	struct hold_cfg c = { .rate_per_s = 20e3, .tol = 0.1e-3, .dt_max = 2.0 };
	assert_int_equal(hold_tune(b, 3.0, 0.3, &c), 0);
	assert_int_equal(hold_init(&h, &c), 0);
	assert_int_equal(hold_set_band(&h, -0.25 * P1, 0.25 * P1), 0);
	settle(&s, P1, P2, 1.5);		 /* back at the nominal supplies */
	double target = a0 + 0.5 * b * 0.2 * P1; /* reachable: half the band */
	double u = 0, a = a0;
	for (int i = 0; i < (int)(40.0 / WIN); i++) {
		assert_int_equal(hold_update(&h, target, a, s.t, &u), 0);
		a = sim_window(&s, P1 + u, P2 + u);
	}
	print_message("hold: target %.3f mm, got %.3f mm with offset %.1f kPa\n", target * 1e3,
		      a * 1e3, u / 1e3);
	assert_true(fabs(a - target) < 0.02 * target);
	assert_false(h.saturated);
}

/* The frequency of the default rig falls with the supplies once they are
 * past the flat top near the paper's 60/100 kPa (docs/modes.md): around
 * 120/160 kPa the slope is about -7e-6 Hz/Pa.  The hold is closed there, with
 * a wide band (+-100 kPa), and must take the frequency to each of two
 * targets about 4.5 % apart within 2 % (the figure) — and in fact
 * within 0.5 %, so that a loop that merely stays near the start fails. */
static void test_frequency_step_held_on_the_model(void **state)
{
	(void)state;
	const double P1 = 120e3, P2 = 160e3, D = 40e3, BAND = 100e3;
	struct sim s;
	sim_init(&s);
	settle(&s, P1, P2, 2.5);
	double f0 = s.f2;
	settle(&s, P1 + D, P2 + D, 2.0);
	double f1 = s.f2;
	double b = (f1 - f0) / D;
	print_message("model: f2 = %.3f Hz at %.0f/%.0f kPa, %.3f Hz at +%.0f kPa: df/dp = %.3g "
		      "Hz/Pa\n",
		      f0, P1 / 1e3, P2 / 1e3, f1, D / 1e3, b);
	if (!(f0 > 5.0) || !(fabs(b) > 1e-7))
		fail_msg("the model's frequency does not move with the supplies at %.0f/%.0f kPa "
			 "(f %.3g Hz, df/dp %.3g Hz/Pa): re-measure with vibro-plant run",
			 P1 / 1e3, P2 / 1e3, f0, b);

	struct hold h;
	struct hold_cfg c = { .rate_per_s = 20e3, .tol = 0.05, .dt_max = 2.0 };
	assert_int_equal(hold_tune(b, 3.0, 0.3, &c), 0);
	assert_int_equal(hold_init(&h, &c), 0);
	assert_int_equal(hold_set_band(&h, -BAND, BAND), 0);
	settle(&s, P1, P2, 1.5);
	const double targets[2] = { f0 + 0.7 * b * BAND, f0 - 0.3 * b * BAND };
	double u = 0, f = s.f2;
	for (int k = 0; k < 2; k++) {
		double err_max = 0;
		for (int i = 0; i < (int)(40.0 / WIN); i++) {
			assert_int_equal(hold_update(&h, targets[k], f, s.t, &u), 0);
			sim_window(&s, P1 + u, P2 + u);
			f = s.f2;
			if (i >= (int)(30.0 / WIN)) /* the last 10 s of the step */
				err_max = fmax(err_max, fabs(f - targets[k]) / targets[k]);
		}
		print_message("hold: target %.3f Hz, got %.3f Hz with offset %.1f kPa, worst "
			      "error over the last 10 s %.2f %%\n",
			      targets[k], f, u / 1e3, 100 * err_max);
		assert_true(err_max < 0.02);
		assert_true(err_max < 0.005);
		assert_false(h.saturated);
	}
	assert_true(fabs(targets[0] - targets[1]) > 0.03 * targets[1]);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_amplitude_step_held_on_the_model),
		cmocka_unit_test(test_frequency_step_held_on_the_model),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
