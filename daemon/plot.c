/* plot.c — `vibroctl plot` (see plot.h).  An offline tool: it reads whole
 * files into memory, writes gnuplot data files next to the PNGs and runs
 * gnuplot once. */
#include "daemon/plot.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define FS_ADC	   2000.0 /* the ADC node's default rate (only for spacing samples) */
#define SETTLE_S   1.0	  /* a mode's first second is its transition: not scored */
#define N_GROUPS   8
#define LAG_MAX_MS 20
#define LAG_STEP_S 1e-4

struct tick {
	double t, pk[2], late;
	int group;  /* index into groups[], -1: not scored (idle, ramping, fault) */
	bool stale; /* the recorder's stale flag: a held estimate, not scored */
	char mode[24], regime[16];
};

struct sample {
	double t;
	unsigned chan;
	double a;
};

struct truth {
	double t, x[2], pk[2], p[2];
};

struct vec {
	void *p;
	size_t n, cap, sz;
};

static void *vec_push(struct vec *v)
{
	if (v->n == v->cap) {
		size_t cap = v->cap ? 2 * v->cap : 1024;
		void *p = realloc(v->p, cap * v->sz);
		if (!p) {
			fprintf(stderr, "vibroctl plot: out of memory\n");
			exit(1);
		}
		v->p = p;
		v->cap = cap;
	}
	return (char *)v->p + v->sz * v->n++;
}

struct plot {
	const struct proto_config *cfg;
	struct vec ticks, samples, truth;
	struct vec status; /* ticks from the status frames of the logs */
	struct proto_status_mode sm;
	char groups[N_GROUPS][40];
	int n_groups;
	bool spec_ok[8]; /* per spec_regimes[]: a spectrum was computed */
	double t0;	 /* first frame of the logs (replay CSVs count from it) */
	bool have_t0;
};

/* ---- reading ------------------------------------------------------------------ */

static int group_of(struct plot *p, const char *mode, const char *law)
{
	char g[40];
	if (!strcmp(mode, "IDLE") || !strcmp(mode, "RAMPING") || !strcmp(mode, "FAULT") ||
	    !strcmp(mode, "STOPPING"))
		return -1;
	if (!strcmp(mode, "AUTOVIBRATION"))
		snprintf(g, sizeof(g), "%s:%s", mode,
			 !strcmp(law, "2") || !strcmp(law, "non_harmonic") ? "non_harmonic"
									   : "harmonic");
	else
		snprintf(g, sizeof(g), "%s", mode);
	for (int i = 0; i < p->n_groups; i++)
		if (!strcmp(p->groups[i], g))
			return i;
	if (p->n_groups == N_GROUPS)
		return -1;
	snprintf(p->groups[p->n_groups], sizeof(p->groups[0]), "%s", g);
	return p->n_groups++;
}

/* Column index of name in a CSV header, -1 when absent. */
static int col(char *const *cols, int n, const char *name)
{
	for (int i = 0; i < n; i++)
		if (!strcmp(cols[i], name))
			return i;
	return -1;
}

static int split(char *line, char **cols, int max)
{
	int n = 0;
	line[strcspn(line, "\r\n")] = '\0';
	for (char *s = line; n < max;) {
		cols[n++] = s;
		char *c = strchr(s, ',');
		if (!c)
			break;
		*c = '\0';
		s = c + 1;
	}
	return n;
}

