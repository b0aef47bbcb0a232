/* record.h — a batch run of the plant's CAN nodes that writes what they
 * would have sent as a candump log, with the true state beside it.  This is
 * `vibro-plant run --candump`: the frames to replay into vibrod and the truth
 * to score its estimates against, from one simulation. */
#ifndef VIBRO_PLANT_RECORD_H
#define VIBRO_PLANT_RECORD_H

#include <stdio.h>

#include "plant/deliver.h"
#include "plant/nodes.h"

/* Supply ratios P/Pa at time t (the batch run's schedule or constants). */
typedef void (*plant_supply_fn)(void *ctx, double t, double *p1, double *p2);

struct plant_record {
	struct plant_cfg cfg;		  /* nodes: ADC rate, channels, noise, seed ... */
	double duration;		  /* simulated seconds */
	double t0_unix;			  /* timestamp of t = 0 in the log */
	const char *iface;		  /* interface name written in the log */
	FILE *candump;			  /* frames, candump -l format (may be NULL) */
	FILE *trace;			  /* true state every integration step (may be NULL) */
	struct plant_deliver_cfg deliver; /* the log's receive times regrouped */
};

/* Runs the nodes operational from t = 0 with ideal regulators that follow
 * supply() exactly.  0, or the model's negative errno. */
int plant_record_run(struct plant_record *r, plant_supply_fn supply, void *ctx, struct plant *out);

#endif
