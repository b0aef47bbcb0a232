/* sched.h — supply pressure schedules (t_s,p1,p2 CSV, ratios P/Pa). */
#ifndef VIBRO_PLANT_SCHED_H
#define VIBRO_PLANT_SCHED_H

#include <stddef.h>

struct plant_sched {
	double *t, *p1, *p2; /* rows, increasing t */
	size_t n;
};

/* Load path; prints one line naming the file, line and problem on error.
 * 0 or -EINVAL / -ENOENT / -ENOMEM. */
int plant_sched_load(struct plant_sched *s, const char *path);
/* Supply ratios at t: linear between rows, held before the first and after the last. */
void plant_sched_at(const struct plant_sched *s, double t, double *p1, double *p2);
void plant_sched_free(struct plant_sched *s);

#endif