static int read_csv(struct plot *p, const char *path, FILE *fp)
{
	char line[1024], head[1024], *h[40], *c[40];
	if (!fgets(head, sizeof(head), fp))
		return 0;
	int nh = split(head, h, 40);
	int it = col(h, nh, "t_unix"), its = col(h, nh, "t_s"), im = col(h, nh, "mode");
	int il = col(h, nh, "law"), ip1 = col(h, nh, "pk1_pa"), ip2 = col(h, nh, "pk2_pa");
	int ilate = col(h, nh, "late_s"), ir = col(h, nh, "regime"), ist = col(h, nh, "stale");
	if ((it < 0 && its < 0) || im < 0 || ip1 < 0 || ip2 < 0) {
		fprintf(stderr,
			"vibroctl plot: %s: not a recorder CSV (t_unix, mode, pk1_pa, pk2_pa) "
			"nor a vibrod --replay --out CSV (t_s, ...)\n",
			path);
		return -1;
	}
	if (it < 0 && !p->have_t0) {
		fprintf(stderr,
			"vibroctl plot: %s counts time from the first frame (t_s): give the "
			"candump log it was replayed from before it\n",
			path);
		return -1;
	}
	while (fgets(line, sizeof(line), fp)) {
		int n = split(line, c, 40);
		if (n < nh)
			continue; /* a last line cut by a SIGKILL */
		struct tick *k = vec_push(&p->ticks);
		k->t = it >= 0 ? atof(c[it]) : atof(c[its]) + p->t0;
		/* strtod reads the recorder's "nan" (no estimate yet) as NaN */
		k->pk[0] = strtod(c[ip1], NULL) - 1e5;
		k->pk[1] = strtod(c[ip2], NULL) - 1e5;
		k->late = ilate >= 0 ? atof(c[ilate]) : 0;
		k->stale = ist >= 0 && atoi(c[ist]) != 0;
		k->group = group_of(p, c[im], il >= 0 ? c[il] : "");
		if (!isfinite(k->pk[0]) || !isfinite(k->pk[1]))
			k->group = -1; /* not scored */
		snprintf(k->mode, sizeof(k->mode), "%s", c[im]);
		snprintf(k->regime, sizeof(k->regime), "%s", ir >= 0 ? c[ir] : "unknown");
	}
	return 0;
}

/* A plain candump log has no tick CSV: vibrod's own status frames (10 Hz)
 * stand in for it, the estimate each carried with the last STATUS_MODE. */
static void status_tick(struct plot *p, double t, const struct proto_status_pressure *sp)
{
	struct tick *k = vec_push(&p->status);
	const struct proto_status_mode *m = &p->sm;
	char law[4];
	snprintf(law, sizeof(law), "%u", m->law);
	k->t = t;
	k->pk[0] = sp->pk1_pa;
	k->pk[1] = sp->pk2_pa;
	k->late = 0;
	k->stale = false; /* a status frame carries no flag of its own here */
	snprintf(k->mode, sizeof(k->mode), "%s",
		 m->mode <= PROTO_MODE_STOPPING ? proto_mode_name(m->mode) : "FAULT");
	snprintf(k->regime, sizeof(k->regime), "%s",
		 m->regime < PROTO_RG_COUNT ? proto_regime_name(m->regime) : "unknown");
	k->group = group_of(p, k->mode, law);
}

static int read_log(struct plot *p, const char *path, FILE *fp)
{
	char line[512];
	struct proto_candump rec;
	struct proto_event ev;
	while (fgets(line, sizeof(line), fp)) {
		const char *why;
		if (proto_candump_parse(line, &rec, &why) != PROTO_OK || !rec.has_time)
			continue;
		double t = (double)rec.sec + rec.usec * 1e-6;
		if (!p->have_t0) {
			p->t0 = t;
			p->have_t0 = true;
		}
		if (proto_decode(p->cfg, &rec.frame, rec.fd, &ev) < 0)
			continue;
		if (ev.frame == PROTO_F_STATUS_MODE)
			p->sm = ev.u.status_mode;
		if (ev.frame == PROTO_F_STATUS_PRESSURE)
			status_tick(p, t, &ev.u.status_pressure);
		if (ev.kind != PROTO_K_ADC)
			continue;
		const struct proto_adc *a = &ev.u.adc;
		/* The frame leaves with its last sample: earlier ones are older. */
		unsigned inst = 0;
		for (unsigned i = 0; i < a->n; i++)
			inst += i == 0 || a->chan[i] <= a->chan[i - 1];
		unsigned k = 0;
		for (unsigned i = 0; i < a->n; i++) {
			k += i == 0 || a->chan[i] <= a->chan[i - 1];
			struct sample *s = vec_push(&p->samples);
			s->t = t - (double)(inst - k) / FS_ADC;
			s->chan = a->chan[i];
			s->a = a->accel[i];
		}
	}
	(void)path;
	return 0;
}

