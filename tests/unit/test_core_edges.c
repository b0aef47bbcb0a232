/* test_core_edges.c — the control core's less travelled paths, found by
 * `make coverage` and the mutation check (docs/reliability.md): interface
 * events, EMCYs, the safe stop's vent confirmation and its timeout, and the
 * status line.  Each test asserts what the bus and the log must show. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>
#include <linux/can/error.h>

#include "tests/unit/support.h"
#include "daemon/core/core.h"

static void tick(struct test_rig *r, double dt)
{
	r->t += dt;
	core_on_tick(&r->c, r->t, &r->out);
}

static void alive(struct test_rig *r)
{
	static const enum proto_frame hb[3] = { PROTO_F_REG1_HB, PROTO_F_REG2_HB, PROTO_F_ADC_HB };
	for (int i = 0; i < 3; i++) {
		struct proto_heartbeat h = { .state = PROTO_HB_OPERATIONAL };
		test_rig_feed(r, hb[i], &h);
	}
}

static void actual(struct test_rig *r, int reg, double pa)
{
	struct proto_reg_actual a = { .status = PROTO_SW_READY, .actual_pa = pa };
	test_rig_feed(r, (enum proto_frame)(PROTO_F_REG1_ACTUAL + reg), &a);
}

/* The n-th output frame of kind f, decoded; false if absent. */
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

static bool logged(const struct test_rig *r, const char *text)
{
	for (unsigned i = 0; i < r->out.n_logs; i++)
		if (strstr(r->out.log[i].text, text))
			return true;
	return false;
}

/* Both regulators' last set point in this output is 0 with the vent bit. */
static void assert_vented_out(const struct test_rig *r)
{
	for (int k = 0; k < 2; k++) {
		struct proto_event ev;
		bool seen = false;
		for (unsigned n = 0; find(r, (enum proto_frame)(PROTO_F_REG1_SETPOINT + k), n, &ev);
		     n++)
			seen = ev.u.setpoint.setpoint_pa == 0.0 &&
			       (ev.u.setpoint.control & PROTO_CW_VENT);
		assert_true(seen);
	}
}

static int setup(void **state)
{
	static struct test_rig r;
	memset(&r, 0, sizeof(r));
	test_core_cfg(&r.cfg);
	assert_int_equal(core_init(&r.c, &r.cfg, 0.0), 0);
	alive(&r);
	tick(&r, 0.001);
	assert_true(r.out.ready);
	*state = &r;
	return 0;
}

/* Air cushion commanded and its supplies (10 / 10 kPa by default) reached;
 * without measures it waits for confirmation (reported RAMPING). */
static void to_air_cushion(struct test_rig *r)
{
	struct proto_mode_cmd m = { .seq = 1,
				    .cmd = PROTO_CMD_SET_MODE,
				    .mode = PROTO_MODE_AIR_CUSHION };
	test_rig_feed(r, PROTO_F_MODE_CMD, &m);
	for (int i = 0; i < 200; i++) {
		if (i % 50 == 0)
			alive(r);
		tick(r, 0.001);
	}
	assert_true(core_setpoint(&r->c, 0) > 0.0 && core_setpoint(&r->c, 1) > 0.0);
}

static void test_interface_down_faults_and_vents(void **state)
{
	struct test_rig *r = *state;
	to_air_cushion(r);
	test_rig_clear(r);
	core_on_bus(&r->c, CORE_BUS_DOWN, r->t, &r->out);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_true(r->c.faults & PROTO_FAULT_CAN_ERROR);
	assert_vented_out(r);
	assert_true(logged(r, "CAN interface down"));
	/* Nothing more goes out while the interface is down ... */
	test_rig_clear(r);
	tick(r, 0.2);
	assert_int_equal(r->out.n_frames, 0);
	/* ... and it says so when it is back, still in FAULT. */
	core_on_bus(&r->c, CORE_BUS_UP, r->t, &r->out);
	assert_true(logged(r, "CAN interface back"));
	test_rig_clear(r);
	tick(r, 0.001);
	struct proto_event ev;
	assert_true(find(r, PROTO_F_DAEMON_HB, 0, &ev));
	assert_true(find(r, PROTO_F_REG1_SETPOINT, 0, &ev));
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
}

static void test_bus_off_faults_passive_and_overflow_only_warn(void **state)
{
	struct test_rig *r = *state;
	to_air_cushion(r);
	test_rig_clear(r);
	core_on_bus(&r->c, CORE_BUS_PASSIVE, r->t, &r->out);
	core_on_bus(&r->c, CORE_BUS_RX_OVERFLOW, r->t, &r->out);
	assert_true(logged(r, "error passive"));
	assert_true(logged(r, "receive queue overflowed"));
	assert_int_equal(r->c.faults, 0);
	assert_int_not_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_true(core_setpoint(&r->c, 0) > 0.0);
	test_rig_clear(r);
	core_on_bus(&r->c, CORE_BUS_OFF, r->t, &r->out);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_int_equal(r->c.faults, PROTO_FAULT_BUS_OFF);
	assert_vented_out(r);
	/* A restarted controller is not a reset: FAULT stays. */
	test_rig_clear(r);
	core_on_bus(&r->c, CORE_BUS_RESTARTED, r->t, &r->out);
	assert_false(logged(r, "CAN interface back")); /* the interface never went down */
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
}

