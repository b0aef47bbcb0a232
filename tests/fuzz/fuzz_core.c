/* fuzz_core.c — the control core fed a sequence of frames, ticks, bus
 * events and a stop request, all chosen by the input, with an invariant
 * checker after every call:
 *   - every frame the core asks to send decodes (we never send garbage) and
 *     no frame is dropped inside the core (core_out.dropped_frames: the
 *     regression input of issue 12 item 4, three heartbeat timeouts in one
 *     tick, is in tests/fuzz/regress/core);
 *   - every set point is finite, >= 0 and within the regulator's limit;
 *   - in FAULT, STOPPING and IDLE (IDLE is reached after the ramp down and
 *     the vent check) every set point sent is 0 with the vent bit, and the
 *     call that enters FAULT sends 0/vent to both regulators at once;
 *   - the core's own set points, goals and estimates are never NaN.
 * The core runs with its default configuration and a 450 kPa limit per
 * regulator, so the mode supplies are reachable and overrides above the
 * limit are not.
 *
 * Input: a list of operations, one byte each plus its arguments (see
 * step()); time advances with every operation. */
#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "config/config.h"
#include "daemon/core/core.h"
#include "tests/fuzz/fuzz.h"

#define LIMIT_PA 450e3
#define MAX_OPS	 4000

struct run {
	struct core c;
	struct core_cfg cfg;
	double t;
	uint8_t adc_seq;
};

static bool vented(const struct proto_reg_setpoint *sp)
{
	return sp->setpoint_pa == 0.0 && (sp->control & PROTO_CW_VENT);
}

static bool safe_state(uint8_t st)
{
	return st == MODE_S_FAULT || st == MODE_S_STOPPING;
}

static void check_out(const struct run *r, const struct core_out *out, uint8_t st0)
{
	const struct core *c = &r->c;
	uint8_t st1 = c->mm.st;
	bool last_vented[2] = { false, false }, any_sp[2] = { false, false };
	FUZZ_CHECK(out->dropped_frames == 0, "%u frames dropped inside the core (t=%.3f)",
		   out->dropped_frames, r->t);
	FUZZ_CHECK(out->n_frames <= CORE_MAX_FRAMES && out->n_logs <= CORE_MAX_LOGS,
		   "output counts %u frames, %u logs", out->n_frames, out->n_logs);
	for (unsigned i = 0; i < out->n_logs; i++)
		FUZZ_CHECK(memchr(out->log[i].text, '\0', CORE_LOG_LEN) != NULL,
			   "log line %u not terminated", i);
	for (unsigned i = 0; i < out->n_frames; i++) {
		struct proto_event ev;
		int rc = proto_decode(&c->cfg.proto, &out->frame[i], out->fd[i], &ev);
		FUZZ_CHECK(rc == PROTO_OK, "frame %u (id 0x%03X) we send does not decode: %s", i,
			   out->frame[i].can_id, proto_strerror(rc));
		if (ev.kind == PROTO_K_STATUS_PRESSURE) {
			const struct proto_status_pressure *p = &ev.u.status_pressure;
			FUZZ_CHECK(p->p1_set_pa >= 0 && p->p1_set_pa <= LIMIT_PA &&
				       p->p2_set_pa >= 0 && p->p2_set_pa <= LIMIT_PA,
				   "status reports set points %.0f / %.0f Pa", p->p1_set_pa,
				   p->p2_set_pa);
		}
		if (ev.kind != PROTO_K_REG_SETPOINT)
			continue;
		int k = ev.frame == PROTO_F_REG2_SETPOINT;
		const struct proto_reg_setpoint *sp = &ev.u.setpoint;
		FUZZ_CHECK(isfinite(sp->setpoint_pa) && sp->setpoint_pa >= 0.0 &&
			       sp->setpoint_pa <= LIMIT_PA,
			   "set point %d = %.1f Pa outside 0..%.0f", k + 1, sp->setpoint_pa,
			   LIMIT_PA);
		if ((safe_state(st0) && safe_state(st1)) ||
		    (st0 == MODE_S_IDLE && st1 == MODE_S_IDLE))
			FUZZ_CHECK(vented(sp), "%s -> %s: set point %d = %.1f Pa, control 0x%04X",
				   mode_state_name(st0), mode_state_name(st1), k + 1,
				   sp->setpoint_pa, sp->control);
		any_sp[k] = true;
		last_vented[k] = vented(sp);
	}
	if (st1 == MODE_S_FAULT && st0 != MODE_S_FAULT)
		for (int k = 0; k < 2; k++)
			FUZZ_CHECK(any_sp[k] && last_vented[k],
				   "%s -> FAULT without 0/vent to regulator %d in the same call",
				   mode_state_name(st0), k + 1);
	for (int k = 0; k < 2; k++) {
		FUZZ_CHECK(isfinite(core_setpoint(c, k)) && isfinite(c->mm.sp_pa[k]) &&
			       isfinite(c->mm.goal_pa[k]) && isfinite(c->mm.offset_pa),
			   "NaN or infinity in the core's set points");
		FUZZ_CHECK(core_setpoint(c, k) >= 0.0 && core_setpoint(c, k) <= LIMIT_PA,
			   "core set point %d = %.1f Pa", k + 1, core_setpoint(c, k));
		if (safe_state(st1))
			FUZZ_CHECK(core_setpoint(c, k) == 0.0, "in %s the set point %d is %.1f Pa",
				   mode_state_name(st1), k + 1, core_setpoint(c, k));
		if (c->meas_seen && c->meas.pk_valid)
			FUZZ_CHECK(!isnan(c->meas.pk_pa[k]), "estimated P_k%d is NaN", k + 1);
	}
}