static int read_trace(struct plot *p, const char *path)
{
	FILE *fp = fopen(path, "re");
	char line[1024], head[1024], *h[40], *c[40];
	if (!fp || !fgets(head, sizeof(head), fp)) {
		fprintf(stderr, "vibroctl plot: --trace %s: %s\n", path,
			fp ? "empty" : strerror(errno));
		if (fp)
			fclose(fp);
		return -1;
	}
	int nh = split(head, h, 40);
	int it = col(h, nh, "t_unix"), ix1 = col(h, nh, "x1_m"), ix2 = col(h, nh, "x2_m");
	int ip[2] = { col(h, nh, "pk1_pa"), col(h, nh, "pk2_pa") };
	int is[2] = { col(h, nh, "p1_pa"), col(h, nh, "p2_pa") };
	if (it < 0 || ix1 < 0 || ix2 < 0 || ip[0] < 0 || ip[1] < 0 || is[0] < 0 || is[1] < 0) {
		fprintf(stderr, "vibroctl plot: --trace %s: not a vibro-plant bus --trace file\n",
			path);
		fclose(fp);
		return -1;
	}
	while (fgets(line, sizeof(line), fp)) {
		if (split(line, c, 40) < nh)
			continue;
		struct truth *r = vec_push(&p->truth);
		r->t = atof(c[it]);
		r->x[0] = atof(c[ix1]);
		r->x[1] = atof(c[ix2]);
		for (int k = 0; k < 2; k++) {
			r->pk[k] = atof(c[ip[k]]) - 1e5;
			r->p[k] = atof(c[is[k]]) - 1e5;
		}
	}
	fclose(fp);
	return 0;
}

/* ---- scoring ---------------------------------------------------------------------- */

/* The truth at time t, linear between trace rows; false outside the trace. */
static bool truth_at(const struct plot *p, double t, struct truth *out)
{
	const struct truth *r = p->truth.p;
	size_t n = p->truth.n, lo = 0, hi = n;
	if (n < 2 || t < r[0].t || t > r[n - 1].t)
		return false;
	while (hi - lo > 1) {
		size_t m = (lo + hi) / 2;
		if (r[m].t <= t)
			lo = m;
		else
			hi = m;
	}
	size_t j = lo + 1 < n ? lo + 1 : lo;
	double w = r[j].t > r[lo].t ? (t - r[lo].t) / (r[j].t - r[lo].t) : 0;
	for (int k = 0; k < 2; k++) {
		out->pk[k] = r[lo].pk[k] + w * (r[j].pk[k] - r[lo].pk[k]);
		out->p[k] = r[lo].p[k] + w * (r[j].p[k] - r[lo].p[k]);
		out->x[k] = r[lo].x[k] + w * (r[j].x[k] - r[lo].x[k]);
	}
	out->t = t;
	return true;
}

/* Rows scored: in a mode of a group, SETTLE_S after the mode began. */
static void mark_settled(struct plot *p, bool *use)
{
	struct tick *k = p->ticks.p;
	double since = 0;
	for (size_t i = 0; i < p->ticks.n; i++) {
		if (i == 0 || k[i].group != k[i - 1].group)
			since = k[i].t;
		use[i] = k[i].group >= 0 && k[i].t - since >= SETTLE_S;
	}
}

struct score {
	double se[2], sup[2];
	size_t n, stale; /* scored; held by the recorder's stale flag, not scored */
};

/* Modes whose pressures swing: the only ones a lag can be read from. */
static bool vibrating(const struct plot *p, int group)
{
	return group >= 0 && (!strncmp(p->groups[group], "AUTOVIBRATION", 13) ||
			      !strcmp(p->groups[group], "PULSATING"));
}

/* group: one group, -1 all, -2 the vibrating ones. */
static void score(struct plot *p, const bool *use, double lag, int group, struct score *s)
{
	const struct tick *k = p->ticks.p;
	memset(s, 0, sizeof(*s));
	for (size_t i = 0; i < p->ticks.n; i++) {
		struct truth tr;
		if (!use[i] || (group >= 0 && k[i].group != group) ||
		    (group == -2 && !vibrating(p, k[i].group)) || !truth_at(p, k[i].t - lag, &tr))
			continue;
		/* A held estimate (its frames not read yet, carried too far) is
		 * no estimate of the chamber then: vibrod flagged it. */
		if (k[i].stale) {
			s->stale++;
			continue;
		}
		for (int c = 0; c < 2; c++) {
			double d = k[i].pk[c] - tr.pk[c];
			s->se[c] += d * d;
			s->sup[c] += tr.p[c];
		}
		s->n++;
	}
}

