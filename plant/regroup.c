/* regroup.c — `vibro-plant regroup`: a candump log's receive times regrouped
 * as an adapter would hand the frames over (plant/deliver.h), so that
 * any recorded log can be replayed (`vibrod --replay`) as if it had come in
 * bursts or with jitter.  Frame order and content are kept; only the time
 * stamps move, relative to the log's first frame (a burst grid starts
 * there). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "protocol/proto.h"
#include "plant/deliver.h"
#include "plant/plant.h"

static int regroup_usage(FILE *out, int rc)
{
	fprintf(out,
		"usage: vibro-plant regroup --deliver burst=MS|jitter=MS [--deliver ...]\n"
		"                           [--seed N] [IN.log]\n"
		"  Writes the candump log IN.log (default: standard input) to standard output\n"
		"  with each frame's time stamp moved to when an adapter delivering in bursts\n"
		"  of MS (on a grid from the first frame), or with up to MS of random delay,\n"
		"  would have handed it over; order and data are kept.  Lines that are not\n"
		"  timestamped frames are copied unchanged.\n");
	return rc;
}

static int regroup_line(struct plant_deliver *d, const char *line, FILE *out, double *t0,
			unsigned long *moved)
{
	struct proto_candump rec;
	const char *why;
	char buf[320];
	if (proto_candump_parse(line, &rec, &why) != PROTO_OK || !rec.has_time) {
		fprintf(out, "%s\n", line);
		return 0;
	}
	double t = (double)rec.sec + 1e-6 * (double)rec.usec;
	if (isnan(*t0))
		*t0 = t;
	/* Whole microseconds from the first frame: the grid and the output do
	 * not depend on the epoch's rounding. */
	double rx = plant_deliver_rx(d, t - *t0);
	int64_t us = (int64_t)llround(*t0 * 1e6) + (int64_t)llround(rx * 1e6);
	rec.sec = us / 1000000;
	rec.usec = (int32_t)(us % 1000000);
	if (proto_candump_format(&rec, buf, sizeof(buf)) < 0)
		return -EINVAL;
	fprintf(out, "%s\n", buf);
	(*moved)++;
	return 0;
}

int plant_regroup_main(int argc, char **argv)
{
	struct plant_deliver_cfg cfg = { 0 };
	struct plant_deliver d;
	const char *in_path = NULL, *why;
	double seed = 1;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (!strcmp(a, "--help"))
			return regroup_usage(stdout, 0);
		if (!strcmp(a, "--deliver") && v) {
			if (plant_deliver_parse(v, &cfg, &why) != 0) {
				fprintf(stderr, "vibro-plant regroup: --deliver %s: %s\n", v, why);
				return 2;
			}
			i++;
		} else if (!strcmp(a, "--seed") && v) {
			char *end;
			seed = strtod(v, &end);
			if (*end || !(seed >= 1 && seed <= 1e15)) {
				fprintf(stderr,
					"vibro-plant regroup: --seed %s: allowed 1 .. 1e15\n", v);
				return 2;
			}
			i++;
		} else if (a[0] != '-' && !in_path) {
			in_path = a;
		} else {
			fprintf(stderr,
				"vibro-plant regroup: '%s': unknown option or missing value; "
				"see vibro-plant regroup --help\n",
				a);
			return 2;
		}
	}
	FILE *in = in_path ? fopen(in_path, "re") : stdin;
	if (!in) {
		fprintf(stderr, "vibro-plant regroup: %s: %s\n", in_path, strerror(errno));
		return 1;
	}
	plant_deliver_init(&d, &cfg, (uint64_t)seed);
	char line[512];
	double t0 = NAN;
	unsigned long n = 0, moved = 0;
	int rc = 0;
	while (rc == 0 && fgets(line, sizeof(line), in)) {
		n++;
		line[strcspn(line, "\r\n")] = '\0';
		if (regroup_line(&d, line, stdout, &t0, &moved) != 0) {
			fprintf(stderr,
				"vibro-plant regroup: %s:%lu: cannot write the frame back\n",
				in_path ? in_path : "-", n);
			rc = 1;
		}
	}
	if (in != stdin)
		fclose(in);
	char name[64];
	plant_deliver_name(&cfg, name, sizeof(name));
	fprintf(stderr, "vibro-plant regroup: %lu frames of %lu lines regrouped (%s)\n", moved, n,
		name);
	return rc;
}
