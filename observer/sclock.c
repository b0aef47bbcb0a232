/* sclock.c — the ADC node's sample clock mapped to host time (sclock.h). */
#include "observer/sclock.h"

#include <errno.h>
#include <math.h>
#include <string.h>

void sclock_cfg_default(struct sclock_cfg *cfg, double period)
{
	memset(cfg, 0, sizeof(*cfg));
	cfg->period = period;
	cfg->block_s = 0.5;
	cfg->step_s = 5e-3;
	/* A busy host can stall delivery for hundreds of milliseconds; only a
	 * lateness that lasts longer than that is the node's clock. */
	cfg->hold_s = 1.0;
	cfg->early_n = 3;
	cfg->max_ppm = 1000.0;
}

int sclock_init(struct sclock *c, const struct sclock_cfg *cfg)
{
	if (!c || !cfg || !(cfg->period > 0.0) || !(cfg->block_s > 0.0) || !(cfg->step_s > 0.0) ||
	    !(cfg->hold_s > 0.0) || !(cfg->max_ppm >= 0.0) || cfg->early_n == 0)
		return -EINVAL;
	memset(c, 0, sizeof(*c));
	c->cfg = *cfg;
	return 0;
}

/* Least squares through the stored minima and the current block's: offset
 * a, drift b (kept from before while there is one point only). */
static void fit(struct sclock *c, int with_cur)
{
	double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
	for (unsigned i = 0; i < c->nb; i++) {
		sx += c->bx[i];
		sy += c->by[i];
		sxx += c->bx[i] * c->bx[i];
		sxy += c->bx[i] * c->by[i];
		n += 1;
	}
	if (with_cur) {
		sx += c->cur_mx;
		sy += c->cur_my;
		sxx += c->cur_mx * c->cur_mx;
		sxy += c->cur_mx * c->cur_my;
		n += 1;
	}
	if (n < 1)
		return;
	double den = n * sxx - sx * sx, lim = c->cfg.max_ppm * 1e-6;
	/* Two points closer than a block apart say nothing about drift. */
	if (n >= 2 && den > n * n * 0.01 * c->cfg.block_s * c->cfg.block_s)
		c->b = fmin(fmax((n * sxy - sx * sy) / den, -lim), lim);
	c->a = (sy - c->b * sx) / n;
	double se = 0;
	for (unsigned i = 0; i < c->nb; i++) {
		double r = c->by[i] - c->a - c->b * c->bx[i];
		se += r * r;
	}
	c->resid = c->nb ? sqrt(se / c->nb) : 0.0;
}

/* Start again from one arrival: no minima, the drift kept. */
static void anchor(struct sclock *c, double x_abs, double d)
{
	c->x0 = x_abs;
	c->y0 = d;
	c->nb = c->ib = 0;
	c->cur_have = 1;
	c->cur_x0 = c->cur_mx = c->cur_my = 0.0;
	c->a = 0.0;
	c->resid = 0.0;
	c->late_run = 0;
	c->early_run = 0;
}

static void line_save(const struct sclock *c, struct sclock_line *l)
{
	l->x0 = c->x0;
	l->y0 = c->y0;
	memcpy(l->bx, c->bx, sizeof(l->bx));
	memcpy(l->by, c->by, sizeof(l->by));
	l->a = c->a;
	l->b = c->b;
	l->resid = c->resid;
	l->cur_x0 = c->cur_x0;
	l->cur_mx = c->cur_mx;
	l->cur_my = c->cur_my;
	l->nb = c->nb;
	l->ib = c->ib;
	l->cur_have = c->cur_have;
}

static void line_restore(struct sclock *c, const struct sclock_line *l)
{
	c->x0 = l->x0;
	c->y0 = l->y0;
	memcpy(c->bx, l->bx, sizeof(c->bx));
	memcpy(c->by, l->by, sizeof(c->by));
	c->a = l->a;
	c->b = l->b;
	c->resid = l->resid;
	c->cur_x0 = l->cur_x0;
	c->cur_mx = l->cur_mx;
	c->cur_my = l->cur_my;
	c->nb = l->nb;
	c->ib = l->ib;
	c->cur_have = l->cur_have;
	c->late_run = 0;
	c->early_run = 0;
}

/* After a silence: is this arrival (node time xa, d) back on the line of
 * before?  Then the silence was a stall of delivery whose backlog has
 * drained, and that line goes on; after hold_s of node time it never
 * will. */
static void line_back(struct sclock *c, double xa, double d)
{
	const struct sclock_line *l = &c->before;
	if (!c->before_ok)
		return;
	if (xa - c->x0 > c->cfg.hold_s) {
		c->before_ok = 0;
		return;
	}
	double r = d - l->y0 - (l->a + l->b * (xa - l->x0));
	if (fabs(r) <= c->cfg.step_s) {
		line_restore(c, l);
		c->before_ok = 0;
	}
}

