/* core.c — vibrod's control core (see core.h). */
#include "daemon/core/core.h"

#include <errno.h>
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
	c->phase = CORE_PH_STARTING;
	c->mode = PROTO_MODE_IDLE;
	c->control = PROTO_CW_VENT;
	c->t = t;
	c->next_hb = c->next_sp = c->next_status = t;
	c->bus_up = true;
	return 0;
}

static void send_setpoints(struct core *c, struct core_out *out)
{
	for (int r = 0; r < 2; r++) {
		struct proto_reg_setpoint sp = { .control = c->control,
						 .setpoint_pa = c->sp_pa[r] };
		emit(c, out, (enum proto_frame)(PROTO_F_REG1_SETPOINT + r), &sp);
	}
	c->next_sp = c->t + c->cfg.setpoint_period_s;
}

static void send_status(struct core *c, struct core_out *out)
{
	struct proto_status_mode sm = { .mode = c->mode,
					.target_mode = c->mode <= PROTO_MODE_LAST_COMMANDABLE
							   ? c->mode
							   : PROTO_MODE_IDLE,
					.law = PROTO_LAW_DEFAULT,
					.state = PROTO_STATE_STEADY,
					.last_seq = c->last_seq,
					.faults = c->faults };
	struct proto_status_pressure sp = { .p1_set_pa = c->sp_pa[0], .p2_set_pa = c->sp_pa[1] };
	struct proto_status_motion sm2 = { 0 };
	struct proto_status_track st = { .reply_seq = c->reply_seq,
					 .reply_result = c->reply_result,
					 .reject_count = c->reject_count };
	emit(c, out, PROTO_F_STATUS_MODE, &sm);
	emit(c, out, PROTO_F_STATUS_PRESSURE, &sp);
	emit(c, out, PROTO_F_STATUS_MOTION, &sm2);
	emit(c, out, PROTO_F_STATUS_TRACK, &st);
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

/* Any fault: both supplies to 0 and vent, within this very call, and tell
 * the bus why (status frames and an EMCY with the fault bits). */
static void enter_fault(struct core *c, uint32_t bits, struct core_out *out, const char *why)
{
	uint32_t fresh = bits & ~c->faults;
	c->faults |= bits;
	if (c->phase == CORE_PH_STOPPING || c->phase == CORE_PH_STOPPED)
		return;
	bool was_fault = c->mode == PROTO_MODE_FAULT;
	c->mode = PROTO_MODE_FAULT;
	c->sp_pa[0] = c->sp_pa[1] = 0.0;
	c->control = PROTO_CW_VENT;
	if (fresh == 0 && was_fault)
		return;
	char names[160];
	fault_names(c->faults, names, sizeof(names));
	logf_(out, CORE_ERR, "FAULT: %s (faults: %s); both regulators commanded to 0", why, names);
	send_setpoints(c, out);
	send_status(c, out);
	struct proto_emcy e = { .code = PROTO_EMCY_DAEMON_FAULT, .reg = 0x01, .data = c->faults };
	emit(c, out, PROTO_F_DAEMON_EMCY, &e);
	out->status_changed = true;
}

static int sup_index(enum proto_node n)
{
	return n >= PROTO_NODE_REG1 && n <= PROTO_NODE_ADC ? (int)(n - PROTO_NODE_REG1) : -1;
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

static void on_mode_cmd(struct core *c, const struct proto_mode_cmd *m, struct core_out *out)
{
	uint8_t d = (uint8_t)(m->seq - c->rx_seq);
	/* A repeated or older counter (modulo 256, half the range back) is a
	 * retransmission or a stale sender: ignored, counted, answered. */
	if (c->rx_seq_valid && (d == 0 || d >= 128)) {
		reply(c, m->seq, PROTO_REPLY_STALE_SEQ, out);
		return;
	}
	c->rx_seq = m->seq;
	c->rx_seq_valid = true;
	if (c->phase == CORE_PH_STOPPING || c->phase == CORE_PH_STOPPED) {
		reply(c, m->seq, PROTO_REPLY_BUSY, out);
		return;
	}
	if (m->cmd == PROTO_CMD_RESET) {
		if (c->mode != PROTO_MODE_FAULT) {
			reply(c, m->seq, PROTO_REPLY_NOT_IN_FAULT, out);
			return;
		}
		if (sup_clear(&c->sup) != 0 || !c->bus_up) {
			reply(c, m->seq, PROTO_REPLY_IN_FAULT, out);
			return;
		}
		c->faults = 0;
		c->mode = PROTO_MODE_IDLE;
		c->last_seq = m->seq;
		logf_(out, CORE_NOTICE, "fault reset by command (seq %u): IDLE", m->seq);
		reply(c, m->seq, PROTO_REPLY_ACCEPTED, out);
		return;
	}
	if (c->mode == PROTO_MODE_FAULT) {
		reply(c, m->seq, PROTO_REPLY_IN_FAULT, out);
		return;
	}
	if (m->mode == PROTO_MODE_IDLE) {
		c->last_seq = m->seq;
		c->sp_pa[0] = c->sp_pa[1] = 0.0;
		c->control = PROTO_CW_VENT;
		reply(c, m->seq, PROTO_REPLY_ACCEPTED, out);
		return;
	}
	/* The mode machine that drives the other modes is not part of this
	 * core yet: refuse rather than pretend. */
	logf_(out, CORE_WARNING, "mode command %s refused (seq %u): only idle is implemented",
	      core_mode_name(m->mode), m->seq);
	reply(c, m->seq, PROTO_REPLY_UNKNOWN_CMD, out);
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
			reply(c, 0, PROTO_REPLY_BAD_FRAME, out);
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
		}
		break;
	}
	case PROTO_K_MODE_CMD:
		on_mode_cmd(c, &ev.u.mode_cmd, out);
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
		}
		out->status_changed = true;
	}
	if (c->phase == CORE_PH_STOPPING)
		progress_stop(c, out);
	if (!c->bus_up)
		return;
	if (t >= c->next_hb)
		send_heartbeat(c, out);
	if (t >= c->next_sp)
		send_setpoints(c, out);
	if (t >= c->next_status)
		send_status(c, out);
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
	c->mode = PROTO_MODE_STOPPING;
	c->t_stop = t;
	c->sp_pa[0] = c->sp_pa[1] = 0.0;
	c->control = PROTO_CW_VENT;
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
	char names[160];
	fault_names(c->faults, names, sizeof(names));
	snprintf(buf, len,
		 "mode=%s f1=0.0Hz f2=0.0Hz A1=0.00mm A2=0.00mm pk1=n/a pk2=n/a "
		 "p1set=%.1fkPa p2set=%.1fkPa fault=%s",
		 core_mode_name(c->mode), c->sp_pa[0] / 1e3, c->sp_pa[1] / 1e3, names);
}

bool core_healthy(const struct core *c)
{
	return c->phase != CORE_PH_STOPPED;
}
