/* obs_score.c — the observer's scenario set and cost benchmark (issue 5,
 * items 4 and 6, offline).  `obs-score` prints the scenario table of
 * docs/observer.md; `obs-score --bench N [MASK [FS]]` times obs_update
 * (both channel sets, or only MASK: 3 = two accelerometers, 2 = the working
 * body's) and meas_update over N sample instants of a run recorded at FS Hz
 * (default 2000; at most 4000, the plant samples once per RK4 step); run it
 * under valgrind --tool=callgrind for instruction counts; `obs-score --bound`
 * prints the floor no estimator can beat (below, "the bound"); `obs-score
 * --deliver` the estimate at the control tick under regrouped delivery
 * (issue 14).  Deterministic:
 * seeded noise and perturbations.  OBS_TUNE="key=value ..." overrides the
 * observer's tuning for experiments (sigma_acc, q_v, q_p, q_th, q_thm,
 * v0_th, rel_err, p0_th, p0_c, tau_f, q_c); OBS_KNOW="c1 c2 ..." gives the observer the
 * plant's own value of those constants (which mismatch costs what). */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "model/integrate.h"
#include "model/model_rigs.h"
#include "observer/tick.h"
#include "tests/bench/obs_run.h"

/* A Table 1 row as a scenario: its masses, lengths, tightening, supplies. */
static struct osr_scn row_scn(int row, const char *name)
{
	struct osr_scn s = { .name = name, .link = 1 };
	osr_apply_row(&s, row);
	return s;
}

#define MAXS 64

/* Rig s as one scored run: channels, mismatch class, seed (name NULL: keep). */
static struct osr_scn run_of(struct osr_scn s, const char *name, unsigned mask, int perturb,
			     uint64_t seed)
{
	if (name)
		s.name = name;
	s.mask = mask;
	s.perturb = perturb;
	s.noise = 0.5;
	s.seed = seed;
	s.t_start = 1.0;
	s.duration = 5.0;
	s.fs = 2000;
	return s;
}

/* The rigs of the set; the Table 1 rows and the law rigs follow them. */
static const struct osr_scn base[] = {
	{ .name = "harmonic 1.6/2.0", .p1 = 1.6, .p2 = 2.0, .link = 1 },
	{ .name = "low end 1.2/2.0", .p1 = 1.2, .p2 = 2.0, .link = 1 },
	{ .name = "non-harm. rig lk1=10mm 1.5/1.6", .p1 = 1.5, .p2 = 1.6, .lk1 = 0.010, .link = 1 },
	{ .name = "pulsating rig lk=10/30mm 1.0/3.5",
	  .p1 = 1.0,
	  .p2 = 3.5,
	  .lk1 = 0.010,
	  .lk2 = 0.030,
	  .m2 = 1.57,
	  .link = 1 },
	{ .name = "fig15 rest 1.0/1.0", .p1 = 1.0, .p2 = 1.0, .link = 1 },
	{ .name = "fig15 cushion 1.3/1.3", .p1 = 1.3, .p2 = 1.3, .link = 1 },
	{ .name = "fig15 vibration 2.5/2.5", .p1 = 2.5, .p2 = 2.5, .link = 1 },
	{ .name = "fig15 cushion 6.0/6.0", .p1 = 6.0, .p2 = 6.0, .link = 1 },
	{ .name = "no link 1.6/2.0", .p1 = 1.6, .p2 = 2.0, .link = 0 },
};

static size_t scenarios(struct osr_scn *out)
{
	/* After the Table 1 rows, so that the rows above keep their seeds. */
	const struct osr_scn laws[] = {
		{ .name = "law rig A non-harm. 4.2/3.8",
		  .p1 = 4.2,
		  .p2 = 3.8,
		  .link = 1,
		  .rig = "two_exciters" },
		{ .name = "law rig B non-harm. 2.7/5.8",
		  .p1 = 2.7,
		  .p2 = 5.8,
		  .link = 1,
		  .rig = "stand_build" },
		{ .name = "law rig B pulsating 2.0/3.5",
		  .p1 = 2.0,
		  .p2 = 3.5,
		  .link = 1,
		  .rig = "stand_build" },
	};
	size_t n = 0;
	struct osr_scn all[24];
	size_t nb = sizeof(base) / sizeof(*base);
	memcpy(all, base, sizeof(base));
	all[nb++] = row_scn(1, "table1 row1 lk 40/40mm");
	all[nb++] = row_scn(2, "table1 row2 lk 40/40mm lt2");
	all[nb++] = row_scn(3, "table1 row3 lt2=1mm");
	all[nb++] = row_scn(4, "table1 row4 lk 40/60mm");
	for (size_t i = 0; i < sizeof(laws) / sizeof(*laws); i++)
		all[nb++] = laws[i];
	for (unsigned mask = 3; mask >= 2; mask--)
		for (size_t i = 0; i < nb && n < MAXS; i++)
			out[n++] = run_of(all[i], NULL, mask, 1, 1 + i);
	/* The same rig with masses and radii perturbed too, and unperturbed. */
	for (unsigned mask = 3; mask >= 2; mask--)
		for (int pert = 0; pert <= 2; pert += 2)
			out[n++] = run_of(all[0],
					  pert ? "harmonic 1.6/2.0 +m,r" : "harmonic 1.6/2.0 exact",
					  mask, pert, 1);
	/* The law rigs without mismatch: they sit in narrow regions of their
	 * maps, and +-15 % moves the plant out of them (the truth labels
	 * say so); here the plant shows the law the rig was chosen for. */
	static const char *const exact_names[] = { "law rig A non-harm. exact",
						   "law rig B non-harm. exact",
						   "law rig B pulsating exact" };
	for (unsigned mask = 3; mask >= 2; mask--)
		for (size_t i = 0; i < sizeof(laws) / sizeof(*laws) && n < MAXS; i++)
			out[n++] = run_of(laws[i], exact_names[i], mask, 0, 20 + i);
	/* The first row again (same perturbation) at the ends of the ADC rates
	 * the plant can sample (once per 4 kHz model step at most), and with
	 * frames lost on the way (predicted through, as the daemon does). */
	for (unsigned mask = 3; mask >= 2; mask--) {
		struct osr_scn r = run_of(all[0], "harmonic 1.6/2.0, 5 % frames lost", mask, 1, 1);
		r.drop = 0.05;
		out[n++] = r;
	}
	static const double rates[] = { 1000, 4000 };
	static const char *const rate_names[] = { "harmonic 1.6/2.0 at 1 kHz",
						  "harmonic 1.6/2.0 at 4 kHz" };
	for (size_t i = 0; i < 2; i++) {
		struct osr_scn r = run_of(all[0], rate_names[i], 3, 1, 1);
		r.fs = rates[i];
		out[n++] = r;
	}
	return n;
}