static void frame_in(struct run *r, const struct canfd_frame *f, bool fd)
{
	struct core_out out = { 0 };
	uint8_t st0 = r->c.mm.st;
	core_on_frame(&r->c, f, fd, r->t, &out);
	check_out(r, &out, st0);
}

static void encode_in(struct run *r, enum proto_frame fr, const void *msg)
{
	struct canfd_frame f;
	if (proto_encode(&r->cfg.proto, fr, msg, &f) >= 0)
		frame_in(r, &f, proto_frames[fr].layout->fd);
}

static void heartbeat(struct run *r, int node, uint8_t how)
{
	static const uint8_t states[4] = { PROTO_HB_OPERATIONAL, PROTO_HB_BOOTUP, PROTO_HB_PREOP,
					   PROTO_HB_STOPPED };
	struct proto_heartbeat hb = { .state =
					  how < 0xF0 ? PROTO_HB_OPERATIONAL : states[how & 3] };
	encode_in(r, (enum proto_frame)(PROTO_F_REG1_HB + node), &hb);
}

static void mode_cmd(struct run *r, struct fuzz_in *in)
{
	struct proto_mode_cmd m = { 0 };
	m.seq = fuzz_u8(in);
	uint8_t a = fuzz_u8(in), b = fuzz_u8(in);
	m.cmd = (uint8_t)(1 + a % 3);
	m.mode = (uint8_t)((a >> 2) % 6);
	m.law = (uint8_t)((a >> 5) % 3);
	m.p1_valid = b & 1;
	m.p2_valid = (b & 2) != 0;
	m.p1_pa = fuzz_u16(in) * 10.0;
	m.p2_pa = fuzz_u16(in) * 10.0;
	encode_in(r, PROTO_F_MODE_CMD, &m);
}

static void target_cmd(struct run *r, struct fuzz_in *in)
{
	struct proto_target_cmd m = { 0 };
	m.seq = fuzz_u8(in);
	uint8_t a = fuzz_u8(in);
	m.freq_valid = a & 1;
	m.amp_valid = (a & 2) != 0;
	m.chamber = (uint8_t)((a >> 2) % 3);
	m.freq_hz = fuzz_u8(in) * 0.25;
	m.amp_m = fuzz_u8(in) * 1e-4;
	encode_in(r, PROTO_F_TARGET_CMD, &m);
}

