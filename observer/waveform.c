/* waveform.c — amplitude, fundamental, THD, AM depth, law classifier. */
#include "observer/waveform.h"

#include <errno.h>
#include <math.h>

struct wave_limits wave_limits_default(void)
{
	struct wave_limits l = {
		.a_min = 2e-5,
		.lift_min = 1e-4,
		.sustain = 0.9,
		.thd_max = 0.25,
		.am_max = 0.2,
		.fmin = 3.0,
		.fmax = 500.0,
	};
	return l;
}

const char *wave_law_name(enum wave_law law)
{
	switch (law) {
	case WAVE_IDLE:
		return "idle";
	case WAVE_AIR_CUSHION:
		return "air_cushion";
	case WAVE_HARMONIC:
		return "harmonic";
	case WAVE_NON_HARMONIC:
		return "non_harmonic";
	case WAVE_PULSATING:
		return "pulsating";
	}
	return "unknown";
}

double wave_amplitude(const double *x, size_t n)
{
	if (n == 0)
		return 0.0;
	double lo = x[0], hi = x[0];
	for (size_t i = 1; i < n; i++) {
		lo = fmin(lo, x[i]);
		hi = fmax(hi, x[i]);
	}
	return 0.5 * (hi - lo);
}

double wave_mean(const double *x, size_t n)
{
	double s = 0.0;
	for (size_t i = 0; i < n; i++)
		s += x[i];
	return n ? s / (double)n : 0.0;
}

/* Cumulative-mean-normalised difference d'(tau) into work[0..tmax]. */
static void yin_cmnd(const double *x, size_t n, size_t tmax, double *work)
{
	size_t w = n - tmax;
	double run = 0.0;
	work[0] = 1.0;
	for (size_t tau = 1; tau <= tmax; tau++) {
		double d = 0.0;
		for (size_t i = 0; i < w; i++) {
			double e = x[i] - x[i + tau];
			d += e * e;
		}
		run += d;
		work[tau] = run > 0.0 ? d * (double)tau / run : 1.0;
	}
}

static double parabolic(const double *y, size_t i)
{
	double a = y[i - 1], b = y[i], c = y[i + 1];
	double den = a - 2.0 * b + c;
	if (den <= 0.0)
		return (double)i;
	return (double)i + 0.5 * (a - c) / den;
}

double wave_fundamental(const double *x, size_t n, double fs, double fmin, double fmax,
			double *work)
{
	size_t tmin = (size_t)floor(fs / fmax);
	size_t tmax = (size_t)ceil(fs / fmin);
	if (tmin < 2)
		tmin = 2;
	if (tmax > n / 2)
		tmax = n / 2;
	if (tmax <= tmin + 2)
		return 0.0;
	yin_cmnd(x, n, tmax, work);
	/* First dip under the threshold, followed down to its minimum: picks
	 * the period, not a multiple of it. */
	size_t best = 0;
	for (size_t tau = tmin; tau < tmax; tau++) {
		if (work[tau] < 0.2) {
			while (tau + 1 < tmax && work[tau + 1] < work[tau])
				tau++;
			best = tau;
			break;
		}
	}
	if (best == 0) {
		double m = 0.5;
		for (size_t tau = tmin; tau < tmax; tau++)
			if (work[tau] < m && work[tau] <= work[tau - 1] &&
			    work[tau] <= work[tau + 1]) {
				m = work[tau];
				best = tau;
			}
	}
	if (best <= tmin || best >= tmax)
		return 0.0;
	return fs / parabolic(work, best);
}

double wave_goertzel(const double *x, size_t n, double fs, double f)
{
	double w = 2.0 * M_PI * f / fs, cw = 2.0 * cos(w);
	double s1 = 0.0, s2 = 0.0;
	for (size_t i = 0; i < n; i++) {
		double s0 = x[i] + cw * s1 - s2;
		s2 = s1;
		s1 = s0;
	}
	double re = s1 - s2 * cos(w), im = s2 * sin(w);
	return sqrt(re * re + im * im);
}

