/* config_doc.c — config/vibrod.conf.example and docs/vibrod.conf.5, generated
 * from the config key table and the model's tables (parameters, rig presets)
 * so that neither can drift from what the loader accepts. */
#include "gen/gen.h"

#include <stdio.h>
#include <string.h>

#include "config/config.h"
#include "config/config_impl.h"
#include "model/model_rigs.h"

void gen_config_example(gen_sink put, void *ctx)
{
	struct vibro_config def;
	config_defaults(&def);
	config_write_ini(&def, true, put, ctx);
}

/* ---- man page ----------------------------------------------------------------- */

/* Text for roff: backslashes and minus signs escaped, no control character
 * at the start of a line. */
static void roff(gen_sink put, void *ctx, const char *s)
{
	char buf[1024];
	size_t n = 0;
	if (*s == '.' || *s == '\'')
		buf[n++] = '\\', buf[n++] = '&';
	for (; *s && n + 3 < sizeof(buf); s++) {
		if (*s == '\\')
			buf[n++] = '\\', buf[n++] = 'e';
		else if (*s == '-')
			buf[n++] = '\\', buf[n++] = '-';
		else
			buf[n++] = *s;
	}
	buf[n] = 0;
	put(ctx, buf);
}

static void man_item(gen_sink put, void *ctx, const char *key, const char *def, const char *doc,
		     const char *range, const char *unit)
{
	put(ctx, ".TP\n.B ");
	roff(put, ctx, key);
	put(ctx, "\n");
	roff(put, ctx, doc);
	put(ctx, ".\n.br\nRange ");
	roff(put, ctx, range);
	if (*unit) {
		put(ctx, " ");
		roff(put, ctx, unit);
	}
	put(ctx, "; default \\fB");
	roff(put, ctx, def[0] ? def : "empty");
	put(ctx, "\\fR.\n");
}

static void man_presets(gen_sink put, void *ctx)
{
	put(ctx, ".TP\n.B preset\n");
	roff(put, ctx, config_preset_doc);
	put(ctx, ".\nNot set by default: the keys below are the default rig.  The presets:\n");
	for (size_t i = 0; model_rig_at(i); i++) {
		const struct model_rig *r = model_rig_at(i);
		put(ctx, ".br\n\\fB");
		roff(put, ctx, r->name);
		put(ctx, "\\fR: ");
		roff(put, ctx, r->doc);
		put(ctx, " (");
		roff(put, ctx, r->source);
		put(ctx, ").\n");
	}
}

static void man_section(gen_sink put, void *ctx, const struct vibro_config *def, size_t s)
{
	const char *sec = config_sections[s];
	char dv[64], range[80], lo[32], hi[32];
	gen_putf(put, ctx, ".SS [%s]\n", sec);
	roff(put, ctx, config_section_doc(s));
	put(ctx, ".\n");
	if (strcmp(sec, "rig") == 0) {
		man_presets(put, ctx);
		for (size_t i = 0; i < model_param_count(); i++) {
			const struct model_param_desc *d = model_param_at(i);
			config_num_str(d->min, lo, sizeof(lo));
			config_num_str(d->max, hi, sizeof(hi));
			config_num_str(d->def, dv, sizeof(dv));
			snprintf(range, sizeof(range), "%s..%s", lo, hi);
			man_item(put, ctx, d->key, dv, d->doc, range, config_unit_text(d->unit));
		}
		return;
	}
	for (size_t i = 0; i < config_key_count(); i++) {
		const struct config_key *k = config_key_at(i);
		if (strcmp(k->section, sec) != 0)
			continue;
		config_range_str(k, range, sizeof(range));
		if (k->type == CONFIG_T_STEP)
			snprintf(dv, sizeof(dv), "none (empty program)");
		else
			config_value_str(def, k, dv, sizeof(dv));
		man_item(put, ctx, k->key, dv, k->doc, range, k->unit);
	}
}

#define STR_(x)		     #x
#define STR(x)		     STR_(x)
#define CONFIG_MAX_LINE_TEXT STR(CONFIG_MAX_LINE)