static double pct(const struct score *s, int c)
{
	return s->n && s->sup[c] > 0
		   ? 100.0 * sqrt(s->se[c] / (double)s->n) / (s->sup[c] / (double)s->n)
		   : NAN;
}

/* The lag (estimate behind truth, s) with the least squared error over
 * the vibrating modes, per chamber, in LAG_STEP_S steps (the demo's goal
 * is 1 ms: steps well below it). */
static void best_lags(struct plot *p, const bool *use, double lag[2])
{
	double best_se[2] = { INFINITY, INFINITY };
	int n = (int)lround(LAG_MAX_MS * 1e-3 / LAG_STEP_S);
	lag[0] = lag[1] = 0;
	for (int l = -n; l <= n; l++) {
		struct score s;
		score(p, use, l * LAG_STEP_S, -2, &s);
		for (int c = 0; c < 2; c++)
			if (s.n && s.se[c] < best_se[c]) {
				best_se[c] = s.se[c];
				lag[c] = l * LAG_STEP_S;
			}
	}
}

/* ---- plots ------------------------------------------------------------------------- */

static FILE *data(const char *dir, const char *name)
{
	char path[512];
	snprintf(path, sizeof(path), "%s/%s", dir, name);
	FILE *fp = fopen(path, "we");
	if (!fp)
		fprintf(stderr, "vibroctl plot: %s: %s\n", path, strerror(errno));
	return fp;
}

static const char *const spec_regimes[] = { "air_cushion", "harmonic", "non_harmonic",
					    "pulsating" };
#define N_SPEC (sizeof(spec_regimes) / sizeof(spec_regimes[0]))

/* The longest run of ticks in which the observer saw regime rg: [*a, *b]. */
static bool regime_span(const struct plot *p, const char *rg, double *a, double *b)
{
	const struct tick *k = p->ticks.p;
	double best = 0, s0 = 0;
	bool in = false;
	for (size_t i = 0; i <= p->ticks.n; i++) {
		bool m = i < p->ticks.n && !strcmp(k[i].regime, rg);
		if (m && !in)
			s0 = k[i].t;
		if (!m && in && k[i - 1].t - s0 > best) {
			best = k[i - 1].t - s0;
			*a = s0;
			*b = k[i - 1].t;
		}
		in = m;
	}
	return best > 0.2;
}

/* Amplitude spectrum of channel chan over the longest stretch the
 * observer classified as regime rg, up to 150 Hz: a direct DFT of at most
 * 4096 samples, a few million operations.  Returns whether there was one. */
static bool spectrum(struct plot *p, const char *rg, unsigned chan, FILE *out)
{
	double a = 0, b = 0;
	bool ok = false;
	const struct sample *s = p->samples.p;
	double *x = malloc(4096 * sizeof(double)), mean = 0;
	size_t n = 0;
	if (x && regime_span(p, rg, &a, &b))
		for (size_t i = 0; i < p->samples.n && n < 4096; i++)
			if (s[i].chan == chan && s[i].t >= a && s[i].t <= b)
				mean += (x[n++] = s[i].a);
	if (n >= 256) {
		ok = true;
		mean /= (double)n;
		for (size_t f = 1; (double)f * FS_ADC / (double)n <= 150; f++) {
			double re = 0, im = 0;
			for (size_t i = 0; i < n; i++) {
				double ph = 2 * M_PI * (double)f * (double)i / (double)n;
				re += (x[i] - mean) * cos(ph);
				im += (x[i] - mean) * sin(ph);
			}
			fprintf(out, "%g %g\n", (double)f * FS_ADC / (double)n,
				2 * hypot(re, im) / (double)n);
		}
	} else {
		fprintf(out, "1 0\n");
	}
	fprintf(out, "\n\n");
	free(x);
	return ok;
}

static int mode_level(const char *m)
{
	int v = proto_mode_from_name(m);
	return v < 0 ? -1 : v;
}

static int regime_level(const char *r)
{
	int v = proto_regime_from_name(r);
	return v < 0 ? 0 : v;
}

