/* test_core.c — the control core (daemon/core/core.c) fed frames and ticks,
 * with its output frames decoded again by the protocol codec. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "daemon/core/core.h"

struct rig {
	struct core_cfg cfg;
	struct core c;
	struct core_out out;
	double t;
};

static void clear_out(struct rig *r)
{
	memset(&r->out, 0, sizeof(r->out));
}

static void feed(struct rig *r, enum proto_frame f, const void *msg)
{
	struct canfd_frame fr;
	assert_true(proto_encode(&r->cfg.proto, f, msg, &fr) >= 0);
	core_on_frame(&r->c, &fr, proto_frames[f].layout->fd, r->t, &r->out);
}

static void hb(struct rig *r, enum proto_frame f, uint8_t state)
{
	struct proto_heartbeat h = { .state = state };
	feed(r, f, &h);
}

static void tick(struct rig *r, double dt)
{
	r->t += dt;
	core_on_tick(&r->c, r->t, &r->out);
}

/* Finds the n-th output frame of kind f, decoded; false if absent. */
static bool find(const struct rig *r, enum proto_frame f, unsigned nth, struct proto_event *ev)
{
	for (unsigned i = 0; i < r->out.n_frames; i++) {
		if (proto_decode(&r->cfg.proto, &r->out.frame[i], r->out.fd[i], ev) < 0)
			fail_msg("core sent a frame its own codec rejects (#%u)", i);
		if (ev->frame == f && nth-- == 0)
			return true;
	}
	return false;
}

static void all_operational(struct rig *r)
{
	hb(r, PROTO_F_REG1_HB, PROTO_HB_OPERATIONAL);
	hb(r, PROTO_F_REG2_HB, PROTO_HB_OPERATIONAL);
	hb(r, PROTO_F_ADC_HB, PROTO_HB_OPERATIONAL);
}

static int setup(void **state)
{
	static struct rig r;
	memset(&r, 0, sizeof(r));
	core_cfg_default(&r.cfg);
	assert_int_equal(core_init(&r.c, &r.cfg, 0.0), 0);
	*state = &r;
	return 0;
}

static void test_bootup_starts_node_and_ready_waits(void **state)
{
	struct rig *r = *state;
	struct proto_event ev;
	hb(r, PROTO_F_REG2_HB, PROTO_HB_BOOTUP);
	assert_true(find(r, PROTO_F_NMT, 0, &ev));
	assert_int_equal(ev.u.nmt.cs, PROTO_NMT_START);
	assert_int_equal(ev.u.nmt.node, r->cfg.proto.node[PROTO_NODE_REG2]);
	clear_out(r);
	hb(r, PROTO_F_REG1_HB, PROTO_HB_OPERATIONAL);
	hb(r, PROTO_F_REG2_HB, PROTO_HB_OPERATIONAL);
	tick(r, 0.001);
	assert_false(r->out.ready); /* the ADC node has not answered */
	hb(r, PROTO_F_ADC_HB, PROTO_HB_OPERATIONAL);
	tick(r, 0.001);
	assert_true(r->out.ready);
	clear_out(r);
	tick(r, 0.001);
	assert_false(r->out.ready); /* once */
}

static void test_heartbeat_and_setpoints_are_periodic(void **state)
{
	struct rig *r = *state;
	struct proto_event ev;
	unsigned hbs = 0, sps = 0;
	for (int i = 0; i < 1000; i++) { /* 1 s of 1 kHz ticks */
		clear_out(r);
		all_operational(r);
		tick(r, 0.001);
		hbs += find(r, PROTO_F_DAEMON_HB, 0, &ev);
		sps += find(r, PROTO_F_REG1_SETPOINT, 0, &ev);
	}
	assert_in_range(hbs, 9, 11);  /* 100 ms producer */
	assert_in_range(sps, 45, 51); /* 20 ms refresh */
}

