/* candump.c — parse and format candump log lines (can-utils' -l format and
 * cansend's frame syntax).  Pure: strings in, structs out. */
#include <ctype.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "protocol/proto.h"

static int hexval(char c)
{
	if (c >= '0' && c <= '9')
		return c - '0';
	c = (char)tolower((unsigned char)c);
	if (c >= 'a' && c <= 'f')
		return c - 'a' + 10;
	return -1;
}

static const char *skip_ws(const char *p)
{
	while (*p == ' ' || *p == '\t')
		p++;
	return p;
}

static int syntax(const char **why, const char *msg)
{
	if (why)
		*why = msg;
	return PROTO_E_SYNTAX;
}

/* "(sec.usec)" — candump always writes six fractional digits; accept 1..9 and
 * scale so hand-written logs work too. */
static int parse_time(const char **pp, struct proto_candump *rec, const char **why)
{
	const char *p = *pp + 1;
	int64_t sec = 0;
	int nd = 0;
	while (isdigit((unsigned char)*p) && nd < 18) {
		sec = sec * 10 + (*p++ - '0');
		nd++;
	}
	if (!nd || *p != '.')
		return syntax(why, "timestamp must look like (1735270496.916858)");
	p++;
	int64_t frac = 0;
	int nf = 0;
	while (isdigit((unsigned char)*p) && nf < 9) {
		frac = frac * 10 + (*p++ - '0');
		nf++;
	}
	if (!nf || *p != ')')
		return syntax(why, "timestamp must look like (1735270496.916858)");
	for (; nf < 6; nf++)
		frac *= 10;
	for (; nf > 6; nf--)
		frac /= 10;
	rec->has_time = true;
	rec->sec = sec;
	rec->usec = (int32_t)frac;
	*pp = p + 1;
	return PROTO_OK;
}

/* The identifier, as can-utils' parse_canframe() reads it and candump writes
 * it: 3 hex digits are an 11-bit standard ID, 8 digits an extended ID or,
 * with bit 29 (CAN_ERR_FLAG) set, an error frame.  parse_canframe() takes
 * more than candump ever writes (3 digits up to FFF, which the kernel then
 * sends as ID & 0x7FF; bits 31/30 in the 8 digits, which set the EFF and
 * RTR flags behind the text's back): those lines are refused, since they
 * cannot be read back as written. */
static int parse_id(const char **pp, struct proto_candump *rec, const char **why)
{
	const char *p = *pp;
	uint32_t id = 0;
	int n = 0;
	while (hexval(*p) >= 0 && n < 9) {
		id = (id << 4) | (uint32_t)hexval(*p++);
		n++;
	}
	if (*p != '#')
		return syntax(why, "expected ID#DATA (3 or 8 hex digits before '#')");
	if (n == 3 && id > CAN_SFF_MASK)
		return syntax(why, "a 3-digit (standard) CAN ID is 000..7FF; an ID above 7FF is "
				   "extended and has 8 digits");
	if (n == 8 && (id & (CAN_EFF_FLAG | CAN_RTR_FLAG)))
		return syntax(why, "an 8-digit CAN ID has bits 31 and 30 clear (candump writes "
				   "RTR as 'R', and 8 digits mean extended)");
	if (n == 5)
		return syntax(why, "CAN XL frames (5-digit prio/VCID) are not supported");
	if (n == 3)
		rec->frame.can_id = id;
	else if (n == 8)
		rec->frame.can_id = (id & CAN_ERR_FLAG) ? id : id | CAN_EFF_FLAG;
	else
		return syntax(why, "CAN ID must have 3 (standard) or 8 (extended) hex digits");
	*pp = p + 1;
	return PROTO_OK;
}

static bool fd_len_ok(unsigned n)
{
	return n <= 8 || n == 12 || n == 16 || n == 20 || n == 24 || n == 32 || n == 48 || n == 64;
}

/* Bytes as hex pairs, each optionally preceded by one '.' (parse_canframe's
 * rule: "11.22", ".11", "11." are fine, "11..22" is not). */