/* ---- the bound: plants an accelerometer cannot tell apart ---------------
 * If two plants give the accelerometers the same record, every estimator
 * gives both the same estimates, and by the triangle inequality its RMSE
 * on the worse of the two is at least half the RMS difference of their
 * pressures.  That happens (1) in a static regime, where every plant of
 * the +-15 % box that stays still reads only noise, and (2) with one
 * accelerometer and no link, where chamber 1's own constants never reach
 * element 2.  `obs-score --bound` measures that floor on the model itself
 * (no filter involved): no estimator can beat it on every plant of the box. */
#define BND_FS	  2000
#define BND_FROM  1.2 /* s: the scored window of the set (t_start + OSR_SETTLE) */
#define BND_TO	  5.0
#define BND_N	  7600 /* samples: (BND_TO - BND_FROM) * BND_FS */
#define BND_CORN  256  /* seeded corners of the box for a static regime */
#define BND_NOISE 0.5  /* m/s^2: the set's accelerometer noise */
#define BND_STILL 0.1  /* a record whose norm is under this many noise sd reads as noise */

struct bnd_rec {
	double pk[2][BND_N], a[2][BND_N];
};

/* The model of p from rest at supplies u (absolute) over the window. */
static int bnd_run(const struct model_params *p, const double u[2], struct bnd_rec *r)
{
	double x[MODEL_NX], dx[MODEL_NX];
	struct integ_model_ctx mc = { .p = p, .u = { u[0], u[1] } };
	int per = (int)lround(1.0 / (BND_FS * INTEG_RT_STEP));
	model_rest_state(x);
	for (long k = 1; k <= lround(BND_TO / INTEG_RT_STEP); k++) {
		if (integ_rk4_step(integ_model_rhs, &mc, 0, x, MODEL_NX, INTEG_RT_STEP) < 0)
			return -1;
		long i = k / per - lround(BND_FROM * BND_FS);
		if (k % per || i < 0 || i >= BND_N)
			continue;
		if (model_deriv(p, 0, x, u, dx) < 0)
			return -1;
		for (int j = 0; j < 2; j++) {
			r->pk[j][i] = x[MODEL_PK1 + j];
			r->a[j][i] = dx[MODEL_V1 + 2 * j];
		}
	}
	return 0;
}

/* Euclidean norm of a record over the window, in noise standard deviations. */
static double bnd_norm(const double *v)
{
	double s = 0.0;
	for (int i = 0; i < BND_N; i++)
		s += v[i] * v[i];
	return sqrt(s) / BND_NOISE;
}

static double bnd_rmsdiff(const double *a, const double *b)
{
	double s = 0.0;
	for (int i = 0; i < BND_N; i++)
		s += (a[i] - b[i]) * (a[i] - b[i]);
	return sqrt(s / BND_N);
}

/* Static regime: the spread of the still plants' pressures over the box.
 * Two still records differ by at most 2 BND_STILL noise sd in norm, so no
 * test tells them apart with a total variation above
 * delta = erf(BND_STILL / sqrt 2) (0.08): for any estimator
 * E_a|e| + E_b|e| >= (1 - delta) |pk_a - pk_b|, and the floor printed is
 * (1 - delta) times half the spread. */
