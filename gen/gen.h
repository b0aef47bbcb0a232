/* gen.h — the documentation generators, one place for all of them.
 *
 * Each writes one committed file from the table that defines its facts, so
 * the file cannot drift: the host and unit tests compare the committed
 * copies with what these give now.  vibro-gen (gen/vibro-gen.c) prints each
 * to standard output; vibroctl dbc and vibroctl doc --markdown call the
 * protocol's.  Writers that a program needs at run time stay in their
 * module (config_write_ini in config/).
 *
 *   gen_dbc             protocol/vibro.dbc         protocol/proto_table.c
 *   gen_protocol_md     docs/protocol.md           protocol/proto_table.c
 *   gen_config_example  config/vibrod.conf.example config/config_table.c, model tables
 *   gen_config_man      docs/vibrod.conf.5         config/config_table.c, model tables
 *   gen_mode_table      docs/modes.md (markers)    daemon/core/mode.c mode_table[]
 */
#ifndef VIBRO_GEN_H
#define VIBRO_GEN_H

#include "gen/sink.h"
#include "protocol/proto.h"

/* DBC (Vector format) of every frame under cfg. */
void gen_dbc(const struct proto_config *cfg, gen_sink put, void *ctx);
/* docs/protocol.md: byte-level tables with defaults. */
void gen_protocol_md(const struct proto_config *cfg, gen_sink put, void *ctx);
/* config/vibrod.conf.example: every key with its default and doc. */
void gen_config_example(gen_sink put, void *ctx);
/* docs/vibrod.conf.5, the man page of the configuration file. */
void gen_config_man(gen_sink put, void *ctx);
/* The transition table of the mode machine in markdown (docs/modes.md
 * between its <!-- mode table begin/end --> markers). */
void gen_mode_table(gen_sink put, void *ctx);

#endif
