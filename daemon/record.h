/* record.h — vibrod's recorder and metrics, off the real-time path.
 *
 * The loop hands every received and sent frame, every tick and, once a
 * second, a snapshot of its counters to record_*(); each call copies a
 * fixed-size entry into a single-producer single-consumer ring (C11
 * atomics, no lock, no allocation, no system call) and returns.  When the
 * ring is full the entry is dropped and counted: the loop never waits for
 * a disk.  One writer thread drains the ring into
 *   DIR/vibrod-IFACE-YYYYmmddTHHMMSS.mmmZ.log  candump -l format, every frame
 *   DIR/vibrod-IFACE-YYYYmmddTHHMMSS.mmmZ.csv  one decoded row per tick
 * (names: the files' start time, UTC), rotated by size and by time, the
 * oldest deleted beyond a total, and writes the metrics textfile
 * (node_exporter's textfile collector: tmp file + rename, same directory).
 *
 * Durability: the writer hands what it formatted to the kernel at least
 * every RECORD_WRITE_S, so a SIGKILL of vibrod loses at most that plus
 * what sat in the ring (well under a second); fdatasync(2) every
 * RECORD_SYNC_S bounds what a power loss takes.  A write error (a full
 * disk) drops what could not be written, counted, with one log line, and
 * writing resumes by itself once there is room again. */
#ifndef VIBRO_RECORD_H
#define VIBRO_RECORD_H

#include <stdbool.h>
#include <stdint.h>
#include <time.h>
#include <linux/can.h>

#include "config/config.h"
#include "daemon/core/core.h"
#include "protocol/proto.h"

#define RECORD_RING_LEN	    16384 /* entries: seconds of frames and ticks */
#define RECORD_WRITE_S	    0.2
#define RECORD_SYNC_S	    1.0
#define RECORD_LATE_BUCKETS 10

/* Upper bounds of the tick lateness histogram [s] (Prometheus le=). */
extern const double record_late_le[RECORD_LATE_BUCKETS];

struct record_cfg {
	bool enabled;		  /* frames and ticks to files in dir */
	char dir[192];		  /* recordings ("" with enabled: refused) */
	char metrics_dir[192];	  /* "": no metrics */
	char iface[16];		  /* label and file names */
	uint64_t rotate_bytes;	  /* per file */
	double rotate_s;	  /* per file */
	uint64_t max_total_bytes; /* all recordings of iface in dir */
	struct proto_config proto;
};

/* What the shell counts, carried into the metrics once a second. */
struct record_shell {
	unsigned long overruns, rx_kernel_drops, tx_errors;
};

struct recorder;

/* [record] and [metrics] of c (dir_override: vibrod --record-dir, which
 * turns recording on, or NULL) into a running recorder in *out, left NULL
 * when both are off.  Call it with the signals the loop handles blocked:
 * the writer thread inherits the mask.  0, -EINVAL when recording has no
 * directory, or record_open's error; the reason is logged. */
int record_start(struct recorder **out, const struct vibro_config *c, const char *dir_override);
/* Allocates everything, opens the first files, starts the writer thread.
 * 0, or a negative errno with the reason logged (directory, file). */
int record_open(struct recorder **out, const struct record_cfg *cfg);
/* A frame received (ts: its kernel receive time, CLOCK_REALTIME; NULL or
 * zero: now) or sent by us (sent = true, stamped now). */
void record_frame(struct recorder *r, const struct canfd_frame *f, bool fd, bool sent,
		  const struct timespec *ts);
/* One control tick at t_mono (CLOCK_MONOTONIC s), late_s after it was due;
 * rt_offset = CLOCK_REALTIME - CLOCK_MONOTONIC. */
void record_tick(struct recorder *r, const struct core *c, double t_mono, double late_s,
		 double rt_offset);
/* Once a second: the metrics snapshot. */
void record_second(struct recorder *r, const struct core *c, const struct record_shell *sh);
/* SIGHUP: write out and fdatasync everything received so far. */
void record_flush(struct recorder *r);
/* Drains the ring, syncs, closes, joins and frees.  NULL is fine. */
void record_close(struct recorder *r);
/* Tick rows are being recorded (each carries the core's tick estimate). */
bool record_ticks(const struct recorder *r);
/* Entries the ring had no room for, and records the disk refused. */
unsigned long record_ring_drops(const struct recorder *r);
unsigned long record_disk_drops(const struct recorder *r);
/* Entries in the ring the writer has not taken yet. */
size_t record_ring_used(const struct recorder *r);

/* The recording directory when [record] dir is empty: $LOGS_DIRECTORY,
 * else $STATE_DIRECTORY (the first entry of a ':' list), else NULL. */
const char *record_default_dir(char *buf, size_t len);

#endif
