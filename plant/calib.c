/* calib.c — Table 1 rows 1-4: run the model on each case, score it against
 * the paper, print the comparison (vibro-plant calib). */
#include "plant/calib.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "plant/plant.h"

struct calib_job {
	const struct model_params *base;
	enum integ_method method;
	double duration;
	int first, count; /* run indices: run = 2*case + link */
	struct calib_result *res;
	int rc;
};

/* How the paper's P/Pa is read: 0 = absolute (P/Pa = 1.0 is atmosphere, the
 * default), 1 = gauge (P/Pa = 1.0 is 2e5 Pa absolute; docs/model.md, Section
 * 7).  Set once from the command line before any run. */
static double calib_gauge;

void plant_calib_set_gauge(int on)
{
	calib_gauge = on ? 1.0 : 0.0;
}

static void calib_reading(double u[MODEL_NU])
{
	u[0] += calib_gauge * MODEL_PA;
	u[1] += calib_gauge * MODEL_PA;
}

static int calib_one(const struct model_params *base, enum integ_method method, double duration,
		     int run, struct calib_result *res)
{
	struct model_params p = *base;
	double u[MODEL_NU];
	int ci = run / 2, link = run % 2;
	if (run >= 2 * MODEL_NCASES) {
		int high = run == 2 * MODEL_NCASES + 1;
		model_case_apply(&model_cases[0], !high, &p, u);
		u[0] = (high ? CALIB_P_HIGH : CALIB_P1_LOW) * MODEL_PA;
		u[1] = (high ? CALIB_P_HIGH : CALIB_P2_LOW) * MODEL_PA;
		calib_reading(u);
		return plant_measure(&p, u, duration, method, high ? res->high : res->low);
	}
	model_case_apply(&model_cases[ci], link, &p, u);
	calib_reading(u);
	return plant_measure(&p, u, duration, method, res->w[ci][link]);
}

static void *calib_worker(void *arg)
{
	struct calib_job *j = arg;
	j->rc = 0;
	for (int r = j->first; r < j->first + j->count && j->rc == 0; r++)
		j->rc = calib_one(j->base, j->method, j->duration, r, j->res);
	return NULL;
}

int plant_calib_eval(const struct model_params *base, enum integ_method method, double duration,
		     struct calib_result *res)
{
	struct calib_job jobs[2] = {
		{ base, method, duration, 0, 5, res, 0 },
		{ base, method, duration, 5, 5, res, 0 },
	};
	pthread_t th;
	int threaded = pthread_create(&th, NULL, calib_worker, &jobs[1]) == 0;
	if (!threaded)
		jobs[0].count = 10;
	calib_worker(&jobs[0]);
	if (threaded)
		pthread_join(th, NULL);
	return jobs[0].rc < 0 ? jobs[0].rc : jobs[1].rc;
}

/* Scaled error of one entry; *ok set when within tolerance and same character. */
static double entry_cost(const struct wave_result *w, double a_t, double f_t, int *ok)
{
	int want_sust = a_t > 0.0;
	double c = 0.0, ef, ea = 0.0;
	if (w->sustained != want_sust)
		c += 25.0;
	double f = want_sust ? w->f : w->f_raw;
	ef = f > 0.0 ? (f / f_t - 1.0) / CALIB_FTOL : 10.0;
	if (want_sust)
		ea = w->a > 0.0 ? (w->a / a_t - 1.0) / CALIB_ATOL : 10.0;
	c += ef * ef + ea * ea;
	/* Steep walls at the tolerances so the search prefers all-in. */
	c += 20.0 * (fmax(0.0, fabs(ef) - 0.9) + fmax(0.0, fabs(ea) - 0.9));
	*ok = w->sustained == want_sust && fabs(ef) <= 1.0 && fabs(ea) <= 1.0;
	return c;
}

double plant_calib_cost(const struct calib_result *res, int *nok)
{
	double c = 0.0;
	*nok = 0;
	for (int ci = 0; ci < MODEL_NCASES; ci++)
		for (int j = 0; j < 2; j++) {
			const struct model_case_entry *e = &model_cases[ci].ch[j];
			int ok;
			c += entry_cost(&res->w[ci][0][j], e->a, e->f, &ok);
			*nok += ok;
			c += entry_cost(&res->w[ci][1][j], e->a_link, e->f_link, &ok);
			*nok += ok;
		}
	return c;
}

double plant_calib_regime_cost(const struct calib_result *res, int *nok)
{
	double c = 0.0;
	*nok = 0;
	for (int j = 0; j < 2; j++) {
		int low_ok = res->low[j].sustained;
		int high_ok = res->high[j].law == WAVE_AIR_CUSHION;
		c += (low_ok ? 0.0 : 25.0) + (high_ok ? 0.0 : 25.0);
		*nok += low_ok + high_ok;
	}
	return c;
}

/* Section 4.4: lk1 = 10, lk2 = 40 mm, P/Pa = 1.5/1.6 (non-harmonic); lk1 =
 * 10, lk2 = 30 mm, m2 = 1.57 kg, P/Pa = 1.0/3.5 (pulsating); both with the
 * row-1 rig otherwise and the link on. */
static void law_rig(int which, struct model_params *p, double u[MODEL_NU])
{
	model_case_apply(&model_cases[0], 1, p, u);
	p->ch[0].lk = 0.010;
	p->ch[1].lk = which ? 0.030 : 0.040;
	if (which)
		p->ch[1].m = 1.57;
	u[0] = (which ? 1.0 : 1.5) * MODEL_PA;
	u[1] = (which ? 3.5 : 1.6) * MODEL_PA;
	calib_reading(u);
}

