/* fuzz_decode.c — every frame decoder on any identifier, flags, length and
 * payload.  Invariants: decode returns one defined class; a frame that
 * decodes re-encodes bit for bit (encode(decode(f)) == f); decode_as of
 * every frame agrees with decode; the text and JSON formatters and the
 * error description never overrun.
 *
 * Input: byte 0 picks the identifier (one of the table's frames, or any
 * 11-bit one, now and then with the EFF/RTR/ERR flag bits), byte 1 the
 * length and classic/FD, the rest is the payload. */
#include <stdbool.h>
#include <string.h>

#include "protocol/proto.h"
#include "tests/fuzz/fuzz.h"

static void frame_from(struct fuzz_in *in, const struct proto_config *cfg, struct canfd_frame *f,
		       bool *fd)
{
	uint8_t how = fuzz_u8(in), lb = fuzz_u8(in);
	memset(f, 0, sizeof(*f));
	if (how < 0xC0) {
		enum proto_frame fr = (enum proto_frame)(how % PROTO_F_COUNT);
		f->can_id = proto_cob_id(cfg, fr);
	} else {
		f->can_id = fuzz_u16(in) & CAN_SFF_MASK;
		if (how >= 0xF0)
			f->can_id |= (uint32_t)1u << (29 + how % 3); /* ERR, RTR or EFF */
	}
	*fd = (lb & 0x80) != 0;
	f->len = (uint8_t)((lb & 0x7F) % (*fd ? CANFD_MAX_DLEN + 1 : CAN_MAX_DLEN + 1));
	size_t n = in->n < f->len ? in->n : f->len;
	memcpy(f->data, in->p, n);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct proto_config cfg;
	static bool init;
	if (!init) {
		proto_config_default(&cfg);
		init = true;
	}
	struct fuzz_in in = { data, size };
	struct canfd_frame f, back;
	bool fd;
	frame_from(&in, &cfg, &f, &fd);
	struct proto_event ev;
	int rc = proto_decode(&cfg, &f, fd, &ev);
	FUZZ_CHECK(rc == PROTO_OK || (rc <= PROTO_E_ID && rc >= PROTO_E_FORMAT),
		   "decode returned %d", rc);
	char line[4096];
	int frc = proto_format_frame(&cfg, &f, fd, false, line, sizeof(line));
	FUZZ_CHECK(frc == rc && memchr(line, '\0', sizeof(line)), "text format %d vs decode %d",
		   frc, rc);
	frc = proto_format_frame(&cfg, &f, fd, true, line, sizeof(line));
	FUZZ_CHECK(frc == rc && memchr(line, '\0', sizeof(line)), "JSON format %d vs decode %d",
		   frc, rc);
	for (int w = 0; w < PROTO_F_COUNT; w++) {
		struct proto_event ev2, scratch;
		int rc2 = proto_decode_as(&cfg, (enum proto_frame)w, &f, fd, &scratch.u, &ev2);
		if (rc == PROTO_OK && ev.frame == w)
			FUZZ_CHECK(rc2 == PROTO_OK, "decode ok as %s, decode_as %d",
				   proto_frames[w].name, rc2);
		else if (rc2 == PROTO_OK)
			FUZZ_CHECK(ev.frame == w && ev.kind == PROTO_K_NMT,
				   "decode_as(%s) ok, decode %d", proto_frames[w].name, rc);
	}
	if (rc < 0) {
		proto_describe_error(&cfg, &ev, rc, line, sizeof(line));
		FUZZ_CHECK(memchr(line, '\0', sizeof(line)) != NULL, "error text not terminated");
		return 0;
	}
	int erc = proto_encode(&cfg, ev.frame, &ev.u, &back);
	FUZZ_CHECK(erc == PROTO_OK && back.can_id == f.can_id && back.len == f.len &&
		       memcmp(back.data, f.data, f.len) == 0,
		   "%s: encode(decode(f)) != f (encode %d)", proto_frames[ev.frame].name, erc);
	return 0;
}
