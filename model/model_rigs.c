/* model_rigs.c — the one table of named rigs (model/model_rigs.h).  The
 * numbers of a rig live here and nowhere else: tests, the demo, the shell
 * tests and the docs name the preset. */
#include "model/model_rigs.h"

#include <errno.h>
#include <string.h>

static const struct model_rig model_rig_table[] = {
	{ "default",
	  "the calibrated row-1 rig of Table 1 with the synchronising link; harmonic "
	  "autovibration and air cushion only (lk1 == lk2)",
	  "docs/model.md Section 6",
	  { { NULL, 0.0 } } },
	{ "two_exciters",
	  "law rig A: chambers 48.5 / 32.5 mm, masses 2.15 / 0.5 kg, two exciters 2.5x apart; "
	  "harmonic and non-harmonic autovibration",
	  "docs/modes.md \"Rigs for the laws\", law rig A",
	  { { "lk1", 0.048517 },
	    { "lk2", 0.032509 },
	    { "lt1", 0.001033 },
	    { "lt2", 0.0078806 },
	    { "m1", 2.14816 },
	    { "m2", 0.5 },
	    { "rk1", 0.02195 },
	    { "rk2", 0.017674 },
	    { "ra1", 0.03 },
	    { "ra2", 0.03 },
	    { NULL, 0.0 } } },
	{ "stand_build",
	  "law rig B: the stand's chambers 10 / 30 mm, 1.57 kg in all, a chamber-1 build of its "
	  "own; harmonic, non-harmonic and pulsating",
	  "docs/model.md 7.2 (f) and 7.4 (build ST), docs/modes.md \"Rigs for the laws\", "
	  "law rig B",
	  { { "lk1", 0.010 },
	    { "lk2", 0.030 },
	    { "m1", 0.4489 },
	    { "m2", 1.1211 },
	    { "rk1", 0.038241 },
	    { "ra1", 0.014733 },
	    { "r1", 0.0027052 },
	    { "lt1", 0.036553 },
	    { "lt2", 0.0093571 },
	    { NULL, 0.0 } } },
};

#define NRIGS (sizeof(model_rig_table) / sizeof(model_rig_table[0]))

size_t model_rig_count(void)
{
	return NRIGS;
}

const struct model_rig *model_rig_at(size_t i)
{
	return i < NRIGS ? &model_rig_table[i] : NULL;
}

const struct model_rig *model_rig_find(const char *name)
{
	for (size_t i = 0; i < NRIGS; i++)
		if (strcmp(model_rig_table[i].name, name) == 0)
			return &model_rig_table[i];
	return NULL;
}

int model_rig_apply(const struct model_rig *r, struct model_params *p)
{
	for (size_t i = 0; i < MODEL_RIG_MAXKEYS && r->set[i].key; i++) {
		int rc = model_param_set(p, r->set[i].key, r->set[i].value);
		if (rc)
			return rc;
	}
	return 0;
}

int model_rig_preset(const char *name, struct model_params *p)
{
	const struct model_rig *r = model_rig_find(name);
	if (!r)
		return -ENOENT;
	struct model_params q = model_params_default();
	/* != 0 only for a typo in the table, which test_model_rigs rules out */
	int rc = model_rig_apply(r, &q);
	if (rc == 0)
		*p = q;
	return rc;
}
