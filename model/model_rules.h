/* model_rules.h — what a rig described by the model can show at all.
 *
 * Rules of the physics, not of the configuration: config/ reports them
 * (config_validate) and the core acts on them (the mode machine refuses a
 * law the rig cannot show), both from this one place.  Pure.
 */
#ifndef VIBRO_MODEL_RULES_H
#define VIBRO_MODEL_RULES_H

#include <stddef.h>

#include "model/model.h"

/* A typed verdict: 0 = reachable, a positive reason otherwise. */
enum model_verdict {
	MODEL_REACHABLE = 0,
	MODEL_NEEDS_UNEQUAL_CHAMBERS, /* non-harmonic law with lk1 == lk2 (paper 4.4) */
	MODEL_VERDICT_MAX,
};

/* Chambers whose lengths differ by less than this fraction count as equal: the
 * paper's non-harmonic rig has 10 and 40 mm, its harmonic rig 40 and 40 mm. */
#define MODEL_LK_DIFF_MIN 0.05

/* The harmonic law needs nothing beyond a rig that self-excites. */
enum model_verdict model_harmonic_reachable(const struct model_params *p);
/* The non-harmonic law (paper 4.4): two elements of different natural
 * frequency, i.e. chambers of different length. */
enum model_verdict model_nonharmonic_reachable(const struct model_params *p);
/* One line: why, with the rig's numbers, and what to do.  Returns buf. */
const char *model_verdict_explain(enum model_verdict v, const struct model_params *p, char *buf,
				  size_t len);

#endif
