/* test_record.c — the recorder (daemon/record.c) without a bus: frames and
 * ticks pushed as the loop pushes them, then the files read back. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include "tests/unit/support.h"
#include "daemon/clock.h"
#include "daemon/record.h"

static struct core core;

static void make_dir(char *dir, size_t len)
{
	snprintf(dir, len, "/tmp/test_record.XXXXXX");
	assert_non_null(mkdtemp(dir));
}

static void cfg_for(struct record_cfg *rc, const char *dir)
{
	memset(rc, 0, sizeof(*rc));
	rc->enabled = true;
	snprintf(rc->dir, sizeof(rc->dir), "%s", dir);
	snprintf(rc->iface, sizeof(rc->iface), "vcan9");
	rc->rotate_bytes = 64u << 20;
	rc->rotate_s = 3600;
	rc->max_total_bytes = 1u << 30;
	proto_config_default(&rc->proto);
}

/* Lines of every file of dir ending in ext; *files: how many such files. */
static unsigned long count_lines(const char *dir, const char *ext, unsigned *files,
				 unsigned long *bytes)
{
	DIR *d = opendir(dir);
	struct dirent *de;
	unsigned long n = 0;
	char path[512], line[512];
	*files = 0;
	*bytes = 0;
	while ((de = readdir(d))) {
		size_t l = strlen(de->d_name);
		if (l < 4 || strcmp(de->d_name + l - 4, ext))
			continue;
		(*files)++;
		snprintf(path, sizeof(path), "%s/%s", dir, de->d_name);
		FILE *fp = fopen(path, "r");
		while (fgets(line, sizeof(line), fp)) {
			struct proto_candump rec;
			const char *why;
			/* every log line parses back as a timestamped candump line */
			if (!strcmp(ext, ".log") &&
			    (proto_candump_parse(line, &rec, &why) != PROTO_OK || !rec.has_time))
				fail_msg("%s: not a candump line: %s", path, line);
			n++;
		}
		*bytes += (unsigned long)ftell(fp);
		fclose(fp);
	}
	closedir(d);
	return n;
}

static void clean(const char *dir)
{
	char cmd[600];
	snprintf(cmd, sizeof(cmd), "rm -rf '%s'", dir);
	assert_int_equal(system(cmd), 0);
}

static void frame(struct canfd_frame *f, unsigned i)
{
	memset(f, 0, sizeof(*f));
	f->can_id = 0x1A0;
	f->len = 8;
	memcpy(f->data, &i, sizeof(i));
}

/* Pushed faster than the writer drains (it naps 20 ms): the ring fills,
 * and every entry is either on disk or counted as a drop, never both. */
static void test_every_entry_written_or_counted(void **state)
{
	(void)state;
	char dir[64];
	struct record_cfg rc;
	struct recorder *r;
	make_dir(dir, sizeof(dir));
	cfg_for(&rc, dir);
	assert_int_equal(record_open(&r, &rc), 0);
	struct canfd_frame f;
	const unsigned n = 3 * RECORD_RING_LEN;
	for (unsigned i = 0; i < n; i++) {
		frame(&f, i);
		record_frame(r, &f, false, i % 2, NULL);
	}
	/* Room again (the writer drained the ring; bounded, not a fixed
	 * sleep: a loaded machine may take a while): the ticks get in. */
	for (int w = 0; w < 2000 && record_ring_used(r) > 0; w++)
		usleep(5000);
	assert_int_equal(record_ring_used(r), 0);
	for (unsigned i = 0; i < 500; i++)
		record_tick(r, &core, 1.0 + i * 1e-3, 1e-5, 1.7e9);
	unsigned long drops = record_ring_drops(r);
	record_close(r);
	unsigned files;
	unsigned long bytes;
	unsigned long lines = count_lines(dir, ".log", &files, &bytes);
	unsigned long rows = count_lines(dir, ".csv", &files, &bytes);
	print_message("pushed %u frames + 500 ticks: %lu frames, %lu rows written, %lu dropped\n",
		      n, lines, rows - 1, drops);
	assert_true(drops > 0);
	assert_true(rows - 1 > 0);
	assert_int_equal(lines + (rows - 1) + drops, n + 500);
	clean(dir);
}

