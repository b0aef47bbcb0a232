/* fit.c — reproducible calibration search (vibro-plant fit): seeded random
 * sampling of the shared constants, then Nelder–Mead from the best sample.
 * Each cost evaluation runs the 8 Table 1 cases on two threads. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "plant/calib.h"
#include "plant/plant.h"
#include "plant/targets.h"

struct fit_dim {
	const char *name;   /* printed name */
	const char *key[2]; /* model keys set to the same value (second may be NULL) */
	double lo, hi;	    /* search bounds */
};

/* One shared value for both chambers: the issue asks for one set unless a
 * difference can be justified, and none is. */
static const struct fit_dim fit_dims_all[] = {
	{ "c", { "c1", "c2" }, 1000.0, 15000.0 }, { "k", { "k1", "k2" }, 0.0, 40.0 },
	{ "rs", { "rs1", "rs2" }, 0.001, 0.03 },  { "rx", { "rx1", "rx2" }, 0.001, 0.02 },
	{ "mu", { "mu", NULL }, 0.3, 1.0 },	  { "mue", { "mue", NULL }, 0.3, 1.0 },
	{ "beta", { "beta", NULL }, 1.0, 1.4 },	  { "cc", { "cc", NULL }, 100.0, 3000.0 },
	{ "lap", { "lap", NULL }, 0.0, 0.03 },	  { "lcov", { "lcov", NULL }, 0.002, 0.05 },
};
#define NDIM_ALL (int)(sizeof(fit_dims_all) / sizeof(fit_dims_all[0]))
#define NDIM_MAX NDIM_ALL
#define NDIM	 fit_nd

/* The dimensions searched: the eight shared constants of every variant,
 * plus the one constant of its own the variant has (lap, lcov), less the
 * ones --freeze holds at their --set value (the rungs of a front,
 * docs/model.md 7.7). */
static struct fit_dim fit_dims[NDIM_MAX];
static int fit_nd;
#define FIT_FREEZE_MAX NDIM_ALL
static const char *fit_frozen[FIT_FREEZE_MAX];
static int fit_nfrozen;

static int fit_is_frozen(const char *name)
{
	for (int i = 0; i < fit_nfrozen; i++)
		if (strcmp(fit_frozen[i], name) == 0)
			return 1;
	return 0;
}

/* --freeze NAME: NAME must be one of the fit dimensions' printed names. */
static int fit_freeze(const char *name)
{
	for (int d = 0; d < NDIM_ALL; d++)
		if (strcmp(fit_dims_all[d].name, name) == 0 && fit_nfrozen < FIT_FREEZE_MAX) {
			fit_frozen[fit_nfrozen++] = fit_dims_all[d].name;
			return 0;
		}
	fprintf(stderr,
		"vibro-plant fit: --freeze %s: not a fit dimension (c, k, rs, rx, mu, mue, beta, "
		"cc, lap, lcov)\n",
		name);
	return -1;
}

static void fit_dims_for(const struct model_params *p)
{
	enum model_variant v = model_variant_of(p);
	fit_nd = 0;
	for (int d = 0; d < NDIM_ALL; d++) {
		const char *k = fit_dims_all[d].key[0];
		int has_lap = v == MODEL_V_LAP || v == MODEL_V_EQ9LAP;
		int has_lcov = v == MODEL_V_COVER || v == MODEL_V_EQ9COVER;
		if ((strcmp(k, "lap") == 0 && !has_lap) || (strcmp(k, "lcov") == 0 && !has_lcov))
			continue;
		if (fit_is_frozen(fit_dims_all[d].name))
			continue;
		fit_dims[fit_nd++] = fit_dims_all[d];
	}
}

static uint64_t fit_rand(uint64_t *s)
{
	*s ^= *s << 13;
	*s ^= *s >> 7;
	*s ^= *s << 17;
	return *s;
}

static double fit_uniform(uint64_t *s)
{
	return (double)(fit_rand(s) >> 11) / 9007199254740992.0;
}

/* Unit-cube coordinates z in [0,1] -> parameters. */
static void fit_apply(const double *z, struct model_params *p)
{
	for (int d = 0; d < NDIM; d++) {
		double zc = fmin(1.0, fmax(0.0, z[d]));
		double v = fit_dims[d].lo + zc * (fit_dims[d].hi - fit_dims[d].lo);
		for (int k = 0; k < 2 && fit_dims[d].key[k]; k++)
			model_param_set(p, fit_dims[d].key[k], v);
	}
}

