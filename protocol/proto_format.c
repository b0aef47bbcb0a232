/* proto_format.c — one-line text and JSON rendering of frames, driven by the
 * table so that every signal shows up under its DBC name. */
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "protocol/proto.h"

struct out {
	char *p;
	size_t n, off;
};

__attribute__((format(printf, 2, 3))) static void put(struct out *o, const char *fmt, ...)
{
	if (o->off >= o->n)
		return;
	va_list ap;
	va_start(ap, fmt);
	int w = vsnprintf(o->p + o->off, o->n - o->off, fmt, ap);
	va_end(ap);
	if (w > 0)
		o->off += (size_t)w;
	if (o->off >= o->n)
		o->off = o->n - 1; /* truncated, stays terminated */
}

static int64_t raw_at(const struct proto_signal *s, const uint8_t *d, unsigned k)
{
	uint64_t u = 0;
	unsigned start = s->start + k * s->stride;
	for (unsigned i = 0; i < s->len; i++) {
		unsigned b = start + i;
		u |= (uint64_t)((d[b >> 3] >> (b & 7)) & 1u) << i;
	}
	if (s->is_signed && (u >> (s->len - 1)) & 1u)
		return (int64_t)u - (int64_t)(1ULL << s->len);
	return (int64_t)u;
}

static void fault_list(struct out *o, uint32_t bits)
{
	bool first = true;
	for (unsigned b = 0; b < 32; b++) {
		if (!(bits & (1u << b)))
			continue;
		const char *n = proto_fault_name(b);
		if (n)
			put(o, "%s%s", first ? "" : ",", n);
		else
			put(o, "%sbit%u", first ? "" : ",", b);
		first = false;
	}
	if (first)
		put(o, "none");
}

static void sig_name(struct out *o, const struct proto_signal *s, unsigned k)
{
	if (s->count > 1)
		put(o, "%s%u", s->name, k);
	else
		put(o, "%s", s->name);
}

static bool is_hexword(const struct proto_signal *s)
{
	return s->mask != 0 || !strcmp(s->name, "code");
}

static void text_value(struct out *o, const struct proto_config *cfg, const struct proto_signal *s,
		       int64_t r)
{
	const char *vn = proto_value_name(s, r);
	if (vn)
		put(o, "%s", vn);
	else if (!strcmp(s->name, "faults")) {
		put(o, "0x%08" PRIX64 "(", r);
		fault_list(o, (uint32_t)r);
		put(o, ")");
	} else if (is_hexword(s))
		put(o, "0x%04" PRIX64, r);
	else if (s->ftype == PROTO_FT_F64)
		put(o, "%.10g%s", (double)r * proto_signal_scale(cfg, s) + s->offset, s->unit);
	else
		put(o, "%" PRId64, r);
}

static void json_value(struct out *o, const struct proto_config *cfg, const struct proto_signal *s,
		       int64_t r)
{
	if (s->ftype == PROTO_FT_F64)
		put(o, "%.10g", (double)r * proto_signal_scale(cfg, s) + s->offset);
	else
		put(o, "%" PRId64, r);
}

static void json_names(struct out *o, const struct proto_layout *l, const uint8_t *d)
{
	bool first = true;
	put(o, ",\"names\":{");
	for (unsigned i = 0; i < l->n_sig; i++) {
		const struct proto_signal *s = &l->sig[i];
		int64_t r = raw_at(s, d, 0);
		const char *vn = proto_value_name(s, r);
		if (s->count != 1 || (!vn && strcmp(s->name, "faults")))
			continue;
		put(o, "%s\"%s\":\"", first ? "" : ",", s->name);
		if (vn)
			put(o, "%s", vn);
		else
			fault_list(o, (uint32_t)r);
		put(o, "\"");
		first = false;
	}
	put(o, "}");
}

