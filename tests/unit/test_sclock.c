/* test_sclock.c — the ADC node's sample clock mapped to host time
 * (observer/sclock.h): drift and offset under late-only delivery, steps
 * detected, a long stall of delivery not taken for one, a frame counter
 * that wrapped during a silence. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "observer/sclock.h"

#define T_S  5e-4 /* 2 kHz */
#define PER  1.5  /* instants per classic frame with two channels */
#define OFF0 123.456
#define WRAP (256 * PER) /* instants per period of the 8-bit frame counter */

static uint64_t rng = 88172645463325252ull;
static double uni(void)
{
	rng ^= rng << 13;
	rng ^= rng >> 7;
	rng ^= rng << 17;
	return (double)(rng >> 11) * 0x1.0p-53;
}

/* True host time of node instant n on a node fast by ppm. */
static double truth(double n, double ppm)
{
	return OFF0 + n * T_S / (1.0 + ppm * 1e-6);
}

/* Frames every 1.5 instants for dur seconds from instant n0, each late
 * by up to jit (or delivered in bursts), handed to the servo as counted
 * from a counter of period wrap (0: as sclock_arrival) that lost `lost`
 * instants: returns the next instant. */
static double feed_seq(struct sclock *c, double n0, double dur, double ppm, double burst,
		       double jit, double wrap, double lost, int *steps)
{
	double n = n0;
	for (; (n - n0) * T_S < dur; n += PER) {
		double t = truth(n, ppm), a = t + 2e-5 + jit * uni();
		if (burst > 0)
			a = ceil((t - OFF0) / burst) * burst + OFF0 + 2e-5;
		if (sclock_arrival_seq(c, n - lost, a, wrap) == 1 && steps)
			(*steps)++;
	}
	return n;
}

static double feed(struct sclock *c, double n0, double dur, double ppm, double burst, double jit,
		   int *steps)
{
	return feed_seq(c, n0, dur, ppm, burst, jit, 0.0, 0.0, steps);
}

static void check_map(const struct sclock *c, double n, double ppm, double tol)
{
	double err = sclock_host(c, n) - truth(n, ppm);
	if (fabs(err) > tol)
		fail_msg("host(%g) off by %.1f us (tolerance %.1f us)", n, err * 1e6, tol * 1e6);
}

/* Every test but test_bad_input starts from a fresh clock with the default
 * configuration at 2 kHz: *st is that clock. */
static int clock_setup(void **st)
{
	static struct sclock c;
	struct sclock_cfg cfg;
	sclock_cfg_default(&cfg, T_S);
	if (sclock_init(&c, &cfg) != 0)
		return -1;
	*st = &c;
	return 0;
}

/* 100 ppm fast, delivered in 10 ms bursts on the host's grid: drift within
 * 10 ppm, the mapping within a third of the frame spacing (0.25 ms, the
 * floor when frames and bursts are commensurate, sclock.h), never a step. */
static void test_drift_under_bursts(void **st)
{
	struct sclock *c = *st;
	struct sclock_state s;
	int steps = 0;
	double n = feed(c, 1000, 10.0, 100.0, 0.01, 0, &steps);
	sclock_get(c, &s);
	assert_true(s.locked);
	assert_int_equal(steps, 0);
	if (fabs(s.drift_ppm - 100.0) > 10.0)
		fail_msg("drift %.1f ppm, 100 expected", s.drift_ppm);
	check_map(c, n - PER, 100.0, 0.27e-3);
	/* The offset walked by the drift: 10 s at 100 ppm is 1 ms early. */
	assert_true(fabs(s.offset_s + 10.0 * 100e-6) < 0.3e-3);
}

