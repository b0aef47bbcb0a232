/* run.c — vibro-plant run: batch simulation of the rig, faster than real time. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "plant/plant.h"
#include "plant/record.h"
#include "plant/sched.h"

struct run_opts {
	struct plant_rig rig;
	double duration;
	int json;
	enum integ_method method;
	const char *trace, *candump, *schedule;
	double noise;			  /* --candump: accelerometer noise [m/s^2] */
	double seed;			  /* --candump: noise generator seed */
	struct plant_deliver_cfg deliver; /* --candump: receive times regrouped */
	double clock_ppm, clock_jitter_s; /* --candump: the ADC node's clock */
};

static int run_usage(FILE *out, int rc)
{
	fprintf(
	    out,
	    "usage: vibro-plant run [--rig NAME] [--variant NAME] [--set KEY=VALUE]... "
	    "[--no-link]\n"
	    "                       [--duration S]\n"
	    "                       [--json]\n"
	    "                       [--trace FILE.csv] [--candump FILE.log] [--schedule FILE.csv]\n"
	    "                       [--method rk4|dp45] [--noise SIGMA] [--seed N]\n"
	    "                       [--deliver burst=MS|jitter=MS]... [--clock-ppm PPM]\n"
	    "                       [--clock-jitter US]\n"
	    "  Simulates the rig from rest (default: Table 1 row 1 with the link; --rig: a\n"
	    "  preset of vibro-plant rigs, --set on top of it) and prints\n"
	    "  amplitude, frequency, character and law of each element.  Keys: vibro-plant "
	    "params\n"
	    "  --candump writes the frames the rig's CAN nodes send (regulator actual values,\n"
	    "  ADC samples with --noise m/s^2 (0.5) from --seed (1), heartbeats); --trace is\n"
	    "  then the true state of that same run, with the accelerations.  With --candump,\n"
	    "  --deliver regroups the log's receive times as an adapter would (bursts on a\n"
	    "  grid of MS, or up to MS of random delay), --clock-ppm makes the ADC node's\n"
	    "  clock fast (+) or slow and --clock-jitter moves each sample instant by a\n"
	    "  random US (sd).\n");
	return rc;
}

static int run_parse(int argc, char **argv, struct run_opts *o)
{
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i];
		const char *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (strcmp(a, "--help") == 0)
			return 1;
		if (strcmp(a, "--json") == 0) {
			o->json = 1;
			continue;
		}
		if (strcmp(a, "--no-link") == 0) {
			o->rig.p.c3 = 0.0;
			o->rig.p.k3 = 0.0;
			continue;
		}
		if (!v) {
			fprintf(stderr,
				"vibro-plant run: '%s' needs a value or is unknown; see "
				"vibro-plant run --help\n",
				a);
			return -EINVAL;
		}
		i++;
		if (strcmp(a, "--set") == 0) {
			if (plant_rig_set(&o->rig, v) < 0)
				return -EINVAL;
		} else if (strcmp(a, "--variant") == 0) {
			if (plant_rig_variant(&o->rig, v) < 0)
				return -EINVAL;
		} else if (strcmp(a, "--duration") == 0) {
			char *end;
			o->duration = strtod(v, &end);
			if (*end || !(o->duration >= 0.01 && o->duration <= 3600.0)) {
				fprintf(stderr,
					"vibro-plant run: --duration %s: allowed 0.01 .. 3600 s\n",
					v);
				return -EINVAL;
			}
		} else if (strcmp(a, "--trace") == 0) {
			o->trace = v;
		} else if (strcmp(a, "--candump") == 0) {
			o->candump = v;
		} else if (strcmp(a, "--schedule") == 0) {
			o->schedule = v;
		} else if (strcmp(a, "--noise") == 0 || strcmp(a, "--seed") == 0) {
			char *end;
			double x = strtod(v, &end);
			int seed = a[2] == 's';
			if (*end || !(x >= (seed ? 1 : 0) && x <= (seed ? 1e15 : 1000))) {
				fprintf(stderr, "vibro-plant run: %s %s: allowed %s\n", a, v,
					seed ? "1 .. 1e15" : "0 .. 1000 m/s^2");
				return -EINVAL;
			}
			*(seed ? &o->seed : &o->noise) = x;
		} else if (strcmp(a, "--deliver") == 0) {
			const char *why;
			if (plant_deliver_parse(v, &o->deliver, &why) != 0) {
				fprintf(stderr, "vibro-plant run: --deliver %s: %s\n", v, why);
				return -EINVAL;
			}
		} else if (strcmp(a, "--clock-ppm") == 0 || strcmp(a, "--clock-jitter") == 0) {
			char *end;
			double x = strtod(v, &end);
			int jit = a[8] == 'j';
			if (*end || !(jit ? x >= 0 && x <= 1e5 : x >= -1e4 && x <= 1e4)) {
				fprintf(stderr, "vibro-plant run: %s %s: allowed %s\n", a, v,
					jit ? "0 .. 100000 us" : "-10000 .. 10000 ppm");
				return -EINVAL;
			}
			if (jit)
				o->clock_jitter_s = x * 1e-6;
			else
				o->clock_ppm = x;
		} else if (strcmp(a, "--method") == 0 && strcmp(v, "rk4") == 0) {
			o->method = INTEG_RK4;
		} else if (strcmp(a, "--method") == 0 && strcmp(v, "dp45") == 0) {
			o->method = INTEG_DP45;
		} else {
			fprintf(stderr,
				"vibro-plant run: unknown option '%s %s'; see vibro-plant run "
				"--help\n",
				a, v);
			return -EINVAL;
		}
	}
	return 0;
}

