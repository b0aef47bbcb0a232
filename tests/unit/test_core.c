/* test_core.c — the control core (daemon/core/core.c) fed frames and ticks,
 * with its output frames decoded again by the protocol codec. */
#include <math.h>
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "tests/unit/support.h"
#include "daemon/core/core.h"

static void hb(struct test_rig *r, enum proto_frame f, uint8_t state)
{
	struct proto_heartbeat h = { .state = state };
	test_rig_feed(r, f, &h);
}

static void tick(struct test_rig *r, double dt)
{
	r->t += dt;
	core_on_tick(&r->c, r->t, &r->out);
}

/* Finds the n-th output frame of kind f, decoded; false if absent. */
static bool find(const struct test_rig *r, enum proto_frame f, unsigned nth, struct proto_event *ev)
{
	for (unsigned i = 0; i < r->out.n_frames; i++) {
		if (proto_decode(&r->cfg.proto, &r->out.frame[i], r->out.fd[i], ev) < 0)
			fail_msg("core sent a frame its own codec rejects (#%u)", i);
		if (ev->frame == f && nth-- == 0)
			return true;
	}
	return false;
}

static void all_operational(struct test_rig *r)
{
	hb(r, PROTO_F_REG1_HB, PROTO_HB_OPERATIONAL);
	hb(r, PROTO_F_REG2_HB, PROTO_HB_OPERATIONAL);
	hb(r, PROTO_F_ADC_HB, PROTO_HB_OPERATIONAL);
}

static int setup(void **state)
{
	static struct test_rig r;
	memset(&r, 0, sizeof(r));
	test_core_cfg(&r.cfg);
	r.cfg.mode.confirm_timeout_s = 3.0; /* the timelines below step through 3 s attempts */
	assert_int_equal(core_init(&r.c, &r.cfg, 0.0), 0);
	*state = &r;
	return 0;
}

static void test_bootup_starts_node_and_ready_waits(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	hb(r, PROTO_F_REG2_HB, PROTO_HB_BOOTUP);
	assert_true(find(r, PROTO_F_NMT, 0, &ev));
	assert_int_equal(ev.u.nmt.cs, PROTO_NMT_START);
	assert_int_equal(ev.u.nmt.node, r->cfg.proto.node[PROTO_NODE_REG2]);
	test_rig_clear(r);
	hb(r, PROTO_F_REG1_HB, PROTO_HB_OPERATIONAL);
	hb(r, PROTO_F_REG2_HB, PROTO_HB_OPERATIONAL);
	tick(r, 0.001);
	assert_false(r->out.ready); /* the ADC node has not answered */
	hb(r, PROTO_F_ADC_HB, PROTO_HB_OPERATIONAL);
	tick(r, 0.001);
	assert_true(r->out.ready);
	test_rig_clear(r);
	tick(r, 0.001);
	assert_false(r->out.ready); /* once */
}

static void test_heartbeat_and_setpoints_are_periodic(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	unsigned hbs = 0, sps = 0;
	for (int i = 0; i < 1000; i++) { /* 1 s of 1 kHz ticks */
		test_rig_clear(r);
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
	struct test_rig *r = *state;
	struct proto_event ev;
	all_operational(r);
	tick(r, 0.001);
	/* REG1 and the ADC keep talking, REG2 falls silent. */
	for (int i = 0; i < 490; i++) { /* to t = 0.491 s */
		test_rig_clear(r);
		hb(r, PROTO_F_REG1_HB, PROTO_HB_OPERATIONAL);
		hb(r, PROTO_F_ADC_HB, PROTO_HB_OPERATIONAL);
		tick(r, 0.001);
		assert_int_not_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	}
	test_rig_clear(r);
	tick(r, 0.010); /* now 0.501 s after the last REG2 heartbeat */
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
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

/* After a stall every node is overdue in the same tick: each fault's set
 * points, status and EMCY all fit one output (16 frames did not). */
static void test_all_nodes_lost_in_one_tick_fit_one_output(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	all_operational(r);
	tick(r, 0.001);
	/* Regular ticks (a single 2 s step would be a stall, a cause of its
	 * own): the three heartbeats, last seen together, time out together. */
	for (int i = 0; i < 300 && core_mode(&r->c) != PROTO_MODE_FAULT; i++) {
		test_rig_clear(r);
		tick(r, 0.01);
	}
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_int_equal(r->out.dropped_frames, 0);
	/* One EMCY carries every fault bit the call raised: all three nodes. */
	assert_true(find(r, PROTO_F_DAEMON_EMCY, 0, &ev));
	assert_int_equal(ev.u.emcy.data & 0x7u, 0x7u);
	assert_true(find(r, PROTO_F_REG2_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0.0);
}

/* A shell behind its receive queue (a starved loop reading on a budget):
 * the heartbeats may be queued, so silence counts only up to the newest
 * frame read; once caught up, a node really silent is lost at once. */
static void test_nodes_judged_at_the_frames_read_when_behind(void **state)
{
	struct test_rig *r = *state;
	all_operational(r);
	tick(r, 0.001);
	core_rx_behind(&r->c, true);
	for (int i = 0; i < 150; i++) /* 1.5 s, beyond every timeout */
		tick(r, 0.01);
	assert_int_not_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_int_equal(r->c.faults & 0x7u, 0);
	core_rx_behind(&r->c, false);
	tick(r, 0.01);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_int_equal(r->c.faults & 0x7u, 0x7u);
}

static void test_reset_leaves_fault_only_when_node_back(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	struct proto_mode_cmd m = { .seq = 1, .cmd = PROTO_CMD_RESET, .mode = PROTO_MODE_IDLE };
	all_operational(r);
	tick(r, 0.001);
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_result, PROTO_REPLY_NOT_IN_FAULT);
	for (int i = 0; i < 100; i++) /* everyone lost */
		tick(r, 0.01);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	m.seq = 2;
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_result, PROTO_REPLY_IN_FAULT);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	all_operational(r);
	m.seq = 3;
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_IDLE);
	assert_int_equal(r->c.faults, 0);
}

