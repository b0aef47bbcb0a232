/* config_write.c — the config as INI text, from the key table and the model's
 * parameter table: what vibrod writes at run time, and with docs the example
 * file (gen/config_doc.c has the example and the man page). */
#include "config/config.h"
#include "config/config_impl.h"
#include "model/model_rigs.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static void putf(gen_sink put, void *ctx, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void putf(gen_sink put, void *ctx, const char *fmt, ...)
{
	char buf[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(buf, sizeof(buf), fmt, ap);
	va_end(ap);
	put(ctx, buf);
}

const char *config_unit_text(const char *unit)
{
	return strcmp(unit, "1") == 0 ? "" : unit;
}

/* Examples of steps, shown commented out: the default program is empty. */
static const char *const step_examples[] = {
	"air_cushion 2s",
	"autovibration:harmonic until_confirmed",
	"autovibration:harmonic 10s freq=17",
	"pulsating 5s",
	"air_cushion_high 3s",
	"idle 2s",
};
#define N_STEP_EXAMPLES (sizeof(step_examples) / sizeof(step_examples[0]))

static const char *const section_doc[] = {
	/* config_sections order */
	"the CAN interface",
	"CANopen nodes on the bus and their supervision",
	"the control loop",
	"real-time settings (need CAP_IPC_LOCK / CAP_SYS_NICE; degraded with one warning)",
	"safety limits: any of them exceeded is a FAULT (both supplies to 0)",
	"the rig: model parameters (paper Eq. 1-9), SI units, the keys of vibro-plant --set",
	("supply pressures of each mode (gauge Pa; idle is always 0) and transitions; "
	 "defaults from the paper: check them with vibro-plant map for your rig"),
	"holding a frequency or amplitude target in autovibration (one offset on both supplies)",
	"a program of mode steps, run at start (autostart) or on command",
	"recording every frame and every tick to files (off by default; docs/vibrod.md)",
	"metrics for Prometheus' node_exporter textfile collector (off by default)",
};

const char *config_section_doc(size_t s)
{
	return s < sizeof(section_doc) / sizeof(section_doc[0]) ? section_doc[s] : "";
}

static void ini_key(const struct vibro_config *cfg, const struct vibro_config *def,
		    const struct config_key *k, bool docs, gen_sink put, void *ctx)
{
	char val[CONFIG_PATH_LEN], dv[CONFIG_PATH_LEN], range[80];
	if (k->type == CONFIG_T_STEP) {
		if (docs) {
			putf(put, ctx, "; %s\n", k->doc);
			putf(put, ctx, "; (%s; the default program is empty), e.g.:\n", "up to 32");
			for (size_t i = 0; i < N_STEP_EXAMPLES; i++)
				putf(put, ctx, ";step = %s\n", step_examples[i]);
		}
		char step[CONFIG_STEP_STR_LEN];
		for (unsigned i = 0; i < cfg->core.prog.n; i++) {
			config_step_str(&cfg->core.prog.step[i], step, sizeof(step));
			putf(put, ctx, "step = %s\n", step);
		}
		return;
	}
	config_value_str(cfg, k, val, sizeof(val));
	if (docs) {
		config_value_str(def, k, dv, sizeof(dv));
		config_range_str(k, range, sizeof(range));
		putf(put, ctx, "; %s\n; %s%s%s, default %s\n", k->doc, range, *k->unit ? " " : "",
		     k->unit, dv[0] ? dv : "empty");
	}
	/* inih takes " ;" as the start of a comment, so "interface = ;x" would
	 * read back empty: a value starting with ';' follows '=' directly.  An
	 * empty value is the default, and the parser refuses "key =": it is
	 * written commented out. */
	putf(put, ctx, "%s%s =%s%s\n", val[0] ? "" : ";", k->key, val[0] == ';' ? "" : " ", val);
}

const char config_preset_doc[] =
    "a named rig (vibro-plant rigs lists them): the whole rig of the preset, then the "
    "[rig] keys after it on top; it must come before every other [rig] key";

/* The preset is not kept: the rig is written as its expanded keys, which
 * read back as the same rig. */
static void ini_rig(const struct vibro_config *cfg, bool docs, gen_sink put, void *ctx)
{
	char val[32], lo[32], hi[32], dv[32];
	if (docs) {
		putf(put, ctx, "; %s\n; one of", config_preset_doc);
		for (size_t i = 0; model_rig_at(i); i++)
			putf(put, ctx, "%s %s", i ? "," : "", model_rig_at(i)->name);
		putf(put, ctx, "; the keys below are the default rig\n;preset = default\n");
	}
	for (size_t i = 0; i < model_param_count(); i++) {
		const struct model_param_desc *d = model_param_at(i);
		config_rig_str(cfg, d, val, sizeof(val));
		if (docs) {
			config_num_str(d->min, lo, sizeof(lo));
			config_num_str(d->max, hi, sizeof(hi));
			config_num_str(d->def, dv, sizeof(dv));
			putf(put, ctx, "; %s\n; %s..%s%s%s, default %s\n", d->doc, lo, hi,
			     *config_unit_text(d->unit) ? " " : "", config_unit_text(d->unit), dv);
		}
		putf(put, ctx, "%s = %s\n", d->key, val);
	}
}

void config_write_ini(const struct vibro_config *cfg, bool docs, gen_sink put, void *ctx)
{
	struct vibro_config def;
	config_defaults(&def);
	if (docs)
		put(ctx,
		    "; vibrod.conf: configuration of vibrod(8), described in vibrod.conf(5).\n"
		    "; Generated from vibrod's key table: every key is shown with its built-in\n"
		    "; default; remove a key to get the default.  Unknown sections and keys are\n"
		    "; errors.  Pressures are GAUGE Pa (absolute = gauge + 100000 Pa; the\n"
		    "; paper's ratio P/Pa = 1 + gauge/100000).  Comments start with ; or #.\n");
	for (size_t s = 0; config_sections[s]; s++) {
		const char *sec = config_sections[s];
		if (docs)
			putf(put, ctx, "\n; ---- %s\n", config_section_doc(s));
		putf(put, ctx, "%s[%s]\n", docs ? "" : (s ? "\n" : ""), sec);
		if (strcmp(sec, "rig") == 0) {
			ini_rig(cfg, docs, put, ctx);
			continue;
		}
		for (size_t i = 0; i < config_key_count(); i++) {
			const struct config_key *k = config_key_at(i);
			if (strcmp(k->section, sec) == 0)
				ini_key(cfg, &def, k, docs, put, ctx);
		}
	}
}