/* Rotation by size, and the oldest deleted beyond the total. */
static void test_rotation_and_total(void **state)
{
	(void)state;
	char dir[64];
	struct record_cfg rc;
	struct recorder *r;
	make_dir(dir, sizeof(dir));
	cfg_for(&rc, dir);
	rc.rotate_bytes = 20000;
	rc.max_total_bytes = 100000;
	assert_int_equal(record_open(&r, &rc), 0);
	struct canfd_frame f;
	for (unsigned i = 0; i < 12000; i++) {
		frame(&f, i);
		record_frame(r, &f, false, false, NULL);
		if (i % 200 == 0) {
			/* a tick, as the loop's: the frames before it may go out */
			double t = clock_s(CLOCK_MONOTONIC);
			record_tick(r, &core, t, 0, clock_s(CLOCK_REALTIME) - t);
			usleep(30000); /* let the writer drain and rotate */
		}
	}
	record_close(r);
	unsigned files;
	unsigned long bytes;
	count_lines(dir, ".log", &files, &bytes);
	print_message("%u logs, %lu bytes of logs\n", files, bytes);
	assert_true(files >= 2);
	unsigned cfiles;
	unsigned long cbytes;
	count_lines(dir, ".csv", &cfiles, &cbytes);
	/* ~12000 lines of ~40 bytes were written: most had to go */
	assert_true(bytes + cbytes <= rc.max_total_bytes + 2 * rc.rotate_bytes);
	clean(dir);
}

/* The metrics textfile: renamed into place (no temporary left), HELP and
 * TYPE before every family, every sample labelled, values as counted. */
static void test_metrics_textfile(void **state)
{
	(void)state;
	char dir[64], path[128], line[512], fam[128] = "";
	struct record_cfg rc;
	struct recorder *r;
	make_dir(dir, sizeof(dir));
	cfg_for(&rc, dir);
	rc.enabled = false;
	snprintf(rc.metrics_dir, sizeof(rc.metrics_dir), "%s", dir);
	assert_int_equal(record_open(&r, &rc), 0);
	struct canfd_frame f;
	for (unsigned i = 0; i < 123; i++) {
		frame(&f, i);
		record_frame(r, &f, false, false, NULL);
	}
	for (unsigned i = 0; i < 10; i++)
		record_tick(r, &core, i * 1e-3, i < 7 ? 1e-5 : 3e-3, 1.7e9);
	struct record_shell sh = { .overruns = 5 };
	record_second(r, &core, &sh);
	usleep(200000);
	record_close(r);
	snprintf(path, sizeof(path), "%s/vibrod_vcan9.prom", dir);
	FILE *fp = fopen(path, "r");
	assert_non_null(fp);
	bool help = false, type = false, adc = false, late = false, over = false;
	unsigned samples = 0;
	while (fgets(line, sizeof(line), fp)) {
		char name[128];
		if (sscanf(line, "# HELP %127s", name) == 1) {
			help = true;
			type = false;
			snprintf(fam, sizeof(fam), "%s", name);
			continue;
		}
		if (sscanf(line, "# TYPE %127s", name) == 1) {
			assert_string_equal(name, fam);
			type = true;
			continue;
		}
		/* a sample of the family just declared, prefixed and labelled */
		assert_true(help && type);
		assert_int_equal(strncmp(line, fam, strlen(fam)), 0);
		assert_non_null(strstr(line, "{iface=\"vcan9\""));
		samples++;
		adc |= strstr(line, "frame=\"ADC_SAMPLES\"} 123\n") != NULL;
		late |= strstr(line, "_bucket{iface=\"vcan9\",le=\"0.001\"} 7\n") != NULL;
		over |= !strcmp(line, "vibrod_tick_overruns_total{iface=\"vcan9\"} 5\n");
	}
	fclose(fp);
	print_message("%u samples\n", samples);
	assert_true(samples > 50 && adc && late && over);
	snprintf(path, sizeof(path), "%s/.vibrod_vcan9.prom.tmp", dir);
	assert_int_equal(access(path, F_OK), -1);
	clean(dir);
}

static void test_default_dir_from_systemd(void **state)
{
	(void)state;
	char buf[64];
	unsetenv("LOGS_DIRECTORY");
	unsetenv("STATE_DIRECTORY");
	assert_null(record_default_dir(buf, sizeof(buf)));
	setenv("STATE_DIRECTORY", "/var/lib/vibrod:/var/lib/other", 1);
	assert_string_equal(record_default_dir(buf, sizeof(buf)), "/var/lib/vibrod");
	setenv("LOGS_DIRECTORY", "/var/log/vibrod", 1);
	assert_string_equal(record_default_dir(buf, sizeof(buf)), "/var/log/vibrod");
}

/* The lines of the frame logs in dir, failing the test on one stamped
 * before the line above it. */
static unsigned log_lines_in_order(const char *dir)
{
	char path[600], line[256];
	DIR *d = opendir(dir);
	struct dirent *de;
	unsigned lines = 0;
	assert_non_null(d);
	while ((de = readdir(d))) {
		size_t l = strlen(de->d_name);
		if (l < 4 || strcmp(de->d_name + l - 4, ".log"))
			continue;
		snprintf(path, sizeof(path), "%s/%s", dir, de->d_name);
		FILE *fp = fopen(path, "r");
		assert_non_null(fp);
		double last = 0;
		while (fgets(line, sizeof(line), fp)) {
			double t = atof(line + 1);
			if (t < last)
				fail_msg("%s: %.6f after %.6f: not in time order", path, t, last);
			last = t;
			lines++;
		}
		fclose(fp);
	}
	closedir(d);
	return lines;
}