static void bnd_static(const struct osr_hooks *hk, const struct osr_scn *sc)
{
	static struct bnd_rec r;
	double lo[2] = { INFINITY, INFINITY }, hi[2] = { -INFINITY, -INFINITY };
	double u[2] = { fmax(sc->p1, 1.0) * MODEL_PA, fmax(sc->p2, 1.0) * MODEL_PA };
	int still = 0, n = 0;
	for (int c = 0; c <= BND_CORN; c++) {
		struct osr_scn s = *sc;
		struct model_params op, pp;
		s.perturb = c ? 1 : 0; /* corner 0: the observer's own model */
		s.seed = (uint64_t)c;
		if (osr_rigs(&s, hk->know, &op, &pp) < 0 || bnd_run(&pp, u, &r) < 0)
			continue;
		n++;
		if (fmax(bnd_norm(r.a[0]), bnd_norm(r.a[1])) > BND_STILL)
			continue;
		still++;
		for (int j = 0; j < 2; j++) {
			double m = 0.0;
			for (int i = 0; i < BND_N; i++)
				m += r.pk[j][i] / BND_N;
			lo[j] = fmin(lo[j], m);
			hi[j] = fmax(hi[j], m);
		}
	}
	printf("| %s | still plants %d of %d | ", sc->name, still, n);
	for (int j = 0; j < 2; j++) {
		double g = osr_gauge(j ? sc->p2 : sc->p1);
		double h = still ? (1.0 - erf(BND_STILL / M_SQRT2)) * 0.5 * (hi[j] - lo[j]) : 0.0;
		if (g <= 0.0)
			g = fmax(osr_gauge(j ? sc->p1 : sc->p2), 0.1 * MODEL_PA);
		printf("pk%d %.2f kPa (%.1f %%) | ", j + 1, h / 1e3, 100.0 * h / g);
	}
	printf("\n");
}

/* One accelerometer (element 2's): chamber 1's own constants (c1, k1,
 * rs1, rx1) at the 16 corners, the rest as the scenario's plant.  Without
 * the link element 2's record is the same for all (checked: the largest
 * difference is printed), with it the records differ by d noise sd in
 * norm, and a pair then bounds every estimator by
 * (1 - erf(d / (2 sqrt 2))) times half the RMS difference of their pk1
 * (the total variation between two Gaussians d sd apart); the floor is the
 * largest over the pairs. */
static void bnd_one_acc(const struct osr_hooks *hk, const struct osr_scn *sc)
{
	static struct bnd_rec r[16];
	static const char *const own[] = { "c1", "k1", "rs1", "rx1" };
	double u[2] = { fmax(sc->p1, 1.0) * MODEL_PA, fmax(sc->p2, 1.0) * MODEL_PA };
	double worst = 0.0, da_min = INFINITY, da_max = 0.0;
	struct model_params op, pp;
	if (osr_rigs(sc, hk->know, &op, &pp) < 0)
		return;
	for (int c = 0; c < 16; c++) {
		struct model_params p = pp;
		for (int k = 0; k < 4; k++) {
			double v;
			model_param_get(&op, own[k], &v);
			model_param_set(&p, own[k], v * ((c >> k) & 1 ? 1.15 : 0.85));
		}
		if (bnd_run(&p, u, &r[c]) < 0)
			return;
		for (int d = 0; d < c; d++) {
			double da[BND_N];
			for (int i = 0; i < BND_N; i++)
				da[i] = r[c].a[1][i] - r[d].a[1][i];
			double dn = bnd_norm(da);
			double f = (1.0 - erf(dn / (2.0 * M_SQRT2))) * 0.5 *
				   bnd_rmsdiff(r[c].pk[0], r[d].pk[0]);
			da_min = fmin(da_min, dn);
			da_max = fmax(da_max, dn);
			worst = fmax(worst, f);
		}
	}
	double g = osr_gauge(sc->p1) > 0.0 ? osr_gauge(sc->p1) : osr_gauge(sc->p2);
	printf("| %s, 1 acc | 16 corners of c1, k1, rs1, rx1: element 2's records %.2g to %.2g "
	       "noise sd apart | pk1 %.2f kPa (%.1f %%) | |\n",
	       sc->name, da_min, da_max, worst / 1e3, 100.0 * worst / g);
}

static int bound(const struct osr_hooks *hk)
{
	printf("| scenario | plants | floor pk1 | floor pk2 |\n|---|---|---|---|\n");
	for (size_t i = 0; i < sizeof(base) / sizeof(*base); i++) {
		/* One accelerometer: without the link, and the default rig with it
		 * for contrast (its records tell the corners apart). */
		struct osr_scn s = run_of(base[i], NULL, 2, 1, 1 + i);
		if (!base[i].link || i == 0)
			bnd_one_acc(hk, &s);
		if (strstr(base[i].name, "rest") || strstr(base[i].name, "cushion") ||
		    strstr(base[i].name, "pulsating rig")) {
			bnd_static(hk, &base[i]);
		}
	}
	return 0;
}

static const char *mask_name(unsigned m)
{
	return m == 3 ? "2" : "1";
}

/* Per class of rows (accelerometers x mismatch), how many meet each target
 * and which miss it. */
enum { T_RMSE, T_GAIN, T_GAIN_OL, T_CONV, T_WIN, T_ALL, T_ALL_OL, T_N };
struct cls {
	unsigned rows, met[T_N];
	unsigned win, win_ok, truth_agree, est_agree; /* law windows */
	char miss[T_N][640];
};

static void note_miss(struct cls *c, int t, const char *name, const char *what)
{
	size_t l = strlen(c->miss[t]);
	snprintf(c->miss[t] + l, sizeof(c->miss[t]) - l, "%s%s (%s)", l ? ", " : "", name, what);
}

static int cls_of(const struct osr_scn *s)
{
	return (s->mask == 3 ? 0 : 3) + (s->perturb == 1 ? 0 : s->perturb == 2 ? 1 : 2);
}