/* 2 ms of uniform random delay, 50 ppm slow. */
static void test_drift_under_jitter(void **st)
{
	struct sclock *c = *st;
	struct sclock_state s;
	int steps = 0;
	double n = feed(c, 0, 10.0, -50.0, 0, 2e-3, &steps);
	sclock_get(c, &s);
	assert_int_equal(steps, 0);
	if (fabs(s.drift_ppm + 50.0) > 3.0)
		fail_msg("drift %.1f ppm, -50 expected", s.drift_ppm);
	check_map(c, n - PER, -50.0, 60e-6);
	assert_true(s.late_s >= -1e-4 && s.late_s < 2.2e-3);
}

/* The mapping holds at every arrival, not only at the end: under 2 ms of
 * uniform random delay, from the third block on, within 100 us at each
 * arrival, block starts included (the block being collected once pulled
 * the line up by 0.8 ms there with its first arrivals' minimum). */
static void test_mapping_at_every_arrival(void **st)
{
	struct sclock *c = *st;
	double n = feed(c, 0, 1.2, -50.0, 0, 2e-3, NULL), worst = 0.0;
	for (double n0 = n; (n - n0) * T_S < 8.0; n += PER) {
		double t = truth(n, -50.0), a = t + 2e-5 + 2e-3 * uni();
		assert_int_equal(sclock_arrival(c, n, a), 0);
		worst = fmax(worst, fabs(sclock_host(c, n) - t));
	}
	if (worst > 100e-6)
		fail_msg("mapping off by up to %.1f us (tolerance 100 us)", worst * 1e6);
}

/* The node restarts without saying so: its counter jumps back by 10 s of
 * instants.  The step is seen within the hold time (8 s: the line's span,
 * so that a sender late for seconds is not taken for one), the drift is
 * kept, and the new mapping is right again a block later. */
static void test_step_detected(void **st)
{
	struct sclock *c = *st;
	struct sclock_state s;
	int steps = 0;
	double n = feed(c, 30000, 3.0, 80.0, 0, 1e-3, &steps);
	assert_int_equal(steps, 0);
	/* Arrivals from now on belong to instants 20000 lower. */
	double n2 = n - 20000;
	for (double k = 0; k < 9.0 / (PER * T_S); k += 1) {
		double m = n2 + k * PER, t = truth(m + 20000, 80.0) + 2e-5;
		if (sclock_arrival(c, m, t) == 1)
			steps++;
	}
	sclock_get(c, &s);
	assert_int_equal(steps, 1);
	assert_int_equal(s.steps, 1);
	assert_true(fabs(s.drift_ppm - 80.0) < 5.0);
	double m = n2 + (9.0 / (PER * T_S) - 1) * PER;
	double err = sclock_host(c, m) - (truth(m + 20000, 80.0));
	assert_true(fabs(err) < 1e-4);
}

/* Delivery stalls for 0.6 s (a busy host) and the backlog arrives at once:
 * late, but not for the hold time, so no step. */
static void test_stall_is_no_step(void **st)
{
	struct sclock *c = *st;
	int steps = 0;
	double n = feed(c, 0, 2.0, 20.0, 0, 5e-4, &steps);
	double t_release = truth(n, 20.0) + 0.6;
	for (double k = 0; k * PER * T_S < 0.6; k += 1)
		if (sclock_arrival(c, n + k * PER, t_release) == 1)
			steps++;
	n += ceil(0.6 / (PER * T_S)) * PER;
	feed(c, n, 1.0, 20.0, 0, 5e-4, &steps);
	assert_int_equal(steps, 0);
	check_map(c, n, 20.0, 1e-4);
}

/* A starved sender (a busy rig PC or emulated guest delays the node's
 * frames, not the node's clock): 100 ppm fast, 0.5 ms of random delay for
 * 6 s, then 3 s in which every frame is 1.5-4.5 ms late, then 2 s clean.
 * Whole blocks of minima lie 1.5 ms and more above the edge, under the
 * 5 ms of a stalled block: they must not tilt the line.  The drift stays
 * within 15 ppm at every arrival of the late stretch and after it, no step
 * (a least-squares line through every minimum read up to 270 ppm). */
