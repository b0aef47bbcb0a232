/* proto_test_util.h — helpers shared by the protocol tests: build frames
 * signal by signal straight from the table, independently of the codec. */
#ifndef VIBRO_PROTO_TEST_UTIL_H
#define VIBRO_PROTO_TEST_UTIL_H

#include <stdint.h>
#include <string.h>

#include "protocol/proto.h"

static inline void tu_put_bits(uint8_t *d, unsigned start, unsigned len, uint64_t v)
{
	for (unsigned i = 0; i < len; i++) {
		unsigned b = start + i;
		if ((v >> i) & 1u)
			d[b >> 3] |= (uint8_t)(1u << (b & 7));
		else
			d[b >> 3] &= (uint8_t) ~(1u << (b & 7));
	}
}

/* Smallest (which = 0) or largest (which = 1) valid raw value of a signal. */
static inline int64_t tu_limit(const struct proto_config *cfg, enum proto_frame f,
			       const struct proto_signal *s, int which)
{
	int64_t lo, hi;
	proto_signal_limits(cfg, f, s, &lo, &hi);
	if (s->vals) {
		int64_t best = which ? INT64_MIN : INT64_MAX;
		for (const struct proto_value_name *v = s->vals; v->name; v++) {
			if (v->value < lo || v->value > hi)
				continue;
			if (which ? v->value > best : v->value < best)
				best = v->value;
		}
		return best;
	}
	if (s->mask)
		return which ? (int64_t)s->mask : 0;
	return which ? hi : lo;
}

/* A frame with every signal set to raw value pick(signal, element). */
static inline void tu_build(const struct proto_config *cfg, enum proto_frame f,
			    int64_t (*pick)(const struct proto_config *, enum proto_frame,
					    const struct proto_signal *, unsigned, void *),
			    void *ctx, struct canfd_frame *out)
{
	const struct proto_layout *l = proto_frames[f].layout;
	memset(out, 0, sizeof(*out));
	out->can_id = proto_cob_id(cfg, f);
	out->len = l->len;
	for (unsigned i = 0; i < l->n_sig; i++) {
		const struct proto_signal *s = &l->sig[i];
		for (unsigned k = 0; k < s->count; k++) {
			uint64_t raw = (uint64_t)pick(cfg, f, s, k, ctx);
			tu_put_bits(out->data, s->start + k * s->stride, s->len,
				    s->len >= 64 ? raw : raw & ((1ULL << s->len) - 1));
		}
	}
}

static inline int tu_same_frame(const struct canfd_frame *a, const struct canfd_frame *b)
{
	return a->can_id == b->can_id && a->len == b->len && a->len <= CANFD_MAX_DLEN &&
	       memcmp(a->data, b->data, a->len) == 0;
}

#endif
