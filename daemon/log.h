/* log.h — the daemon's only way to speak: one line per message on stderr,
 * prefixed with sd-daemon's "<N>" priority so that journald keeps the level
 * (sd-daemon(3)).  Nothing here is called from the hot path except through
 * log_limited(), which prints at most once per interval and counts the rest. */
#ifndef VIBRO_LOG_H
#define VIBRO_LOG_H

#include <systemd/sd-daemon.h>

/* Levels are syslog's (LOG_ERR .. LOG_DEBUG), the numbers of sd-daemon's
 * "<N>" prefixes (SD_ERR ...); the core logs with the same ones. */
#include <syslog.h>

void log_msg(int lv, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

struct log_limit {
	double last;	     /* time of the last line printed, <0: never */
	unsigned long count; /* occurrences since then, not printed */
};

#define LOG_LIMIT_INIT                                                                             \
	{                                                                                          \
		-1.0, 0                                                                            \
	}

/* Prints when at least interval_s has passed since the last print of this
 * limiter, adding how many occurrences were swallowed in between. */
void log_limited(struct log_limit *ll, double now, double interval_s, int lv, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

#endif
