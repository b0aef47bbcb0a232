/* replay.c — vibrod --replay (see replay.h). */
#include "daemon/replay.h"

#include <errno.h>
#include <math.h>
#include <string.h>
#include <sysexits.h>

#include "daemon/clock.h"
#include "protocol/proto.h"

/* Timestamps are integer nanoseconds: a double of epoch seconds cannot
 * tell 1 ms apart at large magnitudes, so ticks stopped advancing (issue
 * 12, 6).  The core runs on the log's own time from its first frame, shifted
 * back over gaps longer than --max-gap. */
#define REPLAY_NS      1000000000LL
#define REPLAY_MAX_SEC 10000000000LL /* year 2286: beyond is no kernel timestamp */

/* The regime the observer classified (not on the bus: the status frames
 * carry the mode, not the measured law), "unknown" while its measures are
 * not valid. */
static const char *replay_regime(const struct mode_measures *ms, int el)
{
	if (!ms->valid)
		return proto_regime_name(PROTO_RG_UNKNOWN);
	return proto_regime_name(el < 0 ? ms->regime : ms->regime_el[el]);
}

static double replay_s(int64_t ns)
{
	return (double)(ns / REPLAY_NS) + (double)(ns % REPLAY_NS) * 1e-9;
}

static void replay_row(struct replay *r, int64_t t_ns)
{
	if (!r->out)
		return;
	const struct mode_measures *ms = &r->core->meas;
	/* Absolute pressures, as in vibro-plant's --trace, so the two files
	 * compare column by column. */
	fprintf(r->out, "%.6f,%s,%u,%u,0x%08X,%.1f,%.1f,%.1f,%.1f,%.3f,%.3f,%.6g,%.6g,%s,%s,%s\n",
		replay_s(t_ns), proto_mode_name(r->sm.mode), r->sm.law, r->sm.state, r->sm.faults,
		r->sp.pk1_pa + 1e5, r->sp.pk2_pa + 1e5, r->sp.p1_set_pa, r->sp.p2_set_pa,
		r->mo.f1_hz, r->mo.f2_hz, r->mo.a1_m, r->mo.a2_m, replay_regime(ms, -1),
		replay_regime(ms, 0), replay_regime(ms, 1));
	r->rows++;
}

static void replay_apply(struct replay *r, struct core_out *out, int64_t t_ns)
{
	bool burst = false;
	for (unsigned i = 0; i < out->n_frames; i++) {
		struct proto_event ev;
		r->sent++;
		if (proto_decode(&r->cfg->core.proto, &out->frame[i], out->fd[i], &ev) < 0)
			continue;
		if (ev.kind == PROTO_K_STATUS_MODE) {
			r->sm = ev.u.status_mode;
			burst = true;
		} else if (ev.kind == PROTO_K_STATUS_PRESSURE) {
			r->sp = ev.u.status_pressure;
		} else if (ev.kind == PROTO_K_STATUS_MOTION) {
			r->mo = ev.u.status_motion;
		} else if (ev.kind == PROTO_K_STATUS_TRACK && burst) {
			replay_row(r, t_ns); /* the last frame of a status burst */
		}
	}
	double t = replay_s(t_ns);
	for (unsigned i = 0; i < out->n_logs; i++)
		log_msg((int)out->log[i].level, "replay t=%.4f s: %s", t, out->log[i].text);
	if (out->dropped_frames || out->dropped_logs)
		log_msg(
		    LOG_ERR,
		    "replay t=%.4f s: internal: %u frames and %u log lines did not fit one core "
		    "output (please report)",
		    t, out->dropped_frames, out->dropped_logs);
}

/* Ticks up to time t (ns since the log's start), exactly as the live loop
 * would have had them. */
static void replay_ticks(struct replay *r, int64_t t_ns)
{
	while (r->next_tick_ns <= t_ns) {
		struct core_out out = { 0 };
		core_on_tick(r->core, replay_s(r->next_tick_ns), &out);
		replay_apply(r, &out, r->next_tick_ns);
		r->next_tick_ns += r->period_ns;
	}
}

/* The line's time in ns since the log's start, on the replay's time base;
 * <0 with the reason logged (file:line) when it cannot be replayed. */
static int replay_time(struct replay *r, const struct proto_candump *rec, int64_t *t_ns)
{
	if (rec->sec < 0 || rec->sec > REPLAY_MAX_SEC || rec->usec < 0 || rec->usec > 999999) {
		log_msg(
		    LOG_ERR,
		    "%s:%lu: timestamp (%lld.%06d) is no kernel time (0..%lld s); fix or remove "
		    "the line",
		    r->path, r->lines, (long long)rec->sec, (int)rec->usec,
		    (long long)REPLAY_MAX_SEC);
		return -EINVAL;
	}
	int64_t abs_ns = rec->sec * REPLAY_NS + rec->usec * 1000LL;
	if (r->frames == 0) {
		r->t0_ns = r->last_ns = abs_ns;
		r->shift_ns = 0;
	}
	if (abs_ns < r->last_ns && r->last_ns - abs_ns <= REPLAY_REORDER_NS) {
		/* vibrod's own recorder writes frames in the order it handled
		 * them: one it received (kernel stamp) may follow one it sent
		 * a moment later.  That order is what the core saw: replay the
		 * frame then, at the previous frame's time. */
		abs_ns = r->last_ns;
		r->reordered++;
	}
	if (abs_ns < r->last_ns) {
		log_msg(LOG_ERR,
			"%s:%lu: timestamp %lld.%06d is %.6f s before the previous frame's; a "
			"replay needs the log in time order (one candump -l recording)",
			r->path, r->lines, (long long)rec->sec, (int)rec->usec,
			replay_s(r->last_ns - abs_ns));
		return -EINVAL;
	}
	int64_t gap = abs_ns - r->last_ns;
	if (gap > r->max_gap_ns) {
		/* A recording paused or stitched together: the daemon would not
		 * have seen that silence.  Restart the time base so the frame
		 * lands one tick after the previous one. */
		int64_t before = r->last_ns - r->t0_ns - r->shift_ns;
		r->shift_ns += gap - r->period_ns;
		r->gaps++;
		log_msg(
		    LOG_WARNING,
		    "%s:%lu: %.3f s without frames after t=%.3f s (more than --max-gap %.3f s): "
		    "the time base restarts here, the gap counts as one tick",
		    r->path, r->lines, replay_s(gap), replay_s(before), replay_s(r->max_gap_ns));
	}
	r->last_ns = abs_ns;
	*t_ns = abs_ns - r->t0_ns - r->shift_ns;
	return 0;
}

