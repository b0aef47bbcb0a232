/* record.c — the recorder and the metrics textfile (see record.h).
 *
 * Two threads, one direction: the loop fills ring entries and publishes
 * them with a release store of the head; the writer consumes them and
 * publishes the tail the same way.  Everything the loop counts (frames by
 * kind, tick lateness) it owns alone and copies into the once-a-second
 * metrics snapshot, so the writer never reads a field the loop writes. */
#include "daemon/record.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "daemon/clock.h"
#include "daemon/log.h"

const double record_late_le[RECORD_LATE_BUCKETS] = { 25e-6, 50e-6, 100e-6, 250e-6, 500e-6,
						     1e-3,  2e-3,  5e-3,   10e-3,  50e-3 };

enum rec_kind { REC_RX, REC_TX, REC_TICK };

struct rec_tick {
	double t_unix, late_s;
	uint8_t mode, target, law, regime;
	uint32_t faults;
	bool pk_valid, pk_stale, meas_valid;
	bool rx_done; /* the read before this tick emptied the queue (record.c hold) */
	double sp_pa[2], actual_pa[2], pk_pa[2], f_hz[2], a_m[2], hold_pa;
};

struct rec_entry {
	uint8_t kind; /* enum rec_kind */
	bool fd;
	uint64_t seq; /* the writer's: order of arrival in the ring */
	struct timespec ts;
	union {
		struct canfd_frame frame;
		struct rec_tick tick;
	} u;
};

#define RX_UNKNOWN PROTO_F_COUNT /* rx_by[] slot of frames of no known ID */

struct rec_metrics {
	double t_unix;
	struct rec_tick now; /* mode, estimates, supplies as at the last tick */
	uint8_t phase;
	uint64_t rx_by[PROTO_F_COUNT + 1], tx_by[PROTO_F_COUNT];
	uint64_t rx_bad, rx_foreign, overruns, rx_kernel_drops, tx_errors, ring_drops;
	uint64_t late_count[RECORD_LATE_BUCKETS + 1]; /* last: +Inf */
	double late_sum;
	uint64_t ticks;
	double nis, adc_loss;
	uint32_t obs_faults, obs_reinits;
	uint64_t obs_samples, obs_gated, adc_seq_gaps;
};

#define METRICS_SLOTS 4
#define HOLD_LEN      4096 /* frames held for time order: seconds of this bus */
#define HOLD_MAX_S    0.5  /* ... at most this long past their stamp */
/* How long before its frame reached the socket the kernel may have stamped
 * it: in a starved VM the softirq that queues it runs >0.1 s later. */
#define HOLD_MARGIN_S 0.2
#define FILE_BUF      (64 * 1024)
#define PRUNE_MAX     4096

struct rfile {
	int fd;
	char path[300];
	char buf[FILE_BUF];
	size_t len;
	unsigned nrec; /* records in buf */
	uint64_t size;
	bool cut; /* the last write stopped mid-line */
};

struct recorder {
	struct record_cfg cfg;
	/* ---- the ring: loop produces, writer consumes */
	struct rec_entry *ring;
	_Atomic size_t head, tail;
	struct rec_metrics *mslot;
	_Atomic size_t mhead, mtail;
	/* ---- the loop's own */
	struct rec_metrics acc; /* counters and last tick, snapshotted each second */
	_Atomic unsigned long ring_drops;
	/* ---- the writer's own */
	pthread_t thread;
	bool started;
	_Atomic bool stop, flush_req;
	_Atomic unsigned long disk_drops;
	unsigned long n_frames, n_ticks; /* entries drained */
	bool disk_err, metrics_err;
	struct rfile log, csv;
	/* Frames held back to be written in time order (a ring sorted on
	 * their stamps, h0 the oldest): the loop records a received frame
	 * when it reads it, with the kernel's stamp, after frames it sent
	 * meanwhile when it ran behind its queue. */
	struct rec_entry *held;
	size_t h0, n_held;
	uint64_t seq;	 /* ties in the hold keep ring order */
	int64_t done_ns; /* every frame stamped before it is in the hold (tick rx_done) */
	int64_t loop_ns; /* the newest tick taken from the ring */
	double file_t0;
	char (*names)[128];
};

/* ---- small helpers ----------------------------------------------------------- */

const char *record_default_dir(char *buf, size_t len)
{
	const char *v = getenv("LOGS_DIRECTORY");
	if (!v || !*v)
		v = getenv("STATE_DIRECTORY");
	if (!v || !*v)
		return NULL;
	size_t n = strcspn(v, ":");
	if (n >= len)
		return NULL;
	memcpy(buf, v, n);
	buf[n] = '\0';
	return buf;
}

/* ---- the loop's side --------------------------------------------------------- */