static void test_stale_and_repeated_sequence_ignored(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	/* A reset (not in FAULT: refused, but counted) is no idle command,
	 * which is never stale (test_malformed_frame_cannot_lock_out). */
	struct proto_mode_cmd m = { .seq = 10, .cmd = PROTO_CMD_RESET, .mode = PROTO_MODE_IDLE };
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	unsigned n0 = r->c.reject_count;
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_MODE_CMD, &m); /* repeat */
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_result, PROTO_REPLY_STALE_SEQ);
	m.seq = 9; /* older */
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_equal(r->c.reject_count, n0 + 2);
	assert_int_equal(r->c.reply_result, PROTO_REPLY_STALE_SEQ);
	m.seq = 11;
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_not_equal(r->c.reply_result, PROTO_REPLY_STALE_SEQ);
	assert_int_equal(r->c.rx_seq, 11);
}

static void test_bad_command_frame_rejected_state_kept(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	struct canfd_frame fr;
	struct proto_mode_cmd m = { .seq = 1, .cmd = PROTO_CMD_SET_MODE, .mode = PROTO_MODE_IDLE };
	assert_true(proto_encode(&r->cfg.proto, PROTO_F_MODE_CMD, &m, &fr) >= 0);
	fr.len = (uint8_t)(fr.len - 1); /* short frame */
	uint8_t mode = core_mode(&r->c);
	core_on_frame(&r->c, &fr, false, r->t, &r->out);
	assert_int_equal(core_mode(&r->c), mode);
	assert_int_equal(r->c.reject_count, 1);
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_result, PROTO_REPLY_BAD_FRAME);
}

static void actual(struct test_rig *r, enum proto_frame f, double pa)
{
	struct proto_reg_actual a = { .status = PROTO_SW_READY, .actual_pa = pa };
	test_rig_feed(r, f, &a);
}

static void test_safe_stop_waits_for_vent(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	all_operational(r);
	tick(r, 0.001);
	test_rig_clear(r);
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
	struct test_rig *r = *state;
	core_request_stop(&r->c, r->t, &r->out);
	tick(r, 1.9);
	assert_false(r->out.stopped);
	tick(r, 0.2);
	assert_true(r->out.stopped);
}

/* ---- the mode machine inside the core ---------------------------------------------- */

static int setup_running(void **state)
{
	setup(state);
	struct test_rig *r = *state;
	all_operational(r);
	tick(r, 0.001);
	assert_int_equal(r->c.phase, CORE_PH_RUNNING);
	test_rig_clear(r);
	return 0;
}

/* dt seconds of 10 ms ticks with heartbeats (and regulator values that
 * follow the set points when follow is set); the output of the last tick
 * stays in r->out. */
static void run_for(struct test_rig *r, double dt, bool follow)
{
	for (double t = 0; t < dt - 1e-9; t += 0.01) {
		test_rig_clear(r);
		all_operational(r);
		if (follow) {
			actual(r, PROTO_F_REG1_ACTUAL, core_setpoint(&r->c, 0));
			actual(r, PROTO_F_REG2_ACTUAL, core_setpoint(&r->c, 1));
		}
		tick(r, 0.01);
	}
}

static void mode_cmd(struct test_rig *r, uint8_t seq, uint8_t mode, uint8_t law)
{
	struct proto_mode_cmd m = {
		.seq = seq, .cmd = PROTO_CMD_SET_MODE, .mode = mode, .law = law
	};
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
}

static uint8_t last_reply(const struct test_rig *r)
{
	struct proto_event ev;
	if (!find(r, PROTO_F_STATUS_TRACK, 0, &ev))
		fail_msg("no STATUS_TRACK reply");
	return ev.u.status_track.reply_result;
}

static void send_measures(struct test_rig *r, uint8_t regime, double f, double a)
{
	struct mode_measures ms = { .valid = true,
				    .regime = regime,
				    .f_hz = { f, f },
				    .a_m = { a, a },
				    .pk_valid = true,
				    .pk_pa = { 50e3, 80e3 } };
	test_rig_clear(r);
	core_on_measures(&r->c, &ms, r->t, &r->out);
}

static bool log_has(const struct test_rig *r, const char *s)
{
	for (unsigned i = 0; i < r->out.n_logs; i++)
		if (strstr(r->out.log[i].text, s))
			return true;
	return false;
}

/* The last STATUS_MODE.last_seq in the output: the operator's tool sends
 * that + 1 (daemon/vibroctl.c, learn_seq). */
static uint8_t status_last_seq(const struct test_rig *r)
{
	struct proto_event ev;
	if (!find(r, PROTO_F_STATUS_MODE, 0, &ev))
		fail_msg("no STATUS_MODE in the output");
	return ev.u.status_mode.last_seq;
}

/* Issue 12, 2: `cansend 201#6401000000000000; cansend 201#0A` used to
 * leave reply_seq at 0x0A, under the counter's reference 0x64: the next
 * `vibroctl mode idle` (reply_seq + 1) was STALE_SEQ.  Now a frame that
 * does not decode cannot move the reference, STATUS_MODE.last_seq carries
 * the reference itself, and idle is never stale. */
