/* signal_util.h — synthetic lift signals and a tolerance assert shared by
 * the waveform and online-measure tests (include after <cmocka.h>). */
#ifndef VIBRO_TEST_SIGNAL_UTIL_H
#define VIBRO_TEST_SIGNAL_UTIL_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#define assert_near(a, b, tol)                                                                     \
	do {                                                                                       \
		double a_ = (a), b_ = (b);                                                         \
		if (!(fabs(a_ - b_) <= (tol)))                                                     \
			fail_msg("%s = %.6g, expected %.6g +- %.3g", #a, a_, b_, (double)(tol));   \
	} while (0)

/* x[i] = off + a (1 + m sin(2 pi fm t)) e^(-decay t) (sin(2 pi f t + ph)
 *        + h2 sin(4 pi f t + 0.3)) + nz u, t = i / fs, with u a deterministic
 * pseudo-noise in [-0.5, 0.5) (the same sequence every call). */
static inline void sig_synth(double *x, size_t n, double fs, double off, double a, double f,
			     double ph, double h2, double m, double fm, double decay, double nz)
{
	uint32_t r = 12345;
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / fs;
		double env = a * (1.0 + m * sin(2 * M_PI * fm * t)) * exp(-decay * t);
		r = r * 1664525u + 1013904223u;
		double u = (double)(r >> 8) / 16777216.0 - 0.5;
		x[i] = off + env * sin(2 * M_PI * f * t + ph) +
		       env * h2 * sin(4 * M_PI * f * t + 0.3) + nz * u;
	}
}

#endif