static int fit_laws;	      /* set once by the command line before any search */
static int fit_targets;	      /* --targets: the cost of every target of docs/model.md 7.5 */
static double fit_hold = 1.0; /* --hold W: Table 1's share of the targets cost, W times */

static double fit_cost(const struct model_params *base, const double *z, int *nok)
{
	struct model_params p = *base;
	struct calib_result res;
	double pen = 0.0;
	fit_apply(z, &p);
	for (int d = 0; d < NDIM; d++)
		pen += 100.0 * (fmax(0.0, -z[d]) + fmax(0.0, z[d] - 1.0));
	if (fit_targets) {
		struct tgt_row rows[TGT_N];
		double c = plant_targets_eval(&p, rows, nok);
		return c + (fit_hold - 1.0) * rows[TGT_TABLE1].cost + pen;
	}
	if (plant_calib_eval(&p, INTEG_RK4, CALIB_DURATION, &res) < 0) {
		*nok = 0;
		return 1e9;
	}
	int rok;
	double c = plant_calib_cost(&res, nok) + plant_calib_regime_cost(&res, &rok) + pen;
	*nok += rok;
	if (fit_laws) {
		struct wave_result lw[2];
		c += plant_calib_law_cost(&p, CALIB_DURATION, &rok, lw);
		*nok += rok;
	}
	return c;
}

static void fit_print(const char *tag, const double *z, double cost, int nok)
{
	printf("%s cost %.3f ok %d/%d:", tag, cost, nok, fit_targets ? TGT_N : fit_laws ? 22 : 20);
	for (int d = 0; d < NDIM; d++)
		printf(" %s=%.6g", fit_dims[d].name,
		       fit_dims[d].lo +
			   fmin(1.0, fmax(0.0, z[d])) * (fit_dims[d].hi - fit_dims[d].lo));
	printf("\n");
	fflush(stdout);
}

/* Nelder–Mead on the unit cube, iters cost evaluations at most. */
static void fit_simplex(const struct model_params *base, double *best, double *fbest, int iters)
{
	double s[NDIM_MAX + 1][NDIM_MAX], f[NDIM_MAX + 1];
	int nok;
	for (int i = 0; i <= NDIM; i++) {
		memcpy(s[i], best, sizeof(s[i]));
		if (i > 0)
			s[i][i - 1] += s[i][i - 1] > 0.5 ? -0.08 : 0.08;
		f[i] = i == 0 ? *fbest : fit_cost(base, s[i], &nok);
	}
	for (int it = 0; it < iters; it++) {
		int hi = 0, lo = 0;
		for (int i = 1; i <= NDIM; i++) {
			if (f[i] > f[hi])
				hi = i;
			if (f[i] < f[lo])
				lo = i;
		}
		int nh = lo;
		for (int i = 0; i <= NDIM; i++)
			if (i != hi && f[i] > f[nh])
				nh = i;
		double cen[NDIM_MAX], xr[NDIM_MAX], xe[NDIM_MAX];
		for (int d = 0; d < NDIM; d++) {
			cen[d] = 0.0;
			for (int i = 0; i <= NDIM; i++)
				if (i != hi)
					cen[d] += s[i][d] / NDIM;
			xr[d] = cen[d] + (cen[d] - s[hi][d]);
		}
		double fr = fit_cost(base, xr, &nok);
		if (fr < f[lo]) {
			for (int d = 0; d < NDIM; d++)
				xe[d] = cen[d] + 2.0 * (cen[d] - s[hi][d]);
			double fe = fit_cost(base, xe, &nok);
			memcpy(s[hi], fe < fr ? xe : xr, sizeof(xr));
			f[hi] = fmin(fe, fr);
		} else if (fr < f[nh]) {
			memcpy(s[hi], xr, sizeof(xr));
			f[hi] = fr;
		} else {
			for (int d = 0; d < NDIM; d++)
				xe[d] = cen[d] + 0.5 * (s[hi][d] - cen[d]);
			double fc = fit_cost(base, xe, &nok);
			if (fc < f[hi]) {
				memcpy(s[hi], xe, sizeof(xe));
				f[hi] = fc;
			} else {
				for (int i = 0; i <= NDIM; i++)
					for (int d = 0; i != lo && d < NDIM; d++)
						s[i][d] = s[lo][d] + 0.5 * (s[i][d] - s[lo][d]);
				for (int i = 0; i <= NDIM; i++)
					if (i != lo)
						f[i] = fit_cost(base, s[i], &nok);
			}
		}
		for (int i = 0; i <= NDIM; i++)
			if (f[i] < *fbest) {
				*fbest = f[i];
				memcpy(best, s[i], sizeof(s[i]));
				fit_cost(base, best, &nok);
				fit_print("simplex", best, *fbest, nok);
			}
	}
}

