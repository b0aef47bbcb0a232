/* map.c — vibro-plant map: regime at each point of a grid of supply
 * pressures, CSV plus a PNG heat map (gnuplot), on every core. */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "plant/plant.h"

struct map_job {
	struct plant_rig rig;
	double a1, b1, a2, b2, duration;
	int n1, n2;
	atomic_int next;
	struct wave_result (*res)[2]; /* [i2 * n1 + i1][chamber] */
	int *rc;
};

static double map_axis(double a, double b, int n, int i)
{
	return n == 1 ? a : a + (b - a) * i / (n - 1);
}

static void *map_worker(void *arg)
{
	struct map_job *j = arg;
	for (;;) {
		int k = atomic_fetch_add(&j->next, 1);
		if (k >= j->n1 * j->n2)
			return NULL;
		struct plant_rig r = j->rig;
		double u[MODEL_NU];
		r.p1 = map_axis(j->a1, j->b1, j->n1, k % j->n1);
		r.p2 = map_axis(j->a2, j->b2, j->n2, k / j->n1);
		plant_rig_supply(&r, u);
		j->rc[k] = plant_measure(&r.p, u, j->duration, INTEG_RK4, j->res[k]);
	}
}

static int map_write_csv(const struct map_job *j, const char *path)
{
	FILE *f = fopen(path, "w");
	if (!f) {
		fprintf(stderr, "vibro-plant map: %s: cannot create: %s\n", path, strerror(errno));
		return -errno;
	}
	fprintf(f, "p1,p2,law1,law2,code1,code2,A1_m,f1_hz,A2_m,f2_hz,mean1_m,mean2_m,thd2,am2\n");
	for (int k = 0; k < j->n1 * j->n2; k++) {
		const struct wave_result *w = j->res[k];
		fprintf(f, "%.6g,%.6g,%s,%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4f,%.4f\n",
			map_axis(j->a1, j->b1, j->n1, k % j->n1),
			map_axis(j->a2, j->b2, j->n2, k / j->n1),
			j->rc[k] ? "error" : wave_law_name(w[0].law),
			j->rc[k] ? "error" : wave_law_name(w[1].law), j->rc[k] ? -1 : (int)w[0].law,
			j->rc[k] ? -1 : (int)w[1].law, w[0].a, w[0].f, w[1].a, w[1].f, w[0].mean,
			w[1].mean, w[1].thd, w[1].am);
	}
	return fclose(f) == 0 ? 0 : -EIO;
}

/* The heat map shows element 2, the working body (paper, Section 4.3). */
static int map_write_png(const struct map_job *j, const char *csv, const char *png)
{
	FILE *g = popen("gnuplot", "w");
	if (!g) {
		fprintf(stderr, "vibro-plant map: cannot start gnuplot (Debian: gnuplot-nox)\n");
		return -ENOENT;
	}
	double d1 = j->n1 > 1 ? (j->b1 - j->a1) / (j->n1 - 1) : 0.1;
	double d2 = j->n2 > 1 ? (j->b2 - j->a2) / (j->n2 - 1) : 0.1;
	fprintf(
	    g, "set terminal pngcairo size 1000,700\nset rmargin at screen 0.80\nset output '%s'\n",
	    png);
	fprintf(g, "set datafile separator ','\nset xlabel 'P1/Pa'\nset ylabel 'P2/Pa'\n");
	fprintf(g, "set title 'vibro-plant map: law of element 2 (working body), %.2g s runs'\n",
		j->duration);
	fprintf(g, "set cbrange [-0.5:4.5]\nset palette maxcolors 5\n"
		   "set palette defined (0 '#bbbbbb', 1 '#4fa3e0', 2 '#3cb44b', 3 '#f58231', 4 "
		   "'#e6194b')\n"
		   "set cbtics ('idle' 0, 'air cushion' 1, 'harmonic' 2, 'non-harmonic' 3, "
		   "'pulsating' 4)\n");
	fprintf(g, "set xrange [%g:%g]\nset yrange [%g:%g]\n", j->a1 - d1 / 2, j->b1 + d1 / 2,
		j->a2 - d2 / 2, j->b2 + d2 / 2);
	fprintf(g, "plot '%s' every ::1 using 1:2:6 with image notitle\n", csv);
	int st = pclose(g);
	if (st != 0) {
		fprintf(stderr, "vibro-plant map: gnuplot failed writing %s (status %d)\n", png,
			st);
		return -EIO;
	}
	return 0;
}

