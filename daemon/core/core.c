/* core.c — vibrod's control core (see core.h). */
#include "daemon/core/core.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* Supervised nodes, in the order of struct core_cfg's per-node arrays. */
enum { N_REG1 = 0, N_REG2 = 1, N_ADC = 2, N_NODES = 3 };

static const uint32_t hb_fault[N_NODES] = { PROTO_FAULT_HB_REG1, PROTO_FAULT_HB_REG2,
					    PROTO_FAULT_HB_ADC };
static const uint32_t emcy_fault[N_NODES] = { PROTO_FAULT_EMCY_REG1, PROTO_FAULT_EMCY_REG2,
					      PROTO_FAULT_EMCY_ADC };

void core_cfg_default(struct core_cfg *cfg)
{
	memset(cfg, 0, sizeof(*cfg));
	proto_config_default(&cfg->proto);
	for (int i = 0; i < N_NODES; i++) {
		cfg->consumer_timeout_s[i] = 0.5;
		cfg->required[i] = true;
	}
	cfg->hb_period_s = 0.1;
	cfg->setpoint_period_s = 0.02;
	cfg->status_period_s = 0.1;
	cfg->safe_stop_timeout_s = 2.0;
	cfg->vent_tol_pa = 5.0e3;
	cfg->restart_hold_s = 0.5;
	mode_cfg_default(&cfg->mode);
	est_cfg_default(&cfg->est);
	/* Hold loop: the [hold] defaults of config/config_table.c, where they
	 * are explained (the daemon takes them from there; these serve the
	 * core's unit tests and must agree, test_config checks it). */
	cfg->hold.freq_gain_hz_pa = -7e-6;
	cfg->hold.amp_gain_m_pa = 6e-8;
	cfg->hold.tau_s = 3.0;
	cfg->hold.kp_frac = 0.3;
	cfg->hold.rate_pa_s = 20e3;
	cfg->hold.freq_tol_hz = 0.05;
	cfg->hold.amp_tol_m = 0.1e-3;
	cfg->reg_fresh_s = 0.5;
	cfg->meas_timeout_s = 2.0;
	cfg->adc_loss_max = 0.2;
}

