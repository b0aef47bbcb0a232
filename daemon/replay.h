/* replay.h — vibrod --replay: the control core fed from a candump log.
 *
 * The second shell around the same core (the first is the live loop in
 * vibrod.c): frames come from a log file instead of a socket, ticks from
 * the log's own time instead of a timer, and what the core would have sent
 * is decoded into one CSV row per status burst instead of going on a bus.
 * Nothing is sent and no interface is touched, so a recording of a rig can
 * be replayed on any machine with the rig's configuration.
 *
 * Time: integer nanoseconds from the log's first frame; a gap longer than
 * max_gap_s restarts the time base (counts as one tick); a step back of up
 * to REPLAY_REORDER_NS is the recorder's handling order and is replayed at
 * the previous frame's time; anything further back is refused (file:line).
 */
#ifndef VIBRO_REPLAY_H
#define VIBRO_REPLAY_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "config/config.h"
#include "daemon/core/core.h"
#include "daemon/log.h"

#define REPLAY_MAX_GAP_S_DEF 5.0
#define REPLAY_REORDER_NS    100000000LL /* a step back up to 0.1 s is handling order */

/* What the core put on the bus, kept per status frame for the CSV row. */
struct replay {
	struct core *core;
	const struct vibro_config *cfg;
	FILE *out; /* CSV rows, or NULL */
	const char *path;
	struct proto_status_mode sm;
	struct proto_status_pressure sp;
	struct proto_status_motion mo;
	int64_t t0_ns, last_ns, shift_ns, next_tick_ns, period_ns, max_gap_ns;
	/* --ticks: the live run's tick times (absolute ns), ticked instead of
	 * every period_ns; NULL: ideal ticks. */
	const int64_t *tick_at;
	size_t n_ticks, i_tick;
	unsigned long lines, frames, bad, rows, sent, gaps, reordered;
	struct log_limit bad_ll;
};

/* Ready r to replay into core with cfg (its status period set to one tick,
 * so the rows carry the estimates at full rate); path names the input in
 * messages, out (may be NULL) gets the CSV header now and a row per status
 * burst.  cfg must outlive r. */
void replay_begin(struct replay *r, struct core *core, struct vibro_config *cfg, const char *path,
		  FILE *out, double max_gap_s);
/* One line of the log (without its newline).  0: go on (bad lines are
 * counted and skipped); 1: a timestamp the replay cannot take (logged);
 * EX_CONFIG: the configuration cannot be supervised. */
int replay_line(struct replay *r, const char *line);
/* vibrod --replay IN [--out CSV] [--max-gap S] [--ticks CSV]. */
struct replay_opts {
	const char *in, *out;
	/* A recorder's ticks.csv: tick at its t_unix times, the live run's
	 * own ticks (late, skipped), so that the replay's estimates are at
	 * the instants the live ones were, for comparison row by row. */
	const char *ticks;
	double max_gap_s;
};
/* Ticks the core at the times at[0..n) (absolute ns, non-decreasing; the
 * --ticks file) instead of every period, each with its status burst (cfg's
 * status period, as replay_begin's, is shortened).  at must outlive r. */
void replay_schedule(struct replay *r, struct vibro_config *cfg, const int64_t *at, size_t n);
/* The whole of vibrod --replay: 0 when frames were replayed, else the exit
 * status, with the reason logged. */
int replay_run(struct vibro_config *cfg, const struct replay_opts *o);

#endif