static void test_malformed_frame_cannot_lock_out(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	struct canfd_frame fr = { .can_id = 0x201, .len = 8, .data = { 0x64, 0x01 } };
	core_on_frame(&r->c, &fr, false, r->t, &r->out); /* SET_MODE IDLE, seq 0x64 */
	test_rig_clear(r);
	fr = (struct canfd_frame){ .can_id = 0x201, .len = 1, .data = { 0x0A } };
	core_on_frame(&r->c, &fr, false, r->t, &r->out);
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_seq, 0x0A); /* its sender sees the reply */
	assert_int_equal(ev.u.status_track.reply_result, PROTO_REPLY_BAD_FRAME);
	uint8_t next = (uint8_t)(status_last_seq(r) + 1);
	assert_int_equal(next, 0x65);
	/* The old rule's choice, reply_seq + 1, still rests the rig. */
	mode_cmd(r, (uint8_t)(ev.u.status_track.reply_seq + 1), PROTO_MODE_IDLE, 0);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	assert_int_equal(r->c.rx_seq, 0x64); /* an old idle does not move the reference */
	/* A reset with last_seq + 1 is counted (NOT_IN_FAULT here), not stale. */
	struct proto_mode_cmd m = { .seq = next, .cmd = PROTO_CMD_RESET };
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_equal(last_reply(r), PROTO_REPLY_NOT_IN_FAULT);
	/* A flood of frames that do not decode changes none of it. */
	for (unsigned i = 0; i < 300; i++) {
		fr = (struct canfd_frame){ .can_id = 0x201, .len = 1, .data = { (uint8_t)i } };
		core_on_frame(&r->c, &fr, false, r->t, &r->out);
		test_rig_clear(r);
	}
	assert_int_equal(r->c.rx_seq, next);
}

static int frame_index(const struct test_rig *r, enum proto_frame f)
{
	struct proto_event ev;
	for (unsigned i = 0; i < r->out.n_frames; i++)
		if (proto_decode(&r->cfg.proto, &r->out.frame[i], r->out.fd[i], &ev) == 0 &&
		    ev.frame == f)
			return (int)i;
	return -1;
}

/* Issue 12, 3: a regulator that resumes its last set point when the
 * master's heartbeat returns, or when it is started, must hold 0/vent from
 * us first: the very first heartbeat and NMT start come after a set point. */
