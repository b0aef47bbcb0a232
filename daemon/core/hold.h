/* hold.h — the slow outer loop that holds a target frequency or amplitude in
 * AUTOVIBRATION by moving the supply pressures (issue 6, item 4).
 *
 * Pure: no I/O, no clock, no allocation.  One scalar PI controller whose
 * output u is a pressure offset in Pa that the mode machine adds to BOTH
 * supplies of the regime (one actuator, one target: frequency OR amplitude).
 *
 * Why a common offset: the paper (Section 4.4, Figure 15) adjusts frequency
 * and amplitude "by changing the pressure supplied to the chambers"; moving
 * both supplies together keeps the ratio P2/P1 that selects the law roughly
 * constant, so the loop does not push the rig out of its regime.
 *
 * Why so slow: the loop runs on the observer's measures (a few per second,
 * each over several vibration periods) and its closed-loop time constant tau
 * is seconds, i.e. far below the 15..400 Hz of the vibration; the measures
 * must see a settled regime after each move.  The tuning rule (hold_tune) is
 * the IMC rule for a static map y = a + b*u with a measurement delay of about
 * one update: ki = 1/(b*tau) makes the integral loop first order with time
 * constant tau, kp = kp_frac/b adds a proportional kick smaller than one
 * plant gain so a one-update delay cannot make it ring.
 *
 * Anti-windup: the integrator is clamped so that the output never asks for
 * more than [u_min, u_max] (the regime's band), and it stops integrating in
 * the direction of the saturation.  Rate limit: u moves at most rate_per_s
 * per second whatever the error, so a step of the target ramps the supplies.
 */
#ifndef VIBRO_HOLD_H
#define VIBRO_HOLD_H

#include <stdbool.h>

struct hold_cfg {
	double kp;	   /* output per unit of error (Pa/Hz or Pa/m) */
	double ki;	   /* output per unit of error and second */
	double rate_per_s; /* largest change of the output per second (Pa/s) */
	double tol;	   /* |error| below this counts as settled (Hz or m) */
	double dt_max;	   /* a gap between updates longer than this restarts the clock */
};

struct hold {
	struct hold_cfg cfg;
	double u_min, u_max; /* output band, set by hold_set_band */
	double integ;	     /* integral part of the output */
	double u;	     /* output now */
	double err;	     /* measured - target at the last update */
	double t_last;
	bool have_t;
	bool saturated; /* the output is at an edge of its band */
	bool settled;	/* |err| < tol */
};

/* Gains from the static plant gain b (dy/du: Hz/Pa or m/Pa, either sign,
 * not 0) and the wanted time constant tau_s > 0: ki = 1/(b tau),
 * kp = kp_frac/b.  Returns 0, or -EINVAL (cfg untouched). */
int hold_tune(double b, double tau_s, double kp_frac, struct hold_cfg *cfg);
/* 0, or -EINVAL when a gain is not finite, rate <= 0, tol < 0 or dt_max <= 0. */
int hold_init(struct hold *h, const struct hold_cfg *cfg);
/* Forget the integral and the clock (target changed or released); u = 0. */
void hold_reset(struct hold *h);
/* Start again from output u (integral = u), with a fresh clock: an output
 * the caller already applies, so the next update moves from there. */
void hold_restart(struct hold *h, double u);
/* The band of the output; u and the integrator are clamped into it at once.
 * Returns 0, or -EINVAL when u_min > u_max. */
int hold_set_band(struct hold *h, double u_min, double u_max);
/* One update at time t with the measured value and the target.  *u_out gets
 * the new output.  Returns 0, or -EINVAL for a non-finite input (state kept). */
int hold_update(struct hold *h, double target, double measured, double t, double *u_out);

#endif
