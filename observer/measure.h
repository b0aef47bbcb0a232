/* measure.h — online signal measures for the mode machine (issue 5, item 3).
 *
 * O(1) work per sample (plus O(MEAS_NCYC) once per cycle), fixed-size
 * state, no allocation.  Input: the lift of each element [m] at the sample
 * rate (the observer's estimate, or the truth in tests).  Per element:
 *
 *  - a Schmitt-trigger crossing tracker around the mid-level of the last
 *    cycle, hysteresis a fraction of its half peak-to-peak, crossing time
 *    interpolated between samples: period, frequency, amplitude (half
 *    peak-to-peak per cycle), mean lift;
 *  - Goertzel-like harmonic sums of each cycle at 1..MEAS_NH times the
 *    previous cycle's frequency (one complex rotation per harmonic per
 *    sample): THD, as observer/waveform.c's wave_thd;
 *  - a ring of the last cycles' extremes: envelope modulation depth over
 *    two-cycle windows of the last MEAS_SPAN s (as wave_am_depth) and the
 *    sustained test (newest quarter-span against the one before, as the
 *    late/early quarters of wave_analyse);
 *  - the law, with the thresholds of wave_limits_default().
 * Between the two elements: frequency ratio f1/f2 and the phase of element 1's
 * crossing relative to element 2's.
 */
#ifndef VIBRO_MEASURE_H
#define VIBRO_MEASURE_H

#include <stdint.h>

#include "observer/waveform.h"

#define MEAS_NH	  10  /* harmonics summed (THD over 2..MEAS_NH, as wave_thd) */
#define MEAS_NCYC 32  /* cycles remembered for the envelope */
#define MEAS_NF	  4   /* periods the frequency is averaged over */
#define MEAS_SPAN 1.0 /* s of cycles the envelope measures look at */
/* Period irregularity above which a sustained motion is non-harmonic (two
 * frequencies that do not lock); see tests/unit/test_measure.c for where a
 * periodic motion with noise and a quasi-periodic one fall. */
#define MEAS_IRR_MAX 0.15
/* A measured element's accelerometer must show at least this fraction of
 * the RMS acceleration a sine of the measured frequency and amplitude has
 * ((2 pi f)^2 A / sqrt 2) for its lift swing to count as motion. */
#define MEAS_ACC_SEEN 0.5

struct meas_cfg {
	double fs;		/* sample rate [Hz] */
	struct wave_limits lim; /* thresholds and frequency band, as the offline classifier */
	double hyst;		/* hysteresis as a fraction of the last half peak-to-peak */
	double hyst_min;	/* smallest hysteresis half-band [m] (noise) */
	double mean_tau;	/* time constant of the mean lift [s] */
};

struct meas_cycle {
	double max, min; /* extremes of the cycle */
	double t;	 /* its end: the interpolated upward crossing [s] */
};

struct meas_elem {
	struct meas_cfg cfg;
	double t; /* time of the current sample [s] */
	double x_prev;
	double mean;	    /* EMA of the lift */
	double level, band; /* crossing level and hysteresis half-band */
	int armed;	    /* went below level - band since the last crossing */
	double t_cross;	    /* interpolated time the level was last crossed upwards */
	double t_up;	    /* time of the last accepted upward crossing (<0: none) */
	double t_span;	    /* time of the last restart (no motion before it) */
	double period;	    /* last period [s] (0: none) */
	double cmax, cmin;  /* extremes of the cycle in progress */
	double f, a;	    /* frequency [Hz] (0: no motion), amplitude [m] */
	double thd, am;
	double irr;	      /* period irregularity over the span: (max - min) / mean */
	double acc_m, acc_ms; /* EMA of the measured acceleration and of its square */
	int acc_on;	      /* meas_elem_accel has been called: the check applies */
	int sustained;
	enum wave_law law;
	double re[MEAS_NH], im[MEAS_NH]; /* harmonic sums of the cycle in progress */
	double rot_c, rot_s;		 /* per-sample rotation of harmonic 1 */
	double zc, zs;			 /* current phase of harmonic 1 */
	unsigned nsum;			 /* samples summed this cycle */
	struct meas_cycle ring[MEAS_NCYC];
	unsigned nring, head;
	uint64_t cycles;
};

struct meas {
	struct meas_elem e[2];
	double ratio; /* f1 / f2 (0 when either is at rest) */
	double phase; /* phase lead of element 1 over element 2 [rad], [-pi, pi] */
	int locked;   /* 1 when |ratio - 1| < 2 % (synchronised, one frequency) */
};

struct meas_elem_result {
	double f, a, mean, thd, am, irr;
	double acc_rms; /* measured acceleration RMS about its mean [m/s^2] (0: none) */
	int sustained;
	enum wave_law law;
};

struct meas_result {
	struct meas_elem_result e[2];
	double ratio, phase;
	int locked;
};

int meas_cfg_default(struct meas_cfg *c, double fs);
int meas_elem_init(struct meas_elem *e, const struct meas_cfg *c);
/* One sample of lift x [m]; returns 1 when a cycle ended with it, else 0
 * (-EINVAL on a non-finite x, which is ignored). */
int meas_elem_update(struct meas_elem *e, double x);
int meas_elem_get(const struct meas_elem *e, struct meas_elem_result *r);
/* One accelerometer sample of the element [m/s^2], at the sample rate, if
 * it has one.  The lift given to meas_elem_update is an estimate, which
 * can swing where the rig does not (the observer's model in a regime of its
 * own): a swing whose acceleration the accelerometer does not show
 * (MEAS_ACC_SEEN) is then read as no motion.  0, or -EINVAL (ignored) on a
 * non-finite sample. */
int meas_elem_accel(struct meas_elem *e, double a);

int meas_init(struct meas *m, const struct meas_cfg *c);
/* One sample instant: lifts of element 1 and element 2 [m]. */
int meas_update(struct meas *m, const double x[2]);
int meas_get(const struct meas *m, struct meas_result *r);

#endif