static void adc(struct run *r, struct fuzz_in *in)
{
	struct proto_adc a = { 0 };
	a.seq = r->adc_seq++;
	uint8_t skip = fuzz_u8(in);
	if (skip >= 0xF8)
		a.seq = (uint8_t)(a.seq + (skip & 7)); /* lost frames */
	for (int i = 0; i < PROTO_ADC_CLASSIC_N; i++) {
		a.chan[i] = (uint8_t)((a.seq * PROTO_ADC_CLASSIC_N + i) % 2);
		a.accel[i] = (int8_t)fuzz_u8(in) * 2.0;
	}
	encode_in(r, PROTO_F_ADC_SAMPLES, &a);
}

static void raw(struct run *r, struct fuzz_in *in)
{
	struct canfd_frame f = { 0 };
	uint8_t how = fuzz_u8(in), lb = fuzz_u8(in);
	f.can_id = how < 0xE0 ? proto_cob_id(&r->cfg.proto, (enum proto_frame)(how % PROTO_F_COUNT))
			      : fuzz_u16(in) & CAN_SFF_MASK;
	bool fd = lb & 0x80;
	f.len = (uint8_t)((lb & 0x7F) % (fd ? CANFD_MAX_DLEN + 1 : CAN_MAX_DLEN + 1));
	for (unsigned i = 0; i < f.len; i++)
		f.data[i] = fuzz_u8(in);
	frame_in(r, &f, fd);
}

static void tick(struct run *r, double dt)
{
	r->t += dt;
	struct core_out out = { 0 };
	uint8_t st0 = r->c.mm.st;
	core_on_tick(&r->c, r->t, &out);
	check_out(r, &out, st0);
}

static void step(struct run *r, struct fuzz_in *in)
{
	uint8_t op = fuzz_u8(in);
	r->t += 1e-4;
	switch (op % 12) {
	case 0:
	case 1:
	case 2: /* a few control ticks of 1 ms */
		for (int i = 0; i < 1 + op / 12 % 8; i++)
			tick(r, 1e-3);
		break;
	case 3: /* one late tick: up to 2.55 s not scheduled */
		tick(r, fuzz_u8(in) * 0.01);
		break;
	case 4: /* every node alive: the usual traffic */
		for (int n = 0; n < 3; n++)
			heartbeat(r, n, 0);
		break;
	case 5:
		heartbeat(r, op / 12 % 3, fuzz_u8(in));
		break;
	case 6:
		mode_cmd(r, in);
		break;
	case 7:
		target_cmd(r, in);
		break;
	case 8:
		adc(r, in);
		break;
	case 9:
		raw(r, in);
		break;
	case 10: {
		struct canfd_frame f;
		enum proto_frame fr = (enum proto_frame)(fuzz_u8(in) % PROTO_F_COUNT);
		if (proto_sample_frame(&r->cfg.proto, fr, fuzz_u8(in), &f) == 0)
			frame_in(r, &f, proto_frames[fr].layout->fd);
		break;
	}
	default: {
		struct core_out out = { 0 };
		uint8_t st0 = r->c.mm.st;
		uint8_t e = fuzz_u8(in);
		if (e == 0xFF)
			core_request_stop(&r->c, r->t, &out);
		else
			core_on_bus(&r->c, (enum core_bus_event)(e % 6), r->t, &out);
		check_out(r, &out, st0);
		break;
	}
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct run r;
	memset(&r, 0, sizeof(r));
	struct vibro_config vc;
	config_defaults(&vc);
	r.cfg = vc.core;
	r.cfg.proto.sp_max[0] = r.cfg.proto.sp_max[1] = LIMIT_PA;
	r.t = 1000.0;
	FUZZ_CHECK(core_init(&r.c, &r.cfg, r.t) == 0, "core_init refused the default config");
	struct core_out out = { 0 };
	core_on_bus(&r.c, CORE_BUS_UP, r.t, &out);
	check_out(&r, &out, r.c.mm.st);
	struct fuzz_in in = { data, size };
	for (int i = 0; i < MAX_OPS && in.n > 0; i++)
		step(&r, &in);
	return 0;
}