/* Samples in the largest whole number of periods of f0 that fits in n. */
static size_t whole_periods(size_t n, double fs, double f0)
{
	double per = fs / f0;
	double k = floor((double)n / per);
	return k >= 1.0 ? (size_t)lround(k * per) : 0;
}

double wave_thd(const double *x, size_t n, double fs, double f0)
{
	size_t m = whole_periods(n, fs, f0);
	if (m == 0 || f0 <= 0.0)
		return 0.0;
	double h1 = wave_goertzel(x, m, fs, f0), hs = 0.0;
	for (int k = 2; k <= 10 && k * f0 < 0.5 * fs; k++) {
		double h = wave_goertzel(x, m, fs, k * f0);
		hs += h * h;
	}
	return h1 > 0.0 ? sqrt(hs) / h1 : 0.0;
}

double wave_envelope_depth(const double *w, size_t n)
{
	if (!w || n < 3)
		return 0.0;
	/* The largest rise (a later value above an earlier one) and the largest
	 * fall: a modulated envelope has both, a steady growth or decay only
	 * one.  The depth is the smaller, so a full beat gives the classical
	 * (hi - lo) / (hi + lo) and a trend gives about 0. */
	double lo = w[0], hi = w[0], rise = 0.0, fall = 0.0;
	for (size_t k = 1; k < n; k++) {
		rise = fmax(rise, w[k] - lo);
		fall = fmax(fall, hi - w[k]);
		lo = fmin(lo, w[k]);
		hi = fmax(hi, w[k]);
	}
	return hi + lo > 0.0 ? fmin(rise, fall) / (hi + lo) : 0.0;
}

double wave_am_depth(const double *x, size_t n, double fs, double f0, double *work)
{
	if (f0 <= 0.0 || !work)
		return 0.0;
	/* Two-period windows hopped by one period: a periodic but non-harmonic
	 * wave whose fundamental was taken at twice its true value still gives
	 * a flat envelope. */
	size_t per = (size_t)lround(fs / f0);
	size_t win = 2 * per;
	if (per == 0 || win > n)
		return 0.0;
	size_t nw = 0;
	for (size_t s = 0; s + win <= n; s += per)
		work[nw++] = wave_amplitude(x + s, win);
	return wave_envelope_depth(work, nw);
}

static enum wave_law classify(const struct wave_result *r, const struct wave_limits *lim,
			      double late_mean)
{
	if (!r->sustained)
		return late_mean > lim->lift_min ? WAVE_AIR_CUSHION : WAVE_IDLE;
	if (r->am > lim->am_max)
		return WAVE_PULSATING;
	if (r->thd > lim->thd_max)
		return WAVE_NON_HARMONIC;
	return WAVE_HARMONIC;
}

int wave_analyse(const double *x, size_t n, double fs, const struct wave_limits *lim, double *work,
		 struct wave_result *r)
{
	if (!x || !r || !lim || !work || n < 8 || !(fs > 0.0))
		return -EINVAL;
	const double *seg = x + n / 2;
	size_t ns = n - n / 2, nq = ns / 2;
	r->a = wave_amplitude(seg, ns);
	r->mean = wave_mean(seg, ns);
	double early = wave_amplitude(seg, nq);
	double late = wave_amplitude(seg + nq, ns - nq);
	r->trend = early > 0.0 ? late / early : 0.0;
	r->sustained = r->a >= lim->a_min && late >= lim->a_min && r->trend >= lim->sustain;
	/* A fading motion still has a frequency: take it where it is visible. */
	if (r->a >= lim->a_min)
		r->f_raw = wave_fundamental(seg, ns, fs, lim->fmin, lim->fmax, work);
	else
		r->f_raw = wave_fundamental(x, n / 2, fs, lim->fmin, lim->fmax, work);
	r->f = r->sustained ? r->f_raw : 0.0;
	r->thd = r->sustained ? wave_thd(seg, ns, fs, r->f) : 0.0;
	r->am = r->sustained ? wave_am_depth(seg, ns, fs, r->f, work) : 0.0;
	r->law = classify(r, lim, wave_mean(seg + nq, ns - nq));
	return 0;
}
