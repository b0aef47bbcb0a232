/* deliver.h — how a CAN adapter and a busy host hand frames over (issue 14).
 *
 * Frames leave the nodes one by one; a USB adapter hands them over per USB
 * frame or latency timer, a serial adapter in bursts, a loaded host late.
 * The model: a frame sent at t is received at t + a uniform random delay
 * of at most jitter_s, then at the next multiple of burst_s, never before
 * the frame before it (order is kept: reordering is out of scope).  One
 * function gives the receive time, so the plant on the bus (vibro-plant bus
 * --deliver), the recorded log (vibro-plant run --candump --deliver, and
 * vibro-plant regroup for any log) and obs-score regroup frames alike.
 * Pure: no I/O. */
#ifndef VIBRO_PLANT_DELIVER_H
#define VIBRO_PLANT_DELIVER_H

#include <stdint.h>

struct plant_deliver_cfg {
	double burst_s;	 /* frames received at multiples of this (0: as sent) */
	double jitter_s; /* uniform random delay up to this (0: none) */
};

struct plant_deliver {
	struct plant_deliver_cfg cfg;
	double last_rx;
	uint64_t rng;
};

/* "burst=MS", "jitter=MS" or "none" into cfg (burst and jitter can both
 * be given, one per call).  0 or -EINVAL with a reason in *why. */
int plant_deliver_parse(const char *spec, struct plant_deliver_cfg *cfg, const char **why);
void plant_deliver_init(struct plant_deliver *d, const struct plant_deliver_cfg *cfg,
			uint64_t seed);
/* Receive time of a frame sent at t_sent (times non-decreasing). */
double plant_deliver_rx(struct plant_deliver *d, double t_sent);
/* "as sent", "10 ms bursts", "2 ms jitter", "4 ms bursts + 1 ms jitter". */
void plant_deliver_name(const struct plant_deliver_cfg *cfg, char *buf, unsigned len);

#endif
