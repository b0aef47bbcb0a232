/* model.c — right-hand side of the vibroactuator model (paper Eq. 1–9). */
#include "model/model.h"

#include <errno.h>
#include <math.h>
#include <string.h>

void model_rest_state(double x[MODEL_NX])
{
	x[MODEL_X1] = 0.0;
	x[MODEL_V1] = 0.0;
	x[MODEL_X2] = 0.0;
	x[MODEL_V2] = 0.0;
	x[MODEL_PK1] = MODEL_PA;
	x[MODEL_PK2] = MODEL_PA;
}

static void orifice_k(double kap, double sigl, struct model_orifice_k *k)
{
	k->kap = kap;
	k->sigl = sigl;
	k->crit = pow(2.0 / (kap + 1.0), kap / (kap - 1.0));
	k->psic = sqrt(kap * pow(2.0 / (kap + 1.0), (kap + 1.0) / (kap - 1.0)));
	k->inv_kap = 1.0 / kap;
	k->coef = 2.0 * kap / (kap - 1.0);
	double s1 = pow(sigl, k->inv_kap);
	k->psil = sqrt(k->coef * fmax(0.0, s1 * s1 - sigl * s1));
}

void model_params_derive(struct model_params *p)
{
	orifice_k(p->kap, p->sigl, &p->ok);
}

/* Flow function psi(sigma) so that mdot = mu A sqrt(pu rhou) psi; lsig =
 * log(sigma), so that sigma^(1/kap) costs one exp (the caller has the logs
 * of the pressures anyway).  The subsonic law has an infinite slope at
 * sigma = 1; a linear branch through psi(sigl) keeps the right-hand side
 * Lipschitz. */
static double orifice_psi(const struct model_orifice_k *k, double sig, double lsig)
{
	if (sig <= k->crit)
		return k->psic;
	if (sig > k->sigl)
		return k->psil * (1.0 - sig) / (1.0 - k->sigl);
	double s1 = exp(lsig * k->inv_kap);
	return sqrt(k->coef * fmax(0.0, s1 * s1 - sig * s1));
}

/* lpu, lpd: natural logs of pu and pd. */
static double orifice_flow_k(const struct model_orifice_k *k, double mua, double pu, double rhou,
			     double lpu, double pd, double rhod, double lpd)
{
	if (mua <= 0.0)
		return 0.0;
	if (pd > pu)
		return -orifice_flow_k(k, mua, pd, rhod, lpd, pu, rhou, lpu);
	return mua * sqrt(pu * rhou) * orifice_psi(k, pd / pu, lpd - lpu);
}

/* The cached constants, or fresh ones if kap/sigl were written directly. */
static const struct model_orifice_k *orifice_consts(const struct model_params *p,
						    struct model_orifice_k *tmp)
{
	if (p->ok.kap == p->kap && p->ok.sigl == p->sigl)
		return &p->ok;
	orifice_k(p->kap, p->sigl, tmp);
	return tmp;
}

double model_orifice_flow(const struct model_params *p, double mua, double pu, double rhou,
			  double pd, double rhod)
{
	struct model_orifice_k tmp;
	if (!(pu > 0.0) || !(pd > 0.0))
		return 0.0;
	return orifice_flow_k(orifice_consts(p, &tmp), mua, pu, rhou, log(pu), pd, rhod, log(pd));
}

/* Seat reaction: a stiff spring-damper that only pushes (never sticks). */
static double seat_force(const struct model_params *p, double x, double v)
{
	if (x >= 0.0)
		return 0.0;
	double f = -p->kc * x - p->cc * v;
	return f > 0.0 ? f : 0.0;
}

/* What a variant decides for one chamber at lift x: volume, the area whose
 * motion changes it, the open fraction of the supply throttle and the
 * exhaust area (before mue).  The seat variant's arithmetic is exactly the
 * one the model had before variants existed, so its results are unchanged
 * to the last bit. */
struct chamber_geom {
	double vol, sa, in_open, aout;
};

static double gap_area(const struct model_chamber *c, double gap)
{
	if (gap <= 0.0)
		return 0.0;
	double a = 2.0 * M_PI * c->rs * gap;
	double port = M_PI * c->rx * c->rx;
	return a < port ? a : port;
}

/* MODEL_V_SEAT: the element is its own valve; the gap area saturates at the
 * exhaust port, the chamber is lk long on the seat. */
static void geom_seat(const struct model_chamber *c, double x, struct chamber_geom *g)
{
	g->sa = M_PI * c->ra * c->ra;
	g->vol = M_PI * (c->rk * c->rk * c->lk + c->ra * c->ra * x) + c->vd;
	g->in_open = 1.0;
	g->aout = gap_area(c, x);
}