static int map_usage(void)
{
	fprintf(stderr,
		"usage: vibro-plant map --p1 A:B:N --p2 A:B:N [--out DIR | --csv F --png F]\n"
		"                       [--duration S] [--rig NAME] [--set KEY=VALUE]... "
		"[--no-link]\n");
	return 2;
}

static int map_parse(int argc, char **argv, struct map_job *j, const char **csv, const char **png,
		     const char **dir)
{
	int have1 = 0, have2 = 0;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (strcmp(a, "--no-link") == 0) {
			j->rig.p.c3 = j->rig.p.k3 = 0.0;
			continue;
		}
		if (!v)
			return map_usage();
		i++;
		if (strcmp(a, "--p1") == 0 || strcmp(a, "--p2") == 0) {
			int one = a[3] == '1';
			if (plant_parse_grid(v, one ? &j->a1 : &j->a2, one ? &j->b1 : &j->b2,
					     one ? &j->n1 : &j->n2) < 0) {
				fprintf(stderr,
					"vibro-plant map: %s %s: expected A:B:N (ratios "
					"P/Pa, 1 <= N <= 1000)\n",
					a, v);
				return 2;
			}
			have1 |= one;
			have2 |= !one;
		} else if (strcmp(a, "--set") == 0) {
			if (plant_rig_set(&j->rig, v) < 0)
				return 2;
		} else if (strcmp(a, "--variant") == 0) {
			if (plant_rig_variant(&j->rig, v) < 0)
				return 2;
		} else if (strcmp(a, "--duration") == 0) {
			j->duration = atof(v);
			if (!(j->duration >= 0.05 && j->duration <= 60.0)) {
				fprintf(stderr,
					"vibro-plant map: --duration %s: allowed 0.05 .. 60 s\n",
					v);
				return 2;
			}
		} else if (strcmp(a, "--out") == 0)
			*dir = v;
		else if (strcmp(a, "--csv") == 0)
			*csv = v;
		else if (strcmp(a, "--png") == 0)
			*png = v;
		else
			return map_usage();
	}
	return have1 && have2 ? 0 : map_usage();
}

static int map_run(struct map_job *j)
{
	int nt = plant_ncpu();
	pthread_t th[16];
	if (nt > 16)
		nt = 16;
	int started = 0;
	for (int t = 1; t < nt; t++)
		if (pthread_create(&th[started], NULL, map_worker, j) == 0)
			started++;
	map_worker(j);
	for (int t = 0; t < started; t++)
		pthread_join(th[t], NULL);
	return started + 1;
}

int plant_map_main(int argc, char **argv)
{
	static struct map_job j;
	const char *csv = NULL, *png = NULL, *dir = NULL;
	char csvb[4096], pngb[4096];
	plant_rig_default(&j.rig);
	j.duration = 1.0;
	int rc = map_parse(argc, argv, &j, &csv, &png, &dir);
	if (rc)
		return rc;
	if (dir) {
		mkdir(dir, 0777);
		snprintf(csvb, sizeof(csvb), "%s/map.csv", dir);
		snprintf(pngb, sizeof(pngb), "%s/map.png", dir);
		csv = csvb;
		png = pngb;
	}
	if (!csv)
		csv = "map.csv";
	int n = j.n1 * j.n2;
	j.res = calloc((size_t)n, sizeof(*j.res));
	j.rc = calloc((size_t)n, sizeof(*j.rc));
	if (!j.res || !j.rc) {
		fprintf(stderr, "vibro-plant map: out of memory for %d grid points\n", n);
		return 1;
	}
	struct timespec t0, t1;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	int threads = map_run(&j);
	clock_gettime(CLOCK_MONOTONIC, &t1);
	double wall = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
	rc = map_write_csv(&j, csv);
	if (rc == 0 && png)
		rc = map_write_png(&j, csv, png);
	fprintf(stderr,
		"vibro-plant map: %d points x %.3g s on %d threads in %.2f s wall -> %s%s%s\n", n,
		j.duration, threads, wall, csv, png ? ", " : "", png ? png : "");
	free(j.res);
	free(j.rc);
	return rc < 0 ? 1 : 0;
}
