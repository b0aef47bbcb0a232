/* core.c — vibrod's control core (see core.h). */
#include "daemon/core/core.h"

#include "model/model_rules.h"

#include <errno.h>
#include <linux/can/error.h>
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

static void logf_(struct core_out *out, int lv, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void logf_(struct core_out *out, int lv, const char *fmt, ...)
{
	if (out->n_logs >= CORE_MAX_LOGS) {
		out->dropped_logs++;
		return;
	}
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(out->log[out->n_logs].text, CORE_LOG_LEN, fmt, ap);
	va_end(ap);
	out->log[out->n_logs++].level = lv;
}

/* The worst case of one call (core.h, CORE_MAX_FRAMES), from the table. */
enum {
	WORST_FRAMES = (PROTO_F_REG2_SETPOINT - PROTO_F_REG1_SETPOINT + 1) + N_NODES + 1 +
		       (PROTO_F_STATUS_TRACK - PROTO_F_STATUS_MODE + 1) + 1,
};
_Static_assert(CORE_MAX_FRAMES >= WORST_FRAMES, "a core call can put out more frames than "
						"struct core_out holds");

static void emit(struct core *c, struct core_out *out, enum proto_frame f, const void *msg)
{
	if (out->n_frames >= CORE_MAX_FRAMES) {
		out->dropped_frames++;
		return;
	}
	if (proto_encode(&c->cfg.proto, f, msg, &out->frame[out->n_frames]) < 0) {
		logf_(out, LOG_ERR, "internal: cannot encode frame %s (please report)",
		      proto_frames[f].name);
		return;
	}
	out->fd[out->n_frames++] = proto_frames[f].layout->fd;
}

/* The mode machine's configuration: [modes] and [limits] as loaded, plus
 * what follows from other parts: the set point maxima of the codec (proto,
 * which a reload keeps), the vent tolerance, and which laws the rig can show
 * (the model's rules, model/model_rules.h). */
void core_mode_cfg(const struct core_cfg *cfg, const struct proto_config *proto,
		   struct mode_cfg *mc)
{
	*mc = cfg->mode;
	mc->sp_max_pa[0] = proto->sp_max[0];
	mc->sp_max_pa[1] = proto->sp_max[1];
	mc->vent_tol_pa = cfg->vent_tol_pa;
	enum model_verdict v[3] = { MODEL_REACHABLE, model_harmonic_reachable(&cfg->est.rig),
				    model_nonharmonic_reachable(&cfg->est.rig) };
	for (int l = 0; l < 3; l++) {
		mc->law_ok[l] = v[l] == MODEL_REACHABLE;
		mc->law_why[l][0] = 0;
		if (!mc->law_ok[l])
			model_verdict_explain(v[l], &cfg->est.rig, mc->law_why[l], MODE_WHY_LEN);
	}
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
	struct mode_cfg mc;
	core_mode_cfg(cfg, &cfg->proto, &mc);
	if (mode_init(&c->mm, &mc, t) != 0 || prog_init(&c->prog, &cfg->prog) != 0)
		return -EINVAL;
	if (target_init(&c->tgt, &cfg->hold) != 0)
		return -EINVAL;
	if (est_init(&c->est, &cfg->est) != 0)
		return -EINVAL;
	c->phase = CORE_PH_STARTING;
	c->t = t;
	c->next_hb = c->next_sp = c->next_status = t;
	c->bus_up = true;
	c->rej_tokens = fmax(1.0, cfg->reject_rate_hz);
	c->cause = -1;
	c->t_rej = t;
	return 0;
}

int core_reconfigure(struct core *c, const struct core_cfg *cfg)
{
	struct prog prog;
	struct target tgt;
	if ((core_mode(c) != PROTO_MODE_IDLE && core_mode(c) != PROTO_MODE_FAULT) ||
	    prog_running(&c->prog))
		return -EBUSY;
	struct mode_cfg mc;
	core_mode_cfg(cfg, &c->cfg.proto, &mc);
	/* The parts built aside first, the mode machine last: it changes
	 * nothing when it refuses, so a refusal anywhere keeps all as it was. */
	if (prog_init(&prog, &cfg->prog) != 0 || target_init(&tgt, &cfg->hold) != 0 ||
	    mode_reconfigure(&c->mm, &mc) != 0)
		return -EINVAL;
	/* What supervision and the codec were built from stays. */
	struct core_cfg keep = c->cfg;
	c->cfg = *cfg;
	c->cfg.proto = keep.proto;
	memcpy(c->cfg.consumer_timeout_s, keep.consumer_timeout_s, sizeof(keep.consumer_timeout_s));
	memcpy(c->cfg.required, keep.required, sizeof(keep.required));
	c->cfg.restart_hold_s = keep.restart_hold_s;
	c->prog = prog;
	c->tgt = tgt;
	return 0;
}

/* The mode machine owns the mode and the set points: the core reads them
 * when it builds a frame, and keeps no copy. */
uint8_t core_mode(const struct core *c)
{
	return mode_reported(&c->mm);
}

double core_setpoint(const struct core *c, int k)
{
	return mode_setpoint(&c->mm, k);
}

/* Set points, status and heartbeat are only marked due here; flush() puts
 * them out once at the end of the call, with the values of that moment. */
static void send_setpoints(struct core *c, struct core_out *out)
{
	(void)out;
	c->due_sp = true;
}

static void put_setpoints(struct core *c, const struct mode_view *v, struct core_out *out)
{
	for (int r = 0; r < 2; r++) {
		struct proto_reg_setpoint sp = { .control = v->control,
						 .setpoint_pa = v->sp_pa[r] };
		emit(c, out, (enum proto_frame)(PROTO_F_REG1_SETPOINT + r), &sp);
	}
	c->next_sp = c->t + c->cfg.setpoint_period_s;
	c->sp_sent = true;
}

static double clamp0(double x, double hi)
{
	return x < 0 ? 0 : x > hi ? hi : x;
}

static void send_status(struct core *c, struct core_out *out)
{
	(void)out;
	c->due_status = true;
}

static struct proto_status_track track_frame(const struct core *c)
{
	struct proto_status_track st = { .reply_seq = c->reply_seq,
					 .reply_result = c->reply_result,
					 .reject_count = c->reject_count };
	struct target_view tv = target_view(&c->tgt);
	if (tv.kind != TARGET_NONE) {
		st.track_flags = tv.kind == TARGET_FREQ ? PROTO_TRACK_FREQ : PROTO_TRACK_AMP;
		if (tv.running) {
			if (tv.kind == TARGET_FREQ)
				st.freq_err_hz = tv.err;
			else
				st.amp_err_m = tv.err;
			if (tv.saturated)
				st.track_flags |= PROTO_TRACK_SATURATED;
			if (tv.settled)
				st.track_flags |= PROTO_TRACK_SETTLED;
		}
	}
	return st;
}

/* The estimate at the core's t, computed once for it: a status frame and
 * the tick's own reader get the same numbers. */
static bool tick_pk(struct core *c)
{
	if (!c->pk_have || c->t_pk != c->t) {
		c->pk_ok = est_pk(&c->est, c->t, c->pk);
		c->pk_stale = c->pk_ok && c->est.stale;
		c->t_pk = c->t;
		c->pk_have = true;
	}
	return c->pk_ok;
}

static void put_status(struct core *c, const struct mode_view *v, struct core_out *out)
{
	const struct mode_measures *ms = &c->meas;
	bool mv = c->meas_seen && ms->valid;
	struct proto_status_mode sm = { .mode = v->mode,
					.target_mode = v->target,
					.law = v->law,
					.state = v->pstate,
					.last_seq = c->rx_seq,
					.faults = c->faults,
					.regime = mv ? c->meas.regime : PROTO_RG_UNKNOWN };
	struct proto_status_pressure sp = { .p1_set_pa = v->sp_pa[0], .p2_set_pa = v->sp_pa[1] };
	struct proto_status_motion sm2 = { 0 };
	struct proto_status_track st = track_frame(c);
	if (tick_pk(c)) {
		/* The estimate of this very moment, not of the last measures. */
		sp.pk1_pa = c->pk[0];
		sp.pk2_pa = c->pk[1];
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
	emit(c, out, PROTO_F_STATUS_MODE, &sm);
	emit(c, out, PROTO_F_STATUS_PRESSURE, &sp);
	emit(c, out, PROTO_F_STATUS_MOTION, &sm2);
	struct proto_status_clock sc;
	est_clock_status(&c->est, &sc);
	emit(c, out, PROTO_F_STATUS_CLOCK, &sc);
	emit(c, out, PROTO_F_STATUS_TRACK, &st); /* last: it closes a status burst */
	c->next_status = c->t + c->cfg.status_period_s;
}

static void put_heartbeat(struct core *c, struct core_out *out)
{
	struct proto_heartbeat hb = { .state = c->phase == CORE_PH_STARTING
						   ? PROTO_HB_PREOP
						   : PROTO_HB_OPERATIONAL };
	emit(c, out, PROTO_F_DAEMON_HB, &hb);
	c->next_hb = c->t + c->cfg.hb_period_s;
}

/* Everything a call decided, once, in this order: set points first (a
 * regulator that resumes its last set point when the master's heartbeat
 * returns, or when it is started, must already hold 0/vent from us; so the
 * very first heartbeat or NMT start never goes out before a set point),
 * then heartbeat, NMT starts, the status burst (or, for a refusal above
 * the rate limit, STATUS_TRACK alone), and one EMCY with every fault bit. */
static void flush(struct core *c, struct core_out *out)
{
	const struct mode_view v = mode_view(&c->mm);
	if ((c->due_hb || c->due_nmt) && !c->sp_sent)
		c->due_sp = true;
	if (c->due_sp)
		put_setpoints(c, &v, out);
	if (c->due_hb)
		put_heartbeat(c, out);
	for (unsigned i = 0; i < c->sup.n; i++) {
		if (!(c->due_nmt & (1u << i)))
			continue;
		struct proto_nmt m = { .cs = PROTO_NMT_START, .node = c->sup.node[i].cfg.id };
		emit(c, out, PROTO_F_NMT, &m);
	}
	if (c->due_status) {
		put_status(c, &v, out);
	} else if (c->due_track) {
		struct proto_status_track st = track_frame(c);
		emit(c, out, PROTO_F_STATUS_TRACK, &st);
	}
	if (c->due_emcy) {
		struct proto_emcy e = { .code = PROTO_EMCY_DAEMON_FAULT,
					.reg = 0x01,
					.data = c->faults };
		emit(c, out, PROTO_F_DAEMON_EMCY, &e);
	}
	c->due_sp = c->due_hb = c->due_status = c->due_track = c->due_emcy = false;
	c->due_nmt = 0;
}

static int lowest_bit(uint32_t bits)
{
	for (int b = 0; b < 32; b++)
		if (bits & (1u << b))
			return b;
	return -1;
}

/* The fault names, the cause (the fault that came first, -1: none) first:
 * after a stall the regulators' EMCYs follow, but they are its effect. */
static void fault_names(uint32_t bits, int cause, char *buf, size_t len)
{
	size_t used = 0;
	buf[0] = '\0';
	for (int k = -1; k < 32 && used < len; k++) {
		unsigned b = k < 0 ? (unsigned)cause : (unsigned)k;
		if ((k < 0 && cause < 0) || (k >= 0 && k == cause))
			continue;
		const char *n = (bits & (1u << b)) ? proto_fault_name(b) : NULL;
		if (n)
			used +=
			    (size_t)snprintf(buf + used, len - used, "%s%s", used ? "," : "", n);
	}
	if (!buf[0])
		snprintf(buf, len, "none");
}

static void prog_log(struct core_out *out, const struct prog_action *a)
{
	if (a->ended && a->why[0])
		logf_(out, LOG_NOTICE, "%s", a->why);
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
	bool was_fault = mode_in_fault(&c->mm);
	struct mode_result r = { 0 };
	mode_event(&c->mm, MODE_EV_FAULT, NULL, false, c->t, &r);
	target_release(&c->tgt);
	struct prog_action pa = { 0 };
	prog_stop(&c->prog, "FAULT", &pa);
	if (fresh == 0 && was_fault)
		return;
	if (!was_fault || c->cause < 0)
		c->cause = lowest_bit(fresh ? fresh : bits);
	char names[160];
	fault_names(c->faults, c->cause, names, sizeof(names));
	logf_(out, LOG_ERR, "FAULT: %s (faults: %s); both regulators commanded to 0", why, names);
	prog_log(out, &pa);
	send_setpoints(c, out);
	send_status(c, out);
	c->due_emcy = true;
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
		logf_(out, LOG_NOTICE, "mode: %s", r->why);
	if (r->changed || (r->sp_changed && !mode_ramping(&c->mm)))
		send_setpoints(c, out);
	if (r->changed) {
		send_status(c, out);
		out->status_changed = true;
	}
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
	if (!(c->est.loss > c->cfg.adc_loss_max) || mode_resting(&c->mm))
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
	if (a.booted_node >= 0) {
		logf_(out, LOG_INFO, "node 0x%02X (%s) booted", c->sup.node[i].cfg.id,
		      proto_node_name(ev->node));
		if (ev->node == PROTO_NODE_ADC)
			est_node_restarted(&c->est);
	}
	if (a.nmt_start)
		c->due_nmt |= (uint8_t)(1u << i);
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
		logf_(out, LOG_NOTICE, "EMCY error reset from node 0x%02X (%s)",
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

/* An accepted command: STATUS_TRACK answers it inside a full status burst. */
static void reply(struct core *c, uint8_t seq, enum proto_reply r, struct core_out *out)
{
	c->reply_seq = seq;
	c->reply_result = (uint8_t)r;
	send_status(c, out);
	out->status_changed = true;
}

/* The refusal budget: a bucket of max(1, rate) refusals refilled at rate
 * per second (times from frames may step back a little: never refill on
 * that). */
static bool rej_take(struct core *c)
{
	double cap = fmax(1.0, c->cfg.reject_rate_hz);
	if (c->t > c->t_rej) {
		c->rej_tokens =
		    fmin(cap, c->rej_tokens + (c->t - c->t_rej) * c->cfg.reject_rate_hz);
		c->t_rej = c->t;
	}
	if (c->rej_tokens < 1.0)
		return false;
	c->rej_tokens -= 1.0;
	return true;
}

/* A refused command is always answered, so its sender learns why; but only
 * within [limits] reject_rate_hz with the full status burst and a log line.
 * Above it the answer is STATUS_TRACK alone and the refusal is counted; the
 * next line logged, or the summary once the rate is back (rej_summary),
 * says how many were not. */
static void refuse(struct core *c, uint8_t seq, enum proto_reply r, struct core_out *out,
		   const char *fmt, ...) __attribute__((format(printf, 5, 6)));
static void refuse(struct core *c, uint8_t seq, enum proto_reply r, struct core_out *out,
		   const char *fmt, ...)
{
	c->reply_seq = seq;
	c->reply_result = (uint8_t)r;
	c->reject_count++;
	if (!rej_take(c)) {
		c->rej_quiet++;
		c->due_track = true;
		return;
	}
	char text[CORE_LOG_LEN];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(text, sizeof(text), fmt, ap);
	va_end(ap);
	if (c->rej_quiet)
		logf_(out, LOG_WARNING,
		      "%s (and %lu refusals before it not logged: more than "
		      "[limits] reject_rate_hz %g per second)",
		      text, c->rej_quiet, c->cfg.reject_rate_hz);
	else
		logf_(out, LOG_WARNING, "%s", text);
	c->rej_quiet = 0;
	send_status(c, out);
	out->status_changed = true;
}

/* Refusals counted but not logged, once the rate has been quiet for a
 * second (the bucket is full again): one line says how many. */
static void rej_summary(struct core *c, struct core_out *out)
{
	if (!c->rej_quiet)
		return;
	double cap = fmax(1.0, c->cfg.reject_rate_hz);
	if (c->t > c->t_rej) {
		c->rej_tokens =
		    fmin(cap, c->rej_tokens + (c->t - c->t_rej) * c->cfg.reject_rate_hz);
		c->t_rej = c->t;
	}
	if (c->rej_tokens < cap)
		return;
	logf_(out, LOG_WARNING,
	      "%lu refused commands not logged (more than [limits] reject_rate_hz %g per "
	      "second; each was answered with STATUS_TRACK); %u refused so far (mod 256)",
	      c->rej_quiet, c->cfg.reject_rate_hz, c->reject_count);
	c->rej_quiet = 0;
}

/* The sequence counter (docs/protocol.md): a repeated or older counter
 * (modulo 256, half the range back) than the last command counted is a
 * retransmission or a stale sender: ignored, counted, answered.  Only a
 * command that decoded moves the reference, so a malformed frame cannot
 * push it anywhere; and going to rest is never refused for its counter
 * (idle is idempotent and always safe).  MODE_CMD and TARGET_CMD share the
 * counter (vibroctl sends mode seq N, target N+1). */
static bool stale(struct core *c, uint8_t seq, bool to_rest, struct core_out *out)
{
	uint8_t d = (uint8_t)(seq - c->rx_seq);
	bool old = c->rx_seq_valid && (d == 0 || d >= 128);
	if (old && to_rest)
		return false; /* obeyed, but the reference stays where it was */
	if (old) {
		refuse(c, seq, PROTO_REPLY_STALE_SEQ, out,
		       "command seq %u ignored: repeated or older than the last one counted (%u); "
		       "the sender must send STATUS_MODE.last_seq + 1",
		       seq, c->rx_seq);
		return true;
	}
	c->rx_seq = seq;
	c->rx_seq_valid = true;
	return false;
}

static void start_program(struct core *c, uint8_t seq, struct core_out *out)
{
	bool fault = mode_in_fault(&c->mm);
	if (fault || mode_stopping(&c->mm)) {
		refuse(c, seq, fault ? PROTO_REPLY_IN_FAULT : PROTO_REPLY_BUSY, out,
		       "program start (seq %u) refused: %s", seq,
		       fault ? "in FAULT: reset first" : "stopping");
		return;
	}
	if (prog_start(&c->prog) != 0) {
		refuse(c, seq, PROTO_REPLY_UNKNOWN_CMD, out,
		       "program start (seq %u) refused: [program] has no step; add step = lines "
		       "to the config",
		       seq);
		return;
	}
	logf_(out, LOG_NOTICE, "program started by command (seq %u): %u steps%s", seq,
	      c->prog.cfg.n, c->prog.cfg.loop ? ", looping" : "");
	reply(c, seq, PROTO_REPLY_ACCEPTED, out);
}

static void on_mode_cmd(struct core *c, const struct proto_mode_cmd *m, struct core_out *out)
{
	bool to_rest = m->cmd == PROTO_CMD_SET_MODE && m->mode == PROTO_MODE_IDLE &&
		       m->law == PROTO_LAW_DEFAULT && !m->p1_valid && !m->p2_valid;
	if (stale(c, m->seq, to_rest, out))
		return;
	bool in_fault = mode_in_fault(&c->mm);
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
		if (r.reply != PROTO_REPLY_ACCEPTED) {
			refuse(c, m->seq, (enum proto_reply)r.reply, out, "reset (seq %u): %s",
			       m->seq, r.why);
			return;
		}
		c->faults = 0;
		c->cause = -1;
		logf_(out, LOG_NOTICE, "fault reset by command (seq %u): IDLE", m->seq);
		reply(c, m->seq, PROTO_REPLY_ACCEPTED, out);
		return;
	}
	struct mode_cmd mc = { .mode = m->mode,
			       .law = m->law,
			       .p_valid = { m->p1_valid, m->p2_valid },
			       .p_pa = { m->p1_pa, m->p2_pa } };
	mode_event(&c->mm, MODE_EV_SET, &mc, false, c->t, &r);
	if (r.reply != PROTO_REPLY_ACCEPTED) {
		refuse(c, m->seq, (enum proto_reply)r.reply, out,
		       "mode command %s (seq %u) refused: %s", proto_mode_name(m->mode), m->seq,
		       r.why);
		return;
	}
	target_release(&c->tgt);
	struct prog_action pa = { 0 };
	prog_stop(&c->prog, "a mode command came from the bus (it wins)", &pa);
	prog_log(out, &pa);
	take(c, &r, out);
	reply(c, m->seq, PROTO_REPLY_ACCEPTED, out);
}

static void on_target_cmd(struct core *c, const struct proto_target_cmd *tc, struct core_out *out)
{
	if (stale(c, tc->seq, false, out))
		return;
	char why[MODE_WHY_LEN];
	enum proto_reply r;
	if (tc->freq_valid && tc->amp_valid) {
		snprintf(why, sizeof(why),
			 "frequency and amplitude at once: the hold loop has one input (the "
			 "common supply offset); send one of them");
		r = PROTO_REPLY_BAD_TARGET;
	} else {
		uint8_t kind = tc->freq_valid  ? TARGET_FREQ
			       : tc->amp_valid ? TARGET_AMP
					       : TARGET_NONE;
		r = target_set(&c->tgt, &c->mm, kind, tc->chamber,
			       kind == TARGET_FREQ ? tc->freq_hz : tc->amp_m, why, sizeof(why));
	}
	if (r != PROTO_REPLY_ACCEPTED) {
		refuse(c, tc->seq, r, out, "target command (seq %u) refused: %s", tc->seq,
		       r == PROTO_REPLY_IN_FAULT ? "in FAULT: reset first"
		       : r == PROTO_REPLY_BUSY	 ? "stopping"
						 : why);
		return;
	}
	logf_(out, LOG_NOTICE, "target command (seq %u): %s", tc->seq, why);
	reply(c, tc->seq, r, out);
}

/* Why an override did not decode: below the lowest set point (a negative
 * pressure) or above the regulator's [limits] maximum. */
static void refuse_override(struct core *c, uint8_t seq, const struct proto_event *ev,
			    const struct proto_signal *s, struct core_out *out)
{
	int k = s->name[1] - '1';
	int64_t lo, hi;
	proto_signal_limits(&c->cfg.proto, ev->frame, s, &lo, &hi);
	double pa = (double)ev->bad_raw * proto_signal_scale(&c->cfg.proto, s);
	if (ev->bad_raw < lo)
		refuse(c, seq, PROTO_REPLY_PRESSURE_LIMIT, out,
		       "mode command (seq %u) refused: override %s of %.1f kPa below %.1f kPa, "
		       "the lowest set point of regulator %d; command 0 (vented) or more",
		       seq, s->name, pa / 1e3, c->cfg.proto.sp_min[k] / 1e3, k + 1);
	else
		refuse(c, seq, PROTO_REPLY_PRESSURE_LIMIT, out,
		       "mode command (seq %u) refused: override %s of %.1f kPa above %.1f kPa "
		       "([limits] reg%d_max_pa); command a lower pressure",
		       seq, s->name, pa / 1e3, c->cfg.proto.sp_max[k] / 1e3, k + 1);
}

/* A command frame that did not decode: answered with the sender's counter
 * (byte 0) so its sender sees the reply, but the counter's reference
 * (rx_seq) does not move: a malformed frame cannot lock the operator out.
 * An override outside the regulator's limits is a PRESSURE_LIMIT,
 * everything else a BAD_FRAME. */
static void bad_command(struct core *c, const struct canfd_frame *f, const struct proto_event *ev,
			int rc, struct core_out *out)
{
	uint8_t seq = f->len >= 1 ? f->data[0] : 0;
	const struct proto_signal *sig = NULL;
	if (rc == PROTO_E_RANGE && ev->frame == PROTO_F_MODE_CMD && ev->bad_signal >= 0 &&
	    (unsigned)ev->bad_signal < proto_frames[ev->frame].layout->n_sig)
		sig = &proto_frames[ev->frame].layout->sig[ev->bad_signal];
	if (sig && (strcmp(sig->name, "p1") == 0 || strcmp(sig->name, "p2") == 0)) {
		refuse_override(c, seq, ev, sig, out);
		return;
	}
	char d[160];
	proto_describe_error(&c->cfg.proto, ev, rc, d, sizeof(d));
	refuse(c, seq, PROTO_REPLY_BAD_FRAME, out, "command frame rejected: %s", d);
}

static void on_frame(struct core *c, const struct canfd_frame *f, bool fd, double t,
		     struct core_out *out)
{
	struct proto_event ev;
	int rc = proto_decode(&c->cfg.proto, f, fd, &ev);
	if (rc < 0) {
		c->rx_bad[PROTO_E_IS(rc) ? PROTO_E_INDEX(rc) : 0]++;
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
			c->pk_have = false;
		}
		break;
	}
	case PROTO_K_ADC:
		est_adc(&c->est, &ev.u.adc, t);
		c->pk_have = false;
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

void core_on_frame(struct core *c, const struct canfd_frame *f, bool fd, double t,
		   struct core_out *out)
{
	if (c->draining && t >= c->t_resume) {
		/* The first frame received after the stall: what was queued
		 * during it has been read, so the nodes' silence is theirs
		 * again from now. */
		c->draining = false;
		sup_rebase(&c->sup, t);
	}
	c->t = t;
	c->t_rx = t;
	on_frame(c, f, fd, t, out);
	flush(c, out);
}

void core_rx_behind(struct core *c, bool behind)
{
	c->rx_behind = behind;
	est_shed(&c->est, behind);
}

static void check_nodes(struct core *c, struct core_out *out)
{
	if (c->draining && c->t < c->t_drain_max)
		return;
	c->draining = false;
	double at = c->rx_behind && c->t_rx < c->t ? c->t_rx : c->t;
	for (;;) {
		struct sup_action a = sup_tick(&c->sup, at);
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
			logf_(out, LOG_WARNING, "%s (not required: no fault)", why);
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
		logf_(out, LOG_INFO,
		      "safe stop: both regulators vented (below %.1f kPa) in %.0f ms",
		      c->cfg.vent_tol_pa / 1e3, (c->t - c->t_stop) * 1e3);
	else
		logf_(out, LOG_WARNING,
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
		logf_(out, LOG_WARNING, "%s", stop.why);
		return;
	}
	target_release(&c->tgt);
	logf_(out, LOG_INFO, "program step %u of %u (config line %u)", c->prog.i + 1, c->prog.cfg.n,
	      s->line);
	take(c, &r, out);
	if (pa.target) {
		char why[MODE_WHY_LEN];
		uint8_t kind = pa.freq_hz > 0 ? TARGET_FREQ : TARGET_AMP;
		if (target_set(&c->tgt, &c->mm, kind, 0,
			       kind == TARGET_FREQ ? pa.freq_hz : pa.amp_m, why,
			       sizeof(why)) != PROTO_REPLY_ACCEPTED)
			logf_(out, LOG_WARNING, "program step %u: target ignored: %s",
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
	if (c->meas_seen && c->t - c->t_meas > c->cfg.meas_timeout_s && !mode_resting(&c->mm)) {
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
}

/* The tick clock jumped further than the shortest heartbeat timeout: the
 * daemon was not running (SIGSTOP, a debugger, a starved or suspended
 * machine).  That is the cause, so it is reported first, and the nodes'
 * silence over the gap is ours, not theirs: their timeouts count afresh
 * from now (a node that is really gone is lost one timeout later). */
static void check_stall(struct core *c, struct core_out *out)
{
	double gap = c->ticked ? c->t - c->t_tick : 0.0;
	c->t_tick = c->t;
	c->ticked = true;
	double lim = c->cfg.consumer_timeout_s[0];
	for (int i = 1; i < N_NODES; i++)
		lim = fmin(lim, c->cfg.consumer_timeout_s[i]);
	if (!(gap > lim))
		return;
	c->stalls++;
	sup_rebase(&c->sup, c->t);
	c->draining = true;
	c->t_resume = c->t;
	c->t_drain_max = c->t + 4.0 * lim;
	char why[240];
	snprintf(why, sizeof(why),
		 "vibrod was not scheduled for %.0f ms (its tick clock jumped; its shortest "
		 "heartbeat timeout is %.0f ms): node timeouts restart once the frames queued "
		 "meanwhile are read; check for "
		 "SIGSTOP, a debugger or CPU starvation ([realtime] priority)",
		 gap * 1e3, lim * 1e3);
	enter_fault(c, PROTO_FAULT_STALL, out, why);
}

static void measures(struct core *c, const struct mode_measures *ms, double t,
		     struct core_out *out);

/* Start-up ends when the bus is up and every required node runs. */
static void check_ready(struct core *c, struct core_out *out)
{
	if (c->phase != CORE_PH_STARTING || !c->bus_up || !sup_all_running(&c->sup))
		return;
	c->phase = CORE_PH_RUNNING;
	if (!c->ready_sent) {
		c->ready_sent = true;
		out->ready = true;
		logf_(out, LOG_INFO, "all required nodes operational: ready");
		if (c->cfg.prog.autostart && prog_start(&c->prog) == 0)
			logf_(out, LOG_NOTICE, "program autostart: %u steps%s", c->prog.cfg.n,
			      c->prog.cfg.loop ? ", looping" : "");
	}
	out->status_changed = true;
}

/* The observer's measures when due, and the estimate at this tick for a
 * reader that asked for it. */
static void observe(struct core *c, double t, struct core_out *out)
{
	struct mode_measures ms;
	if (est_due(&c->est, t, &ms))
		measures(c, &ms, t, out);
	if (c->est_every_tick)
		tick_pk(c);
}

/* The periodic frames due by t; flush() sends them.  Due within a
 * microsecond is due: t + period in floating point can land a hair after
 * the next tick of an exact (integer ns) schedule, and one period would be
 * skipped. */
static void schedule(struct core *c, double t)
{
	if (!c->bus_up)
		return;
	if (t + 1e-6 >= c->next_hb)
		c->due_hb = true;
	if (t + 1e-6 >= c->next_sp)
		c->due_sp = true;
	if (t + 1e-6 >= c->next_status)
		c->due_status = true;
}

/* One tick, part by part: the clock, the nodes, the refusals, start-up,
 * the observer, then the mode machine (or the safe stop) and the program,
 * then what is due on the bus. */
static void on_tick(struct core *c, double t, struct core_out *out)
{
	if (c->phase == CORE_PH_STOPPED)
		return;
	check_stall(c, out);
	check_nodes(c, out);
	rej_summary(c, out);
	check_ready(c, out);
	observe(c, t, out);
	if (c->phase == CORE_PH_STOPPING) {
		progress_stop(c, out);
	} else if (c->phase != CORE_PH_STOPPED) {
		run_modes(c, out);
		if (c->phase == CORE_PH_RUNNING)
			run_program(c, out);
	}
	schedule(c, t);
}

void core_on_tick(struct core *c, double t, struct core_out *out)
{
	c->t = t;
	on_tick(c, t, out);
	flush(c, out);
}

static void measures(struct core *c, const struct mode_measures *ms, double t, struct core_out *out)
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
	if (was_holding && !mode_holding(&c->mm))
		target_restart(&c->tgt, c->mm.offset_pa);
	double u;
	if (r.fault || !target_update(&c->tgt, &c->mm, ms, t, &u))
		return;
	struct mode_result r2 = { 0 };
	if (mode_set_offset(&c->mm, u, &r2) == 0 && r2.sp_changed)
		send_setpoints(c, out);
}

void core_on_measures(struct core *c, const struct mode_measures *ms, double t,
		      struct core_out *out)
{
	measures(c, ms, t, out);
	flush(c, out);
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
			logf_(out, LOG_NOTICE,
			      "CAN interface back: resuming (still in FAULT until "
			      "a reset command)");
		c->bus_up = true;
		c->next_hb = c->next_sp = c->next_status = t;
		break;
	case CORE_BUS_PASSIVE:
		logf_(out, LOG_WARNING, "CAN controller error passive");
		break;
	case CORE_BUS_RX_OVERFLOW:
		logf_(out, LOG_WARNING, "CAN receive queue overflowed: frames were dropped");
		break;
	}
	flush(c, out);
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
	target_release(&c->tgt);
	struct prog_action pa = { 0 };
	prog_stop(&c->prog, "safe stop", &pa);
	prog_log(out, &pa);
	logf_(out, LOG_INFO, "safe stop: both regulators commanded to 0");
	send_setpoints(c, out);
	send_status(c, out);
	out->status_changed = true;
	flush(c, out);
}

void core_status_line(const struct core *c, char *buf, size_t len)
{
	char names[160], pk[40] = "pk1=n/a pk2=n/a";
	fault_names(c->faults, c->faults ? c->cause : -1, names, sizeof(names));
	const struct mode_measures *ms = &c->meas;
	const struct mode_view v = mode_view(&c->mm);
	bool mv = c->meas_seen && ms->valid;
	if (c->meas_seen && ms->pk_valid)
		snprintf(pk, sizeof(pk), "pk1=%.1fkPa pk2=%.1fkPa", ms->pk_pa[0] / 1e3,
			 ms->pk_pa[1] / 1e3);
	snprintf(buf, len,
		 "mode=%s target=%s%s%s%s f1=%.1fHz f2=%.1fHz A1=%.2fmm A2=%.2fmm %s "
		 "p1set=%.1fkPa p2set=%.1fkPa fault=%s",
		 proto_mode_name(v.mode), proto_mode_name(v.target),
		 v.law == PROTO_LAW_DEFAULT ? "" : ":",
		 v.law == PROTO_LAW_DEFAULT ? "" : proto_law_name(v.law),
		 prog_running(&c->prog) ? " program" : "", mv ? ms->f_hz[0] : 0.0,
		 mv ? ms->f_hz[1] : 0.0, mv ? ms->a_m[0] * 1e3 : 0.0, mv ? ms->a_m[1] * 1e3 : 0.0,
		 pk, v.sp_pa[0] / 1e3, v.sp_pa[1] / 1e3, names);
}

bool core_healthy(const struct core *c)
{
	return c->phase != CORE_PH_STOPPED;
}

bool core_on_error_frame(struct core *c, const struct canfd_frame *f, double t,
			 struct core_out *out)
{
	bool off = f->can_id & CAN_ERR_BUSOFF;
	if (off)
		core_on_bus(c, CORE_BUS_OFF, t, out);
	if (f->can_id & CAN_ERR_RESTARTED)
		core_on_bus(c, CORE_BUS_RESTARTED, t, out);
	if ((f->can_id & CAN_ERR_CRTL) &&
	    (f->data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)))
		core_on_bus(c, CORE_BUS_PASSIVE, t, out);
	if ((f->can_id & CAN_ERR_CRTL) &&
	    (f->data[1] & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)))
		core_on_bus(c, CORE_BUS_RX_OVERFLOW, t, out);
	return off;
}

void core_tick_view(const struct core *c, struct core_tick_view *v)
{
	const struct mode_measures *ms = &c->meas;
	const struct mode_view mv = mode_view(&c->mm);
	memset(v, 0, sizeof(*v));
	v->mode = mv.mode;
	v->target = mv.target;
	v->law = mv.law;
	v->meas_valid = c->meas_seen && ms->valid;
	v->regime = v->meas_valid ? ms->regime : PROTO_RG_UNKNOWN;
	v->phase = (uint8_t)c->phase;
	v->rx_behind = c->rx_behind;
	v->faults = c->faults;
	v->t = c->t;
	v->hold_pa = target_view(&c->tgt).u;
	v->pk_valid = c->pk_ok;
	v->pk_stale = c->pk_stale;
	v->pk_t = c->t_pk;
	v->pk_pa[0] = v->pk_valid ? c->pk[0] : 0;
	v->pk_pa[1] = v->pk_valid ? c->pk[1] : 0;
	v->rx_foreign = c->rx_foreign;
	for (unsigned i = 0; i < sizeof(c->rx_bad) / sizeof(c->rx_bad[0]); i++)
		v->rx_bad += c->rx_bad[i];
	for (int i = 0; i < 2; i++) {
		v->sp_pa[i] = mv.sp_pa[i];
		v->actual_pa[i] = c->reg[i].seen ? c->reg[i].actual_pa : 0;
		v->f_hz[i] = v->meas_valid ? ms->f_hz[i] : 0;
		v->a_m[i] = v->meas_valid ? ms->a_m[i] : 0;
	}
}

void core_estimate_every_tick(struct core *c, bool on)
{
	c->est_every_tick = on;
}

const struct est *core_est(const struct core *c)
{
	return &c->est;
}
