/* obs_run.h — one scoring scenario of the observer against the simulated
 * plant, shared by tests/bench/obs_score.c (the whole set) and
 * tests/unit/test_obs.c (a few scenarios with the targets asserted); the
 * code is in obs_run.c, linked into both.
 *
 * The plant's CAN nodes (plant/nodes.h) run with ideal regulators as
 * in `vibro-plant run --candump`; every frame they send is decoded with the
 * project's codec, as the daemon will: regulator actual values (gauge) go to
 * obs_set_supply_gauge, ADC samples to obs_push in frame order.  The truth is
 * the plant's state at each sample instant.
 */
#ifndef VIBRO_OBS_RUN_H
#define VIBRO_OBS_RUN_H

#include <stdbool.h>
#include <stdint.h>

#include "model/model.h"
#include "observer/measure.h"
#include "observer/obs.h"
#include "observer/sclock.h"
#include "observer/tick.h"
#include "plant/deliver.h"
#include "plant/nodes.h"

struct osr_scn {
	const char *name;
	double p1, p2;	 /* supply ratios P/Pa (below 1: shut) */
	double lk1, lk2; /* chamber lengths [m], 0 = default */
	double lt1, lt2; /* tightening [m], 0 = default */
	double m1, m2;	 /* masses [kg], 0 = default */
	const char *rig; /* a rig preset (model/model_rigs.c), or NULL: the default */
	int link;	 /* 1 link on (default rig), 0 off */
	int perturb;	 /* 0: none, 1: calibrated constants, 2: and masses/radii */
	unsigned mask;	 /* accelerometer channels: 3 both, 2 working body only */
	double noise;	 /* accelerometer noise [m/s^2] */
	uint64_t seed;	 /* perturbation signs and noise */
	double t_start;	 /* observer start [s] (the plant runs from rest at 0) */
	double duration; /* plant run [s] */
	double fs;	 /* ADC rate per channel [Hz] */
	double drop;	 /* probability that a frame is lost on the way */
	struct plant_deliver_cfg deliver; /* receive times regrouped (plant/deliver.h) */
};

struct osr_result {
	double rmse[2], rmse_ol[2]; /* pk error RMS after the settling window [Pa] */
	double gauge[2];	    /* gauge supply each chamber's error is scaled by [Pa] */
	double t_conv;		    /* convergence time from the 50 %-wrong start [s] */
	double sd[2];		    /* mean filter standard deviation of pk [Pa] */
	unsigned windows, windows_ok;
	unsigned truth_agree; /* the online measures on the TRUE lift give the label */
	unsigned est_agree;   /* the estimate's law equals the online measures' on the truth */
	uint32_t faults, reinits;
	double true_law[5]; /* labelled windows per law (of the truth) */
	/* At the control ticks (OSR_TICK_HZ, from OSR_SETTLE on), against the
	 * true state at the tick: the estimate carried to the tick from the
	 * newest instant placed by the sample clock (what vibrod's ticks read),
	 * and the newest instant's estimate held (what they read before). */
	double rmse_tick[2], rmse_held[2];
	/* rmse_tick without the OSR_TAIL share of ticks with the largest
	 * errors (each chamber's own): how much of it a few ticks carry. */
	double rmse_tick_body[2];
	unsigned long ticks, stale_ticks;
	/* The most the true chamber pressure rose above the observer's supply
	 * input over the run [Pa] (the stale estimate's bound, estimate.c). */
	double over_supply[2];
	int err;
};

#define OSR_SETTLE  0.2	 /* s after the start excluded from the RMSE */
#define OSR_BLOCK   0.01 /* s: convergence is judged on blocks this long */
#define OSR_HOLD    9	 /* blocks that must follow within the band */
#define OSR_WIN	    0.25 /* s between labelled windows */
#define OSR_MAXFS   5000
#define OSR_LABEL   (2.0 * MEAS_SPAN) /* s of truth a label is taken from */
#define OSR_HIST    (3 * OSR_MAXFS)   /* truth lift history: 3 s at most */
#define OSR_TICK_HZ 1000	      /* vibrod's default control tick */
#define OSR_TRUTH   256		      /* true states kept by instant: 128 ms at 2 kHz */
#define OSR_QLEN    1024	      /* frames in flight between sent and received */
#define OSR_MAXTICK 20000	      /* ticks whose errors are kept: 20 s at 1 kHz */
#define OSR_TAIL    0.01	      /* the share of ticks rmse_tick_body leaves out */

