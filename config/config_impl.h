/* config_impl.h — helpers shared by the config sources and the generators of
 * the example config and man page (gen/config_doc.c); not for other modules. */
#ifndef VIBRO_CONFIG_IMPL_H
#define VIBRO_CONFIG_IMPL_H

#include "config/config.h"

/* Longest line of a config file (inih's default buffer is 200 bytes). */
#define CONFIG_MAX_LINE 197

/* Shortest text that strtod() reads back to exactly v. */
void config_num_str(double v, char *buf, size_t len);
/* The value of key k in cfg, as the loader reads it (not for CONFIG_T_STEP). */
void config_value_str(const struct vibro_config *cfg, const struct config_key *k, char *buf,
		      size_t len);
/* Store v, in the key's own unit (milliseconds for CONFIG_T_MS, 0/1 for a
 * bool), into the field of numeric key k: -EINVAL for a text, law or step
 * key, which have no number. */
int config_set_number(struct vibro_config *cfg, const struct config_key *k, double v);
/* The value of model parameter d in cfg->core.est.rig. */
void config_rig_str(const struct vibro_config *cfg, const struct model_param_desc *d, char *buf,
		    size_t len);
/* A step as the loader reads it: "autovibration:harmonic 10s freq=17"; the
 * longest (every number with 17 digits) fits CONFIG_STEP_STR_LEN. */
#define CONFIG_STEP_STR_LEN 160
void config_step_str(const struct prog_step *s, char *buf, size_t len);
/* Accepted values of key k in words: "100..10000", "true or false", ... */
void config_range_str(const struct config_key *k, char *buf, size_t len);
/* The doc line of config_sections[s] ("" beyond). */
const char *config_section_doc(size_t s);
/* A unit as the docs print it: "" for the model table's "1" (dimensionless). */
const char *config_unit_text(const char *unit);
/* What [rig] preset = NAME does, for the example config and the man page. */
extern const char config_preset_doc[];

#endif
