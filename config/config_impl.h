/* config_impl.h — helpers shared by the config sources; not for other modules. */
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
/* The value of model parameter d in cfg->core.est.rig. */
void config_rig_str(const struct vibro_config *cfg, const struct model_param_desc *d, char *buf,
		    size_t len);
/* A step as the loader reads it: "autovibration:harmonic 10s freq=17"; the
 * longest (every number with 17 digits) fits CONFIG_STEP_STR_LEN. */
#define CONFIG_STEP_STR_LEN 160
void config_step_str(const struct prog_step *s, char *buf, size_t len);
/* Accepted values of key k in words: "100..10000", "true or false", ... */
void config_range_str(const struct config_key *k, char *buf, size_t len);

#endif
