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

#endif