static void test_setpoints_before_first_heartbeat_and_nmt(void **state)
{
	struct test_rig *r = *state;
	hb(r, PROTO_F_REG1_HB, PROTO_HB_BOOTUP); /* before the first tick */
	int nmt = frame_index(r, PROTO_F_NMT), sp = frame_index(r, PROTO_F_REG1_SETPOINT);
	assert_true(nmt >= 0);
	assert_true(sp >= 0 && sp < nmt);
	assert_true(frame_index(r, PROTO_F_REG2_SETPOINT) < nmt);
	struct proto_event ev;
	assert_true(find(r, PROTO_F_REG1_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0);
	assert_true(ev.u.setpoint.control & PROTO_CW_VENT);
	/* A fresh core's first tick: set points, then the heartbeat. */
	assert_int_equal(core_init(&r->c, &r->cfg, r->t), 0);
	test_rig_clear(r);
	tick(r, 0.001);
	int hbi = frame_index(r, PROTO_F_DAEMON_HB);
	sp = frame_index(r, PROTO_F_REG1_SETPOINT);
	assert_true(hbi >= 0);
	assert_true(sp >= 0 && sp < hbi);
}

/* Issue 12, 4: three heartbeats lost in one tick took 21 frames, the core
 * output holds 16: the third fault's status and the EMCY were dropped.
 * Now a call's set points and status go out once and one EMCY carries
 * every fault bit. */
static void test_three_faults_in_one_tick_lose_nothing(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	for (int i = 0; i < 100; i++) {
		test_rig_clear(r);
		all_operational(r);
		tick(r, 0.001);
	}
	for (int i = 0; i < 600 && !r->c.faults; i++) { /* all three fall silent at once */
		test_rig_clear(r);
		tick(r, 0.001);
	}
	uint32_t hb3 = PROTO_FAULT_HB_REG1 | PROTO_FAULT_HB_REG2 | PROTO_FAULT_HB_ADC;
	assert_int_equal(r->c.faults, hb3);
	assert_int_equal(r->out.dropped_frames, 0);
	assert_int_equal(r->out.dropped_logs, 0);
	assert_true(find(r, PROTO_F_DAEMON_EMCY, 0, &ev));
	assert_int_equal(ev.u.emcy.code, PROTO_EMCY_DAEMON_FAULT);
	assert_int_equal(ev.u.emcy.data & hb3, hb3);
	assert_true(find(r, PROTO_F_STATUS_MODE, 0, &ev));
	assert_int_equal(ev.u.status_mode.faults, hb3);
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_true(find(r, PROTO_F_REG2_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0);
	assert_false(find(r, PROTO_F_STATUS_MODE, 1, &ev)); /* one burst */
	assert_true(log_has(r, "0x10") && log_has(r, "0x11") && log_has(r, "0x20"));
}

/* Issue 12, 7: after SIGSTOP the fault list named the nodes although
 * they were alive: the daemon's own stall is the cause. */
static void test_stall_is_the_cause_not_the_nodes(void **state)
{
	struct test_rig *r = *state;
	run_for(r, 0.5, true);
	test_rig_clear(r);
	tick(r, 2.0); /* not scheduled for 2 s; the nodes kept talking */
	assert_true(r->c.faults & PROTO_FAULT_STALL);
	assert_int_equal(
	    r->c.faults & (PROTO_FAULT_HB_REG1 | PROTO_FAULT_HB_REG2 | PROTO_FAULT_HB_ADC), 0);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_true(r->out.n_logs >= 1);
	assert_non_null(strstr(r->out.log[0].text, "not scheduled for 2000 ms"));
	assert_non_null(strstr(r->out.log[0].text, "stall"));
	/* The regulators' "master heartbeat lost", queued during the stall,
	 * is its effect: the stall stays named first. */
	struct proto_emcy e = { .code = PROTO_EMCY_HEARTBEAT, .reg = 0x11, .detail = 0x01 };
	test_rig_clear(r);
	r->t -= 0.5; /* received during the stall */
	test_rig_feed(r, PROTO_F_REG1_EMCY, &e);
	r->t += 0.5;
	assert_true(r->c.faults & PROTO_FAULT_EMCY_REG1);
	char line[256];
	core_status_line(&r->c, line, sizeof(line));
	assert_non_null(strstr(line, "fault=stall,emcy_reg1"));
	/* The queued heartbeats, stamped before the gap, then fresh ones: no
	 * node is lost. */
	for (int i = 0; i < 80; i++) { /* 0.8 s of reading the backlog */
		double t_now = r->t;
		r->t = t_now - 1.5;
		all_operational(r);
		r->t = t_now;
		test_rig_clear(r);
		tick(r, 0.01);
	}
	assert_int_equal(
	    r->c.faults & (PROTO_FAULT_HB_REG1 | PROTO_FAULT_HB_REG2 | PROTO_FAULT_HB_ADC), 0);
	run_for(r, 1.0, true);
	assert_int_equal(r->c.faults, PROTO_FAULT_STALL | PROTO_FAULT_EMCY_REG1);
	/* A node that is really gone after a stall is still lost. */
	test_rig_clear(r);
	tick(r, 2.0);
	for (int i = 0; i < 60; i++) {
		test_rig_clear(r);
		hb(r, PROTO_F_REG1_HB, PROTO_HB_OPERATIONAL);
		hb(r, PROTO_F_ADC_HB, PROTO_HB_OPERATIONAL);
		tick(r, 0.01);
	}
	assert_true(r->c.faults & PROTO_FAULT_HB_REG2);
	assert_false(r->c.faults & PROTO_FAULT_HB_REG1);
}

static unsigned count_frames(const struct test_rig *r, enum proto_frame f)
{
	struct proto_event ev;
	unsigned n = 0;
	while (find(r, f, n, &ev))
		n++;
	return n;
}

/* Issue 12, 5: every refusal was logged and answered with a full status
 * burst.  Above [limits] reject_rate_hz, STATUS_TRACK alone answers and
 * the log counts what it left out. */
static void test_refusals_rate_limited(void **state)
{
	struct test_rig *r = *state;
	unsigned bursts = 0, tracks = 0, logs = 0;
	unsigned long told = 0, k;
	for (unsigned i = 0; i < 400; i++) { /* 400 malformed commands in 0.4 s */
		test_rig_clear(r);
		r->t += 0.001;
		struct canfd_frame fr = { .can_id = 0x201, .len = 1, .data = { (uint8_t)i } };
		core_on_frame(&r->c, &fr, false, r->t, &r->out);
		bursts += count_frames(r, PROTO_F_STATUS_MODE);
		tracks += count_frames(r, PROTO_F_STATUS_TRACK);
		logs += r->out.n_logs;
		for (unsigned j = 0; j < r->out.n_logs; j++) {
			const char *p = strstr(r->out.log[j].text, "(and ");
			if (p && sscanf(p, "(and %lu refusals", &k) == 1)
				told += k;
		}
		struct proto_event ev;
		assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev)); /* always answered */
		assert_int_equal(ev.u.status_track.reply_seq, (uint8_t)i);
	}
	double cap = r->cfg.reject_rate_hz;
	assert_in_range(bursts, 1, (unsigned)(cap + 0.4 * cap + 1));
	assert_int_equal(tracks, 400);
	assert_in_range(logs, 1, (unsigned)(cap + 0.4 * cap + 1));
	/* A quiet second later one line says how many were not logged. */
	bool said = false;
	for (int i = 0; i < 150 && !said; i++) {
		test_rig_clear(r);
		tick(r, 0.01);
		said = log_has(r, "refused commands not logged");
	}
	assert_true(said);
	assert_int_equal(sscanf(r->out.log[0].text, "%lu refused", &k), 1);
	assert_int_equal(told + k, 400 - logs); /* every refusal logged or counted */
}

static void test_mode_command_ramps_and_reports(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	mode_cmd(r, 1, PROTO_MODE_AIR_CUSHION, 0);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	assert_true(find(r, PROTO_F_STATUS_MODE, 0, &ev));
	assert_int_equal(ev.u.status_mode.mode, PROTO_MODE_RAMPING);
	assert_int_equal(ev.u.status_mode.target_mode, PROTO_MODE_AIR_CUSHION);
	assert_int_equal(ev.u.status_mode.state, PROTO_STATE_RAMPING);
	assert_int_equal(ev.u.status_mode.last_seq, 1);
	run_for(r, 0.2, true);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_RAMPING);
	assert_int_equal(r->c.mm.pstate, PROTO_STATE_CONFIRMING);
	bool got = false;
	for (int i = 0; i < 5 && !got; i++) { /* the next 20 ms set point refresh */
		run_for(r, 0.01, true);
		got = find(r, PROTO_F_REG1_SETPOINT, 0, &ev);
	}
	assert_true(got);
	assert_true(fabs(ev.u.setpoint.setpoint_pa - 10e3) < 100);
	assert_true(ev.u.setpoint.control & PROTO_CW_ENABLE);
	send_measures(r, PROTO_RG_AIR_CUSHION, 0, 0);
	send_measures(r, PROTO_RG_AIR_CUSHION, 0, 0);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_AIR_CUSHION);
	assert_true(find(r, PROTO_F_STATUS_MODE, 0, &ev));
	assert_int_equal(ev.u.status_mode.mode, PROTO_MODE_AIR_CUSHION);
	assert_int_equal(ev.u.status_mode.state, PROTO_STATE_CONFIRMED);
	assert_true(find(r, PROTO_F_STATUS_PRESSURE, 0, &ev));
	assert_true(fabs(ev.u.status_pressure.pk2_pa - 80e3) < 200);
}

