/* test_supervise.c — CANopen node supervision (daemon/core/supervise.c). */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "daemon/core/supervise.h"

static const struct sup_node_cfg rig[] = {
	{ .id = 0x10, .timeout_s = 0.3, .required = true },
	{ .id = 0x11, .timeout_s = 0.3, .required = true },
	{ .id = 0x20, .timeout_s = 0.5, .required = false },
};

static void setup_rig(struct sup *s)
{
	assert_int_equal(sup_init(s, rig, 3, 0.5), 0);
}

static void test_init_rejects_bad_lists(void **state)
{
	(void)state;
	struct sup s;
	struct sup_node_cfg bad[2] = { { .id = 5, .timeout_s = 1 }, { .id = 5, .timeout_s = 1 } };
	assert_int_equal(sup_init(&s, bad, 2, 0.5), -EINVAL); /* duplicate */
	bad[1].id = 0;
	assert_int_equal(sup_init(&s, bad, 2, 0.5), -EINVAL); /* ID 0 */
	bad[1].id = 128;
	assert_int_equal(sup_init(&s, bad, 2, 0.5), -EINVAL); /* ID > 127 */
	bad[1].id = 6;
	bad[1].timeout_s = 0;
	assert_int_equal(sup_init(&s, bad, 2, 0.5), -EINVAL); /* no timeout */
	assert_int_equal(sup_init(&s, rig, SUP_MAX_NODES + 1, 0.5), -EINVAL);
	assert_int_equal(sup_init(&s, bad, 1, 0.5), 0);
}

static void test_bootup_gets_nmt_start(void **state)
{
	(void)state;
	struct sup s;
	setup_rig(&s);
	struct sup_action a = sup_heartbeat(&s, sup_find(&s, 0x11), 0x00, 0.0);
	assert_int_equal(a.nmt_start, 0x11);
	assert_int_equal(a.booted_node, 1);
	assert_int_equal(s.node[1].state, SUP_STARTING);
	/* A pre-op heartbeat right after: no second start inside the hold. */
	a = sup_heartbeat(&s, 1, 0x7F, 0.1);
	assert_int_equal(a.nmt_start, 0);
	/* Still pre-op after the hold: start again. */
	a = sup_heartbeat(&s, 1, 0x7F, 0.7);
	assert_int_equal(a.nmt_start, 0x11);
	/* A node that reboots is started at once, hold or not. */
	a = sup_heartbeat(&s, 1, 0x00, 0.8);
	assert_int_equal(a.nmt_start, 0x11);
	a = sup_heartbeat(&s, 1, 0x05, 0.9);
	assert_int_equal(a.nmt_start, 0);
	assert_int_equal(s.node[1].state, SUP_RUNNING);
	assert_int_equal(s.node[1].boot_count, 2);
}

static void test_ready_needs_required_nodes(void **state)
{
	(void)state;
	struct sup s;
	setup_rig(&s);
	assert_false(sup_all_running(&s));
	sup_heartbeat(&s, 0, 0x05, 0.0);
	assert_false(sup_all_running(&s));
	sup_heartbeat(&s, 1, 0x05, 0.0);
	assert_true(sup_all_running(&s)); /* node 2 is not required */
}

static void test_timeout_faults_required_node(void **state)
{
	(void)state;
	struct sup s;
	setup_rig(&s);
	for (int i = 0; i < 3; i++)
		sup_heartbeat(&s, i, 0x05, 0.0);
	struct sup_action a = sup_tick(&s, 0.3); /* exactly at the timeout: still alive */
	assert_int_equal(a.lost_node, -1);
	a = sup_tick(&s, 0.31);
	assert_int_equal(a.lost_node, 0);
	assert_int_equal(a.fault_node, 0);
	a = sup_tick(&s, 0.31);
	assert_int_equal(a.lost_node, 1);
	a = sup_tick(&s, 0.31);
	assert_int_equal(a.lost_node, -1); /* node 2 has 0.5 s */
	a = sup_tick(&s, 0.51);
	assert_int_equal(a.lost_node, 2);
	assert_int_equal(a.fault_node, -1); /* not required: lost but no fault */
	assert_true(sup_any_fault(&s));
	assert_int_equal(s.node[0].lost_count, 1);
}

static void test_fault_latches_until_clear_and_running(void **state)
{
	(void)state;
	struct sup s;
	setup_rig(&s);
	sup_heartbeat(&s, 0, 0x05, 0.0);
	sup_tick(&s, 1.0);
	assert_int_equal(s.node[0].state, SUP_LOST);
	assert_int_equal(sup_clear(&s), 1); /* still lost: stays */
	sup_heartbeat(&s, 0, 0x05, 1.1);
	assert_true(sup_any_fault(&s)); /* back, but latched */
	assert_int_equal(sup_clear(&s), 0);
	assert_false(sup_any_fault(&s));
}

static void test_emcy_raises_fault_once(void **state)
{
	(void)state;
	struct sup s;
	setup_rig(&s);
	struct sup_action a = sup_emcy(&s, 1, 0x0000, 0.0);
	assert_int_equal(a.fault_node, -1); /* error reset raises nothing */
	a = sup_emcy(&s, 1, 0x8130, 0.0);
	assert_int_equal(a.fault_node, 1);
	assert_int_equal(s.node[1].emcy, 0x8130);
	a = sup_emcy(&s, 1, 0xFF01, 0.1);
	assert_int_equal(a.fault_node, -1); /* already latched */
	assert_int_equal(s.node[1].emcy_count, 2);
	a = sup_emcy(&s, 7, 0xFF01, 0.1); /* bad index: ignored */
	assert_int_equal(a.fault_node, -1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_init_rejects_bad_lists),
		cmocka_unit_test(test_bootup_gets_nmt_start),
		cmocka_unit_test(test_ready_needs_required_nodes),
		cmocka_unit_test(test_timeout_faults_required_node),
		cmocka_unit_test(test_fault_latches_until_clear_and_running),
		cmocka_unit_test(test_emcy_raises_fault_once),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
