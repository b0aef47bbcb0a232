/* test_plant_nodes.c — the simulated rig's CAN nodes (plant/nodes.c):
 * CANopen boot and NMT, regulator dynamics and venting, ADC sampling, faults. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <string.h>

#include <cmocka.h>

#include "plant/nodes.h"
#include "model/integrate.h"
#include "plant/record.h"

/* Everything the plant sent, decoded, counted by frame. */
struct sink {
	struct proto_config pc;
	unsigned count[PROTO_F_COUNT];
	unsigned bad;
	struct proto_event last[PROTO_F_COUNT];
	double t_last[PROTO_F_COUNT];
	unsigned adc_samples[4];
};

static void collect(void *ctx, double t, const struct canfd_frame *f, bool fd)
{
	struct sink *s = ctx;
	struct proto_event ev;
	if (proto_decode(&s->pc, f, fd, &ev) < 0) {
		s->bad++;
		return;
	}
	s->count[ev.frame]++;
	s->last[ev.frame] = ev;
	s->t_last[ev.frame] = t;
	if (ev.kind == PROTO_K_ADC)
		for (unsigned i = 0; i < ev.u.adc.n; i++)
			s->adc_samples[ev.u.adc.chan[i]]++;
}

struct fixture {
	struct plant_cfg cfg;
	struct plant pl;
	struct sink sink;
};

static int setup(void **state)
{
	static struct fixture fx;
	memset(&fx, 0, sizeof(fx));
	plant_cfg_default(&fx.cfg);
	fx.sink.pc = fx.cfg.proto;
	plant_init(&fx.pl, &fx.cfg);
	*state = &fx;
	return 0;
}

static void rx(struct fixture *fx, enum proto_frame f, const void *msg)
{
	struct canfd_frame fr;
	assert_true(proto_encode(&fx->cfg.proto, f, msg, &fr) >= 0);
	assert_true(plant_rx(&fx->pl, &fr, false) >= 0);
}

static void master_hb(struct fixture *fx)
{
	struct proto_heartbeat hb = { .state = PROTO_HB_OPERATIONAL };
	rx(fx, PROTO_F_DAEMON_HB, &hb);
}

static void start_all(struct fixture *fx)
{
	struct proto_nmt m = { .cs = PROTO_NMT_START, .node = 0 };
	rx(fx, PROTO_F_NMT, &m);
}

static void setpoints(struct fixture *fx, double p1, double p2)
{
	struct proto_reg_setpoint sp = { .control = PROTO_CW_ENABLE, .setpoint_pa = p1 };
	rx(fx, PROTO_F_REG1_SETPOINT, &sp);
	sp.setpoint_pa = p2;
	rx(fx, PROTO_F_REG2_SETPOINT, &sp);
}

/* Runs the plant for dt seconds with the master's heartbeat every 100 ms. */
static void run_with_master(struct fixture *fx, double dt)
{
	double end = fx->pl.t + dt;
	while (fx->pl.t < end - 1e-9) {
		master_hb(fx);
		assert_int_equal(plant_advance(&fx->pl, fx->pl.t + 0.1, collect, &fx->sink), 0);
	}
}

static void test_boot_then_preop_until_nmt_start(void **state)
{
	struct fixture *fx = *state;
	assert_int_equal(plant_advance(&fx->pl, 0.5, collect, &fx->sink), 0);
	assert_int_equal(fx->sink.bad, 0);
	/* boot-up at 0, then a heartbeat every 100 ms: 1 + 5 per node */
	assert_int_equal(fx->sink.count[PROTO_F_REG1_HB], 6);
	assert_int_equal(fx->sink.count[PROTO_F_ADC_HB], 6);
	assert_int_equal(fx->sink.last[PROTO_F_REG2_HB].u.hb.state, PROTO_HB_PREOP);
	assert_int_equal(fx->sink.count[PROTO_F_ADC_SAMPLES], 0); /* no PDOs in pre-op */
	assert_int_equal(fx->sink.count[PROTO_F_REG1_ACTUAL], 0);
	start_all(fx);
	assert_int_equal(plant_advance(&fx->pl, 1.5, collect, &fx->sink), 0);
	assert_int_equal(fx->sink.last[PROTO_F_REG2_HB].u.hb.state, PROTO_HB_OPERATIONAL);
	/* 1 s of 2 kHz on two channels, 3 samples a frame */
	assert_in_range(fx->sink.adc_samples[0], 1999, 2001);
	assert_in_range(fx->sink.adc_samples[1], 1999, 2001);
	assert_in_range(fx->sink.count[PROTO_F_REG1_ACTUAL], 99, 101); /* 10 ms */
}

