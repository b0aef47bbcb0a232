/* log.c — stderr logging with sd-daemon priority prefixes (see log.h). */
#include "daemon/log.h"

#include <stdarg.h>
#include <stdio.h>

static void vlog(int lv, const char *suffix, const char *fmt, va_list ap)
    __attribute__((format(printf, 3, 0)));
static void vlog(int lv, const char *suffix, const char *fmt, va_list ap)
{
	char line[512];
	vsnprintf(line, sizeof(line), fmt, ap);
	/* One fprintf per line: stderr is unbuffered, so lines never interleave. */
	fprintf(stderr, "<%d>%s%s\n", (int)lv, line, suffix);
}

void log_msg(int lv, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vlog(lv, "", fmt, ap);
	va_end(ap);
}

void log_limited(struct log_limit *ll, double now, double interval_s, int lv, const char *fmt, ...)
{
	char suffix[64] = "";
	if (ll->last >= 0 && now - ll->last < interval_s) {
		ll->count++;
		return;
	}
	if (ll->count)
		snprintf(suffix, sizeof(suffix), " (and %lu more since the last report)",
			 ll->count);
	ll->last = now;
	ll->count = 0;
	va_list ap;
	va_start(ap, fmt);
	vlog(lv, suffix, fmt, ap);
	va_end(ap);
}
