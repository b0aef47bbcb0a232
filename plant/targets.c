/* targets.c — every model variant against the same targets (issue 18,
 * docs/model.md 7.5): the runs, their verdicts and `vibro-plant targets`. */
#include "plant/targets.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "plant/calib.h"
#include "plant/plant.h"

#define TGT_DUR	    2.0	  /* simulated seconds of a regime run [s] */
#define TGT_DUR_LAW 4.0	  /* of a law run: beats and quasi-periodic motion need longer [s] */
#define TGT_M1	    0.083 /* the stand's element 1 (Section 3) [kg] */

static const char *const tgt_names[TGT_N] = {
	"Table 1 rows 1-4",	"Figure 15 sequence",	     "harmonic law",
	"10 mm chamber alone",	"non-harmonic law",	     "pulsating law, absolute",
	"pulsating law, gauge", "stand Tests 3-4, absolute", "stand Tests 3-4, gauge",
	"Tests 1-2, absolute",	"Tests 1-2, gauge",	     "Tests 5-7, absolute",
	"Tests 5-7, gauge",	"Tests 6 vs 10, absolute",   "Tests 6 vs 10, gauge",
};

static const char *const tgt_paper[TGT_N] = {
	"16/16 within f 10 %, A 30 %, sustained/fading",
	"element 2 at P1 = P2 = 1.0, 1.1, 2.0, 8.0: rest, air cushion, autovibration, air cushion",
	"lk 40/40 mm, m 1.0/1.5 kg, link: harmonic for P1/Pa 1.2-1.9 x P2/Pa 1.2-2.0 (9 points)",
	"lk 10/40 mm, P/Pa 1.5/1.6, no link: chamber 1 self-excites, f1/f2 >= 1.5 (paper: -> 2)",
	"lk 10/40 mm, m 1.0/1.5 kg, P/Pa 1.5/1.6, link: element 2 non-harmonic",
	"lk 10/30 mm, m 0.083 + 1.487 kg, P/Pa 1.0/3.5 read as absolute, link: pulsating",
	"the same read as gauge (2.0/4.5 absolute): pulsating",
	("lk 10/30 mm, m 0.083 + 0.947 kg, P/Pa 2.2/6.0 and 2.2/3.0: vibrates; A and f fall "
	 "(33.8 -> 30.3 um, 179 -> 174 Hz)"),
	"the same read as gauge",
	"stand, m 1.03 kg, P2 shut, P1/Pa 2.2 -> 2.0: A falls (1.12 -> 0.72 mm)",
	"the same read as gauge",
	"stand, m 1.03 kg, P1 shut, P2/Pa 5.0 -> 4.0 -> 2.5: A falls (13.1 -> 7.7 -> 6.9 um)",
	"the same read as gauge",
	"stand, P1 shut, P2/Pa 4.0, m 1.03 -> 1.57 kg: f rises (324 -> 351 Hz)",
	"the same read as gauge",
};

const char *plant_target_name(int i)
{
	return i >= 0 && i < TGT_N ? tgt_names[i] : NULL;
}

const char *plant_target_paper(int i)
{
	return i >= 0 && i < TGT_N ? tgt_paper[i] : NULL;
}

/* The builds the targets are stated on. */
enum tgt_build { B_ROW1, B_NH, B_STAND103, B_STAND157 };

struct tgt_spec {
	enum tgt_build build;
	int link, gauge;
	double p1, p2, dur;
};

/* Run indices, grouped by target. */
enum {
	R_FIG15 = 0,	      /* 4 runs */
	R_HARM = R_FIG15 + 4, /* 9 */
	R_NH = R_HARM + 9,    /* link, no link */
	R_PULS = R_NH + 2,    /* absolute, gauge */
	R_STAND = R_PULS + 2, /* [reading][T3, T4] */
	R_T12 = R_STAND + 4,  /* [reading][T1, T2] */
	R_T57 = R_T12 + 4,    /* [reading][T5, T6, T7] */
	R_T10 = R_T57 + 6,    /* [reading] */
	R_N = R_T10 + 2,
};