static void summary(const struct cls *cl)
{
	static const char *const cname[] = { "2 acc, +-15 %", "2 acc, +m,r", "2 acc, exact",
					     "1 acc, +-15 %", "1 acc, +m,r", "1 acc, exact" };
	static const char *const tname[] = { "RMSE",
					     "3x open loop",
					     "3x where open loop misses RMSE",
					     "<= 100 ms",
					     ">= 95 % windows",
					     "every target",
					     "every target, gain where open loop misses" };
	printf("\n| rows | n | RMSE | 3x open loop | 3x where open loop misses RMSE | "
	       "conv <= 100 ms | windows >= 95 %% | every target | every target, gain where "
	       "open loop misses |\n|---|---|---|---|---|---|---|---|---|\n");
	for (int k = 0; k < 6; k++) {
		printf("| %s | %u |", cname[k], cl[k].rows);
		for (int t = 0; t < T_N; t++)
			printf(" %u |", cl[k].met[t]);
		printf("\n");
	}
	printf("\nLaw windows: the estimate's law against the label (the offline classifier on "
	       "the true lift), the online measures run on the true lift against the label (what a "
	       "perfect estimate would score), and the estimate's law against those:\n\n"
	       "| rows | windows | estimate = label | online on truth = label | estimate = "
	       "online on truth |\n|---|---|---|---|---|\n");
	for (int k = 0; k < 6; k++)
		printf("| %s | %u | %u | %u | %u |\n", cname[k], cl[k].win, cl[k].win_ok,
		       cl[k].truth_agree, cl[k].est_agree);
	printf("\nMissed, by target (two accelerometers: RMSE <= 3 %%, one: <= 6 %% of gauge "
	       "supply):\n\n");
	for (int k = 0; k < 6; k++)
		for (int t = 0; t < T_ALL; t++)
			if (t != T_GAIN && cl[k].miss[t][0])
				printf("* %s, %s: %s\n", cname[k], tname[t], cl[k].miss[t]);
}

static int score(const struct osr_hooks *hk)
{
	struct osr_scn sc[MAXS];
	static struct cls cl[6];
	size_t n = scenarios(sc);
	unsigned pass = 0, pass_ol = 0, total = 0;
	memset(cl, 0, sizeof(cl));
	printf("| scenario | acc | RMSE pk1 kPa (%%) | RMSE pk2 kPa (%%) | open loop pk1/pk2 kPa | "
	       "gain | conv ms | law windows | filter sd pk1/pk2 kPa | re-inits |\n");
	printf("|---|---|---|---|---|---|---|---|---|---|\n");
	for (size_t i = 0; i < n; i++) {
		struct osr_result r;
		int rc = osr_run(&sc[i], hk, &r);
		if (rc != 0) {
			printf("| %s | %s | error %d |\n", sc[i].name, mask_name(sc[i].mask), rc);
			continue;
		}
		double pc[2], pc_ol = 0.0, gain = 1e9;
		for (int j = 0; j < 2; j++) {
			pc[j] = 100.0 * r.rmse[j] / r.gauge[j];
			pc_ol = fmax(pc_ol, 100.0 * r.rmse_ol[j] / r.gauge[j]);
			if (r.rmse[j] > 0)
				gain = fmin(gain, r.rmse_ol[j] / r.rmse[j]);
		}
		double tgt = sc[i].mask == 3 ? 3.0 : 6.0;
		double acc = r.windows ? 100.0 * r.windows_ok / r.windows : 0.0;
		int met[T_N];
		met[T_RMSE] = pc[0] <= tgt && pc[1] <= tgt;
		met[T_GAIN] = gain >= 3.0;
		/* Where the open loop already meets the RMSE target (at rest, an
		 * exact model) there is nothing to be 3x better than. */
		met[T_GAIN_OL] = met[T_GAIN] || pc_ol <= tgt;
		met[T_CONV] = r.t_conv <= 0.1;
		met[T_WIN] = acc >= 95.0;
		met[T_ALL] = met[T_RMSE] && met[T_GAIN] && met[T_CONV] && met[T_WIN];
		met[T_ALL_OL] = met[T_RMSE] && met[T_GAIN_OL] && met[T_CONV] && met[T_WIN];
		pass += met[T_ALL];
		pass_ol += met[T_ALL_OL];
		total++;
		struct cls *c = &cl[cls_of(&sc[i])];
		char what[64];
		c->rows++;
		c->win += r.windows;
		c->win_ok += r.windows_ok;
		c->truth_agree += r.truth_agree;
		c->est_agree += r.est_agree;
		for (int t = 0; t < T_N; t++)
			c->met[t] += met[t];
		snprintf(what, sizeof(what), "%.1f / %.1f %%", pc[0], pc[1]);
		if (!met[T_RMSE])
			note_miss(c, T_RMSE, sc[i].name, what);
		snprintf(what, sizeof(what), "%.1fx", gain);
		if (!met[T_GAIN_OL])
			note_miss(c, T_GAIN_OL, sc[i].name, what);
		snprintf(what, sizeof(what), "%.0f ms", 1e3 * r.t_conv);
		if (!met[T_CONV])
			note_miss(c, T_CONV, sc[i].name, what);
		snprintf(what, sizeof(what), "%.0f %%", acc);
		if (!met[T_WIN])
			note_miss(c, T_WIN, sc[i].name, what);
		printf("| %s | %s | %.2f (%.1f) | %.2f (%.1f) | %.2f / %.2f | %.1fx | %.0f | "
		       "%u/%u (%.0f%%) | %.2f / %.2f | %u |\n",
		       sc[i].name, mask_name(sc[i].mask), r.rmse[0] / 1e3, pc[0], r.rmse[1] / 1e3,
		       pc[1], r.rmse_ol[0] / 1e3, r.rmse_ol[1] / 1e3, gain, 1e3 * r.t_conv,
		       r.windows_ok, r.windows, acc, r.sd[0] / 1e3, r.sd[1] / 1e3, r.reinits);
	}
	summary(cl);
	printf("\n%u of %u scenarios meet every target\n", pass, total);
	printf("%u of %u with the gain asked only where the open loop misses the RMSE target\n",
	       pass_ol, total);
	return 0;
}

