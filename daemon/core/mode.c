/* mode.c — the table-driven mode machine (see mode.h). */
#include "daemon/core/mode.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "protocol/proto.h"

#define BIT(s) (uint16_t)(1u << (s))
#define HELD                                                                                       \
	(BIT(MODE_S_IDLE) | BIT(MODE_S_AIR_CUSHION) | BIT(MODE_S_AUTOVIBRATION) |                  \
	 BIT(MODE_S_PULSATING) | BIT(MODE_S_AIR_CUSHION_HIGH))
#define MOVING (BIT(MODE_S_RAMPING) | BIT(MODE_S_CONFIRMING))
#define LIVE   (HELD | MOVING)

static void why(struct mode_result *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void why(struct mode_result *r, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(r->why, sizeof(r->why), fmt, ap);
	va_end(ap);
}

static const char *law_str(uint8_t law)
{
	return law == PROTO_LAW_HARMONIC       ? "harmonic"
	       : law == PROTO_LAW_NON_HARMONIC ? "non_harmonic"
					       : "default";
}

static uint8_t resolve_law(const struct mode *m, const struct mode_cmd *c)
{
	if (c->mode != PROTO_MODE_AUTOVIBRATION)
		return PROTO_LAW_DEFAULT;
	return c->law == PROTO_LAW_DEFAULT ? m->cfg.default_law : c->law;
}

/* Supplies of a commandable mode and (resolved) law, from the config. */
static void supply_of(const struct mode_cfg *cfg, uint8_t mode, uint8_t law, double p[2])
{
	int s = -1;
	switch (mode) {
	case PROTO_MODE_AIR_CUSHION:
		s = MODE_SUP_AIR_CUSHION;
		break;
	case PROTO_MODE_AUTOVIBRATION:
		s = law == PROTO_LAW_NON_HARMONIC ? MODE_SUP_NON_HARMONIC : MODE_SUP_HARMONIC;
		break;
	case PROTO_MODE_PULSATING:
		s = MODE_SUP_PULSATING;
		break;
	case PROTO_MODE_AIR_CUSHION_HIGH:
		s = MODE_SUP_AIR_CUSHION_HIGH;
		break;
	default:
		break;
	}
	for (int k = 0; k < 2; k++)
		p[k] = s < 0 ? 0.0 : cfg->supply_pa[s][k];
}

static void goal_of(const struct mode *m, const struct mode_cmd *c, double p[2])
{
	supply_of(&m->cfg, c->mode, resolve_law(m, c), p);
	for (int k = 0; k < 2; k++)
		if (c->p_valid[k])
			p[k] = c->p_pa[k];
}

/* ---- guards ---------------------------------------------------------------------- */

static bool g_bad_cmd(const struct mode *m)
{
	const struct mode_cmd *c = m->cmd;
	return !c || c->mode > PROTO_MODE_LAST_COMMANDABLE || c->law > PROTO_LAW_NON_HARMONIC ||
	       (c->law != PROTO_LAW_DEFAULT && c->mode != PROTO_MODE_AUTOVIBRATION) ||
	       ((c->p_valid[0] || c->p_valid[1]) && c->mode == PROTO_MODE_IDLE);
}

static bool g_law_unreachable(const struct mode *m)
{
	uint8_t law = resolve_law(m, m->cmd);
	return m->cmd->mode == PROTO_MODE_AUTOVIBRATION && (law > 2 || !m->cfg.law_ok[law]);
}

static bool g_over_limit(const struct mode *m)
{
	double p[2];
	goal_of(m, m->cmd, p);
	for (int k = 0; k < 2; k++)
		if (!isfinite(p[k]) || p[k] < 0.0 || p[k] > m->cfg.sp_max_pa[k])
			return true;
	return false;
}

static bool g_first_attempt(const struct mode *m)
{
	return m->attempt < 2;
}

static bool g_reset_ok(const struct mode *m)
{
	return m->reset_ok;
}

/* ---- actions --------------------------------------------------------------------- */

static void a_reject_unknown(struct mode *m, struct mode_result *r)
{
	const struct mode_cmd *c = m->cmd;
	r->reply = PROTO_REPLY_UNKNOWN_CMD;
	if (!c || c->mode > PROTO_MODE_LAST_COMMANDABLE)
		why(r, "mode %u is not a commandable mode (0..%u: idle .. air_cushion_high)",
		    c ? c->mode : 255u, PROTO_MODE_LAST_COMMANDABLE);
	else if (c->mode == PROTO_MODE_IDLE && (c->p_valid[0] || c->p_valid[1]))
		why(r, "idle takes no pressure override (its supplies are 0)");
	else
		why(r, "law %u is not valid for mode %u (a law applies to autovibration only)",
		    c->law, c->mode);
}

static void a_reject_law(struct mode *m, struct mode_result *r)
{
	uint8_t law = resolve_law(m, m->cmd);
	r->reply = PROTO_REPLY_LAW_UNREACHABLE;
	why(r, "autovibration:%s refused: %s", law_str(law),
	    law <= 2 && m->cfg.law_why[law][0] ? m->cfg.law_why[law]
					       : "the configured rig cannot reach it");
}

static void a_reject_pressure(struct mode *m, struct mode_result *r)
{
	double p[2];
	goal_of(m, m->cmd, p);
	int k = (!isfinite(p[0]) || p[0] < 0.0 || p[0] > m->cfg.sp_max_pa[0]) ? 0 : 1;
	r->reply = PROTO_REPLY_PRESSURE_LIMIT;
	why(r,
	    "supply %d of %.1f kPa is outside 0..%.1f kPa ([limits] reg%d_max_pa); "
	    "command a lower pressure or raise the limit",
	    k + 1, p[k] / 1e3, m->cfg.sp_max_pa[k] / 1e3, k + 1);
}

static void a_reject_not_in_fault(struct mode *m, struct mode_result *r)
{
	(void)m;
	r->reply = PROTO_REPLY_NOT_IN_FAULT;
	why(r, "reset ignored: not in FAULT");
}

static void a_reject_in_fault(struct mode *m, struct mode_result *r)
{
	r->reply = PROTO_REPLY_IN_FAULT;
	why(r, "%s",
	    m->reset_ok || m->cmd ? "in FAULT: send a reset command first"
				  : "reset refused: a node is still lost or the bus "
				    "is down; fix it, then reset again");
}

static void a_reject_busy(struct mode *m, struct mode_result *r)
{
	(void)m;
	r->reply = PROTO_REPLY_BUSY;
	why(r, "stopping: no commands accepted");
}

static void a_start_ramp(struct mode *m, struct mode_result *r)
{
	const struct mode_cmd *c = m->cmd;
	m->relost = false;
	/* A new target mid-ramp ramps on from the last tick; from rest, from
	 * the command. */
	if (m->st != MODE_S_RAMPING)
		m->t_ramp = m->t;
	m->from = mode_reported(m);
	m->target = c->mode;
	m->law = resolve_law(m, c);
	goal_of(m, c, m->goal_pa);
	m->offset_pa = 0.0;
	m->pstate = PROTO_STATE_RAMPING;
	m->attempt = 1;
	m->match_n = 0;
	r->reply = PROTO_REPLY_ACCEPTED;
	why(r, "%s -> %s%s%s: ramping to %.1f / %.1f kPa at %.0f kPa/s", mode_state_name(m->from),
	    mode_state_name(m->target), m->target == PROTO_MODE_AUTOVIBRATION ? ":" : "",
	    m->target == PROTO_MODE_AUTOVIBRATION ? law_str(m->law) : "", m->goal_pa[0] / 1e3,
	    m->goal_pa[1] / 1e3, m->cfg.ramp_pa_s / 1e3);
}

static void a_confirm_start(struct mode *m, struct mode_result *r)
{
	(void)r;
	m->t_confirm = m->t;
	m->pstate = PROTO_STATE_CONFIRMING;
	m->match_n = 0;
}

static void a_settle(struct mode *m, struct mode_result *r)
{
	m->pstate = PROTO_STATE_CONFIRMED;
	m->lost = false;
	m->relost = false;
	why(r, "%s confirmed %.2f s after the ramp (attempt %u)", mode_state_name(m->target),
	    m->t - m->t_confirm + (m->attempt - 1) * m->cfg.confirm_timeout_s, m->attempt);
}

/* The last attempt: the target's supplies sent again and the confirmation
 * timer restarted (a timeout after this one is CONFIRM_TIMEOUT). */
static void second_attempt(struct mode *m, struct mode_result *r)
{
	m->attempt = 2;
	m->t_confirm = m->t;
	m->pstate = PROTO_STATE_RETRYING;
	m->match_n = 0;
	for (int k = 0; k < 2; k++)
		m->sp_pa[k] = m->goal_pa[k];
	r->sp_changed = true;
}

static void a_retry(struct mode *m, struct mode_result *r)
{
	second_attempt(m, r);
	why(r, "%s not confirmed within %.1f s: set points re-applied, retrying once",
	    mode_state_name(m->target), m->cfg.confirm_timeout_s);
}

/* The regime of a held mode is gone: treat it as a failed first attempt.
 * The configured supplies are the ones known to give the regime, so they
 * are re-applied (a hold offset is dropped) and the measures get one more
 * confirm_timeout_s before CONFIRM_TIMEOUT. */
static void a_lost(struct mode *m, struct mode_result *r)
{
	uint8_t want = mode_regime_of(m->target, m->law);
	why(r,
	    "%s lost: the measures show %s instead of %s for %.1f s; supplies re-applied, "
	    "waiting %.1f s for it to come back (RETRYING)",
	    mode_state_name(m->target), proto_regime_name(m->seen_rg), proto_regime_name(want),
	    m->t - m->lost_t0, m->cfg.confirm_timeout_s);
	second_attempt(m, r);
	m->lost = false;
	m->relost = true;
	m->offset_pa = 0.0;
}

static void a_raise_confirm(struct mode *m, struct mode_result *r)
{
	r->fault |= PROTO_FAULT_CONFIRM_TIMEOUT;
	why(r,
	    "%s%s%s %s %.1f s): %s; check the supplies in [modes] against `vibro-plant map` for "
	    "this rig",
	    mode_state_name(m->target), m->target == PROTO_MODE_AUTOVIBRATION ? ":" : "",
	    m->target == PROTO_MODE_AUTOVIBRATION ? law_str(m->law) : "",
	    m->relost ? "lost and not back (waited" : "not confirmed after a retry (2 x",
	    m->cfg.confirm_timeout_s,
	    m->seen_n == 0   ? "no measures from the observer"
	    : !m->seen_valid ? "the observer's measures were not valid"
			     : proto_regime_name(m->seen_rg));
}

static void to_zero(struct mode *m, struct mode_result *r)
{
	for (int k = 0; k < 2; k++)
		m->sp_pa[k] = m->goal_pa[k] = 0.0;
	m->offset_pa = 0.0;
	m->target = PROTO_MODE_IDLE;
	m->law = PROTO_LAW_DEFAULT;
	m->pstate = PROTO_STATE_STEADY;
	r->sp_changed = true;
}

static void a_safe(struct mode *m, struct mode_result *r)
{
	to_zero(m, r);
}

static void a_reset(struct mode *m, struct mode_result *r)
{
	to_zero(m, r);
	r->reply = PROTO_REPLY_ACCEPTED;
	why(r, "fault reset: IDLE");
}

static void a_stop(struct mode *m, struct mode_result *r)
{
	to_zero(m, r);
}

/* ---- the table ------------------------------------------------------------------- */

#define G(f)   f, #f
#define A(f)   f, #f
#define ALWAYS NULL, "-"
#define NONE   NULL, "-"

/* Rows are tried in order; the first whose from-set, event and guard match
 * is taken.  A (state, event) pair without a row is ignored (commands still
 * get a reply: see mode_event). */
const struct mode_row mode_table[] = {
	{ LIVE, MODE_EV_SET, G(g_bad_cmd), MODE_TO_SAME, A(a_reject_unknown),
	  "mode out of range, a law for a mode without one, or an override for idle: "
	  "UNKNOWN_CMD" },
	{ LIVE, MODE_EV_SET, G(g_law_unreachable), MODE_TO_SAME, A(a_reject_law),
	  "law the configured rig cannot show (non-harmonic needs lk1 != lk2): "
	  "LAW_UNREACHABLE, reason logged" },
	{ LIVE, MODE_EV_SET, G(g_over_limit), MODE_TO_SAME, A(a_reject_pressure),
	  "a supply (configured or override) above the regulator's limit: PRESSURE_LIMIT" },
	{ LIVE, MODE_EV_SET, ALWAYS, MODE_S_RAMPING, A(a_start_ramp),
	  "accepted: ramp both set points from where they are toward the target's supplies" },
	{ LIVE, MODE_EV_RESET, ALWAYS, MODE_TO_SAME, A(a_reject_not_in_fault),
	  "reset outside FAULT: NOT_IN_FAULT" },
	{ BIT(MODE_S_RAMPING), MODE_EV_RAMP_DONE, ALWAYS, MODE_S_CONFIRMING, A(a_confirm_start),
	  "set points at the target: start the confirmation timer" },
	{ BIT(MODE_S_CONFIRMING), MODE_EV_CONFIRMED, ALWAYS, MODE_TO_TARGET, A(a_settle),
	  "the measures show the target regime: hold the target mode" },
	{ BIT(MODE_S_CONFIRMING), MODE_EV_TIMEOUT, G(g_first_attempt), MODE_S_CONFIRMING,
	  A(a_retry), "first timeout: re-apply the set points, wait once more (RETRYING)" },
	{ BIT(MODE_S_CONFIRMING), MODE_EV_TIMEOUT, ALWAYS, MODE_TO_SAME, A(a_raise_confirm),
	  "second timeout: report CONFIRM_TIMEOUT with the regime seen (the caller faults)" },
	{ HELD & ~BIT(MODE_S_IDLE), MODE_EV_LOST, ALWAYS, MODE_S_CONFIRMING, A(a_lost),
	  "a confirmed regime contradicted by the measures for lost_s: supplies re-applied, "
	  "confirm once more (RETRYING), else CONFIRM_TIMEOUT" },
	{ LIVE | BIT(MODE_S_FAULT), MODE_EV_FAULT, ALWAYS, MODE_S_FAULT, A(a_safe),
	  "any fault: both set points 0 and vent, in the same call" },
	{ BIT(MODE_S_FAULT), MODE_EV_RESET, G(g_reset_ok), MODE_S_IDLE, A(a_reset),
	  "reset with every node back and the bus up: IDLE" },
	{ BIT(MODE_S_FAULT), MODE_EV_RESET, ALWAYS, MODE_TO_SAME, A(a_reject_in_fault),
	  "reset while a cause persists: IN_FAULT" },
	{ BIT(MODE_S_FAULT), MODE_EV_SET, ALWAYS, MODE_TO_SAME, A(a_reject_in_fault),
	  "mode command in FAULT: IN_FAULT (only reset leaves it)" },
	{ LIVE | BIT(MODE_S_FAULT), MODE_EV_STOP, ALWAYS, MODE_S_STOPPING, A(a_stop),
	  "safe stop: both set points 0, wait for the vent" },
	{ BIT(MODE_S_STOPPING), MODE_EV_SET, ALWAYS, MODE_TO_SAME, A(a_reject_busy),
	  "stopping: BUSY" },
	{ BIT(MODE_S_STOPPING), MODE_EV_RESET, ALWAYS, MODE_TO_SAME, A(a_reject_busy),
	  "stopping: BUSY" },
	{ BIT(MODE_S_STOPPING), MODE_EV_FAULT, ALWAYS, MODE_TO_SAME, NONE,
	  "stopping already: set points stay 0 (the caller latches the bits)" },
};
const unsigned mode_table_len = sizeof(mode_table) / sizeof(mode_table[0]);

/* ---- engine ---------------------------------------------------------------------- */

static bool cfg_ok(const struct mode_cfg *cfg)
{
	return cfg && cfg->ramp_pa_s > 0 && cfg->confirm_timeout_s > 0 && cfg->confirm_n > 0 &&
	       cfg->track_time_s > 0 && cfg->track_tol_pa > 0 && cfg->band_frac >= 0 &&
	       cfg->band_frac < 1 && cfg->lost_s > 0 &&
	       (cfg->default_law == PROTO_LAW_HARMONIC ||
		cfg->default_law == PROTO_LAW_NON_HARMONIC);
}

int mode_reconfigure(struct mode *m, const struct mode_cfg *cfg)
{
	if (!m || !cfg_ok(cfg))
		return -EINVAL;
	m->cfg = *cfg;
	return 0;
}

int mode_init(struct mode *m, const struct mode_cfg *cfg, double t)
{
	if (!m || !cfg_ok(cfg))
		return -EINVAL;
	memset(m, 0, sizeof(*m));
	m->cfg = *cfg;
	m->st = MODE_S_IDLE;
	m->from = m->target = PROTO_MODE_IDLE;
	m->pstate = PROTO_STATE_STEADY;
	m->t = t;
	return 0;
}

static void snapshot(const struct mode *m, uint8_t s[4])
{
	s[0] = mode_reported(m);
	s[1] = m->target;
	s[2] = m->law;
	s[3] = m->pstate;
}

static int dispatch(struct mode *m, enum mode_event ev, struct mode_result *r)
{
	uint8_t before[4], after[4];
	snapshot(m, before);
	for (unsigned i = 0; i < mode_table_len; i++) {
		const struct mode_row *row = &mode_table[i];
		if (row->event != ev || !(row->from & BIT(m->st)))
			continue;
		if (row->guard && !row->guard(m))
			continue;
		if (row->action)
			row->action(m, r);
		if (row->to == MODE_TO_TARGET)
			m->st = m->target;
		else if (row->to != MODE_TO_SAME)
			m->st = (uint8_t)row->to;
		r->row = (int)i;
		snapshot(m, after);
		if (memcmp(before, after, sizeof(before)) != 0)
			r->changed = true;
		return (int)i;
	}
	return -1;
}

int mode_event(struct mode *m, enum mode_event ev, const struct mode_cmd *cmd, bool reset_ok,
	       double t, struct mode_result *r)
{
	if (t > m->t)
		m->t = t;
	r->row = -1;
	m->cmd = cmd;
	m->reset_ok = reset_ok;
	int row = dispatch(m, ev, r);
	m->cmd = NULL;
	m->reset_ok = false;
	if (row < 0 && (ev == MODE_EV_SET || ev == MODE_EV_RESET)) {
		/* No row for a command cannot happen with the table above (every
		 * state has SET and RESET rows); answer rather than stay silent. */
		r->reply = PROTO_REPLY_UNKNOWN_CMD;
		why(r, "command not valid in state %s", mode_state_name(m->st));
	}
	return row;
}

static double toward(double x, double goal, double step)
{
	return x < goal ? fmin(goal, x + step) : fmax(goal, x - step);
}

static void track_monitor(struct mode *m, const struct mode_regs *regs, struct mode_result *r)
{
	static const uint32_t bit[2] = { PROTO_FAULT_TRACK_REG1, PROTO_FAULT_TRACK_REG2 };
	if (m->st == MODE_S_FAULT || m->st == MODE_S_STOPPING)
		return;
	for (int k = 0; k < 2; k++) {
		bool out = regs && regs->fresh[k] &&
			   fabs(regs->actual_pa[k] - m->sp_pa[k]) > m->cfg.track_tol_pa;
		if (!out) {
			m->track_out[k] = false;
			continue;
		}
		if (!m->track_out[k]) {
			m->track_out[k] = true;
			m->track_t0[k] = m->t;
		}
		if (m->t - m->track_t0[k] >= m->cfg.track_time_s) {
			r->fault |= bit[k];
			why(r,
			    "regulator %d does not follow its set point: actual %.1f kPa, set "
			    "point %.1f kPa, off by more than %.1f kPa for %.2f s; check its "
			    "supply "
			    "line and [limits] track_tol_pa",
			    k + 1, regs->actual_pa[k] / 1e3, m->sp_pa[k] / 1e3,
			    m->cfg.track_tol_pa / 1e3, m->t - m->track_t0[k]);
		}
	}
}

void mode_tick(struct mode *m, const struct mode_regs *regs, double t, struct mode_result *r)
{
	/* The ramp keeps its own clock: m->t also moves with the measures and
	 * commands, and a tick whose measures came first (core.c observes,
	 * then ticks the modes) ramped by nothing.  A daemon ticking late
	 * (a starved guest: 0.2-0.4 s apart) then ramped at a third of
	 * ramp_pa_s. */
	double dt = t > m->t_ramp ? t - m->t_ramp : 0.0;
	m->t_ramp = t > m->t_ramp ? t : m->t_ramp;
	m->t = t > m->t ? t : m->t;
	if (m->st == MODE_S_RAMPING) {
		for (int k = 0; k < 2; k++) {
			double n = toward(m->sp_pa[k], m->goal_pa[k], m->cfg.ramp_pa_s * dt);
			if (n != m->sp_pa[k])
				r->sp_changed = true;
			m->sp_pa[k] = n;
		}
		if (m->sp_pa[0] == m->goal_pa[0] && m->sp_pa[1] == m->goal_pa[1])
			dispatch(m, MODE_EV_RAMP_DONE, r);
	}
	if (m->st == MODE_S_CONFIRMING) {
		/* IDLE is the safe state: the regulators' own vented reading
		 * confirms it, so reaching it never depends on the observer. */
		if (m->target == PROTO_MODE_IDLE && regs && regs->fresh[0] && regs->fresh[1] &&
		    regs->actual_pa[0] <= m->cfg.vent_tol_pa &&
		    regs->actual_pa[1] <= m->cfg.vent_tol_pa)
			dispatch(m, MODE_EV_CONFIRMED, r);
		else if (m->t - m->t_confirm >= m->cfg.confirm_timeout_s)
			dispatch(m, MODE_EV_TIMEOUT, r);
	}
	track_monitor(m, regs, r);
}

/* A confirmed mode (IDLE has its own check, the regulators' vent) is
 * watched by every valid measure: one that shows the target's regime clears
 * the watch, one that does not starts or continues it.  Invalid measures
 * neither clear nor extend it: the observer re-converging is not a loss. */
static void watch_held(struct mode *m, const struct mode_measures *ms, struct mode_result *r)
{
	uint8_t want = mode_regime_of(m->target, m->law);
	if (m->st > MODE_S_AIR_CUSHION_HIGH || m->st == MODE_S_IDLE || want == PROTO_RG_UNKNOWN ||
	    !ms->valid || ms->observer_fault)
		return;
	if (ms->regime == want) {
		m->lost = false;
		return;
	}
	if (!m->lost) {
		m->lost = true;
		m->lost_t0 = m->t;
	}
	if (m->t - m->lost_t0 >= m->cfg.lost_s)
		dispatch(m, MODE_EV_LOST, r);
}

void mode_on_measures(struct mode *m, const struct mode_measures *ms, double t,
		      struct mode_result *r)
{
	static const uint32_t over[2] = { PROTO_FAULT_OVERPRESSURE1, PROTO_FAULT_OVERPRESSURE2 };
	if (t > m->t)
		m->t = t;
	m->seen_n++;
	m->seen_valid = ms->valid;
	m->seen_rg = ms->regime;
	if (ms->observer_fault) {
		r->fault |= PROTO_FAULT_OBSERVER;
		why(r, "observer fault: %s", ms->why[0] ? ms->why : "no reason given");
	}
	for (int k = 0; k < 2; k++)
		if (ms->pk_valid && ms->pk_pa[k] > m->cfg.overpressure_pa[k]) {
			r->fault |= over[k];
			why(r,
			    "estimated chamber pressure P_k%d = %.1f kPa above [limits] "
			    "pk%d_max_pa "
			    "= %.1f kPa",
			    k + 1, ms->pk_pa[k] / 1e3, k + 1, m->cfg.overpressure_pa[k] / 1e3);
		}
	if (m->st != MODE_S_CONFIRMING) {
		watch_held(m, ms, r);
		return;
	}
	if (ms->valid && !ms->observer_fault && ms->regime == mode_regime_of(m->target, m->law)) {
		if (++m->match_n >= m->cfg.confirm_n)
			dispatch(m, MODE_EV_CONFIRMED, r);
	} else {
		m->match_n = 0;
	}
}

static void band_of(const struct mode *m, int k, double *lo, double *hi)
{
	double g = m->goal_pa[k];
	*lo = fmax(0.0, g * (1.0 - m->cfg.band_frac));
	*hi = fmin(m->cfg.sp_max_pa[k], g * (1.0 + m->cfg.band_frac));
}

int mode_offset_band(const struct mode *m, double *lo, double *hi)
{
	if (!mode_holding(m))
		return -EINVAL;
	*lo = -INFINITY;
	*hi = INFINITY;
	for (int k = 0; k < 2; k++) {
		double a, b;
		band_of(m, k, &a, &b);
		*lo = fmax(*lo, a - m->goal_pa[k]);
		*hi = fmin(*hi, b - m->goal_pa[k]);
	}
	if (*lo > 0)
		*lo = 0;
	if (*hi < 0)
		*hi = 0;
	return 0;
}

int mode_set_offset(struct mode *m, double offset_pa, struct mode_result *r)
{
	if (!mode_holding(m) || !isfinite(offset_pa))
		return -EINVAL;
	m->offset_pa = offset_pa;
	for (int k = 0; k < 2; k++) {
		double lo, hi;
		band_of(m, k, &lo, &hi);
		double p = fmin(hi, fmax(lo, m->goal_pa[k] + offset_pa));
		if (p != m->sp_pa[k])
			r->sp_changed = true;
		m->sp_pa[k] = p;
	}
	return 0;
}

uint8_t mode_reported(const struct mode *m)
{
	return m->st == MODE_S_CONFIRMING ? PROTO_MODE_RAMPING : m->st;
}

uint16_t mode_control_word(const struct mode *m)
{
	bool live = m->st != MODE_S_FAULT && m->st != MODE_S_STOPPING;
	return live && (m->sp_pa[0] > 0.0 || m->sp_pa[1] > 0.0) ? PROTO_CW_ENABLE : PROTO_CW_VENT;
}

bool mode_holding(const struct mode *m)
{
	return m->st == MODE_S_AUTOVIBRATION;
}

uint8_t mode_regime_of(uint8_t mode, uint8_t law)
{
	switch (mode) {
	case PROTO_MODE_IDLE:
		return PROTO_RG_REST;
	case PROTO_MODE_AIR_CUSHION:
	case PROTO_MODE_AIR_CUSHION_HIGH:
		return PROTO_RG_AIR_CUSHION;
	case PROTO_MODE_AUTOVIBRATION:
		return law == PROTO_LAW_NON_HARMONIC ? PROTO_RG_NON_HARMONIC : PROTO_RG_HARMONIC;
	case PROTO_MODE_PULSATING:
		return PROTO_RG_PULSATING;
	default:
		return PROTO_RG_UNKNOWN;
	}
}

const char *mode_state_name(uint8_t st)
{
	/* The first eight states are the bus's modes (mode.h). */
	if (st == MODE_S_CONFIRMING)
		return "CONFIRMING";
	return proto_mode_name(st);
}

const char *mode_event_name(uint8_t ev)
{
	static const char *const n[MODE_EV_COUNT] = { "SET",	 "RESET", "RAMP_DONE", "CONFIRMED",
						      "TIMEOUT", "FAULT", "STOP",      "LOST" };
	return ev < MODE_EV_COUNT ? n[ev] : "?";
}

double mode_setpoint(const struct mode *m, int k)
{
	return m->sp_pa[k ? 1 : 0];
}

/* The states in which the supplies are (being) shut and nothing is asked of
 * the observer: the ones a fault, a stop or a vent leaves the rig in. */
#define RESTING_STATES (BIT(MODE_S_IDLE) | BIT(MODE_S_FAULT) | BIT(MODE_S_STOPPING))

bool mode_resting(const struct mode *m)
{
	return (RESTING_STATES & BIT(m->st)) != 0;
}

bool mode_in_fault(const struct mode *m)
{
	return m->st == MODE_S_FAULT;
}

bool mode_stopping(const struct mode *m)
{
	return m->st == MODE_S_STOPPING;
}

bool mode_ramping(const struct mode *m)
{
	return m->st == MODE_S_RAMPING;
}

struct mode_view mode_view(const struct mode *m)
{
	return (struct mode_view){ .mode = mode_reported(m),
				   .target = m->target,
				   .law = m->law,
				   .pstate = m->pstate,
				   .sp_pa = { m->sp_pa[0], m->sp_pa[1] },
				   .control = mode_control_word(m) };
}