/* No observer: the transition ends in FAULT with the reason, both set
 * points 0 and vented, EMCY, within the tick that saw the second timeout. */
static void test_no_measures_ends_in_fault_with_reason(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	mode_cmd(r, 1, PROTO_MODE_AIR_CUSHION, 0);
	run_for(r, 6.0, true);
	assert_int_not_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_int_equal(r->c.mm.pstate, PROTO_STATE_RETRYING);
	bool faulted = false;
	for (int i = 0; i < 20 && !faulted; i++) {
		run_for(r, 0.01, true);
		faulted = core_mode(&r->c) == PROTO_MODE_FAULT;
	}
	assert_true(faulted);
	assert_true(r->c.faults & PROTO_FAULT_CONFIRM_TIMEOUT);
	assert_true(log_has(r, "no measures from the observer"));
	assert_true(find(r, PROTO_F_REG1_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0.0 && (ev.u.setpoint.control & PROTO_CW_VENT));
	assert_true(find(r, PROTO_F_REG2_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0.0);
	assert_true(find(r, PROTO_F_DAEMON_EMCY, 0, &ev));
	assert_true(ev.u.emcy.data & PROTO_FAULT_CONFIRM_TIMEOUT);
	assert_true(find(r, PROTO_F_STATUS_MODE, 0, &ev));
	assert_int_equal(ev.u.status_mode.mode, PROTO_MODE_FAULT);
	/* Reset leads back to IDLE, which the vented regulators confirm. */
	struct proto_mode_cmd m = { .seq = 2, .cmd = PROTO_CMD_RESET };
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_IDLE);
	assert_int_equal(r->c.faults, 0);
	mode_cmd(r, 3, PROTO_MODE_IDLE, 0);
	run_for(r, 0.1, true);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_IDLE);
	assert_int_equal(r->c.mm.pstate, PROTO_STATE_CONFIRMED);
}

static void test_refusals_are_answered_and_change_nothing(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	/* Non-harmonic on the default rig (lk1 == lk2). */
	mode_cmd(r, 1, PROTO_MODE_AUTOVIBRATION, PROTO_LAW_NON_HARMONIC);
	assert_int_equal(last_reply(r), PROTO_REPLY_LAW_UNREACHABLE);
	assert_true(log_has(r, "lk1 != lk2"));
	assert_int_equal(core_mode(&r->c), PROTO_MODE_IDLE);
	assert_int_equal(r->c.reject_count, 1);
	/* An override above the regulator's limit (lower than the codec's). */
	r->c.cfg.proto.sp_max[1] = 300e3;
	struct proto_mode_cmd m = { .seq = 2,
				    .cmd = PROTO_CMD_SET_MODE,
				    .mode = PROTO_MODE_AIR_CUSHION,
				    .p2_valid = true,
				    .p2_pa = 400e3 };
	struct proto_config wide = r->cfg.proto;
	struct canfd_frame fr;
	assert_true(proto_encode(&wide, PROTO_F_MODE_CMD, &m, &fr) >= 0);
	test_rig_clear(r);
	core_on_frame(&r->c, &fr, false, r->t, &r->out);
	assert_int_equal(last_reply(r), PROTO_REPLY_PRESSURE_LIMIT);
	assert_true(find(r, PROTO_F_STATUS_TRACK, 0, &ev));
	assert_int_equal(ev.u.status_track.reply_seq, 2);
	assert_true(log_has(r, "reg2_max_pa"));
	assert_int_equal(core_mode(&r->c), PROTO_MODE_IDLE);
	/* A target outside autovibration. */
	struct proto_target_cmd t = { .seq = 3, .freq_valid = true, .freq_hz = 16 };
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_TARGET_CMD, &t);
	assert_int_equal(last_reply(r), PROTO_REPLY_BAD_TARGET);
	assert_int_equal(target_view(&r->c.tgt).kind, TARGET_NONE);
	assert_int_equal(r->c.reject_count, 3);
	/* A repeated target counter is stale, shared with MODE_CMD. */
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_TARGET_CMD, &t);
	assert_int_equal(last_reply(r), PROTO_REPLY_STALE_SEQ);
	/* Stopping: BUSY. */
	core_request_stop(&r->c, r->t, &r->out);
	mode_cmd(r, 4, PROTO_MODE_AIR_CUSHION, 0);
	assert_int_equal(last_reply(r), PROTO_REPLY_BUSY);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_STOPPING);
}

static void reach_autovibration(struct test_rig *r)
{
	mode_cmd(r, 1, PROTO_MODE_AUTOVIBRATION, 0);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	run_for(r, 0.6, true);
	send_measures(r, PROTO_RG_HARMONIC, 16.3, 7e-3);
	send_measures(r, PROTO_RG_HARMONIC, 16.3, 7e-3);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_AUTOVIBRATION);
}

/* The hold loop on a static map A = 7 mm + 1e-7 m/Pa * offset (the loop is
 * tuned for 6e-8: a plant 1.7 times stronger than assumed must still settle). */
