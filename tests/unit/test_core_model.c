/* test_core_model.c — the control core closed around the real model of the
 * rig, in-process (no CAN): the core's REGn_SETPOINT frames drive two
 * first-order regulators whose outlets feed the model (model/model.c,
 * RK4 at the real-time step); the regulators' ACTUAL frames and the nodes'
 * heartbeats go back to the core; every 0.5 s the TRUE motion of the last
 * 2 s is classified by observer/waveform.c (as `vibro-plant map` does) and
 * handed to core_on_measures.  So the plant's motion, not the daemon's
 * opinion, confirms each regime.
 *
 * This is the in-process forerunner of the vcan test of issue 6 item 5: it
 * runs the program IDLE -> AIR_CUSHION -> AUTOVIBRATION(harmonic) ->
 * AIR_CUSHION_HIGH -> IDLE on the default rig (the only laws its map shows
 * today), then a regulator heartbeat lost mid-program.  Links all archives. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "tests/unit/support.h"
#include "daemon/core/core.h"
#include "model/integrate.h"
#include "model/model.h"
#include "observer/waveform.h"

#define FS	2000.0 /* record rate, as vibro-plant's */
#define NREC	4000   /* 2 s of record */
#define TICK	1e-3
#define REG_TAU 0.05 /* regulator time constant [s] */

struct world {
	struct core_cfg cfg;
	struct core c;
	struct core_out out;
	double t;
	struct model_params p;
	struct integ_model_ctx ctx;
	double x[MODEL_NX];
	double sp[2], pout[2]; /* regulator set point and outlet, gauge */
	bool vent[2];
	double rec[2][NREC];
	unsigned nrec, head;
	double work[NREC], lin[2][NREC];
	bool reg2_silent;
	uint8_t seen_modes[32];
	unsigned n_seen;
	/* STATUS_MODE on the bus: how often it said (mode, observed regime) */
	unsigned regime_seen[8][8];
	unsigned logs_err;
};

static void feed(struct world *w, enum proto_frame f, const void *msg)
{
	struct canfd_frame fr;
	assert_true(proto_encode(&w->cfg.proto, f, msg, &fr) >= 0);
	core_on_frame(&w->c, &fr, proto_frames[f].layout->fd, w->t, &w->out);
}

/* What the core sent: set points to the regulators; errors counted. */
static void collect(struct world *w)
{
	for (unsigned i = 0; i < w->out.n_frames; i++) {
		struct proto_event ev;
		if (proto_decode(&w->cfg.proto, &w->out.frame[i], w->out.fd[i], &ev) < 0)
			continue;
		if (ev.frame == PROTO_F_REG1_SETPOINT || ev.frame == PROTO_F_REG2_SETPOINT) {
			int k = ev.frame - PROTO_F_REG1_SETPOINT;
			w->sp[k] = ev.u.setpoint.setpoint_pa;
			w->vent[k] = ev.u.setpoint.control & PROTO_CW_VENT;
		}
		if (ev.frame == PROTO_F_STATUS_MODE && ev.u.status_mode.mode < 8 &&
		    ev.u.status_mode.regime < 8)
			w->regime_seen[ev.u.status_mode.mode][ev.u.status_mode.regime]++;
	}
	for (unsigned i = 0; i < w->out.n_logs; i++)
		if (w->out.log[i].level == LOG_ERR) {
			w->logs_err++;
			print_message("core: %s\n", w->out.log[i].text);
		}
	memset(&w->out, 0, sizeof(w->out));
}

static uint8_t regime_of(const struct wave_result *r)
{
	return (uint8_t)(r->law + 1); /* enum proto_regime = enum wave_law + 1 */
}

static void measure(struct world *w)
{
	if (w->nrec < NREC)
		return;
	struct wave_limits lim = wave_limits_default();
	struct wave_result r[2];
	for (int k = 0; k < 2; k++) {
		for (unsigned i = 0; i < NREC; i++)
			w->lin[k][i] = w->rec[k][(w->head + i) % NREC];
		assert_int_equal(wave_analyse(w->lin[k], NREC, FS, &lim, w->work, &r[k]), 0);
	}
	struct mode_measures ms = { .valid = true, .pk_valid = true };
	for (int k = 0; k < 2; k++) {
		ms.regime_el[k] = regime_of(&r[k]);
		ms.f_hz[k] = r[k].f;
		ms.a_m[k] = r[k].a;
		ms.pk_pa[k] = w->x[MODEL_PK1 + k] - MODEL_PA;
	}
	/* The working body's regime: the livelier of the two elements. */
	ms.regime = ms.regime_el[0] > ms.regime_el[1] ? ms.regime_el[0] : ms.regime_el[1];
	core_on_measures(&w->c, &ms, w->t, &w->out);
	collect(w);
}