struct run_io {
	FILE *trace, *candump;
	struct plant_sched sched;
	double *rec[2];
	size_t nrec, cap;
};

static void run_supply(const struct run_opts *o, const struct run_io *io, double t,
		       double u[MODEL_NU])
{
	if (io->sched.n > 0) {
		struct plant_rig r = o->rig;
		plant_sched_at(&io->sched, t, &r.p1, &r.p2);
		plant_rig_supply(&r, u);
	} else {
		plant_rig_supply(&o->rig, u);
	}
}

static void run_trace_row(FILE *f, double t, const double *x, const double *u)
{
	fprintf(f, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", t, x[0], x[1], x[2], x[3],
		x[4], x[5], u[0], u[1]);
}

/* Advance one record interval (1/PLANT_FS) with the selected integrator. */
static int run_interval(const struct run_opts *o, struct run_io *io, struct integ_dp45 *dp,
			double *t, double *x)
{
	int sub = (int)lround(1.0 / (PLANT_FS * INTEG_RT_STEP));
	for (int s = 0; s < sub; s++) {
		struct integ_model_ctx ctx = { .p = &o->rig.p };
		run_supply(o, io, *t, ctx.u);
		int rc;
		if (o->method == INTEG_DP45)
			rc = integ_dp45_advance(dp, integ_model_rhs, &ctx, t, x, MODEL_NX,
						integ_model_scale, *t + INTEG_RT_STEP);
		else
			rc = integ_rk4_step(integ_model_rhs, &ctx, *t, x, MODEL_NX, INTEG_RT_STEP);
		if (rc < 0)
			return rc;
		if (o->method != INTEG_DP45)
			*t += INTEG_RT_STEP;
		if (io->trace) {
			double un[MODEL_NU]; /* the supply at the row's own time */
			run_supply(o, io, *t, un);
			run_trace_row(io->trace, *t, x, un);
		}
	}
	return 0;
}

static int run_simulate(const struct run_opts *o, struct run_io *io)
{
	double x[MODEL_NX], t = 0.0, u[MODEL_NU];
	struct integ_dp45 dp;
	integ_dp45_init(&dp, 1e-8, 1e-8, INTEG_RT_STEP);
	model_rest_state(x);
	if (io->trace) {
		fprintf(io->trace, "t_s,x1_m,v1_mps,x2_m,v2_mps,pk1_pa,pk2_pa,p1_pa,p2_pa\n");
		run_supply(o, io, 0.0, u);
		run_trace_row(io->trace, 0.0, x, u);
	}
	for (size_t k = 0; k < io->cap; k++) {
		int rc = run_interval(o, io, &dp, &t, x);
		if (rc < 0) {
			fprintf(stderr,
				"vibro-plant run: the model failed at t = %.6f s (%s); "
				"check the parameters with vibro-plant params\n",
				t, strerror(-rc));
			return rc;
		}
		io->rec[0][k] = x[MODEL_X1];
		io->rec[1][k] = x[MODEL_X2];
		io->nrec = k + 1;
	}
	return 0;
}

struct run_rec_ctx {
	const struct run_opts *o;
	const struct run_io *io;
};

static void run_rec_supply(void *ctx, double t, double *p1, double *p2)
{
	const struct run_rec_ctx *c = ctx;
	*p1 = c->o->rig.p1;
	*p2 = c->o->rig.p2;
	if (c->io->sched.n > 0)
		plant_sched_at(&c->io->sched, t, p1, p2);
}

/* --candump: the same rig as the rig's CAN nodes would report it, and the
 * truth of that very run in --trace. */
