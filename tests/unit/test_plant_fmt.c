/* test_plant_fmt.c — the plant's trace formatting (plant/fmt.h) against
 * printf: the same text for the trace's own columns' ranges, the last
 * digit apart in at most 1 of 10 000 values, never more than that. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "plant/fmt.h"

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double uni(void)
{
	rng ^= rng << 13;
	rng ^= rng >> 7;
	rng ^= rng << 17;
	return (double)(rng >> 11) * 0x1.0p-53;
}

/* Texts a and b of the same number: equal, or the same but for the last
 * digit by one (a rounding tie in long double); anything else fails. */
static int last_digit_off(const char *a, const char *b)
{
	size_t la = strlen(a), lb = strlen(b);
	if (la == lb && !strcmp(a, b))
		return 0;
	double x = strtod(a, NULL), y = strtod(b, NULL);
	/* One unit of the last printed digit: from the text's own form. */
	const char *dot = strchr(b, '.'), *ex = strchr(b, 'e');
	size_t nd = dot ? (size_t)((ex ? ex : b + lb) - dot - 1) : 0;
	double unit = pow(10.0, -(double)nd) * (ex ? pow(10.0, atof(ex + 1)) : 1.0);
	if (fabs(x - y) > 1.01 * unit)
		fail_msg("'%s' against printf's '%s'", a, b);
	return 1;
}

static void check(double v, int sci, unsigned dec, unsigned *off)
{
	char a[400], b[400];
	size_t n = sci ? fmt_sci(a, sizeof(a), v, dec) : fmt_fixed(a, sizeof(a), v, dec);
	a[n] = '\0';
	snprintf(b, sizeof(b), sci ? "%.*e" : "%.*f", (int)dec, v);
	*off += (unsigned)last_digit_off(a, b);
}

/* The trace's columns: t (%.4f), t_unix (%.6f), lifts (%.9e), velocities
 * (%.6e), pressures (%.2f), accelerations (%.4f), over their ranges. */
static void test_trace_columns(void **st)
{
	(void)st;
	unsigned off = 0, n = 0;
	for (int i = 0; i < 100000; i++, n += 6) {
		double s = uni() < 0.5 ? -1.0 : 1.0;
		check(uni() * 3600.0, 0, 4, &off);
		check(1.7e9 + uni() * 1e8, 0, 6, &off);
		check(s * 1e-3 * pow(10.0, 4.0 * uni() - 3.0), 1, 9, &off);
		check(s * pow(10.0, 6.0 * uni() - 5.0), 1, 6, &off);
		check(1e5 + uni() * 5e5, 0, 2, &off);
		check(s * uni() * 500.0, 0, 4, &off);
	}
	if (off * 10000u > n)
		fail_msg("%u of %u values differ from printf in their last digit", off, n);
}

/* Round numbers, ties, zero, negative zero, powers of ten, non-finite. */
static void test_edges(void **st)
{
	(void)st;
	unsigned off = 0;
	const double v[] = { 0.0,
			     -0.0,
			     1.0,
			     9.99999999995,
			     0.5,
			     1.5,
			     2.5,
			     0.125,
			     -0.125,
			     1e-300,
			     1e300,
			     1e-9,
			     9.9999999999e-4,
			     1234.5678,
			     999.99995,
			     100000.0,
			     NAN,
			     INFINITY,
			     -INFINITY };
	for (size_t i = 0; i < sizeof(v) / sizeof(v[0]); i++)
		for (unsigned d = 0; d <= 9; d++) {
			char a[400], b[400];
			size_t n = fmt_fixed(a, sizeof(a), v[i], d);
			a[n] = '\0';
			snprintf(b, sizeof(b), "%.*f", (int)d, v[i]);
			if (isfinite(v[i]) && fabs(v[i]) < 1e9)
				off += (unsigned)last_digit_off(a, b);
			else
				assert_string_equal(a, b);
			n = fmt_sci(a, sizeof(a), v[i], d);
			a[n] = '\0';
			snprintf(b, sizeof(b), "%.*e", (int)d, v[i]);
			if (isfinite(v[i]) && v[i] != 0.0)
				off += (unsigned)last_digit_off(a, b);
			else
				assert_string_equal(a, b);
		}
	assert_true(off <= 2);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_trace_columns),
		cmocka_unit_test(test_edges),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
