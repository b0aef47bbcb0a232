/* fuzz_replay.c — vibrod --replay on any log: the daemon's own replay code
 * (daemon/vibrod.c is included here, its main renamed, so replay_line,
 * replay_ticks and replay_apply are the ones the daemon runs), fed the
 * input as the lines of a file, exactly as replay() reads them (fgets into
 * the same buffer), with a fresh daemon for every input.
 *
 * Invariants: no crash, no hang, no sanitizer report (what the core sends
 * is checked frame by frame in fuzz_core.c).
 *
 * Bound: a line whose timestamp is more than FUZZ_REPLAY_SPAN_S from the
 * log's first frame is skipped before it reaches the daemon.  The replay
 * itself is bounded (absurd or backward timestamps are refused, a gap over
 * --max-gap restarts the time base), but a legal gap of up to 5 s is 5,000
 * ticks, and inputs made of such gaps would test throughput, not the code.
 * VIBRO_FUZZ_STRICT=1 lifts the bound. */
#include <stdio.h>

int vibrod_main(int argc, char **argv);
#define main vibrod_main
#include "daemon/vibrod.c"
#undef main

#include "tests/fuzz/fuzz.h"

#define FUZZ_REPLAY_SPAN_S 2.0

static bool within_span(const char *line, bool *have_t0, double *t0)
{
	struct proto_candump rec;
	const char *why = NULL;
	if (fuzz_strict() || proto_candump_parse(line, &rec, &why) != PROTO_OK || !rec.has_time)
		return true;
	double t = (double)rec.sec + (double)rec.usec * 1e-6;
	if (!*have_t0) {
		*have_t0 = true;
		*t0 = t;
	}
	return t - *t0 <= FUZZ_REPLAY_SPAN_S && t - *t0 >= -FUZZ_REPLAY_SPAN_S;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct daemon d;
	static struct replay r;
	static FILE *rows;
	if (!rows)
		rows = fopen("/dev/null", "we");
	if (size == 0)
		return 0;
	memset(&d, 0, sizeof(d));
	memset(&r, 0, sizeof(r));
	d.overrun_ll = d.tx_ll = d.drop_ll = (struct log_limit)LOG_LIMIT_INIT;
	config_defaults(&d.cfg);
	d.cfg.core.status_period_s = 1.0 / d.cfg.control.tick_hz;
	r.path = "fuzz-input";
	r.bad_ll = (struct log_limit)LOG_LIMIT_INIT;
	r.out = rows;
	r.period_ns = (int64_t)llround(1e9 / d.cfg.control.tick_hz);
	r.max_gap_ns = (int64_t)llround(REPLAY_MAX_GAP_S_DEF * 1e9);
	FILE *in = fmemopen((void *)(uintptr_t)data, size, "r");
	FUZZ_CHECK(in != NULL, "fmemopen failed");
	char line[512];
	double t0 = 0;
	bool have_t0 = false;
	while (fgets(line, sizeof(line), in)) {
		r.lines++;
		line[strcspn(line, "\r\n")] = '\0';
		if (!within_span(line, &have_t0, &t0))
			continue;
		if (replay_line(&d, &r, line) != 0)
			break;
	}
	fclose(in);
	return 0;
}