int plant_calib_law_run(const struct model_params *base, int which, int link, double lt1,
			double lt2, double duration, struct wave_result w[2])
{
	struct model_params p = *base;
	double u[MODEL_NU];
	law_rig(which, &p, u);
	if (lt1 >= 0.0)
		p.ch[0].lt = lt1;
	if (lt2 >= 0.0)
		p.ch[1].lt = lt2;
	if (!link)
		p.c3 = p.k3 = 0.0;
	return plant_measure(&p, u, duration, INTEG_RK4, w);
}

double plant_calib_law_cost(const struct model_params *base, double duration, int *nok,
			    struct wave_result w[2])
{
	struct wave_limits lim = wave_limits_default();
	double c = 0.0;
	*nok = 0;
	for (int which = 0; which < 2; which++) {
		struct wave_result r[2];
		if (plant_calib_law_run(base, which, 1, -1.0, -1.0, duration, r) < 0)
			return 50.0;
		w[which] = r[1];
		double m = which ? r[1].am / lim.am_max : r[1].thd / lim.thd_max;
		c += r[1].sustained ? 25.0 * fmax(0.0, 1.1 - m) : 25.0 + 5.0;
		*nok += r[1].law == (which ? WAVE_PULSATING : WAVE_NON_HARMONIC);
	}
	return c;
}

static void print_cell(FILE *out, const struct wave_result *w, double a_t, double f_t)
{
	int ok;
	entry_cost(w, a_t, f_t, &ok);
	char am[32], at[32];
	if (w->sustained)
		snprintf(am, sizeof(am), "%.2f", w->a * 1e3);
	else
		snprintf(am, sizeof(am), "fading");
	if (a_t > 0.0)
		snprintf(at, sizeof(at), "%.2f", a_t * 1e3);
	else
		snprintf(at, sizeof(at), "fading");
	double f = w->sustained ? w->f : w->f_raw;
	fprintf(out, " %s | %s | %.2f | %.2f | %+.1f%% | %s |", at, am, f_t, f,
		100.0 * (f / f_t - 1.0), ok ? "ok" : "MISS");
}

void plant_calib_print(FILE *out, const struct calib_result *res)
{
	fprintf(out, "| row | ch | link | A paper mm | A model mm | f paper Hz | f model Hz | df | "
		     "verdict |\n");
	fprintf(out, "|---|---|---|---|---|---|---|---|---|\n");
	for (int ci = 0; ci < MODEL_NCASES; ci++)
		for (int link = 0; link < 2; link++)
			for (int j = 0; j < 2; j++) {
				const struct model_case_entry *e = &model_cases[ci].ch[j];
				fprintf(out, "| %d | %d | %s |", model_cases[ci].row, j + 1,
					link ? "on" : "off");
				print_cell(out, &res->w[ci][link][j], link ? e->a_link : e->a,
					   link ? e->f_link : e->f);
				fputc('\n', out);
			}
}

int plant_calib_main(int argc, char **argv)
{
	struct plant_rig rig;
	double duration = CALIB_DURATION;
	enum integ_method method = INTEG_RK4;
	plant_rig_default(&rig);
	for (int i = 1; i < argc; i++) {
		int ra = plant_rig_arg(&rig, argc, argv, &i);
		if (ra < 0)
			return 2;
		if (ra > 0)
			continue;
		if (strcmp(argv[i], "--duration") == 0 && i + 1 < argc) {
			duration = atof(argv[++i]);
		} else if (strcmp(argv[i], "--method") == 0 && i + 1 < argc) {
			method = strcmp(argv[++i], "dp45") == 0 ? INTEG_DP45 : INTEG_RK4;
		} else if (strcmp(argv[i], "--gauge") == 0) {
			plant_calib_set_gauge(1);
		} else {
			fprintf(stderr,
				"vibro-plant calib: unknown argument '%s'; usage: vibro-plant "
				"calib [--set KEY=VALUE]... [--duration S] [--method rk4|dp45] "
				"[--gauge]\n",
				argv[i]);
			return 2;
		}
	}
	struct calib_result res;
	int rc = plant_calib_eval(&rig.p, method, duration, &res);
	if (rc < 0) {
		fprintf(stderr, "vibro-plant calib: simulation failed: %s\n", strerror(-rc));
		return 1;
	}
	int nok, rok;
	double cost = plant_calib_cost(&res, &nok) + plant_calib_regime_cost(&res, &rok);
	plant_calib_print(stdout, &res);
	printf("\n%d of 16 entries within tolerance (f 10%%, A 30%%, character); cost %.3f\n", nok,
	       cost);
	struct wave_result lw[2];
	plant_calib_law_cost(&rig.p, duration, &rok, lw);
	printf("non-harmonic law (lk1 10 mm, P/Pa 1.5/1.6, link): element 2 %s, THD %.3f\n",
	       wave_law_name(lw[0].law), lw[0].thd);
	printf("pulsating law (lk 10/30 mm, m2 1.57 kg, P/Pa 1.0/3.5, link): element 2 %s, AM "
	       "%.3f\n",
	       wave_law_name(lw[1].law), lw[1].am);
	for (int j = 0; j < 2; j++)
		printf(
		    "row-1 rig element %d: P/Pa = %.1f/%.1f with link: %s (want sustained); P/Pa "
		    "= %.1f without: %s (want air_cushion)\n",
		    j + 1, CALIB_P1_LOW, CALIB_P2_LOW, wave_law_name(res.low[j].law), CALIB_P_HIGH,
		    wave_law_name(res.high[j].law));
	return 0;
}