static void test_regulator_needs_master_and_enable(void **state)
{
	struct fixture *fx = *state;
	start_all(fx);
	setpoints(fx, 60e3, 100e3);
	/* No master heartbeat ever seen: the regulators stay vented. */
	assert_int_equal(plant_advance(&fx->pl, 0.5, collect, &fx->sink), 0);
	assert_true(fx->pl.reg[0].out_pa == 0.0);
	assert_true(fx->sink.last[PROTO_F_REG1_ACTUAL].u.actual.status & PROTO_SW_VENTED);
	run_with_master(fx, 1.0);
	struct proto_reg_actual *a = &fx->sink.last[PROTO_F_REG1_ACTUAL].u.actual;
	assert_true(a->actual_pa > 59e3 && a->actual_pa < 61e3); /* 20 time constants */
	assert_true(a->status & PROTO_SW_IN_TOL);
	assert_false(a->status & PROTO_SW_VENTED);
	a = &fx->sink.last[PROTO_F_REG2_ACTUAL].u.actual;
	assert_true(a->actual_pa > 99e3 && a->actual_pa < 101e3);
	double u[MODEL_NU];
	plant_supply(&fx->pl, u);
	assert_true(u[1] > MODEL_PA + 99e3 && u[1] < MODEL_PA + 101e3);
}

static void test_vents_when_master_heartbeat_stops(void **state)
{
	struct fixture *fx = *state;
	start_all(fx);
	setpoints(fx, 60e3, 60e3);
	run_with_master(fx, 1.0);
	assert_true(fx->pl.reg[0].out_pa > 59e3);
	unsigned emcy = fx->sink.count[PROTO_F_REG1_EMCY];
	/* The master falls silent: after its 1 s timeout both vent. */
	assert_int_equal(plant_advance(&fx->pl, fx->pl.t + 0.9, collect, &fx->sink), 0);
	assert_true(fx->pl.reg[0].out_pa > 59e3);
	assert_int_equal(plant_advance(&fx->pl, fx->pl.t + 1.0, collect, &fx->sink), 0);
	assert_true(fx->pl.reg[0].out_pa < 1e3);
	assert_true(fx->pl.reg[1].out_pa < 1e3);
	assert_int_equal(fx->sink.count[PROTO_F_REG1_EMCY], emcy + 1);
	assert_int_equal(fx->sink.last[PROTO_F_REG1_EMCY].u.emcy.code, PROTO_EMCY_HEARTBEAT);
}

/* The master comes back after its timeout: by default the regulators
 * resume their last set point (what made vibrod's restart pulse the rig,
 * issue 12, 3); with resume_on_master false they stay vented until the
 * master sends a set point again. */
static void master_back(struct fixture *fx, bool resume)
{
	fx->cfg.resume_on_master = resume;
	plant_init(&fx->pl, &fx->cfg);
	start_all(fx);
	setpoints(fx, 250e3, 250e3);
	run_with_master(fx, 1.0);
	assert_true(fx->pl.reg[0].out_pa > 240e3);
	assert_int_equal(plant_advance(&fx->pl, fx->pl.t + 2.0, collect, &fx->sink), 0);
	assert_true(fx->pl.reg[0].out_pa < 1e3); /* master lost: vented */
	run_with_master(fx, 0.5);		 /* its heartbeat alone returns */
}

