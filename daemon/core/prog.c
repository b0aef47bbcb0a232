/* prog.c — the [program] runner (see prog.h). */
#include "daemon/core/prog.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "protocol/proto.h"

int prog_init(struct prog *p, const struct prog_cfg *cfg)
{
	if (!p || !cfg || cfg->n > PROG_MAX_STEPS)
		return -EINVAL;
	for (unsigned i = 0; i < cfg->n; i++) {
		const struct prog_step *s = &cfg->step[i];
		if (s->mode > PROTO_MODE_LAST_COMMANDABLE || s->law > PROTO_LAW_NON_HARMONIC ||
		    !(s->duration_s >= 0) || (!s->until_confirmed && !(s->duration_s > 0)))
			return -EINVAL;
	}
	memset(p, 0, sizeof(*p));
	p->cfg = *cfg;
	return 0;
}

int prog_start(struct prog *p)
{
	if (p->cfg.n == 0)
		return -ENOENT;
	p->run = PROG_RUNNING;
	p->i = 0;
	p->issued = p->confirmed = false;
	p->loops = 0;
	return 0;
}

void prog_stop(struct prog *p, const char *reason, struct prog_action *a)
{
	if (p->run != PROG_RUNNING)
		return;
	p->run = PROG_ABORTED;
	a->ended = true;
	snprintf(a->why, sizeof(a->why), "program stopped at step %u of %u (config line %u): %s",
		 p->i + 1, p->cfg.n, p->cfg.step[p->i].line, reason);
}

bool prog_running(const struct prog *p)
{
	return p->run == PROG_RUNNING;
}

static bool in_step_regime(const struct prog_step *s, const struct mode *m)
{
	if (m->st != s->mode || m->pstate != PROTO_STATE_CONFIRMED)
		return false;
	return s->mode != PROTO_MODE_AUTOVIBRATION || s->law == PROTO_LAW_DEFAULT ||
	       s->law == m->law;
}

static void issue(struct prog *p, struct prog_action *a)
{
	const struct prog_step *s = &p->cfg.step[p->i];
	memset(&a->mode, 0, sizeof(a->mode));
	a->cmd = true;
	a->mode.mode = s->mode;
	a->mode.law = s->law;
	a->target = s->freq_hz > 0 || s->amp_m > 0;
	a->freq_hz = s->freq_hz;
	a->amp_m = s->freq_hz > 0 ? 0 : s->amp_m;
	p->issued = true;
	p->confirmed = false;
}

void prog_tick(struct prog *p, const struct mode *m, double t, struct prog_action *a)
{
	if (p->run != PROG_RUNNING)
		return;
	if (m->st == MODE_S_FAULT || m->st == MODE_S_STOPPING) {
		prog_stop(p, m->st == MODE_S_FAULT ? "FAULT" : "stopping", a);
		return;
	}
	if (!p->issued) {
		issue(p, a);
		return;
	}
	const struct prog_step *s = &p->cfg.step[p->i];
	if (!p->confirmed && in_step_regime(s, m)) {
		p->confirmed = true;
		p->t_confirmed = t;
	}
	if (!p->confirmed || (!s->until_confirmed && t - p->t_confirmed < s->duration_s))
		return;
	if (++p->i >= p->cfg.n) {
		p->i = 0;
		p->loops++;
		if (!p->cfg.loop) {
			p->run = PROG_DONE;
			a->ended = true;
			snprintf(a->why, sizeof(a->why),
				 "program done: %u steps, staying in the last step's mode",
				 p->cfg.n);
			return;
		}
	}
	issue(p, a);
}