static int run_record(const struct run_opts *o, struct run_io *io)
{
	static struct plant pl; /* large: not on the stack */
	struct run_rec_ctx c = { .o = o, .io = io };
	struct plant_record r = { .duration = o->duration,
				  .t0_unix = 1735689600.0,
				  .iface = "vcan0",
				  .candump = io->candump };
	FILE *trace = o->trace ? fopen(o->trace, "w") : NULL;
	if (o->trace && !trace) {
		fprintf(stderr, "vibro-plant run: --trace %s: cannot create: %s\n", o->trace,
			strerror(errno));
		return -errno;
	}
	plant_cfg_default(&r.cfg);
	r.cfg.model = o->rig.p;
	r.cfg.faults.noise = o->noise;
	r.cfg.seed = (uint64_t)o->seed;
	r.cfg.adc_clock_ppm = o->clock_ppm;
	r.cfg.adc_clock_jitter_s = o->clock_jitter_s;
	r.deliver = o->deliver;
	r.trace = trace;
	int rc = plant_record_run(&r, run_rec_supply, &c, &pl);
	if (trace)
		fclose(trace);
	if (rc != 0)
		fprintf(stderr, "vibro-plant run: --candump: the recorded run failed (%s)\n",
			strerror(rc < 0 ? -rc : EIO));
	return rc;
}

static void run_report(const struct run_opts *o, const struct wave_result w[2])
{
	if (o->json) {
		printf("{");
		for (int j = 0; j < 2; j++)
			printf(
			    "%s\"chamber%d\": {\"A_m\": %.6g, \"f_hz\": %.6g, \"sustained\": %s, "
			    "\"law\": \"%s\"}",
			    j ? ", " : "", j + 1, w[j].a, w[j].f, w[j].sustained ? "true" : "false",
			    wave_law_name(w[j].law));
		printf("}\n");
		return;
	}
	for (int j = 0; j < 2; j++)
		printf("chamber%d: A = %.3f mm, f = %.2f Hz, %s, law %s (mean lift %.3f mm, THD "
		       "%.3f, AM %.3f)\n",
		       j + 1, w[j].a * 1e3, w[j].f, w[j].sustained ? "sustained" : "fading",
		       wave_law_name(w[j].law), w[j].mean * 1e3, w[j].thd, w[j].am);
}

static int run_open(const struct run_opts *o, struct run_io *io)
{
	if (o->schedule && plant_sched_load(&io->sched, o->schedule) < 0)
		return -EINVAL;
	if (o->candump && !(io->candump = fopen(o->candump, "w"))) {
		fprintf(stderr, "vibro-plant run: --candump %s: cannot create: %s\n", o->candump,
			strerror(errno));
		return -errno;
	}
	/* With --candump the trace comes from the recorded run (run_record). */
	if (o->trace && !o->candump && !(io->trace = fopen(o->trace, "w"))) {
		fprintf(stderr, "vibro-plant run: --trace %s: cannot create: %s\n", o->trace,
			strerror(errno));
		return -errno;
	}
	io->cap = (size_t)lround(o->duration * PLANT_FS);
	io->rec[0] = calloc(3 * io->cap + 16, sizeof(double));
	io->rec[1] = io->rec[0] ? io->rec[0] + io->cap : NULL;
	return io->rec[0] ? 0 : -ENOMEM;
}

static void run_close(struct run_io *io)
{
	if (io->trace)
		fclose(io->trace);
	if (io->candump)
		fclose(io->candump);
	free(io->rec[0]);
	plant_sched_free(&io->sched);
}

int plant_run_main(int argc, char **argv)
{
	struct run_opts o = { .duration = 2.0, .method = INTEG_RK4, .noise = 0.5, .seed = 1 };
	struct run_io io = { 0 };
	struct wave_result w[2];
	plant_rig_default(&o.rig);
	int rc = run_parse(argc, argv, &o);
	if (rc != 0)
		return rc > 0 ? run_usage(stdout, 0) : 2;
	rc = run_open(&o, &io);
	if (rc == 0)
		rc = run_simulate(&o, &io);
	if (rc == 0 && o.candump)
		rc = run_record(&o, &io);
	if (rc == 0) {
		struct wave_limits lim = wave_limits_default();
		for (int j = 0; j < 2 && rc == 0; j++)
			rc = wave_analyse(io.rec[j], io.nrec, PLANT_FS, &lim,
					  io.rec[0] + 2 * io.cap, &w[j]);
		if (rc == 0)
			run_report(&o, w);
	}
	run_close(&io);
	if (rc == -ENOSYS || rc == -EINVAL)
		return 2;
	return rc < 0 ? 1 : 0;
}