static void test_master_back_resumes_or_stays_vented(void **state)
{
	struct fixture *fx = *state;
	master_back(fx, true);
	assert_true(fx->pl.reg[0].out_pa > 240e3);
	assert_true(fx->pl.reg[1].out_pa > 240e3);
	master_back(fx, false);
	assert_true(fx->pl.reg[0].out_pa < 1e3);
	assert_true(fx->pl.reg[1].out_pa < 1e3);
	assert_true(fx->sink.last[PROTO_F_REG1_ACTUAL].u.actual.status & PROTO_SW_VENTED);
	setpoints(fx, 50e3, 50e3); /* a fresh set point is obeyed */
	run_with_master(fx, 0.5);
	assert_true(fx->pl.reg[0].out_pa > 49e3 && fx->pl.reg[0].out_pa < 51e3);
}

static void test_fault_switches(void **state)
{
	struct fixture *fx = *state;
	const char *why;
	start_all(fx);
	setpoints(fx, 60e3, 60e3);
	assert_int_equal(plant_fault(&fx->pl, "silent adc", &why), 0);
	assert_int_equal(plant_fault(&fx->pl, "stuck reg2", &why), 0);
	assert_int_not_equal(plant_fault(&fx->pl, "silent reg9", &why), 0);
	assert_non_null(why);
	assert_int_not_equal(plant_fault(&fx->pl, "corrupt 2", &why), 0);
	run_with_master(fx, 0.5);
	assert_int_equal(fx->sink.count[PROTO_F_ADC_HB], 0);
	assert_int_equal(fx->sink.count[PROTO_F_ADC_SAMPLES], 0);
	assert_true(fx->pl.reg[1].out_pa == 0.0); /* stuck where it was */
	assert_true(fx->pl.reg[0].out_pa > 50e3);
	assert_int_equal(plant_fault(&fx->pl, "clear", &why), 0);
	assert_int_equal(plant_fault(&fx->pl, "corrupt 1", &why), 0);
	run_with_master(fx, 0.2);
	assert_true(fx->sink.bad > 0);
	assert_true(fx->pl.corrupted > 0);
	/* Dropped frames never reach the bus: the ADC's counter shows the gaps. */
	assert_int_not_equal(plant_fault(&fx->pl, "drop 1.5", &why), 0);
	assert_int_equal(plant_fault(&fx->pl, "clear", &why), 0);
	assert_int_equal(plant_fault(&fx->pl, "drop 0.2", &why), 0);
	unsigned long sent = fx->pl.sent, adc = fx->sink.count[PROTO_F_ADC_SAMPLES];
	unsigned bad = fx->sink.bad;
	run_with_master(fx, 0.5);
	unsigned long got = fx->sink.count[PROTO_F_ADC_SAMPLES] - adc;
	double rate = (double)fx->pl.dropped / (double)(fx->pl.dropped + fx->pl.sent - sent);
	assert_true(rate > 0.1 && rate < 0.3);
	assert_true(got > 0 && fx->pl.dropped > 0);
	assert_int_equal(fx->sink.bad, bad); /* lost, not malformed */
}

/* The fault suite's switches: a sluggish regulator, one jammed at a
 * pressure, a saturating accelerometer channel. */
static void test_fault_suite_switches(void **state)
{
	struct fixture *fx = *state;
	const char *why;
	start_all(fx);
	assert_int_not_equal(plant_fault(&fx->pl, "late reg1 0.5", &why), 0);
	assert_int_not_equal(plant_fault(&fx->pl, "late adc 4", &why), 0);
	assert_int_not_equal(plant_fault(&fx->pl, "stuck reg1 9e9", &why), 0);
	assert_int_not_equal(plant_fault(&fx->pl, "clip adc3 1", &why), 0);
	assert_int_equal(plant_fault(&fx->pl, "late reg1 4", &why), 0);
	setpoints(fx, 60e3, 60e3);
	/* 3 time constants of the healthy one, 0.75 of the late one. */
	run_with_master(fx, 0.15);
	assert_true(fx->pl.reg[1].out_pa > 56e3);
	assert_true(fx->pl.reg[0].out_pa > 25e3 && fx->pl.reg[0].out_pa < 40e3);
	assert_int_equal(plant_fault(&fx->pl, "stuck reg2 200000", &why), 0);
	assert_int_equal(plant_fault(&fx->pl, "clip adc1 0.1", &why), 0);
	setpoints(fx, 60e3, 0);
	run_with_master(fx, 0.3);
	assert_true(fx->pl.reg[1].out_pa == 200e3);
	const struct proto_adc *a = &fx->sink.last[PROTO_F_ADC_SAMPLES].u.adc;
	assert_true(a->n > 0);
	for (unsigned i = 0; i < a->n; i++)
		if (a->chan[i] == 0)
			assert_true(fabs(a->accel[i]) <= 0.1 + 0.02);
	assert_int_equal(plant_fault(&fx->pl, "clear", &why), 0);
	run_with_master(fx, 0.3);
	assert_true(fx->pl.reg[1].out_pa < 1e3); /* unstuck: follows its 0 again */
}

