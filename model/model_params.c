/* model_params.c — the one table of model parameters: key, unit, default,
 * range, doc and place in struct model_params.  The plant's --set, the
 * daemon's [rig] config section and docs/model.md are all generated from it. */
#include "model/model.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#define OFF(field) offsetof(struct model_params, field)

static const struct model_param_desc model_param_table[] = {
	{ "variant", "1", 0.0, 0.0, MODEL_NVARIANT - 1,
	  "model variant, index or name: 0 seat, 1 lap, 2 cover, 3 eq9, 4 series, 5 eq9lap, "
	  "6 eq9cover (docs/model.md 7.5)",
	  OFF(variant) },
	{ "m1", "kg", 1.0, 0.01, 100.0, "vibrating mass of element 1", OFF(ch[0].m) },
	{ "m2", "kg", 1.5, 0.01, 100.0, "vibrating mass of element 2", OFF(ch[1].m) },
	{ "rk1", "m", 0.025, 1e-3, 0.2, "radius of the pressure-loaded face 1", OFF(ch[0].rk) },
	{ "rk2", "m", 0.025, 1e-3, 0.2, "radius of the pressure-loaded face 2", OFF(ch[1].rk) },
	{ "ra1", "m", 0.030, 1e-3, 0.2, "radius of the volume-displacing face 1", OFF(ch[0].ra) },
	{ "ra2", "m", 0.030, 1e-3, 0.2, "radius of the volume-displacing face 2", OFF(ch[1].ra) },
	{ "r1", "m", 0.002, 1e-4, 0.02, "supply throttle radius of chamber 1", OFF(ch[0].r) },
	{ "r2", "m", 0.002, 1e-4, 0.02, "supply throttle radius of chamber 2", OFF(ch[1].r) },
	{ "lk1", "m", 0.040, 1e-3, 0.5, "length of chamber 1 at the seat", OFF(ch[0].lk) },
	{ "lk2", "m", 0.040, 1e-3, 0.5, "length of chamber 2 at the seat", OFF(ch[1].lk) },
	{ "lt1", "m", 0.002, 0.0, 0.05, "initial tightening (spring preload) of element 1",
	  OFF(ch[0].lt) },
	{ "lt2", "m", 0.002, 0.0, 0.05, "initial tightening (spring preload) of element 2",
	  OFF(ch[1].lt) },
	{ "c1", "N/m", 4434.78, 0.0, 1e6, "spring rate of element 1", OFF(ch[0].c) },
	{ "c2", "N/m", 4434.78, 0.0, 1e6, "spring rate of element 2", OFF(ch[1].c) },
	{ "k1", "N*s/m", 11.6204, 0.0, 1e4, "viscous damping of element 1", OFF(ch[0].k) },
	{ "k2", "N*s/m", 11.6204, 0.0, 1e4, "viscous damping of element 2", OFF(ch[1].k) },
	{ "c3", "N/m", 5900.0, 0.0, 1e6, "synchronising link spring rate (0 = no link)", OFF(c3) },
	{ "k3", "N*s/m", 30.0, 0.0, 1e4, "synchronising link damping (0 = no link)", OFF(k3) },
	{ "rs1", "m", 0.0028111, 1e-3, 0.2, "seat radius 1: exhaust gap area 2*pi*rs1*x1",
	  OFF(ch[0].rs) },
	{ "rs2", "m", 0.0028111, 1e-3, 0.2, "seat radius 2: exhaust gap area 2*pi*rs2*x2",
	  OFF(ch[1].rs) },
	{ "rx1", "m", 0.00749203, 1e-3, 0.2,
	  "exhaust port radius 1: gap area saturates at pi*rx1^2", OFF(ch[0].rx) },
	{ "rx2", "m", 0.00749203, 1e-3, 0.2,
	  "exhaust port radius 2: gap area saturates at pi*rx2^2", OFF(ch[1].rx) },
	{ "vd1", "m^3", 0.0, 0.0, 1e-3, "dead volume of chamber 1 (channel, port) at the seat",
	  OFF(ch[0].vd) },
	{ "vd2", "m^3", 0.0, 0.0, 1e-3, "dead volume of chamber 2 (channel, port) at the seat",
	  OFF(ch[1].vd) },
	{ "lap", "m", 0.002, 0.0, 0.05, "exhaust overlap: variants lap, eq9lap vent at x > lap",
	  OFF(lap) },
	{ "lcov", "m", 0.01, 1e-4, 0.1,
	  "variants cover, eq9cover: a lift of lcov covers the supply", OFF(lcov) },
	{ "mu", "1", 0.996206, 0.05, 1.0, "discharge coefficient of the supply throttles",
	  OFF(mu) },
	{ "mue", "1", 0.324346, 0.05, 1.0, "discharge coefficient of the exhaust gaps", OFF(mue) },
	{ "beta", "1", 1.24388, 1.0, 1.67, "polytropic exponent of the chamber gas (Eq. 9)",
	  OFF(beta) },
	{ "kap", "1", 1.4, 1.1, 1.67, "isentropic exponent of air in the orifice law", OFF(kap) },
	{ "rgas", "J/(kg*K)", 287.0, 100.0, 5000.0, "specific gas constant of the supply gas",
	  OFF(rgas) },
	{ "ts", "K", 293.15, 200.0, 500.0, "supply gas temperature", OFF(ts) },
	{ "kc", "N/m", 2e6, 1e4, 1e8, "seat contact stiffness", OFF(kc) },
	{ "cc", "N*s/m", 1480.23, 0.0, 1e5, "seat contact damping (push only, never sticks)",
	  OFF(cc) },
	{ "sigl", "1", 0.995, 0.9, 0.99999, "pressure ratio above which orifice flow is laminar",
	  OFF(sigl) },
};

#define NPARAM (sizeof(model_param_table) / sizeof(model_param_table[0]))

size_t model_param_count(void)
{
	return NPARAM;
}

const struct model_param_desc *model_param_at(size_t i)
{
	return i < NPARAM ? &model_param_table[i] : NULL;
}

const struct model_param_desc *model_param_find(const char *key)
{
	for (size_t i = 0; i < NPARAM; i++)
		if (strcmp(model_param_table[i].key, key) == 0)
			return &model_param_table[i];
	return NULL;
}

static double *param_slot(struct model_params *p, const struct model_param_desc *d)
{
	return (double *)(void *)((char *)p + d->offset);
}

int model_param_set(struct model_params *p, const char *key, double value)
{
	const struct model_param_desc *d = model_param_find(key);
	if (!d)
		return -ENOENT;
	if (!isfinite(value) || value < d->min || value > d->max)
		return -ERANGE;
	if (d->offset == OFF(variant) && value != floor(value))
		return -ERANGE;
	*param_slot(p, d) = value;
	model_params_derive(p);
	return 0;
}

int model_param_get(const struct model_params *p, const char *key, double *value)
{
	const struct model_param_desc *d = model_param_find(key);
	if (!d)
		return -ENOENT;
	*value = *(const double *)(const void *)((const char *)p + d->offset);
	return 0;
}

struct model_params model_params_default(void)
{
	struct model_params p;
	memset(&p, 0, sizeof(p));
	for (size_t i = 0; i < NPARAM; i++)
		*param_slot(&p, &model_param_table[i]) = model_param_table[i].def;
	model_params_derive(&p);
	return p;
}
