/* replay.c — vibrod --replay (see replay.h). */
#include "daemon/replay.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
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
static void replay_tick(struct replay *r, int64_t t_ns)
{
	struct core_out out = { 0 };
	core_on_tick(r->core, replay_s(t_ns), &out);
	replay_apply(r, &out, t_ns);
}

/* The schedule's ticks up to t_ns, on the replay's time base; those before
 * the first frame or behind the last tick (a gap's restart) are skipped. */
static void replay_scheduled(struct replay *r, int64_t t_ns)
{
	for (; r->i_tick < r->n_ticks; r->i_tick++) {
		int64_t at = r->tick_at[r->i_tick] - r->t0_ns - r->shift_ns;
		if (at > t_ns)
			break;
		if (at >= r->next_tick_ns) {
			replay_tick(r, at);
			r->next_tick_ns = at + 1;
		}
	}
}

static void replay_ticks(struct replay *r, int64_t t_ns)
{
	if (r->tick_at) {
		replay_scheduled(r, t_ns);
		return;
	}
	while (r->next_tick_ns <= t_ns) {
		replay_tick(r, r->next_tick_ns);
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
	/* One status row per tick: the estimates at full rate for scoring
	 * (replay_schedule shortens it: a schedule's ticks come closer). */
	cfg->core.status_period_s = 1.0 / cfg->control.tick_hz;
	/* The CSV has no pk_sd: the covariance steps would be a third of
	 * every tick's forecast (callgrind). */
	cfg->core.est.tick_state_only = true;
	if (out)
		fprintf(out, "t_s,mode,law,state,faults,pk1_pa,pk2_pa,p1_set_pa,p2_set_pa,"
			     "f1_hz,f2_hz,a1_m,a2_m,regime,regime1,regime2\n");
}

void replay_schedule(struct replay *r, struct vibro_config *cfg, const int64_t *at, size_t n)
{
	r->tick_at = at;
	r->n_ticks = n;
	r->i_tick = 0;
	/* Every scheduled tick sends its status burst, however close to the
	 * one before (a late tick and the next on time). */
	cfg->core.status_period_s = 1e-6;
}

/* "1797550650.362043" -> ns, without a double's rounding; -1 if it is not
 * a positive decimal number of seconds. */
static int64_t parse_unix_ns(const char *s)
{
	char *end;
	errno = 0;
	long long sec = strtoll(s, &end, 10);
	if (errno || end == s || sec < 0 || sec > REPLAY_MAX_SEC)
		return -1;
	int64_t ns = 0, scale = 100000000;
	if (*end == '.')
		for (end++; *end >= '0' && *end <= '9'; end++, scale /= 10)
			ns += scale * (*end - '0');
	return *end == ',' || *end == '\0' || *end == '\n' ? sec * REPLAY_NS + ns : -1;
}

/* The t_unix column of a recorder's ticks.csv, in order: a start-up
 * allocation, *at freed by the caller.  0, or 1 with the reason logged. */
static int load_ticks(const char *path, int64_t **at, size_t *n)
{
	char line[1024];
	size_t cap = 0;
	unsigned long ln = 0;
	FILE *f = fopen(path, "re");
	*at = NULL;
	*n = 0;
	if (!f) {
		log_msg(LOG_ERR, "--ticks %s: %s", path, strerror(errno));
		return 1;
	}
	int rc = 0;
	while (rc == 0 && fgets(line, sizeof(line), f)) {
		if (++ln == 1) {
			if (strncmp(line, "t_unix,", 7) != 0) {
				log_msg(LOG_ERR,
					"--ticks %s:1: not a recorder ticks.csv (its first column "
					"is t_unix); give the ticks.csv of a [record] directory",
					path);
				rc = 1;
			}
			continue;
		}
		int64_t t = parse_unix_ns(line);
		if (t < 0 || (*n && t < (*at)[*n - 1])) {
			log_msg(LOG_ERR,
				"--ticks %s:%lu: t_unix is %s; the ticks must be Unix times "
				"in order",
				path, ln, t < 0 ? "not a time" : "before the line above's");
			rc = 1;
		} else if (*n == cap) {
			int64_t *b = realloc(*at, (cap ? 2 * cap : 4096) * sizeof(**at));
			if (!b) {
				log_msg(LOG_ERR, "--ticks %s: out of memory at line %lu", path, ln);
				rc = 1;
			} else {
				*at = b;
				cap = cap ? 2 * cap : 4096;
			}
		}
		if (rc == 0)
			(*at)[(*n)++] = t;
	}
	fclose(f);
	if (rc == 0 && *n == 0) {
		log_msg(LOG_ERR, "--ticks %s: no ticks in it", path);
		rc = 1;
	}
	return rc;
}

static int replay_file(struct replay *r, FILE *in)
{
	char line[512];
	int rc = 0;
	while (rc == 0 && fgets(line, sizeof(line), in)) {
		r->lines++;
		line[strcspn(line, "\r\n")] = '\0';
		rc = replay_line(r, line);
	}
	return rc;
}

int replay_run(struct vibro_config *cfg, const struct replay_opts *o)
{
	static struct core core; /* large: not on the stack */
	struct replay r;
	int64_t *ticks = NULL;
	size_t n_ticks = 0;
	double w0 = clock_mono_s();
	if (o->ticks && load_ticks(o->ticks, &ticks, &n_ticks) != 0)
		return 1;
	FILE *in = strcmp(o->in, "-") ? fopen(o->in, "re") : stdin, *out = NULL;
	if (!in) {
		log_msg(LOG_ERR, "--replay %s: %s", o->in, strerror(errno));
		free(ticks);
		return 1;
	}
	if (o->out && !(out = fopen(o->out, "we"))) {
		log_msg(LOG_ERR, "--out %s: %s", o->out, strerror(errno));
		if (in != stdin)
			fclose(in);
		free(ticks);
		return 1;
	}
	replay_begin(&r, &core, cfg, o->in, out, o->max_gap_s);
	if (ticks)
		replay_schedule(&r, cfg, ticks, n_ticks);
	int rc = replay_file(&r, in);
	if (in != stdin)
		fclose(in);
	free(ticks);
	if (out && fclose(out) != 0) {
		log_msg(LOG_ERR, "--out %s: %s", o->out, strerror(errno));
		return 1;
	}
	if (rc != 0)
		return rc;
	double span = r.frames ? replay_s(r.next_tick_ns) : 0;
	log_msg(LOG_INFO,
		"replay: %lu frames over %.3f s in %.3f s wall, %lu bad lines, %lu gaps, %lu "
		"in handling order (up to 0.1 s back), %lu rows%s%s",
		r.frames, span, clock_mono_s() - w0, r.bad, r.gaps, r.reordered, r.rows,
		o->out ? " to " : "", o->out ? o->out : "");
	return r.frames ? 0 : 1;
}
