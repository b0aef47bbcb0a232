/* waveform.h — offline measures of a uniformly sampled displacement signal.
 * Pure: arrays belong to the caller, nothing is allocated, no I/O. */
#ifndef VIBRO_WAVEFORM_H
#define VIBRO_WAVEFORM_H

#include <stddef.h>

enum wave_law {
	WAVE_IDLE = 0,	   /* resting on the seat, no sustained motion */
	WAVE_AIR_CUSHION,  /* lifted off the seat, steady (no sustained motion) */
	WAVE_HARMONIC,	   /* sustained, nearly sinusoidal, steady envelope */
	WAVE_NON_HARMONIC, /* sustained, periodic, strong harmonics */
	WAVE_PULSATING,	   /* sustained with a strongly modulated envelope */
};

/* Thresholds of the classifier (docs/model.md says how they were chosen). */
struct wave_limits {
	double a_min;	   /* amplitude below which there is no motion [m] */
	double lift_min;   /* mean lift above which a resting element floats [m] */
	double sustain;	   /* envelope ratio late/early above which motion is sustained */
	double thd_max;	   /* THD above which a sustained motion is non-harmonic */
	double am_max;	   /* AM depth above which a sustained motion is pulsating */
	double fmin, fmax; /* fundamental search band [Hz] */
};

struct wave_result {
	double a;      /* half peak-to-peak over the analysed segment [m] */
	double mean;   /* mean over the segment [m] */
	double f;      /* fundamental [Hz]; 0 when the motion has died out */
	double f_raw;  /* fundamental even when fading (0 if none found) */
	double thd;    /* total harmonic distortion, harmonics 2..10 over the 1st */
	double am;     /* amplitude-modulation depth (max-min)/(max+min) of the envelope */
	double trend;  /* envelope ratio: late quarter over early quarter */
	int sustained; /* 1 if the motion is sustained, 0 if fading or none */
	enum wave_law law;
};

struct wave_limits wave_limits_default(void);
const char *wave_law_name(enum wave_law law);

/* Half peak-to-peak of x[0..n). */
double wave_amplitude(const double *x, size_t n);
double wave_mean(const double *x, size_t n);

/* Fundamental frequency [Hz] of x sampled at fs, searched in [fmin, fmax] by
 * the normalised difference function (YIN) with parabolic refinement; 0 if no
 * periodicity.  work must hold n doubles. */
double wave_fundamental(const double *x, size_t n, double fs, double fmin, double fmax,
			double *work);

/* Goertzel magnitude of x at frequency f. */
double wave_goertzel(const double *x, size_t n, double fs, double f);

/* THD over a whole number of periods of f0. */
double wave_thd(const double *x, size_t n, double fs, double f0);

/* Envelope modulation depth: peak-to-peak per two periods of f0, hopped by
 * one period, as wave_envelope_depth() of that sequence.  work must hold
 * n * f0 / fs + 1 doubles (n is always enough). */
double wave_am_depth(const double *x, size_t n, double fs, double f0, double *work);

/* Modulation depth of an envelope sequence w[0..n): min(largest rise,
 * largest fall) / (hi + lo).  An envelope that goes up AND down by the same
 * amount gives the classical (hi - lo) / (hi + lo); one that only grows or
 * decays (a start-up, a supply ramp, a fading motion) gives about 0: it is
 * a trend, not a modulation.  0 for n < 3 or a zero envelope. */
double wave_envelope_depth(const double *w, size_t n);

/* Analyse the last half of x[0..n) (the whole run given by the caller).
 * work must hold n doubles.  Returns 0 or -EINVAL on bad arguments. */
int wave_analyse(const double *x, size_t n, double fs, const struct wave_limits *lim, double *work,
		 struct wave_result *r);

#endif