static void test_emcy_faults_and_error_reset_does_not(void **state)
{
	struct test_rig *r = *state;
	to_air_cushion(r);
	test_rig_clear(r);
	struct proto_emcy e = { .code = PROTO_EMCY_NONE };
	test_rig_feed(r, PROTO_F_REG2_EMCY, &e);
	assert_true(logged(r, "EMCY error reset from node 0x11"));
	assert_int_equal(r->c.faults, 0);
	test_rig_clear(r);
	e.code = 0x4210; /* temperature: a code we have no name for */
	test_rig_feed(r, PROTO_F_REG2_EMCY, &e);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_int_equal(r->c.faults, PROTO_FAULT_EMCY_REG2);
	assert_true(logged(r, "EMCY 0x4210 (unknown code) from node 0x11 (REG2)"));
	assert_vented_out(r);
	struct proto_event ev;
	assert_true(find(r, PROTO_F_DAEMON_EMCY, 0, &ev));
	assert_int_equal(ev.u.emcy.code, PROTO_EMCY_DAEMON_FAULT);
	assert_int_equal(ev.u.emcy.data, PROTO_FAULT_EMCY_REG2);
}

/* The safe stop ends when both regulators report at most vent_tol_pa
 * after the stop began, not before, and not on one of them. */
static void test_safe_stop_waits_for_both_vented(void **state)
{
	struct test_rig *r = *state;
	to_air_cushion(r);
	actual(r, 0, 1e3); /* before the stop: does not count */
	actual(r, 1, 1e3);
	test_rig_clear(r);
	r->t += 0.001;
	core_request_stop(&r->c, r->t, &r->out);
	assert_vented_out(r);
	assert_int_equal(core_mode(&r->c), PROTO_MODE_STOPPING);
	tick(r, 0.01);
	assert_false(r->out.stopped);
	actual(r, 0, r->cfg.vent_tol_pa); /* at the tolerance: vented */
	tick(r, 0.01);
	assert_false(r->out.stopped); /* regulator 2 has not said so */
	actual(r, 1, r->cfg.vent_tol_pa + 100.0);
	tick(r, 0.01);
	assert_false(r->out.stopped);
	test_rig_clear(r);
	actual(r, 1, 0.0);
	tick(r, 0.01);
	assert_true(r->out.stopped);
	assert_true(logged(r, "safe stop: both regulators vented"));
	assert_false(core_healthy(&r->c));
	/* A second stop request changes nothing. */
	test_rig_clear(r);
	core_request_stop(&r->c, r->t, &r->out);
	assert_int_equal(r->out.n_frames, 0);
}

static void test_safe_stop_times_out(void **state)
{
	struct test_rig *r = *state;
	to_air_cushion(r);
	test_rig_clear(r);
	r->t = 1.0; /* exact binary times from here: the timeout is met exactly */
	core_request_stop(&r->c, r->t, &r->out);
	double t0 = r->t;
	while (!r->out.stopped && r->t - t0 < 10.0) {
		test_rig_clear(r);
		actual(r, 0, 50e3);
		actual(r, 1, 50e3);
		tick(r, 0.25);
	}
	assert_true(r->out.stopped);
	assert_true(logged(r, "did not confirm venting"));
	/* At safe_stop_timeout_s exactly, not one tick later. */
	assert_true(r->t - t0 == r->cfg.safe_stop_timeout_s);
	/* A fault after the stop is latched, and nothing more is said. */
	test_rig_clear(r);
	core_on_bus(&r->c, CORE_BUS_OFF, r->t, &r->out);
	assert_true(r->c.faults & PROTO_FAULT_BUS_OFF);
	assert_true(core_setpoint(&r->c, 0) == 0.0 && core_setpoint(&r->c, 1) == 0.0);
	assert_int_equal(r->out.n_frames, 0);
	assert_int_equal(r->out.n_logs, 0);
}

/* A fault raised again while in FAULT with nothing new says nothing more;
 * a new cause is logged and sent (with its EMCY) at once. */
static void test_repeated_fault_is_quiet(void **state)
{
	struct test_rig *r = *state;
	to_air_cushion(r);
	test_rig_clear(r);
	core_on_bus(&r->c, CORE_BUS_OFF, r->t, &r->out);
	assert_int_equal(r->out.n_logs, 1);
	test_rig_clear(r);
	core_on_bus(&r->c, CORE_BUS_OFF, r->t, &r->out);
	assert_int_equal(r->out.n_logs, 0);
	assert_int_equal(r->out.n_frames, 0);
	test_rig_clear(r);
	core_on_bus(&r->c, CORE_BUS_DOWN, r->t, &r->out);
	assert_true(logged(r, "faults: bus_off,can_error"));
	struct proto_event ev;
	assert_true(find(r, PROTO_F_DAEMON_EMCY, 0, &ev));
	assert_int_equal(ev.u.emcy.data, PROTO_FAULT_BUS_OFF | PROTO_FAULT_CAN_ERROR);
}