struct osr_ctx {
	const struct osr_scn *sc;
	struct proto_config pc;
	struct plant *pl;
	struct obs ob, ol;
	struct meas ms;
	struct meas mt; /* the online measures on the true lift (what a perfect estimate gives) */
	unsigned nch;
	uint64_t nsamp; /* ADC samples of the ADC's clock, lost ones included */
	int started;
	uint64_t k0, s0; /* the first instant the filter processed, its sample count then */
	uint8_t seq;	 /* last ADC frame counter */
	int seq_valid;
	double truth[OSR_TRUTH][MODEL_NX]; /* ring of true states by sample instant */
	uint64_t instant;		   /* plant sample instants so far */
	double last_next;		   /* pl->next_sample when the last instant was counted */
	uint64_t rec_upto;		   /* instants whose truth is recorded */
	/* scoring */
	double se[2], se_ol[2], sdsum[2];
	uint64_t nse;
	double blk_se, blk_n, blk_t0, t_conv, t_in, band;
	unsigned run;
	double xh[2][OSR_HIST]; /* true lifts since the start */
	uint64_t nh;
	double next_win;
	struct osr_result *res;
	const struct osr_hooks *hk; /* never NULL inside osr_run */
	double work[OSR_HIST];	    /* wave_analyse's scratch */
	/* delivery and the tick */
	struct plant_deliver dl;
	struct {
		struct canfd_frame f;
		bool fd;
		double rx;
	} q[OSR_QLEN];
	unsigned qh, qn;
	struct sclock clk;
	struct otick tk;
	double se_tick[2], se_held[2];
	double e_tick[2][OSR_MAXTICK]; /* each tick's error, for rmse_tick_body [Pa] */
};

/* What a caller changes in a run besides its scenario; osr_run takes
 * NULL for none of it. */
struct osr_hooks {
	/* After each filter instant k at scenario time t (obs-score
	 * --horizon), with arg. */
	void (*on_instant)(void *arg, struct osr_ctx *c, uint64_t k, double t);
	void *arg;
	/* Changes the observer's tuning (obs-score's OBS_TUNE). */
	void (*tune)(struct obs_cfg *cfg);
	/* "c1 c2 ...": plant constants the observer is given exactly
	 * (obs-score's OBS_KNOW), NULL for none. */
	const char *know;
	/* Added to every tick's reach [s]: what an error of the sample
	 * clock's mapping costs. */
	double reach_offset;
};

/* The rig of Table 1 row `row` (1..4): supplies, lengths, tightening and
 * masses of both chambers, from model/model_cases.c. */
void osr_apply_row(struct osr_scn *s, int row);
/* The delivery table's run (docs/observer.md, issue 14): the default rig at
 * P1/Pa 1.75, P2/Pa 2.15 (harmonic autovibration), both accelerometers,
 * matched model (perturb 0) or +-15 % (1), frames received as deliver
 * says. */
struct osr_scn osr_deliver_scn(int perturb, double burst_ms, double jitter_ms);
/* The scenario's rig unperturbed (the observer's, with the constants of
 * `know` taken from the plant's) and perturbed (the plant's); 0 or -1. */
int osr_rigs(const struct osr_scn *sc, const char *know, struct model_params *obs_p,
	     struct model_params *pl_p);
/* Gauge supply [Pa] of a supply ratio P/Pa (0 below 1: shut). */
double osr_gauge(double ratio);
/* One scenario scored into res; 0, or the negative res->err. */
int osr_run(const struct osr_scn *sc, const struct osr_hooks *hk, struct osr_result *res);

#endif
