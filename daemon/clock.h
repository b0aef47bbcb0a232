/* clock.h — the shell's clocks as seconds in a double, the unit the core
 * takes its time in (the core reads no clock itself). */
#ifndef VIBRO_CLOCK_H
#define VIBRO_CLOCK_H

#include <time.h>

/* Clock id now, in seconds. */
double clock_s(clockid_t id);
/* CLOCK_MONOTONIC now, in seconds: the loop's ticks, timeouts and the time
 * a run took. */
double clock_mono_s(void);

/* CLOCK_REALTIME minus CLOCK_MONOTONIC in seconds: what turns the kernel's
 * receive stamps (realtime) into the monotonic clock timers run on.  Two
 * reads in a row can be split by a preemption, in an emulated guest by most
 * of a millisecond, and every stamp converted with that offset would be off
 * by as much: the realtime read is bracketed by two monotonic ones and the
 * tightest of a few brackets is used.  *spread_s (may be NULL): that
 * bracket's width, the bound on the error. */
double clock_rt_offset(double *spread_s);

#endif
