/* sched.c — supply pressure schedules for vibro-plant run --schedule. */
#include "plant/sched.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant/plant.h"

static int sched_push(struct plant_sched *s, size_t *cap, double t, double p1, double p2)
{
	if (s->n == *cap) {
		size_t nc = *cap ? 2 * *cap : 64;
		double *b = realloc(s->t, 3 * nc * sizeof(double));
		if (!b)
			return -ENOMEM;
		/* One block holding t | p1 | p2: move the old columns apart. */
		memmove(b + 2 * nc, b + 2 * *cap, s->n * sizeof(double));
		memmove(b + nc, b + *cap, s->n * sizeof(double));
		s->t = b;
		s->p1 = b + nc;
		s->p2 = b + 2 * nc;
		*cap = nc;
	}
	s->t[s->n] = t;
	s->p1[s->n] = p1;
	s->p2[s->n] = p2;
	s->n++;
	return 0;
}

static int sched_line(struct plant_sched *s, size_t *cap, const char *path, int ln,
		      const char *line)
{
	double t, p1, p2;
	char c;
	if (line[0] == '#' || line[0] == '\n' || strncmp(line, "t_s", 3) == 0)
		return 0;
	if (sscanf(line, "%lf,%lf,%lf %c", &t, &p1, &p2, &c) != 3) {
		fprintf(stderr, "vibro-plant: %s:%d: expected 't_s,p1,p2' (ratios P/Pa)\n", path,
			ln);
		return -EINVAL;
	}
	if (!(p1 >= 0.0 && p1 <= PLANT_PMAX && p2 >= 0.0 && p2 <= PLANT_PMAX) || !isfinite(t) ||
	    (s->n > 0 && t <= s->t[s->n - 1])) {
		fprintf(stderr,
			"vibro-plant: %s:%d: times must increase and ratios lie in 0 .. %g\n", path,
			ln, PLANT_PMAX);
		return -EINVAL;
	}
	return sched_push(s, cap, t, p1, p2);
}

int plant_sched_load(struct plant_sched *s, const char *path)
{
	FILE *f = fopen(path, "r");
	char line[256];
	size_t cap = 0;
	int ln = 0, rc = 0;
	memset(s, 0, sizeof(*s));
	if (!f) {
		fprintf(stderr, "vibro-plant: --schedule %s: cannot open: %s\n", path,
			strerror(errno));
		return -ENOENT;
	}
	while (rc == 0 && fgets(line, sizeof(line), f))
		rc = sched_line(s, &cap, path, ++ln, line);
	fclose(f);
	if (rc == 0 && s->n == 0) {
		fprintf(stderr, "vibro-plant: --schedule %s: no rows 't_s,p1,p2'\n", path);
		rc = -EINVAL;
	}
	if (rc < 0)
		plant_sched_free(s);
	return rc;
}

void plant_sched_at(const struct plant_sched *s, double t, double *p1, double *p2)
{
	if (t <= s->t[0] || s->n == 1) {
		*p1 = s->p1[0];
		*p2 = s->p2[0];
		return;
	}
	if (t >= s->t[s->n - 1]) {
		*p1 = s->p1[s->n - 1];
		*p2 = s->p2[s->n - 1];
		return;
	}
	/* Binary search: called at every integration step. */
	size_t lo = 0, hi = s->n - 1;
	while (hi - lo > 1) {
		size_t mid = lo + (hi - lo) / 2;
		if (s->t[mid] <= t)
			lo = mid;
		else
			hi = mid;
	}
	double a = (t - s->t[lo]) / (s->t[hi] - s->t[lo]);
	*p1 = s->p1[lo] + a * (s->p1[hi] - s->p1[lo]);
	*p2 = s->p2[lo] + a * (s->p2[hi] - s->p2[lo]);
}

void plant_sched_free(struct plant_sched *s)
{
	free(s->t);
	memset(s, 0, sizeof(*s));
}
