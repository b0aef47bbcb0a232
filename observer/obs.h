/* obs.h — real-time chamber pressure observer (issue 5, items 1 and 2).
 *
 * An extended Kalman filter over the model state of model/model.h,
 * augmented with one exhaust-area scale per chamber:
 *
 *   s = (x1, v1, x2, v2, pk1, pk2, th1, th2)
 *
 * th_j [-] multiplies chamber j's exhaust gap area (a random walk): it
 * absorbs most of a wrong discharge coefficient or seat radius, the
 * mismatch that hurt the pressures most (docs/observer.md).  With element
 * 2's accelerometer only, element 1's exhaust scale could not be learnt
 * (it soaked up the link's error); its slot s[6] then carries g1, a
 * spring-rate scale of element 1 (c1 g1, preload c1 lt1 included, a
 * constant with a small prior), and element 1's unmeasured force error
 * goes into its velocity as process noise.  Inputs: absolute supply pressures
 * (from the regulators' actual values).  Measurements: the acceleration of
 * each element, z_j = dv_j/dt = f_vj(s), which depends on pk_j directly.
 *
 * Call pattern of a control core (no allocation, fixed-size state, bounded
 * cost: one RK4 prediction over the sample period, five model evaluations
 * for the Jacobian, one scalar Joseph update per channel):
 *
 *   obs_cfg_default(&cfg, &rig, fs, mask);  obs_init(&o, &cfg);
 *   on each regulator actual value:          obs_set_supply_gauge(&o, j, pa);
 *   on each ADC sample (frame order):        obs_push(&o, chan, accel);
 *     (or once per sample instant:           obs_update(&o, acc, valid_mask))
 *   on each control tick:                    obs_get(&o, &est);
 *     (or the estimate carried to the tick:  obs_pred_start/_advance/_get)
 *
 * Health: non-finite numbers, a covariance diagonal beyond its blow-up
 * limit, a windowed normalised innovation (chi^2) mean above its limit, or
 * too many gated samples in a row raise OBS_FAULT_* bits, and the filter
 * re-initialises itself from the model (rest lift, chamber pressure half-way
 * to the supply, initial covariance).  obs_get never returns a NaN.
 * Pure C11: no I/O, no globals except const tables, no allocation.
 * docs/observer.md explains the design and gives the measured figures.
 */
#ifndef VIBRO_OBS_H
#define VIBRO_OBS_H

#include <stdint.h>

#include "model/model.h"

#define OBS_NX	 8 /* estimator state dimension */
#define OBS_NCH	 2 /* accelerometer channels: 0 = element 1, 1 = element 2 */
#define OBS_TH1	 6 /* index of th1 (g1 when element 1 has no accelerometer) */
#define OBS_TH2	 7 /* index of th2 */
#define OBS_NSUB 8 /* most RK4 sub-steps per sample (fs >= 500 Hz at INTEG_RT_STEP) */

/* Fault bits (obs_estimate.faults: since the last obs_clear_faults). */
enum obs_fault {
	OBS_FAULT_NAN = 1u << 0,   /* a non-finite state, covariance or model error */
	OBS_FAULT_COV = 1u << 1,   /* covariance diagonal beyond its blow-up limit */
	OBS_FAULT_CHI2 = 1u << 2,  /* windowed innovation chi^2 mean above its limit */
	OBS_FAULT_GATED = 1u << 3, /* too many consecutive samples gated out */
	OBS_FAULT_INPUT = 1u << 4, /* a non-finite or out-of-range input was refused */
};

