/* bench.c — vibro-plant bench: speed of the real-time integrator. */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "plant/plant.h"

static double bench_clock(clockid_t id)
{
	struct timespec t;
	clock_gettime(id, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int plant_bench_main(int argc, char **argv)
{
	struct plant_rig rig;
	double seconds = 100.0;
	plant_rig_default(&rig);
	for (int i = 1; i < argc; i++) {
		int ra = plant_rig_arg(&rig, argc, argv, &i);
		if (ra < 0)
			return 2;
		if (ra > 0)
			continue;
		if (strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
			seconds = atof(argv[++i]);
		} else {
			fprintf(stderr,
				"usage: vibro-plant bench [--seconds S] [--rig NAME] [--set "
				"KEY=VALUE]...\n");
			return 2;
		}
	}
	struct integ_model_ctx ctx = { .p = &rig.p };
	double x[MODEL_NX], t = 0.0;
	long steps = (long)(seconds / INTEG_RT_STEP);
	plant_rig_supply(&rig, ctx.u);
	model_rest_state(x);
	double t0 = bench_clock(CLOCK_MONOTONIC), c0 = bench_clock(CLOCK_PROCESS_CPUTIME_ID);
	for (long i = 0; i < steps; i++, t += INTEG_RT_STEP)
		if (integ_rk4_step(integ_model_rhs, &ctx, t, x, MODEL_NX, INTEG_RT_STEP) < 0) {
			fprintf(stderr, "vibro-plant bench: the model failed at t = %.4f s\n", t);
			return 1;
		}
	double wall = bench_clock(CLOCK_MONOTONIC) - t0;
	double cpu = bench_clock(CLOCK_PROCESS_CPUTIME_ID) - c0;
	/* CPU time as well: on a shared machine the wall clock counts the
	 * other processes too. */
	printf("rk4 h=%g s: %.0f simulated s in %.3f s wall (%.3f s CPU) on one core = %.0f x real "
	       "time by wall clock, %.0f x by CPU time (%.0f ns per step)\n",
	       INTEG_RT_STEP, seconds, wall, cpu, seconds / wall, seconds / cpu,
	       1e9 * cpu / (double)steps);
	return 0;
}