/* ---- delivery: the estimate at the tick ----------------------------------
 * The same run with the frames' receive times regrouped (as-sent, 1, 4,
 * 10 ms bursts, 2 ms jitter), scored at the estimate's own instant, at the
 * 1 kHz ticks carried there (what vibrod reads now) and at the ticks held
 * at the newest instant (what it read before); the ratio is the carried
 * figure against the as-sent one, the larger of the two chambers. */
static int deliver(const struct osr_hooks *hk, uint64_t seed, double p1, double p2, unsigned mask,
		   double fs)
{
	static const double dl[][2] = { { 0, 0 }, { 1, 0 }, { 4, 0 }, { 10, 0 }, { 0, 2 } };
	static const char *const model[] = { "matched", "+-15 %" };
	enum { NDL = sizeof(dl) / sizeof(dl[0]) };
	static char body[2][NDL][160]; /* the second table's rows */
	printf("| model | delivery | pk1 own instant | pk1 at tick | pk1 held | pk2 own instant | "
	       "pk2 at tick | pk2 held | at tick / as sent | stale ticks |\n");
	printf("|---|---|---|---|---|---|---|---|---|---|\n");
	for (int m = 0; m < 2; m++) {
		double ref[2] = { 0, 0 }, bref[2] = { 0, 0 };
		for (size_t i = 0; i < NDL; i++) {
			struct osr_scn sc = osr_deliver_scn(m, dl[i][0], dl[i][1]);
			struct osr_result r;
			char name[48];
			if (seed) {
				sc.seed = seed;
				sc.p1 = p1;
				sc.p2 = p2;
				sc.mask = mask;
				sc.fs = fs;
			}
			plant_deliver_name(&sc.deliver, name, sizeof(name));
			if (osr_run(&sc, hk, &r) != 0) {
				printf("| %s | %s | error %d |\n", model[m], name, r.err);
				continue;
			}
			double own[2], tick[2], held[2], ratio = 0, bd[2], bratio = 0;
			for (int j = 0; j < 2; j++) {
				own[j] = 100.0 * r.rmse[j] / r.gauge[j];
				tick[j] = 100.0 * r.rmse_tick[j] / r.gauge[j];
				held[j] = 100.0 * r.rmse_held[j] / r.gauge[j];
				bd[j] = 100.0 * r.rmse_tick_body[j] / r.gauge[j];
				if (i == 0) {
					ref[j] = tick[j];
					bref[j] = bd[j];
				}
				ratio = fmax(ratio, ref[j] > 0 ? tick[j] / ref[j] : 0);
				bratio = fmax(bratio, bref[j] > 0 ? bd[j] / bref[j] : 0);
			}
			snprintf(body[m][i], sizeof(body[m][i]),
				 "| %s | %s | %.2f %% | %.1f %% | %.2f %% | %.1f %% | %.2fx |",
				 model[m], name, bd[0],
				 100.0 * (1.0 - bd[0] * bd[0] / (tick[0] * tick[0])), bd[1],
				 100.0 * (1.0 - bd[1] * bd[1] / (tick[1] * tick[1])), bratio);
			printf("| %s | %s | %.2f %% | %.2f %% | %.1f %% | %.2f %% | %.2f %% | %.1f "
			       "%% | "
			       "%.2fx | %lu |\n",
			       model[m], name, own[0], tick[0], held[0], own[1], tick[1], held[1],
			       ratio, r.stale_ticks);
		}
	}
	/* How much of the figure at the tick the worst 1 % of ticks carry. */
	printf("\n| model | delivery | pk1 at tick, 99 %% of ticks | pk1 share of the worst 1 %% | "
	       "pk2 at tick, 99 %% of ticks | pk2 share of the worst 1 %% | 99 %% / as sent |\n");
	printf("|---|---|---|---|---|---|---|\n");
	for (int m = 0; m < 2; m++)
		for (size_t i = 0; i < NDL; i++)
			if (body[m][i][0])
				printf("%s\n", body[m][i]);
	return 0;
}

/* ---- forecasts by horizon ------------------------------------------------
 * The delivery run as sent (seed 1, matched and +-15 %): from every filter
 * instant, the pressures forecast 1..20 sample periods ahead and scored
 * against the truth there: the model's forecast from the filter's state
 * (what a tick carries), the plant's own model from the same state, the
 * observer's model from the true state, and the cycle's forecast of
 * observer/tick.h (p(n - N + h) + p(n) - p(n - N), N of the online
 * measures' frequency).  Then the filter's state against the truth, and
 * the ticks' figure when every reach is 0.25 ms too long. */
#define HZ_NH 7
#define HZ_NV 4
#define HZ_R  1024
static const int hz_h[HZ_NH] = { 1, 2, 4, 8, 12, 16, 20 };
struct hz_acc {
	double fc[HZ_R][HZ_NV][HZ_NH][2]; /* forecasts by target instant */
	uint64_t fk[HZ_R][HZ_NV][HZ_NH];  /* their target instant + 1 */
	double filt[HZ_R][2];		  /* the filter's pk by instant */
	double se[HZ_NV][HZ_NH][2], n[HZ_NV][HZ_NH];
	double ex1, th[2], nb;
	uint64_t k_first; /* the first instant in filt, + 1 */
};