static void write_data(struct plot *p, const char *dir)
{
	FILE *f = data(dir, "plot-ticks.dat");
	const struct tick *k = p->ticks.p;
	double t0 = p->ticks.n ? k[0].t : 0;
	for (size_t i = 0; f && i < p->ticks.n; i++)
		fprintf(f, "%.6f %.3f %.3f %d %d %g\n", k[i].t - t0, k[i].pk[0] / 1e3,
			k[i].pk[1] / 1e3, mode_level(k[i].mode), regime_level(k[i].regime),
			k[i].late * 1e3);
	if (f)
		fclose(f);
	f = data(dir, "plot-truth.dat");
	const struct truth *r = p->truth.p;
	for (size_t i = 0; f && i < p->truth.n; i++)
		fprintf(f, "%.6f %.4f %.4f %.3f %.3f\n", r[i].t - t0, r[i].x[0] * 1e3,
			r[i].x[1] * 1e3, r[i].pk[0] / 1e3, r[i].pk[1] / 1e3);
	if (f)
		fclose(f);
	f = data(dir, "plot-accel.dat");
	const struct sample *s = p->samples.p;
	/* One block per channel (gnuplot index 0, 1): lines join within one. */
	for (unsigned ch = 0; f && ch < 2; ch++) {
		for (size_t i = 0; i < p->samples.n; i++)
			if (s[i].chan == ch)
				fprintf(f, "%.6f %g\n", s[i].t - t0, s[i].a);
		fprintf(f, "\n\n");
	}
	if (f)
		fclose(f);
	f = data(dir, "plot-spectrum.dat");
	for (size_t g = 0; f && g < N_SPEC; g++)
		p->spec_ok[g] = spectrum(p, spec_regimes[g], 1, f);
	if (f)
		fclose(f);
}

/* A zoom window of 0.4 s in the middle of the harmonic autovibration (or
 * of the first scored mode). */
static double zoom_start(const struct plot *p, const bool *use)
{
	const struct tick *k = p->ticks.p;
	double a = NAN, b = NAN;
	for (int pass = 0; pass < 2 && isnan(a); pass++)
		for (size_t i = 0; i < p->ticks.n; i++)
			if (use[i] && (pass || strstr(p->groups[k[i].group], ":harmonic"))) {
				a = isnan(a) ? k[i].t : a;
				b = k[i].t;
			}
	return isnan(a) ? 0 : (a + b) / 2 - 0.2 - (p->ticks.n ? k[0].t : 0);
}

