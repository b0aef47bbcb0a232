/* fuzz_replay.c — vibrod --replay on any log: the daemon's own replay code
 * (daemon/replay.c, the same replay_line the daemon runs), fed the input as
 * the lines of a file, exactly as replay_run() reads them (fgets into the
 * same buffer), with a fresh core for every input.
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

#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "config/config.h"
#include "daemon/replay.h"
#include "protocol/proto.h"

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
	static struct core core;
	static struct vibro_config cfg;
	static struct replay r;
	static FILE *rows;
	if (!rows)
		rows = fopen("/dev/null", "we");
	if (size == 0)
		return 0;
	config_defaults(&cfg);
	replay_begin(&r, &core, &cfg, "fuzz-input", rows, REPLAY_MAX_GAP_S_DEF);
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
		if (replay_line(&r, line) != 0)
			break;
	}
	fclose(in);
	return 0;
}
