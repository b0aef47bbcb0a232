/* test_record.c — the recorder (daemon/record.c) without a bus: frames and
 * ticks pushed as the loop pushes them, then the files read back. */
#include <dirent.h>
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "tests/unit/support.h"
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
		if (i % 200 == 0)
			usleep(30000); /* let the writer drain and rotate */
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
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