static int run_gnuplot(struct plot *p, const char *dir, const bool *use, const char *label)
{
	char path[512];
	snprintf(path, sizeof(path), "%s/plot.gp", dir);
	FILE *g = fopen(path, "we");
	if (!g)
		return -1;
	bool truth = p->truth.n > 0;
	double z = zoom_start(p, use);
	fprintf(g,
		"set terminal pngcairo size 1100,550 font \",10\" noenhanced\n"
		"set grid\nset xlabel \"t [s] from the first tick\"\ncd \"%s\"\n",
		dir);
	fprintf(g,
		"set output \"motion.png\"\nset multiplot layout %d,1\n"
		"set title \"Acceleration as the ADC node sent it\"\nset ylabel \"m/s^2\"\n"
		"set key outside right top\n"
		"plot \"plot-accel.dat\" index 0 u 1:2 w l t \"channel 0 (element 1)\", "
		"\"\" index 1 u 1:2 w l t \"channel 1 (working body)\"\n",
		truth ? 2 : 1);
	if (truth)
		fprintf(g,
			"set title \"Lift, the plant's truth\"\nset ylabel \"mm\"\n"
			"plot \"plot-truth.dat\" u 1:2 w l t \"x1 (element 1)\", \"\" u 1:3 w l t "
			"\"x2 (working body)\"\n");
	fprintf(g, "unset multiplot\nset key default\n");
	fprintf(g,
		"set terminal pngcairo size 1100,900 font \",10\" noenhanced\n"
		"set output \"pressures.png\"\nset multiplot layout 2,1\n"
		"set title \"Chamber pressures: vibrod's estimate at each tick%s\"\n"
		"set ylabel \"gauge pressure [kPa]\"\nset key outside right top\n",
		truth ? " vs the plant's truth, aligned on bus time" : "");
	if (label[0])
		fprintf(g, "set label 1 \"%s\" at graph 0.01, graph 0.97 front font \",9\"\n",
			label);
	const char *tr = truth ? "\"plot-truth.dat\" u 1:4 w l lc rgb \"#9ecae1\" t \"P_k1 true\", "
				 "\"plot-truth.dat\" u 1:5 w l lc rgb \"#fdae6b\" t \"P_k2 true\", "
			       : "";
	fprintf(g,
		"plot %s\"plot-ticks.dat\" u 1:2 w l lc rgb \"#08519c\" t \"P_k1 estimated\", "
		"\"\" u 1:3 w l lc rgb \"#a63603\" t \"P_k2 estimated\"\n"
		"unset label 1\nset title \"... 0.4 s of it\"\nset xrange [%g:%g]\nreplot\n"
		"unset multiplot\nset xrange [*:*]\nset key default\n",
		tr, z, z + 0.4);
	fprintf(g,
		"set terminal pngcairo size 1100,550 font \",10\" noenhanced\n"
		"set output \"spectrum.png\"\n"
		"set title \"Acceleration spectrum of the working body (channel 1) in each regime "
		"the observer saw (its longest stretch)\"\n"
		"set xlabel \"f [Hz]\"\nset ylabel \"amplitude [m/s^2]\"\nset logscale y\nplot ");
	int np = 0;
	for (size_t i = 0; i < N_SPEC; i++)
		if (p->spec_ok[i])
			fprintf(
			    g,
			    "%s\"plot-spectrum.dat\" index %zu u 1:($2>1e-4?$2:1e-4) w l lw 1.5 "
			    "t \"%s\"",
			    np++ ? ", " : "", i, spec_regimes[i]);
	if (!np)
		fprintf(g, "1/0 t \"no regime long enough\"");
	fprintf(g, "\nunset logscale y\n");
	fprintf(g,
		"set terminal pngcairo size 1100,700 font \",10\" noenhanced\n"
		"set output \"modes.png\"\nset lmargin 20\nset multiplot layout 2,1\n"
		"set title \"Mode vibrod ran (STATUS_MODE)\"\nset xlabel \"\"\nset ylabel \"\"\n"
		"set ytics (\"IDLE\" 0, \"AIR_CUSHION\" 1, \"AUTOVIBRATION\" 2, \"PULSATING\" 3, "
		"\"AIR_CUSHION_HIGH\" 4, \"RAMPING\" 5, \"FAULT\" 6, \"STOPPING\" 7)\n"
		"set yrange [-0.5:7.5]\n"
		"plot \"plot-ticks.dat\" u 1:4 w steps lw 2 notitle\n"
		"set title \"Regime its observer saw\"\nset xlabel \"t [s] from the first tick\"\n"
		"set ytics (\"unknown\" 0, \"rest\" 1, \"air_cushion\" 2, \"harmonic\" 3, "
		"\"non_harmonic\" 4, \"pulsating\" 5)\nset yrange [-0.5:5.5]\n"
		"plot \"plot-ticks.dat\" u 1:5 w steps lw 2 lc 2 notitle\n"
		"unset multiplot\nunset lmargin\nset ytics auto\nset autoscale y\n"
		"set terminal pngcairo size 1100,550 font \",10\" noenhanced\n");
	fprintf(g,
		"set output \"lateness.png\"\nset title \"How late the control ticks ran\"\n"
		"set xlabel \"lateness [ms] (0.05 ms bins)\"\nset ylabel \"ticks\"\n"
		"set logscale y\nset yrange [0.5:*]\nset boxwidth 0.05\nset style fill solid 0.6\n"
		"bin(x) = 0.05 * floor(x / 0.05) + 0.025\n"
		"plot \"plot-ticks.dat\" u (bin($6)):(1) smooth frequency w boxes t \"ticks\"\n");
	fclose(g);
	char cmd[600];
	snprintf(cmd, sizeof(cmd), "gnuplot \"%s\"", path);
	int rc = system(cmd);
	if (rc != 0)
		fprintf(stderr, "vibroctl plot: gnuplot failed on %s (is gnuplot-nox installed?)\n",
			path);
	return rc == 0 ? 0 : -1;
}

/* ---- main -------------------------------------------------------------------------- */