static int hz_cycle(const struct hz_acc *hz, uint64_t k, double h, double np, int j, double *v)
{
	double b = np - h, a1 = np;
	if (!(np > h + 1) || np > HZ_R - 40 || !hz->k_first ||
	    (double)k - np - 1.0 < (double)(hz->k_first - 1))
		return 0;
	double f0 = floor(b), f1 = floor(a1);
	uint64_t i0 = k - (uint64_t)f0, j0 = k - (uint64_t)f1;
	double then =
	    (1 - (b - f0)) * hz->filt[i0 % HZ_R][j] + (b - f0) * hz->filt[(i0 - 1) % HZ_R][j];
	double ago =
	    (1 - (a1 - f1)) * hz->filt[j0 % HZ_R][j] + (a1 - f1) * hz->filt[(j0 - 1) % HZ_R][j];
	*v = then + hz->filt[k % HZ_R][j] - ago;
	return 1;
}

static void hz_instant(void *arg, struct osr_ctx *c, uint64_t k, double t)
{
	struct hz_acc *hz = arg;
	const double *tx = c->truth[k % OSR_TRUTH];
	if (t < OSR_SETTLE)
		return;
	for (int v = 0; v < HZ_NV; v++)
		for (int h = 0; h < HZ_NH; h++)
			if (hz->fk[k % HZ_R][v][h] == k + 1) {
				for (int j = 0; j < 2; j++) {
					double e = hz->fc[k % HZ_R][v][h][j] - tx[MODEL_PK1 + j];
					hz->se[v][h][j] += e * e;
				}
				hz->n[v][h]++;
			}
	hz->ex1 += c->ob.s[MODEL_X1] - tx[MODEL_X1];
	hz->th[0] += c->ob.s[OBS_TH1];
	hz->th[1] += c->ob.s[OBS_TH2];
	hz->nb++;
	for (int j = 0; j < 2; j++)
		hz->filt[k % HZ_R][j] = c->ob.s[MODEL_PK1 + j];
	if (!hz->k_first)
		hz->k_first = k + 1;
	double per = otick_period(&c->ms), np = per > 0 ? per * c->sc->fs : 0.0;
	struct obs_pred p, q;
	double xp[MODEL_NX], xt[MODEL_NX];
	obs_pred_start(&c->ob, &p);
	obs_pred_start(&c->ob, &q);
	memcpy(q.s, tx, sizeof(xt)); /* the true state, the observer's scales */
	memcpy(xp, c->ob.s, sizeof(xp));
	struct integ_model_ctx mc = { .p = &c->pl->cfg.model, .u = { c->ob.u[0], c->ob.u[1] } };
	int done = 0;
	for (int h = 0; h < HZ_NH; h++) {
		for (; done < hz_h[h]; done++) {
			obs_pred_advance(&c->ob, &p, c->ob.T);
			obs_pred_advance(&c->ob, &q, c->ob.T);
			for (unsigned m = 0; m < c->ob.nsub; m++)
				integ_rk4_step(integ_model_rhs, &mc, 0.0, xp, MODEL_NX, c->ob.h);
		}
		uint64_t kk = k + (uint64_t)hz_h[h];
		for (int j = 0; j < 2; j++) {
			double cy = 0.0;
			hz->fc[kk % HZ_R][0][h][j] = p.s[MODEL_PK1 + j];
			hz->fc[kk % HZ_R][1][h][j] = xp[MODEL_PK1 + j];
			hz->fc[kk % HZ_R][2][h][j] = q.s[MODEL_PK1 + j];
			hz->fc[kk % HZ_R][3][h][j] =
			    hz_cycle(hz, k, hz_h[h], np, j, &cy) ? cy : p.s[MODEL_PK1 + j];
		}
		for (int v = 0; v < HZ_NV; v++)
			hz->fk[kk % HZ_R][v][h] = kk + 1;
	}
}

static int horizon(const struct osr_hooks *hk)
{
	static struct hz_acc acc; /* 0.5 MB */
	struct hz_acc *hz = &acc;
	static const char *const model[] = { "matched", "+-15 %" };
	static const char *const fc[] = { "model, from the filter",
					  "plant's model, from the filter", "model, from the truth",
					  "cycle" };
	printf("| model | forecast |");
	for (int h = 0; h < HZ_NH; h++)
		printf(" %g ms |", hz_h[h] * 0.5);
	printf("\n|---|---|");
	for (int h = 0; h < HZ_NH; h++)
		printf("---|");
	printf("\n");
	double ex1[2], th[2][2];
	for (int m = 0; m < 2; m++) {
		struct osr_scn sc = osr_deliver_scn(m, 0, 0);
		struct osr_result r;
		struct osr_hooks each = *hk;
		memset(hz, 0, sizeof(*hz));
		each.on_instant = hz_instant;
		each.arg = hz;
		int rc = osr_run(&sc, &each, &r);
		if (rc != 0)
			return 1;
		for (int v = 0; v < HZ_NV; v++) {
			printf("| %s | %s |", model[m], fc[v]);
			for (int h = 0; h < HZ_NH; h++) {
				double n = hz->n[v][h] > 0 ? hz->n[v][h] : 1;
				printf(" %.2f / %.2f %% |",
				       100 * sqrt(hz->se[v][h][0] / n) / r.gauge[0],
				       100 * sqrt(hz->se[v][h][1] / n) / r.gauge[1]);
			}
			printf("\n");
		}
		ex1[m] = hz->ex1 / hz->nb;
		th[m][0] = hz->th[0] / hz->nb;
		th[m][1] = hz->th[1] / hz->nb;
	}
	printf("\n");
	for (int m = 0; m < 2; m++) {
		struct osr_scn sc = osr_deliver_scn(m, 0, 0);
		struct osr_result r;
		struct osr_hooks late = *hk;
		late.reach_offset = 0.25e-3;
		int rc = osr_run(&sc, &late, &r);
		if (rc != 0)
			return 1;
		printf(
		    "%s: the filter's x1 - truth %.2f mm on average, exhaust scales %.2f / %.2f; "
		    "as sent with every reach 0.25 ms too long, pk1 / pk2 at tick %.2f / %.2f "
		    "%%.\n",
		    model[m], 1e3 * ex1[m], th[m][0], th[m][1], 100 * r.rmse_tick[0] / r.gauge[0],
		    100 * r.rmse_tick[1] / r.gauge[1]);
	}
	return 0;
}