static void test_starved_sender_keeps_the_drift(void **st)
{
	struct sclock *c = *st;
	struct sclock_state s;
	int steps = 0;
	double n = feed(c, 0, 6.0, 100.0, 0, 5e-4, &steps), worst = 0.0;
	for (double n0 = n; (n - n0) * T_S < 5.0; n += PER) {
		int late = (n - n0) * T_S < 3.0;
		double t = truth(n, 100.0),
		       a = t + 2e-5 + (late ? 1.5e-3 + 3e-3 * uni() : 5e-4 * uni());
		if (sclock_arrival(c, n, a) == 1)
			steps++;
		sclock_get(c, &s);
		worst = fmax(worst, fabs(s.drift_ppm - 100.0));
	}
	assert_int_equal(steps, 0);
	if (worst > 15.0)
		fail_msg("drift off by up to %.1f ppm (tolerance 15 ppm)", worst);
	check_map(c, n - PER, 100.0, 0.1e-3);
}

/* The ADC falls silent for 0.5 s: 667 frames, and its 8-bit counter reads
 * 155 of them lost, 512 frames (768 instants) short.  By host time the
 * first frame after the silence cannot be the counter's next; the frames
 * that follow come at the node's pace, late for good: after 25 ms of them
 * the mapping restarts, so every instant is placed within the delivery's
 * delay (0.5 ms) from 30 ms after the silence and within 100 us once a
 * block minimum is in, without a step; before, the arrivals read 0.38 s
 * late until the hold time made them a step. */
static void test_counter_wrap_after_silence(void **st)
{
	struct sclock *c = *st;
	struct sclock_state s;
	int steps = 0;
	double n = feed_seq(c, 0, 3.0, 40.0, 0, 5e-4, WRAP, 0, &steps);
	double frames = ceil(0.5 / (PER * T_S));
	n += frames * PER;
	double lost = (frames - fmod(frames, 256.0)) * PER; /* what the counter cannot see */
	assert_true(lost == 768.0);
	double worst = 0.0, worst_late = 0.0;
	for (double n0 = n; (n - n0) * T_S < 1.5; n += PER) {
		double t = truth(n, 40.0), a = t + 2e-5 + 5e-4 * uni();
		if (sclock_arrival_seq(c, n - lost, a, WRAP) == 1)
			steps++;
		double err = fabs(sclock_host(c, n - lost) - t);
		if ((n - n0) * T_S > 0.03)
			worst = fmax(worst, err);
		if ((n - n0) * T_S > 0.6)
			worst_late = fmax(worst_late, err);
	}
	sclock_get(c, &s);
	if (worst > 0.6e-3 || worst_late > 100e-6)
		fail_msg(
		    "after the silence the mapping is off by up to %.1f us (%.1f us after 0.6 s)",
		    worst * 1e6, worst_late * 1e6);
	assert_int_equal(steps, 0);
	assert_int_equal(s.steps, 0);
	assert_int_equal(s.gaps, 1);
	assert_true(s.locked);
	assert_true(fabs(s.drift_ppm - 40.0) < 10.0);
}

/* A stall of delivery looks like a silence to the counter's rule (its
 * backlog's first frame comes 0.6 s after the one before), but the
 * backlog comes all at once, faster than the node makes it: the line
 * stays, every instant of the backlog is placed right as it arrives, and
 * the frames after it land back on the line; no step, no restart. */
static void test_stall_with_counter_is_no_step(void **st)
{
	struct sclock *c = *st;
	struct sclock_state s;
	int steps = 0;
	double n = feed_seq(c, 0, 2.0, 20.0, 0, 5e-4, WRAP, 0, &steps);
	double t_release = truth(n, 20.0) + 0.6;
	double worst = 0.0;
	for (double k = 0; k * PER * T_S < 0.6; k += 1) {
		if (sclock_arrival_seq(c, n + k * PER, t_release, WRAP) == 1)
			steps++;
		worst = fmax(worst, fabs(sclock_host(c, n + k * PER) - truth(n + k * PER, 20.0)));
	}
	if (worst > 1e-4)
		fail_msg("the backlog's instants placed up to %.1f ms off", worst * 1e3);
	n += ceil(0.6 / (PER * T_S)) * PER;
	n = feed_seq(c, n, 1.0, 20.0, 0, 5e-4, WRAP, 0, &steps);
	sclock_get(c, &s);
	assert_int_equal(steps, 0);
	assert_int_equal(s.gaps, 0);
	check_map(c, n - PER, 20.0, 1e-4);
}

