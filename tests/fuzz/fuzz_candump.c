/* fuzz_candump.c — the candump log parser on any line (the input up to its
 * first newline or NUL).  Invariants: it returns OK, SKIP or SYNTAX (with a
 * reason); a parsed frame has a length its format allows; formatting it
 * never overruns; format(parse(line)) parses back to the same record
 * (issue 12 item 8's round-trip bugs: tests/fuzz/regress/candump). */
#include <stdbool.h>
#include <string.h>

#include "protocol/proto.h"
#include "tests/fuzz/fuzz.h"

static bool same(const struct proto_candump *a, const struct proto_candump *b)
{
	return a->has_time == b->has_time && a->sec == b->sec && a->usec == b->usec &&
	       strcmp(a->iface, b->iface) == 0 && a->fd == b->fd && a->len8_dlc == b->len8_dlc &&
	       a->frame.can_id == b->frame.can_id && a->frame.len == b->frame.len &&
	       a->frame.flags == b->frame.flags &&
	       memcmp(a->frame.data, b->frame.data, a->frame.len) == 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char line[600];
	size_t n = 0;
	while (n < size && n < sizeof(line) - 1 && data[n] != '\n' && data[n] != '\0') {
		line[n] = (char)data[n];
		n++;
	}
	line[n] = '\0';
	struct proto_candump rec, again;
	const char *why = NULL;
	int rc = proto_candump_parse(line, &rec, &why);
	FUZZ_CHECK(rc == PROTO_OK || rc == PROTO_SKIP || rc == PROTO_E_SYNTAX, "parse returned %d",
		   rc);
	if (rc == PROTO_E_SYNTAX)
		FUZZ_CHECK(why && why[0], "a syntax error without a reason");
	if (rc != PROTO_OK)
		return 0;
	FUZZ_CHECK(rec.frame.len <= (rec.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN),
		   "length %u for a %s frame", rec.frame.len, rec.fd ? "FD" : "classic");
	char out[600];
	int len = proto_candump_format(&rec, out, sizeof(out));
	FUZZ_CHECK(len > 0 && (size_t)len < sizeof(out) && strlen(out) == (size_t)len,
		   "format returned %d", len);
	why = NULL;
	rc = proto_candump_parse(out, &again, &why);
	FUZZ_CHECK(rc == PROTO_OK && same(&rec, &again), "'%s' formats as '%s', which reads %s",
		   line, out, rc == PROTO_OK ? "as another frame" : why);
	return 0;
}