static void test_autovibration_shows_in_accelerometer(void **state)
{
	struct fixture *fx = *state;
	/* The default rig (Table 1 row 1) self-oscillates at its supplies. */
	start_all(fx);
	setpoints(fx, 60e3, 100e3);
	run_with_master(fx, 2.0);
	double amax = 0;
	for (int i = 0; i < 2000; i++) {
		master_hb(fx);
		plant_advance(&fx->pl, fx->pl.t + 0.0005, collect, &fx->sink);
		double a = fx->sink.last[PROTO_F_ADC_SAMPLES].u.adc.accel[0];
		amax = a > amax ? a : amax;
	}
	assert_true(amax > 10.0); /* m/s^2: far above the 0.5 m/s^2 noise */
}

static void const_supply(void *ctx, double t, double *p1, double *p2)
{
	(void)ctx;
	*p1 = 1.6;
	*p2 = t < 0.25 ? 1.0 : 2.0; /* supply 2 opens at 0.25 s */
}

static void test_record_run_writes_replayable_log(void **state)
{
	struct fixture *fx = *state;
	struct plant_record r = { .cfg = fx->cfg, .duration = 0.5, .t0_unix = 1735689600.0 };
	struct plant pl;
	char line[400];
	r.candump = tmpfile();
	r.trace = tmpfile();
	assert_non_null(r.candump);
	assert_int_equal(plant_record_run(&r, const_supply, NULL, &pl), 0);
	rewind(r.candump);
	unsigned n = 0, rows = 0;
	double last_t = 0, p2_at_end = -1;
	while (fgets(line, sizeof(line), r.candump)) {
		struct proto_candump rec;
		const char *why;
		line[strcspn(line, "\n")] = '\0';
		assert_int_equal(proto_candump_parse(line, &rec, &why), PROTO_OK);
		collect(&fx->sink, 0, &rec.frame, rec.fd);
		double t = (double)rec.sec + rec.usec * 1e-6;
		assert_true(t >= last_t); /* time never runs backwards */
		last_t = t;
		if (fx->sink.last[PROTO_F_REG2_ACTUAL].frame == PROTO_F_REG2_ACTUAL)
			p2_at_end = fx->sink.last[PROTO_F_REG2_ACTUAL].u.actual.actual_pa;
		n++;
	}
	assert_true(n > 600);
	assert_int_equal(fx->sink.bad, 0);
	assert_in_range(fx->sink.adc_samples[0], 995, 1001); /* 0.5 s at 2 kHz */
	assert_true(last_t - 1735689600.0 < 0.51);
	assert_true(p2_at_end > 99.9e3 && p2_at_end < 100.1e3);
	rewind(r.trace);
	while (fgets(line, sizeof(line), r.trace))
		rows++;
	assert_int_equal(rows, 1 + (unsigned)lround(0.5 / INTEG_RT_STEP));
	fclose(r.candump);
	fclose(r.trace);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_boot_then_preop_until_nmt_start, setup),
		cmocka_unit_test_setup(test_regulator_needs_master_and_enable, setup),
		cmocka_unit_test_setup(test_vents_when_master_heartbeat_stops, setup),
		cmocka_unit_test_setup(test_master_back_resumes_or_stays_vented, setup),
		cmocka_unit_test_setup(test_fault_switches, setup),
		cmocka_unit_test_setup(test_fault_suite_switches, setup),
		cmocka_unit_test_setup(test_autovibration_shows_in_accelerometer, setup),
		cmocka_unit_test_setup(test_record_run_writes_replayable_log, setup),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