/* --explore N: N random sets of the fit dimensions plus a shared dead
 * volume vd (log-uniform 0.1 .. 150 cm^3), each tried on the two law rigs of
 * Section 4.4 with the link, and the non-harmonic rig without it.  A set that
 * shows either law on element 2, or whose 10 mm chamber 1 self-oscillates on
 * its own, is also scored against Table 1 and printed.  The summary line is
 * the evidence of docs/model.md, Section 7. */
static int fit_explore(const struct model_params *base, int n, uint64_t seed)
{
	int osc = 0, nh = 0, pu = 0, best_nok = -1, best_law_nok = -1, scored = 0;
	double best_ratio = 0.0;
	for (int s = 0; s < n; s++) {
		double z[NDIM_MAX];
		struct model_params p = *base;
		for (int d = 0; d < NDIM; d++)
			z[d] = fit_uniform(&seed);
		fit_apply(z, &p);
		double vd = 1e-7 * pow(1500.0, fit_uniform(&seed));
		p.ch[0].vd = p.ch[1].vd = vd;
		struct wave_result a[2], b[2], d[2];
		if (plant_calib_law_run(&p, 0, 0, -1.0, -1.0, CALIB_DURATION, a) < 0 ||
		    plant_calib_law_run(&p, 0, 1, -1.0, -1.0, CALIB_DURATION, b) < 0 ||
		    plant_calib_law_run(&p, 1, 1, -1.0, -1.0, CALIB_DURATION, d) < 0)
			continue;
		int is_nh = b[1].law == WAVE_NON_HARMONIC, is_pu = d[1].law == WAVE_PULSATING;
		if (!a[0].sustained && !is_nh && !is_pu)
			continue;
		struct calib_result res;
		int nok;
		if (plant_calib_eval(&p, INTEG_RK4, CALIB_DURATION, &res) < 0)
			continue;
		plant_calib_cost(&res, &nok);
		double ratio = a[1].f_raw > 0.0 ? a[0].f_raw / a[1].f_raw : 0.0;
		scored++;
		osc += a[0].sustained;
		nh += is_nh;
		pu += is_pu;
		if (a[0].sustained)
			best_ratio = fmax(best_ratio, ratio);
		if (nok > best_nok)
			best_nok = nok;
		if ((is_nh || is_pu) && nok > best_law_nok)
			best_law_nok = nok;
		printf("set %d: table1 %d/16; non-harmonic rig: element 1 alone %s, f1/f2 %.2f, "
		       "element 2 with link %s THD %.2f; pulsating rig: element 2 %s AM %.2f; "
		       "vd %.6g:",
		       s, nok, wave_law_name(a[0].law), ratio, wave_law_name(b[1].law), b[1].thd,
		       wave_law_name(d[1].law), d[1].am, vd);
		for (int k = 0; k < NDIM; k++)
			printf(" %s=%.6g", fit_dims[k].name,
			       fit_dims[k].lo + z[k] * (fit_dims[k].hi - fit_dims[k].lo));
		printf("\n");
	}
	printf("explored %d sets, %d scored: 10 mm chamber 1 self-oscillates alone in %d "
	       "(largest f1/f2 %.2f); element 2 non-harmonic in %d, pulsating in %d; best "
	       "Table 1 of the scored sets %d/16",
	       n, scored, osc, best_ratio, nh, pu, best_nok);
	if (best_law_nok >= 0)
		printf(", of those with a law %d/16\n", best_law_nok);
	else
		printf("; no set with a law\n");
	return 0;
}

/* --preload-grid N: N sets drawn around the rig given by --set (each of the
 * eight fit constants times exp(sigma * normal); the first set is the rig
 * itself); every set that keeps at least min_ok Table 1 entries is tried on
 * both law rigs over a grid of the preloads lt1 x lt2, which Section 4.4
 * does not give.  Prints the preload pairs where element 2 (the working
 * body) follows the law (docs/model.md, Section 7.2). */
static const double grid_lt1[] = { 0.002, 0.006, 0.010, 0.014, 0.018, 0.022, 0.028 };
static const double grid_lt2[] = { 0.0015, 0.002, 0.003, 0.005, 0.008, 0.012, 0.018 };
#define NLT1 (int)(sizeof(grid_lt1) / sizeof(grid_lt1[0]))
#define NLT2 (int)(sizeof(grid_lt2) / sizeof(grid_lt2[0]))

