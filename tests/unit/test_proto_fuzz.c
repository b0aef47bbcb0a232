/* test_proto_fuzz.c — randomized frames with a fixed seed: decoders never
 * crash, and wherever decode succeeds, encode(decode(f)) == f bit for bit. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "protocol/proto.h"
#include "tests/unit/proto_test_util.h"

#define N_FRAMES 300000

static uint64_t rng = 0x9E3779B97F4A7C15ull; /* fixed seed: failures reproduce */

static uint64_t next(void)
{
	rng ^= rng << 13;
	rng ^= rng >> 7;
	rng ^= rng << 17;
	return rng;
}

static unsigned below(unsigned n)
{
	return (unsigned)(next() % n);
}

/* A value near the valid range: mostly inside, sometimes just outside. */
static int64_t pick_random(const struct proto_config *cfg, enum proto_frame f,
			   const struct proto_signal *s, unsigned k, void *ctx)
{
	(void)k;
	(void)ctx;
	int64_t lo, hi;
	proto_signal_limits(cfg, f, s, &lo, &hi);
	switch (below(8)) {
	case 0:
		return tu_limit(cfg, f, s, 0);
	case 1:
		return tu_limit(cfg, f, s, 1);
	case 2:
		return hi + 1;
	case 3:
		return lo - 1;
	case 4:
		return (int64_t)(next() & ((1ull << s->len) - 1));
	default:
		if (s->vals) {
			unsigned n = 0;
			while (s->vals[n].name)
				n++;
			return s->vals[below(n)].value;
		}
		if (s->mask)
			return (int64_t)(next() & s->mask);
		return lo + (int64_t)(next() % (uint64_t)(hi - lo + 1));
	}
}

static void random_frame(const struct proto_config *cfg, struct canfd_frame *f, bool *fd)
{
	unsigned how = below(10);
	enum proto_frame fr = (enum proto_frame)below(PROTO_F_COUNT);
	const struct proto_layout *l = proto_frames[fr].layout;
	*fd = l->fd;
	if (how < 6) {
		tu_build(cfg, fr, pick_random, NULL, f);
	} else {
		memset(f, 0, sizeof(*f));
		for (unsigned i = 0; i < CANFD_MAX_DLEN; i++)
			f->data[i] = (uint8_t)next();
		f->can_id = proto_cob_id(cfg, fr);
		f->len = l->len;
	}
	/* perturb identifier, flags, length and format now and then */
	if (below(10) == 0)
		f->can_id = (uint32_t)below(0x800);
	if (below(50) == 0)
		f->can_id |= (uint32_t)(1u << (29 + below(3)));
	if (below(10) == 0)
		f->len = (uint8_t)below(70);
	if (below(20) == 0)
		*fd = !*fd;
}

static void test_fuzz_roundtrip(void **state)
{
	(void)state;
	struct proto_config cfg;
	proto_config_default(&cfg);
	unsigned ok_per_frame[PROTO_F_COUNT] = { 0 };
	unsigned err_per_class[16] = { 0 };
	char line[4096];
	for (unsigned n = 0; n < N_FRAMES; n++) {
		struct canfd_frame in, out;
		bool fd;
		random_frame(&cfg, &in, &fd);
		struct proto_event ev;
		int rc = proto_decode(&cfg, &in, fd, &ev);
		assert_true(rc == PROTO_OK || (rc < 0 && rc >= PROTO_E_FORMAT));
		(void)proto_format_frame(&cfg, &in, fd, (n & 1) != 0, line, sizeof(line));
		/* decoding as one given frame agrees with decoding as any frame */
		enum proto_frame want = (enum proto_frame)below(PROTO_F_COUNT);
		struct proto_event ev2;
		struct proto_event scratch; /* its union holds any message */
		int rc2 = proto_decode_as(&cfg, want, &in, fd, &scratch.u, &ev2);
		if (rc2 == PROTO_OK &&
		    (ev.frame != want || (rc != PROTO_OK && ev.kind != PROTO_K_NMT)))
			fail_msg("frame #%u: decode_as(%s) ok but decode gave %s", n,
				 proto_frames[want].name, proto_strerror(rc));
		if (rc == PROTO_OK && ev.frame == want)
			assert_int_equal(rc2, PROTO_OK);
		if (rc < 0) {
			err_per_class[-rc]++;
			continue;
		}
		ok_per_frame[ev.frame]++;
		int erc = proto_encode(&cfg, ev.frame, &ev.u, &out);
		if (erc != PROTO_OK || !tu_same_frame(&in, &out))
			fail_msg("frame #%u %s: encode(decode(f)) != f (encode %s)", n,
				 proto_frames[ev.frame].name, proto_strerror(erc));
	}
	/* the generator must reach every frame and every error class, or the
	 * test proves nothing */
	for (unsigned f = 0; f < PROTO_F_COUNT; f++)
		if (ok_per_frame[f] < 100)
			fail_msg("only %u valid %s frames generated", ok_per_frame[f],
				 proto_frames[f].name);
	for (int c = 1; c <= -PROTO_E_FORMAT; c++)
		if (err_per_class[c] < 10)
			fail_msg("error class %s hit only %u times", proto_strerror(-c),
				 err_per_class[c]);
}

/* candump text: format then parse gives the same frame back. */
static void test_fuzz_candump(void **state)
{
	(void)state;
	for (unsigned n = 0; n < 50000; n++) {
		struct proto_candump r, back;
		memset(&r, 0, sizeof(r));
		r.has_time = below(2);
		r.sec = (int64_t)below(2000000000);
		r.usec = (int32_t)below(1000000);
		if (below(2))
			strcpy(r.iface, "vcan0");
		r.fd = below(3) == 0;
		static const uint8_t fdlens[] = { 0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64 };
		r.frame.len = r.fd ? fdlens[below(sizeof(fdlens))] : (uint8_t)below(9);
		r.frame.can_id =
		    below(2) ? below(0x800) : ((uint32_t)next() & CAN_EFF_MASK) | CAN_EFF_FLAG;
		if (r.fd)
			r.frame.flags = (uint8_t)below(16);
		for (unsigned i = 0; i < r.frame.len; i++)
			r.frame.data[i] = (uint8_t)next();
		char buf[512];
		assert_true(proto_candump_format(&r, buf, sizeof(buf)) > 0);
		const char *why = NULL;
		if (proto_candump_parse(buf, &back, &why) != PROTO_OK)
			fail_msg("'%s' did not parse back: %s", buf, why);
		assert_int_equal(back.frame.can_id, r.frame.can_id);
		assert_int_equal(back.frame.len, r.frame.len);
		assert_memory_equal(back.frame.data, r.frame.data, r.frame.len);
		assert_int_equal(back.fd, r.fd);
		assert_true(back.sec == (r.has_time ? r.sec : 0));
		/* random garbage lines never crash the parser */
		char junk[64];
		for (unsigned i = 0; i < sizeof(junk) - 1; i++)
			junk[i] = "0123456789ABCDEF#().R_ can"[below(26)];
		junk[sizeof(junk) - 1] = 0;
		(void)proto_candump_parse(junk, &back, &why);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fuzz_roundtrip),
		cmocka_unit_test(test_fuzz_candump),
	};
	return cmocka_run_group_tests_name("proto_fuzz", tests, NULL, NULL);
}
