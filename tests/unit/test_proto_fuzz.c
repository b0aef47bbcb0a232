/* test_proto_fuzz.c — randomized frames with a fixed seed: decoders never
 * crash, and wherever decode succeeds, encode(decode(f)) == f bit for bit;
 * candump lines: format -> parse and parse -> format -> parse are identities. */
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
			err_per_class[PROTO_E_INDEX(rc)]++;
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
	for (int c = 1; c <= PROTO_E_INDEX(PROTO_E_FORMAT); c++)
		if (err_per_class[c] < 10)
			fail_msg("error class %s hit only %u times",
				 proto_strerror(PROTO_E_BASE - c), err_per_class[c]);
}

/* A random record of everything a candump line can say: standard, extended
 * and error frames, remote frames with a length and raw DLC, CAN FD with any
 * flags digit, a classic raw DLC 9..F, a timestamp and an interface or not. */
static void random_record(struct proto_candump *r)
{
	static const uint8_t fdlens[] = { 0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64 };
	static const char *const ifaces[] = { "vcan0", "can1", "x", "a.b-c_d@e%f\"'",
					      "fifteen_chars_x" };
	memset(r, 0, sizeof(*r));
	r->has_time = below(2);
	if (r->has_time) {
		r->sec = below(4) ? (int64_t)below(2000000000) : (int64_t)(next() >> 5);
		r->usec = (int32_t)below(1000000);
	}
	if (below(2))
		strcpy(r->iface, ifaces[below(5)]);
	unsigned kind = below(4); /* 0 SFF, 1 EFF, 2 error frame, 3 CAN FD */
	uint32_t id = kind == 0 ? below(0x800) : (uint32_t)next() & CAN_EFF_MASK;
	r->frame.can_id = kind == 2 ? id | CAN_ERR_FLAG : kind == 0 ? id : id | CAN_EFF_FLAG;
	if (kind == 3 && below(2))
		r->frame.can_id = below(0x800);
	r->fd = kind == 3;
	r->frame.len = r->fd ? fdlens[below(sizeof(fdlens))] : (uint8_t)below(9);
	if (r->fd)
		r->frame.flags = (uint8_t)below(16);
	bool rtr = kind < 2 && below(4) == 0;
	if (rtr)
		r->frame.can_id |= CAN_RTR_FLAG;
	else
		for (unsigned i = 0; i < r->frame.len; i++)
			r->frame.data[i] = (uint8_t)next();
	if (!r->fd && r->frame.len == CAN_MAX_DLEN && below(3) == 0)
		r->len8_dlc = (uint8_t)(9 + below(7));
}

static void assert_same_record(const struct proto_candump *a, const struct proto_candump *b,
			       const char *line)
{
	if (a->frame.can_id != b->frame.can_id || a->frame.len != b->frame.len ||
	    memcmp(a->frame.data, b->frame.data, a->frame.len) || a->fd != b->fd ||
	    a->frame.flags != b->frame.flags || a->len8_dlc != b->len8_dlc ||
	    a->has_time != b->has_time || a->sec != b->sec || a->usec != b->usec ||
	    strcmp(a->iface, b->iface))
		fail_msg(
		    "'%s' reads back as id %08X len %u fd %d flags %X dlc %u time %d %lld.%06d "
		    "iface '%s', was id %08X len %u fd %d flags %X dlc %u time %d %lld.%06d "
		    "iface '%s'",
		    line, b->frame.can_id, b->frame.len, b->fd, b->frame.flags, b->len8_dlc,
		    b->has_time, (long long)b->sec, (int)b->usec, b->iface, a->frame.can_id,
		    a->frame.len, a->fd, a->frame.flags, a->len8_dlc, a->has_time,
		    (long long)a->sec, (int)a->usec, a->iface);
}

/* candump text: format then parse is the identity on every record a line
 * can carry. */
static void test_fuzz_candump(void **state)
{
	(void)state;
	unsigned kinds[4] = { 0 };
	for (unsigned n = 0; n < 100000; n++) {
		struct proto_candump r, back;
		random_record(&r);
		char buf[512];
		if (proto_candump_format(&r, buf, sizeof(buf)) <= 0)
			fail_msg("record %u (id %08X) could not be formatted", n, r.frame.can_id);
		const char *why = NULL;
		if (proto_candump_parse(buf, &back, &why) != PROTO_OK)
			fail_msg("'%s' did not parse back: %s", buf, why);
		assert_same_record(&r, &back, buf);
		kinds[(r.frame.can_id & CAN_ERR_FLAG)	? 2
		      : r.fd				? 3
		      : (r.frame.can_id & CAN_RTR_FLAG) ? 1
							: 0]++;
	}
	for (unsigned k = 0; k < 4; k++)
		assert_true(kinds[k] > 10000);
}

/* And the other way: any line the parser takes (random edits of valid lines
 * and of lines candump never writes) formats to a line that parses to the
 * same record; junk never crashes the parser. */
static void test_fuzz_candump_lines(void **state)
{
	(void)state;
	static const char alphabet[] = "0123456789ABCDEFabcdef#().Rr_ \t-xXcanT\n";
	unsigned accepted = 0;
	for (unsigned n = 0; n < 200000; n++) {
		struct proto_candump r, first, back;
		char line[320], out[512];
		random_record(&r);
		if (proto_candump_format(&r, line, sizeof(line) - 8) <= 0)
			fail_msg("record %u could not be formatted", n);
		size_t len = strlen(line);
		for (unsigned e = below(4); e > 0; e--) {
			size_t at = below((unsigned)len + 1);
			char c = alphabet[below(sizeof(alphabet) - 1)];
			switch (below(3)) {
			case 0: /* replace */
				if (at < len)
					line[at] = c;
				break;
			case 1: /* insert */
				memmove(line + at + 1, line + at, len - at + 1);
				line[at] = c;
				len++;
				break;
			default: /* delete */
				if (at < len) {
					memmove(line + at, line + at + 1, len - at);
					len--;
				}
			}
		}
		const char *why = NULL;
		int rc = proto_candump_parse(line, &first, &why);
		if (rc == PROTO_SKIP)
			continue;
		if (rc != PROTO_OK) {
			assert_int_equal(rc, PROTO_E_SYNTAX);
			assert_non_null(why);
			continue;
		}
		accepted++;
		if (proto_candump_format(&first, out, sizeof(out)) <= 0)
			fail_msg("'%s' parsed but cannot be written back", line);
		if (proto_candump_parse(out, &back, &why) != PROTO_OK)
			fail_msg("'%s' parsed, was written as '%s', which does not parse: %s", line,
				 out, why);
		/* a remote frame's line carries no data */
		assert_same_record(&first, &back, out);
	}
	assert_true(accepted > 20000);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fuzz_roundtrip),
		cmocka_unit_test(test_fuzz_candump),
		cmocka_unit_test(test_fuzz_candump_lines),
	};
	return cmocka_run_group_tests_name("proto_fuzz", tests, NULL, NULL);
}
