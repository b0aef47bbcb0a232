/* nodes.c — the simulated rig's CAN nodes around the model (see nodes.h). */
#include "plant/nodes.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/integrate.h"

void plant_cfg_default(struct plant_cfg *cfg)
{
	memset(cfg, 0, sizeof(*cfg));
	proto_config_default(&cfg->proto);
	cfg->model = model_params_default();
	cfg->adc_rate_hz = 2000.0;
	cfg->adc_chan_mask = 3u;
	cfg->hb_period_s = 0.1;
	cfg->actual_period_s = 0.01;
	cfg->master_timeout_s = 1.0;
	cfg->resume_on_master = true;
	cfg->reg_tau_s = 0.05;
	cfg->reg_rate_pa_s = 2.0e6;
	cfg->reg_max_pa = 8.0e5;
	cfg->reg_tol_pa = 5.0e3;
	cfg->seed = 1;
	cfg->faults.noise = 0.5;
}

void plant_init(struct plant *pl, const struct plant_cfg *cfg)
{
	memset(pl, 0, sizeof(*pl));
	pl->cfg = *cfg;
	model_rest_state(pl->x);
	pl->master_seen = -1.0;
	pl->rng = cfg->seed ? cfg->seed : 1;
	for (int i = 0; i < PLANT_NNODES; i++)
		pl->nmt[i] = cfg->autostart ? PROTO_HB_OPERATIONAL : PROTO_HB_PREOP;
	for (int r = 0; r < 2; r++)
		pl->reg[r].vented = true;
}

/* xorshift64*: a small deterministic generator, so runs are reproducible. */
static double rng_uniform(struct plant *pl)
{
	pl->rng ^= pl->rng >> 12;
	pl->rng ^= pl->rng << 25;
	pl->rng ^= pl->rng >> 27;
	return (double)((pl->rng * 2685821657736338717ull) >> 11) * 0x1.0p-53;
}