static void test_amplitude_target_held(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	reach_autovibration(r);
	struct proto_target_cmd t = { .seq = 2, .amp_valid = true, .amp_m = 8e-3 };
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_TARGET_CMD, &t);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	double a = 7e-3;
	for (int i = 0; i < 120; i++) { /* 30 s of measures at 4 Hz */
		run_for(r, 0.25, true);
		send_measures(r, PROTO_RG_HARMONIC, 16.3, a);
		a = 7e-3 + 1e-7 * r->c.mm.offset_pa;
	}
	assert_true(fabs(a - 8e-3) < 0.02 * 8e-3);
	assert_true(fabs(core_setpoint(&r->c, 0) - (60e3 + r->c.mm.offset_pa)) < 1);
	bool got = false;
	for (int i = 0; i < 12 && !got; i++) { /* the next 100 ms status burst */
		run_for(r, 0.01, true);
		got = find(r, PROTO_F_STATUS_TRACK, 0, &ev);
	}
	assert_true(got);
	assert_true(ev.u.status_track.track_flags & PROTO_TRACK_AMP);
	assert_true(ev.u.status_track.track_flags & PROTO_TRACK_SETTLED);
	assert_true(fabs(ev.u.status_track.amp_err_m) < 0.1e-3);
	/* Both at once is refused; release is accepted. */
	struct proto_target_cmd both = { .seq = 3, .amp_valid = true, .freq_valid = true };
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_TARGET_CMD, &both);
	assert_int_equal(last_reply(r), PROTO_REPLY_BAD_TARGET);
	struct proto_target_cmd rel = { .seq = 4 };
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_TARGET_CMD, &rel);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	assert_int_equal(target_view(&r->c.tgt).kind, TARGET_NONE);
}

/* target.c's refusals in autovibration: a value that is no positive
 * number, and any target once the safe stop has begun. */
static void test_target_refused_zero_and_stopping(void **state)
{
	struct test_rig *r = *state;
	reach_autovibration(r);
	struct proto_target_cmd t = { .seq = 2, .freq_valid = true, .freq_hz = 0 };
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_TARGET_CMD, &t);
	assert_int_equal(last_reply(r), PROTO_REPLY_BAD_TARGET);
	assert_true(log_has(r, "must be > 0"));
	assert_int_equal(target_view(&r->c.tgt).kind, TARGET_NONE);
	core_request_stop(&r->c, r->t, &r->out);
	struct proto_target_cmd ok = { .seq = 3, .freq_valid = true, .freq_hz = 16 };
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_TARGET_CMD, &ok);
	assert_int_equal(last_reply(r), PROTO_REPLY_BUSY);
	assert_true(log_has(r, "stopping"));
	assert_int_equal(target_view(&r->c.tgt).kind, TARGET_NONE);
}

static void test_track_fault_from_regulator_values(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	mode_cmd(r, 1, PROTO_MODE_AIR_CUSHION, 0);
	run_for(r, 0.5, true);
	bool faulted = false;
	for (int i = 0; i < 150 && !faulted; i++) { /* REG1 stuck at 60 kPa */
		test_rig_clear(r);
		all_operational(r);
		actual(r, PROTO_F_REG1_ACTUAL, 60e3);
		actual(r, PROTO_F_REG2_ACTUAL, core_setpoint(&r->c, 1));
		tick(r, 0.01);
		faulted = core_mode(&r->c) == PROTO_MODE_FAULT;
		if (i < 95)
			assert_false(faulted);
	}
	assert_true(faulted);
	assert_true(r->c.faults & PROTO_FAULT_TRACK_REG1);
	assert_false(r->c.faults & PROTO_FAULT_TRACK_REG2);
	assert_true(find(r, PROTO_F_REG1_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0.0);
	assert_true(log_has(r, "regulator 1 does not follow"));
}

static void test_overpressure_and_observer_fault_in_same_call(void **state)
{
	struct test_rig *r = *state;
	struct proto_event ev;
	reach_autovibration(r);
	struct mode_measures ms = {
		.valid = true, .regime = PROTO_RG_HARMONIC, .pk_valid = true, .pk_pa = { NAN, 10e3 }
	};
	/* NaN estimates are no estimates: neither a fault nor a status value. */
	test_rig_clear(r);
	core_on_measures(&r->c, &ms, r->t, &r->out);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_AUTOVIBRATION);
	assert_false(r->c.meas.pk_valid);
	ms.pk_pa[0] = 950e3;
	test_rig_clear(r);
	core_on_measures(&r->c, &ms, r->t, &r->out);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_true(r->c.faults & PROTO_FAULT_OVERPRESSURE1);
	assert_true(find(r, PROTO_F_REG2_SETPOINT, 0, &ev));
	assert_true(ev.u.setpoint.setpoint_pa == 0.0);
	assert_true(find(r, PROTO_F_DAEMON_EMCY, 0, &ev));
	ms.pk_valid = false;
	ms.observer_fault = true;
	test_rig_clear(r);
	core_on_measures(&r->c, &ms, r->t, &r->out);
	assert_true(r->c.faults & PROTO_FAULT_OBSERVER);
	assert_true(find(r, PROTO_F_DAEMON_EMCY, 0, &ev)); /* a new bit: told again */
}

static void test_measures_that_stop_are_an_observer_fault(void **state)
{
	struct test_rig *r = *state;
	reach_autovibration(r);
	run_for(r, 1.9, true);
	send_measures(r, PROTO_RG_HARMONIC, 16.3, 7e-3);
	run_for(r, 1.9, true);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_AUTOVIBRATION);
	bool faulted = false;
	for (int i = 0; i < 20 && !faulted; i++) {
		run_for(r, 0.01, true);
		faulted = core_mode(&r->c) == PROTO_MODE_FAULT;
	}
	assert_true(faulted);
	assert_true(r->c.faults & PROTO_FAULT_OBSERVER);
	assert_true(log_has(r, "they stopped"));
	/* In IDLE a silent observer is no fault. */
	struct proto_mode_cmd m = { .seq = 9, .cmd = PROTO_CMD_RESET };
	test_rig_clear(r);
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	run_for(r, 3.0, true);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_IDLE);
}

