/* fuzz.h — what every libFuzzer harness under tests/fuzz/ shares.
 *
 * Each fuzz_X.c defines LLVMFuzzerTestOneInput.  Built with clang
 * -fsanitize=fuzzer it is a libFuzzer binary (make fuzz); linked with
 * driver.c instead it is a plain program that runs the inputs it is given
 * (files or directories), so the seed corpora and the regression inputs of
 * tests/fuzz/ replay in every build, with gcc, as a host test.
 *
 * A broken invariant aborts with one line naming it: libFuzzer (and the
 * driver) report an abort as a crash and keep the input. */
#ifndef VIBRO_FUZZ_H
#define VIBRO_FUZZ_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FUZZ_CHECK(cond, ...)                                                                      \
	do {                                                                                       \
		if (!(cond)) {                                                                     \
			fprintf(stderr, "fuzz invariant broken at %s:%d: ", __FILE__, __LINE__);   \
			fprintf(stderr, __VA_ARGS__);                                              \
			fputc('\n', stderr);                                                       \
			abort();                                                                   \
		}                                                                                  \
	} while (0)

/* Bytes of the input, taken from the front; 0 once it is used up. */
struct fuzz_in {
	const uint8_t *p;
	size_t n;
};

/* VIBRO_FUZZ_STRICT=1 lifts the throughput bounds a harness keeps so a
 * run spends its time on code, not on legal but slow inputs (fuzz_replay's
 * span).  Every check of a bug found is unconditional once it is fixed. */
static inline bool fuzz_strict(void)
{
	static int strict = -1;
	if (strict < 0) {
		const char *e = getenv("VIBRO_FUZZ_STRICT");
		strict = e && e[0] == '1';
	}
	return strict != 0;
}

static inline uint8_t fuzz_u8(struct fuzz_in *in)
{
	if (in->n == 0)
		return 0;
	in->n--;
	return *in->p++;
}

static inline uint16_t fuzz_u16(struct fuzz_in *in)
{
	uint16_t lo = fuzz_u8(in);
	return (uint16_t)(lo | (uint16_t)(fuzz_u8(in) << 8));
}

#endif