static const double fig15_p[4] = { 1.0, 1.1, 2.0, 8.0 };
static const double harm_p1[3] = { 1.2, 1.6, 1.9 }, harm_p2[3] = { 1.2, 1.6, 2.0 };

static void tgt_specs(struct tgt_spec s[R_N])
{
	for (int i = 0; i < 4; i++)
		s[R_FIG15 + i] = (struct tgt_spec){ B_ROW1, 1, 0, fig15_p[i], fig15_p[i], TGT_DUR };
	for (int i = 0; i < 9; i++)
		s[R_HARM + i] =
		    (struct tgt_spec){ B_ROW1, 1, 0, harm_p1[i / 3], harm_p2[i % 3], TGT_DUR };
	s[R_NH] = (struct tgt_spec){ B_NH, 1, 0, 1.5, 1.6, TGT_DUR_LAW };
	s[R_NH + 1] = (struct tgt_spec){ B_NH, 0, 0, 1.5, 1.6, TGT_DUR };
	for (int g = 0; g < 2; g++) {
		s[R_PULS + g] = (struct tgt_spec){ B_STAND157, 1, g, 1.0, 3.5, TGT_DUR_LAW };
		s[R_STAND + 2 * g] = (struct tgt_spec){ B_STAND103, 1, g, 2.2, 6.0, TGT_DUR };
		s[R_STAND + 2 * g + 1] = (struct tgt_spec){ B_STAND103, 1, g, 2.2, 3.0, TGT_DUR };
		s[R_T12 + 2 * g] = (struct tgt_spec){ B_STAND103, 1, g, 2.2, 0.0, TGT_DUR };
		s[R_T12 + 2 * g + 1] = (struct tgt_spec){ B_STAND103, 1, g, 2.0, 0.0, TGT_DUR };
		static const double t57[3] = { 5.0, 4.0, 2.5 };
		for (int k = 0; k < 3; k++)
			s[R_T57 + 3 * g + k] =
			    (struct tgt_spec){ B_STAND103, 1, g, 0.0, t57[k], TGT_DUR };
		s[R_T10 + g] = (struct tgt_spec){ B_STAND157, 1, g, 0.0, 4.0, TGT_DUR };
	}
}

void plant_target_stand(struct model_params *p, double m)
{
	double u[MODEL_NU];
	model_case_apply(&model_cases[0], 1, p, u);
	p->ch[0].lk = 0.010;
	p->ch[1].lk = 0.030;
	p->ch[0].m = TGT_M1;
	p->ch[1].m = m - TGT_M1;
}

/* A ratio of 0 is a shut supply in both readings (Table 2 writes 0.0);
 * gauge adds the atmosphere, absolute below 1 is shut (the plant's rule). */
static double tgt_supply(double ratio, int gauge)
{
	if (ratio <= 0.0)
		return MODEL_PA;
	return fmax(ratio + (gauge ? 1.0 : 0.0), 1.0) * MODEL_PA;
}

static int tgt_run(const struct model_params *base, const struct tgt_spec *s,
		   struct wave_result w[2])
{
	struct model_params p = *base;
	double u[MODEL_NU];
	if (s->build == B_STAND103 || s->build == B_STAND157) {
		plant_target_stand(&p, s->build == B_STAND103 ? 1.03 : 1.57);
	} else {
		model_case_apply(&model_cases[0], 1, &p, u);
		if (s->build == B_NH)
			p.ch[0].lk = 0.010;
	}
	if (!s->link)
		p.c3 = p.k3 = 0.0;
	u[0] = tgt_supply(s->p1, s->gauge);
	u[1] = tgt_supply(s->p2, s->gauge);
	return plant_measure(&p, u, s->dur, INTEG_RK4, w);
}

