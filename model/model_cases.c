/* model_cases.c — Table 1 rows 1-4 of the paper (numerical results of the
 * authors' model), the targets of the calibration.  Amplitude 0 = fading. */
#include "model/model.h"

const struct model_case model_cases[MODEL_NCASES] = {
	{ 1,
	  { { 1.0, 0.025, 0.040, 1.6, 0.002, 4.48e-3, 19.29, 6.18e-3, 16.74 },
	    { 1.5, 0.025, 0.040, 2.0, 0.002, 8.81e-3, 15.59, 8.25e-3, 16.74 } } },
	{ 2,
	  { { 1.2, 0.025, 0.040, 2.0, 0.002, 8.95e-3, 17.50, 8.21e-3, 18.67 },
	    { 1.0, 0.025, 0.040, 1.8, 0.001, 0.0, 20.02, 8.21e-3, 18.67 } } },
	{ 3,
	  { { 1.0, 0.025, 0.040, 1.6, 0.002, 4.48e-3, 19.29, 0.0, 16.63 },
	    { 2.0, 0.025, 0.020, 2.5, 0.001, 0.0, 14.90, 0.0, 16.63 } } },
	{ 4,
	  { { 1.0, 0.025, 0.040, 1.6, 0.002, 4.73e-3, 19.70, 2.79e-3, 13.21 },
	    { 2.5, 0.025, 0.060, 1.6, 0.002, 7.32e-3, 11.06, 6.11e-3, 13.17 } } },
};

void model_case_apply(const struct model_case *c, int link, struct model_params *p,
		      double u[MODEL_NU])
{
	for (int j = 0; j < 2; j++) {
		const struct model_case_entry *e = &c->ch[j];
		p->ch[j].m = e->m;
		p->ch[j].rk = e->rk;
		p->ch[j].lk = e->lk;
		p->ch[j].lt = e->lt;
		u[j] = e->p * MODEL_PA;
	}
	p->c3 = link ? MODEL_LINK_C3 : 0.0;
	p->k3 = link ? MODEL_LINK_K3 : 0.0;
}
