/* analyse.c — vibro-plant analyse: what a recorded trace TRULY did.
 *
 * Reads a trace written by `vibro-plant run --trace` or `vibro-plant bus
 * --trace` and classifies the motion of both elements over a time window
 * with the same waveform measures `vibro-plant run` uses (observer/waveform.h:
 * amplitude, YIN fundamental, THD, AM depth, law).  The vcan tests judge the
 * regimes the daemon claims with it, so the verdict comes from the plant's
 * state, not from the daemon's own observer.
 *
 * wave_analyse() judges the LAST HALF of what it is given (its "sustained"
 * test compares the last two quarters), so for a window [T0, T1] it is given
 * the samples of [2 T0 - T1, T1]: the verdict is about [T0, T1], and the
 * first half only serves the fading test.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plant/plant.h"

#define AN_MAX_COLS 32
#define AN_LINE	    1024

struct an_opts {
	const char *path;
	double t0, t1;
	int unix_time; /* --unix: T0/T1 are Unix seconds (the bus trace's t_unix) */
	int json;
};

static int an_usage(FILE *out, int rc)
{
	fprintf(out,
		"usage: vibro-plant analyse TRACE.csv --from T0 --to T1 [--unix] [--json]\n"
		"  Law, amplitude, frequency, THD and AM depth of both elements over [T0, T1]\n"
		"  (plant seconds, column t_s; with --unix Unix seconds, column t_unix) of a\n"
		"  trace from vibro-plant run/bus --trace.  The window needs as much trace\n"
		"  before it as its own length (the fading test looks at both halves).\n");
	return rc;
}

static int an_num(const char *opt, const char *v, double *out)
{
	char *end;
	*out = v ? strtod(v, &end) : NAN;
	if (!v || *end || !isfinite(*out)) {
		fprintf(stderr, "vibro-plant analyse: %s needs a number of seconds\n", opt);
		return -EINVAL;
	}
	return 0;
}

static int an_parse(int argc, char **argv, struct an_opts *o)
{
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (strcmp(a, "--help") == 0)
			return 1;
		if (strcmp(a, "--unix") == 0)
			o->unix_time = 1;
		else if (strcmp(a, "--json") == 0)
			o->json = 1;
		else if (strcmp(a, "--from") == 0 || strcmp(a, "--to") == 0) {
			if (an_num(a, v, a[2] == 'f' ? &o->t0 : &o->t1) < 0)
				return -EINVAL;
			i++;
		} else if (a[0] != '-' && !o->path)
			o->path = a;
		else {
			fprintf(stderr, "vibro-plant analyse: unknown argument '%s'; see --help\n",
				a);
			return -EINVAL;
		}
	}
	if (!o->path || !(o->t1 > o->t0)) {
		fprintf(stderr, "vibro-plant analyse: give TRACE.csv and --from T0 --to T1 with "
				"T1 > T0; see --help\n");
		return -EINVAL;
	}
	return 0;
}

/* Index of each needed column in the header, or -1. */
static int an_header(char *line, const char *const names[], int idx[], int n)
{
	for (int k = 0; k < n; k++)
		idx[k] = -1;
	int col = 0;
	for (char *tok = strtok(line, ",\r\n"); tok; tok = strtok(NULL, ",\r\n"), col++)
		for (int k = 0; k < n; k++)
			if (strcmp(tok, names[k]) == 0)
				idx[k] = col;
	for (int k = 0; k < n; k++)
		if (idx[k] < 0)
			return -k - 1;
	return 0;
}

struct an_data {
	double *t, *x[2];
	size_t n, cap;
};

static int an_push(struct an_data *d, double t, double x1, double x2)
{
	if (d->n == d->cap) {
		size_t cap = d->cap ? 2 * d->cap : 8192;
		double **arr[3] = { &d->t, &d->x[0], &d->x[1] };
		for (int k = 0; k < 3; k++) {
			double *p = realloc(*arr[k], cap * sizeof(double));
			if (!p)
				return -ENOMEM;
			*arr[k] = p;
		}
		d->cap = cap;
	}
	d->t[d->n] = t;
	d->x[0][d->n] = x1;
	d->x[1][d->n] = x2;
	d->n++;
	return 0;
}

