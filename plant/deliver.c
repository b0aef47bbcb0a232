/* deliver.c — receive times of frames regrouped as an adapter would (deliver.h). */
#include "plant/deliver.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int plant_deliver_parse(const char *spec, struct plant_deliver_cfg *cfg, const char **why)
{
	char *end;
	*why = NULL;
	if (!strcmp(spec, "none")) {
		cfg->burst_s = cfg->jitter_s = 0.0;
		return 0;
	}
	int burst = !strncmp(spec, "burst=", 6), jit = !strncmp(spec, "jitter=", 7);
	if (!burst && !jit) {
		*why = "expected burst=MS, jitter=MS or none";
		return -EINVAL;
	}
	const char *v = spec + (burst ? 6 : 7);
	double ms = strtod(v, &end);
	if (end == v || *end || !(ms >= 0.0 && ms <= 1000.0)) {
		*why = "the time is in milliseconds, 0..1000";
		return -EINVAL;
	}
	*(burst ? &cfg->burst_s : &cfg->jitter_s) = ms * 1e-3;
	return 0;
}

void plant_deliver_init(struct plant_deliver *d, const struct plant_deliver_cfg *cfg, uint64_t seed)
{
	memset(d, 0, sizeof(*d));
	d->cfg = *cfg;
	d->last_rx = -INFINITY;
	d->rng = seed ? seed : 1;
}

static double uniform(struct plant_deliver *d)
{
	d->rng ^= d->rng << 13;
	d->rng ^= d->rng >> 7;
	d->rng ^= d->rng << 17;
	return (double)(d->rng >> 11) * 0x1.0p-53;
}

double plant_deliver_rx(struct plant_deliver *d, double t_sent)
{
	double rx = t_sent;
	if (d->cfg.jitter_s > 0.0)
		rx += d->cfg.jitter_s * uniform(d);
	/* The grid in whole bursts with a nanosecond of slack: a frame sent on
	 * a boundary (times are sums of binary steps) is handed over there. */
	if (d->cfg.burst_s > 0.0)
		rx = ceil(rx / d->cfg.burst_s - 1e-6) * d->cfg.burst_s;
	if (rx < d->last_rx)
		rx = d->last_rx;
	d->last_rx = rx;
	return rx;
}

void plant_deliver_name(const struct plant_deliver_cfg *cfg, char *buf, unsigned len)
{
	if (cfg->burst_s > 0 && cfg->jitter_s > 0)
		snprintf(buf, len, "%g ms bursts + %g ms jitter", cfg->burst_s * 1e3,
			 cfg->jitter_s * 1e3);
	else if (cfg->burst_s > 0)
		snprintf(buf, len, "%g ms bursts", cfg->burst_s * 1e3);
	else if (cfg->jitter_s > 0)
		snprintf(buf, len, "%g ms jitter", cfg->jitter_s * 1e3);
	else
		snprintf(buf, len, "as sent");
}
