/* law_rigs.h — the law rigs of docs/modes.md ("Rigs for the laws") as
 * model keys, the one C definition that the model tests (test_model) and
 * the observer's scores (obs-score) share.  Rig A: the calibrated constants
 * with chambers 48.5 / 32.5 mm and masses 2.15 / 0.5 kg (non-harmonic by
 * two exciters 2.5x apart).  Rig B: the stand build ST of docs/model.md
 * 7.2 (f) (non-harmonic and pulsating).  The shell tests and the demo carry
 * the same values in their [rig] sections (tests/demo.conf,
 * tests/integration/t_modes_laws.sh, t_modes_full_program.sh). */
#ifndef VIBRO_LAW_RIGS_H
#define VIBRO_LAW_RIGS_H

#include "model/model.h"

#define LAW_RIG_MAXKEYS 12

struct law_rig {
	const char *keys[LAW_RIG_MAXKEYS]; /* model_param_set names, NULL-terminated */
	double vals[LAW_RIG_MAXKEYS];
};

static const struct law_rig law_rig_a = {
	{ "lk1", "lk2", "lt1", "lt2", "m1", "m2", "rk1", "rk2", "ra1", "ra2" },
	{ 0.048517, 0.032509, 0.001033, 0.0078806, 2.14816, 0.5, 0.02195, 0.017674, 0.03, 0.03 },
};

static const struct law_rig law_rig_b = {
	{ "lk1", "lk2", "m1", "m2", "rk1", "ra1", "r1", "lt1", "lt2" },
	{ 0.010, 0.030, 0.4489, 1.1211, 0.038241, 0.014733, 0.0027052, 0.036553, 0.0093571 },
};

/* Sets the rig's keys in p: 0, or the first model_param_set error. */
static inline int law_rig_apply(const struct law_rig *r, struct model_params *p)
{
	for (int i = 0; i < LAW_RIG_MAXKEYS && r->keys[i]; i++) {
		int rc = model_param_set(p, r->keys[i], r->vals[i]);
		if (rc)
			return rc;
	}
	return 0;
}

#endif