static double fit_gauss(uint64_t *s)
{
	double u = fit_uniform(s) + 1e-12, v = fit_uniform(s);
	return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

static int fit_preload_grid(const struct model_params *base, int n, uint64_t seed, double sigma,
			    int min_ok)
{
	int kept = 0, with_nh = 0, with_pu = 0;
	for (int s = 0; s < n; s++) {
		struct model_params p = *base;
		double v[NDIM_MAX];
		for (int d = 0; d < NDIM; d++) {
			model_param_get(base, fit_dims[d].key[0], &v[d]);
			double g = fit_gauss(&seed);
			if (s > 0)
				v[d] *= exp(sigma * g);
			v[d] = fmin(fmax(v[d], fit_dims[d].lo), fit_dims[d].hi);
			for (int k = 0; k < 2 && fit_dims[d].key[k]; k++)
				model_param_set(&p, fit_dims[d].key[k], v[d]);
		}
		struct calib_result res;
		int nok;
		if (plant_calib_eval(&p, INTEG_RK4, CALIB_DURATION, &res) < 0)
			continue;
		plant_calib_cost(&res, &nok);
		if (nok < min_ok)
			continue;
		kept++;
		int nh = 0, pu = 0;
		printf("set %d: table1 %d/16:", s, nok);
		for (int d = 0; d < NDIM; d++)
			printf(" %s=%.6g", fit_dims[d].name, v[d]);
		printf("\n");
		for (int which = 0; which < 2; which++)
			for (int a = 0; a < NLT1; a++)
				for (int b = 0; b < NLT2; b++) {
					struct wave_result w[2];
					if (plant_calib_law_run(&p, which, 1, grid_lt1[a],
								grid_lt2[b], CALIB_DURATION, w) < 0)
						continue;
					enum wave_law want =
					    which ? WAVE_PULSATING : WAVE_NON_HARMONIC;
					if (w[1].law != want)
						continue;
					nh += !which;
					pu += which;
					printf(
					    "  %s rig, lt1 %.4f lt2 %.4f: element 2 %s, f %.1f Hz, "
					    "A %.2f mm, THD %.2f, AM %.2f; element 1 %s\n",
					    which ? "pulsating" : "non-harmonic", grid_lt1[a],
					    grid_lt2[b], wave_law_name(w[1].law), w[1].f,
					    w[1].a * 1e3, w[1].thd, w[1].am,
					    wave_law_name(w[0].law));
				}
		with_nh += nh > 0;
		with_pu += pu > 0;
	}
	printf("preload grid: %d sets drawn, %d keep >= %d/16; element 2 non-harmonic for some "
	       "preload pair in %d of them, pulsating in %d\n",
	       n, kept, min_ok, with_nh, with_pu);
	return 0;
}

/* --build-scan N: the rig given by --set (geometry, masses, supplies of a
 * Section 4.4 law), with N chamber-1 builds drawn at random: face radius
 * rk1, displacing radius ra1, throttle radius r1 and preload lt1 of element
 * 1, preload lt2 of element 2 (Section 4.4 gives none of them), and with
 * --mtot M the split m1 + m2 = M.  The shared constants stay those of the
 * rig, so Table 1 is unaffected (printed once).  Each set runs 4 s with the
 * link; a set whose element 2 (the working body) is non-harmonic or
 * pulsating is run again over 8 s and without the link (independent
 * frequencies) and printed.  With --spread S the builds (and m1) are drawn
 * within a factor 1 +- S of the values given by --set instead: how robust a
 * law is to the build.  --piston ties ra1 to rk1 (a plain piston, whose
 * displacing face is its pressure face).  docs/model.md, Section 7.2. */
struct build_dim {
	const char *key;
	double lo, hi;
};
static const struct build_dim build_dims[] = {
	{ "rk1", 0.020, 0.040 }, { "ra1", 0.010, 0.030 }, { "r1", 0.0008, 0.003 },
	{ "lt1", 0.0, 0.040 },	 { "lt2", 0.0, 0.025 },
};
#define NBUILD (int)(sizeof(build_dims) / sizeof(build_dims[0]))

static int fit_build_scan(const struct plant_rig *rig, int n, uint64_t seed, double mtot,
			  double spread, int piston)
{
	struct calib_result res;
	int nok = 0, count[WAVE_PULSATING + 1] = { 0 }, kept_nh = 0, kept_pu = 0;
	double u[MODEL_NU];
	if (plant_calib_eval(&rig->p, INTEG_RK4, CALIB_DURATION, &res) == 0)
		plant_calib_cost(&res, &nok);
	printf("shared constants of the rig: Table 1 %d/16\n", nok);
	plant_rig_supply(rig, u);
	for (int s = 0; s < n; s++) {
		struct model_params p = rig->p;
		double v[NBUILD + 1];
		for (int d = 0; d < NBUILD; d++) {
			double u01 = fit_uniform(&seed);
			if (spread > 0.0) {
				model_param_get(&rig->p, build_dims[d].key, &v[d]);
				v[d] *= 1.0 + spread * (2.0 * u01 - 1.0);
			} else
				v[d] =
				    build_dims[d].lo + u01 * (build_dims[d].hi - build_dims[d].lo);
			model_param_set(&p, build_dims[d].key, v[d]);
		}
		if (piston) {
			v[1] = v[0];
			p.ch[0].ra = v[0];
		}
		v[NBUILD] = p.ch[0].m;
		if (mtot > 0.0 && spread > 0.0) {
			v[NBUILD] *= 1.0 + spread * (2.0 * fit_uniform(&seed) - 1.0);
			p.ch[0].m = v[NBUILD];
			p.ch[1].m = mtot - v[NBUILD];
		} else if (mtot > 0.0) {
			/* The stand's element 1 weighs 83 g (Section 3); at most half
			 * the total. */
			v[NBUILD] = 0.083 + fit_uniform(&seed) * (0.5 * mtot - 0.083);
			p.ch[0].m = v[NBUILD];
			p.ch[1].m = mtot - v[NBUILD];
		}
		struct wave_result w[2], l[2], f[2];
		if (plant_measure(&p, u, 4.0, INTEG_RK4, w) < 0)
			continue;
		count[w[1].law]++;
		if (w[1].law != WAVE_NON_HARMONIC && w[1].law != WAVE_PULSATING)
			continue;
		struct model_params q = p;
		q.c3 = q.k3 = 0.0;
		if (plant_measure(&p, u, 8.0, INTEG_RK4, l) < 0 ||
		    plant_measure(&q, u, 4.0, INTEG_RK4, f) < 0)
			continue;
		int kept = l[1].law == w[1].law;
		kept_nh += kept && w[1].law == WAVE_NON_HARMONIC;
		kept_pu += kept && w[1].law == WAVE_PULSATING;
		printf("set %d:", s);
		for (int d = 0; d < NBUILD; d++)
			printf(" --set %s=%.5g", build_dims[d].key, v[d]);
		if (mtot > 0.0)
			printf(" --set m1=%.5g --set m2=%.5g", v[NBUILD], mtot - v[NBUILD]);
		printf("\n  4 s: element 2 %s f %.2f Hz A %.2f mm THD %.2f AM %.2f, element 1 %s; "
		       "8 s: element 2 %s THD %.2f AM %.2f%s; alone f1 %.1f (%s) f2 %.1f Hz (%s)\n",
		       wave_law_name(w[1].law), w[1].f, w[1].a * 1e3, w[1].thd, w[1].am,
		       wave_law_name(w[0].law), wave_law_name(l[1].law), l[1].thd, l[1].am,
		       kept ? "" : " (not kept)", f[0].f_raw, wave_law_name(f[0].law), f[1].f_raw,
		       wave_law_name(f[1].law));
	}
	printf("build scan: %d sets; element 2 after 4 s: idle %d, air cushion %d, harmonic %d, "
	       "non-harmonic %d, pulsating %d; the same law after 8 s: non-harmonic %d, "
	       "pulsating %d\n",
	       n, count[WAVE_IDLE], count[WAVE_AIR_CUSHION], count[WAVE_HARMONIC],
	       count[WAVE_NON_HARMONIC], count[WAVE_PULSATING], kept_nh, kept_pu);
	return 0;
}

static int fit_usage(void)
{
	fprintf(
	    stderr,
	    "usage: vibro-plant fit [--samples N] [--iter N] [--seed S] "
	    "[--laws] [--targets [--local SD] [--hold W]] [--freeze DIM]... [--gauge]\n"
	    "                       [--explore N]\n"
	    "                       [--preload-grid N [--sigma S] [--min-ok K]]\n"
	    "                       [--build-scan N [--mtot KG] [--spread S] [--piston]] [--set "
	    "KEY=VALUE]...\n"
	    "  searches the shared constants against Table 1 rows 1-4 (docs/model.md)\n");
	return 2;
}

int plant_fit_main(int argc, char **argv)
{
	struct plant_rig rig;
	int samples = 200, iters = 150, explore = 0, pgrid = 0, min_ok = 14, bscan = 0, piston = 0;
	double sigma = 0.25, mtot = 0.0, spread = 0.0, local = 0.0;
	uint64_t seed = 7;
	plant_rig_default(&rig);
	for (int i = 1, ra; i < argc; i++) {
		if (strcmp(argv[i], "--samples") == 0 && i + 1 < argc)
			samples = atoi(argv[++i]);
		else if (strcmp(argv[i], "--iter") == 0 && i + 1 < argc)
			iters = atoi(argv[++i]);
		else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc)
			seed = (uint64_t)strtoull(argv[++i], NULL, 10) | 1u;
		else if (strcmp(argv[i], "--laws") == 0)
			fit_laws = 1;
		else if (strcmp(argv[i], "--targets") == 0)
			fit_targets = 1;
		else if (strcmp(argv[i], "--hold") == 0 && i + 1 < argc)
			fit_hold = atof(argv[++i]);
		else if (strcmp(argv[i], "--local") == 0 && i + 1 < argc)
			local = atof(argv[++i]);
		else if (strcmp(argv[i], "--freeze") == 0 && i + 1 < argc) {
			if (fit_freeze(argv[++i]) < 0)
				return 2;
		} else if (strcmp(argv[i], "--gauge") == 0)
			plant_calib_set_gauge(1);
		else if (strcmp(argv[i], "--explore") == 0 && i + 1 < argc)
			explore = atoi(argv[++i]);
		else if (strcmp(argv[i], "--preload-grid") == 0 && i + 1 < argc)
			pgrid = atoi(argv[++i]);
		else if (strcmp(argv[i], "--sigma") == 0 && i + 1 < argc)
			sigma = atof(argv[++i]);
		else if (strcmp(argv[i], "--min-ok") == 0 && i + 1 < argc)
			min_ok = atoi(argv[++i]);
		else if (strcmp(argv[i], "--build-scan") == 0 && i + 1 < argc)
			bscan = atoi(argv[++i]);
		else if (strcmp(argv[i], "--mtot") == 0 && i + 1 < argc)
			mtot = atof(argv[++i]);
		else if (strcmp(argv[i], "--spread") == 0 && i + 1 < argc)
			spread = atof(argv[++i]);
		else if (strcmp(argv[i], "--piston") == 0)
			piston = 1;
		else if ((ra = plant_rig_arg(&rig, argc, argv, &i)) <= 0)
			return ra < 0 ? 2 : fit_usage();
	}
	fit_dims_for(&rig.p);
	if (explore > 0)
		return fit_explore(&rig.p, explore, seed);
	if (pgrid > 0)
		return fit_preload_grid(&rig.p, pgrid, seed, sigma, min_ok);
	if (bscan > 0)
		return fit_build_scan(&rig, bscan, seed, mtot, spread, piston);
	double best[NDIM_MAX], z[NDIM_MAX], fbest;
	int nok;
	/* Start from the current defaults, mapped into the cube. */
	for (int d = 0; d < NDIM; d++) {
		double v;
		model_param_get(&rig.p, fit_dims[d].key[0], &v);
		best[d] = (v - fit_dims[d].lo) / (fit_dims[d].hi - fit_dims[d].lo);
	}
	fbest = fit_cost(&rig.p, best, &nok);
	fit_print("start", best, fbest, nok);
	double start[NDIM_MAX];
	memcpy(start, best, sizeof(start));
	for (int s = 0; s < samples; s++) {
		/* --local SD: around the start (normal, SD of each range), where
		 * Table 1 still holds; else uniform over the whole box. */
		for (int d = 0; d < NDIM; d++)
			z[d] =
			    local > 0.0 ? start[d] + local * fit_gauss(&seed) : fit_uniform(&seed);
		double f = fit_cost(&rig.p, z, &nok);
		if (f < fbest) {
			fbest = f;
			memcpy(best, z, sizeof(z));
			fit_print("sample", best, fbest, nok);
		}
	}
	fit_simplex(&rig.p, best, &fbest, iters);
	fit_cost(&rig.p, best, &nok);
	fit_print("best", best, fbest, nok);
	return 0;
}