struct tgt_pool {
	const struct model_params *p;
	const struct tgt_spec *spec;
	struct wave_result (*w)[2];
	atomic_int next;
	atomic_int rc;
};

static void *tgt_worker(void *arg)
{
	struct tgt_pool *pool = arg;
	for (;;) {
		int i = atomic_fetch_add(&pool->next, 1);
		if (i >= R_N)
			return NULL;
		int rc = tgt_run(pool->p, &pool->spec[i], pool->w[i]);
		if (rc < 0) {
			/* A run that fails (pressure driven negative) is a motion
			 * the model cannot follow: scored as no motion. */
			memset(pool->w[i], 0, sizeof(pool->w[i]));
			pool->w[i][0].law = pool->w[i][1].law = WAVE_IDLE;
			atomic_store(&pool->rc, rc);
		}
	}
}

static double amp(const struct wave_result *w)
{
	return w->sustained ? w->a : 0.0;
}

static void cell_run(char *b, size_t n, const struct wave_result *w)
{
	if (w->sustained)
		snprintf(b, n, "%s %.3g mm %.1f Hz", wave_law_name(w->law), w->a * 1e3, w->f);
	else
		snprintf(b, n, "%s", wave_law_name(w->law));
}

static void score_fig15(struct wave_result (*w)[2], struct tgt_row *r)
{
	static const enum wave_law want[4] = { WAVE_IDLE, WAVE_AIR_CUSHION, WAVE_HARMONIC,
					       WAVE_AIR_CUSHION };
	int good = 0;
	size_t o = 0;
	for (int i = 0; i < 4; i++) {
		const struct wave_result *e = &w[R_FIG15 + i][1];
		int ok = i == 2 ? e->sustained : e->law == want[i];
		good += ok;
		o += (size_t)snprintf(r->cell + o, sizeof(r->cell) - o, "%s%s", i ? "/" : "",
				      wave_law_name(e->law));
	}
	r->ok = good == 4;
	r->cost = 25.0 * (4 - good) / 2.0;
}

static void score_harm(struct wave_result (*w)[2], struct tgt_row *r)
{
	int good = 0;
	for (int i = 0; i < 9; i++)
		good += w[R_HARM + i][1].law == WAVE_HARMONIC;
	r->ok = good == 9;
	r->cost = 25.0 * (9 - good) / 9.0;
	snprintf(r->cell, sizeof(r->cell), "%d/9 harmonic", good);
}

/* The linearised test of the 10 mm chamber alone grades a miss: a
 * search can climb towards self-excitation long before a run shows it. */
static double nh_onset_r(const struct model_params *base)
{
	struct model_params p = *base;
	double u[MODEL_NU], r, margin;
	model_case_apply(&model_cases[0], 0, &p, u);
	p.ch[0].lk = 0.010;
	/* No equilibrium off the seat (the supply cannot float it): NAN. */
	return plant_onset_r(&p, 0, 1.5 * MODEL_PA, &r, &margin) == 0 ? r : NAN;
}

static void score_nh(struct wave_result (*w)[2], double r_lin, struct tgt_row *alone,
		     struct tgt_row *law)
{
	const struct wave_result *a = w[R_NH + 1], *l = w[R_NH];
	struct wave_limits lim = wave_limits_default();
	double ratio = a[1].f_raw > 0.0 ? a[0].f_raw / a[1].f_raw : 0.0;
	alone->ok = a[0].sustained && ratio >= 1.5;
	double r_cost = isnan(r_lin) ? 1.0 : fmin(1.0, fmax(0.0, 1.2 - r_lin));
	alone->cost =
	    (a[0].sustained ? 0.0 : 5.0 + 10.0 * r_cost) + 10.0 * fmin(1.0, fmax(0.0, 1.5 - ratio));
	char c1[64], c2[64];
	cell_run(c1, sizeof(c1), &a[0]);
	if (isnan(r_lin))
		snprintf(alone->cell, sizeof(alone->cell), "ch 1 %s, f1/f2 %.2f, R -", c1, ratio);
	else
		snprintf(alone->cell, sizeof(alone->cell), "ch 1 %s, f1/f2 %.2f, R %.2f", c1, ratio,
			 r_lin);
	law->ok = l[1].law == WAVE_NON_HARMONIC;
	law->cost = law->ok	     ? 0.0
		    : l[1].sustained ? 25.0 * fmax(0.0, 1.1 - l[1].thd / lim.thd_max)
				     : 30.0;
	cell_run(c2, sizeof(c2), &l[1]);
	snprintf(law->cell, sizeof(law->cell), "%s, THD %.2f", c2, l[1].thd);
}

