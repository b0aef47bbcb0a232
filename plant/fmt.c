/* fmt.c — number formatting for the plant's trace (fmt.h). */
#include "plant/fmt.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>

static const long double pow10l_tab[] = { 1e0L,	 1e1L,	1e2L,  1e3L,  1e4L,  1e5L,
					  1e6L,	 1e7L,	1e8L,  1e9L,  1e10L, 1e11L,
					  1e12L, 1e13L, 1e14L, 1e15L, 1e16L };

static size_t fallback(char *p, size_t cap, int sci, unsigned dec, double v)
{
	int n = sci ? snprintf(p, cap, "%.*e", (int)dec, v) : snprintf(p, cap, "%.*f", (int)dec, v);
	return n < 0 ? 0 : (size_t)n < cap ? (size_t)n : cap - 1;
}

/* The digits of u, at least `min` of them (zero-padded), into p. */
static size_t put_u64(char *p, uint64_t u, unsigned min)
{
	char tmp[24];
	unsigned n = 0;
	do {
		tmp[n++] = (char)('0' + u % 10);
		u /= 10;
	} while (u || n < min);
	for (unsigned i = 0; i < n; i++)
		p[i] = tmp[n - 1 - i];
	return n;
}

/* Round half to even, as printf does on the exact value (here on a long
 * double product, which is where the rare last-digit difference is). */
static uint64_t round_even(long double s)
{
	long double f = floorl(s), r = s - f;
	uint64_t u = (uint64_t)f;
	if (r > 0.5L || (r == 0.5L && (u & 1u)))
		u++;
	return u;
}

size_t fmt_fixed(char *p, size_t cap, double v, unsigned dec)
{
	long double s = fabsl((long double)v) * pow10l_tab[dec];
	if (!isfinite(v) || dec > 9 || !(s < 9.2e18L))
		return fallback(p, cap, 0, dec, v);
	uint64_t u = round_even(s);
	size_t n = 0;
	if (signbit(v))
		p[n++] = '-';
	uint64_t ip = u / (uint64_t)pow10l_tab[dec], fp = u % (uint64_t)pow10l_tab[dec];
	n += put_u64(p + n, ip, 1);
	if (dec) {
		p[n++] = '.';
		n += put_u64(p + n, fp, dec);
	}
	return n;
}

size_t fmt_sci(char *p, size_t cap, double v, unsigned dec)
{
	if (!isfinite(v) || dec > 15 || v == 0.0 || fabs(v) < 1e-300)
		return fallback(p, cap, 1, dec, v);
	long double a = fabsl((long double)v);
	int e = (int)floorl(log10l(a));
	/* a / 10^e in [1, 10), then dec digits after the point. */
	long double m = a * powl(10.0L, (long double)((int)dec - e));
	uint64_t u = round_even(m), top = (uint64_t)pow10l_tab[dec + 1];
	if (u >= top) { /* 9.99.. rounded up to 10.0.., or log10 off by one */
		e++;
		u = round_even(a * powl(10.0L, (long double)((int)dec - e)));
	} else if (u < top / 10) {
		e--;
		u = round_even(a * powl(10.0L, (long double)((int)dec - e)));
	}
	size_t n = 0;
	if (signbit(v))
		p[n++] = '-';
	uint64_t d0 = u / (uint64_t)pow10l_tab[dec];
	p[n++] = (char)('0' + d0);
	if (dec) {
		p[n++] = '.';
		n += put_u64(p + n, u % (uint64_t)pow10l_tab[dec], dec);
	}
	p[n++] = 'e';
	p[n++] = e < 0 ? '-' : '+';
	n += put_u64(p + n, (uint64_t)(e < 0 ? -e : e), 2);
	return n;
}