/* The node announces its restart (its boot-up, sclock_node_restarted):
 * its counter starts again from 0, 10 s of instants back, and the very
 * next arrival starts the mapping again, one step, the drift kept; a
 * block later the mapping is right (the hold time, 8 s, is not waited
 * for: without the announcement nothing restarts in that second). */
static void test_announced_restart(void **st)
{
	struct sclock *c = *st;
	struct sclock_state s;
	int steps = 0;
	double n = feed(c, 30000, 3.0, 80.0, 0, 1e-3, &steps);
	sclock_node_restarted(c);
	double n2 = n - 20000, m = n2;
	for (double k = 0; k < 1.0 / (PER * T_S); k += 1) {
		m = n2 + k * PER;
		if (sclock_arrival(c, m, truth(m + 20000, 80.0) + 2e-5) == 1)
			steps++;
	}
	sclock_get(c, &s);
	assert_int_equal(steps, 1);
	assert_int_equal(s.steps, 1);
	assert_true(fabs(s.drift_ppm - 80.0) < 5.0);
	assert_true(fabs(sclock_host(c, m) - truth(m + 20000, 80.0)) < 1e-4);
}

/* The counter rule leaves steps alone: a node restart without a silence
 * (the counter jumps back by 10 s of instants) is still one step. */
static void test_step_detected_with_counter(void **st)
{
	struct sclock *c = *st;
	struct sclock_state s;
	int steps = 0;
	double n = feed_seq(c, 30000, 3.0, 80.0, 0, 1e-3, WRAP, 0, &steps);
	n = feed_seq(c, n, 9.0, 80.0, 0, 0, WRAP, 20000, &steps);
	sclock_get(c, &s);
	assert_int_equal(steps, 1);
	assert_int_equal(s.steps, 1);
	assert_int_equal(s.gaps, 0);
	double err = sclock_host(c, n - PER - 20000) - truth(n - PER, 80.0);
	assert_true(fabs(err) < 1e-4);
}

static void test_bad_input(void **st)
{
	(void)st;
	struct sclock_cfg cfg;
	struct sclock c;
	sclock_cfg_default(&cfg, 0.0);
	assert_int_equal(sclock_init(&c, &cfg), -EINVAL);
	sclock_cfg_default(&cfg, T_S);
	assert_int_equal(sclock_init(&c, &cfg), 0);
	assert_int_equal(sclock_arrival(&c, NAN, 1.0), -EINVAL);
	assert_int_equal(sclock_arrival_seq(&c, 1.0, 1.0, -1.0), -EINVAL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_drift_under_bursts, clock_setup),
		cmocka_unit_test_setup(test_drift_under_jitter, clock_setup),
		cmocka_unit_test_setup(test_mapping_at_every_arrival, clock_setup),
		cmocka_unit_test_setup(test_step_detected, clock_setup),
		cmocka_unit_test_setup(test_announced_restart, clock_setup),
		cmocka_unit_test_setup(test_stall_is_no_step, clock_setup),
		cmocka_unit_test_setup(test_starved_sender_keeps_the_drift, clock_setup),
		cmocka_unit_test_setup(test_counter_wrap_after_silence, clock_setup),
		cmocka_unit_test_setup(test_stall_with_counter_is_no_step, clock_setup),
		cmocka_unit_test_setup(test_step_detected_with_counter, clock_setup),
		cmocka_unit_test(test_bad_input),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