/* Is the current block's minimum late against the line of the stored ones?
 * Then it is a stall of delivery (every frame of the block late), not the
 * clock: it neither joins the fit nor is stored. */
static int cur_stalled(const struct sclock *c)
{
	return c->nb >= 2 && c->cur_my - (c->a + c->b * c->cur_mx) > c->cfg.step_s;
}

static void add_point(struct sclock *c, double x, double y)
{
	if (!c->cur_have) {
		c->cur_have = 1;
		c->cur_x0 = x;
		c->cur_mx = x;
		c->cur_my = y;
	} else if (y < c->cur_my) {
		c->cur_mx = x;
		c->cur_my = y;
	}
	fit(c, 0);
	int stalled = cur_stalled(c);
	if (x - c->cur_x0 >= c->cfg.block_s) {
		if (!stalled) {
			c->bx[c->ib] = c->cur_mx;
			c->by[c->ib] = c->cur_my;
			c->ib = (c->ib + 1) % SCLOCK_NBLK;
			if (c->nb < SCLOCK_NBLK)
				c->nb++;
		}
		c->cur_have = 0;
	}
	/* The block being collected joins the fit once it has lasted half a
	 * block: until then its minimum is that of a few arrivals, up to a
	 * whole delivery delay above the edge (its first arrival's), and it
	 * pulled the line up by up to 0.8 ms at every block start under 2 ms
	 * of jitter.  Before two minima are stored it is all there is. */
	int ripe = c->nb < 2 || x - c->cur_x0 >= 0.5 * c->cfg.block_s;
	fit(c, c->cur_have && !stalled && ripe);
}

/* Once locked, is this arrival part of a step?  Early: impossible for a
 * late-only delivery, a few in a row are a step.  Late: only when it lasts. */
static int is_step(struct sclock *c, double x, double r)
{
	if (c->nb < 2)
		return 0;
	if (r < -c->cfg.step_s) {
		c->late_run = 0;
		return ++c->early_run >= c->cfg.early_n;
	}
	c->early_run = 0;
	if (r <= c->cfg.step_s) {
		c->late_run = 0;
		return 0;
	}
	if (!c->late_run) {
		c->late_run = 1;
		c->late_since = x;
	}
	return x - c->late_since >= c->cfg.hold_s;
}

int sclock_arrival(struct sclock *c, double n, double t)
{
	return sclock_arrival_seq(c, n, t, 0.0);
}

int sclock_arrival_seq(struct sclock *c, double n, double t, double wrap_n)
{
	if (!c || !isfinite(n) || !isfinite(t) || !(wrap_n >= 0.0))
		return -EINVAL;
	double xa = n * c->cfg.period, d = t - xa;
	double since = t - c->last_t;
	c->frames++;
	c->last_t = t;
	if (!c->have) {
		c->have = 1;
		c->first_t = t;
		c->first_x = xa;
		anchor(c, xa, d);
		c->last_x = 0.0;
		return 0;
	}
	/* Host time says the counter may have wrapped: n is only known up to
	 * whole counter periods, and no line through the instants before
	 * places it.  (A stall of delivery whose backlog then arrives looks
	 * the same; the minima of the new block bring the line down to the
	 * edge again as the backlog drains.) */
	if (wrap_n > 0.0 && since > 0.5 * wrap_n * c->cfg.period) {
		c->gaps++;
		/* Only a line that placed instants is worth going back to. */
		c->before_ok = c->nb >= 2;
		line_save(c, &c->before);
		anchor(c, xa, d);
		c->last_x = 0.0;
		c->last_late = 0.0;
		return 2;
	}
	line_back(c, xa, d);
	double x = xa - c->x0, y = d - c->y0;
	double r = y - (c->a + c->b * x);
	c->last_x = x;
	c->last_late = r;
	if (is_step(c, x, r)) {
		c->steps++;
		c->before_ok = 0;
		anchor(c, xa, d);
		c->last_x = 0.0;
		c->last_late = 0.0;
		return 1;
	}
	/* A step candidate is not trusted as a minimum. */
	if (r < -c->cfg.step_s && c->nb >= 2)
		return 0;
	add_point(c, x, y);
	c->last_late = y - (c->a + c->b * x);
	return 0;
}

double sclock_host(const struct sclock *c, double n)
{
	double xa = n * c->cfg.period;
	return xa + c->y0 + c->a + c->b * (xa - c->x0);
}

void sclock_get(const struct sclock *c, struct sclock_state *s)
{
	memset(s, 0, sizeof(*s));
	if (!c->have)
		return;
	s->locked = c->nb >= 2;
	s->offset_s = c->y0 + c->a + c->b * c->last_x - (c->first_t - c->first_x);
	s->drift_ppm = (1.0 / (1.0 + c->b) - 1.0) * 1e6;
	s->late_s = c->last_late;
	s->resid_s = c->resid;
	s->steps = c->steps;
	s->gaps = c->gaps;
	s->frames = c->frames;
}