/* The slot to fill next, or NULL (counted) when the writer is behind. */
static struct rec_entry *ring_slot(struct recorder *r)
{
	size_t h = atomic_load_explicit(&r->head, memory_order_relaxed);
	size_t t = atomic_load_explicit(&r->tail, memory_order_acquire);
	if (h - t >= RECORD_RING_LEN) {
		atomic_fetch_add_explicit(&r->ring_drops, 1, memory_order_relaxed);
		return NULL;
	}
	return &r->ring[h % RECORD_RING_LEN];
}

static void ring_commit(struct recorder *r)
{
	size_t h = atomic_load_explicit(&r->head, memory_order_relaxed);
	atomic_store_explicit(&r->head, h + 1, memory_order_release);
}

void record_frame(struct recorder *r, const struct canfd_frame *f, bool fd, bool sent,
		  const struct timespec *ts)
{
	if (!r)
		return;
	enum proto_frame pf = proto_frame_by_id(&r->cfg.proto, f->can_id);
	if (sent && pf >= 0)
		r->acc.tx_by[pf]++;
	else if (!sent)
		r->acc.rx_by[pf >= 0 ? (unsigned)pf : RX_UNKNOWN]++;
	if (!r->cfg.enabled)
		return;
	struct rec_entry *e = ring_slot(r);
	if (!e)
		return;
	e->kind = sent ? REC_TX : REC_RX;
	e->fd = fd;
	if (!sent && ts && ts->tv_sec)
		e->ts = *ts;
	else
		clock_gettime(CLOCK_REALTIME, &e->ts);
	memcpy(&e->u.frame, f, fd ? sizeof(*f) : sizeof(struct can_frame));
	ring_commit(r);
}

/* The row of a tick from the caller's view of the core (taken once per
 * tick, the caller reads more of it), with the estimate the
 * core carried to this tick, the value a status frame sent now carries
 * (record_start asks the core for it every tick while recording; for the
 * metrics alone it is the latest status frame's). */
static void fill_tick(const struct core_tick_view *v, struct rec_tick *k)
{
	k->mode = v->mode;
	k->target = v->target;
	k->law = v->law;
	k->meas_valid = v->meas_valid;
	k->regime = v->regime;
	k->faults = v->faults;
	for (int i = 0; i < 2; i++) {
		k->sp_pa[i] = v->sp_pa[i];
		k->actual_pa[i] = v->actual_pa[i];
		k->f_hz[i] = v->f_hz[i];
		k->a_m[i] = v->a_m[i];
	}
	k->pk_valid = v->pk_valid;
	k->pk_stale = v->pk_stale;
	k->pk_pa[0] = v->pk_pa[0];
	k->pk_pa[1] = v->pk_pa[1];
	k->hold_pa = v->hold_pa;
}

void record_tick(struct recorder *r, const struct core *c, double t_mono, double late_s,
		 double rt_offset)
{
	if (!r)
		return;
	struct rec_metrics *a = &r->acc;
	unsigned b = 0;
	while (b < RECORD_LATE_BUCKETS && late_s > record_late_le[b])
		b++;
	a->late_count[b]++;
	a->late_sum += late_s;
	a->ticks++;
	a->now.t_unix = t_mono + rt_offset;
	a->now.late_s = late_s;
	if (!r->cfg.enabled)
		return; /* metrics only: record_second reads the core once a second */
	struct core_tick_view v;
	core_tick_view(c, &v);
	fill_tick(&v, &a->now);
	/* The tick read the queue empty after t_mono: every frame stamped
	 * before is in the ring ahead of this entry. */
	a->now.rx_done = !v.rx_behind;
	struct rec_entry *e = ring_slot(r);
	if (!e)
		return;
	e->kind = REC_TICK;
	e->u.tick = a->now;
	ring_commit(r);
}

void record_second(struct recorder *r, const struct core *c, const struct record_shell *sh)
{
	if (!r || !r->cfg.metrics_dir[0])
		return;
	struct rec_metrics *a = &r->acc;
	double t_unix = a->now.t_unix, late = a->now.late_s;
	struct core_tick_view v;
	core_tick_view(c, &v);
	fill_tick(&v, &a->now);
	a->now.t_unix = t_unix;
	a->now.late_s = late;
	a->phase = v.phase;
	a->rx_bad = v.rx_bad;
	a->rx_foreign = v.rx_foreign;
	a->overruns = sh->overruns;
	a->rx_kernel_drops = sh->rx_kernel_drops;
	a->tx_errors = sh->tx_errors;
	a->ring_drops = atomic_load_explicit(&r->ring_drops, memory_order_relaxed);
	const struct est *est = core_est(c);
	a->nis = est->obs.nis;
	a->obs_faults = est->obs.faults;
	a->obs_reinits = est->obs.reinits;
	a->obs_samples = est->obs.samples;
	a->obs_gated = est->obs.gated;
	a->adc_loss = est->loss;
	a->adc_seq_gaps = est->seq_gaps;
	a->t_unix = clock_s(CLOCK_REALTIME);
	size_t h = atomic_load_explicit(&r->mhead, memory_order_relaxed);
	size_t t = atomic_load_explicit(&r->mtail, memory_order_acquire);
	if (h - t >= METRICS_SLOTS)
		return; /* the writer is behind: the next second's snapshot will do */
	r->mslot[h % METRICS_SLOTS] = *a;
	atomic_store_explicit(&r->mhead, h + 1, memory_order_release);
}