/* ---- the stale estimate's bound -------------------------------------------
 * A stale estimate is judged for overpressure by the larger of the held
 * estimate and the chamber's supply (daemon/core/estimate.c): how close
 * the true chamber pressure comes to its supply, over a grid of supplies
 * on the default rig, matched and +-15 %. */
static int supply_bound(const struct osr_hooks *hk)
{
	static const char *const model[] = { "matched", "+-15 %" };
	printf("| model | supplies P/Pa | runs | most pk1 - supply | most pk2 - supply |\n");
	printf("|---|---|---|---|---|\n");
	for (int m = 0; m < 2; m++) {
		double most[2] = { -INFINITY, -INFINITY };
		int n = 0;
		for (int i = 0; i < 10; i++)
			for (int k = 0; k < 10; k++) {
				struct osr_scn sc = osr_deliver_scn(m, 0, 0);
				struct osr_result r;
				sc.p1 = 1.1 + 0.3 * i;
				sc.p2 = 1.1 + 0.3 * k;
				sc.duration = 3.0;
				if (osr_run(&sc, hk, &r) != 0)
					continue;
				n++;
				for (int j = 0; j < 2; j++)
					most[j] = fmax(most[j], r.over_supply[j]);
			}
		printf("| %s | 1.1..3.8 x 1.1..3.8 | %d | %.2f kPa | %.2f kPa |\n", model[m], n,
		       most[0] / 1e3, most[1] / 1e3);
	}
	return 0;
}

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Accelerations of a default run, recorded once, then fed to the filter. */
#define BN 8000
static double bacc[BN][2];

static void rec_emit(void *ctx, double t, const struct canfd_frame *f, bool fd)
{
	static struct proto_config pc;
	static int init;
	size_t *n = ctx;
	struct proto_event ev;
	(void)t;
	if (!init) {
		struct plant_cfg cfg;
		plant_cfg_default(&cfg);
		pc = cfg.proto;
		init = 1;
	}
	if (proto_decode(&pc, f, fd, &ev) < 0 || ev.kind != PROTO_K_ADC)
		return;
	for (unsigned i = 0; i < ev.u.adc.n; i++) {
		size_t k = *n / 2;
		if (k < BN)
			bacc[k][ev.u.adc.chan[i] & 1] = ev.u.adc.accel[i];
		(*n)++;
	}
}

/* A control tick's forward prediction (issue 14 item 5): after every
 * second instant (1 kHz ticks at 2 kHz), the newest instant carried one
 * tick period, as a tick that continues its prediction does in a burst. */
static void bench_tick(struct obs *o, long n, unsigned mask)
{
	static struct otick k;
	struct obs_estimate e;
	double sink = 0, tsum = 0;
	long ticks = 0;
	otick_init(&k, 0.025);
	for (long i = 0; i < n; i++) {
		obs_update(o, bacc[i % BN], mask);
		otick_instant(&k, o);
		if (i % 2)
			continue;
		/* A tick 1 ms past the newest instant with a period to blend
		 * with: the model's forecast, the cycle's and the scoring. */
		double t1 = now();
		otick_at(&k, o, 1e-3, 1.0 / 18.0, &e);
		tsum += now() - t1;
		sink += e.pk_gauge[0];
		ticks++;
	}
	printf("otick_at 1 ms past the newest instant, %s accelerometer(s): %.0f ns per tick (%ld "
	       "ticks, pk1 mean %.0f Pa)\n",
	       mask_name(mask), 1e9 * tsum / (double)ticks, ticks, sink / (double)ticks);
}