struct obs_cfg {
	struct model_params model; /* the observer's rig description */
	double fs;		   /* ADC sample rate per channel [Hz], 500..20000 */
	unsigned chan_mask;	   /* bit 0: element 1 accelerometer, bit 1: element 2 */
	int open_loop;		   /* 1: never correct (the open-loop baseline) */
	double sigma_acc;	   /* accelerometer noise (plus model error) [m/s^2] */
	double rel_err;		   /* relative error of the model's mechanical forces [-] */
	double q_v;		   /* process noise on each acceleration [m/s^2 / sqrt(Hz)] */
	double q_p;		   /* process noise on each dpk/dt [Pa/s / sqrt(Hz)] */
	double q_th;		   /* random walk of th_j [1 / sqrt(s)] */
	double q_thm;		   /* added to it while the exhaust is open and the element
				      moves: weight v^2 / (v^2 + v0_th^2) [1 / sqrt(s)] */
	double v0_th;		   /* velocity of half that weight [m/s] */
	double p0_c;		 /* element 1 unmeasured: initial sd of its spring-rate scale g1 */
	double q_c;		 /* and the random walk of g1 [1 / sqrt(s)] */
	double tau_f;		 /* correlation time of element 1's unmeasured force error [s] */
	double gate;		 /* innovation gate on nu^2/S (1 dof chi^2) */
	double chi2_max;	 /* fault when the windowed mean of nu^2/S exceeds this */
	double chi2_tau;	 /* time constant of that window [s] */
	unsigned gated_max;	 /* fault after this many consecutive gated samples */
	double p0_sd[OBS_NX];	 /* initial standard deviations */
	double floor_sd[OBS_NX]; /* covariance floor per state (standard deviation) */
	double ceil_sd[OBS_NX];	 /* covariance ceiling per state (clamped to it) */
	double blow_sd[OBS_NX];	 /* beyond this before clamping: fault and re-init */
};

/* What a control tick reads. */
struct obs_estimate {
	double x[MODEL_NX]; /* lifts [m], velocities [m/s], absolute pressures [Pa] */
	double pk_gauge[2]; /* pk1, pk2 gauge [Pa] (what goes on the bus) */
	double pk_sd[2];    /* their standard deviations [Pa] */
	double th[2];	    /* exhaust area scales [-] */
	double acc[2];	    /* model acceleration of each element at the estimate */
	double nis;	    /* windowed mean of nu^2/S */
	double t;	    /* filter time since obs_init [s] */
	uint32_t faults;    /* OBS_FAULT_* since obs_clear_faults */
	uint32_t reinits;   /* re-initialisations since obs_init */
	uint64_t samples;   /* sample instants processed */
	uint64_t gated;	    /* measurements rejected by the gate */
};

struct obs {
	struct obs_cfg cfg;
	double s[OBS_NX];	  /* state estimate */
	struct model_params pm;	  /* cfg.model with the exhaust scales applied */
	double A[OBS_NX][OBS_NX]; /* Jacobian of the last correction */
	int a_valid;
	double Ap[OBS_NX][OBS_NX]; /* Jacobian of the last prediction (obs_pred_advance) */
	double P[OBS_NX][OBS_NX];  /* its covariance */
	double u[MODEL_NU];	   /* absolute supply pressures [Pa] */
	double T, h;		   /* sample period, RK4 sub-step */
	unsigned nsub;		   /* RK4 sub-steps per sample */
	double t;
	double nis;	      /* windowed mean of nu^2/S */
	double nis_alpha;     /* its smoothing factor per measurement */
	unsigned gated_run;   /* consecutive gated samples */
	double pend[OBS_NCH]; /* obs_push: samples of the instant being collected */
	unsigned pend_mask;
	uint32_t faults, reinits;
	uint64_t samples, gated;
	double good[MODEL_NX]; /* last finite state, what obs_get falls back to */
};

/* The filter's estimate carried forward in time without measurements: what
 * a control tick between sample instants reads (issue 14).  The model is
 * integrated from the newest instant with the filter's own sub-step and the
 * covariance grows with the process noise, so pk_sd says how far to trust
 * it.  The filter itself is not changed; a caller keeps one obs_pred and
 * advances it tick by tick while no new instant arrives (samples and
 * reinits tell when one did). */