void record_flush(struct recorder *r)
{
	if (r)
		atomic_store(&r->flush_req, true);
}

unsigned long record_ring_drops(const struct recorder *r)
{
	return r ? atomic_load_explicit(&r->ring_drops, memory_order_relaxed) : 0;
}

size_t record_ring_used(const struct recorder *r)
{
	if (!r)
		return 0;
	size_t t = atomic_load_explicit(&r->tail, memory_order_acquire);
	return atomic_load_explicit(&r->head, memory_order_acquire) - t;
}

unsigned long record_disk_drops(const struct recorder *r)
{
	return r ? atomic_load_explicit(&r->disk_drops, memory_order_relaxed) : 0;
}

/* ---- the writer: files --------------------------------------------------------- */

static void file_write_out(struct recorder *r, struct rfile *f)
{
	size_t off = 0;
	if (f->len && f->fd >= 0 && f->cut) {
		/* The line the disk refused half of ends here, so readers skip
		 * one bad line instead of gluing two. */
		if (write(f->fd, "\n", 1) == 1)
			f->cut = false;
	}
	while (off < f->len && f->fd >= 0 && !f->cut) {
		ssize_t n = write(f->fd, f->buf + off, f->len - off);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0) {
			int e = n < 0 ? errno : ENOSPC;
			if (!r->disk_err)
				log_msg(
				    LOG_ERR,
				    "recorder: writing %s failed: %s; dropping records (counted "
				    "in vibrod_record_dropped_total{where=\"disk\"}) until it "
				    "succeeds again (free space in %s or lower [record] "
				    "max_total_mb)",
				    f->path, strerror(e), r->cfg.dir);
			r->disk_err = true;
			f->cut = off > 0 || f->cut;
			break;
		}
		off += (size_t)n;
		f->size += (uint64_t)n;
	}
	if (off < f->len || f->fd < 0) {
		atomic_fetch_add_explicit(&r->disk_drops, f->nrec, memory_order_relaxed);
	} else if (f->len && r->disk_err) {
		log_msg(LOG_NOTICE, "recorder: writing %s again; %lu records dropped so far",
			f->path, record_disk_drops(r));
		r->disk_err = false;
	}
	f->len = 0;
	f->nrec = 0;
}

static void file_put(struct recorder *r, struct rfile *f, const char *line, size_t n)
{
	if (f->len + n > sizeof(f->buf))
		file_write_out(r, f);
	if (n > sizeof(f->buf))
		return;
	memcpy(f->buf + f->len, line, n);
	f->len += n;
	f->nrec++;
}

static void file_close(struct recorder *r, struct rfile *f)
{
	file_write_out(r, f);
	if (f->fd >= 0) {
		fdatasync(f->fd);
		close(f->fd);
	}
	f->fd = -1;
}

static const char csv_header[] =
    "t_unix,mode,target,law,regime,faults,p1_set_pa,p2_set_pa,p1_actual_pa,p2_actual_pa,"
    "pk1_pa,pk2_pa,f1_hz,f2_hz,a1_m,a2_m,hold_pa,late_s,stale\n";

/* A new pair of files named after now; a failure leaves fd -1 (records
 * counted as disk drops) and is retried at the next rotation check. */
