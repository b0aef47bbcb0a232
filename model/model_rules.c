/* model_rules.c — see model_rules.h. */
#include "model/model_rules.h"

#include <math.h>
#include <stdio.h>

enum model_verdict model_harmonic_reachable(const struct model_params *p)
{
	(void)p;
	return MODEL_REACHABLE;
}

enum model_verdict model_nonharmonic_reachable(const struct model_params *p)
{
	double l1 = p->ch[0].lk, l2 = p->ch[1].lk;
	return fabs(l1 - l2) >= MODEL_LK_DIFF_MIN * fmax(l1, l2) ? MODEL_REACHABLE
								 : MODEL_NEEDS_UNEQUAL_CHAMBERS;
}

const char *model_verdict_explain(enum model_verdict v, const struct model_params *p, char *buf,
				  size_t len)
{
	switch (v) {
	case MODEL_REACHABLE:
		snprintf(buf, len, "reachable");
		break;
	case MODEL_NEEDS_UNEQUAL_CHAMBERS:
		snprintf(buf, len,
			 "the non-harmonic law needs chambers of different length (paper 4.4: lk1 "
			 "!= lk2), but [rig] lk1 = %g m and lk2 = %g m differ by less than "
			 "5%%; describe your rig in [rig] or use the harmonic law",
			 p->ch[0].lk, p->ch[1].lk);
		break;
	default:
		snprintf(buf, len, "unknown verdict %d (please report)", (int)v);
	}
	return buf;
}