static void logf_(struct core_out *out, enum core_level lv, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void logf_(struct core_out *out, enum core_level lv, const char *fmt, ...)
{
	if (out->n_logs >= CORE_MAX_LOGS)
		return;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(out->log[out->n_logs].text, CORE_LOG_LEN, fmt, ap);
	va_end(ap);
	out->log[out->n_logs++].level = lv;
}

static void emit(struct core *c, struct core_out *out, enum proto_frame f, const void *msg)
{
	if (out->n_frames >= CORE_MAX_FRAMES) {
		out->dropped_frames++;
		return;
	}
	if (proto_encode(&c->cfg.proto, f, msg, &out->frame[out->n_frames]) < 0) {
		logf_(out, CORE_ERR, "internal: cannot encode frame %s (please report)",
		      proto_frames[f].name);
		return;
	}
	out->fd[out->n_frames++] = proto_frames[f].layout->fd;
}

int core_init(struct core *c, const struct core_cfg *cfg, double t)
{
	struct sup_node_cfg nodes[N_NODES];
	memset(c, 0, sizeof(*c));
	c->cfg = *cfg;
	for (int i = 0; i < N_NODES; i++) {
		nodes[i].id = cfg->proto.node[PROTO_NODE_REG1 + i];
		nodes[i].timeout_s = cfg->consumer_timeout_s[i];
		nodes[i].required = cfg->required[i];
	}
	if (sup_init(&c->sup, nodes, N_NODES, cfg->restart_hold_s) != 0)
		return -EINVAL;
	struct mode_cfg mc = cfg->mode;
	mc.sp_max_pa[0] = cfg->proto.sp_max[0];
	mc.sp_max_pa[1] = cfg->proto.sp_max[1];
	mc.vent_tol_pa = cfg->vent_tol_pa;
	if (mode_init(&c->mm, &mc, t) != 0 || prog_init(&c->prog, &cfg->prog) != 0)
		return -EINVAL;
	struct hold_cfg hc = { .rate_per_s = cfg->hold.rate_pa_s, .tol = 1.0, .dt_max = 2.0 };
	if (hold_tune(cfg->hold.freq_gain_hz_pa, cfg->hold.tau_s, cfg->hold.kp_frac, &hc) != 0 ||
	    hold_init(&c->hold, &hc) != 0)
		return -EINVAL;
	if (est_init(&c->est, &cfg->est) != 0)
		return -EINVAL;
	c->phase = CORE_PH_STARTING;
	c->mode = PROTO_MODE_IDLE;
	c->control = PROTO_CW_VENT;
	c->t = t;
	c->next_hb = c->next_sp = c->next_status = t;
	c->bus_up = true;
	return 0;
}

int core_reconfigure(struct core *c, const struct core_cfg *cfg)
{
	static struct mode probe; /* only its cfg is kept: validated by mode_init */
	struct prog prog;
	struct hold hold;
	if ((c->mode != PROTO_MODE_IDLE && c->mode != PROTO_MODE_FAULT) || prog_running(&c->prog))
		return -EBUSY;
	struct mode_cfg mc = cfg->mode;
	mc.sp_max_pa[0] = c->cfg.proto.sp_max[0];
	mc.sp_max_pa[1] = c->cfg.proto.sp_max[1];
	mc.vent_tol_pa = c->cfg.vent_tol_pa;
	struct hold_cfg hc = { .rate_per_s = cfg->hold.rate_pa_s, .tol = 1.0, .dt_max = 2.0 };
	if (mode_init(&probe, &mc, c->t) != 0 || prog_init(&prog, &cfg->prog) != 0 ||
	    hold_tune(cfg->hold.freq_gain_hz_pa, cfg->hold.tau_s, cfg->hold.kp_frac, &hc) != 0 ||
	    hold_init(&hold, &hc) != 0)
		return -EINVAL;
	/* What supervision and the codec were built from stays. */
	struct core_cfg keep = c->cfg;
	c->cfg = *cfg;
	c->cfg.proto = keep.proto;
	memcpy(c->cfg.consumer_timeout_s, keep.consumer_timeout_s, sizeof(keep.consumer_timeout_s));
	memcpy(c->cfg.required, keep.required, sizeof(keep.required));
	c->cfg.restart_hold_s = keep.restart_hold_s;
	c->mm.cfg = probe.cfg;
	c->prog = prog;
	c->hold = hold;
	return 0;
}

/* The mode machine owns the set points and the mode; the core mirrors them
 * for the frames and for the shell. */
static void sync(struct core *c)
{
	c->mode = mode_reported(&c->mm);
	c->sp_pa[0] = c->mm.sp_pa[0];
	c->sp_pa[1] = c->mm.sp_pa[1];
	c->control = mode_control_word(&c->mm);
}

static void send_setpoints(struct core *c, struct core_out *out)
{
	sync(c);
	for (int r = 0; r < 2; r++) {
		struct proto_reg_setpoint sp = { .control = c->control,
						 .setpoint_pa = c->sp_pa[r] };
		emit(c, out, (enum proto_frame)(PROTO_F_REG1_SETPOINT + r), &sp);
	}
	c->next_sp = c->t + c->cfg.setpoint_period_s;
}

static double clamp0(double x, double hi)
{
	return x < 0 ? 0 : x > hi ? hi : x;
}

static void send_status(struct core *c, struct core_out *out)
{
	sync(c);
	const struct mode_measures *ms = &c->meas;
	bool mv = c->meas_seen && ms->valid;
	struct proto_status_mode sm = { .mode = c->mode,
					.target_mode = c->mm.target,
					.law = c->mm.law,
					.state = c->mm.pstate,
					.last_seq = c->last_seq,
					.faults = c->faults,
					.regime = mv ? c->meas.regime : PROTO_RG_UNKNOWN };
	struct proto_status_pressure sp = { .p1_set_pa = c->sp_pa[0], .p2_set_pa = c->sp_pa[1] };
	struct proto_status_motion sm2 = { 0 };
	struct proto_status_track st = { .reply_seq = c->reply_seq,
					 .reply_result = c->reply_result,
					 .reject_count = c->reject_count };
	double pk[2];
	if (est_pk(&c->est, c->t, pk)) {
		/* The estimate of this very moment, not of the last measures. */
		sp.pk1_pa = pk[0];
		sp.pk2_pa = pk[1];
	} else if (c->meas_seen && ms->pk_valid) {
		sp.pk1_pa = ms->pk_pa[0];
		sp.pk2_pa = ms->pk_pa[1];
	}
	if (mv) {
		sm2.f1_hz = clamp0(ms->f_hz[0], 655.0);
		sm2.f2_hz = clamp0(ms->f_hz[1], 655.0);
		sm2.a1_m = clamp0(ms->a_m[0], 0.03);
		sm2.a2_m = clamp0(ms->a_m[1], 0.03);
	}
	if (c->tgt_kind != CORE_TGT_NONE) {
		st.track_flags = c->tgt_kind == CORE_TGT_FREQ ? PROTO_TRACK_FREQ : PROTO_TRACK_AMP;
		if (c->hold.have_t) {
			if (c->tgt_kind == CORE_TGT_FREQ)
				st.freq_err_hz = c->hold.err;
			else
				st.amp_err_m = c->hold.err;
			if (c->hold.saturated)
				st.track_flags |= PROTO_TRACK_SATURATED;
			if (c->hold.settled)
				st.track_flags |= PROTO_TRACK_SETTLED;
		}
	}
	emit(c, out, PROTO_F_STATUS_MODE, &sm);
	emit(c, out, PROTO_F_STATUS_PRESSURE, &sp);
	emit(c, out, PROTO_F_STATUS_MOTION, &sm2);
	struct proto_status_clock sc;
	est_clock_status(&c->est, &sc);
	emit(c, out, PROTO_F_STATUS_CLOCK, &sc);
	emit(c, out, PROTO_F_STATUS_TRACK, &st); /* last: it closes a status burst */
	c->next_status = c->t + c->cfg.status_period_s;
}

static void send_heartbeat(struct core *c, struct core_out *out)
{
	struct proto_heartbeat hb = { .state = c->phase == CORE_PH_STARTING
						   ? PROTO_HB_PREOP
						   : PROTO_HB_OPERATIONAL };
	emit(c, out, PROTO_F_DAEMON_HB, &hb);
	c->next_hb = c->t + c->cfg.hb_period_s;
}

static void fault_names(uint32_t bits, char *buf, size_t len)
{
	size_t used = 0;
	buf[0] = '\0';
	for (unsigned b = 0; b < 32 && used < len; b++) {
		const char *n = (bits & (1u << b)) ? proto_fault_name(b) : NULL;
		if (n)
			used +=
			    (size_t)snprintf(buf + used, len - used, "%s%s", used ? "," : "", n);
	}
	if (!buf[0])
		snprintf(buf, len, "none");
}

static void release_target(struct core *c)
{
	c->tgt_kind = CORE_TGT_NONE;
	c->tgt_value = 0.0;
	hold_reset(&c->hold);
}

static void prog_log(struct core_out *out, const struct prog_action *a)
{
	if (a->ended && a->why[0])
		logf_(out, CORE_NOTICE, "%s", a->why);
}

/* Any fault: both supplies to 0 and vent, within this very call, and tell
 * the bus why (status frames and an EMCY with the fault bits).  The ONLY way
 * into FAULT: node, bus, tracking, over-pressure, observer and confirmation
 * faults all come here and enter it through the mode table's FAULT row. */
static void enter_fault(struct core *c, uint32_t bits, struct core_out *out, const char *why)
{
	uint32_t fresh = bits & ~c->faults;
	c->faults |= bits;
	if (c->phase == CORE_PH_STOPPING || c->phase == CORE_PH_STOPPED)
		return;
	bool was_fault = c->mm.st == MODE_S_FAULT;
	struct mode_result r = { 0 };
	mode_event(&c->mm, MODE_EV_FAULT, NULL, false, c->t, &r);
	release_target(c);
	struct prog_action pa = { 0 };
	prog_stop(&c->prog, "FAULT", &pa);
	sync(c);
	if (fresh == 0 && was_fault)
		return;
	char names[160];
	fault_names(c->faults, names, sizeof(names));
	logf_(out, CORE_ERR, "FAULT: %s (faults: %s); both regulators commanded to 0", why, names);
	prog_log(out, &pa);
	send_setpoints(c, out);
	send_status(c, out);
	struct proto_emcy e = { .code = PROTO_EMCY_DAEMON_FAULT, .reg = 0x01, .data = c->faults };
	emit(c, out, PROTO_F_DAEMON_EMCY, &e);
	out->status_changed = true;
}

/* What a mode machine call decided: faults through enter_fault, notices
 * to the log, state changes to the bus at once. */
static void take(struct core *c, const struct mode_result *r, struct core_out *out)
{
	if (r->fault) {
		enter_fault(c, r->fault, out, r->why);
		return;
	}
	if (r->changed && r->why[0])
		logf_(out, CORE_NOTICE, "mode: %s", r->why);
	if (r->changed || (r->sp_changed && c->mm.st != MODE_S_RAMPING))
		send_setpoints(c, out);
	if (r->changed) {
		send_status(c, out);
		out->status_changed = true;
	}
	sync(c);
}

static int sup_index(enum proto_node n)
{
	return n >= PROTO_NODE_REG1 && n <= PROTO_NODE_ADC ? (int)(n - PROTO_NODE_REG1) : -1;
}

/* Outside IDLE the observer must see the rig: when too many ADC samples
 * are lost it runs on its model alone, and the mode machine would judge
 * regimes on a guess. */
static void check_adc_loss(struct core *c, struct core_out *out)
{
	uint8_t st = c->mm.st;
	if (!(c->est.loss > c->cfg.adc_loss_max) || st == MODE_S_IDLE || st == MODE_S_FAULT ||
	    st == MODE_S_STOPPING)
		return;
	char why[200];
	snprintf(
	    why, sizeof(why),
	    "ADC samples lost: %.0f %% over the last %.1f s (%lu gaps in the frame counter of "
	    "0x%03X so far); check the bus load and the ADC node, or raise [limits] adc_loss_max "
	    "(%.2f)",
	    100.0 * c->est.loss, EST_LOSS_TAU_S, c->est.seq_gaps,
	    (unsigned)proto_cob_id(&c->cfg.proto, PROTO_F_ADC_SAMPLES), c->cfg.adc_loss_max);
	enter_fault(c, PROTO_FAULT_ADC_SEQ, out, why);
}

static void on_heartbeat(struct core *c, const struct proto_event *ev, struct core_out *out)
{
	int i = sup_index(ev->node);
	if (i < 0)
		return;
	struct sup_action a = sup_heartbeat(&c->sup, i, ev->u.hb.state, c->t);
	if (a.booted_node >= 0)
		logf_(out, CORE_INFO, "node 0x%02X (%s) booted", c->sup.node[i].cfg.id,
		      proto_node_name(ev->node));
	if (a.nmt_start) {
		struct proto_nmt m = { .cs = PROTO_NMT_START, .node = a.nmt_start };
		emit(c, out, PROTO_F_NMT, &m);
	}
}

static void on_emcy(struct core *c, const struct proto_event *ev, struct core_out *out)
{
	int i = sup_index(ev->node);
	if (i < 0)
		return;
	uint16_t code = ev->u.emcy.code;
	const char *name = proto_emcy_name(code);
	struct sup_action a = sup_emcy(&c->sup, i, code, c->t);
	if (code == PROTO_EMCY_NONE) {
		logf_(out, CORE_NOTICE, "EMCY error reset from node 0x%02X (%s)",
		      c->sup.node[i].cfg.id, proto_node_name(ev->node));
		return;
	}
	char why[120];
	snprintf(why, sizeof(why), "EMCY 0x%04X (%s) from node 0x%02X (%s), COB-ID 0x%03X", code,
		 name ? name : "unknown code", c->sup.node[i].cfg.id, proto_node_name(ev->node),
		 ev->can_id);
	if (a.fault_node >= 0 || !(c->faults & emcy_fault[i]))
		enter_fault(c, emcy_fault[i], out, why);
}

static void reply(struct core *c, uint8_t seq, enum proto_reply r, struct core_out *out)
{
	c->reply_seq = seq;
	c->reply_result = (uint8_t)r;
	if (r != PROTO_REPLY_ACCEPTED)
		c->reject_count++;
	send_status(c, out);
	out->status_changed = true;
}

/* A repeated or older counter (modulo 256, half the range back) is a
 * retransmission or a stale sender: ignored, counted, answered.  MODE_CMD
 * and TARGET_CMD share the counter (vibroctl sends mode seq N, target N+1). */
static bool stale(struct core *c, uint8_t seq, struct core_out *out)
{
	uint8_t d = (uint8_t)(seq - c->rx_seq);
	if (c->rx_seq_valid && (d == 0 || d >= 128)) {
		logf_(out, CORE_WARNING,
		      "command seq %u ignored: repeated or older than the last one (%u); "
		      "the sender must increment its counter",
		      seq, c->rx_seq);
		reply(c, seq, PROTO_REPLY_STALE_SEQ, out);
		return true;
	}
	c->rx_seq = seq;
	c->rx_seq_valid = true;
	return false;
}

static void start_program(struct core *c, uint8_t seq, struct core_out *out)
{
	if (c->mm.st == MODE_S_FAULT || c->mm.st == MODE_S_STOPPING) {
		reply(c, seq, c->mm.st == MODE_S_FAULT ? PROTO_REPLY_IN_FAULT : PROTO_REPLY_BUSY,
		      out);
		return;
	}
	if (prog_start(&c->prog) != 0) {
		logf_(out, CORE_WARNING,
		      "program start (seq %u) refused: [program] has no step; add step = lines "
		      "to the config",
		      seq);
		reply(c, seq, PROTO_REPLY_UNKNOWN_CMD, out);
		return;
	}
	c->last_seq = seq;
	logf_(out, CORE_NOTICE, "program started by command (seq %u): %u steps%s", seq,
	      c->prog.cfg.n, c->prog.cfg.loop ? ", looping" : "");
	reply(c, seq, PROTO_REPLY_ACCEPTED, out);
}

static void on_mode_cmd(struct core *c, const struct proto_mode_cmd *m, struct core_out *out)
{
	if (stale(c, m->seq, out))
		return;
	bool in_fault = c->mm.st == MODE_S_FAULT;
	if (m->cmd == CORE_CMD_PROGRAM ||
	    (m->cmd == PROTO_CMD_SET_MODE && m->mode == PROTO_MODE_IDLE &&
	     m->law != PROTO_LAW_DEFAULT)) {
		start_program(c, m->seq, out);
		return;
	}
	struct mode_result r = { 0 };
	if (m->cmd == PROTO_CMD_RESET) {
		/* sup_clear only in FAULT: it clears latched node faults. */
		bool ok = in_fault && sup_clear(&c->sup) == 0 && c->bus_up;
		mode_event(&c->mm, MODE_EV_RESET, NULL, ok, c->t, &r);
		if (r.reply == PROTO_REPLY_ACCEPTED) {
			c->faults = 0;
			c->last_seq = m->seq;
			logf_(out, CORE_NOTICE, "fault reset by command (seq %u): IDLE", m->seq);
		} else {
			logf_(out, CORE_WARNING, "reset (seq %u): %s", m->seq, r.why);
		}
		sync(c);
		reply(c, m->seq, (enum proto_reply)r.reply, out);
		return;
	}
	struct mode_cmd mc = { .mode = m->mode,
			       .law = m->law,
			       .p_valid = { m->p1_valid, m->p2_valid },
			       .p_pa = { m->p1_pa, m->p2_pa } };
	mode_event(&c->mm, MODE_EV_SET, &mc, false, c->t, &r);
	if (r.reply != PROTO_REPLY_ACCEPTED) {
		logf_(out, CORE_WARNING, "mode command %s (seq %u) refused: %s",
		      core_mode_name(m->mode), m->seq, r.why);
		reply(c, m->seq, (enum proto_reply)r.reply, out);
		return;
	}
	c->last_seq = m->seq;
	release_target(c);
	struct prog_action pa = { 0 };
	prog_stop(&c->prog, "a mode command came from the bus (it wins)", &pa);
	prog_log(out, &pa);
	take(c, &r, out);
	reply(c, m->seq, PROTO_REPLY_ACCEPTED, out);
}

/* A target for the hold loop: valid while AUTOVIBRATION is the target mode
 * (being reached or held); it applies once the regime is confirmed. */
static enum proto_reply set_target(struct core *c, uint8_t kind, uint8_t chamber, double value,
				   char *why, size_t len)
{
	if (c->mm.st == MODE_S_FAULT)
		return PROTO_REPLY_IN_FAULT;
	if (c->mm.st == MODE_S_STOPPING)
		return PROTO_REPLY_BUSY;
	if (kind == CORE_TGT_NONE) {
		release_target(c);
		snprintf(why, len, "target released");
		return PROTO_REPLY_ACCEPTED;
	}
	if (c->mm.target != PROTO_MODE_AUTOVIBRATION) {
		snprintf(why, len,
			 "a frequency or amplitude target applies to autovibration only (target "
			 "mode is %s); command autovibration first",
			 core_mode_name(c->mm.target));
		return PROTO_REPLY_BAD_TARGET;
	}
	if (!(value > 0) || chamber > 2) {
		snprintf(why, len, "target value must be > 0 and chamber 0, 1 or 2");
		return PROTO_REPLY_BAD_TARGET;
	}
	double gain =
	    kind == CORE_TGT_FREQ ? c->cfg.hold.freq_gain_hz_pa : c->cfg.hold.amp_gain_m_pa;
	struct hold_cfg hc = { .rate_per_s = c->cfg.hold.rate_pa_s,
			       .tol = kind == CORE_TGT_FREQ ? c->cfg.hold.freq_tol_hz
							    : c->cfg.hold.amp_tol_m,
			       .dt_max = 2.0 };
	if (hold_tune(gain, c->cfg.hold.tau_s, c->cfg.hold.kp_frac, &hc) != 0 ||
	    hold_init(&c->hold, &hc) != 0) {
		snprintf(why, len,
			 "hold loop tuning invalid (gain %g, tau %g s); fix core_cfg.hold", gain,
			 c->cfg.hold.tau_s);
		return PROTO_REPLY_BAD_TARGET;
	}
	double lo = 0, hi = 0;
	if (mode_offset_band(&c->mm, &lo, &hi) == 0)
		hold_set_band(&c->hold, lo, hi);
	/* Keep the offset already applied: a new value moves from there. */
	c->hold.integ = c->hold.u = c->mm.offset_pa;
	hold_set_band(&c->hold, c->hold.u_min, c->hold.u_max);
	c->tgt_kind = kind;
	c->tgt_chamber = chamber;
	c->tgt_value = value;
	snprintf(why, len, "holding %s %.4g %s (chamber %u)",
		 kind == CORE_TGT_FREQ ? "frequency" : "amplitude", value,
		 kind == CORE_TGT_FREQ ? "Hz" : "m", chamber);
	return PROTO_REPLY_ACCEPTED;
}

static void on_target_cmd(struct core *c, const struct proto_target_cmd *tc, struct core_out *out)
{
	if (stale(c, tc->seq, out))
		return;
	char why[MODE_WHY_LEN];
	enum proto_reply r;
	if (tc->freq_valid && tc->amp_valid) {
		snprintf(why, sizeof(why),
			 "frequency and amplitude at once: the hold loop has one input (the "
			 "common supply offset); send one of them");
		r = PROTO_REPLY_BAD_TARGET;
	} else {
		uint8_t kind = tc->freq_valid  ? CORE_TGT_FREQ
			       : tc->amp_valid ? CORE_TGT_AMP
					       : CORE_TGT_NONE;
		r = set_target(c, kind, tc->chamber,
			       kind == CORE_TGT_FREQ ? tc->freq_hz : tc->amp_m, why, sizeof(why));
	}
	if (r == PROTO_REPLY_ACCEPTED) {
		c->last_seq = tc->seq;
		logf_(out, CORE_NOTICE, "target command (seq %u): %s", tc->seq, why);
	} else {
		logf_(out, CORE_WARNING, "target command (seq %u) refused: %s", tc->seq,
		      r == PROTO_REPLY_IN_FAULT ? "in FAULT: reset first"
		      : r == PROTO_REPLY_BUSY	? "stopping"
						: why);
	}
	reply(c, tc->seq, r, out);
}

/* A command frame that did not decode: answered with the sender's counter
 * (byte 0) so vibroctl sees the reply; an override above the regulator's
 * limit is a PRESSURE_LIMIT, everything else a BAD_FRAME. */
static void bad_command(struct core *c, const struct canfd_frame *f, const struct proto_event *ev,
			int rc, struct core_out *out)
{
	uint8_t seq = f->len >= 1 ? f->data[0] : 0;
	enum proto_reply r = PROTO_REPLY_BAD_FRAME;
	const char *sig = NULL;
	if (rc == PROTO_E_RANGE && ev->frame == PROTO_F_MODE_CMD && ev->bad_signal >= 0 &&
	    (unsigned)ev->bad_signal < proto_frames[ev->frame].layout->n_sig)
		sig = proto_frames[ev->frame].layout->sig[ev->bad_signal].name;
	if (sig && (strcmp(sig, "p1") == 0 || strcmp(sig, "p2") == 0)) {
		r = PROTO_REPLY_PRESSURE_LIMIT;
		int k = sig[1] - '1';
		logf_(out, CORE_WARNING,
		      "mode command (seq %u) refused: override %s above %.1f kPa ([limits] "
		      "reg%d_max_pa); command a lower pressure",
		      seq, sig, c->cfg.proto.sp_max[k] / 1e3, k + 1);
	} else {
		char d[160];
		proto_describe_error(&c->cfg.proto, ev, rc, d, sizeof(d));
		logf_(out, CORE_WARNING, "command frame rejected: %s", d);
	}
	reply(c, seq, r, out);
}

void core_on_frame(struct core *c, const struct canfd_frame *f, bool fd, double t,
		   struct core_out *out)
{
	struct proto_event ev;
	c->t = t;
	int rc = proto_decode(&c->cfg.proto, f, fd, &ev);
	if (rc < 0) {
		unsigned k = (unsigned)-rc;
		c->rx_bad[k < 10 ? k : 0]++;
		if (ev.frame == PROTO_F_MODE_CMD || ev.frame == PROTO_F_TARGET_CMD)
			bad_command(c, f, &ev, rc, out);
		return;
	}
	c->rx_frames++;
	switch (ev.kind) {
	case PROTO_K_HEARTBEAT:
		on_heartbeat(c, &ev, out);
		break;
	case PROTO_K_EMCY:
		on_emcy(c, &ev, out);
		break;
	case PROTO_K_REG_ACTUAL: {
		int i = sup_index(ev.node);
		if (i == N_REG1 || i == N_REG2) {
			c->reg[i].seen = true;
			c->reg[i].actual_pa = ev.u.actual.actual_pa;
			c->reg[i].setpoint_echo_pa = ev.u.actual.setpoint_pa;
			c->reg[i].status = ev.u.actual.status;
			c->reg[i].t = t;
			est_supply(&c->est, (unsigned)i, ev.u.actual.actual_pa);
		}
		break;
	}
	case PROTO_K_ADC:
		est_adc(&c->est, &ev.u.adc, t);
		check_adc_loss(c, out);
		break;
	case PROTO_K_MODE_CMD:
		on_mode_cmd(c, &ev.u.mode_cmd, out);
		break;
	case PROTO_K_TARGET_CMD:
		on_target_cmd(c, &ev.u.target_cmd, out);
		break;
	default:
		c->rx_foreign++;
		break;
	}
}

static void check_nodes(struct core *c, struct core_out *out)
{
	for (;;) {
		struct sup_action a = sup_tick(&c->sup, c->t);
		if (a.lost_node < 0)
			return;
		const struct sup_node *nd = &c->sup.node[a.lost_node];
		char why[120];
		snprintf(why, sizeof(why), "heartbeat of node 0x%02X (%s) lost: none for %.0f ms",
			 nd->cfg.id,
			 proto_node_name((enum proto_node)(PROTO_NODE_REG1 + a.lost_node)),
			 nd->cfg.timeout_s * 1e3);
		if (nd->cfg.required)
			enter_fault(c, hb_fault[a.lost_node], out, why);
		else
			logf_(out, CORE_WARNING, "%s (not required: no fault)", why);
	}
}

static bool vented(const struct core *c)
{
	for (int r = 0; r < 2; r++)
		if (!c->reg[r].seen || c->reg[r].t < c->t_stop ||
		    c->reg[r].actual_pa > c->cfg.vent_tol_pa)
			return false;
	return true;
}

static void progress_stop(struct core *c, struct core_out *out)
{
	bool ok = vented(c);
	if (!ok && c->t - c->t_stop < c->cfg.safe_stop_timeout_s)
		return;
	c->phase = CORE_PH_STOPPED;
	out->stopped = true;
	if (ok)
		logf_(out, CORE_INFO,
		      "safe stop: both regulators vented (below %.1f kPa) in %.0f ms",
		      c->cfg.vent_tol_pa / 1e3, (c->t - c->t_stop) * 1e3);
	else
		logf_(out, CORE_WARNING,
		      "safe stop: regulators did not confirm venting within %.1f s "
		      "(last actual %.1f / %.1f kPa); they vent themselves on the lost heartbeat",
		      c->cfg.safe_stop_timeout_s, c->reg[0].actual_pa / 1e3,
		      c->reg[1].actual_pa / 1e3);
}

static void run_program(struct core *c, struct core_out *out)
{
	struct prog_action pa = { 0 };
	prog_tick(&c->prog, &c->mm, c->t, &pa);
	prog_log(out, &pa);
	if (!pa.cmd)
		return;
	const struct prog_step *s = &c->prog.cfg.step[c->prog.i];
	struct mode_result r = { 0 };
	mode_event(&c->mm, MODE_EV_SET, &pa.mode, false, c->t, &r);
	if (r.reply != PROTO_REPLY_ACCEPTED) {
		struct prog_action stop = { 0 };
		char why[MODE_WHY_LEN];
		snprintf(why, sizeof(why), "step refused: %.140s", r.why);
		prog_stop(&c->prog, why, &stop);
		logf_(out, CORE_WARNING, "%s", stop.why);
		return;
	}
	release_target(c);
	logf_(out, CORE_INFO, "program step %u of %u (config line %u)", c->prog.i + 1,
	      c->prog.cfg.n, s->line);
	take(c, &r, out);
	if (pa.target) {
		char why[MODE_WHY_LEN];
		uint8_t kind = pa.freq_hz > 0 ? CORE_TGT_FREQ : CORE_TGT_AMP;
		if (set_target(c, kind, 0, kind == CORE_TGT_FREQ ? pa.freq_hz : pa.amp_m, why,
			       sizeof(why)) != PROTO_REPLY_ACCEPTED)
			logf_(out, CORE_WARNING, "program step %u: target ignored: %s",
			      c->prog.i + 1, why);
	}
}

static void run_modes(struct core *c, struct core_out *out)
{
	struct mode_regs regs = { 0 };
	for (int k = 0; k < 2; k++) {
		regs.fresh[k] = c->reg[k].seen && c->t - c->reg[k].t <= c->cfg.reg_fresh_s;
		regs.actual_pa[k] = c->reg[k].actual_pa;
	}
	uint8_t st = c->mm.st;
	if (c->meas_seen && c->t - c->t_meas > c->cfg.meas_timeout_s && st != MODE_S_IDLE &&
	    st != MODE_S_FAULT && st != MODE_S_STOPPING) {
		char why[120];
		snprintf(why, sizeof(why),
			 "no measures from the observer for %.1f s (they stopped); check the ADC "
			 "node and the observer",
			 c->t - c->t_meas);
		enter_fault(c, PROTO_FAULT_OBSERVER, out, why);
	}
	struct mode_result r = { 0 };
	/* Tracking is only judged once the regulators run: before READY their
	 * values say nothing about our set points. */
	mode_tick(&c->mm, c->phase == CORE_PH_RUNNING ? &regs : NULL, c->t, &r);
	take(c, &r, out);
	if (c->phase == CORE_PH_RUNNING)
		run_program(c, out);
}

void core_on_tick(struct core *c, double t, struct core_out *out)
{
	c->t = t;
	if (c->phase == CORE_PH_STOPPED)
		return;
	check_nodes(c, out);
	if (c->phase == CORE_PH_STARTING && c->bus_up && sup_all_running(&c->sup)) {
		c->phase = CORE_PH_RUNNING;
		if (!c->ready_sent) {
			c->ready_sent = true;
			out->ready = true;
			logf_(out, CORE_INFO, "all required nodes operational: ready");
			if (c->cfg.prog.autostart && prog_start(&c->prog) == 0)
				logf_(out, CORE_NOTICE, "program autostart: %u steps%s",
				      c->prog.cfg.n, c->prog.cfg.loop ? ", looping" : "");
		}
		out->status_changed = true;
	}
	struct mode_measures ms;
	if (est_due(&c->est, t, &ms))
		core_on_measures(c, &ms, t, out);
	if (c->phase == CORE_PH_STOPPING)
		progress_stop(c, out);
	else if (c->phase != CORE_PH_STOPPED)
		run_modes(c, out);
	if (!c->bus_up)
		return;
	if (t >= c->next_hb)
		send_heartbeat(c, out);
	if (t >= c->next_sp)
		send_setpoints(c, out);
	if (t >= c->next_status)
		send_status(c, out);
}

static double measured(const struct core *c, const struct mode_measures *ms)
{
	const double *v = c->tgt_kind == CORE_TGT_FREQ ? ms->f_hz : ms->a_m;
	return c->tgt_chamber == 1 ? v[0] : c->tgt_chamber == 2 ? v[1] : 0.5 * (v[0] + v[1]);
}

void core_on_measures(struct core *c, const struct mode_measures *ms, double t,
		      struct core_out *out)
{
	c->t = t;
	c->meas = *ms;
	/* A non-finite number from the observer is no measure: it must not
	 * confirm a regime, steer the hold loop, or reach a status frame. */
	for (int k = 0; k < 2; k++) {
		if (!isfinite(ms->f_hz[k]) || !isfinite(ms->a_m[k]))
			c->meas.valid = false;
		if (!isfinite(ms->pk_pa[k]))
			c->meas.pk_valid = false;
	}
	ms = &c->meas;
	c->meas_seen = true;
	c->t_meas = t;
	if (c->phase == CORE_PH_STOPPING || c->phase == CORE_PH_STOPPED)
		return;
	struct mode_result r = { 0 };
	bool was_holding = mode_holding(&c->mm);
	mode_on_measures(&c->mm, ms, t, &r);
	take(c, &r, out);
	/* The regime was lost (mode.h): the machine dropped the offset, so the
	 * loop restarts from it when the regime is confirmed again, instead of
	 * jumping back to the offset that was in place when it went. */
	if (was_holding && !mode_holding(&c->mm)) {
		c->hold.integ = c->hold.u = c->mm.offset_pa;
		c->hold.have_t = false;
	}
	if (r.fault || c->tgt_kind == CORE_TGT_NONE || !mode_holding(&c->mm) || !ms->valid)
		return;
	/* The outer loop runs on measures only: its rate is the observer's
	 * window rate, far below the vibration. */
	double lo, hi, u;
	if (mode_offset_band(&c->mm, &lo, &hi) != 0 || hold_set_band(&c->hold, lo, hi) != 0 ||
	    hold_update(&c->hold, c->tgt_value, measured(c, ms), t, &u) != 0)
		return;
	struct mode_result r2 = { 0 };
	if (mode_set_offset(&c->mm, u, &r2) == 0 && r2.sp_changed)
		send_setpoints(c, out);
}

void core_on_bus(struct core *c, enum core_bus_event ev, double t, struct core_out *out)
{
	c->t = t;
	switch (ev) {
	case CORE_BUS_DOWN:
		c->bus_up = false;
		enter_fault(c, PROTO_FAULT_CAN_ERROR, out, "CAN interface down");
		break;
	case CORE_BUS_OFF:
		enter_fault(c, PROTO_FAULT_BUS_OFF, out, "CAN controller bus-off");
		break;
	case CORE_BUS_UP:
	case CORE_BUS_RESTARTED:
		if (!c->bus_up)
			logf_(out, CORE_NOTICE,
			      "CAN interface back: resuming (still in FAULT until "
			      "a reset command)");
		c->bus_up = true;
		c->next_hb = c->next_sp = c->next_status = t;
		break;
	case CORE_BUS_PASSIVE:
		logf_(out, CORE_WARNING, "CAN controller error passive");
		break;
	case CORE_BUS_RX_OVERFLOW:
		logf_(out, CORE_WARNING, "CAN receive queue overflowed: frames were dropped");
		break;
	}
}

void core_request_stop(struct core *c, double t, struct core_out *out)
{
	c->t = t;
	if (c->phase == CORE_PH_STOPPING || c->phase == CORE_PH_STOPPED)
		return;
	c->phase = CORE_PH_STOPPING;
	c->t_stop = t;
	struct mode_result r = { 0 };
	mode_event(&c->mm, MODE_EV_STOP, NULL, false, t, &r);
	release_target(c);
	struct prog_action pa = { 0 };
	prog_stop(&c->prog, "safe stop", &pa);
	prog_log(out, &pa);
	sync(c);
	logf_(out, CORE_INFO, "safe stop: both regulators commanded to 0");
	send_setpoints(c, out);
	send_status(c, out);
	out->status_changed = true;
}

const char *core_mode_name(uint8_t mode)
{
	static const char *const names[] = { "IDLE",	  "AIR_CUSHION",      "AUTOVIBRATION",
					     "PULSATING", "AIR_CUSHION_HIGH", "RAMPING",
					     "FAULT",	  "STOPPING" };
	return mode < sizeof(names) / sizeof(names[0]) ? names[mode] : "?";
}

void core_status_line(const struct core *c, char *buf, size_t len)
{
	char names[160], pk[40] = "pk1=n/a pk2=n/a";
	fault_names(c->faults, names, sizeof(names));
	const struct mode_measures *ms = &c->meas;
	bool mv = c->meas_seen && ms->valid;
	if (c->meas_seen && ms->pk_valid)
		snprintf(pk, sizeof(pk), "pk1=%.1fkPa pk2=%.1fkPa", ms->pk_pa[0] / 1e3,
			 ms->pk_pa[1] / 1e3);
	snprintf(buf, len,
		 "mode=%s target=%s%s%s f1=%.1fHz f2=%.1fHz A1=%.2fmm A2=%.2fmm %s "
		 "p1set=%.1fkPa p2set=%.1fkPa fault=%s",
		 core_mode_name(c->mode), core_mode_name(c->mm.target),
		 c->mm.law == PROTO_LAW_NON_HARMONIC ? ":non_harmonic"
		 : c->mm.law == PROTO_LAW_HARMONIC   ? ":harmonic"
						     : "",
		 prog_running(&c->prog) ? " program" : "", mv ? ms->f_hz[0] : 0.0,
		 mv ? ms->f_hz[1] : 0.0, mv ? ms->a_m[0] * 1e3 : 0.0, mv ? ms->a_m[1] * 1e3 : 0.0,
		 pk, c->sp_pa[0] / 1e3, c->sp_pa[1] / 1e3, names);
}

bool core_healthy(const struct core *c)
{
	return c->phase != CORE_PH_STOPPED;
}
