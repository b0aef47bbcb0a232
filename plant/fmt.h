/* fmt.h — number formatting for the plant's trace, at a tenth of printf's
 * cost.
 *
 * `vibro-plant bus --trace` writes a row of 12 numbers every millisecond:
 * with fprintf that was 26 800 instructions a row (callgrind), about as
 * much as the plant's physics, and in the emulated one-CPU test guest the
 * plant and vibrod together need more than its CPU (docs/reliability.md
 * "One virtual CPU").  These write what printf's %.Nf and %.Ne write, the
 * last digit apart in rare cases (the value is scaled in long double, not
 * in exact decimal: test_plant_fmt counts them).  No locale: a '.' always.
 * Pure C11, no allocation. */
#ifndef VIBRO_PLANT_FMT_H
#define VIBRO_PLANT_FMT_H

#include <stddef.h>

/* %.<dec>f of v into p (cap bytes, at least 32), dec <= 9; returns the
 * length written, no NUL (snprintf's, cut to cap - 1, where the scaled
 * value does not fit 63 bits: %.0f of 1e300 is 301 characters). */
size_t fmt_fixed(char *p, size_t cap, double v, unsigned dec);
/* %.<dec>e of v into p (cap bytes, at least 32), dec <= 15. */
size_t fmt_sci(char *p, size_t cap, double v, unsigned dec);

#endif
