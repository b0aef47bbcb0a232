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

/* A core under test, fed frames it decodes as from the bus. */
struct test_rig {
	struct core_cfg cfg;
	struct core c;
	struct core_out out;
	double t;
};
void test_rig_clear(struct test_rig *r); /* forget what the last calls put out */
/* Encode msg as frame f and hand it to the core at r->t (the test fails
 * when msg does not encode). */
void test_rig_feed(struct test_rig *r, enum proto_frame f, const void *msg);

/* A generator's output (gen/sink.h) collected in memory; the test fails
 * when it does not fit. */
struct test_text {
	char buf[65536];
	size_t n;
};
void test_put_text(void *ctx, const char *s);

#endif