static int bench(long n, unsigned only, double fs)
{
	static struct plant pl;
	struct plant_cfg cfg;
	plant_cfg_default(&cfg);
	cfg.adc_rate_hz = fs;
	cfg.autostart = true;
	cfg.master_timeout_s = 0;
	plant_init(&pl, &cfg);
	pl.reg[0].control = pl.reg[1].control = PROTO_CW_ENABLE;
	pl.reg[0].sp_pa = 0.6e5;
	pl.reg[1].sp_pa = 1.0e5;
	size_t ns = 0;
	if (plant_advance(&pl, BN / cfg.adc_rate_hz, rec_emit, &ns) != 0)
		return 1;
	for (unsigned mask = 3; mask >= 2; mask--) {
		if (only && mask != only)
			continue;
		struct obs o;
		struct obs_cfg oc;
		obs_cfg_default(&oc, &cfg.model, cfg.adc_rate_hz, mask);
		obs_init(&o, &oc);
		obs_set_supply_gauge(&o, 0, 0.6e5);
		obs_set_supply_gauge(&o, 1, 1.0e5);
		double t0 = now();
		for (long i = 0; i < n; i++)
			obs_update(&o, bacc[i % BN], mask);
		double dt = now() - t0;
		struct obs_estimate e;
		obs_get(&o, &e);
		printf("obs_update at %.0f Hz, %s accelerometer(s): %.0f ns per sample (%ld "
		       "samples, %u re-inits)\n",
		       fs, mask_name(mask), 1e9 * dt / (double)n, n, e.reinits);
		bench_tick(&o, n, mask);
	}
	struct meas m;
	struct meas_cfg mc;
	meas_cfg_default(&mc, cfg.adc_rate_hz);
	meas_init(&m, &mc);
	double t0 = now(), sink = 0;
	for (long i = 0; i < n; i++) {
		double x[2] = { 1e-3 * sin(0.05 * (double)i), 2e-3 * sin(0.05 * (double)i + 1) };
		meas_update(&m, x);
	}
	double dt = now() - t0;
	struct meas_result r;
	meas_get(&m, &r);
	sink += r.e[0].f;
	printf("meas_update (both elements): %.0f ns per sample (f1 %.2f Hz)\n",
	       1e9 * dt / (double)n, sink);
	return 0;
}

/* The OBS_TUNE keys that are plain fields of struct obs_cfg. */
static const struct {
	const char *key;
	size_t off;
} tune_keys[] = {
	{ "sigma_acc", offsetof(struct obs_cfg, sigma_acc) },
	{ "q_v", offsetof(struct obs_cfg, q_v) },
	{ "q_p", offsetof(struct obs_cfg, q_p) },
	{ "rel_err", offsetof(struct obs_cfg, rel_err) },
	{ "q_th", offsetof(struct obs_cfg, q_th) },
	{ "q_thm", offsetof(struct obs_cfg, q_thm) },
	{ "v0_th", offsetof(struct obs_cfg, v0_th) },
	{ "tau_f", offsetof(struct obs_cfg, tau_f) },
	{ "q_c", offsetof(struct obs_cfg, q_c) },
};

/* One OBS_TUNE key; 0, or -ENOENT for a key it does not know. */
static int tune_key(struct obs_cfg *c, const char *key, double v)
{
	for (size_t i = 0; i < sizeof(tune_keys) / sizeof(*tune_keys); i++)
		if (!strcmp(key, tune_keys[i].key)) {
			memcpy((char *)c + tune_keys[i].off, &v, sizeof(v));
			return 0;
		}
	/* Initial sds: p0_c is element 1's spring-rate scale (one
	 * accelerometer), p0_th the exhaust scales (floors follow). */
	if (!strcmp(key, "p0_c")) {
		if ((c->chan_mask & 3u) == 2u)
			c->p0_sd[OBS_TH1] = v;
		return 0;
	}
	if (!strcmp(key, "p0_th")) {
		c->p0_sd[OBS_TH1] = c->p0_sd[OBS_TH2] = v;
		c->floor_sd[OBS_TH1] = c->floor_sd[OBS_TH2] = fmin(v, 1e-4) * 0.5 + 1e-9;
		return 0;
	}
	return -ENOENT;
}

/* OBS_TUNE="sigma_acc=3 q_p=1e5": tuning experiments. */
static void tune_env(struct obs_cfg *c)
{
	static int warned;
	const char *e = getenv("OBS_TUNE");
	char key[32];
	double v;
	int n;
	while (e && sscanf(e, " %31[a-z_0-9]=%lf%n", key, &v, &n) == 2) {
		if (tune_key(c, key, v) < 0 && !warned++)
			fprintf(stderr,
				"obs-score: OBS_TUNE key '%s' unknown (ignored); keys: the "
				"doubles of struct obs_cfg in tune_keys[], p0_c, p0_th\n",
				key);
		e += n;
	}
}

int main(int argc, char **argv)
{
	const struct osr_hooks hk = { .tune = tune_env, .know = getenv("OBS_KNOW") };
	if (argc >= 2 && !strcmp(argv[1], "--bench"))
		return bench(argc >= 3 ? atol(argv[2]) : 200000,
			     argc >= 4 ? (unsigned)atoi(argv[3]) : 0,
			     argc >= 5 ? atof(argv[4]) : 2000);
	if (argc >= 2 && !strcmp(argv[1], "--bound"))
		return bound(&hk);
	if (argc >= 2 && !strcmp(argv[1], "--deliver"))
		return deliver(&hk, argc >= 3 ? strtoull(argv[2], NULL, 10) : 0,
			       argc >= 5 ? atof(argv[3]) : 1.75, argc >= 5 ? atof(argv[4]) : 2.15,
			       argc >= 7 ? (unsigned)atoi(argv[5]) : 3u,
			       argc >= 7 ? atof(argv[6]) : 2000);
	if (argc >= 2 && !strcmp(argv[1], "--supply-bound"))
		return supply_bound(&hk);
	if (argc >= 2 && !strcmp(argv[1], "--horizon"))
		return horizon(&hk);
	if (argc >= 2) {
		fprintf(stderr, "usage: obs-score [--bench N [MASK [FS]] | --bound | --deliver "
				"[SEED [P1 P2]] | "
				"--supply-bound | --horizon]\n");
		return 2;
	}
	return score(&hk);
}