static void score_puls(struct wave_result (*w)[2], int g, struct tgt_row *r)
{
	const struct wave_result *e = &w[R_PULS + g][1];
	struct wave_limits lim = wave_limits_default();
	char c[64];
	r->ok = e->law == WAVE_PULSATING;
	r->cost = r->ok ? 0.0 : e->sustained ? 25.0 * fmax(0.0, 1.1 - e->am / lim.am_max) : 30.0;
	cell_run(c, sizeof(c), e);
	snprintf(r->cell, sizeof(r->cell), "%s, AM %.2f", c, e->am);
}

static void score_stand(struct wave_result (*w)[2], int g, struct tgt_row *r)
{
	const struct wave_result *t3 = &w[R_STAND + 2 * g][1], *t4 = &w[R_STAND + 2 * g + 1][1];
	int vib = t3->sustained + t4->sustained;
	int fall = vib == 2 && t3->a > t4->a && t3->f > t4->f;
	char c3[64], c4[64];
	r->ok = vib == 2 && fall;
	r->cost = 12.5 * (2 - vib) + (fall ? 0.0 : 5.0);
	cell_run(c3, sizeof(c3), t3);
	cell_run(c4, sizeof(c4), t4);
	snprintf(r->cell, sizeof(r->cell), "T3 %s; T4 %s", c3, c4);
}

/* Amplitudes a[0..n) must fall along the list, and the first must move. */
static void score_falls(struct wave_result (*w)[2], int first, int n, struct tgt_row *r)
{
	int good = amp(&w[first][1]) > 0.0;
	size_t o = 0;
	for (int k = 0; k < n; k++) {
		double a = amp(&w[first + k][1]);
		if (k > 0 && !(a < amp(&w[first + k - 1][1])))
			good = 0;
		o += (size_t)snprintf(r->cell + o, sizeof(r->cell) - o, "%s%.3g", k ? " -> " : "",
				      a * 1e3);
	}
	snprintf(r->cell + o, sizeof(r->cell) - o, " mm (%s)", wave_law_name(w[first][1].law));
	r->ok = good;
	r->cost = good ? 0.0 : 10.0;
}

static void score_mass(struct wave_result (*w)[2], int g, struct tgt_row *r)
{
	const struct wave_result *light = &w[R_T57 + 3 * g + 1][1], *heavy = &w[R_T10 + g][1];
	r->ok = light->sustained && heavy->sustained && heavy->f > light->f;
	r->cost = r->ok ? 0.0 : 10.0;
	snprintf(r->cell, sizeof(r->cell), "%.1f -> %.1f Hz (%s, %s)",
		 light->sustained ? light->f : 0.0, heavy->sustained ? heavy->f : 0.0,
		 wave_law_name(light->law), wave_law_name(heavy->law));
}

static void score_table1(const struct model_params *p, struct tgt_row *r)
{
	struct calib_result res;
	int nok = 0, rok = 0;
	if (plant_calib_eval(p, INTEG_RK4, CALIB_DURATION, &res) < 0) {
		r->ok = 0;
		r->cost = 1e3;
		snprintf(r->cell, sizeof(r->cell), "run failed");
		return;
	}
	r->cost = plant_calib_cost(&res, &nok) + plant_calib_regime_cost(&res, &rok);
	r->ok = nok == 16;
	snprintf(r->cell, sizeof(r->cell), "%d/16 (cost %.1f)", nok, r->cost);
}