static void test_lost_node_faults_within_one_tick(void **state)
{
	struct rig *r = *state;
	struct proto_event ev;
	all_operational(r);
	tick(r, 0.001);
	/* REG1 and the ADC keep talking, REG2 falls silent. */
	for (int i = 0; i < 490; i++) { /* to t = 0.491 s */
		clear_out(r);
		hb(r, PROTO_F_REG1_HB, PROTO_HB_OPERATIONAL);
		hb(r, PROTO_F_ADC_HB, PROTO_HB_OPERATIONAL);
		tick(r, 0.001);
		assert_int_not_equal(r->c.mode, PROTO_MODE_FAULT);
	}
	clear_out(r);
	tick(r, 0.010); /* now 0.501 s after the last REG2 heartbeat */
	assert_int_equal(r->c.mode, PROTO_MODE_FAULT);
	assert_true(find(r, PROTO_F_REG1_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0.0);
	assert_true(ev.u.setpoint.control & PROTO_CW_VENT);
	assert_true(find(r, PROTO_F_REG2_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0.0);
	assert_true(find(r, PROTO_F_STATUS_MODE, 0, &ev));
	assert_int_equal(ev.u.status_mode.mode, PROTO_MODE_FAULT);
	assert_true(ev.u.status_mode.faults & PROTO_FAULT_HB_REG2);
	assert_false(ev.u.status_mode.faults & PROTO_FAULT_HB_REG1);
	assert_true(find(r, PROTO_F_DAEMON_EMCY, 0, &ev));
	assert_int_equal(ev.u.emcy.data, r->c.faults);
	assert_true(r->out.n_logs >= 1);
	assert_non_null(strstr(r->out.log[0].text, "0x11"));
}

static void test_reset_leaves_fault_only_when_node_back(void **state)
{
	struct rig *r = *state;
	struct proto_event ev;
	struct proto_mode_cmd m = { .seq = 1, .cmd = PROTO_CMD_RESET, .mode = PROTO_MODE_IDLE };
	all_operational(r);
	tick(r, 0.001);
	clear_out(r);
	feed(r, PROTO_F_MODE_CMD, &m);
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_result, PROTO_REPLY_NOT_IN_FAULT);
	tick(r, 1.0); /* everyone lost */
	assert_int_equal(r->c.mode, PROTO_MODE_FAULT);
	m.seq = 2;
	clear_out(r);
	feed(r, PROTO_F_MODE_CMD, &m);
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_result, PROTO_REPLY_IN_FAULT);
	assert_int_equal(r->c.mode, PROTO_MODE_FAULT);
	all_operational(r);
	m.seq = 3;
	feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_equal(r->c.mode, PROTO_MODE_IDLE);
	assert_int_equal(r->c.faults, 0);
}

static void test_stale_and_repeated_sequence_ignored(void **state)
{
	struct rig *r = *state;
	struct proto_event ev;
	struct proto_mode_cmd m = { .seq = 10, .cmd = PROTO_CMD_SET_MODE, .mode = PROTO_MODE_IDLE };
	feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_equal(r->c.reject_count, 0);
	clear_out(r);
	feed(r, PROTO_F_MODE_CMD, &m); /* repeat */
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_result, PROTO_REPLY_STALE_SEQ);
	m.seq = 9; /* older */
	feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_equal(r->c.reject_count, 2);
	m.seq = 11;
	feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_equal(r->c.reject_count, 2);
	assert_int_equal(r->c.last_seq, 11);
}

static void test_bad_command_frame_rejected_state_kept(void **state)
{
	struct rig *r = *state;
	struct proto_event ev;
	struct canfd_frame fr;
	struct proto_mode_cmd m = { .seq = 1, .cmd = PROTO_CMD_SET_MODE, .mode = PROTO_MODE_IDLE };
	assert_true(proto_encode(&r->cfg.proto, PROTO_F_MODE_CMD, &m, &fr) >= 0);
	fr.len = (uint8_t)(fr.len - 1); /* short frame */
	uint8_t mode = r->c.mode;
	core_on_frame(&r->c, &fr, false, r->t, &r->out);
	assert_int_equal(r->c.mode, mode);
	assert_int_equal(r->c.reject_count, 1);
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_result, PROTO_REPLY_BAD_FRAME);
}

static void actual(struct rig *r, enum proto_frame f, double pa)
{
	struct proto_reg_actual a = { .status = PROTO_SW_READY, .actual_pa = pa };
	feed(r, f, &a);
}

static void test_safe_stop_waits_for_vent(void **state)
{
	struct rig *r = *state;
	struct proto_event ev;
	all_operational(r);
	tick(r, 0.001);
	clear_out(r);
	core_request_stop(&r->c, r->t, &r->out);
	assert_true(find(r, PROTO_F_REG1_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0.0);
	assert_true(find(r, PROTO_F_REG2_SETPOINT, 0, &ev));
	actual(r, PROTO_F_REG1_ACTUAL, 50e3);
	actual(r, PROTO_F_REG2_ACTUAL, 0.0);
	tick(r, 0.01);
	assert_false(r->out.stopped); /* REG1 still at 50 kPa */
	actual(r, PROTO_F_REG1_ACTUAL, 1e3);
	tick(r, 0.01);
	assert_true(r->out.stopped);
	assert_int_equal(r->c.phase, CORE_PH_STOPPED);
}

static void test_safe_stop_times_out(void **state)
{
	struct rig *r = *state;
	core_request_stop(&r->c, r->t, &r->out);
	tick(r, 1.9);
	assert_false(r->out.stopped);
	tick(r, 0.2);
	assert_true(r->out.stopped);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_bootup_starts_node_and_ready_waits, setup),
		cmocka_unit_test_setup(test_heartbeat_and_setpoints_are_periodic, setup),
		cmocka_unit_test_setup(test_lost_node_faults_within_one_tick, setup),
		cmocka_unit_test_setup(test_reset_leaves_fault_only_when_node_back, setup),
		cmocka_unit_test_setup(test_stale_and_repeated_sequence_ignored, setup),
		cmocka_unit_test_setup(test_bad_command_frame_rejected_state_kept, setup),
		cmocka_unit_test_setup(test_safe_stop_waits_for_vent, setup),
		cmocka_unit_test_setup(test_safe_stop_times_out, setup),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
