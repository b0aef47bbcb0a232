/* target.c — see target.h. */
#include "daemon/core/target.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "protocol/proto.h"

static int tune(const struct target_cfg *cfg, uint8_t kind, struct hold *h)
{
	bool freq = kind != TARGET_AMP;
	struct hold_cfg hc = { .rate_per_s = cfg->rate_pa_s,
			       .tol = freq ? cfg->freq_tol_hz : cfg->amp_tol_m,
			       .dt_max = cfg->gap_max_s };
	double gain = freq ? cfg->freq_gain_hz_pa : cfg->amp_gain_m_pa;
	if (hold_tune(gain, cfg->tau_s, cfg->kp_frac, &hc) != 0 || hold_init(h, &hc) != 0)
		return -EINVAL;
	return 0;
}

int target_init(struct target *t, const struct target_cfg *cfg)
{
	memset(t, 0, sizeof(*t));
	t->cfg = *cfg;
	struct hold probe;
	if (tune(cfg, TARGET_AMP, &probe) != 0)
		return -EINVAL;
	return tune(cfg, TARGET_FREQ, &t->hold);
}

void target_release(struct target *t)
{
	t->kind = TARGET_NONE;
	t->value = 0.0;
	hold_reset(&t->hold);
}

uint8_t target_set(struct target *t, const struct mode *m, uint8_t kind, uint8_t chamber,
		   double value, char *why, size_t len)
{
	if (mode_in_fault(m))
		return PROTO_REPLY_IN_FAULT;
	if (mode_stopping(m))
		return PROTO_REPLY_BUSY;
	if (kind == TARGET_NONE) {
		target_release(t);
		snprintf(why, len, "target released");
		return PROTO_REPLY_ACCEPTED;
	}
	if (m->target != PROTO_MODE_AUTOVIBRATION) {
		snprintf(why, len,
			 "a frequency or amplitude target applies to autovibration only (target "
			 "mode is %s); command autovibration first",
			 proto_mode_name(m->target));
		return PROTO_REPLY_BAD_TARGET;
	}
	if (!(value > 0) || chamber > 2) {
		snprintf(why, len, "target value must be > 0 and chamber 0, 1 or 2");
		return PROTO_REPLY_BAD_TARGET;
	}
	if (tune(&t->cfg, kind, &t->hold) != 0) {
		snprintf(why, len, "hold loop tuning invalid (tau %g s); fix [hold]", t->cfg.tau_s);
		return PROTO_REPLY_BAD_TARGET;
	}
	double lo = 0, hi = 0;
	if (mode_offset_band(m, &lo, &hi) == 0)
		hold_set_band(&t->hold, lo, hi);
	/* Keep the offset already applied: a new value moves from there. */
	target_restart(t, m->offset_pa);
	hold_set_band(&t->hold, t->hold.u_min, t->hold.u_max);
	t->kind = kind;
	t->chamber = chamber;
	t->value = value;
	snprintf(why, len, "holding %s %.4g %s (chamber %u)",
		 kind == TARGET_FREQ ? "frequency" : "amplitude", value,
		 kind == TARGET_FREQ ? "Hz" : "m", chamber);
	return PROTO_REPLY_ACCEPTED;
}

void target_restart(struct target *t, double offset_pa)
{
	hold_restart(&t->hold, offset_pa);
}

static double measured(const struct target *t, const struct mode_measures *ms)
{
	const double *v = t->kind == TARGET_FREQ ? ms->f_hz : ms->a_m;
	return t->chamber == 1 ? v[0] : t->chamber == 2 ? v[1] : 0.5 * (v[0] + v[1]);
}

bool target_update(struct target *t, const struct mode *m, const struct mode_measures *ms,
		   double now, double *offset_pa)
{
	/* The outer loop runs on measures only: its rate is the observer's
	 * window rate, far below the vibration. */
	double lo, hi;
	if (t->kind == TARGET_NONE || !mode_holding(m) || !ms->valid)
		return false;
	return mode_offset_band(m, &lo, &hi) == 0 && hold_set_band(&t->hold, lo, hi) == 0 &&
	       hold_update(&t->hold, t->value, measured(t, ms), now, offset_pa) == 0;
}

bool target_active(const struct target *t)
{
	return t->kind != TARGET_NONE;
}

struct target_view target_view(const struct target *t)
{
	return (struct target_view){ .kind = t->kind,
				     .running = t->hold.have_t,
				     .err = t->hold.err,
				     .u = t->hold.u,
				     .saturated = t->hold.saturated,
				     .settled = t->hold.settled };
}