static int usage(void)
{
	fprintf(stderr, "usage: vibroctl plot [-o DIR] [--trace TRACE.csv] [--no-plots] FILE...\n"
			"  FILE: recorder .log (candump) and .csv files, or vibrod --replay "
			"--out CSVs after their log\n");
	return 2;
}

static int read_inputs(struct plot *p, int argc, char **argv)
{
	for (int i = 1; i < argc; i++) {
		if (argv[i][0] == '-') {
			i += strcmp(argv[i], "--no-plots") != 0;
			continue;
		}
		FILE *fp = fopen(argv[i], "re");
		if (!fp) {
			fprintf(stderr, "vibroctl plot: %s: %s\n", argv[i], strerror(errno));
			return -1;
		}
		size_t l = strlen(argv[i]);
		int rc = l > 4 && !strcmp(argv[i] + l - 4, ".csv") ? read_csv(p, argv[i], fp)
								   : read_log(p, argv[i], fp);
		fclose(fp);
		if (rc)
			return rc;
	}
	return 0;
}

static void report(struct plot *p, const bool *use, char *label, size_t len)
{
	size_t off = 0;
	label[0] = '\0';
	if (!p->truth.n)
		return;
	struct score s;
	for (int g = 0; g < p->n_groups; g++) {
		score(p, use, 0, g, &s);
		if (!s.n)
			continue;
		printf("rmse %-28s P_k1 %5.2f %%  P_k2 %5.2f %% of gauge supply (%zu ticks",
		       p->groups[g], pct(&s, 0), pct(&s, 1), s.n);
		if (s.stale)
			printf("; %zu stale, not scored", s.stale);
		printf(")\n");
		off += (size_t)snprintf(label + off, off < len ? len - off : 0,
					"%s%s: P_k1 %.1f %%, P_k2 %.1f %%", off ? "\\n" : "",
					p->groups[g], pct(&s, 0), pct(&s, 1));
	}
	struct score v;
	score(p, use, 0, -2, &v);
	if (v.n < 500) {
		printf("lag: no vibrating mode long enough to align on\n");
		return;
	}
	double lag[2];
	best_lags(p, use, lag);
	double l1 = lag[0], l2 = lag[1];
	printf(
	    "lag of the estimate behind the truth that fits best: P_k1 %+.2f ms, P_k2 %+.2f ms\n",
	    l1 * 1e3, l2 * 1e3);
	if (off < len)
		snprintf(label + off, len - off,
			 "%sRMSE in %% of gauge supply; best lag %+.1f/%+.1f ms", off ? "\\n" : "",
			 l1 * 1e3, l2 * 1e3);
}

int plot_main(const struct proto_config *cfg, int argc, char **argv)
{
	static struct plot p;
	const char *dir = ".", *trace = NULL;
	bool plots = true;
	p.cfg = cfg;
	p.ticks.sz = sizeof(struct tick);
	p.samples.sz = sizeof(struct sample);
	p.truth.sz = sizeof(struct truth);
	p.status.sz = sizeof(struct tick);
	int files = 0;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "-o") && i + 1 < argc)
			dir = argv[++i];
		else if (!strcmp(argv[i], "--trace") && i + 1 < argc)
			trace = argv[++i];
		else if (!strcmp(argv[i], "--no-plots"))
			plots = false;
		else if (argv[i][0] == '-')
			return usage();
		else
			files++;
	}
	if (!files)
		return usage();
	if (read_inputs(&p, argc, argv) || (trace && read_trace(&p, trace)))
		return 1;
	if (!p.ticks.n && p.status.n) {
		printf("no tick CSV: the estimates and modes of vibrod's status frames (%zu)\n",
		       p.status.n);
		p.ticks = p.status;
		p.status = (struct vec){ 0 };
	}
	if (!p.ticks.n) {
		fprintf(stderr, "vibroctl plot: no tick rows and no status frames (give the "
				"recorder's .csv, or a log with vibrod's frames)\n");
		return 1;
	}
	bool *use = calloc(p.ticks.n, sizeof(bool));
	if (!use)
		return 1;
	mark_settled(&p, use);
	char label[1024];
	report(&p, use, label, sizeof(label));
	int rc = 0;
	if (plots) {
		mkdir(dir, 0755);
		write_data(&p, dir);
		rc = run_gnuplot(&p, dir, use, label);
	}
	free(use);
	return rc ? 1 : 0;
}
