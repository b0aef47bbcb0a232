/* onset.c — vibro-plant onset: the linearised self-excitation test of
 * docs/model.md 7.1 for one chamber of any variant, from the model's own
 * right-hand side.  The air-cushion equilibrium (x0, p0) solves the force
 * balance Sk (p0 - Pa) = C (x0 + lt) and zero net flow; the Jacobian of
 * (x, v, pk) there, by central differences of model_deriv, gives
 *
 *     m s^3 + (K + m a) s^2 + (C + K a + Sk e) s + (C a + Sk b) = 0,
 *     a = -dF/dpk,  b = -dF/dx,  e = -dF/dv   (F = dpk/dt),
 *
 * which self-excites iff (K + m a)(C + K a + Sk e) < m (C a + Sk b)
 * (Routh-Hurwitz); for small K iff R = b / (a e) > 1, the variant-free form
 * of docs/model.md 7.1's `gx V > beta p0 Sa gp`. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plant/plant.h"

struct onset {
	double x0, p0;	  /* lift [m], pressure [Pa] */
	double a, b, e;	  /* linearised pneumatics, see above */
	double r, margin; /* b/(a e); RH margin (< 0: self-excites) */
	int lifted;	  /* 0: the supply cannot lift the element off its seat */
};

/* dpk/dt of chamber j at (x, v, pk), the other element parked on its seat. */
static double onset_f(const struct model_params *p, int j, double x, double v, double pk, double ps)
{
	double s[MODEL_NX], dx[MODEL_NX], u[MODEL_NU] = { MODEL_PA, MODEL_PA };
	model_rest_state(s);
	s[2 * j] = x;
	s[2 * j + 1] = v;
	s[MODEL_PK1 + j] = pk;
	u[j] = ps;
	if (model_deriv(p, 0.0, s, u, dx) < 0)
		return NAN;
	return dx[MODEL_PK1 + j];
}

static double onset_p0(const struct model_chamber *c, double x)
{
	return MODEL_PA + c->c * (x + c->lt) / (M_PI * c->rk * c->rk);
}

static int onset_solve(const struct model_params *p, int j, double ps, struct onset *o)
{
	const struct model_chamber *c = &p->ch[j];
	double lo = 1e-9, hi = 0.2;
	memset(o, 0, sizeof(*o));
	/* Net inflow at the lift where the spring balances p0: positive means the
	 * element rises further. */
	if (!(onset_p0(c, lo) < ps) || !(onset_f(p, j, lo, 0.0, onset_p0(c, lo), ps) > 0.0))
		return 0;
	while (hi > lo && !(onset_p0(c, hi) < ps))
		hi *= 0.5;
	if (onset_f(p, j, hi, 0.0, onset_p0(c, hi), ps) > 0.0)
		return 0;
	for (int it = 0; it < 200 && hi - lo > 1e-12; it++) {
		double mid = 0.5 * (lo + hi);
		if (onset_f(p, j, mid, 0.0, onset_p0(c, mid), ps) > 0.0)
			lo = mid;
		else
			hi = mid;
	}
	o->lifted = 1;
	o->x0 = 0.5 * (lo + hi);
	o->p0 = onset_p0(c, o->x0);
	double hx = 1e-7, hp = 1.0, hv = 1e-4;
	o->a =
	    -(onset_f(p, j, o->x0, 0, o->p0 + hp, ps) - onset_f(p, j, o->x0, 0, o->p0 - hp, ps)) /
	    (2 * hp);
	o->b =
	    -(onset_f(p, j, o->x0 + hx, 0, o->p0, ps) - onset_f(p, j, o->x0 - hx, 0, o->p0, ps)) /
	    (2 * hx);
	o->e = -(onset_f(p, j, o->x0, hv, o->p0, ps) - onset_f(p, j, o->x0, -hv, o->p0, ps)) /
	       (2 * hv);
	double sk = M_PI * c->rk * c->rk, m = c->m, k = c->k, cs = c->c;
	o->r = o->b / (o->a * o->e);
	o->margin = (k + m * o->a) * (cs + k * o->a + sk * o->e) - m * (cs * o->a + sk * o->b);
	return 1;
}

int plant_onset_r(const struct model_params *p, int j, double ps, double *r, double *margin)
{
	struct onset o;
	if (!onset_solve(p, j, ps, &o))
		return -ERANGE;
	*r = o.r;
	*margin = o.margin;
	return 0;
}

int plant_onset_main(int argc, char **argv)
{
	struct plant_rig rig;
	int j = 0;
	double lks[] = { 0.010, 0.020, 0.030, 0.040, 0.060 };
	plant_rig_default(&rig);
	rig.p1 = 1.5;
	for (int i = 1; i < argc; i++) {
		int ra = plant_rig_arg(&rig, argc, argv, &i);
		if (ra < 0)
			return 2;
		if (ra == 0) {
			fprintf(stderr,
				"usage: vibro-plant onset [--variant NAME] [--set KEY=VALUE]...\n"
				"  chamber 1 alone at --set p1=P (default 1.5), over lk1 10..60 "
				"mm: the linearised self-excitation test (docs/model.md 7.1)\n");
			return 2;
		}
	}
	double u[MODEL_NU];
	plant_rig_supply(&rig, u);
	printf("variant %s, chamber 1 alone, P1/Pa %.2f (absolute), m1 %.3g kg:\n\n",
	       model_variant_name(model_variant_of(&rig.p)), u[0] / MODEL_PA, rig.p.ch[j].m);
	printf("| lk1 mm | x0 mm | p0/Pa | R = b/(a e) | RH margin | verdict |\n");
	printf("|---|---|---|---|---|---|\n");
	for (size_t i = 0; i < sizeof(lks) / sizeof(lks[0]); i++) {
		struct model_params p = rig.p;
		p.ch[j].lk = lks[i];
		struct onset o;
		if (!onset_solve(&p, j, u[j], &o)) {
			printf("| %.0f | - | - | - | - | no equilibrium off the seat |\n",
			       lks[i] * 1e3);
			continue;
		}
		printf("| %.0f | %.3f | %.3f | %.3f | %.3g | %s |\n", lks[i] * 1e3, o.x0 * 1e3,
		       o.p0 / MODEL_PA, o.r, o.margin,
		       o.margin < 0.0 ? "self-excites" : "air cushion (stable)");
	}
	return 0;
}
