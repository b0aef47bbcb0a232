/* config.h — vibrod's configuration: one table of keys, one fixed-size struct.
 *
 * Every key (section, name, type, unit, default, range, doc, place in struct
 * vibro_config) is described once in config/config_table.c.  Parsing,
 * validation, defaults, config/vibrod.conf.example and docs/vibrod.conf.5 are
 * all driven by that table, so they cannot disagree.  The [rig] section is not
 * in that table: its keys are the model's own parameter table
 * (model/model.h, model_param_at()), the single definition of each model
 * parameter, so the daemon's rig and vibro-plant's --set use the same names.
 *
 * Units: pressures are GAUGE pressures in Pa, as on the bus (absolute = gauge
 * + 100000 Pa; the paper's ratio P/Pa = 1 + gauge/100000), [rig] values are SI.
 *
 * config_load() and config_load_string() are the only functions that read
 * anything; everything else is pure and never allocates.
 */
#ifndef VIBRO_CONFIG_H
#define VIBRO_CONFIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "daemon/core/core.h"
#include "gen/sink.h"
#include "model/model.h"
#include "protocol/proto.h"

#define CONFIG_DEFAULT_PATH "/etc/vibrod/vibrod.conf"
#define CONFIG_MAX_STEPS    PROG_MAX_STEPS /* [program] step lines */
#define CONFIG_IFNAME_LEN   16		   /* IFNAMSIZ, including the terminating NUL */
#define CONFIG_PATH_LEN                                                                            \
	160 /* [record] and [metrics] directories, with the NUL:                                   \
	     * "textfile_dir = " and 159 characters fit a line */

/* Status of the loader (protocol/status.h).  Every error comes with one line of text. */
enum config_status {
	CONFIG_OK = 0,
	CONFIG_E_BASE = VIBRO_E_CONFIG_BASE,
	CONFIG_E_IO = CONFIG_E_BASE - 1,       /* file cannot be opened or read */
	CONFIG_E_SYNTAX = CONFIG_E_BASE - 2,   /* not "[section]", "key = value" or a comment */
	CONFIG_E_SECTION = CONFIG_E_BASE - 3,  /* unknown section */
	CONFIG_E_KEY = CONFIG_E_BASE - 4,      /* unknown key, key outside a section, or twice */
	CONFIG_E_VALUE = CONFIG_E_BASE - 5,    /* value does not parse (number, bool, name, step) */
	CONFIG_E_RANGE = CONFIG_E_BASE - 6,    /* value outside the key's range */
	CONFIG_E_CONFLICT = CONFIG_E_BASE - 7, /* keys that are fine alone but not together */
	CONFIG_E_ARG = CONFIG_E_BASE - 8,      /* NULL argument */
	CONFIG_E_MAX = CONFIG_E_ARG,
};

/* The configuration: what the shell needs ([can], [realtime], the tick,
 * [record], [metrics]) beside the core's own configuration, which the core's
 * parts define (daemon/core/core.h: struct core_cfg holds struct mode_cfg,
 * prog_cfg, est_cfg, ...).  The key table's rows point straight into these
 * structs, so a setting is declared once, in config_table.c, and the daemon
 * hands &cfg.core to core_init() as it is: no copy, no second default. */
struct vibro_config {
	struct {
		char interface[CONFIG_IFNAME_LEN];
		bool fd;	       /* open the socket for CAN FD (CAN_RAW_FD_FRAMES) */
		uint32_t bitrate;      /* bit/s; 0 = leave the interface as it is */
		uint32_t data_bitrate; /* CAN FD data phase bit/s; 0 = leave as it is */
		uint32_t restart_ms;   /* bus-off automatic restart; 0 = off */
		uint32_t rcvbuf;       /* SO_RCVBUF(FORCE) bytes; 0 = system default */
	} can;
	struct {
		uint32_t tick_hz; /* control tick rate */
	} control;
	struct {
		bool mlock;	  /* mlockall(MCL_CURRENT | MCL_FUTURE) at start */
		int32_t priority; /* SCHED_FIFO priority 1..99; 0 = normal scheduling */
	} realtime;
	/* [nodes], [control], [limits], [modes], [hold], [program] and [rig]. */
	struct core_cfg core;
	/* [record]: the recorder (daemon/record.h); sizes in MiB, times in s. */
	struct {
		bool enabled;
		char dir[CONFIG_PATH_LEN]; /* "": $LOGS_DIRECTORY, else $STATE_DIRECTORY */
		uint32_t rotate_mb, rotate_s, max_total_mb;
	} record;
	/* [metrics]: the Prometheus textfile ("" dir: none). */
	struct {
		char textfile_dir[CONFIG_PATH_LEN];
	} metrics;
};

