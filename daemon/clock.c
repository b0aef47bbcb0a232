/* clock.c — the shell's clocks in seconds (see clock.h). */
#include "daemon/clock.h"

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