double plant_targets_eval(const struct model_params *p, struct tgt_row rows[TGT_N], int *nok)
{
	struct tgt_spec spec[R_N];
	struct wave_result w[R_N][2];
	tgt_specs(spec);
	struct tgt_pool pool = { p, spec, w, 0, 0 };
	pthread_t th;
	int threaded = pthread_create(&th, NULL, tgt_worker, &pool) == 0;
	tgt_worker(&pool);
	if (threaded)
		pthread_join(th, NULL);
	memset(rows, 0, sizeof(struct tgt_row) * TGT_N);
	score_table1(p, &rows[TGT_TABLE1]);
	score_fig15(w, &rows[TGT_FIG15]);
	score_harm(w, &rows[TGT_HARMONIC]);
	score_nh(w, nh_onset_r(p), &rows[TGT_NH_ALONE], &rows[TGT_NH_LAW]);
	for (int g = 0; g < 2; g++) {
		score_puls(w, g, &rows[TGT_PULS_ABS + g]);
		score_stand(w, g, &rows[TGT_STAND_ABS + g]);
		score_falls(w, R_T12 + 2 * g, 2, &rows[TGT_T12_ABS + g]);
		score_falls(w, R_T57 + 3 * g, 3, &rows[TGT_T57_ABS + g]);
		score_mass(w, g, &rows[TGT_T610_ABS + g]);
	}
	double cost = 0.0;
	*nok = 0;
	for (int i = 0; i < TGT_N; i++) {
		cost += rows[i].cost;
		*nok += rows[i].ok;
	}
	return cost;
}

static int targets_usage(void)
{
	fprintf(stderr,
		"usage: vibro-plant targets [--variant NAME] [--set KEY=VALUE]... [--row LABEL | "
		"--header]\n"
		"  every target of docs/model.md 7.5 on the rig's variant and shared constants;\n"
		"  --row prints one markdown row (LABEL, then a verdict cell per target)\n");
	return 2;
}

int plant_targets_main(int argc, char **argv)
{
	struct plant_rig rig;
	const char *row = NULL;
	plant_rig_default(&rig);
	for (int i = 1; i < argc; i++) {
		int ra = plant_rig_arg(&rig, argc, argv, &i);
		if (ra < 0)
			return 2;
		if (ra > 0)
			continue;
		if (strcmp(argv[i], "--row") == 0 && i + 1 < argc) {
			row = argv[++i];
		} else if (strcmp(argv[i], "--header") == 0) {
			printf("| variant |");
			for (int t = 0; t < TGT_N; t++)
				printf(" %s |", tgt_names[t]);
			printf(" met |\n|---|");
			for (int t = 0; t <= TGT_N; t++)
				printf("---|");
			printf("\n");
			return 0;
		} else {
			return targets_usage();
		}
	}
	struct tgt_row r[TGT_N];
	int nok;
	double cost = plant_targets_eval(&rig.p, r, &nok);
	if (row) {
		printf("| %s |", row);
		for (int i = 0; i < TGT_N; i++)
			printf(" %s %s |", r[i].ok ? "**ok**" : "miss:", r[i].cell);
		printf(" %d/%d |\n", nok, TGT_N);
		return 0;
	}
	printf("variant %s: %d of %d targets met, cost %.2f\n",
	       model_variant_name(model_variant_of(&rig.p)), nok, TGT_N, cost);
	for (int i = 0; i < TGT_N; i++)
		printf("%-26s %-4s %s   [paper: %s]\n", tgt_names[i], r[i].ok ? "ok" : "MISS",
		       r[i].cell, tgt_paper[i]);
	return 0;
}