static void step(struct world *w)
{
	/* Regulators: first order toward the set point, vent to 0. */
	for (int k = 0; k < 2; k++) {
		double goal = w->vent[k] ? 0.0 : w->sp[k];
		w->pout[k] += (goal - w->pout[k]) * (TICK / REG_TAU);
		w->ctx.u[k] = MODEL_PA + w->pout[k];
	}
	for (int i = 0; i < 4; i++) { /* 4 kHz model in a 1 kHz tick, 2 kHz record */
		assert_int_equal(integ_rk4_step(integ_model_rhs, &w->ctx, w->t + i * 2.5e-4, w->x,
						MODEL_NX, 2.5e-4),
				 0);
		if (i % 2 == 1) {
			w->rec[0][w->head] = w->x[MODEL_X1];
			w->rec[1][w->head] = w->x[MODEL_X2];
			w->head = (w->head + 1) % NREC;
			if (w->nrec < NREC)
				w->nrec++;
		}
	}
	w->t += TICK;
	long ms = lround(w->t * 1e3);
	if (ms % 100 == 0) {
		struct proto_heartbeat hb = { .state = PROTO_HB_OPERATIONAL };
		feed(w, PROTO_F_REG1_HB, &hb);
		if (!w->reg2_silent)
			feed(w, PROTO_F_REG2_HB, &hb);
		feed(w, PROTO_F_ADC_HB, &hb);
	}
	if (ms % 10 == 0)
		for (int k = 0; k < 2; k++) {
			if (k == 1 && w->reg2_silent)
				continue;
			struct proto_reg_actual a = { .status = PROTO_SW_READY,
						      .actual_pa = w->pout[k],
						      .setpoint_pa = w->sp[k] };
			feed(w, (enum proto_frame)(PROTO_F_REG1_ACTUAL + k), &a);
		}
	core_on_tick(&w->c, w->t, &w->out);
	collect(w);
	if (ms % 500 == 0)
		measure(w);
	uint8_t now = core_mode(&w->c);
	if (w->c.mm.pstate == PROTO_STATE_CONFIRMED && now <= PROTO_MODE_LAST_COMMANDABLE &&
	    (w->n_seen == 0 || w->seen_modes[w->n_seen - 1] != now) && w->n_seen < 32)
		w->seen_modes[w->n_seen++] = now;
}

static struct world *world_new(void)
{
	static struct world w;
	memset(&w, 0, sizeof(w));
	test_core_cfg(&w.cfg);
	w.cfg.prog.n = 4;
	w.cfg.prog.autostart = true;
	w.cfg.prog.step[0] =
	    (struct prog_step){ .mode = PROTO_MODE_AIR_CUSHION, .until_confirmed = true };
	w.cfg.prog.step[1] = (struct prog_step){ .mode = PROTO_MODE_AUTOVIBRATION,
						 .law = PROTO_LAW_HARMONIC,
						 .duration_s = 3.0 };
	w.cfg.prog.step[2] =
	    (struct prog_step){ .mode = PROTO_MODE_AIR_CUSHION_HIGH, .until_confirmed = true };
	w.cfg.prog.step[3] = (struct prog_step){ .mode = PROTO_MODE_IDLE, .until_confirmed = true };
	/* Self-excitation on today's model builds up over about 5 s from the
	 * air cushion (the amplitude grows tenfold, classified pulsating while
	 * it grows): 3 s per attempt is too short for it, 5 s is enough. */
	w.cfg.mode.confirm_timeout_s = 5.0;
	assert_int_equal(core_init(&w.c, &w.cfg, 0.0), 0);
	w.p = model_params_default();
	w.ctx.p = &w.p;
	model_rest_state(w.x);
	w.vent[0] = w.vent[1] = true;
	return &w;
}

