/* model_rigs.h — named rig presets: whole parameter sets a user, a test or
 * the demo picks by name (vibro-plant --rig NAME, [rig] preset = NAME)
 * instead of repeating a rig's numbers.  Each preset is the default rig
 * (model_params_default(), the calibrated row-1 rig of Table 1) with a few
 * model keys changed; the keys are those of the parameter table, so a
 * preset can only say what --set can say.  Pure: const table, no I/O.
 */
#ifndef VIBRO_MODEL_RIGS_H
#define VIBRO_MODEL_RIGS_H

#include <stddef.h>

#include "model/model.h"

#define MODEL_RIG_MAXKEYS 12

struct model_rig_value {
	const char *key; /* a model_param_set key */
	double value;
};

struct model_rig {
	const char *name;   /* what --rig and [rig] preset take */
	const char *doc;    /* one line: what the rig is for */
	const char *source; /* where its numbers come from (docs) */
	/* the keys set on top of the default rig; a NULL key ends the list */
	struct model_rig_value set[MODEL_RIG_MAXKEYS];
};

/* The presets: index 0 .. model_rig_count()-1 (0 is "default"), NULL beyond. */
size_t model_rig_count(void);
const struct model_rig *model_rig_at(size_t i);
/* The preset called name, or NULL. */
const struct model_rig *model_rig_find(const char *name);

/* Set r's keys onto p (whatever p was): 0, or the first model_param_set
 * error.  For rig builds a test keeps to itself; presets go by name. */
int model_rig_apply(const struct model_rig *r, struct model_params *p);

/* *p = the default rig with preset name's keys set: 0, or -ENOENT (unknown
 * name; *p untouched).  (A key of the table that model_param_set refused
 * would return its error; test_model_rigs proves none does.) */
int model_rig_preset(const char *name, struct model_params *p);

#endif