static void files_open(struct recorder *r)
{
	struct timespec ts;
	struct tm tm;
	char stamp[40];
	clock_gettime(CLOCK_REALTIME, &ts);
	gmtime_r(&ts.tv_sec, &tm);
	strftime(stamp, sizeof(stamp), "%Y%m%dT%H%M%S", &tm);
	struct rfile *fs[2] = { &r->log, &r->csv };
	const char *ext[2] = { "log", "csv" };
	for (int i = 0; i < 2; i++) {
		struct rfile *f = fs[i];
		snprintf(f->path, sizeof(f->path), "%s/vibrod-%s-%s.%03ldZ.%s", r->cfg.dir,
			 r->cfg.iface, stamp, ts.tv_nsec / 1000000L, ext[i]);
		f->fd = open(f->path, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
		f->size = 0;
		f->cut = false;
		if (f->fd < 0 && !r->disk_err) {
			log_msg(LOG_ERR,
				"recorder: cannot create %s: %s; dropping records until it can "
				"(check [record] dir)",
				f->path, strerror(errno));
			r->disk_err = true;
		}
	}
	file_put(r, &r->csv, csv_header, sizeof(csv_header) - 1);
	r->csv.nrec = 0;
	r->file_t0 = clock_mono_s();
}

static int cmp_names(const void *a, const void *b)
{
	return strcmp((const char *)a, (const char *)b);
}

/* Oldest first (the names sort by their start time) until the recordings
 * of this interface fit max_total_bytes; the open files are kept. */
static void prune(struct recorder *r)
{
	char prefix[40];
	snprintf(prefix, sizeof(prefix), "vibrod-%s-", r->cfg.iface);
	DIR *d = opendir(r->cfg.dir);
	if (!d)
		return;
	size_t n = 0, plen = strlen(prefix);
	uint64_t total = 0;
	struct dirent *de;
	struct stat st;
	while ((de = readdir(d)) && n < PRUNE_MAX) {
		size_t l = strlen(de->d_name);
		if (strncmp(de->d_name, prefix, plen) != 0 || l >= 128 || l < 4 ||
		    (strcmp(de->d_name + l - 4, ".log") && strcmp(de->d_name + l - 4, ".csv")))
			continue;
		if (fstatat(dirfd(d), de->d_name, &st, 0) != 0)
			continue;
		memcpy(r->names[n++], de->d_name, l + 1);
		total += (uint64_t)st.st_size;
	}
	qsort(r->names, n, sizeof(r->names[0]), cmp_names);
	for (size_t i = 0; i < n && total > r->cfg.max_total_bytes; i++) {
		const char *nm = r->names[i];
		if (strstr(r->log.path, nm) || strstr(r->csv.path, nm))
			continue;
		if (fstatat(dirfd(d), nm, &st, 0) == 0 && unlinkat(dirfd(d), nm, 0) == 0)
			total -= (uint64_t)st.st_size;
	}
	closedir(d);
}

static void maybe_rotate(struct recorder *r, double t)
{
	bool big = r->log.size + r->log.len >= r->cfg.rotate_bytes ||
		   r->csv.size + r->csv.len >= r->cfg.rotate_bytes;
	bool old = t - r->file_t0 >= r->cfg.rotate_s;
	bool broken = (r->log.fd < 0 || r->csv.fd < 0) && t - r->file_t0 >= 1.0;
	if (!big && !old && !broken)
		return;
	file_close(r, &r->log);
	file_close(r, &r->csv);
	files_open(r);
	prune(r);
}

/* ---- the writer: formatting ----------------------------------------------------- */

static void put_frame(struct recorder *r, const struct rec_entry *e)
{
	struct proto_candump rec = { .has_time = true,
				     .sec = e->ts.tv_sec,
				     .usec = (int32_t)(e->ts.tv_nsec / 1000),
				     .fd = e->fd,
				     .frame = e->u.frame };
	if (!e->fd)
		rec.frame.flags = 0;
	snprintf(rec.iface, sizeof(rec.iface), "%s", r->cfg.iface);
	char line[256];
	int n = proto_candump_format(&rec, line, sizeof(line) - 1);
	if (n <= 0)
		return;
	line[n++] = '\n';
	file_put(r, &r->log, line, (size_t)n);
}

static void put_tick(struct recorder *r, const struct rec_tick *k)
{
	char line[512];
	/* nan before the observer's first sample.  Chamber pressures
	 * absolute, as vibro-plant's --trace and vibrod
	 * --replay --out write them, so the files compare column by column;
	 * the supplies gauge, as the status frames carry them. */
	int n = snprintf(line, sizeof(line),
			 "%.6f,%s,%s,%s,%s,0x%08" PRIX32
			 ",%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.3f,%.3f,%.6g,%.6g,%.1f,%.6f,%d\n",
			 k->t_unix, proto_mode_name(k->mode), proto_mode_name(k->target),
			 proto_law_name(k->law), proto_regime_name(k->regime), k->faults,
			 k->sp_pa[0], k->sp_pa[1], k->actual_pa[0], k->actual_pa[1],
			 k->pk_valid ? k->pk_pa[0] + 1e5 : NAN,
			 k->pk_valid ? k->pk_pa[1] + 1e5 : NAN, k->f_hz[0], k->f_hz[1], k->a_m[0],
			 k->a_m[1], k->hold_pa, k->late_s, k->pk_stale);
	if (n > 0 && (size_t)n < sizeof(line))
		file_put(r, &r->csv, line, (size_t)n);
}

/* ---- the writer: frames in time order ----------------------------------------------- */

static int64_t ts_ns(const struct timespec *ts)
{
	return (int64_t)ts->tv_sec * 1000000000LL + ts->tv_nsec;
}

static bool held_before(const struct rec_entry *a, const struct rec_entry *b)
{
	int64_t d = ts_ns(&a->ts) - ts_ns(&b->ts);
	return d < 0 || (d == 0 && a->seq < b->seq);
}

static struct rec_entry *held_at(struct recorder *r, size_t i)
{
	return &r->held[(r->h0 + i) % HOLD_LEN];
}

/* Writes the oldest held frame and takes it out. */
static void held_pop(struct recorder *r)
{
	put_frame(r, held_at(r, 0));
	r->h0 = (r->h0 + 1) % HOLD_LEN;
	r->n_held--;
}

/* Into its place from the newest end: frames come nearly in order, so
 * most go straight to the end and a late one passes only the few frames
 * sent since. */
static void held_push(struct recorder *r, const struct rec_entry *e)
{
	if (r->n_held == HOLD_LEN)
		held_pop(r);
	size_t i = r->n_held++;
	struct rec_entry *slot = held_at(r, i);
	*slot = *e;
	slot->seq = r->seq++;
	for (; i > 0 && held_before(slot, held_at(r, i - 1)); i--) {
		struct rec_entry t = *held_at(r, i - 1);
		*held_at(r, i - 1) = *slot;
		*slot = t;
		slot = held_at(r, i - 1);
	}
}

/* Writes the held frames no earlier one can still come before: stamped
 * HOLD_MARGIN_S before a tick whose read emptied the queue, or HOLD_MAX_S
 * before the newest tick (a loop behind its queue holds up the file at
 * most that long; a stalled one, whose ticks stop, holds it until it
 * runs again); all of them with all (stop, SIGHUP).  Both come from the
 * tick entries in the ring, so they never get ahead of the frames the
 * loop put there before them.  A frame later than that is written when
 * it comes, out of order. */
static void held_write(struct recorder *r, bool all)
{
	int64_t done = r->done_ns - (int64_t)(HOLD_MARGIN_S * 1e9);
	int64_t old = r->loop_ns - (int64_t)(HOLD_MAX_S * 1e9);
	while (r->n_held > 0) {
		int64_t t = ts_ns(&held_at(r, 0)->ts);
		if (!all && t > done && t > old)
			break;
		held_pop(r);
		/* A long stretch let go at once still rotates at its size. */
		if (r->log.size + r->log.len >= r->cfg.rotate_bytes)
			maybe_rotate(r, clock_mono_s());
	}
}

static void drain(struct recorder *r)
{
	size_t t = atomic_load_explicit(&r->tail, memory_order_relaxed);
	size_t h = atomic_load_explicit(&r->head, memory_order_acquire);
	for (; t != h; t++) {
		const struct rec_entry *e = &r->ring[t % RECORD_RING_LEN];
		if (e->kind == REC_TICK) {
			put_tick(r, &e->u.tick);
			r->n_ticks++;
			r->loop_ns = (int64_t)(e->u.tick.t_unix * 1e9);
			if (e->u.tick.rx_done)
				r->done_ns = r->loop_ns;
		} else {
			held_push(r, e);
			r->n_frames++;
		}
		atomic_store_explicit(&r->tail, t + 1, memory_order_release);
	}
}

/* ---- the writer: metrics ---------------------------------------------------------- */

struct prom {
	FILE *fp;
	const char *iface;
};

static void prom_head(struct prom *p, const char *name, const char *type, const char *help)
{
	fprintf(p->fp, "# HELP %s %s\n# TYPE %s %s\n", name, help, name, type);
}

static void prom_val(struct prom *p, const char *name, const char *labels, double v)
{
	fprintf(p->fp, "%s{iface=\"%s\"%s%s} %.10g\n", name, p->iface, labels[0] ? "," : "", labels,
		v);
}

static void prom_one(struct prom *p, const char *name, const char *type, const char *help, double v)
{
	prom_head(p, name, type, help);
	prom_val(p, name, "", v);
}

static void prom_pair(struct prom *p, const char *name, const char *help, const char *label,
		      const double v[2])
{
	char l[32];
	prom_head(p, name, "gauge", help);
	for (int i = 0; i < 2; i++) {
		snprintf(l, sizeof(l), "%s=\"%d\"", label, i + 1);
		prom_val(p, name, l, v[i]);
	}
}

static void prom_state(struct prom *p, const struct rec_metrics *m)
{
	const struct rec_tick *k = &m->now;
	char l[96];
	prom_one(p, "vibrod_mode", "gauge",
		 "Mode as in STATUS_MODE (0 IDLE, 1 AIR_CUSHION, 2 AUTOVIBRATION, 3 PULSATING, "
		 "4 AIR_CUSHION_HIGH, 5 RAMPING, 6 FAULT, 7 STOPPING).",
		 k->mode);
	prom_one(p, "vibrod_law", "gauge",
		 "Law of autovibration as in STATUS_MODE (0 default, 1 harmonic, 2 non-harmonic).",
		 k->law);
	prom_one(p, "vibrod_regime", "gauge",
		 "Regime the observer classifies, as in STATUS_MODE (0 unknown).", k->regime);
	prom_head(p, "vibrod_mode_info", "gauge", "Mode, law and regime by name; always 1.");
	snprintf(l, sizeof(l), "mode=\"%s\",law=\"%s\",regime=\"%s\"", proto_mode_name(k->mode),
		 proto_law_name(k->law), proto_regime_name(k->regime));
	prom_val(p, "vibrod_mode_info", l, 1);
	prom_one(p, "vibrod_faults", "gauge", "Latched fault bits as in STATUS_MODE.", k->faults);
	prom_head(p, "vibrod_fault", "gauge", "1 while this fault is latched.");
	for (unsigned b = 0; b < PROTO_FAULT_NBITS; b++) {
		const char *n = proto_fault_name(b);
		if (!n)
			continue;
		snprintf(l, sizeof(l), "fault=\"%s\"", n);
		prom_val(p, "vibrod_fault", l, (k->faults >> b) & 1u);
	}
	prom_pair(p, "vibrod_chamber_pressure_pascals",
		  "Estimated chamber pressure P_k at the last tick, gauge (STATUS_PRESSURE).",
		  "chamber", k->pk_pa);
	prom_pair(p, "vibrod_supply_setpoint_pascals", "Supply set point commanded, gauge.",
		  "regulator", k->sp_pa);
	prom_pair(p, "vibrod_supply_actual_pascals", "Supply pressure the regulator reports.",
		  "regulator", k->actual_pa);
	prom_pair(p, "vibrod_frequency_hertz", "Fundamental frequency per element (STATUS_MOTION).",
		  "element", k->f_hz);
	prom_pair(p, "vibrod_amplitude_meters", "Amplitude per element (STATUS_MOTION).", "element",
		  k->a_m);
	prom_one(p, "vibrod_hold_output_pascals", "gauge",
		 "Offset the hold loop adds to both supplies.", k->hold_pa);
}

static void prom_frames(struct prom *p, const struct rec_metrics *m)
{
	char l[96];
	prom_head(p, "vibrod_frames_received_total", "counter", "Frames received, by frame.");
	for (unsigned i = 0; i <= PROTO_F_COUNT; i++) {
		if (i < PROTO_F_COUNT && proto_frames[i].sender == PROTO_NODE_DAEMON)
			continue;
		snprintf(l, sizeof(l), "frame=\"%s\"",
			 i < PROTO_F_COUNT ? proto_frames[i].name : "unknown");
		prom_val(p, "vibrod_frames_received_total", l, (double)m->rx_by[i]);
	}
	prom_head(p, "vibrod_frames_sent_total", "counter", "Frames sent, by frame.");
	for (unsigned i = 0; i < PROTO_F_COUNT; i++) {
		if (proto_frames[i].sender != PROTO_NODE_DAEMON)
			continue;
		snprintf(l, sizeof(l), "frame=\"%s\"", proto_frames[i].name);
		prom_val(p, "vibrod_frames_sent_total", l, (double)m->tx_by[i]);
	}
	prom_head(p, "vibrod_frames_dropped_total", "counter",
		  "Frames lost or refused, by kind: kernel_rx (receive queue full), tx_error "
		  "(send failed), malformed (failed to decode), foreign (not for us).");
	const struct {
		const char *k;
		uint64_t v;
	} d[] = { { "kernel_rx", m->rx_kernel_drops },
		  { "tx_error", m->tx_errors },
		  { "malformed", m->rx_bad },
		  { "foreign", m->rx_foreign } };
	for (unsigned i = 0; i < sizeof(d) / sizeof(d[0]); i++) {
		snprintf(l, sizeof(l), "kind=\"%s\"", d[i].k);
		prom_val(p, "vibrod_frames_dropped_total", l, (double)d[i].v);
	}
}

static void prom_loop(struct prom *p, const struct rec_metrics *m, unsigned long disk)
{
	char l[64];
	prom_head(p, "vibrod_record_dropped_total", "counter",
		  "Recorder entries lost: ring (the writer fell behind), disk (write failed).");
	prom_val(p, "vibrod_record_dropped_total", "where=\"ring\"", (double)m->ring_drops);
	prom_val(p, "vibrod_record_dropped_total", "where=\"disk\"", (double)disk);
	prom_one(p, "vibrod_tick_overruns_total", "counter",
		 "Control tick periods skipped because the loop was late.", (double)m->overruns);
	prom_head(p, "vibrod_tick_lateness_seconds", "histogram",
		  "How late each control tick ran after its timer was due.");
	uint64_t cum = 0;
	for (unsigned b = 0; b < RECORD_LATE_BUCKETS; b++) {
		cum += m->late_count[b];
		snprintf(l, sizeof(l), "le=\"%g\"", record_late_le[b]);
		prom_val(p, "vibrod_tick_lateness_seconds_bucket", l, (double)cum);
	}
	cum += m->late_count[RECORD_LATE_BUCKETS];
	prom_val(p, "vibrod_tick_lateness_seconds_bucket", "le=\"+Inf\"", (double)cum);
	prom_val(p, "vibrod_tick_lateness_seconds_sum", "", m->late_sum);
	prom_val(p, "vibrod_tick_lateness_seconds_count", "", (double)cum);
}

static void prom_observer(struct prom *p, const struct rec_metrics *m)
{
	prom_one(p, "vibrod_observer_innovation_nis", "gauge",
		 "Observer's windowed mean normalised innovation squared (about 1 when the model "
		 "fits).",
		 m->nis);
	prom_one(p, "vibrod_observer_faults", "gauge", "Observer fault bits (OBS_FAULT_*).",
		 m->obs_faults);
	prom_one(p, "vibrod_observer_reinits_total", "counter",
		 "Observer re-initialisations after a divergence.", m->obs_reinits);
	prom_one(p, "vibrod_observer_samples_total", "counter", "ADC sample instants processed.",
		 (double)m->obs_samples);
	prom_one(p, "vibrod_observer_gated_total", "counter",
		 "Measurements the innovation gate rejected.", (double)m->obs_gated);
	prom_one(p, "vibrod_adc_loss_ratio", "gauge",
		 "Fraction of the ADC samples lost over the last second.", m->adc_loss);
	prom_one(p, "vibrod_adc_sequence_gaps_total", "counter", "ADC frame counter gaps.",
		 (double)m->adc_seq_gaps);
	/* The ADC clock servo (issue 14): offset, drift and residual go here
	 * as vibrod_adc_clock_offset_seconds, vibrod_adc_clock_drift_ratio and
	 * vibrod_adc_clock_residual_seconds once struct est carries them. */
}

static void write_metrics(struct recorder *r, const struct rec_metrics *m)
{
	char path[300], tmp[300];
	snprintf(path, sizeof(path), "%s/vibrod_%s.prom", r->cfg.metrics_dir, r->cfg.iface);
	/* node_exporter reads *.prom only: the half-written file is invisible. */
	snprintf(tmp, sizeof(tmp), "%s/.vibrod_%s.prom.tmp", r->cfg.metrics_dir, r->cfg.iface);
	FILE *fp = fopen(tmp, "we");
	if (!fp) {
		if (!r->metrics_err)
			log_msg(LOG_ERR,
				"metrics: cannot write %s: %s; no metrics until it can (under "
				"vibrod@.service the sandbox allows textfile_dir = "
				"/run/vibrod/%s with the drop-in metrics.conf.example, "
				"docs/vibrod.md \"Metrics\")",
				tmp, strerror(errno), r->cfg.iface);
		r->metrics_err = true;
		return;
	}
	if (r->metrics_err)
		log_msg(LOG_NOTICE, "metrics: writing %s again", path);
	r->metrics_err = false;
	/* Readable by node_exporter's user whatever the umask (the unit's is
	 * 0077): the metrics are no secret. */
	fchmod(fileno(fp), 0644);
	struct prom p = { fp, r->cfg.iface };
	prom_state(&p, m);
	prom_frames(&p, m);
	prom_loop(&p, m, record_disk_drops(r));
	prom_observer(&p, m);
	prom_one(&p, "vibrod_last_update_seconds", "gauge",
		 "Unix time of this snapshot (stale when it stops moving).", m->t_unix);
	if (fclose(fp) != 0 || rename(tmp, path) != 0)
		unlink(tmp);
}

static void drain_metrics(struct recorder *r)
{
	size_t t = atomic_load_explicit(&r->mtail, memory_order_relaxed);
	size_t h = atomic_load_explicit(&r->mhead, memory_order_acquire);
	if (t == h)
		return;
	/* Only the newest snapshot matters. */
	write_metrics(r, &r->mslot[(h - 1) % METRICS_SLOTS]);
	atomic_store_explicit(&r->mtail, h, memory_order_release);
}

/* ---- the writer thread ------------------------------------------------------------- */

static void *writer_main(void *arg)
{
	struct recorder *r = arg;
	double next_write = 0, next_sync = 0;
	const struct timespec nap = { 0, 20 * 1000000L };
	for (;;) {
		bool stop = atomic_load(&r->stop);
		bool flush = atomic_exchange(&r->flush_req, false);
		drain(r);
		held_write(r, stop || flush);
		drain_metrics(r);
		if (!r->cfg.enabled) {
			if (stop)
				break;
			nanosleep(&nap, NULL);
			continue;
		}
		double t = clock_mono_s();
		if (stop || flush || t >= next_write) {
			file_write_out(r, &r->log);
			file_write_out(r, &r->csv);
			next_write = t + RECORD_WRITE_S;
		}
		if (stop || flush || t >= next_sync) {
			if (r->log.fd >= 0)
				fdatasync(r->log.fd);
			if (r->csv.fd >= 0)
				fdatasync(r->csv.fd);
			next_sync = t + RECORD_SYNC_S;
		}
		if (stop)
			break;
		maybe_rotate(r, t);
		nanosleep(&nap, NULL);
	}
	return NULL;
}

int record_open(struct recorder **out, const struct record_cfg *cfg)
{
	*out = NULL;
	struct recorder *r = calloc(1, sizeof(*r));
	if (!r)
		return -ENOMEM;
	r->cfg = *cfg;
	r->ring = calloc(RECORD_RING_LEN, sizeof(*r->ring));
	r->mslot = calloc(METRICS_SLOTS, sizeof(*r->mslot));
	r->names = calloc(PRUNE_MAX, sizeof(*r->names));
	r->held = calloc(HOLD_LEN, sizeof(*r->held));
	r->log.fd = r->csv.fd = -1;
	if (!r->ring || !r->mslot || !r->names || !r->held) {
		record_close(r);
		return -ENOMEM;
	}
	if (cfg->enabled) {
		struct stat st;
		if (stat(cfg->dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
			int e = errno ? errno : ENOTDIR;
			log_msg(LOG_ERR,
				"[record] dir %s: %s; create it, or set [record] dir or "
				"--record-dir",
				cfg->dir, strerror(e));
			record_close(r);
			return -e;
		}
		files_open(r);
		prune(r);
	}
	/* A small stack: with [realtime] mlock every page of it is locked. */
	pthread_attr_t at;
	pthread_attr_init(&at);
	pthread_attr_setstacksize(&at, 256 * 1024);
	int rc = pthread_create(&r->thread, &at, writer_main, r);
	pthread_attr_destroy(&at);
	if (rc != 0) {
		record_close(r);
		return -rc;
	}
	r->started = true;
	*out = r;
	return 0;
}

int record_start(struct recorder **out, const struct vibro_config *c, const char *dir_override)
{
	struct record_cfg rc = { .enabled = c->record.enabled || dir_override,
				 .rotate_bytes = (uint64_t)c->record.rotate_mb << 20,
				 .rotate_s = c->record.rotate_s,
				 .max_total_bytes = (uint64_t)c->record.max_total_mb << 20,
				 .proto = c->core.proto };
	*out = NULL;
	if (!rc.enabled && !c->metrics.textfile_dir[0])
		return 0;
	const char *dir = dir_override ? dir_override : c->record.dir;
	char env_dir[sizeof(rc.dir)];
	if (rc.enabled && !dir[0] && !(dir = record_default_dir(env_dir, sizeof(env_dir)))) {
		log_msg(LOG_ERR, "[record] enabled but no directory: set [record] dir, use "
				 "--record-dir, or run under the unit (LogsDirectory=)");
		return -EINVAL;
	}
	snprintf(rc.dir, sizeof(rc.dir), "%s", dir);
	snprintf(rc.metrics_dir, sizeof(rc.metrics_dir), "%s", c->metrics.textfile_dir);
	snprintf(rc.iface, sizeof(rc.iface), "%s", c->can.interface);
	return record_open(out, &rc);
}

bool record_ticks(const struct recorder *r)
{
	return r && r->cfg.enabled;
}

void record_close(struct recorder *r)
{
	if (!r)
		return;
	if (r->started) {
		atomic_store(&r->stop, true);
		pthread_join(r->thread, NULL);
	}
	file_close(r, &r->log);
	file_close(r, &r->csv);
	/* The recording's completeness at a glance (t_record_frames reads it). */
	if (r->started && r->cfg.enabled)
		log_msg(LOG_INFO,
			"recording in %s closed: %lu frames and %lu ticks taken, %lu entries "
			"dropped (ring full), %lu records dropped (disk)",
			r->cfg.dir, r->n_frames, r->n_ticks, record_ring_drops(r),
			record_disk_drops(r));
	free(r->held);
	free(r->names);
	free(r->mslot);
	free(r->ring);
	free(r);
}