static double rng_gauss(struct plant *pl)
{
	double u1 = rng_uniform(pl), u2 = rng_uniform(pl);
	if (u1 < 1e-300)
		u1 = 1e-300;
	return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

static const uint8_t *node_ids(const struct plant *pl)
{
	return pl->cfg.proto.node;
}

/* proto role of a plant node: REG1, REG2, ADC follow DAEMON in the enum. */
static enum proto_node role(int n)
{
	return (enum proto_node)(PROTO_NODE_REG1 + n);
}

static void send(struct plant *pl, int node, enum proto_frame fr, const void *msg,
		 plant_emit_fn emit, void *ctx)
{
	struct canfd_frame f;
	if (pl->cfg.faults.silent[node])
		return;
	if (proto_encode(&pl->cfg.proto, fr, msg, &f) < 0)
		return;
	bool fd = proto_frames[fr].layout->fd;
	/* Lost on the way (a receive queue overrun, a frame the bus never
	 * delivered): the receiver sees only the gap in the counters. */
	if (pl->cfg.faults.drop_rate > 0 && rng_uniform(pl) < pl->cfg.faults.drop_rate) {
		pl->dropped++;
		return;
	}
	if (pl->cfg.faults.corrupt_rate > 0 && rng_uniform(pl) < pl->cfg.faults.corrupt_rate) {
		/* Either a flipped payload bit or a wrong length: the two ways a
		 * broken node shows up that a decoder must catch. */
		if (rng_uniform(pl) < 0.5 && f.len > 0)
			f.data[(size_t)(rng_uniform(pl) * f.len)] ^=
			    (uint8_t)(1u << (unsigned)(rng_uniform(pl) * 8));
		else
			f.len = (uint8_t)(f.len > 1 ? f.len - 1 : f.len + 1);
		pl->corrupted++;
	}
	pl->sent++;
	emit(ctx, pl->t, &f, fd);
}

static void send_heartbeats(struct plant *pl, plant_emit_fn emit, void *ctx)
{
	for (int n = 0; n < PLANT_NNODES; n++) {
		struct proto_heartbeat hb = { .state = pl->booted ? pl->nmt[n] : PROTO_HB_BOOTUP };
		send(pl, n, (enum proto_frame)(PROTO_F_DAEMON_HB + role(n)), &hb, emit, ctx);
	}
	pl->booted = true;
}

static bool master_alive(const struct plant *pl)
{
	if (pl->cfg.master_timeout_s <= 0)
		return true;
	return pl->master_seen >= 0 && pl->t - pl->master_seen <= pl->cfg.master_timeout_s;
}

static double reg_target(const struct plant *pl, int r)
{
	const struct plant_reg *g = &pl->reg[r];
	if (pl->nmt[r] != PROTO_HB_OPERATIONAL || !master_alive(pl) || g->await_sp)
		return 0.0;
	if (!(g->control & PROTO_CW_ENABLE) || (g->control & PROTO_CW_VENT))
		return 0.0;
	return fmin(fmax(g->sp_pa, 0.0), pl->cfg.reg_max_pa);
}

/* 'late REG F': a sluggish valve, its time constant F times longer and its
 * slew rate F times lower. */
static double reg_slowdown(const struct plant *pl, int r)
{
	double f = pl->cfg.faults.late[r];
	return f > 1.0 ? f : 1.0;
}

/* 'stuck REG PA': a valve jammed at a pressure, whatever it is told. */
static void reg_stuck(struct plant *pl, int r)
{
	double p = pl->cfg.faults.stuck_pa[r];
	if (p >= 0)
		pl->reg[r].out_pa = p;
}

/* First-order lag with a slew-rate limit: what a proportional valve with a
 * pilot stage does to a step of its set point. */
static void reg_step(struct plant *pl, int r, double h)
{
	struct plant_reg *g = &pl->reg[r];
	double target = reg_target(pl, r);
	g->vented =
	    target == 0.0 && (!(g->control & PROTO_CW_ENABLE) || !master_alive(pl) || g->await_sp ||
			      (g->control & PROTO_CW_VENT) || pl->nmt[r] != PROTO_HB_OPERATIONAL);
	if (pl->cfg.faults.stuck[r]) {
		reg_stuck(pl, r);
		return;
	}
	double slow = reg_slowdown(pl, r);
	double d = (target - g->out_pa) * (h / (pl->cfg.reg_tau_s * slow));
	double lim = pl->cfg.reg_rate_pa_s / slow * h;
	g->out_pa += fmax(-lim, fmin(lim, d));
	if (g->out_pa < 0)
		g->out_pa = 0;
}

void plant_supply(const struct plant *pl, double u[MODEL_NU])
{
	u[0] = MODEL_PA + pl->reg[0].out_pa;
	u[1] = MODEL_PA + pl->reg[1].out_pa;
}

static void send_actuals(struct plant *pl, plant_emit_fn emit, void *ctx)
{
	for (int r = 0; r < 2; r++) {
		const struct plant_reg *g = &pl->reg[r];
		if (pl->nmt[r] != PROTO_HB_OPERATIONAL)
			continue;
		struct proto_reg_actual a = { .actual_pa = g->out_pa, .setpoint_pa = g->sp_pa };
		a.status = PROTO_SW_READY;
		if (g->control & PROTO_CW_ENABLE)
			a.status |= PROTO_SW_ENABLED;
		if (fabs(g->out_pa - reg_target(pl, r)) <= pl->cfg.reg_tol_pa)
			a.status |= PROTO_SW_IN_TOL;
		if (g->vented)
			a.status |= PROTO_SW_VENTED;
		if (g->sp_pa > pl->cfg.reg_max_pa)
			a.status |= PROTO_SW_LIMIT;
		send(pl, r, (enum proto_frame)(PROTO_F_REG1_ACTUAL + r), &a, emit, ctx);
	}
}

/* 'clip adcN A': an accelerometer (or its amplifier) saturating. */
static double adc_clip(const struct plant *pl, unsigned c, double a)
{
	double lim = pl->cfg.faults.clip[c];
	if (lim <= 0)
		return a;
	return fmax(-lim, fmin(lim, a));
}

static void sample_adc(struct plant *pl, plant_emit_fn emit, void *ctx)
{
	if (pl->nmt[PLANT_ADC] != PROTO_HB_OPERATIONAL)
		return;
	unsigned per = pl->cfg.adc_fd ? PROTO_ADC_FD_N : PROTO_ADC_CLASSIC_N;
	for (unsigned c = 0; c < 2; c++) {
		if (!(pl->cfg.adc_chan_mask & (1u << c)))
			continue;
		double a = adc_clip(pl, c, pl->acc[c] + pl->cfg.faults.noise * rng_gauss(pl));
		pl->adc.chan[pl->adc.n] = (uint8_t)c;
		pl->adc.accel[pl->adc.n] = a;
		if (++pl->adc.n == per) {
			pl->adc.seq = pl->adc_seq++;
			send(pl, PLANT_ADC,
			     pl->cfg.adc_fd ? PROTO_F_ADC_SAMPLES_FD : PROTO_F_ADC_SAMPLES,
			     &pl->adc, emit, ctx);
			pl->adc.n = 0;
		}
	}
}

/* The ADC node's sample period on the plant's (true) clock: its oscillator
 * runs fast by adc_clock_ppm, so its nominal period is shorter in truth. */
static double adc_period(const struct plant *pl)
{
	return 1.0 / (pl->cfg.adc_rate_hz * (1.0 + 1e-6 * pl->cfg.adc_clock_ppm));
}

static void check_master(struct plant *pl, plant_emit_fn emit, void *ctx)
{
	if (pl->master_seen < 0 || master_alive(pl) || pl->master_lost)
		return;
	/* Consumer timeout: vent (reg_target does it) and say so once. */
	pl->master_lost = true;
	for (int r = 0; r < 2; r++)
		pl->reg[r].await_sp = !pl->cfg.resume_on_master;
	struct proto_emcy e = { .code = PROTO_EMCY_HEARTBEAT,
				.reg = 0x11,
				.detail = node_ids(pl)[PROTO_NODE_DAEMON] };
	for (int r = 0; r < 2; r++)
		send(pl, r, (enum proto_frame)(PROTO_F_DAEMON_EMCY + role(r)), &e, emit, ctx);
}

static void drift(struct plant *pl, double h)
{
	const char *key = pl->cfg.faults.drift_key;
	double v;
	if (!key[0] || model_param_get(&pl->cfg.model, key, &v) != 0)
		return;
	if (model_param_set(&pl->cfg.model, key, v + pl->cfg.faults.drift_rate * h) != 0)
		pl->cfg.faults.drift_key[0] = '\0'; /* reached its range: stop there */
}

static int model_step(struct plant *pl, double h)
{
	struct integ_model_ctx mc = { .p = &pl->cfg.model };
	plant_supply(pl, mc.u);
	if (pl->model_err)
		return pl->model_err;
	int rc = integ_rk4_step(integ_model_rhs, &mc, pl->t, pl->x, MODEL_NX, h);
	/* The accelerometers' reading at the new state: the mechanics alone,
	 * not a fifth model_deriv a step (a fifth of the plant's physics, in
	 * a one-CPU test guest that is full). */
	if (rc == 0)
		rc = model_accel(&pl->cfg.model, pl->x, pl->acc);
	if (rc != 0)
		pl->model_err = rc;
	return rc;
}

int plant_advance(struct plant *pl, double t, plant_emit_fn emit, void *ctx)
{
	const double h = INTEG_RT_STEP;
	int rc = 0;
	if (!pl->booted) {
		send_heartbeats(pl, emit, ctx);
		pl->next_hb = pl->cfg.hb_period_s;
		pl->next_sample = adc_period(pl);
		pl->next_actual = pl->cfg.actual_period_s;
	}
	while (pl->t + 0.5 * h <= t) {
		for (int r = 0; r < 2; r++)
			reg_step(pl, r, h);
		if (model_step(pl, h) != 0)
			rc = pl->model_err;
		drift(pl, h);
		pl->t += h;
		check_master(pl, emit, ctx);
		/* Compare with half a step of slack: sample times are not exact
		 * multiples of h in binary floating point. */
		if (pl->t + 0.5 * h >= pl->next_sample + pl->adc_jit) {
			sample_adc(pl, emit, ctx);
			pl->next_sample += adc_period(pl);
			/* Drawn only when asked for: the noise sequence of every
			 * other run stays what it was. */
			if (pl->cfg.adc_clock_jitter_s > 0)
				pl->adc_jit = pl->cfg.adc_clock_jitter_s * rng_gauss(pl);
		}
		if (pl->t + 0.5 * h >= pl->next_actual) {
			send_actuals(pl, emit, ctx);
			pl->next_actual += pl->cfg.actual_period_s;
		}
		if (pl->t + 0.5 * h >= pl->next_hb) {
			send_heartbeats(pl, emit, ctx);
			pl->next_hb += pl->cfg.hb_period_s;
		}
	}
	return rc;
}

static int node_of(const struct plant *pl, enum proto_node n)
{
	(void)pl;
	return n >= PROTO_NODE_REG1 && n <= PROTO_NODE_ADC ? (int)(n - PROTO_NODE_REG1) : -1;
}

static void rx_nmt(struct plant *pl, const struct proto_nmt *m)
{
	for (int n = 0; n < PLANT_NNODES; n++) {
		if (m->node != 0 && m->node != node_ids(pl)[role(n)])
			continue;
		switch (m->cs) {
		case PROTO_NMT_START:
			pl->nmt[n] = PROTO_HB_OPERATIONAL;
			break;
		case PROTO_NMT_STOP:
			pl->nmt[n] = PROTO_HB_STOPPED;
			break;
		case PROTO_NMT_PREOP:
			pl->nmt[n] = PROTO_HB_PREOP;
			break;
		default: /* resets: back to boot-up and pre-operational */
			pl->nmt[n] = PROTO_HB_PREOP;
			pl->booted = false;
			break;
		}
	}
}

int plant_rx(struct plant *pl, const struct canfd_frame *f, bool fd)
{
	struct proto_event ev;
	int rc = proto_decode(&pl->cfg.proto, f, fd, &ev);
	if (rc < 0) {
		if (ev.frame != PROTO_F_NONE)
			pl->rx_bad++;
		return rc;
	}
	switch (ev.kind) {
	case PROTO_K_NMT:
		rx_nmt(pl, &ev.u.nmt);
		break;
	case PROTO_K_HEARTBEAT:
		if (ev.node == PROTO_NODE_DAEMON) {
			pl->master_seen = pl->t;
			pl->master_lost = false;
		}
		break;
	case PROTO_K_REG_SETPOINT: {
		int r = node_of(pl, ev.node);
		if (r == 0 || r == 1) {
			pl->reg[r].sp_pa = ev.u.setpoint.setpoint_pa;
			pl->reg[r].control = ev.u.setpoint.control;
			pl->reg[r].await_sp = false;
		}
		break;
	}
	default:
		break;
	}
	return rc;
}

static int parse_node(const char *s)
{
	if (!strcmp(s, "reg1"))
		return PLANT_REG1;
	if (!strcmp(s, "reg2"))
		return PLANT_REG2;
	if (!strcmp(s, "adc"))
		return PLANT_ADC;
	return -1;
}

/* 'late REG F' (F >= 1) and 'clip adc1|adc2 A' (A > 0). */
static int fault_suite_switch(struct plant *pl, const char *verb, const char *arg, double v,
			      const char **why)
{
	struct plant_faults *fl = &pl->cfg.faults;
	if (verb[0] == 'l') {
		int nd = parse_node(arg);
		if ((nd != PLANT_REG1 && nd != PLANT_REG2) || !(v >= 1 && v <= 1000)) {
			*why = "late takes reg1 or reg2 and a slow-down factor 1..1000";
			return -EINVAL;
		}
		fl->late[nd] = v;
		return 0;
	}
	unsigned c = !strcmp(arg, "adc1") ? 0u : !strcmp(arg, "adc2") ? 1u : 2u;
	if (c > 1 || !(v > 0)) {
		*why = "clip takes adc1 or adc2 and a saturation level > 0 in m/s^2";
		return -EINVAL;
	}
	fl->clip[c] = v;
	return 0;
}

int plant_fault(struct plant *pl, const char *line, const char **why)
{
	char verb[16] = "", arg[32] = "";
	double v = 0;
	struct plant_faults *fl = &pl->cfg.faults;
	int n = sscanf(line, "%15s %31s %lf", verb, arg, &v);
	*why = NULL;
	if (n >= 1 && !strcmp(verb, "clear")) {
		double noise = fl->noise;
		memset(fl, 0, sizeof(*fl));
		fl->noise = noise;
		return 0;
	}
	if (n >= 2 && (!strcmp(verb, "silent") || !strcmp(verb, "talk"))) {
		int nd = parse_node(arg);
		if (nd < 0) {
			*why = "node must be reg1, reg2 or adc";
			return -EINVAL;
		}
		fl->silent[nd] = !strcmp(verb, "silent");
		return 0;
	}
	if (n >= 2 && !strcmp(verb, "stuck")) {
		int nd = parse_node(arg);
		if (nd != PLANT_REG1 && nd != PLANT_REG2) {
			*why = "stuck takes reg1 or reg2";
			return -EINVAL;
		}
		if (n == 3 && !(v >= 0 && v <= pl->cfg.reg_max_pa)) {
			*why = "stuck REG PA: PA is a gauge pressure within the regulator's range";
			return -EINVAL;
		}
		fl->stuck[nd] = true;
		fl->stuck_pa[nd] = n == 3 ? v : -1.0;
		return 0;
	}
	if (n >= 2 && (!strcmp(verb, "late") || !strcmp(verb, "clip")))
		return fault_suite_switch(pl, verb, arg, n == 3 ? v : -1.0, why);
	if (n >= 2 &&
	    (!strcmp(verb, "corrupt") || !strcmp(verb, "drop") || !strcmp(verb, "noise"))) {
		char *end;
		double x = strtod(arg, &end);
		bool prob = verb[0] != 'n';
		if (*end || !(x >= 0) || (prob && x > 1)) {
			*why =
			    "corrupt and drop take a probability 0..1, noise a deviation >= 0 in "
			    "m/s^2";
			return -EINVAL;
		}
		*(verb[0] == 'c'   ? &fl->corrupt_rate
		  : verb[0] == 'd' ? &fl->drop_rate
				   : &fl->noise) = x;
		return 0;
	}
	if (n == 3 && !strcmp(verb, "drift")) {
		if (!model_param_find(arg)) {
			*why =
			    "drift takes a model parameter key (vibro-plant run --help lists them)";
			return -EINVAL;
		}
		int len = snprintf(fl->drift_key, sizeof(fl->drift_key), "%s", arg);
		if (len < 0 || (size_t)len >= sizeof(fl->drift_key)) {
			fl->drift_key[0] = '\0';
			*why = "drift: the model parameter key is longer than the plant keeps";
			return -EINVAL;
		}
		fl->drift_rate = v;
		return 0;
	}
	*why = "expected one of: silent NODE, talk NODE, stuck REG [PA], late REG F, clip adcN A, "
	       "corrupt P, drop P, noise SIGMA, drift KEY RATE, clear";
	return -EINVAL;
}