struct obs_pred {
	double s[OBS_NX];
	double P[OBS_NX][OBS_NX];
	double dt;	  /* how far past the filter's newest instant [s] */
	uint64_t samples; /* obs.samples it was started from */
	uint32_t reinits; /* obs.reinits it was started from */
};

/* Defaults for a rig: noise and tuning as documented in docs/observer.md. */
int obs_cfg_default(struct obs_cfg *cfg, const struct model_params *rig, double fs,
		    unsigned chan_mask);
/* 0, or -EINVAL on a bad configuration (cfg is copied). */
int obs_init(struct obs *o, const struct obs_cfg *cfg);
/* Restart from state x (NULL: the model's re-init state) with the initial
 * covariance; d = 0.  Counts nothing.  0 or -EINVAL on a non-finite x. */
int obs_reset(struct obs *o, const double x[MODEL_NX]);
/* Supply pressure of regulator j (0, 1): absolute or gauge [Pa].  A supply
 * below atmospheric is read as shut (atmospheric).  0 or -EINVAL. */
int obs_set_supply(struct obs *o, unsigned j, double p_abs);
int obs_set_supply_gauge(struct obs *o, unsigned j, double p_gauge);
/* One sample instant: predict over 1/fs, then correct with the channels in
 * valid (bits as chan_mask; 0 = predict only, e.g. for a lost frame).
 * Returns 0, or 1 when the filter faulted and re-initialised. */
int obs_update(struct obs *o, const double acc[OBS_NCH], unsigned valid);
/* One ADC sample as it comes out of a frame: collected until every channel
 * of chan_mask has arrived (or a channel repeats, or the mask's first
 * channel comes again: the ADC samples in channel order), then obs_update.  A
 * channel outside chan_mask is ignored.  Returns obs_update's result, 0
 * while collecting, -EINVAL for a bad channel. */
int obs_push(struct obs *o, unsigned chan, double accel);
/* End the instant obs_push is collecting with the channels that arrived,
 * when the others were lost (a gap in the ADC frame counter): one
 * obs_update on those.  Returns how many channels of chan_mask were
 * missing from it (0: nothing was pending, nothing done), or -EINVAL. */
int obs_flush(struct obs *o);
/* n samples of chan_mask's channels lost (a gap in the ADC frame counter,
 * frames x samples per frame): ends the instant being collected if the
 * lost samples complete it (obs_flush), and returns how many instants
 * they cover wholly, each for the caller to predict (obs_update(..., 0))
 * and measure; an instant the gap ends in is closed by obs_push.  -EINVAL
 * for a NULL o. */
long obs_gap(struct obs *o, unsigned long n);
/* The current estimate; never NaN.  0 or -EINVAL. */
int obs_get(const struct obs *o, struct obs_estimate *e);
void obs_clear_faults(struct obs *o);
/* Start a prediction at the filter's newest instant (dt = 0). */
void obs_pred_start(const struct obs *o, struct obs_pred *p);
/* Carry p forward by dt >= 0 seconds: RK4 at the filter's sub-step, the
 * covariance once per sample period.  Cost: about one filter prediction
 * (obs_update without measurement) per sample period of dt, no
 * allocation.  0, -EINVAL for a bad dt, -EDOM when the model failed (p is
 * then unusable: start again). */
int obs_pred_advance(const struct obs *o, struct obs_pred *p, double dt);
/* The same for the state only: p->P is left as it was (half the cost). */
int obs_pred_advance_state(const struct obs *o, struct obs_pred *p, double dt);
/* The prediction as an estimate (t = the filter's time + p->dt); falls back
 * to obs_get when p is not finite.  0 or -EINVAL. */
int obs_pred_get(const struct obs *o, const struct obs_pred *p, struct obs_estimate *e);
/* Model re-init state for supply u: seated, still, pk half-way to supply. */
void obs_reinit_state(const double u[MODEL_NU], double x[MODEL_NX]);

#endif
