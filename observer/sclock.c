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
	/* A busy host or sender can delay delivery for seconds; only a
	 * lateness that outlasts the whole line (SCLOCK_NBLK blocks) is taken
	 * for the node's clock.  A restart the node announces does not wait
	 * for it (sclock_node_restarted). */
	cfg->hold_s = SCLOCK_NBLK * cfg->block_s;
	cfg->early_n = 3;
	cfg->max_ppm = 1000.0;
	/* Above the scatter of a clean edge's minima (0.25 ms when 10 ms
	 * bursts and frames are commensurate, sclock.h), under step_s. */
	cfg->drop_s = 1e-3;
}

int sclock_init(struct sclock *c, const struct sclock_cfg *cfg)
{
	if (!c || !cfg || !(cfg->period > 0.0) || !(cfg->block_s > 0.0) || !(cfg->step_s > 0.0) ||
	    !(cfg->hold_s > 0.0) || !(cfg->max_ppm >= 0.0) || !(cfg->drop_s > 0.0) ||
	    cfg->early_n == 0)
		return -EINVAL;
	memset(c, 0, sizeof(*c));
	c->cfg = *cfg;
	return 0;
}

/* Least squares through the stored minima marked in c->in and, with_cur,
 * the current block's: offset a, drift b (b kept while the points span
 * too little time to say). */
static void lsq(struct sclock *c, int with_cur)
{
	double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
	for (unsigned i = 0; i < c->nb; i++)
		if (c->in[i]) {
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
}

/* Which stored minima are the edge.  Delivery is late-only, so a minimum
 * above the edge is a block in which no frame came on time (a busy sender
 * or host), not the clock: least squares through every minimum let three
 * blocks 1.5-4.5 ms late tilt the 8 s line by 250 ppm (test_sclock
 * test_starved_sender_keeps_the_drift).  The edge is the line under every
 * minimum that is highest at their mean time, the lower convex hull's edge
 * there (as Moon, Skelly and Towsley estimate clock skew from one-way
 * delays): late minima lie above it whatever their number, as long as
 * there are on-time ones on both sides of the middle.  The minima within
 * drop_s above it are fitted (least squares, for a drift less noisy than
 * one hull edge's), the others left out.  Sixteen points sorted and a
 * hull, once per stored block (0.5 s). */
static void select_edge(struct sclock *c)
{
	unsigned o[SCLOCK_NBLK], h[SCLOCK_NBLK], nh = 0;
	double xm = 0.0;
	for (unsigned k = 0; k < c->nb; k++) {
		unsigned j = k;
		for (; j > 0 && c->bx[o[j - 1]] > c->bx[k]; j--)
			o[j] = o[j - 1];
		o[j] = k;
		xm += c->bx[k] / c->nb;
		c->in[k] = 1;
	}
	if (c->nb < 3)
		return;
	/* Lower hull, monotone chain: drop a vertex the new point sees from
	 * below (a turn to the right). */
	for (unsigned q = 0; q < c->nb; q++) {
		unsigned k = o[q];
		while (nh >= 2) {
			unsigned p0 = h[nh - 2], p1 = h[nh - 1];
			double cr = (c->bx[p1] - c->bx[p0]) * (c->by[k] - c->by[p0]) -
				    (c->by[p1] - c->by[p0]) * (c->bx[k] - c->bx[p0]);
			if (cr > 0.0)
				break;
			nh--;
		}
		h[nh++] = k;
	}
	unsigned e = 0;
	while (e + 2 < nh && c->bx[h[e + 1]] < xm)
		e++;
	double dx = c->bx[h[e + 1]] - c->bx[h[e]];
	if (!(dx > 0.0))
		return;
	double sl = (c->by[h[e + 1]] - c->by[h[e]]) / dx;
	for (unsigned k = 0; k < c->nb; k++)
		c->in[k] = c->by[k] - c->by[h[e]] - sl * (c->bx[k] - c->bx[h[e]]) <= c->cfg.drop_s;
}

/* The line through the edge's minima and, once it is within drop_s of
 * their line, the current block's. */
static void fit(struct sclock *c, int with_cur)
{
	lsq(c, 0);
	int cur = with_cur && (c->nb < 2 || c->cur_my - c->a - c->b * c->cur_mx <= c->cfg.drop_s);
	if (cur)
		lsq(c, 1);
	double se = 0;
	unsigned ns = 0;
	for (unsigned i = 0; i < c->nb; i++)
		if (c->in[i]) {
			double r = c->by[i] - c->a - c->b * c->bx[i];
			se += r * r;
			ns++;
		}
	c->resid = ns ? sqrt(se / ns) : 0.0;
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
	c->last_x = 0.0;
	c->last_late = 0.0;
}

/* How long the pace of the arrivals after a silence is watched before
 * the counter is judged to have wrapped, in units of step_s (25 ms by
 * default): longer than the longest delivery burst the observer is
 * benchmarked with (10 ms, docs/observer.md 10). */
#define SCLOCK_PACE_STEPS 5.0

/* After a silence of half a counter period or more (sclock_arrival_seq):
 * a stall of delivery or a counter that wrapped.  A stall's backlog comes
 * faster than the node makes it and, drained, lands back on the line; a
 * wrapped counter's frames come at the node's pace, late by whole periods
 * for good.  Until the pace says which, the instants stay on the line (a
 * stall's are then right; a wrap's read late, so the estimate is stale
 * for the wait).  Returns 2 when the mapping restarted, 0 while waiting,
 * -1 when the arrival is back on the line. */
static int after_silence(struct sclock *c, double xa, double d, double t, double r)
{
	if (r <= c->cfg.step_s) {
		c->pend = 0;
		return -1;
	}
	double span = t - c->pend_t;
	if (span < SCLOCK_PACE_STEPS * c->cfg.step_s || xa - c->pend_x > 2.0 * span)
		return 0;
	c->pend = 0;
	c->gaps++;
	anchor(c, xa, d);
	return 2;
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
			select_edge(c);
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
	if (c->have && c->restarted) {
		c->restarted = 0;
		c->pend = 0;
		c->steps++;
		anchor(c, xa, d);
		return 1;
	}
	if (!c->have) {
		c->have = 1;
		c->first_t = t;
		c->first_x = xa;
		anchor(c, xa, d);
		return 0;
	}
	/* Host time says the counter may have wrapped: n is only known up to
	 * whole counter periods.  Without a line there is nothing to keep. */
	if (wrap_n > 0.0 && since > 0.5 * wrap_n * c->cfg.period) {
		if (c->nb < 2) {
			c->gaps++;
			anchor(c, xa, d);
			return 2;
		}
		c->pend = 1;
		c->pend_t = t;
		c->pend_x = xa;
	}
	double x = xa - c->x0, y = d - c->y0;
	double r = y - (c->a + c->b * x);
	c->last_x = x;
	c->last_late = r;
	if (c->pend) {
		int k = after_silence(c, xa, d, t, r);
		if (k >= 0)
			return k;
	}
	if (is_step(c, x, r)) {
		c->steps++;
		anchor(c, xa, d);
		return 1;
	}
	/* A step candidate is not trusted as a minimum. */
	if (r < -c->cfg.step_s && c->nb >= 2)
		return 0;
	add_point(c, x, y);
	c->last_late = y - (c->a + c->b * x);
	return 0;
}

void sclock_node_restarted(struct sclock *c)
{
	if (c && c->have)
		c->restarted = 1;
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