/* ---- loading ----------------------------------------------------------------- */

/* Built-in defaults: `vibrod -i vcan0` works against `vibro-plant bus` with
 * them.  Node IDs, scalings and set point limits come from
 * proto_config_default(), [rig] from model_params_default(). */
void config_defaults(struct vibro_config *cfg);

/* Defaults, then the file at path, then config_validate().  Returns CONFIG_OK
 * or a negative enum config_status; on error *out is left as it was (a reload
 * keeps the running config), err holds ONE line "FILE:LINE: [section] key =
 * value: reason; what to do", and for CONFIG_E_IO errno is fopen's. */
int config_load(const char *path, struct vibro_config *out, char *err, size_t errlen);
/* The same from a string; name is used in messages in place of a file name. */
int config_load_string(const char *text, const char *name, struct vibro_config *out, char *err,
		       size_t errlen);
/* Set one key of an already loaded config, as from the command line (e.g.
 * vibrod -i IFACE is config_set(cfg, "can", "interface", IFACE)): the same
 * parsing, range and cross-field checks as in a file; messages start with
 * "command line: ".  On error cfg is unchanged. */
int config_set(struct vibro_config *cfg, const char *section, const char *key, const char *value,
	       char *err, size_t errlen);
/* Cross-field checks of a complete config (also run by the loaders); on error
 * one line naming the key.  Pure. */
int config_validate(const struct vibro_config *cfg, char *err, size_t errlen);

/* ---- names -------------------------------------------------------------------- */

/* Names as they appear in the config and in logs. */
const char *config_strerror(int status);

/* ---- output -------------------------------------------------------------------- */

/* The config as INI text that config_load() reads back to the same values.
 * With docs, every key is preceded by its doc, unit, range and default as
 * comments: config_write_ini(defaults, true) is config/vibrod.conf.example
 * (gen/config_doc.c writes it and the man page). */
void config_write_ini(const struct vibro_config *cfg, bool docs, gen_sink put, void *ctx);

/* ---- the key table ------------------------------------------------------------- */

enum config_type {
	CONFIG_T_BOOL,	 /* bool: true/false, yes/no, on/off, 1/0 */
	CONFIG_T_U8,	 /* uint8_t, decimal or 0x hex */
	CONFIG_T_U32,	 /* uint32_t, decimal or 0x hex */
	CONFIG_T_I32,	 /* int32_t, decimal */
	CONFIG_T_F64,	 /* double, finite */
	CONFIG_T_IFNAME, /* char[CONFIG_IFNAME_LEN], a network interface name */
	CONFIG_T_PATH,	 /* char[CONFIG_PATH_LEN], an absolute directory or "" */
	CONFIG_T_LAW,	 /* uint8_t enum proto_law: harmonic or non_harmonic */
	CONFIG_T_STEP,	 /* a [program] step, appended to core.prog.step[] */
	CONFIG_T_MS,	 /* double seconds, written and read as whole milliseconds */
};

#define CONFIG_F_HEX	0x1u /* written in hex (node IDs) */
#define CONFIG_F_REPEAT 0x2u /* may be given more than once (step) */
#define CONFIG_F_PROTO	0x4u /* default from proto_config_default(), def unused */

struct config_key {
	const char *section;
	const char *key;
	enum config_type type;
	const char *unit;    /* "" when dimensionless or not a number */
	double def;	     /* default of numbers and bools (1 = true) */
	const char *def_str; /* default of names (interface, law) */
	double min, max;     /* accepted range of numbers (inclusive) */
	const char *doc;     /* one line */
	size_t offset;	     /* offsetof(struct vibro_config, ...), into a part's struct */
	unsigned flags;	     /* CONFIG_F_* */
};

/* Keys of every section except [rig]; index 0 .. config_key_count()-1, NULL beyond. */
size_t config_key_count(void);
const struct config_key *config_key_at(size_t i);
const struct config_key *config_key_find(const char *section, const char *key);
/* Sections in file order, NULL-terminated; "rig" is among them. */
extern const char *const config_sections[];

#endif
