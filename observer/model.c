/* model.c — right-hand side of the vibroactuator model (paper Eq. 1–9). */
#include "observer/model.h"

#include <errno.h>
#include <math.h>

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

static double exhaust_area(const struct model_chamber *c, double x)
{
	if (x <= 0.0)
		return 0.0;
	double gap = 2.0 * M_PI * c->rs * x;
	double port = M_PI * c->rx * c->rx;
	return gap < port ? gap : port;
}

/* dpk/dt of Eq. (9) for one chamber. */
static int chamber_dp(const struct model_params *p, const struct model_orifice_k *k,
		      const struct model_chamber *c, double x, double v, double pk, double ps,
		      double *dp)
{
	double vol = M_PI * (c->rk * c->rk * c->lk + c->ra * c->ra * x) + c->vd;
	if (!(pk > 0.0) || !(ps > 0.0) || !(vol > 0.0))
		return -EINVAL;
	/* Logs once per chamber: the polytropic density and both orifice laws
	 * need powers of the same pressure ratios. */
	double lpk = log(pk), lps = log(ps), lpa = log(MODEL_PA);
	double rs = ps / (p->rgas * p->ts);
	double rk = rs * exp((lpk - lps) / p->beta);
	double ra = MODEL_PA / (p->rgas * p->ts);
	double win = orifice_flow_k(k, p->mu * M_PI * c->r * c->r, ps, rs, lps, pk, rk, lpk);
	double wout =
	    orifice_flow_k(k, p->mue * exhaust_area(c, x), pk, rk, lpk, MODEL_PA, ra, lpa);
	*dp = ((win - wout) / rk - M_PI * c->ra * c->ra * v) * p->beta * pk / vol;
	return 0;
}

int model_deriv(const struct model_params *p, double t, const double x[MODEL_NX],
		const double u[MODEL_NU], double dx[MODEL_NX])
{
	(void)t;
	struct model_orifice_k tmp;
	const struct model_orifice_k *k = orifice_consts(p, &tmp);
	/* Link assembled relaxed with both elements seated: stretch x1 - x2. */
	double flink = -p->c3 * (x[MODEL_X1] - x[MODEL_X2]) - p->k3 * (x[MODEL_V1] - x[MODEL_V2]);
	for (int j = 0; j < 2; j++) {
		const struct model_chamber *c = &p->ch[j];
		double xj = x[2 * j], vj = x[2 * j + 1], pk = x[MODEL_PK1 + j];
		double f = M_PI * c->rk * c->rk * (pk - MODEL_PA) - c->c * (xj + c->lt) -
			   c->k * vj + seat_force(p, xj, vj) + (j == 0 ? flink : -flink);
		dx[2 * j] = vj;
		dx[2 * j + 1] = f / c->m;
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