static int parse_data(const char **pp, struct proto_candump *rec, unsigned max, const char **why)
{
	const char *p = *pp;
	unsigned n = 0;
	for (;;) {
		if (*p == '.')
			p++;
		int hi = hexval(p[0]);
		if (hi < 0)
			break;
		int lo = hexval(p[1]);
		if (lo < 0)
			return syntax(why, "payload must be pairs of hex digits");
		if (n >= max)
			return syntax(why, max == CAN_MAX_DLEN ? "classic CAN payload over 8 bytes"
							       : "CAN FD payload over 64 bytes");
		rec->frame.data[n++] = (uint8_t)(hi << 4 | lo);
		p += 2;
	}
	rec->frame.len = (uint8_t)n;
	*pp = p;
	return PROTO_OK;
}

/* "_X" after 8 bytes (or after R8): the raw DLC 9..F of a classic frame. */
static int parse_len8_dlc(const char **pp, struct proto_candump *rec, const char **why)
{
	const char *p = *pp;
	if (*p != '_')
		return PROTO_OK;
	int d = hexval(p[1]);
	if (rec->frame.len != CAN_MAX_DLEN || d < 9)
		return syntax(why, "'_X' DLC needs 8 data bytes and X in 9..F");
	rec->len8_dlc = (uint8_t)d;
	*pp = p + 2;
	return PROTO_OK;
}

/* "R", "R5", "R8_C": a remote frame with its length, never with data. */
static int parse_rtr(const char **pp, struct proto_candump *rec, const char **why)
{
	const char *p = *pp + 1;
	if (rec->frame.can_id & CAN_ERR_FLAG)
		return syntax(why, "an error frame (bit 29 of the ID) cannot be a remote frame");
	rec->frame.can_id |= CAN_RTR_FLAG;
	if (*p >= '0' && *p <= '8')
		rec->frame.len = (uint8_t)(*p++ - '0');
	*pp = p;
	return parse_len8_dlc(pp, rec, why);
}

/* "##F<data>": CAN FD with its flags digit (BRS 1, ESI 2, FDF 4). */
static int parse_fd(const char **pp, struct proto_candump *rec, const char **why)
{
	const char *p = *pp;
	if (rec->frame.can_id & CAN_ERR_FLAG)
		return syntax(why, "an error frame (bit 29 of the ID) cannot be a CAN FD frame");
	int fl = hexval(p[1]);
	if (fl < 0)
		return syntax(why, "CAN FD frame needs a flags digit after '##'");
	rec->fd = true;
	rec->frame.flags = (uint8_t)fl;
	p += 2;
	int rc = parse_data(&p, rec, CANFD_MAX_DLEN, why);
	if (rc == PROTO_OK && !fd_len_ok(rec->frame.len))
		return syntax(why, "CAN FD payload length must be 0-8,12,16,20,24,32,48,64");
	*pp = p;
	return rc;
}

static int parse_frame(const char **pp, struct proto_candump *rec, const char **why)
{
	int rc = parse_id(pp, rec, why);
	if (rc < 0)
		return rc;
	if (**pp == '#')
		return parse_fd(pp, rec, why);
	if (**pp == 'R' || **pp == 'r')
		return parse_rtr(pp, rec, why);
	rc = parse_data(pp, rec, CAN_MAX_DLEN, why);
	return rc < 0 ? rc : parse_len8_dlc(pp, rec, why);
}

int proto_candump_parse(const char *line, struct proto_candump *rec, const char **why)
{
	if (!line || !rec)
		return PROTO_E_ARG;
	memset(rec, 0, sizeof(*rec));
	const char *p = skip_ws(line);
	if (*p == 0 || *p == '\n' || *p == '\r' || *p == '#')
		return PROTO_SKIP;
	int rc;
	if (*p == '(' && (rc = parse_time(&p, rec, why)) < 0)
		return rc;
	p = skip_ws(p);
	const char *tok_end = p + strcspn(p, " \t\r\n");
	if (!memchr(p, '#', (size_t)(tok_end - p))) {
		size_t n = (size_t)(tok_end - p);
		if (n == 0 || n >= sizeof(rec->iface))
			return syntax(why, "expected an interface name (max 15 chars) and ID#DATA");
		memcpy(rec->iface, p, n);
		p = skip_ws(tok_end);
	}
	if ((rc = parse_frame(&p, rec, why)) < 0)
		return rc;
	p = skip_ws(p);
	if ((*p == 'T' || *p == 'R') && (p[1] == 0 || isspace((unsigned char)p[1])))
		p = skip_ws(p + 1); /* direction marker of newer candump -x logs */
	if (*p && *p != '\n' && *p != '\r')
		return syntax(why, "unexpected text after the frame");
	return PROTO_OK;
}

