/* notify.c — sd_notify wrappers (see notify.h). */
#include "daemon/notify.h"

#include <stdio.h>
#include <string.h>
#include <systemd/sd-daemon.h>

void notify_init(struct notify *n, double now)
{
	uint64_t usec = 0;
	memset(n, 0, sizeof(*n));
	/* unset_environment = 0: children (none) could inherit; harmless. */
	if (sd_watchdog_enabled(0, &usec) > 0)
		n->wd_usec = usec;
	n->wd_next = now;
}

void notify_ready(struct notify *n)
{
	(void)n;
	sd_notify(0, "READY=1");
}

void notify_reloading(struct notify *n)
{
	(void)n;
	sd_notify(0, "RELOADING=1");
}

void notify_stopping(struct notify *n)
{
	(void)n;
	sd_notify(0, "STOPPING=1");
}

void notify_status(struct notify *n, const char *line)
{
	if (!strcmp(n->last_status, line))
		return;
	char msg[sizeof(n->last_status) + 8];
	snprintf(n->last_status, sizeof(n->last_status), "%s", line);
	/* Not sd_notifyf(): it allocates, and the loop allocates nothing. */
	snprintf(msg, sizeof(msg), "STATUS=%s", n->last_status);
	sd_notify(0, msg);
}

double notify_watchdog_interval(const struct notify *n)
{
	/* Half the period systemd expects: one late loop never trips it. */
	return (double)n->wd_usec / 2e6;
}

void notify_watchdog(struct notify *n, double now)
{
	if (!n->wd_usec || now < n->wd_next)
		return;
	sd_notify(0, "WATCHDOG=1");
	n->wd_next = now + notify_watchdog_interval(n);
}