/* The measured motion goes into STATUS_MOTION as measured (millimetres
 * stay millimetres), clamped to what the frame can carry. */
static void test_status_motion_reports_measures(void **state)
{
	struct test_rig *r = *state;
	struct mode_measures ms = { .valid = true,
				    .regime = PROTO_RG_HARMONIC,
				    .f_hz = { 16.25, 700.0 },
				    .a_m = { 2.5e-3, 0.5 } };
	test_rig_clear(r);
	core_on_measures(&r->c, &ms, r->t, &r->out);
	r->t += 0.2;
	alive(r);
	tick(r, 0.001);
	struct proto_event ev;
	assert_true(find(r, PROTO_F_STATUS_MOTION, 0, &ev));
	assert_true(fabs(ev.u.status_motion.f1_hz - 16.25) < 0.01);
	assert_true(fabs(ev.u.status_motion.a1_m - 2.5e-3) < 1e-5);
	assert_true(ev.u.status_motion.f2_hz > 654.0 && ev.u.status_motion.f2_hz <= 655.0);
	/* 0.5 m: more than the frame holds (65535 x 0.2 um), saturated */
	assert_true(ev.u.status_motion.a2_m > 0.0131 && ev.u.status_motion.a2_m < 0.01311);
}

static void test_status_line_and_names(void **state)
{
	struct test_rig *r = *state;
	char line[400];
	to_air_cushion(r);
	core_status_line(&r->c, line, sizeof(line));
	assert_non_null(strstr(line, "p1set=10.0kPa p2set=10.0kPa"));
	assert_non_null(strstr(line, "pk1=n/a"));
	core_on_bus(&r->c, CORE_BUS_OFF, r->t, &r->out);
	core_status_line(&r->c, line, sizeof(line));
	assert_non_null(strstr(line, "mode=FAULT"));
	assert_non_null(strstr(line, "fault=bus_off"));
	assert_non_null(strstr(line, "p1set=0.0kPa"));
	assert_string_equal(proto_mode_name(PROTO_MODE_STOPPING), "STOPPING");
	assert_string_equal(proto_mode_name(8), "?");
	assert_true(core_healthy(&r->c)); /* FAULT is a state, not a dead loop */
}

/* An error frame of the controller (what vibrod's socket receives with
 * CAN_ERR_MASK) as the bus events it stands for: error passive and a
 * controller overflow only warn; bus-off faults and vents and is the only
 * one the shell is told to restart; a restart leaves FAULT in place. */
static bool error_frame(struct test_rig *r, canid_t id, uint8_t ctrl)
{
	struct canfd_frame f;
	memset(&f, 0, sizeof(f));
	f.can_id = CAN_ERR_FLAG | id;
	f.len = CAN_ERR_DLC;
	f.data[1] = ctrl;
	test_rig_clear(r);
	return core_on_error_frame(&r->c, &f, r->t, &r->out);
}

static void test_error_frames_as_bus_events(void **state)
{
	struct test_rig *r = *state;
	to_air_cushion(r);
	assert_false(error_frame(r, CAN_ERR_CRTL, 0));
	assert_int_equal(r->out.n_logs, 0);
	assert_false(error_frame(r, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE));
	assert_true(logged(r, "error passive"));
	assert_false(error_frame(r, CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW));
	assert_true(logged(r, "receive queue overflowed"));
	assert_int_equal(r->c.faults, 0);
	assert_true(core_setpoint(&r->c, 0) > 0.0);
	assert_true(error_frame(r, CAN_ERR_BUSOFF, 0));
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
	assert_int_equal(r->c.faults, PROTO_FAULT_BUS_OFF);
	assert_vented_out(r);
	assert_false(error_frame(r, CAN_ERR_RESTARTED, 0));
	assert_int_equal(core_mode(&r->c), PROTO_MODE_FAULT);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_interface_down_faults_and_vents, setup),
		cmocka_unit_test_setup(test_bus_off_faults_passive_and_overflow_only_warn, setup),
		cmocka_unit_test_setup(test_error_frames_as_bus_events, setup),
		cmocka_unit_test_setup(test_emcy_faults_and_error_reset_does_not, setup),
		cmocka_unit_test_setup(test_safe_stop_waits_for_both_vented, setup),
		cmocka_unit_test_setup(test_safe_stop_times_out, setup),
		cmocka_unit_test_setup(test_status_line_and_names, setup),
		cmocka_unit_test_setup(test_repeated_fault_is_quiet, setup),
		cmocka_unit_test_setup(test_status_motion_reports_measures, setup),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