/* What a candump line can say: a record outside it would be written as a
 * line that reads back as another frame (an SFF ID above 7FF, an RTR error
 * frame, flags beyond one hex digit ...), so the formatter refuses it and
 * parse(format(rec)) is always rec, except for what a line does not carry:
 * the data bytes of a remote frame and the flags of a classic one. */
static bool representable(const struct proto_candump *rec)
{
	const struct canfd_frame *f = &rec->frame;
	uint32_t id = f->can_id;
	bool err = id & CAN_ERR_FLAG, eff = id & CAN_EFF_FLAG, rtr = id & CAN_RTR_FLAG;
	size_t ifl = strnlen(rec->iface, sizeof(rec->iface));
	/* the interface is one word without '#' (that is the frame), and a
	 * line starting with '(' has a timestamp */
	if (ifl == sizeof(rec->iface) || rec->iface[strcspn(rec->iface, " \t\r\n#")] ||
	    (!rec->has_time && rec->iface[0] == '('))
		return false;
	if (rec->has_time && (rec->sec < 0 || rec->usec < 0 || rec->usec > 999999))
		return false;
	if (err && (eff || rtr || rec->fd))
		return false;
	if (!err && !eff && (id & ~(CAN_SFF_MASK | CAN_RTR_FLAG)))
		return false;
	if (rec->fd)
		return !rtr && f->flags <= 0xF && fd_len_ok(f->len) && !rec->len8_dlc;
	if (f->len > CAN_MAX_DLEN) /* flags are CAN FD's: not written, read back as 0 */
		return false;
	return !rec->len8_dlc ||
	       (f->len == CAN_MAX_DLEN && rec->len8_dlc > CAN_MAX_DLEN && rec->len8_dlc <= 15);
}

int proto_candump_format(const struct proto_candump *rec, char *buf, size_t len)
{
	if (!rec || !buf || !len || !representable(rec))
		return PROTO_E_ARG;
	size_t off = 0;
	int w;
#define EMIT(...)                                                                                  \
	do {                                                                                       \
		w = snprintf(buf + off, len - off, __VA_ARGS__);                                   \
		if (w < 0 || (size_t)w >= len - off)                                               \
			return PROTO_E_ARG;                                                        \
		off += (size_t)w;                                                                  \
	} while (0)
	const struct canfd_frame *f = &rec->frame;
	if (rec->has_time)
		EMIT("(%010" PRId64 ".%06d) ", rec->sec, (int)rec->usec);
	if (rec->iface[0])
		EMIT("%s ", rec->iface);
	if (f->can_id & CAN_ERR_FLAG)
		EMIT("%08X#", f->can_id & (CAN_ERR_MASK | CAN_ERR_FLAG));
	else if (f->can_id & CAN_EFF_FLAG)
		EMIT("%08X#", f->can_id & CAN_EFF_MASK);
	else
		EMIT("%03X#", f->can_id & CAN_SFF_MASK);
	if (rec->fd)
		EMIT("#%X", f->flags);
	if (!rec->fd && (f->can_id & CAN_RTR_FLAG)) {
		/* a remote frame has a length but no data: none is written */
		EMIT("R");
		if (f->len)
			EMIT("%u", f->len);
	} else {
		for (unsigned i = 0; i < f->len; i++)
			EMIT("%02X", f->data[i]);
	}
	if (rec->len8_dlc)
		EMIT("_%X", rec->len8_dlc);
#undef EMIT
	return (int)off;
}