/* MODEL_V_LAP: the element must travel past an overlap before it vents (one
 * reading of Eq. (9)'s x - lt: a lift that changes the volume but not yet
 * the exhaust). */
static void geom_lap(const struct model_params *p, const struct model_chamber *c, double x,
		     struct chamber_geom *g)
{
	geom_seat(c, x, g);
	g->aout = gap_area(c, x - p->lap);
}

/* MODEL_V_COVER: the supply port sits in the wall the element slides along;
 * lifting by lcov covers it completely, so the inflow falls as the element
 * rises (a second valve in phase with the exhaust). */
static void geom_cover(const struct model_params *p, const struct model_chamber *c, double x,
		       struct chamber_geom *g)
{
	geom_seat(c, x, g);
	double open = 1.0 - (x > 0.0 ? x : 0.0) / p->lcov;
	g->in_open = open > 0.0 ? open : 0.0;
}

/* MODEL_V_EQ9: Eq. (9) as printed, V = Sk lk + Sa (x - lt), with Sa the
 * annulus pi (ra^2 - rk^2) of a stepped element (ra > rk in the row-1 text). */
static void geom_eq9(const struct model_chamber *c, double x, struct chamber_geom *g)
{
	geom_seat(c, x, g);
	g->sa = M_PI * (c->ra * c->ra - c->rk * c->rk);
	g->vol = M_PI * c->rk * c->rk * c->lk + g->sa * (x - c->lt) + c->vd;
}

/* MODEL_V_SERIES: the seat gap and the exhaust port are two orifices in
 * series; quasi-steady, 1/A^2 = 1/Agap^2 + 1/Aport^2 (no sharp saturation). */
static void geom_series(const struct model_chamber *c, double x, struct chamber_geom *g)
{
	geom_seat(c, x, g);
	double ag = x > 0.0 ? 2.0 * M_PI * c->rs * x : 0.0;
	double ap = M_PI * c->rx * c->rx;
	g->aout = ag > 0.0 ? ag * ap / sqrt(ag * ag + ap * ap) : 0.0;
}

/* MODEL_V_EQ9LAP: the annulus volume of eq9 with the exhaust overlap of
 * lap.  Each alone leaves the 10 mm chamber short of the Routh-Hurwitz
 * margin (eq9: R 1.1 but the damping wins; lap: Table 1 lost), and the two
 * raise R by independent factors (docs/model.md 7.6). */
static void geom_eq9lap(const struct model_params *p, const struct model_chamber *c, double x,
			struct chamber_geom *g)
{
	geom_eq9(c, x, g);
	g->aout = gap_area(c, x - p->lap);
}

/* MODEL_V_EQ9COVER: the annulus volume of eq9 with the supply port that
 * the rising element covers (cover). */
static void geom_eq9cover(const struct model_params *p, const struct model_chamber *c, double x,
			  struct chamber_geom *g)
{
	geom_eq9(c, x, g);
	double open = 1.0 - (x > 0.0 ? x : 0.0) / p->lcov;
	g->in_open = open > 0.0 ? open : 0.0;
}

static void chamber_geom(const struct model_params *p, const struct model_chamber *c, double x,
			 struct chamber_geom *g)
{
	switch (model_variant_of(p)) {
	case MODEL_V_LAP:
		geom_lap(p, c, x, g);
		break;
	case MODEL_V_COVER:
		geom_cover(p, c, x, g);
		break;
	case MODEL_V_EQ9:
		geom_eq9(c, x, g);
		break;
	case MODEL_V_SERIES:
		geom_series(c, x, g);
		break;
	case MODEL_V_EQ9LAP:
		geom_eq9lap(p, c, x, g);
		break;
	case MODEL_V_EQ9COVER:
		geom_eq9cover(p, c, x, g);
		break;
	default:
		geom_seat(c, x, g);
		break;
	}
}