/* ADC frames for dt seconds at the default 2 kHz on channels 0 and 1
 * (classic frames, 3 samples), every skip-th frame lost (0: none), with
 * 10 ms ticks, heartbeats and regulators that follow. */
static void adc_for(struct test_rig *r, double dt, unsigned skip, uint8_t *seq)
{
	static unsigned k;
	double frames_per_tick = 2000.0 * 2 / 3 * 0.01, acc = 0.0;
	for (double t = 0; t < dt - 1e-9; t += 0.01) {
		test_rig_clear(r);
		all_operational(r);
		actual(r, PROTO_F_REG1_ACTUAL, core_setpoint(&r->c, 0));
		actual(r, PROTO_F_REG2_ACTUAL, core_setpoint(&r->c, 1));
		for (acc += frames_per_tick; acc >= 1.0; acc -= 1.0) {
			struct proto_adc a = { .seq = (*seq)++ };
			for (unsigned i = 0; i < 3; i++)
				a.chan[i] = (uint8_t)((k * 3 + i) % 2);
			k++;
			if (skip && k % skip == 0)
				continue; /* lost on the way */
			test_rig_feed(r, PROTO_F_ADC_SAMPLES, &a);
			if (core_mode(&r->c) == PROTO_MODE_FAULT)
				return;
		}
		tick(r, 0.01);
	}
}

/* A few lost ADC frames are predicted through; when the observer loses more
 * than [limits] adc_loss_max of its samples it is blind: FAULT adc_seq,
 * with the rate and what to check in the log.  In IDLE nothing is judged. */
static void test_adc_frames_lost_fault(void **state)
{
	struct test_rig *r = *state;
	uint8_t seq = 0;
	adc_for(r, 1.5, 2, &seq); /* half lost, at rest */
	assert_int_equal(core_mode(&r->c), PROTO_MODE_IDLE);
	assert_true(r->c.est.loss > 0.3); /* 0.5 (1 - e^-1.5) */
	adc_for(r, 4.0, 20, &seq);	  /* the last second counts: 5 % */
	mode_cmd(r, 1, PROTO_MODE_AIR_CUSHION, 0);
	adc_for(r, 2.0, 20, &seq); /* 5 % */
	assert_int_not_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_true(r->c.est.loss > 0.03 && r->c.est.loss < 0.08);
	adc_for(r, 2.0, 2, &seq); /* 50 % */
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_true(r->c.faults & PROTO_FAULT_ADC_SEQ);
	assert_true(log_has(r, "ADC samples lost: 2"));
	assert_true(log_has(r, "[limits] adc_loss_max"));
}

static int setup_program(void **state)
{
	static struct test_rig r;
	memset(&r, 0, sizeof(r));
	test_core_cfg(&r.cfg);
	r.cfg.prog.n = 2;
	r.cfg.prog.autostart = true;
	r.cfg.prog.step[0] = (struct prog_step){ .mode = PROTO_MODE_AIR_CUSHION,
						 .until_confirmed = true,
						 .line = 40 };
	r.cfg.prog.step[1] = (struct prog_step){
		.mode = PROTO_MODE_AUTOVIBRATION, .duration_s = 1.0, .amp_m = 7.5e-3, .line = 41
	};
	assert_int_equal(core_init(&r.c, &r.cfg, 0.0), 0);
	*state = &r;
	return 0;
}

static void test_program_autostart_and_outside_command_stops_it(void **state)
{
	struct test_rig *r = *state;
	run_for(r, 0.02, true); /* READY, then the first step */
	assert_true(prog_running(&r->c.prog));
	assert_int_equal(r->c.mm.target, PROTO_MODE_AIR_CUSHION);
	run_for(r, 0.2, true);
	send_measures(r, PROTO_RG_AIR_CUSHION, 0, 0);
	send_measures(r, PROTO_RG_AIR_CUSHION, 0, 0);
	run_for(r, 0.02, true);
	assert_int_equal(r->c.mm.target, PROTO_MODE_AUTOVIBRATION);
	assert_int_equal(target_view(&r->c.tgt).kind, TARGET_AMP); /* the step's target */
	mode_cmd(r, 1, PROTO_MODE_IDLE, 0);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	assert_false(prog_running(&r->c.prog));
	assert_true(log_has(r, "program stopped at step 2"));
	assert_int_equal(target_view(&r->c.tgt).kind, TARGET_NONE);
	/* The start convention: SET_MODE idle with a law runs it again. */
	mode_cmd(r, 2, PROTO_MODE_IDLE, PROTO_LAW_HARMONIC);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	assert_true(prog_running(&r->c.prog));
	run_for(r, 0.02, true);
	assert_int_equal(r->c.mm.target, PROTO_MODE_AIR_CUSHION);
}

static void test_program_start_refused_without_steps(void **state)
{
	struct test_rig *r = *state;
	mode_cmd(r, 1, PROTO_MODE_IDLE, PROTO_LAW_HARMONIC);
	assert_int_equal(last_reply(r), PROTO_REPLY_UNKNOWN_CMD);
	assert_true(log_has(r, "[program] has no step"));
	assert_int_equal(core_mode(&r->c), PROTO_MODE_IDLE);
}

static void test_reconfigure_only_at_rest(void **state)
{
	struct test_rig *r = *state;
	struct core_cfg cc = r->cfg;
	cc.mode.ramp_pa_s = 12345.0;
	cc.consumer_timeout_s[0] = 9.0; /* supervision stays as it started */
	assert_int_equal(core_reconfigure(&r->c, &cc), 0);
	assert_true(r->c.mm.cfg.ramp_pa_s == 12345.0);
	assert_true(r->c.cfg.consumer_timeout_s[0] == r->cfg.consumer_timeout_s[0]);
	mode_cmd(r, 1, PROTO_MODE_AIR_CUSHION, PROTO_LAW_DEFAULT);
	assert_int_equal(last_reply(r), PROTO_REPLY_ACCEPTED);
	run_for(r, 0.05, true);
	cc.mode.ramp_pa_s = 777.0;
	assert_int_equal(core_reconfigure(&r->c, &cc), -EBUSY); /* a transition runs */
	assert_true(r->c.mm.cfg.ramp_pa_s == 12345.0);
}

