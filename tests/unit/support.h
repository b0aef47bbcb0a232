/* support.h — what many unit tests need: the built-in defaults.
 *
 * The defaults have one home, config/config_table.c; the core's tests take
 * them from there rather than from a copy (issue 13). */
#ifndef VIBRO_TEST_SUPPORT_H
#define VIBRO_TEST_SUPPORT_H

#include "daemon/core/core.h"

/* The core's configuration as vibrod runs it with no config file. */
void test_core_cfg(struct core_cfg *cc);
/* The mode machine's, as core_init derives it from those defaults. */
void test_mode_cfg(struct mode_cfg *mc);
/* The observer's. */
void test_est_cfg(struct est_cfg *ec);

#endif