static void test_program_confirmed_by_the_plants_true_motion(void **state)
{
	(void)state;
	struct world *w = world_new();
	for (int i = 0; i < 60000 && (prog_running(&w->c.prog) || w->t < 1.0); i++)
		step(w);
	print_message("program ended at t = %.1f s; modes confirmed:", w->t);
	for (unsigned i = 0; i < w->n_seen; i++)
		print_message(" %s", proto_mode_name(w->seen_modes[i]));
	print_message("\n");
	assert_int_equal(w->logs_err, 0);
	assert_int_equal(w->c.faults, 0);
	assert_int_equal(w->c.prog.run, PROG_DONE);
	const uint8_t want[] = { PROTO_MODE_AIR_CUSHION, PROTO_MODE_AUTOVIBRATION,
				 PROTO_MODE_AIR_CUSHION_HIGH, PROTO_MODE_IDLE };
	assert_int_equal(w->n_seen, sizeof(want));
	assert_memory_equal(w->seen_modes, want, sizeof(want));
	/* STATUS_MODE carries the regime the observer saw: in each held mode
	 * of the program, only that mode's regime (or unknown). */
	static const uint8_t rg_of[] = { [PROTO_MODE_AIR_CUSHION] = PROTO_RG_AIR_CUSHION,
					 [PROTO_MODE_AUTOVIBRATION] = PROTO_RG_HARMONIC,
					 [PROTO_MODE_AIR_CUSHION_HIGH] = PROTO_RG_AIR_CUSHION };
	for (int m = PROTO_MODE_AIR_CUSHION; m <= PROTO_MODE_AIR_CUSHION_HIGH; m++) {
		if (m == PROTO_MODE_PULSATING)
			continue;
		print_message("STATUS_MODE %s: frames per regime", proto_mode_name((uint8_t)m));
		for (int r = 0; r <= PROTO_RG_PULSATING; r++) {
			print_message(" %u", w->regime_seen[m][r]);
			if (r != PROTO_RG_UNKNOWN && r != rg_of[m])
				assert_int_equal(w->regime_seen[m][r], 0);
		}
		print_message("\n");
		assert_true(w->regime_seen[m][rg_of[m]] >= 1);
	}
	assert_true(w->regime_seen[PROTO_MODE_AUTOVIBRATION][PROTO_RG_HARMONIC] > 10);
	assert_true(w->pout[0] < 5e3 && w->pout[1] < 5e3);
}

static void test_heartbeat_lost_mid_program_vents_both(void **state)
{
	(void)state;
	struct world *w = world_new();
	for (int i = 0; i < 60000 && core_mode(&w->c) != PROTO_MODE_AUTOVIBRATION; i++)
		step(w);
	assert_int_equal(core_mode(&w->c), PROTO_MODE_AUTOVIBRATION);
	assert_true(w->pout[1] > 50e3);
	w->reg2_silent = true;
	double t0 = w->t;
	while (core_mode(&w->c) != PROTO_MODE_FAULT && w->t - t0 < 2.0)
		step(w);
	assert_int_equal(core_mode(&w->c), PROTO_MODE_FAULT);
	assert_true(w->t - t0 < 0.62); /* 0.5 s consumer timeout + heartbeat phase */
	assert_true(w->c.faults & PROTO_FAULT_HB_REG2);
	assert_true(w->sp[0] == 0 && w->sp[1] == 0 && w->vent[0] && w->vent[1]);
	assert_false(prog_running(&w->c.prog));
	for (int i = 0; i < 500; i++)
		step(w);
	assert_true(w->pout[0] < 1e3 && w->pout[1] < 1e3);
}

/* A step of the amplitude target in held AUTOVIBRATION: the hold loop moves
 * both supplies and the working body's true amplitude follows within 2 %. */
static void test_amplitude_target_step_held_on_the_model(void **state)
{
	(void)state;
	struct world *w = world_new();
	w->cfg.prog.step[1].duration_s = 1e3; /* stay in autovibration */
	w->c.prog.cfg.step[1].duration_s = 1e3;
	for (int i = 0; i < 60000 && core_mode(&w->c) != PROTO_MODE_AUTOVIBRATION; i++)
		step(w);
	assert_int_equal(core_mode(&w->c), PROTO_MODE_AUTOVIBRATION);
	/* The regime is confirmed while the self-excitation still builds up
	 * (a growing sine is harmonic, not pulsating: wave_envelope_depth);
	 * the amplitude settles about 6 s after the ramp. */
	for (int i = 0; i < 8000; i++)
		step(w);
	double a0 = w->c.meas.a_m[1];
	double target = a0 + 0.3e-3;
	struct proto_target_cmd tc = { .seq = 1, .amp_valid = true, .chamber = 2, .amp_m = target };
	feed(w, PROTO_F_TARGET_CMD, &tc);
	collect(w);
	assert_int_equal(w->c.reply_result, PROTO_REPLY_ACCEPTED);
	for (int i = 0; i < 25000; i++) /* 25 s */
		step(w);
	double a = w->c.meas.a_m[1];
	print_message("amplitude %.3f -> %.3f mm (target %.3f), offset %.1f kPa, P %.1f/%.1f kPa\n",
		      a0 * 1e3, a * 1e3, target * 1e3, w->c.mm.offset_pa / 1e3, w->sp[0] / 1e3,
		      w->sp[1] / 1e3);
	assert_int_equal(core_mode(&w->c), PROTO_MODE_AUTOVIBRATION);
	assert_true(fabs(a - target) < 0.02 * target);
	assert_true(fabs(target_view(&w->c.tgt).err) < 0.02 * target);
	assert_true(w->c.mm.offset_pa > 1e3);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_program_confirmed_by_the_plants_true_motion),
		cmocka_unit_test(test_heartbeat_lost_mid_program_vents_both),
		cmocka_unit_test(test_amplitude_target_step_held_on_the_model),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