static void format_ok(struct out *o, const struct proto_config *cfg, const struct proto_event *ev,
		      const uint8_t *d, bool json)
{
	const struct proto_frame_def *def = &proto_frames[ev->frame];
	const struct proto_layout *l = def->layout;
	if (json)
		put(o, "{\"frame\":\"%s\",\"id\":%u,\"node\":\"%s\",\"signals\":{", def->name,
		    ev->can_id, proto_node_name(ev->node));
	else
		put(o, "%-15s 0x%03X", def->name, ev->can_id);
	for (unsigned i = 0; i < l->n_sig; i++) {
		const struct proto_signal *s = &l->sig[i];
		for (unsigned k = 0; k < s->count; k++) {
			int64_t r = raw_at(s, d, k);
			put(o, json ? (i || k ? ",\"" : "\"") : " ");
			sig_name(o, s, k);
			put(o, json ? "\":" : "=");
			if (json)
				json_value(o, cfg, s, r);
			else
				text_value(o, cfg, s, r);
		}
	}
	if (json) {
		put(o, "}");
		json_names(o, l, d);
		put(o, "}");
	}
}

static const char *frame_name(const struct proto_event *ev)
{
	return ev->frame == PROTO_F_NONE ? "frame" : proto_frames[ev->frame].name;
}

static void describe_range(struct out *o, const struct proto_config *cfg,
			   const struct proto_event *ev)
{
	const struct proto_layout *l = proto_frames[ev->frame].layout;
	if (ev->bad_signal < 0 || (unsigned)ev->bad_signal >= l->n_sig) {
		put(o, "%s", proto_strerror(PROTO_E_RANGE));
		return;
	}
	const struct proto_signal *s = &l->sig[ev->bad_signal];
	int64_t lo, hi;
	proto_signal_limits(cfg, ev->frame, s, &lo, &hi);
	put(o, "signal %s raw %" PRId64 " is not valid (range %" PRId64 "..%" PRId64 "%s)", s->name,
	    ev->bad_raw, lo, hi, s->vals ? ", or not a named value" : "");
}

void proto_describe_error(const struct proto_config *cfg, const struct proto_event *ev, int err,
			  char *buf, size_t len)
{
	struct out o = { buf, len, 0 };
	if (!buf || !len)
		return;
	buf[0] = 0;
	put(&o, "%s 0x%03X: ", frame_name(ev), ev->can_id);
	switch (err) {
	case PROTO_E_ID:
		put(&o, "identifier not in the protocol (check node IDs and COB-ID overrides)");
		break;
	case PROTO_E_NODE:
		if (ev->kind == PROTO_K_NMT && ev->frame == PROTO_F_NMT)
			put(&o, "NMT addresses node %" PRId64 ", which is not configured",
			    ev->bad_raw);
		else
			put(&o, "node %u is not configured (check the node IDs)",
			    ev->can_id & 0x7Fu);
		break;
	case PROTO_E_LEN:
		put(&o, "payload length %u, expected %" PRId64, ev->len, ev->bad_raw);
		break;
	case PROTO_E_RANGE:
		describe_range(&o, cfg, ev);
		break;
	case PROTO_E_RESERVED:
		if (ev->bad_signal >= 0)
			put(&o, "undefined bits set in %s (0x%" PRIX64 ")",
			    proto_frames[ev->frame].layout->sig[ev->bad_signal].name, ev->bad_raw);
		else
			put(&o, "reserved bits set in byte %" PRId64, ev->bad_raw);
		break;
	case PROTO_E_FORMAT:
		if (ev->frame != PROTO_F_NONE)
			put(&o, "expected a %s frame", ev->bad_raw ? "CAN FD" : "classic CAN");
		else
			put(&o, "RTR, extended-ID and error frames are not part of the protocol");
		break;
	default:
		put(&o, "%s", proto_strerror(err));
		break;
	}
}

int proto_format_frame(const struct proto_config *cfg, const struct canfd_frame *f, bool fd,
		       bool json, char *buf, size_t len)
{
	if (!cfg || !f || !buf || !len)
		return PROTO_E_ARG;
	struct proto_event ev;
	int rc = proto_decode(cfg, f, fd, &ev);
	struct out o = { buf, len, 0 };
	buf[0] = 0;
	if (rc >= 0) {
		format_ok(&o, cfg, &ev, f->data, json);
		return rc;
	}
	char why[200];
	proto_describe_error(cfg, &ev, rc, why, sizeof(why));
	if (json)
		put(&o, "{\"frame\":\"%s\",\"id\":%u,\"error\":\"%s\",\"detail\":\"%s\"}",
		    ev.frame == PROTO_F_NONE ? "" : proto_frames[ev.frame].name, ev.can_id,
		    proto_strerror(rc), why);
	else
		put(&o, "error: %s", why);
	return rc;
}
