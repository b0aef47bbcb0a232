/* record.c — batch run of the plant's nodes into a candump log (record.h). */
#include "plant/record.h"

#include <math.h>
#include <string.h>

#include "model/integrate.h"

struct rec_ctx {
	struct plant_record *r;
	struct plant_deliver dl;
	int err;
};

static void log_frame(void *ctx, double t, const struct canfd_frame *f, bool fd)
{
	struct rec_ctx *c = ctx;
	struct proto_candump rec = { .has_time = true, .fd = fd, .frame = *f };
	char line[320];
	if (!c->r->candump)
		return;
	/* Whole microseconds from an integer base, so the log is the same on
	 * every machine for the same run. */
	int64_t us = llround((c->r->t0_unix + plant_deliver_rx(&c->dl, t)) * 1e6);
	rec.sec = us / 1000000;
	rec.usec = (int32_t)(us % 1000000);
	snprintf(rec.iface, sizeof(rec.iface), "%s", c->r->iface ? c->r->iface : "vcan0");
	if (proto_candump_format(&rec, line, sizeof(line)) < 0) {
		c->err = -1;
		return;
	}
	fprintf(c->r->candump, "%s\n", line);
}

static void trace_row(FILE *f, const struct plant *pl)
{
	double u[MODEL_NU];
	plant_supply(pl, u);
	fprintf(f, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g\n", pl->t, pl->x[0],
		pl->x[1], pl->x[2], pl->x[3], pl->x[4], pl->x[5], u[0], u[1], pl->acc[0],
		pl->acc[1]);
}

static void set_supply(struct plant *pl, plant_supply_fn supply, void *ctx)
{
	double p[2];
	supply(ctx, pl->t, &p[0], &p[1]);
	for (int i = 0; i < 2; i++) {
		/* Below 1 the supply is shut: the chamber sees the atmosphere. */
		pl->reg[i].sp_pa = (fmax(p[i], 1.0) - 1.0) * MODEL_PA;
		pl->reg[i].control = PROTO_CW_ENABLE;
	}
}

int plant_record_run(struct plant_record *r, plant_supply_fn supply, void *ctx, struct plant *pl)
{
	struct rec_ctx c = { .r = r };
	struct plant_cfg cfg = r->cfg;
	plant_deliver_init(&c.dl, &r->deliver, cfg.seed + 2);
	/* Ideal regulators: one integration step of lag, no slew limit, and no
	 * master to wait for. */
	cfg.autostart = true;
	cfg.master_timeout_s = 0;
	cfg.reg_tau_s = INTEG_RT_STEP;
	cfg.reg_rate_pa_s = 1e12;
	cfg.reg_max_pa = 1e7;
	plant_init(pl, &cfg);
	if (r->trace)
		fprintf(r->trace, "t_s,x1_m,v1_mps,x2_m,v2_mps,pk1_pa,pk2_pa,p1_pa,p2_pa,"
				  "a1_mps2,a2_mps2\n");
	long steps = lround(r->duration / INTEG_RT_STEP);
	for (long k = 0; k < steps; k++) {
		set_supply(pl, supply, ctx);
		int rc = plant_advance(pl, (double)(k + 1) * INTEG_RT_STEP, log_frame, &c);
		if (rc != 0)
			return rc;
		if (r->trace)
			trace_row(r->trace, pl);
	}
	return c.err;
}
