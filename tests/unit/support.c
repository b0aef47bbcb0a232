/* support.c — see support.h. */
#include "tests/unit/support.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "config/config.h"

void test_core_cfg(struct core_cfg *cc)
{
	struct vibro_config vc;
	config_defaults(&vc);
	*cc = vc.core;
}

void test_mode_cfg(struct mode_cfg *mc)
{
	struct core_cfg cc;
	test_core_cfg(&cc);
	core_mode_cfg(&cc, &cc.proto, mc);
}

void test_est_cfg(struct est_cfg *ec)
{
	struct core_cfg cc;
	test_core_cfg(&cc);
	*ec = cc.est;
}

void test_rig_clear(struct test_rig *r)
{
	memset(&r->out, 0, sizeof(r->out));
}

void test_rig_feed(struct test_rig *r, enum proto_frame f, const void *msg)
{
	struct canfd_frame fr;
	assert_true(proto_encode(&r->cfg.proto, f, msg, &fr) >= 0);
	core_on_frame(&r->c, &fr, proto_frames[f].layout->fd, r->t, &r->out);
}

void test_put_text(void *ctx, const char *s)
{
	struct test_text *t = ctx;
	size_t l = strlen(s);
	assert_true(t->n + l < sizeof(t->buf));
	memcpy(t->buf + t->n, s, l + 1);
	t->n += l;
}