static const char man_head[] =
    ".TH VIBROD.CONF 5 \"\" \"vibrod\" \"File Formats\"\n"
    ".SH NAME\n"
    "vibrod.conf \\- configuration file of vibrod, the pneumatic vibroactuator daemon\n"
    ".SH SYNOPSIS\n"
    ".B " CONFIG_DEFAULT_PATH "\n"
    ".SH DESCRIPTION\n"
    ".B vibrod\n"
    "reads this file at start (or the file given with\n"
    ".BR \\-c )\n"
    "and again on SIGHUP.\n"
    "Without a file, the built\\-in defaults listed below apply; they let\n"
    ".B vibrod \\-i vcan0\n"
    "run against the simulated plant\n"
    ".BR \"vibro\\-plant bus \\-i vcan0\" .\n"
    ".PP\n"
    "The file is INI: lines\n"
    ".BI [ section ]\n"
    "and\n"
    ".IB key \" = \" value\\fR,\n"
    "comments start with ; or # at the beginning of a line, and a ; preceded\n"
    "by a blank starts a comment after a value.\n"
    "Leading blanks are ignored; a value never continues on the next line.\n"
    "A line may have up to " CONFIG_MAX_LINE_TEXT " characters.\n"
    "The file is text: a NUL byte or a control character other than a tab\n"
    "(or a CR ending the line) is an error, and so is an empty file; a file\n"
    "of comments only gives the defaults.\n"
    "Unknown sections and keys are errors, so a misspelt key cannot pass\n"
    "silently, and each key may appear once (except\n"
    ".BR step ).\n"
    "Booleans are true or false (also yes/no, on/off, 1/0); integers are\n"
    "decimal or 0x hexadecimal; numbers may use exponents (1e5).\n"
    ".PP\n"
    "Pressures are \\fIgauge\\fR pressures in Pa, as on the bus: 0 is vented to\n"
    "the atmosphere, absolute = gauge + 100000 Pa, and the paper's supply ratio\n"
    "P/Pa equals 1 + gauge/100000.\n"
    "The [rig] section uses SI units.\n"
    ".SH KEYS\n";

static const char man_tail[] =
    ".SH PROGRAM STEPS\n"
    "Each\n"
    ".B step\n"
    "line of [program] appends one step (at most 32):\n"
    ".PP\n"
    ".RS\n"
    ".B step =\n"
    ".IR MODE [: LAW ]\n"
    ".IR DURATION \\fBs\\fR| \\fBuntil_confirmed\\fR\n"
    ".RB [ freq= \\fIHZ\\fR]\n"
    ".RB [ amp= \\fIM\\fR]\n"
    ".RE\n"
    ".PP\n"
    ".I MODE\n"
    "is idle, air_cushion, autovibration, pulsating or air_cushion_high;\n"
    ".I LAW\n"
    "(autovibration only) is harmonic or non_harmonic, else the\n"
    ".B autovibration_law\n"
    "of [modes].\n"
    "Every step first ramps to the mode's supply pressures and waits until\n"
    "the observer confirms the regime (within\n"
    ".BR confirm_timeout_s ,\n"
    "else one retry, then FAULT); it then holds the mode for\n"
    ".I DURATION\n"
    "seconds (the s is optional; 0 < DURATION <= 86400), or moves on at once with\n"
    ".BR until_confirmed .\n"
    ".B freq=\n"
    "and\n"
    ".B amp=\n"
    "(autovibration only) ask the outer loop to hold a frequency in Hz or an\n"
    "amplitude in m.\n"
    "A law the configured rig cannot show is refused when the file is loaded:\n"
    "the non\\-harmonic law needs chambers of different length (lk1 and lk2\n"
    "differ by at least 5%).\n"
    ".SH ERRORS\n"
    "Any error stops the load; the running configuration stays as it was.\n"
    "The message is one line naming the file, the line, the key and what to do:\n"
    ".PP\n"
    ".RS\n"
    ".nf\n"
    "/etc/vibrod/vibrod.conf:12: [control] tick_hz = 50: out of range\n"
    "  100..10000 (Hz); set a value in range or remove the key for the default 1000\n"
    ".fi\n"
    ".RE\n"
    ".PP\n"
    "Conflicts between keys (two nodes with one ID, a mode pressure above its\n"
    "regulator's limit) name the key that has to change.\n"
    "At start an invalid file makes vibrod exit with status 78 (EX_CONFIG);\n"
    ".B vibrod \\-\\-check\\-config\n"
    ".I FILE\n"
    "checks a file and exits 0 or 78.\n"
    ".SH FILES\n"
    ".TP\n"
    ".I " CONFIG_DEFAULT_PATH "\n"
    "the configuration file\n"
    ".TP\n"
    ".I /etc/vibrod/vibrod.conf.example\n"
    "every key with its default and documentation (the same text as this page)\n"
    ".SH SEE ALSO\n"
    ".BR vibrod (8),\n"
    ".BR vibroctl (1)\n";

void gen_config_man(gen_sink put, void *ctx)
{
	struct vibro_config def;
	config_defaults(&def);
	put(ctx, man_head);
	for (size_t s = 0; config_sections[s]; s++)
		man_section(put, ctx, &def, s);
	put(ctx, man_tail);
}
