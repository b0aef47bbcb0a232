/* notify.h — the daemon's side of the systemd service protocol, through
 * sd-daemon (libsystemd).  Every call is a no-op when not run by systemd
 * ($NOTIFY_SOCKET unset), so the daemon behaves the same from a shell.
 *
 *   READY=1      once the bus is open and the required nodes answered
 *   RELOADING=1  ... READY=1 around a SIGHUP reload (systemd 252 has no
 *                Type=notify-reload: the unit uses ExecReload=kill -HUP)
 *   STOPPING=1   when the safe stop begins
 *   STATUS=...   one line: mode, frequency, amplitude, pressures, fault
 *   WATCHDOG=1   only from a healthy control loop, every half period
 */
#ifndef VIBRO_NOTIFY_H
#define VIBRO_NOTIFY_H

#include <stdbool.h>
#include <stdint.h>

struct notify {
	uint64_t wd_usec; /* watchdog period from sd_watchdog_enabled(), 0: off */
	double wd_next;	  /* next time to send WATCHDOG=1 */
	char last_status[256];
};

void notify_init(struct notify *n, double now);
void notify_ready(struct notify *n);
void notify_reloading(struct notify *n);
void notify_stopping(struct notify *n);
/* Sends STATUS= only when the line differs from the last one sent. */
void notify_status(struct notify *n, const char *line);
/* Pets the watchdog when due; the caller only calls it from a healthy loop. */
void notify_watchdog(struct notify *n, double now);
/* The watchdog interval to arm a timer with, seconds (0: off). */
double notify_watchdog_interval(const struct notify *n);

#endif
