/* sclock.h — the ADC node's sample clock mapped to host time (issue 14).
 *
 * An ADC frame carries no time stamp, only a counter: its samples were
 * taken at node instants n = (samples so far) / channels, one sample period
 * apart on the node's own oscillator, which drifts 20-100 ppm against the
 * host's.  The host sees when each frame arrived, and arrivals are only
 * ever late (a USB adapter's latency timer, a serial adapter's bursts, a
 * busy scheduler), never early.  So the servo tracks the lower edge of
 * d(n) = arrival - n T (T the nominal period): the minimum of d over each
 * block of block_s seconds, and a least-squares line through the last
 * SCLOCK_NBLK block minima (offset and drift) that lie on the edge: those
 * within drop_s above the lower convex hull's edge at the minima's mean
 * time (a block in which no frame came on time, a busy sender or host,
 * lies above it and is left out).  host(n) = n T + line(n T).
 * When frames and the adapter's bursts are commensurate (0.75 ms frames,
 * 10 ms bursts), the minimum of a block can only say where the instants lie
 * to within a fraction of the frame spacing: that is the mapping's floor.
 *
 * A step of the node's clock: a restart the node announces (its boot-up,
 * sclock_node_restarted), or, unannounced (a counter that jumped),
 * arrivals earlier than the line (early_n in a row by more than step_s) or
 * later than it for a whole hold_s (by more than step_s each): the servo
 * then starts again from the arrival (the drift kept) and counts a step.
 * hold_s is the line's span (8 s): a sender or host starved for seconds
 * (a one-CPU emulated guest) is late for seconds and then catches up, and
 * a shorter hold took each such spell for two steps (late, then early).
 *
 * The instants come from a frame counter that wraps (8 bits on the ADC
 * node: 256 frames, about 0.19 s at 2 kHz): after a silence longer than a
 * counter period the caller's n is short by whole periods, and the
 * arrival looks late by them.  A counter's "next" frame cannot arrive more
 * than half a counter period of host time after the one before (the
 * counter is read as the smallest step forward).  A stall of delivery
 * looks the same at its first frame (the backlog's first comes late), so
 * sclock_arrival_seq watches the pace: a backlog comes faster than the
 * node makes it and, drained, lands back on the line (nothing restarts);
 * frames at the node's pace that stay late for 5 step_s are a wrapped
 * counter, and the mapping starts again from the arrival (the drift
 * kept, counted as a gap, not a step).  Meanwhile the instants stay on
 * the line: right for a stall, late for a wrap (the estimate is stale
 * for that wait).
 * Pure C11: no I/O, no globals, fixed size, no allocation.
 */
#ifndef VIBRO_SCLOCK_H
#define VIBRO_SCLOCK_H

#include <stdint.h>

#define SCLOCK_NBLK 16 /* block minima the line is fitted through */

struct sclock_cfg {
	double period;	  /* nominal node sample period T [s] */
	double block_s;	  /* one minimum of d per block this long [s] */
	double step_s;	  /* a residual beyond this is a step candidate [s] */
	double hold_s;	  /* late by more than step_s for this long: a step [s] */
	unsigned early_n; /* early by more than step_s this many times in a row: a step */
	double max_ppm;	  /* drift estimates are clamped to +- this */
	double drop_s;	  /* a block minimum this far above the line is left out of it [s] */
};

struct sclock_state {
	int locked;	  /* 1 once two block minima give a drift */
	double offset_s;  /* host(n) - (first arrival + (n - n_first) T) at the newest n */
	double drift_ppm; /* node clock rate against the host's, +: node fast */
	double late_s;	  /* newest arrival - host(n) of its instant (delivery delay) */
	double resid_s;	  /* RMS of the block minima about the line */
	uint32_t steps;	  /* steps detected (restarts of the mapping) */
	uint32_t gaps;	  /* restarts after a silence of half a counter period */
	uint64_t frames;  /* arrivals seen */
};

struct sclock {
	struct sclock_cfg cfg;
	int have;      /* any arrival yet */
	double x0, y0; /* origin of the fit: n T and d of the anchor arrival */
	double bx[SCLOCK_NBLK], by[SCLOCK_NBLK]; /* block minima (x = n T - x0, y = d - y0) */
	unsigned char in[SCLOCK_NBLK];		 /* on the edge: fitted (select_edge) */
	unsigned nb, ib;			 /* minima stored, next slot */
	double cur_x0, cur_mx, cur_my;		 /* the block being collected: start, its minimum */
	int cur_have;
	double a, b;  /* line: y = a + b x */
	double resid; /* RMS of the minima about it */
	double last_x, last_late;
	int late_run; /* every arrival since late_since was late by > step_s */
	double late_since;
	unsigned early_run;
	double first_t, first_x; /* the first arrival ever, for offset_s */
	double last_t;		 /* host time of the newest arrival */
	int restarted;		 /* sclock_node_restarted: anchor at the next arrival */
	int pend;		 /* after a silence: stall or wrap, the pace will say */
	double pend_t, pend_x;	 /* the first arrival after it: host time, node time */
	uint32_t steps, gaps;
	uint64_t frames;
};

/* Defaults for a node of nominal period T: 0.5 s blocks (an 8 s line), 5 ms steps held
 * 8 s, 3 early arrivals, +-1000 ppm, minima 1 ms above the line left out. */
void sclock_cfg_default(struct sclock_cfg *cfg, double period);
/* 0, or -EINVAL for a bad configuration. */
int sclock_init(struct sclock *c, const struct sclock_cfg *cfg);
/* The frame whose newest sample is node instant n arrived at host time t.
 * Returns 1 when this arrival was taken as a step (the mapping restarted
 * from it), 0 otherwise, -EINVAL for a non-finite input. */
int sclock_arrival(struct sclock *c, double n, double t);
/* The same for an n counted from a frame counter that wraps every wrap_n
 * instants (0: it does not wrap, as sclock_arrival): after an arrival more
 * than wrap_n / 2 periods of host time after the one before, returns 2
 * when the pace shows the counter wrapped and the mapping restarts. */
int sclock_arrival_seq(struct sclock *c, double n, double t, double wrap_n);
/* The node said it restarted (its boot-up): its counter and sample clock
 * start again, so the next arrival starts the mapping again (the drift
 * kept: the same oscillator), counted as a step. */
void sclock_node_restarted(struct sclock *c);
/* Host time of node instant n (extrapolated past the newest). */
double sclock_host(const struct sclock *c, double n);
void sclock_get(const struct sclock *c, struct sclock_state *s);

#endif
