/* support.c — see support.h. */
#include "tests/unit/support.h"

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