/* The loop behind its queue (a stall): it records received frames with
 * their old kernel stamps after frames it sent since, and ticks with
 * rx_behind.  The log still comes out in time order, every frame once. */
static void test_frames_written_in_time_order(void **state)
{
	(void)state;
	char dir[64];
	struct record_cfg rc;
	struct recorder *r;
	make_dir(dir, sizeof(dir));
	cfg_for(&rc, dir);
	assert_int_equal(record_open(&r, &rc), 0);
	struct canfd_frame f;
	double t0 = clock_s(CLOCK_REALTIME);
	unsigned n = 0;
	core_rx_behind(&core, true);
	/* 0.3 s: longer than the margin for the kernel's queueing, shorter
	 * than the longest hold (record.c HOLD_*). */
	for (unsigned i = 0; i < 10; i++) {
		frame(&f, n++);
		record_frame(r, &f, false, true, NULL);
		for (unsigned j = 0; j < 5; j++) {
			double ts = t0 - 0.2 + i * 0.01 + j * 0.001;
			struct timespec k = { (time_t)ts, (long)((ts - floor(ts)) * 1e9) };
			frame(&f, n++);
			record_frame(r, &f, false, false, &k);
		}
		double t = clock_s(CLOCK_MONOTONIC);
		record_tick(r, &core, t, 0, clock_s(CLOCK_REALTIME) - t);
		usleep(30000); /* the writer drains meanwhile */
	}
	core_rx_behind(&core, false);
	for (unsigned i = 0; i < 3; i++) {
		frame(&f, n++);
		record_frame(r, &f, false, false, NULL);
		double t = clock_s(CLOCK_MONOTONIC);
		record_tick(r, &core, t, 0, clock_s(CLOCK_REALTIME) - t);
		usleep(30000);
	}
	record_close(r);
	assert_int_equal(log_lines_in_order(dir), n);
	clean(dir);
}

/* A loop that stalls (no ticks for 0.7 s, longer than the hold's 0.5 s)
 * and then reads a frame stamped before one it sent: still in order, the
 * hold's age is the loop's clock, not the writer's. */
static void test_stalled_loop_keeps_order(void **state)
{
	(void)state;
	char dir[64];
	struct record_cfg rc;
	struct recorder *r;
	make_dir(dir, sizeof(dir));
	cfg_for(&rc, dir);
	assert_int_equal(record_open(&r, &rc), 0);
	struct canfd_frame f;
	core_rx_behind(&core, true);
	double t = clock_s(CLOCK_MONOTONIC), off = clock_s(CLOCK_REALTIME) - t;
	frame(&f, 1);
	record_frame(r, &f, false, true, NULL);
	record_tick(r, &core, t, 0, off);
	usleep(700000);
	double ts = t + off - 0.1;
	struct timespec k = { (time_t)ts, (long)((ts - floor(ts)) * 1e9) };
	frame(&f, 2);
	record_frame(r, &f, false, false, &k);
	core_rx_behind(&core, false);
	t = clock_s(CLOCK_MONOTONIC);
	record_tick(r, &core, t, 0, off);
	record_close(r);
	assert_int_equal(log_lines_in_order(dir), 2);
	clean(dir);
}

/* The pressures a status frame sent at a tick carries, decoded; false
 * when the tick sent none. */
static bool status_pk(const struct core_out *out, double pk[2])
{
	struct proto_event ev;
	for (unsigned i = 0; i < out->n_frames; i++)
		if (proto_decode(&core.cfg.proto, &out->frame[i], out->fd[i], &ev) >= 0 &&
		    ev.frame == PROTO_F_STATUS_PRESSURE) {
			pk[0] = ev.u.status_pressure.pk1_pa;
			pk[1] = ev.u.status_pressure.pk2_pa;
			return true;
		}
	return false;
}

/* Column 11 and 12 of a tick row (pk1_pa, pk2_pa, absolute), gauge. */
static int row_pk(const char *line, double pk[2])
{
	const char *c = line;
	for (int k = 0; k < 10 && c; k++)
		c = strchr(c, ',') ? strchr(c, ',') + 1 : NULL;
	char *end;
	if (!c || !isfinite(pk[0] = strtod(c, &end) - 1e5) || *end != ',' ||
	    !isfinite(pk[1] = strtod(end + 1, NULL) - 1e5))
		return -1;
	return 0;
}

/* The tick row's estimate is the one the core carried to that tick, the
 * one its status frames send (est_pk at the tick's instant), carried past
 * the newest sample; reading it leaves the core's observer as it was. */
