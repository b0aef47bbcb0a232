/* sink.h — the one output type of every text generator: the DBC and
 * docs/protocol.md (gen/proto_doc.c), the example config and vibrod.conf(5)
 * (gen/config_doc.c, config_write_ini), the transition table of
 * docs/modes.md (gen/mode_doc.c).  Any layer may include it: the type
 * costs nothing, and only the generators in gen/ link gen_putf.
 */
#ifndef VIBRO_GEN_SINK_H
#define VIBRO_GEN_SINK_H

/* Called with each piece of text in order (NUL-terminated, no length
 * limit the caller has to know); ctx is the caller's: a FILE *, a buffer. */
typedef void (*gen_sink)(void *ctx, const char *text);

/* printf into a sink, one piece of up to 1023 bytes (gen/sink.c). */
void gen_putf(gen_sink put, void *ctx, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

#endif
