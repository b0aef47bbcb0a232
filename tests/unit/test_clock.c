/* test_clock.c — the shell's clocks (daemon/clock.h): seconds, and the
 * offset that turns the kernel's realtime receive stamps into the
 * monotonic clock. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <time.h>

#include <cmocka.h>

#include "daemon/clock.h"

/* The offset is realtime minus monotonic, in seconds, and its bracket is
 * tight: a plain pair of reads agrees with it to within that pair's own
 * width plus the bracket's. */
static void test_offset_is_realtime_minus_monotonic(void **state)
{
	(void)state;
	double spread = -1.0;
	double a = clock_s(CLOCK_MONOTONIC), r = clock_s(CLOCK_REALTIME);
	double b = clock_s(CLOCK_MONOTONIC);
	double off = clock_rt_offset(&spread);
	assert_true(spread >= 0.0 && spread < 1e-3);
	assert_true(fabs(off - (r - 0.5 * (a + b))) <= 0.5 * (b - a) + spread + 2e-6);
}

/* Two calls a moment apart give the same offset (the clocks do not step
 * in a test run): each is within its own bracket of the truth. */
static void test_offset_is_repeatable(void **state)
{
	(void)state;
	double s1, s2;
	double o1 = clock_rt_offset(&s1), o2 = clock_rt_offset(&s2);
	assert_true(fabs(o1 - o2) <= s1 + s2 + 2e-6);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_offset_is_realtime_minus_monotonic),
		cmocka_unit_test(test_offset_is_repeatable),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
