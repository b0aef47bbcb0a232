/* sink.c — printf into a gen_sink (gen/sink.h). */
#include "gen/sink.h"

#include <stdarg.h>
#include <stdio.h>

void gen_putf(gen_sink put, void *ctx, const char *fmt, ...)
{
	char buf[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(buf, sizeof(buf), fmt, ap);
	va_end(ap);
	put(ctx, buf);
}