int replay_line(struct replay *r, const char *line)
{
	struct proto_candump rec;
	const char *why = NULL;
	int rc = proto_candump_parse(line, &rec, &why);
	if (rc == PROTO_SKIP)
		return 0;
	if (rc < 0 || !rec.has_time) {
		r->bad++;
		log_limited(&r->bad_ll, (double)r->lines, 1e9, LOG_WARNING,
			    "%s:%lu: not a timestamped candump line (%s); skipped", r->path,
			    r->lines, why ? why : "no timestamp");
		return 0;
	}
	int64_t t_ns;
	if (replay_time(r, &rec, &t_ns) != 0)
		return 1;
	if (r->frames++ == 0) {
		r->next_tick_ns = 0;
		if (core_init(r->core, &r->cfg->core, 0.0) != 0) {
			log_msg(LOG_ERR,
				"--replay: the [nodes] configuration cannot be supervised");
			return EX_CONFIG;
		}
	}
	replay_ticks(r, t_ns);
	struct core_out out = { 0 };
	/* An error frame's bus-off is replayed as the core saw it; the
	 * restart the live shell would ask for has no bus here. */
	if (rec.frame.can_id & CAN_ERR_FLAG)
		core_on_error_frame(r->core, &rec.frame, replay_s(t_ns), &out);
	else
		core_on_frame(r->core, &rec.frame, rec.fd, replay_s(t_ns), &out);
	replay_apply(r, &out, t_ns);
	return 0;
}

void replay_begin(struct replay *r, struct core *core, struct vibro_config *cfg, const char *path,
		  FILE *out, double max_gap_s)
{
	memset(r, 0, sizeof(*r));
	r->core = core;
	r->cfg = cfg;
	r->path = path;
	r->out = out;
	r->bad_ll = (struct log_limit)LOG_LIMIT_INIT;
	r->period_ns = (int64_t)llround(1e9 / cfg->control.tick_hz);
	r->max_gap_ns = (int64_t)llround(max_gap_s * 1e9);
	if (r->period_ns < 1)
		r->period_ns = 1;
	/* One status row per tick: the estimates at full rate for scoring. */
	cfg->core.status_period_s = 1.0 / cfg->control.tick_hz;
	if (out)
		fprintf(out, "t_s,mode,law,state,faults,pk1_pa,pk2_pa,p1_set_pa,p2_set_pa,"
			     "f1_hz,f2_hz,a1_m,a2_m,regime,regime1,regime2\n");
}

int replay_run(struct vibro_config *cfg, const char *in_path, const char *out_path,
	       double max_gap_s)
{
	static struct core core; /* large: not on the stack */
	struct replay r;
	char line[512];
	double w0 = clock_mono_s();
	FILE *in = strcmp(in_path, "-") ? fopen(in_path, "re") : stdin, *out = NULL;
	if (!in) {
		log_msg(LOG_ERR, "--replay %s: %s", in_path, strerror(errno));
		return 1;
	}
	if (out_path && !(out = fopen(out_path, "we"))) {
		log_msg(LOG_ERR, "--out %s: %s", out_path, strerror(errno));
		if (in != stdin)
			fclose(in);
		return 1;
	}
	replay_begin(&r, &core, cfg, in_path, out, max_gap_s);
	int rc = 0;
	while (rc == 0 && fgets(line, sizeof(line), in)) {
		r.lines++;
		line[strcspn(line, "\r\n")] = '\0';
		rc = replay_line(&r, line);
	}
	if (in != stdin)
		fclose(in);
	if (out && fclose(out) != 0) {
		log_msg(LOG_ERR, "--out %s: %s", out_path, strerror(errno));
		return 1;
	}
	if (rc != 0)
		return rc;
	double span = r.frames ? replay_s(r.next_tick_ns) : 0;
	log_msg(LOG_INFO,
		"replay: %lu frames over %.3f s in %.3f s wall, %lu bad lines, %lu gaps, %lu "
		"in handling order (up to 0.1 s back), %lu rows%s%s",
		r.frames, span, clock_mono_s() - w0, r.bad, r.gaps, r.reordered, r.rows,
		out_path ? " to " : "", out_path ? out_path : "");
	return r.frames ? 0 : 1;
}