/* dpk/dt of Eq. (9) for one chamber. */
static int chamber_dp(const struct model_params *p, const struct model_orifice_k *k,
		      const struct model_chamber *c, double x, double v, double pk, double ps,
		      double *dp)
{
	struct chamber_geom g;
	chamber_geom(p, c, x, &g);
	if (!(pk > 0.0) || !(ps > 0.0) || !(g.vol > 0.0) || !(g.sa > 0.0))
		return -EINVAL;
	/* Logs once per chamber: the polytropic density and both orifice laws
	 * need powers of the same pressure ratios. */
	double lpk = log(pk), lps = log(ps), lpa = log(MODEL_PA);
	double rs = ps / (p->rgas * p->ts);
	double rk = rs * exp((lpk - lps) / p->beta);
	double ra = MODEL_PA / (p->rgas * p->ts);
	double win =
	    orifice_flow_k(k, p->mu * M_PI * c->r * c->r * g.in_open, ps, rs, lps, pk, rk, lpk);
	double wout = orifice_flow_k(k, p->mue * g.aout, pk, rk, lpk, MODEL_PA, ra, lpa);
	*dp = ((win - wout) / rk - g.sa * v) * p->beta * pk / g.vol;
	return 0;
}

/* Both elements' accelerations: the mechanical rows of Eq. (1)-(4), which
 * need no gas law (model_accel's callers want them alone, at about an eighth of
 * model_deriv's cost). */
static void accel(const struct model_params *p, const double x[MODEL_NX], double acc[2])
{
	/* Link assembled relaxed with both elements seated: stretch x1 - x2. */
	double flink = -p->c3 * (x[MODEL_X1] - x[MODEL_X2]) - p->k3 * (x[MODEL_V1] - x[MODEL_V2]);
	for (int j = 0; j < 2; j++) {
		const struct model_chamber *c = &p->ch[j];
		double xj = x[2 * j], vj = x[2 * j + 1], pk = x[MODEL_PK1 + j];
		double f = M_PI * c->rk * c->rk * (pk - MODEL_PA) - c->c * (xj + c->lt) -
			   c->k * vj + seat_force(p, xj, vj) + (j == 0 ? flink : -flink);
		acc[j] = f / c->m;
	}
}

int model_accel(const struct model_params *p, const double x[MODEL_NX], double acc[2])
{
	for (int i = 0; i < MODEL_NX; i++)
		if (!isfinite(x[i]))
			return -EINVAL;
	if (!(x[MODEL_PK1] > 0.0) || !(x[MODEL_PK2] > 0.0))
		return -EINVAL;
	accel(p, x, acc);
	return isfinite(acc[0]) && isfinite(acc[1]) ? 0 : -EINVAL;
}

int model_deriv(const struct model_params *p, double t, const double x[MODEL_NX],
		const double u[MODEL_NU], double dx[MODEL_NX])
{
	(void)t;
	struct model_orifice_k tmp;
	const struct model_orifice_k *k = orifice_consts(p, &tmp);
	double acc[2];
	accel(p, x, acc);
	for (int j = 0; j < 2; j++) {
		const struct model_chamber *c = &p->ch[j];
		double xj = x[2 * j], vj = x[2 * j + 1], pk = x[MODEL_PK1 + j];
		dx[2 * j] = vj;
		dx[2 * j + 1] = acc[j];
		int rc = chamber_dp(p, k, c, xj, vj, pk, u[j], &dx[MODEL_PK1 + j]);
		if (rc < 0)
			return rc;
	}
	for (int i = 0; i < MODEL_NX; i++)
		if (!isfinite(dx[i]))
			return -EINVAL;
	return 0;
}

double model_mech_energy(const struct model_params *p, const double x[MODEL_NX])
{
	double e = 0.5 * p->c3 * (x[MODEL_X1] - x[MODEL_X2]) * (x[MODEL_X1] - x[MODEL_X2]);
	for (int j = 0; j < 2; j++) {
		const struct model_chamber *c = &p->ch[j];
		double xj = x[2 * j], vj = x[2 * j + 1];
		e += 0.5 * c->m * vj * vj + 0.5 * c->c * (xj + c->lt) * (xj + c->lt);
		if (xj < 0.0)
			e += 0.5 * p->kc * xj * xj;
	}
	return e;
}

static const char *const model_variant_names[MODEL_NVARIANT] = { "seat",    "lap",    "cover",
								 "eq9",	    "series", "eq9lap",
								 "eq9cover" };

enum model_variant model_variant_of(const struct model_params *p)
{
	int v = (int)p->variant;
	return v >= 0 && v < MODEL_NVARIANT && v == p->variant ? (enum model_variant)v
							       : MODEL_V_SEAT;
}

const char *model_variant_name(int v)
{
	return v >= 0 && v < MODEL_NVARIANT ? model_variant_names[v] : NULL;
}

int model_variant_find(const char *name)
{
	for (int v = 0; v < MODEL_NVARIANT; v++)
		if (strcmp(name, model_variant_names[v]) == 0 ||
		    (name[0] == (char)('0' + v) && name[1] == '\0'))
			return v;
	return -ENOENT;
}
