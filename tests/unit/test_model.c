/* test_model.c — the vibroactuator model, its parameter table, the
 * integrators, the calibration against Table 1 and the laws of Section 4.4. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "model/integrate.h"
#include "model/model.h"
#include "observer/waveform.h"
#include "model/model_rigs.h"

#define FS  2000.0
#define DUR 2.0
#define CAP 8100 /* up to 4 s at FS */
static double rec1[CAP], rec2[CAP], work[CAP];

#define assert_near(a, b, tol)                                                                     \
	do {                                                                                       \
		double a_ = (a), b_ = (b);                                                         \
		if (!(fabs(a_ - b_) <= (tol)))                                                     \
			fail_msg("%s = %.6g, expected %.6g +- %.3g", #a, a_, b_, (double)(tol));   \
	} while (0)

/* Run from rest at supply ratios (q1, q2) for dur seconds and analyse both
 * elements (over the last half, as vibro-plant run does). */
static void measure_for(const struct model_params *p, double q1, double q2, enum integ_method m,
			double dur, struct wave_result w[2])
{
	double u[MODEL_NU] = { q1 * MODEL_PA, q2 * MODEL_PA };
	struct integ_run r = { .method = m,
			       .h = INTEG_RT_STEP,
			       .dt = 1.0 / FS,
			       .duration = dur,
			       .rtol = 1e-8,
			       .x1 = rec1,
			       .x2 = rec2,
			       .cap = CAP };
	struct wave_limits lim = wave_limits_default();
	model_rest_state(r.x);
	assert_int_equal(integ_model_run(p, u, &r), 0);
	assert_int_equal(wave_analyse(rec1, r.n, FS, &lim, work, &w[0]), 0);
	assert_int_equal(wave_analyse(rec2, r.n, FS, &lim, work, &w[1]), 0);
}

static void measure(const struct model_params *p, double q1, double q2, enum integ_method m,
		    struct wave_result w[2])
{
	measure_for(p, q1, q2, m, DUR, w);
}

/* ---- parameter table ----------------------------------------------------- */
static void test_param_table_has_issue_keys(void **st)
{
	(void)st;
	static const char *keys[] = { "m1",  "m2",  "rk1", "rk2", "ra1", "ra2", "r1", "r2", "lk1",
				      "lk2", "lt1", "lt2", "c1",  "c2",	 "k1",	"k2", "c3", "k3" };
	struct model_params p = model_params_default();
	for (size_t i = 0; i < sizeof(keys) / sizeof(keys[0]); i++) {
		const struct model_param_desc *d = model_param_find(keys[i]);
		double v;
		if (!d)
			fail_msg("key %s missing from the parameter table", keys[i]);
		assert_int_equal(model_param_get(&p, keys[i], &v), 0);
		assert_near(v, d->def, 0.0);
	}
	for (size_t i = 0; i < model_param_count(); i++) {
		const struct model_param_desc *d = model_param_at(i);
		assert_true(d->min <= d->def && d->def <= d->max);
		assert_true(d->unit[0] != '\0' && d->doc[0] != '\0');
		assert_ptr_equal(model_param_find(d->key), d); /* keys are unique */
	}
	assert_null(model_param_at(model_param_count()));
}

static void test_param_set_checks_key_and_range(void **st)
{
	(void)st;
	struct model_params p = model_params_default();
	double v;
	assert_int_equal(model_param_set(&p, "nosuch", 1.0), -ENOENT);
	assert_int_equal(model_param_set(&p, "m1", -1.0), -ERANGE);
	assert_int_equal(model_param_set(&p, "m1", NAN), -ERANGE);
	assert_int_equal(model_param_set(&p, "m2", 2.5), 0);
	assert_near(p.ch[1].m, 2.5, 0.0);
	assert_int_equal(model_param_set(&p, "lk1", 0.010), 0);
	assert_near(p.ch[0].lk, 0.010, 0.0);
	assert_int_equal(model_param_get(&p, "c3", &v), 0);
	assert_near(v, p.c3, 0.0);
	assert_int_equal(model_param_get(&p, "nosuch", &v), -ENOENT);
}

/* ---- De Saint-Venant–Wantzel orifice law ----------------------------------- */
static void test_orifice_law(void **st)
{
	(void)st;
	struct model_params p = model_params_default();
	double rho = 2e5 / (p.rgas * p.ts), mua = 1e-5;
	double crit = pow(2.0 / (p.kap + 1.0), p.kap / (p.kap - 1.0));
	/* Choked: independent of the downstream pressure. */
	double w1 = model_orifice_flow(&p, mua, 2e5, rho, 0.3e5, 1.0);
	double w2 = model_orifice_flow(&p, mua, 2e5, rho, 0.5e5, 1.0);
	assert_near(w1, w2, 1e-15);
	/* Textbook choked value: mu A p sqrt(k/(R T) (2/(k+1))^((k+1)/(k-1))). */
	assert_near(w1, mua * 2e5 * sqrt(1.4 / (287.0 * 293.15) * pow(2.0 / 2.4, 6.0)), 1e-9);
	/* Continuous at the critical ratio and at the laminar junction. */
	double a = model_orifice_flow(&p, mua, 2e5, rho, 2e5 * crit * (1 - 1e-9), 1.0);
	double b = model_orifice_flow(&p, mua, 2e5, rho, 2e5 * crit * (1 + 1e-9), 1.0);
	assert_near(a, b, 1e-9 * a);
	a = model_orifice_flow(&p, mua, 2e5, rho, 2e5 * p.sigl * (1 - 1e-9), 1.0);
	b = model_orifice_flow(&p, mua, 2e5, rho, 2e5 * p.sigl * (1 + 1e-9), 1.0);
	assert_near(a, b, 1e-6 * a);
	/* Finite slope at sigma -> 1, zero flow at equal pressures, reversal. */
	double s = (model_orifice_flow(&p, mua, 2e5, rho, 2e5 - 1.0, rho) -
		    model_orifice_flow(&p, mua, 2e5, rho, 2e5 - 2.0, rho));
	assert_true(fabs(s) < 1e-6 && s < 0.0);
	assert_near(model_orifice_flow(&p, mua, 2e5, rho, 2e5, rho), 0.0, 0.0);
	/* Reversed: the same magnitude the other way. */
	assert_near(model_orifice_flow(&p, mua, 0.5e5, 1.0, 2e5, rho), -w2, 1e-15);
}

/* ---- signs of the right-hand side ------------------------------------------ */
static void test_deriv_signs(void **st)
{
	(void)st;
	struct model_params p = model_params_default();
	double x[MODEL_NX], dx[MODEL_NX], u[MODEL_NU] = { 1.6e5, 1.0e5 };
	model_rest_state(x);
	assert_int_equal(model_deriv(&p, 0.0, x, u, dx), 0);
	assert_true(dx[MODEL_PK1] > 0.0);      /* supply fills chamber 1 */
	assert_near(dx[MODEL_PK2], 0.0, 1e-9); /* chamber 2 at atmosphere stays */
	assert_true(dx[MODEL_V1] <= 0.0);      /* preload holds element 1 on its seat */
	x[MODEL_PK1] = 1.5e5;		       /* enough pressure lifts it */
	assert_int_equal(model_deriv(&p, 0.0, x, u, dx), 0);
	assert_true(dx[MODEL_V1] > 0.0);
	model_rest_state(x);
	x[MODEL_X1] = 2e-3; /* the link pulls element 2 along */
	assert_int_equal(model_deriv(&p, 0.0, x, u, dx), 0);
	assert_true(dx[MODEL_V2] > 0.0);
	double still = dx[MODEL_PK1];
	x[MODEL_V1] = 0.1; /* the chamber grows as the element lifts: pk1 falls */
	assert_int_equal(model_deriv(&p, 0.0, x, u, dx), 0);
	assert_true(dx[MODEL_PK1] < still);
	x[MODEL_PK1] = 1.3e5; /* an open gap vents: a higher pk1 fills slower */
	x[MODEL_V1] = 0.0;
	assert_int_equal(model_deriv(&p, 0.0, x, u, dx), 0);
	assert_true(dx[MODEL_PK1] < still);
	/* A dead volume (channel, port) is filled by the same flow: with the
	 * volume doubled the pressure rises half as fast. */
	model_rest_state(x);
	assert_int_equal(model_deriv(&p, 0.0, x, u, dx), 0);
	double fill = dx[MODEL_PK1];
	p.ch[0].vd = M_PI * p.ch[0].rk * p.ch[0].rk * p.ch[0].lk;
	assert_int_equal(model_deriv(&p, 0.0, x, u, dx), 0);
	assert_near(dx[MODEL_PK1], 0.5 * fill, 1e-9 * fill);
	p.ch[0].vd = 0.0;
	x[MODEL_PK1] = -1.0;
	assert_int_equal(model_deriv(&p, 0.0, x, u, dx), -EINVAL);
}

/* model_accel is model_deriv's mechanical rows to the bit (the plant's
 * accelerometers and the observer's predicted accelerations read it), on
 * states of every branch: seated or lifted, link stretched either way,
 * each variant; and it refuses what model_deriv refuses of the state. */
static void test_accel_is_derivs_mechanics(void **st)
{
	(void)st;
	uint64_t r = 0x9E3779B97F4A7C15u;
	double u[MODEL_NU] = { 2.2e5, 1.8e5 };
	for (int v = 0; v < MODEL_NVARIANT; v++) {
		struct model_params p = model_params_default();
		p.variant = v;
		for (int i = 0; i < 2000; i++) {
			double x[MODEL_NX], dx[MODEL_NX], acc[2] = { NAN, NAN };
			for (int k = 0; k < MODEL_NX; k++) {
				r ^= r << 13, r ^= r >> 7, r ^= r << 17;
				double a = (double)(r >> 11) / 9007199254740992.0; /* [0, 1) */
				x[k] = k == MODEL_PK1 || k == MODEL_PK2 ? 0.8e5 + 2e5 * a
				       : k == MODEL_X1 || k == MODEL_X2 ? -1e-4 + 4e-3 * a
									: -0.5 + a;
			}
			int rc = model_deriv(&p, 0.0, x, u, dx);
			assert_int_equal(model_accel(&p, x, acc), 0);
			if (rc == 0) {
				assert_memory_equal(&acc[0], &dx[MODEL_V1], sizeof(double));
				assert_memory_equal(&acc[1], &dx[MODEL_V2], sizeof(double));
			}
		}
		double x[MODEL_NX], acc[2];
		model_rest_state(x);
		x[MODEL_PK2] = 0.0;
		assert_int_equal(model_accel(&p, x, acc), -EINVAL);
		model_rest_state(x);
		x[MODEL_V1] = NAN;
		assert_int_equal(model_accel(&p, x, acc), -EINVAL);
	}
}

/* ---- integrators ---------------------------------------------------------- */
static int rhs_osc(double t, const double *x, double *dx, void *ctx)
{
	(void)t;
	(void)ctx;
	dx[0] = x[1];
	dx[1] = -x[0];
	return 0;
}

static double rk4_error(double h)
{
	double x[2] = { 1.0, 0.0 }, t = 0.0;
	long n = lround(2.0 * M_PI / h);
	h = 2.0 * M_PI / (double)n;
	for (long i = 0; i < n; i++, t += h)
		integ_rk4_step(rhs_osc, NULL, t, x, 2, h);
	return hypot(x[0] - 1.0, x[1]);
}

static void test_rk4_is_fourth_order(void **st)
{
	(void)st;
	double ratio = rk4_error(0.02) / rk4_error(0.01);
	assert_near(ratio, 16.0, 1.0);
}

static void test_dp45_meets_tolerance(void **st)
{
	(void)st;
	struct integ_dp45 s;
	double x[2] = { 1.0, 0.0 }, t = 0.0;
	integ_dp45_init(&s, 1e-9, 1e-9, 1.0);
	assert_int_equal(integ_dp45_advance(&s, rhs_osc, NULL, &t, x, 2, NULL, 20.0 * M_PI), 0);
	assert_near(t, 20.0 * M_PI, 0.0);
	assert_near(x[0], 1.0, 1e-6);
	assert_near(x[1], 0.0, 1e-6);
	assert_true(s.rejected < s.accepted / 4);
}

/* Element dropped onto its seat with the pneumatics made negligible: it must
 * bounce with less energy each time (no energy gain) and come to rest after
 * a finite number of contacts (no chatter). */
static void test_seat_contact_loses_energy_without_chatter(void **st)
{
	(void)st;
	struct model_params p = model_params_default();
	struct integ_model_ctx ctx = { .p = &p, .u = { MODEL_PA, MODEL_PA } };
	p.ch[0].rk = p.ch[0].ra = p.ch[0].rs = p.ch[0].rx = 1e-3;
	p.ch[0].lk = 0.5;
	p.mue = 0.05;
	p.ch[0].k = 0.0;
	p.ch[0].lt = 2e-3; /* preload: at rest the element sits on its seat */
	p.c3 = p.k3 = 0.0;
	double x[MODEL_NX], t = 0.0, e_prev = INFINITY;
	int contacts = 0, in_contact = 0;
	model_rest_state(x);
	x[MODEL_X1] = 1e-3;
	x[MODEL_V1] = -0.5;
	for (int i = 0; i < 20000; i++, t += INTEG_RT_STEP) {
		assert_int_equal(
		    integ_rk4_step(integ_model_rhs, &ctx, t, x, MODEL_NX, INTEG_RT_STEP), 0);
		if (x[MODEL_X1] < 0.0 && !in_contact) {
			double e = model_mech_energy(&p, x);
			assert_true(e < e_prev);
			e_prev = e;
			contacts++;
		}
		in_contact = x[MODEL_X1] < 0.0;
	}
	assert_true(contacts >= 2);
	assert_true(contacts < 40);
	assert_near(x[MODEL_V1], 0.0, 1e-4);
}

/* ---- RK4 at the real-time step against the reference ----------------------- */
static void test_rk4_agrees_with_reference(void **st)
{
	(void)st;
	for (int ci = 0; ci < MODEL_NCASES; ci++)
		for (int link = 0; link < 2; link++) {
			struct model_params p = model_params_default();
			double u[MODEL_NU];
			struct wave_result a[2], b[2];
			model_case_apply(&model_cases[ci], link, &p, u);
			measure(&p, u[0] / MODEL_PA, u[1] / MODEL_PA, INTEG_RK4, a);
			measure(&p, u[0] / MODEL_PA, u[1] / MODEL_PA, INTEG_DP45, b);
			for (int j = 0; j < 2; j++) {
				if (!b[j].sustained)
					continue;
				assert_true(a[j].sustained);
				assert_near(a[j].f, b[j].f, 0.005 * b[j].f);
				assert_near(a[j].a, b[j].a, 0.01 * b[j].a);
			}
		}
}

/* ---- calibration: Table 1 rows 1-4 (issue item 3) -------------------------- */
static void check_entry(int row, int ch, int link, const struct wave_result *w, double a_t,
			double f_t)
{
	int want = a_t > 0.0;
	double f = want ? w->f : w->f_raw;
	if (w->sustained != want)
		fail_msg("row %d chamber %d link %d: %s, paper %s", row, ch, link,
			 w->sustained ? "sustained" : "fading", want ? "sustained" : "fading");
	if (!(fabs(f / f_t - 1.0) <= 0.10))
		fail_msg("row %d chamber %d link %d: f = %.2f Hz, paper %.2f Hz (10%%)", row, ch,
			 link, f, f_t);
	if (want && !(fabs(w->a / a_t - 1.0) <= 0.30))
		fail_msg("row %d chamber %d link %d: A = %.2f mm, paper %.2f mm (30%%)", row, ch,
			 link, w->a * 1e3, a_t * 1e3);
}

static void test_calibration_table1_rows_1_to_4(void **st)
{
	(void)st;
	for (int ci = 0; ci < MODEL_NCASES; ci++)
		for (int link = 0; link < 2; link++) {
			struct model_params p = model_params_default();
			double u[MODEL_NU];
			struct wave_result w[2];
			model_case_apply(&model_cases[ci], link, &p, u);
			measure(&p, u[0] / MODEL_PA, u[1] / MODEL_PA, INTEG_RK4, w);
			for (int j = 0; j < 2; j++) {
				const struct model_case_entry *e = &model_cases[ci].ch[j];
				check_entry(model_cases[ci].row, j + 1, link, &w[j],
					    link ? e->a_link : e->a, link ? e->f_link : e->f);
			}
			/* With the link both elements run at one frequency. */
			if (link)
				assert_near(w[0].f_raw, w[1].f_raw, 0.005 * w[1].f_raw);
		}
}

/* ---- Section 4.4 and Figure 15 --------------------------------------------- */
static void test_harmonic_law(void **st)
{
	(void)st;
	/* lk1 = lk2 = 40 mm, m1 = 1.0, m2 = 1.5 kg, with the link (the default rig). */
	static const double pts[][2] = {
		{ 1.2, 2.0 }, { 1.4, 1.8 }, { 1.6, 1.6 }, { 1.6, 2.0 }, { 1.9, 2.0 }
	};
	for (size_t i = 0; i < sizeof(pts) / sizeof(pts[0]); i++) {
		struct model_params p = model_params_default();
		struct wave_result w[2];
		measure(&p, pts[i][0], pts[i][1], INTEG_RK4, w);
		for (int j = 0; j < 2; j++)
			if (w[j].law != WAVE_HARMONIC)
				fail_msg(
				    "P/Pa = %.1f/%.1f element %d: %s (THD %.3f, AM %.3f), want "
				    "harmonic",
				    pts[i][0], pts[i][1], j + 1, wave_law_name(w[j].law), w[j].thd,
				    w[j].am);
	}
}

/* The non-harmonic and pulsating laws of Section 4.4 on the working body,
 * with the calibrated shared constants: they need rig builds that Section
 * 4.4 does not give (docs/model.md 7.2 (f), docs/modes.md "Rigs for the
 * laws").  Each law comes from the link: without it both exciters are
 * harmonic, each at its own frequency (the paper: "the character of the
 * resulting vibration ... may replicate the vibrations of another
 * separately operating vibrator"). */
/* B1 and B2: chamber-1 builds on the Section 4.4 non-harmonic geometry
 * (docs/model.md 7.2 (f)); rig A and rig B: the presets two_exciters and
 * stand_build (model/model_rigs.c). */
static const struct model_rig build_b1 = {
	"B1",
	"",
	"",
	{ { "lk1", 0.010 },
	  { "rk1", 0.038975 },
	  { "ra1", 0.013157 },
	  { "r1", 0.0021354 },
	  { "lt1", 0.020076 },
	  { "lt2", 0.013297 },
	  { NULL, 0.0 } },
};
static const struct model_rig build_b2 = {
	"B2",
	"",
	"",
	{ { "lk1", 0.010 },
	  { "rk1", 0.037374 },
	  { "ra1", 0.020603 },
	  { "r1", 0.0010997 },
	  { "lt1", 0.029299 },
	  { "lt2", 0.0045965 },
	  { NULL, 0.0 } },
};

struct law_case {
	const char *name;
	const char *preset;	     /* a rig preset, or NULL: */
	const struct model_rig *rig; /* a build on the default rig */
	double q1, q2;
	enum wave_law law;
};

static const struct law_case law_cases[] = {
	{ "B1, Section 4.4 non-harmonic point", NULL, &build_b1, 1.5, 1.6, WAVE_NON_HARMONIC },
	{ "law rig A, the vcan non-harmonic rig", "two_exciters", NULL, 4.2, 3.8,
	  WAVE_NON_HARMONIC },
	{ "stand build ST (law rig B), Table 2 Test 14", "stand_build", NULL, 2.0, 3.5,
	  WAVE_PULSATING },
	{ "B2, Section 4.4 non-harmonic geometry", NULL, &build_b2, 1.5, 1.6, WAVE_PULSATING },
};

static void test_non_harmonic_and_pulsating_laws(void **st)
{
	(void)st;
	for (size_t i = 0; i < sizeof(law_cases) / sizeof(law_cases[0]); i++) {
		const struct law_case *lr = &law_cases[i];
		struct model_params p = model_params_default();
		if (lr->preset)
			assert_int_equal(model_rig_preset(lr->preset, &p), 0);
		else
			assert_int_equal(model_rig_apply(lr->rig, &p), 0);
		struct wave_result w[2];
		measure_for(&p, lr->q1, lr->q2, INTEG_RK4, 4.0, w);
		if (w[1].law != lr->law)
			fail_msg("%s at P/Pa %.1f/%.1f: element 2 %s (THD %.3f, AM %.3f), want %s",
				 lr->name, lr->q1, lr->q2, wave_law_name(w[1].law), w[1].thd,
				 w[1].am, wave_law_name(lr->law));
		p.c3 = p.k3 = 0.0;
		measure_for(&p, lr->q1, lr->q2, INTEG_RK4, 4.0, w);
		for (int j = 0; j < 2; j++)
			if (w[j].law != WAVE_HARMONIC)
				fail_msg("%s without the link: element %d %s, want harmonic",
					 lr->name, j + 1, wave_law_name(w[j].law));
		/* two exciters well apart: the paper's condition for the laws */
		double ratio = w[0].f > w[1].f ? w[0].f / w[1].f : w[1].f / w[0].f;
		if (!(ratio > 1.25))
			fail_msg("%s: independent frequencies %.2f and %.2f Hz, ratio %.2f",
				 lr->name, w[0].f, w[1].f, ratio);
	}
}

/* Section 4.4's pulsating condition is the stand's (lk 10/30 mm, 1.57 kg):
 * "P1/Pa = 1.0, P2/Pa > 3.0".  Table 2, the stand's own table, writes a
 * shut supply as 0.0, i.e. its ratios are gauge; read so, P1 is 2.0 and P2
 * above 4.0 absolute.  The stand build pulsates over that whole range (and
 * at Test 14, 2.0/3.5 absolute, above); docs/model.md 7.2 (f). */
static void test_pulsating_over_section_4_4_range(void **st)
{
	(void)st;
	struct model_params p;
	assert_int_equal(model_rig_preset("stand_build", &p), 0);
	static const double p2s[] = { 4.0, 4.5, 5.0, 6.0 };
	for (size_t i = 0; i < sizeof(p2s) / sizeof(p2s[0]); i++) {
		struct wave_result w[2];
		measure_for(&p, 2.0, p2s[i], INTEG_RK4, 4.0, w);
		if (w[1].law != WAVE_PULSATING)
			fail_msg("stand build at P/Pa 2.0/%.1f absolute: element 2 %s (AM %.3f)",
				 p2s[i], wave_law_name(w[1].law), w[1].am);
	}
}

enum { SEQ_REST, SEQ_CUSHION, SEQ_VIBRATION };

static void test_regime_sequence_figure15(void **st)
{
	(void)st;
	static const double ps[] = { 1.0, 1.05, 1.1, 1.2, 1.4, 1.6, 2.0,
				     2.5, 3.0,	4.0, 5.0, 6.0, 8.0 };
	int seq[16], n = 0;
	for (size_t i = 0; i < sizeof(ps) / sizeof(ps[0]); i++) {
		struct model_params p = model_params_default();
		struct wave_result w[2];
		measure(&p, ps[i], ps[i], INTEG_RK4, w);
		/* The working body is element 2 (paper, Section 4.3). */
		int r = w[1].law == WAVE_IDLE	       ? SEQ_REST
			: w[1].law == WAVE_AIR_CUSHION ? SEQ_CUSHION
						       : SEQ_VIBRATION;
		if (n == 0 || seq[n - 1] != r)
			seq[n++] = r;
	}
	assert_int_equal(n, 4);
	assert_int_equal(seq[0], SEQ_REST);
	assert_int_equal(seq[1], SEQ_CUSHION);
	assert_int_equal(seq[2], SEQ_VIBRATION);
	assert_int_equal(seq[3], SEQ_CUSHION);
}

/* ---- model variants (docs/model.md 7.5) ---------------------------------- */
static void test_variant_names_and_key(void **st)
{
	(void)st;
	struct model_params p = model_params_default();
	assert_int_equal(model_variant_of(&p), MODEL_V_SEAT);
	for (int v = 0; v < MODEL_NVARIANT; v++) {
		assert_non_null(model_variant_name(v));
		assert_int_equal(model_variant_find(model_variant_name(v)), v);
	}
	assert_int_equal(model_variant_find("lap"), MODEL_V_LAP);
	assert_int_equal(model_variant_find("3"), MODEL_V_EQ9);
	assert_int_equal(model_variant_find("nosuch"), -ENOENT);
	assert_null(model_variant_name(MODEL_NVARIANT));
	assert_int_equal(model_param_set(&p, "variant", 1.5), -ERANGE);
	assert_int_equal(model_param_set(&p, "variant", MODEL_NVARIANT), -ERANGE);
	assert_int_equal(model_param_set(&p, "variant", MODEL_V_COVER), 0);
	assert_int_equal(model_variant_of(&p), MODEL_V_COVER);
}

/* dp/dt of chamber 1 of variant v at lift x, velocity v1, chamber pressure
 * pk and supply ps (element 2 seated at rest). */
static double variant_dp(struct model_params p, int v, double x, double v1, double pk, double ps)
{
	double s[MODEL_NX] = { x, v1, 0.0, 0.0, pk, MODEL_PA }, dx[MODEL_NX];
	double u[MODEL_NU] = { ps, MODEL_PA };
	p.variant = v;
	assert_int_equal(model_deriv(&p, 0.0, s, u, dx), 0);
	return dx[MODEL_PK1];
}

/* Each variant changes what it says it changes, and only that: the volume
 * term alone (exhaust shut on the seat, supply at the chamber pressure)
 * gives -Sa v beta pk / V with each variant's Sa and V; the flows at a lift
 * differ in the expected direction. */
static void test_variant_code_paths(void **st)
{
	(void)st;
	struct model_params p = model_params_default();
	const struct model_chamber *c = &p.ch[0];
	double pk = 1.4e5, v = 0.1;
	double sk = M_PI * c->rk * c->rk, sa = M_PI * c->ra * c->ra;
	double an = M_PI * (c->ra * c->ra - c->rk * c->rk);
	double want_seat = -sa * v * p.beta * pk / (sk * c->lk);
	double want_eq9 = -an * v * p.beta * pk / (sk * c->lk - an * c->lt);
	for (int var = 0; var < MODEL_NVARIANT; var++) {
		double got = variant_dp(p, var, 0.0, v, pk, pk);
		int annulus =
		    var == MODEL_V_EQ9 || var == MODEL_V_EQ9LAP || var == MODEL_V_EQ9COVER;
		double want = annulus ? want_eq9 : want_seat;
		assert_near(got, want, 1e-9 * fabs(want));
	}
	/* Inside the overlap the lap variant does not vent; seat does. */
	p.lap = 0.002;
	double seat = variant_dp(p, MODEL_V_SEAT, 0.001, 0.0, pk, 2e5);
	double lap = variant_dp(p, MODEL_V_LAP, 0.001, 0.0, pk, 2e5);
	double supply_only = variant_dp(p, MODEL_V_SEAT, 0.0, 0.0, pk, 2e5);
	assert_true(lap > seat);
	assert_near(lap, supply_only * (sk * c->lk) / (sk * c->lk + sa * 0.001), 1e-9 * lap);
	/* The combinations take their exhaust or supply from lap or cover and
	 * their volume from eq9: inside the overlap eq9lap is eq9 without the
	 * exhaust, so it fills the annulus volume only. */
	double an_vol = sk * c->lk + an * (0.001 - c->lt);
	double eq9_in =
	    variant_dp(p, MODEL_V_EQ9, 0.0, 0.0, pk, 2e5) * (sk * c->lk - an * c->lt) / an_vol;
	assert_near(variant_dp(p, MODEL_V_EQ9LAP, 0.001, 0.0, pk, 2e5), eq9_in, 1e-9 * eq9_in);
	assert_true(variant_dp(p, MODEL_V_EQ9, 0.001, 0.0, pk, 2e5) < eq9_in);
	/* With lap = 0 the lap variant is the seat variant, eq9lap is eq9. */
	p.lap = 0.0;
	assert_near(variant_dp(p, MODEL_V_LAP, 0.001, 0.0, pk, 2e5), seat, 1e-12 * fabs(seat));
	double eq9 = variant_dp(p, MODEL_V_EQ9, 0.001, 0.0, pk, 2e5);
	assert_near(variant_dp(p, MODEL_V_EQ9LAP, 0.001, 0.0, pk, 2e5), eq9, 1e-12 * fabs(eq9));
	/* Half-way to lcov the cover variant feeds half the seat's inflow
	 * (exhaust off, mue = 0, so dp/dt is the inflow alone). */
	struct model_params q = p;
	q.lcov = 0.004;
	q.mue = 0.0;
	double in_seat = variant_dp(q, MODEL_V_SEAT, 0.002, 0.0, pk, 2e5);
	double in_cover = variant_dp(q, MODEL_V_COVER, 0.002, 0.0, pk, 2e5);
	assert_true(in_seat > 0.0);
	assert_near(in_cover, 0.5 * in_seat, 1e-9 * fabs(in_seat));
	assert_near(variant_dp(q, MODEL_V_COVER, 0.005, 0.0, pk, 2e5), 0.0, 1e-9);
	double in_eq9 = variant_dp(q, MODEL_V_EQ9, 0.002, 0.0, pk, 2e5);
	assert_near(variant_dp(q, MODEL_V_EQ9COVER, 0.002, 0.0, pk, 2e5), 0.5 * in_eq9,
		    1e-9 * fabs(in_eq9));
	assert_near(variant_dp(q, MODEL_V_EQ9COVER, 0.005, 0.0, pk, 2e5), 0.0, 1e-9);
	/* Where the gap area equals the port area, gap and port in series pass
	 * 1/sqrt(2) of what the saturated seat passes. */
	double xs = c->rx * c->rx / (2.0 * c->rs);
	double out_seat = variant_dp(p, MODEL_V_SEAT, xs, 0.0, pk, pk);
	double out_series = variant_dp(p, MODEL_V_SERIES, xs, 0.0, pk, pk);
	assert_near(out_series, out_seat / sqrt(2.0), 1e-9 * fabs(out_seat));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_param_table_has_issue_keys),
		cmocka_unit_test(test_param_set_checks_key_and_range),
		cmocka_unit_test(test_orifice_law),
		cmocka_unit_test(test_deriv_signs),
		cmocka_unit_test(test_accel_is_derivs_mechanics),
		cmocka_unit_test(test_rk4_is_fourth_order),
		cmocka_unit_test(test_dp45_meets_tolerance),
		cmocka_unit_test(test_seat_contact_loses_energy_without_chatter),
		cmocka_unit_test(test_rk4_agrees_with_reference),
		cmocka_unit_test(test_calibration_table1_rows_1_to_4),
		cmocka_unit_test(test_harmonic_law),
		cmocka_unit_test(test_non_harmonic_and_pulsating_laws),
		cmocka_unit_test(test_pulsating_over_section_4_4_range),
		cmocka_unit_test(test_regime_sequence_figure15),
		cmocka_unit_test(test_variant_names_and_key),
		cmocka_unit_test(test_variant_code_paths),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