/* Reads the samples of [from, to] from the trace. */
static int an_read(const struct an_opts *o, double from, double to, struct an_data *d)
{
	FILE *f = fopen(o->path, "r");
	if (!f) {
		fprintf(stderr, "vibro-plant analyse: %s: %s\n", o->path, strerror(errno));
		return -errno;
	}
	char line[AN_LINE];
	const char *const names[3] = { o->unix_time ? "t_unix" : "t_s", "x1_m", "x2_m" };
	int idx[3], rc = 0;
	if (!fgets(line, sizeof(line), f) || an_header(line, names, idx, 3) < 0) {
		fprintf(stderr, "vibro-plant analyse: %s: the header lacks %s, x1_m or x2_m\n",
			o->path, names[0]);
		fclose(f);
		return -EINVAL;
	}
	while (rc == 0 && fgets(line, sizeof(line), f)) {
		double v[AN_MAX_COLS];
		int col = 0;
		for (char *p = line, *end; col < AN_MAX_COLS; col++, p = end + 1) {
			v[col] = strtod(p, &end);
			if (*end != ',')
				break;
		}
		if (col < idx[0] || col < idx[1] || col < idx[2])
			continue; /* a line cut short by a writer still running */
		double t = v[idx[0]];
		if (t >= from && t <= to)
			rc = an_push(d, t, v[idx[1]], v[idx[2]]);
	}
	fclose(f);
	return rc;
}

static void an_report(const struct an_opts *o, const struct wave_result w[2], double fs)
{
	for (int j = 0; j < 2; j++) {
		if (o->json)
			printf(
			    "%s\"chamber%d\": {\"A_m\": %.6g, \"f_hz\": %.6g, \"sustained\": %s, "
			    "\"law\": \"%s\", \"mean_m\": %.6g, \"thd\": %.4f, \"am\": %.4f}",
			    j ? ", " : "{", j + 1, w[j].a, w[j].f,
			    w[j].sustained ? "true" : "false", wave_law_name(w[j].law), w[j].mean,
			    w[j].thd, w[j].am);
		else
			printf(
			    "chamber%d: law %s, A = %.3f mm, f = %.2f Hz, mean lift %.3f mm, THD "
			    "%.3f, AM %.3f\n",
			    j + 1, wave_law_name(w[j].law), w[j].a * 1e3, w[j].f, w[j].mean * 1e3,
			    w[j].thd, w[j].am);
	}
	if (o->json)
		printf(", \"fs_hz\": %.1f}\n", fs);
}

int plant_analyse_main(int argc, char **argv)
{
	struct an_opts o = { 0 };
	int rc = an_parse(argc, argv, &o);
	if (rc)
		return rc > 0 ? an_usage(stdout, 0) : an_usage(stderr, 2);
	struct an_data d = { 0 };
	rc = an_read(&o, 2 * o.t0 - o.t1, o.t1, &d);
	if (rc == 0 && (d.n < 200 || d.t[0] > 2 * o.t0 - o.t1 + 0.05 * (o.t1 - o.t0))) {
		fprintf(stderr,
			"vibro-plant analyse: %s: %zu samples in [%.3f, %.3f]: the trace must "
			"cover the window and as much before it\n",
			o.path, d.n, 2 * o.t0 - o.t1, o.t1);
		rc = -EINVAL;
	}
	double *work = rc == 0 ? malloc(d.n * sizeof(double)) : NULL;
	if (rc == 0 && !work)
		rc = -ENOMEM;
	struct wave_result w[2];
	double fs = rc == 0 ? (double)(d.n - 1) / (d.t[d.n - 1] - d.t[0]) : 0;
	struct wave_limits lim = wave_limits_default();
	for (int j = 0; j < 2 && rc == 0; j++)
		rc = wave_analyse(d.x[j], d.n, fs, &lim, work, &w[j]);
	if (rc == 0)
		an_report(&o, w, fs);
	free(work);
	free(d.t);
	free(d.x[0]);
	free(d.x[1]);
	return rc == -EINVAL ? 2 : rc < 0 ? 1 : 0;
}