static void test_tick_row_carries_the_estimate(void **state)
{
	(void)state;
	enum { N = 300 };
	static struct est before, copy;
	static double want[N][2];
	struct est *e = &core.est;
	est_supply(e, 0, 0.75e5);
	est_supply(e, 1, 1.15e5);
	double t = 0;
	for (unsigned k = 0; k < 400; k++) {
		struct proto_adc a = { .seq = (uint8_t)k, .n = 3 };
		for (unsigned i = 0; i < 3; i++)
			a.chan[i] = (uint8_t)((3 * k + i) % 2);
		t = (double)(3 * k + 2) / 2.0 / 2000.0;
		est_adc(e, &a, t);
	}
	/* A supply step after the newest sample: the carried estimate moves. */
	est_supply(e, 0, 2.0e5);
	double newest[2];
	assert_true(est_pk_carried(e, newest));
	char dir[64], path[600], line[512];
	struct record_cfg rc;
	struct recorder *r;
	make_dir(dir, sizeof(dir));
	cfg_for(&rc, dir);
	assert_int_equal(record_open(&r, &rc), 0);
	core_estimate_every_tick(&core, true);
	unsigned sent = 0;
	for (unsigned i = 0; i < N; i++) {
		double tick = t + (i + 1) * 1e-3, pk[2];
		copy = *e;
		assert_true(est_pk(&copy, tick, want[i]));
		struct core_out out = { 0 };
		core_on_tick(&core, tick, &out);
		before = *e;
		record_tick(r, &core, tick, 0, 0);
		assert_memory_equal(e, &before, sizeof(*e));
		struct core_tick_view v;
		core_tick_view(&core, &v);
		assert_true(v.pk_valid && v.pk_t == tick);
		/* What went on the bus is the same estimate, to the frame's
		 * 100 Pa resolution. */
		if (status_pk(&out, pk)) {
			sent++;
			for (int k = 0; k < 2; k++)
				if (fabs(pk[k] - v.pk_pa[k]) > 50.0)
					fail_msg(
					    "tick +%u ms: status frame %.0f Pa, tick view %.1f Pa",
					    i + 1, pk[k], v.pk_pa[k]);
		}
	}
	core_estimate_every_tick(&core, false);
	record_close(r);
	assert_true(sent >= 2);
	DIR *d = opendir(dir);
	struct dirent *de;
	unsigned rows = 0;
	while ((de = readdir(d))) {
		size_t l = strlen(de->d_name);
		if (l < 4 || strcmp(de->d_name + l - 4, ".csv"))
			continue;
		snprintf(path, sizeof(path), "%s/%s", dir, de->d_name);
		FILE *fp = fopen(path, "r");
		assert_non_null(fgets(line, sizeof(line), fp)); /* header */
		while (fgets(line, sizeof(line), fp) && rows < N) {
			double pk[2] = { NAN, NAN };
			if (row_pk(line, pk) != 0)
				fail_msg("tick +%u ms: no estimate in the row: %s", rows + 1, line);
			if (fabs(pk[0] - want[rows][0]) > 1.0 || fabs(pk[1] - want[rows][1]) > 1.0)
				fail_msg("tick +%u ms: recorded %.1f/%.1f Pa, est_pk %.1f/%.1f",
					 rows + 1, pk[0], pk[1], want[rows][0], want[rows][1]);
			/* The last column flags an estimate carried past stale_s
			 * (25 ms) from the newest sample and held there. */
			const char *last = strrchr(line, ',');
			int stale = last ? atoi(last + 1) : -1;
			if ((rows + 1 <= 20 && stale != 0) || (rows + 1 >= 30 && stale != 1))
				fail_msg("tick +%u ms past the newest sample: stale column %d",
					 rows + 1, stale);
			rows++;
		}
		fclose(fp);
	}
	closedir(d);
	assert_int_equal(rows, N);
	print_message("P_k at the newest sample %.0f/%.0f Pa, carried 20 ms %.0f/%.0f Pa, "
		      "%u status frames\n",
		      newest[0], newest[1], want[19][0], want[19][1], sent);
	assert_true(fabs(want[19][0] - newest[0]) + fabs(want[19][1] - newest[1]) > 100.0);
	clean(dir);
}

int main(void)
{
	struct core_cfg cc;
	test_core_cfg(&cc);
	if (core_init(&core, &cc, 0.0) != 0)
		return 1;
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_every_entry_written_or_counted),
		cmocka_unit_test(test_rotation_and_total),
		cmocka_unit_test(test_metrics_textfile),
		cmocka_unit_test(test_default_dir_from_systemd),
		cmocka_unit_test(test_frames_written_in_time_order),
		cmocka_unit_test(test_stalled_loop_keeps_order),
		cmocka_unit_test(test_tick_row_carries_the_estimate),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