/* A configuration one part refuses changes no part: the new [modes] ramp
 * does not take effect when [hold] or [modes] cannot be used. */
static void test_refused_reconfigure_changes_nothing(void **state)
{
	struct test_rig *r = *state;
	struct core_cfg cc = r->cfg;
	double ramp = r->c.mm.cfg.ramp_pa_s;
	cc.mode.ramp_pa_s = 12345.0;
	cc.hold.freq_gain_hz_pa = 0.0; /* the hold loop cannot be tuned */
	assert_int_equal(core_reconfigure(&r->c, &cc), -EINVAL);
	assert_true(r->c.mm.cfg.ramp_pa_s == ramp);
	cc = r->cfg;
	cc.mode.ramp_pa_s = 12345.0;
	cc.mode.confirm_n = 0; /* the mode machine refuses it */
	assert_int_equal(core_reconfigure(&r->c, &cc), -EINVAL);
	assert_true(r->c.mm.cfg.ramp_pa_s == ramp);
}

/* An override the codec refuses is a PRESSURE_LIMIT with its true reason: a
 * negative one is below the lowest set point, not "above" the maximum. */
static void test_override_refusal_names_the_side(void **state)
{
	struct test_rig *r = *state;
	struct proto_config wide = r->cfg.proto;
	wide.sp_min[0] = wide.sp_min[1] = -2e5;
	wide.sp_max[0] = wide.sp_max[1] = 2e6;
	const double p[] = { -50e3, 900e3 };
	const char *const want[] = {
		"override p1 of -50.0 kPa below 0.0 kPa",
		"override p1 of 900.0 kPa above 800.0 kPa ([limits] reg1_max_pa)"
	};
	for (unsigned i = 0; i < 2; i++) {
		struct proto_mode_cmd m = { .seq = (uint8_t)(10 + i),
					    .cmd = PROTO_CMD_SET_MODE,
					    .mode = PROTO_MODE_AIR_CUSHION,
					    .p1_valid = true,
					    .p1_pa = p[i] };
		struct canfd_frame fr;
		assert_int_equal(proto_encode(&wide, PROTO_F_MODE_CMD, &m, &fr), PROTO_OK);
		test_rig_clear(r);
		core_on_frame(&r->c, &fr, false, r->t, &r->out);
		assert_int_equal(last_reply(r), PROTO_REPLY_PRESSURE_LIMIT);
		if (!log_has(r, want[i]))
			fail_msg("log lacks '%s': %s", want[i],
				 r->out.n_logs ? r->out.log[0].text : "(no log)");
		assert_false(log_has(r, i == 0 ? "above" : "below"));
		assert_int_equal(core_mode(&r->c), PROTO_MODE_IDLE);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_bootup_starts_node_and_ready_waits, setup),
		cmocka_unit_test_setup(test_heartbeat_and_setpoints_are_periodic, setup),
		cmocka_unit_test_setup(test_lost_node_faults_within_one_tick, setup),
		cmocka_unit_test_setup(test_all_nodes_lost_in_one_tick_fit_one_output, setup),
		cmocka_unit_test_setup(test_nodes_judged_at_the_frames_read_when_behind, setup),
		cmocka_unit_test_setup(test_reset_leaves_fault_only_when_node_back, setup),
		cmocka_unit_test_setup(test_stale_and_repeated_sequence_ignored, setup),
		cmocka_unit_test_setup(test_bad_command_frame_rejected_state_kept, setup),
		cmocka_unit_test_setup(test_safe_stop_waits_for_vent, setup),
		cmocka_unit_test_setup(test_safe_stop_times_out, setup),
		cmocka_unit_test_setup(test_mode_command_ramps_and_reports, setup_running),
		cmocka_unit_test_setup(test_no_measures_ends_in_fault_with_reason, setup_running),
		cmocka_unit_test_setup(test_refusals_are_answered_and_change_nothing,
				       setup_running),
		cmocka_unit_test_setup(test_amplitude_target_held, setup_running),
		cmocka_unit_test_setup(test_target_refused_zero_and_stopping, setup_running),
		cmocka_unit_test_setup(test_track_fault_from_regulator_values, setup_running),
		cmocka_unit_test_setup(test_overpressure_and_observer_fault_in_same_call,
				       setup_running),
		cmocka_unit_test_setup(test_adc_frames_lost_fault, setup_running),
		cmocka_unit_test_setup(test_measures_that_stop_are_an_observer_fault,
				       setup_running),
		cmocka_unit_test_setup(test_program_autostart_and_outside_command_stops_it,
				       setup_program),
		cmocka_unit_test_setup(test_program_start_refused_without_steps, setup_running),
		cmocka_unit_test_setup(test_reconfigure_only_at_rest, setup_running),
		cmocka_unit_test_setup(test_refused_reconfigure_changes_nothing, setup_running),
		cmocka_unit_test_setup(test_override_refusal_names_the_side, setup_running),
		cmocka_unit_test_setup(test_malformed_frame_cannot_lock_out, setup_running),
		cmocka_unit_test_setup(test_setpoints_before_first_heartbeat_and_nmt, setup),
		cmocka_unit_test_setup(test_three_faults_in_one_tick_lose_nothing, setup),
		cmocka_unit_test_setup(test_stall_is_the_cause_not_the_nodes, setup_running),
		cmocka_unit_test_setup(test_refusals_rate_limited, setup_running),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
