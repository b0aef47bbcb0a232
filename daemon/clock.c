/* clock.c — the shell's clocks in seconds (see clock.h). */
#include "daemon/clock.h"

#include <stdint.h>

double clock_s(clockid_t id)
{
	struct timespec ts;
	clock_gettime(id, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

double clock_mono_s(void)
{
	return clock_s(CLOCK_MONOTONIC);
}

static int64_t clock_ns(clockid_t id)
{
	struct timespec ts;
	clock_gettime(id, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

double clock_rt_offset(double *spread_s)
{
	int64_t best_gap = INT64_MAX, off = 0;
	/* Eight brackets take a few microseconds natively; one of them is
	 * nearly always unbroken even on a busy emulated CPU. */
	for (int i = 0; i < 8; i++) {
		int64_t a = clock_ns(CLOCK_MONOTONIC), r = clock_ns(CLOCK_REALTIME);
		int64_t b = clock_ns(CLOCK_MONOTONIC);
		if (b - a < best_gap) {
			best_gap = b - a;
			off = r - (a + (b - a) / 2);
		}
	}
	if (spread_s)
		*spread_s = (double)best_gap * 1e-9;
	return (double)off * 1e-9;
}
