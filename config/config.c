/* config.c — defaults, the INI loader (inih) and cross-field validation.
 *
 * Every message is one line "NAME:LINE: [section] key = value: reason; what to
 * do".  Debian's libinih is built without INI_HANDLER_LINENO, so the handler
 * cannot ask inih for the line: we feed inih through our own reader, one
 * physical line per call, and count lines there.  The reader also strips
 * leading blanks, which switches off inih's multi-line continuation (an
 * indented "key = value" would otherwise be glued to the previous value)
 * without touching libinih's process-wide settings.
 */
#include "config/config.h"
#include "model/model_rigs.h"
#include "model/model_rules.h"
#include "config/config_impl.h"

#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define MAX_TRACKED 160 /* table keys + model parameters whose lines we remember */

/* ---- defaults -------------------------------------------------------------- */

static void *field(struct vibro_config *cfg, const struct config_key *k)
{
	return (char *)cfg + k->offset;
}

static const void *cfield(const struct vibro_config *cfg, const struct config_key *k)
{
	return (const char *)cfg + k->offset;
}

int config_set_number(struct vibro_config *cfg, const struct config_key *k, double v)
{
	void *f = field(cfg, k);
	switch (k->type) {
	case CONFIG_T_BOOL:
		*(bool *)f = v != 0;
		return 0;
	case CONFIG_T_U8:
		*(uint8_t *)f = (uint8_t)v;
		return 0;
	case CONFIG_T_U32:
		*(uint32_t *)f = (uint32_t)v;
		return 0;
	case CONFIG_T_I32:
		*(int32_t *)f = (int32_t)v;
		return 0;
	case CONFIG_T_F64:
		*(double *)f = v;
		return 0;
	case CONFIG_T_MS:
		*(double *)f = v / 1e3;
		return 0;
	case CONFIG_T_IFNAME:
	case CONFIG_T_PATH:
	case CONFIG_T_LAW:
	case CONFIG_T_STEP:
		break;
	}
	return -EINVAL;
}

static void set_default(struct vibro_config *cfg, const struct config_key *k)
{
	void *f = field(cfg, k);
	switch (k->type) {
	case CONFIG_T_IFNAME:
		snprintf(f, CONFIG_IFNAME_LEN, "%s", k->def_str);
		break;
	case CONFIG_T_PATH:
		snprintf(f, CONFIG_PATH_LEN, "%s", k->def_str);
		break;
	case CONFIG_T_LAW:
		*(uint8_t *)f = strcmp(k->def_str, "non_harmonic") == 0 ? PROTO_LAW_NON_HARMONIC
									: PROTO_LAW_HARMONIC;
		break;
	case CONFIG_T_STEP:
		break; /* the default program is empty */
	default:
		config_set_number(cfg, k, k->def);
		break;
	}
}

void config_defaults(struct vibro_config *cfg)
{
	memset(cfg, 0, sizeof(*cfg));
	proto_config_default(&cfg->core.proto);
	cfg->core.est.rig = model_params_default();
	for (size_t i = 0; i < config_key_count(); i++) {
		const struct config_key *k = config_key_at(i);
		if (!(k->flags & CONFIG_F_PROTO))
			set_default(cfg, k);
	}
}

/* ---- names ------------------------------------------------------------------- */

/* The config spells the bus's names (proto_mode_name, proto_law_name) in
 * lower case, and reads them in any case. */
static const char *lower_name(const char *name, char *buf, size_t len)
{
	size_t i = 0;
	for (; name[i] && i + 1 < len; i++)
		buf[i] = (char)tolower((unsigned char)name[i]);
	buf[i] = 0;
	return buf;
}

const char *config_strerror(int status)
{
	switch (status) {
	case CONFIG_OK:
		return "ok";
	case CONFIG_E_IO:
		return "cannot read the file";
	case CONFIG_E_SYNTAX:
		return "syntax error";
	case CONFIG_E_SECTION:
		return "unknown section";
	case CONFIG_E_KEY:
		return "unknown or repeated key";
	case CONFIG_E_VALUE:
		return "bad value";
	case CONFIG_E_RANGE:
		return "value out of range";
	case CONFIG_E_CONFLICT:
		return "conflicting values";
	case CONFIG_E_ARG:
		return "bad argument";
	}
	return "unknown status";
}

/* ---- value text ------------------------------------------------------------ */

void config_num_str(double v, char *buf, size_t len)
{
	/* Whole numbers in full ("800000", not "8e+05"): that is how people
	 * write pressures and rates. */
	if (v == floor(v) && fabs(v) < 1e15) {
		snprintf(buf, len, "%.0f", v);
		return;
	}
	for (int prec = 1; prec <= 17; prec++) {
		snprintf(buf, len, "%.*g", prec, v);
		if (strtod(buf, NULL) == v)
			return;
	}
}

void config_value_str(const struct vibro_config *cfg, const struct config_key *k, char *buf,
		      size_t len)
{
	const void *f = cfield(cfg, k);
	switch (k->type) {
	case CONFIG_T_BOOL:
		snprintf(buf, len, "%s", *(const bool *)f ? "true" : "false");
		break;
	case CONFIG_T_U8:
		snprintf(buf, len, (k->flags & CONFIG_F_HEX) ? "0x%02x" : "%u",
			 (unsigned)*(const uint8_t *)f);
		break;
	case CONFIG_T_U32:
		snprintf(buf, len, "%u", (unsigned)*(const uint32_t *)f);
		break;
	case CONFIG_T_I32:
		snprintf(buf, len, "%d", (int)*(const int32_t *)f);
		break;
	case CONFIG_T_F64:
		config_num_str(*(const double *)f, buf, len);
		break;
	case CONFIG_T_IFNAME:
	case CONFIG_T_PATH:
		snprintf(buf, len, "%s", (const char *)f);
		break;
	case CONFIG_T_LAW:
		snprintf(buf, len, "%s", proto_law_name(*(const uint8_t *)f));
		break;
	case CONFIG_T_STEP:
		snprintf(buf, len, "(%u steps)", cfg->core.prog.n);
		break;
	case CONFIG_T_MS:
		snprintf(buf, len, "%lld", llround(*(const double *)f * 1e3));
		break;
	}
}

void config_rig_str(const struct vibro_config *cfg, const struct model_param_desc *d, char *buf,
		    size_t len)
{
	double v = 0;
	model_param_get(&cfg->core.est.rig, d->key, &v);
	config_num_str(v, buf, len);
}

void config_step_str(const struct prog_step *s, char *buf, size_t len)
{
	char d[40] = "until_confirmed", f[40] = "", a[40] = "", n[32];
	if (!s->until_confirmed) {
		config_num_str(s->duration_s, n, sizeof(n));
		snprintf(d, sizeof(d), "%ss", n);
	}
	if (s->freq_hz > 0) {
		config_num_str(s->freq_hz, n, sizeof(n));
		snprintf(f, sizeof(f), " freq=%s", n);
	}
	if (s->amp_m > 0) {
		config_num_str(s->amp_m, n, sizeof(n));
		snprintf(a, sizeof(a), " amp=%s", n);
	}
	char mode[32];
	lower_name(proto_mode_name(s->mode), mode, sizeof(mode));
	if (s->law != PROTO_LAW_DEFAULT)
		snprintf(buf, len, "%s:%s %s%s%s", mode, proto_law_name(s->law), d, f, a);
	else
		snprintf(buf, len, "%s %s%s%s", mode, d, f, a);
}

void config_range_str(const struct config_key *k, char *buf, size_t len)
{
	char lo[32], hi[32];
	switch (k->type) {
	case CONFIG_T_BOOL:
		snprintf(buf, len, "true or false");
		return;
	case CONFIG_T_IFNAME:
		snprintf(buf, len, "an interface name of 1..%d characters", CONFIG_IFNAME_LEN - 1);
		return;
	case CONFIG_T_PATH:
		snprintf(buf, len, "an absolute directory of up to %d characters, or empty",
			 CONFIG_PATH_LEN - 1);
		return;
	case CONFIG_T_LAW:
		snprintf(buf, len, "harmonic or non_harmonic");
		return;
	case CONFIG_T_STEP:
		snprintf(buf, len, "up to %d step lines", CONFIG_MAX_STEPS);
		return;
	default:
		config_num_str(k->min, lo, sizeof(lo));
		config_num_str(k->max, hi, sizeof(hi));
		snprintf(buf, len, "%s..%s", lo, hi);
	}
}

/* ---- parsing of single values ---------------------------------------------- */

static bool parse_bool(const char *s, bool *out)
{
	static const char *const yes[] = { "true", "yes", "on", "1" };
	static const char *const no[] = { "false", "no", "off", "0" };
	for (size_t i = 0; i < 4; i++) {
		if (strcasecmp(s, yes[i]) == 0) {
			*out = true;
			return true;
		}
		if (strcasecmp(s, no[i]) == 0) {
			*out = false;
			return true;
		}
	}
	return false;
}

/* Decimal or 0x hex; no octal, because "010" meaning 8 is a trap in a config. */
static bool parse_int(const char *s, double *out)
{
	const char *p = s;
	bool neg = *p == '-';
	if (*p == '-' || *p == '+')
		p++;
	int base = (p[0] == '0' && (p[1] == 'x' || p[1] == 'X')) ? 16 : 10;
	if (base == 16)
		p += 2;
	if (!((base == 10 && *p >= '0' && *p <= '9') ||
	      (base == 16 && strchr("0123456789abcdefABCDEF", *p) && *p)))
		return false;
	char *end;
	errno = 0;
	unsigned long long v = strtoull(p, &end, base);
	if (*end || errno)
		return false;
	*out = neg ? -(double)v : (double)v;
	return true;
}

static bool parse_double(const char *s, double *out)
{
	char *end;
	if (!*s)
		return false;
	errno = 0;
	double v = strtod(s, &end);
	if (*end || errno || !isfinite(v))
		return false;
	*out = v;
	return true;
}

/* The config's spelling of a bus name is its lower case, exactly: what
 * the file says is what vibrod logs back. */
static bool config_spelling(const char *s, const char *name)
{
	char low[32];
	return strcmp(s, lower_name(name, low, sizeof(low))) == 0;
}

/* A law a config can name: "default" is what a command sends, not a law. */
static bool parse_law(const char *s, uint8_t *out)
{
	int law = proto_law_from_name(s);
	if (law >= 0 && !config_spelling(s, proto_law_name(law)))
		return false;
	if (law != PROTO_LAW_HARMONIC && law != PROTO_LAW_NON_HARMONIC)
		return false;
	*out = (uint8_t)law;
	return true;
}

static bool parse_mode(const char *s, uint8_t *out)
{
	int m = proto_mode_from_name(s);
	if (m < 0 || m > PROTO_MODE_LAST_COMMANDABLE || !config_spelling(s, proto_mode_name(m)))
		return false;
	*out = (uint8_t)m;
	return true;
}

/* What the kernel accepts as a device name (dev_valid_name()), less the
 * control characters, which a config file cannot carry. */
static bool valid_ifname(const char *s)
{
	size_t n = strlen(s);
	if (n == 0 || n >= CONFIG_IFNAME_LEN || strcmp(s, ".") == 0 || strcmp(s, "..") == 0)
		return false;
	for (const char *p = s; *p; p++)
		if (*p == '/' || *p == ':' || *p == ' ' || (unsigned char)*p < 0x20 || *p == 0x7f)
			return false;
	return true;
}

/* ---- the parser's state -------------------------------------------------- */

struct cfg_parse {
	struct vibro_config *cfg;
	const char *name; /* file name or the caller's label, for messages */
	FILE *file;	  /* source: a file ... */
	const char *text; /* ... or a string */
	size_t pos;
	unsigned line; /* physical line last handed to inih */
	int err;       /* first error, CONFIG_OK while none */
	unsigned err_line;
	char *msg;
	size_t msglen;
	unsigned key_line[MAX_TRACKED]; /* where each key was set, 0 = not set */
	bool has_text;			/* a line with more than blanks was read */
};

/* Messages go to one log line: a value with control characters in it (a
 * stray CR) must not break it. */
static void one_line(char *msg)
{
	for (; *msg; msg++)
		if ((unsigned char)*msg < 0x20 || *msg == 0x7f)
			*msg = '?';
}

static void perr(struct cfg_parse *p, int status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Keep only the first error: later ones are often consequences of it. */
static void perr(struct cfg_parse *p, int status, const char *fmt, ...)
{
	if (p->err)
		return;
	p->err = status;
	p->err_line = p->line;
	int n = p->line ? snprintf(p->msg, p->msglen, "%s:%u: ", p->name, p->line)
			: snprintf(p->msg, p->msglen, "%s: ", p->name);
	if (n < 0 || (size_t)n >= p->msglen)
		return;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(p->msg + n, p->msglen - (size_t)n, fmt, ap);
	va_end(ap);
	one_line(p->msg);
}

static int src_getc(struct cfg_parse *p)
{
	if (p->file)
		return getc(p->file);
	if (!p->text[p->pos])
		return EOF;
	return (unsigned char)p->text[p->pos++];
}

static bool known_section(const char *s, size_t n)
{
	for (const char *const *sec = config_sections; *sec; sec++)
		if (strlen(*sec) == n && strncmp(*sec, s, n) == 0)
			return true;
	return false;
}

static void list_sections(char *buf, size_t len)
{
	size_t n = 0;
	buf[0] = 0;
	for (const char *const *sec = config_sections; *sec && n < len; sec++) {
		int w = snprintf(buf + n, len - n, "%s[%s]", n ? ", " : "", *sec);
		if (w < 0)
			break;
		n += (size_t)w;
	}
}

/* A section header is checked here, where its line is known, rather than in
 * the handler: a misspelt section with no keys would otherwise pass. */
static void check_section_line(struct cfg_parse *p, const char *line)
{
	if (line[0] != '[')
		return;
	const char *end = strchr(line, ']');
	if (!end)
		return; /* inih reports the syntax error */
	size_t n = (size_t)(end - line - 1);
	if (known_section(line + 1, n))
		return;
	char known[160];
	list_sections(known, sizeof(known));
	perr(p, CONFIG_E_SECTION,
	     "unknown section [%.*s]; the sections are %s (names are case-sensitive)", (int)n,
	     line + 1, known);
}

/* A config file is text: a NUL would cut the value short where inih reads
 * it ("can0\0evil" loaded as "can0"), and other control characters are not
 * visible in an editor.  Tabs, and a CR ending the line (DOS), are fine. */
static void check_line_bytes(struct cfg_parse *p, const char *str, size_t n, unsigned col0)
{
	for (size_t i = 0; i < n; i++) {
		unsigned char ch = (unsigned char)str[i];
		if (ch == '\t' || (ch == '\r' && i + 1 == n) || (ch >= 0x20 && ch != 0x7f))
			continue;
		if (ch == 0)
			perr(p, CONFIG_E_SYNTAX,
			     "NUL byte at column %zu; a config file is text: remove it (a "
			     "truncated or binary file?)",
			     col0 + i + 1);
		else
			perr(p, CONFIG_E_SYNTAX,
			     "control character 0x%02X at column %zu; remove it (only tabs, and a "
			     "CR at the line end, are allowed)",
			     ch, col0 + i + 1);
		return;
	}
}

/* Whether a line has anything but blanks (and the UTF-8 byte order mark
 * inih skips): a file without any is refused as empty. */
static bool line_has_text(const char *str, unsigned line)
{
	if (line == 1 && strncmp(str, "\xef\xbb\xbf", 3) == 0)
		str += 3;
	return str[strspn(str, " \t\r")] != 0;
}

/* inih's reader: one physical line per call, so inih's count and ours agree. */
static char *cfg_reader(char *str, int num, void *stream)
{
	struct cfg_parse *p = stream;
	int c = src_getc(p);
	if (c == EOF)
		return NULL;
	p->line++;
	unsigned col0 = 0;
	for (; c == ' ' || c == '\t'; col0++)
		c = src_getc(p);
	/* inih needs room for "\r\n\0" beyond the longest line */
	size_t n = 0, cap = num > 3 ? (size_t)num - 3 : 0;
	if (cap > CONFIG_MAX_LINE)
		cap = CONFIG_MAX_LINE;
	bool too_long = false;
	for (; c != EOF && c != '\n'; c = src_getc(p)) {
		if (n < cap)
			str[n++] = (char)c;
		else
			too_long = true;
	}
	str[n] = 0;
	check_line_bytes(p, str, n, col0);
	if (too_long)
		perr(p, CONFIG_E_SYNTAX, "line longer than %zu characters; shorten it", cap);
	p->has_text = p->has_text || line_has_text(str, p->line);
	check_section_line(p, str);
	return str;
}

/* ---- the handler ------------------------------------------------------------ */

static void list_keys(const char *section, char *buf, size_t len)
{
	size_t n = 0;
	buf[0] = 0;
	for (size_t i = 0; i < config_key_count() && n < len; i++) {
		const struct config_key *k = config_key_at(i);
		if (strcmp(k->section, section) != 0)
			continue;
		int w = snprintf(buf + n, len - n, "%s%s", n ? ", " : "", k->key);
		if (w < 0)
			break;
		n += (size_t)w;
	}
}

/* A key given twice is an error: the later line silently winning is how typos
 * and stale copies survive in config files. */
static bool first_time(struct cfg_parse *p, size_t idx, const char *section, const char *name,
		       const char *value)
{
	if (idx >= MAX_TRACKED)
		return true;
	if (p->key_line[idx]) {
		perr(p, CONFIG_E_KEY,
		     "[%s] %s = %s: key given twice (first on line %u); keep one of the two lines",
		     section, name, value, p->key_line[idx]);
		return false;
	}
	p->key_line[idx] = p->line;
	return true;
}

/* [rig] preset = NAME replaces the whole rig, so it must come before the
 * file's other [rig] keys: after one it would silently undo that line. */
static void set_rig_preset(struct cfg_parse *p, const char *value)
{
	size_t base = config_key_count();
	const char *before = NULL;
	unsigned line = 0;
	for (size_t i = 0; i < model_param_count() && base + i < MAX_TRACKED; i++) {
		unsigned l = p->key_line[base + i];
		if (l && (!line || l < line)) {
			line = l;
			before = model_param_at(i)->key;
		}
	}
	if (before) {
		perr(p, CONFIG_E_KEY,
		     "[rig] preset = %s: comes after [rig] %s on line %u; move the preset line "
		     "above every other [rig] key (the keys after it change the preset)",
		     value, before, line);
		return;
	}
	if (!first_time(p, base + model_param_count(), "rig", "preset", value))
		return;
	if (model_rig_preset(value, &p->cfg->core.est.rig) != 0) {
		char names[200] = "";
		for (size_t i = 0, n = 0; model_rig_at(i) && n < sizeof(names); i++)
			n += (size_t)snprintf(names + n, sizeof(names) - n, "%s%s", i ? ", " : "",
					      model_rig_at(i)->name);
		perr(p, CONFIG_E_VALUE,
		     "[rig] preset = %s: unknown rig preset; write one of %s (vibro-plant rigs)",
		     value, names);
	}
}

static void set_rig(struct cfg_parse *p, const char *name, const char *value)
{
	if (strcmp(name, "preset") == 0) {
		set_rig_preset(p, value);
		return;
	}
	const struct model_param_desc *d = model_param_find(name);
	if (!d) {
		perr(p, CONFIG_E_KEY,
		     "[rig] %s = %s: unknown model parameter; the keys are those of "
		     "'vibro-plant params' and vibrod.conf(5) (m1, rk1, lk1, c3, ...)",
		     name, value);
		return;
	}
	size_t idx = config_key_count() + (size_t)(d - model_param_at(0));
	if (!first_time(p, idx, "rig", name, value))
		return;
	double v;
	char lo[32], hi[32], def[32];
	config_num_str(d->min, lo, sizeof(lo));
	config_num_str(d->max, hi, sizeof(hi));
	config_num_str(d->def, def, sizeof(def));
	/* The model variant may be given by name (variant = lap). */
	if (strcmp(name, "variant") == 0 && model_variant_find(value) >= 0) {
		v = model_variant_find(value);
	} else if (strcmp(name, "variant") == 0 && !parse_double(value, &v)) {
		perr(p, CONFIG_E_VALUE,
		     "[rig] variant = %s: unknown model variant; write one of seat, lap, cover, "
		     "eq9, series (docs/model.md 7.5) or its index 0..4",
		     value);
		return;
	} else if (!parse_double(value, &v)) {
		perr(p, CONFIG_E_VALUE,
		     "[rig] %s = %s: not a number; write a decimal number in %s, e.g. %s", name,
		     value, d->unit, def);
		return;
	}
	if (model_param_set(&p->cfg->core.est.rig, name, v) != 0)
		perr(p, CONFIG_E_RANGE,
		     "[rig] %s = %s: out of range %s..%s (%s); set a value in range or remove "
		     "the key for the default %s",
		     name, value, lo, hi, d->unit, def);
}

static void bad_number(struct cfg_parse *p, const struct config_key *k, const char *value,
		       const char *what)
{
	char def[32];
	struct vibro_config d;
	config_defaults(&d);
	config_value_str(&d, k, def, sizeof(def));
	perr(p, CONFIG_E_VALUE, "[%s] %s = %s: not %s; write e.g. %s%s%s", k->section, k->key,
	     value, what, def, *k->unit ? " " : "", *k->unit ? k->unit : "");
}

static void out_of_range(struct cfg_parse *p, const struct config_key *k, const char *value)
{
	char range[64], def[32];
	struct vibro_config d;
	config_defaults(&d);
	config_range_str(k, range, sizeof(range));
	config_value_str(&d, k, def, sizeof(def));
	perr(p, CONFIG_E_RANGE,
	     "[%s] %s = %s: out of range %s%s%s%s; set a value in range or remove the key for the "
	     "default %s",
	     k->section, k->key, value, range, *k->unit ? " (" : "", k->unit, *k->unit ? ")" : "",
	     def);
}

static void set_number(struct cfg_parse *p, const struct config_key *k, const char *value)
{
	double v;
	bool ok = k->type == CONFIG_T_F64 ? parse_double(value, &v) : parse_int(value, &v);
	if (!ok) {
		bad_number(p, k, value,
			   k->type == CONFIG_T_F64 ? "a number" : "an integer (decimal or 0x hex)");
		return;
	}
	if (!(v >= k->min && v <= k->max)) {
		out_of_range(p, k, value);
		return;
	}
	void *f = field(p->cfg, k);
	if (k->type == CONFIG_T_U8)
		*(uint8_t *)f = (uint8_t)v;
	else if (k->type == CONFIG_T_U32)
		*(uint32_t *)f = (uint32_t)v;
	else if (k->type == CONFIG_T_I32)
		*(int32_t *)f = (int32_t)v;
	else if (k->type == CONFIG_T_MS)
		*(double *)f = v / 1e3;
	else
		*(double *)f = v;
}

#define STEP_SYNTAX                                                                                \
	"write 'step = MODE[:LAW] DURATION|until_confirmed [freq=HZ] [amp=M]', e.g. "              \
	"'step = autovibration:harmonic 10s freq=17'"

static void bad_step(struct cfg_parse *p, const char *value, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void bad_step(struct cfg_parse *p, const char *value, const char *fmt, ...)
{
	char why[200];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(why, sizeof(why), fmt, ap);
	va_end(ap);
	perr(p, CONFIG_E_VALUE, "[program] step = %s: %s; %s", value, why, STEP_SYNTAX);
}

static bool step_mode(struct cfg_parse *p, const char *value, char *tok, struct prog_step *s)
{
	char *colon = strchr(tok, ':');
	if (colon)
		*colon = 0;
	if (!parse_mode(tok, &s->mode)) {
		bad_step(p, value,
			 "unknown mode '%s' (idle, air_cushion, autovibration, pulsating, "
			 "air_cushion_high)",
			 tok);
		return false;
	}
	s->law = PROTO_LAW_DEFAULT;
	if (!colon)
		return true;
	if (s->mode != PROTO_MODE_AUTOVIBRATION) {
		bad_step(p, value, "only autovibration has a law, not %s", tok);
		return false;
	}
	if (!parse_law(colon + 1, &s->law)) {
		bad_step(p, value, "unknown law '%s' (harmonic or non_harmonic)", colon + 1);
		return false;
	}
	return true;
}

static bool step_duration(struct cfg_parse *p, const char *value, char *tok, struct prog_step *s)
{
	if (strcmp(tok, "until_confirmed") == 0) {
		s->until_confirmed = true;
		return true;
	}
	size_t n = strlen(tok);
	if (n > 1 && tok[n - 1] == 's')
		tok[n - 1] = 0;
	if (!parse_double(tok, &s->duration_s)) {
		bad_step(p, value, "duration '%s' is not seconds (e.g. 10s) or until_confirmed",
			 tok);
		return false;
	}
	if (!(s->duration_s > 0 && s->duration_s <= 86400)) {
		bad_step(p, value, "duration %s s is outside 0 < DURATION <= 86400 s", tok);
		return false;
	}
	return true;
}

static bool step_target(struct cfg_parse *p, const char *value, char *tok, struct prog_step *s)
{
	bool freq = strncmp(tok, "freq=", 5) == 0, amp = strncmp(tok, "amp=", 4) == 0;
	if (!freq && !amp) {
		bad_step(p, value, "unexpected '%s' (only freq=HZ and amp=M may follow)", tok);
		return false;
	}
	if (s->mode != PROTO_MODE_AUTOVIBRATION) {
		bad_step(p, value, "'%s': targets are held in autovibration only", tok);
		return false;
	}
	double v;
	if (!parse_double(tok + (freq ? 5 : 4), &v)) {
		bad_step(p, value, "'%s' is not a number", tok);
		return false;
	}
	/* The paper's rig vibrates at 0..400 Hz with amplitudes of microns to ~1 cm. */
	if (freq ? !(v >= 0.1 && v <= 1000) : !(v >= 1e-7 && v <= 0.05)) {
		if (freq)
			bad_step(p, value, "'%s' is outside 0.1..1000 Hz", tok);
		else
			bad_step(p, value, "'%s' is outside 1e-07..0.05 m", tok);
		return false;
	}
	*(freq ? &s->freq_hz : &s->amp_m) = v;
	return true;
}

static void add_step(struct cfg_parse *p, const char *value)
{
	struct vibro_config *c = p->cfg;
	if (c->core.prog.n >= CONFIG_MAX_STEPS) {
		perr(p, CONFIG_E_RANGE,
		     "[program] step = %s: more than %d steps; shorten the program (loop = true "
		     "repeats it)",
		     value, CONFIG_MAX_STEPS);
		return;
	}
	char buf[256], *save = NULL;
	snprintf(buf, sizeof(buf), "%s", value);
	struct prog_step s = { .line = p->line };
	char *tok = strtok_r(buf, " \t", &save);
	if (!tok) {
		bad_step(p, value, "%s", "empty step");
		return;
	}
	if (!step_mode(p, value, tok, &s))
		return;
	tok = strtok_r(NULL, " \t", &save);
	if (!tok) {
		bad_step(p, value, "%s", "no duration");
		return;
	}
	if (!step_duration(p, value, tok, &s))
		return;
	while ((tok = strtok_r(NULL, " \t", &save)))
		if (!step_target(p, value, tok, &s))
			return;
	c->core.prog.step[c->core.prog.n++] = s;
}

static void set_value(struct cfg_parse *p, const struct config_key *k, const char *value)
{
	void *f = field(p->cfg, k);
	switch (k->type) {
	case CONFIG_T_BOOL:
		if (!parse_bool(value, f))
			perr(p, CONFIG_E_VALUE,
			     "[%s] %s = %s: not a boolean; write true or false (also yes/no, "
			     "on/off, "
			     "1/0)",
			     k->section, k->key, value);
		break;
	case CONFIG_T_IFNAME:
		if (!valid_ifname(value))
			perr(p, CONFIG_E_VALUE,
			     "[%s] %s = %s: not a network interface name; write 1..%d characters "
			     "without '/', ':' or blanks, e.g. can0",
			     k->section, k->key, value, CONFIG_IFNAME_LEN - 1);
		else
			snprintf(f, CONFIG_IFNAME_LEN, "%s", value);
		break;
	case CONFIG_T_PATH:
		if (value[0] && (value[0] != '/' || strlen(value) >= CONFIG_PATH_LEN))
			perr(p, CONFIG_E_VALUE,
			     "[%s] %s = %s: not an absolute directory; write a path starting "
			     "with '/' of up to %d characters, or nothing for the default",
			     k->section, k->key, value, CONFIG_PATH_LEN - 1);
		else
			snprintf(f, CONFIG_PATH_LEN, "%s", value);
		break;
	case CONFIG_T_LAW:
		if (!parse_law(value, f))
			perr(p, CONFIG_E_VALUE,
			     "[%s] %s = %s: unknown law; write harmonic or non_harmonic",
			     k->section, k->key, value);
		break;
	case CONFIG_T_STEP:
		add_step(p, value);
		break;
	default:
		set_number(p, k, value);
	}
}

static int cfg_handler(void *user, const char *section, const char *name, const char *value)
{
	struct cfg_parse *p = user;
	if (p->err)
		return 1; /* the first error is reported; do not pile up more */
	if (!*section) {
		perr(p, CONFIG_E_KEY,
		     "%s = %s: key outside any section; put it under its [section] (see "
		     "vibrod.conf(5))",
		     name, value);
		return 0;
	}
	if (!*value) {
		perr(p, CONFIG_E_VALUE,
		     "[%s] %s: empty value; give a value or remove the line for the default",
		     section, name);
		return 0;
	}
	if (strcmp(section, "rig") == 0) {
		set_rig(p, name, value);
		return !p->err;
	}
	const struct config_key *k = config_key_find(section, name);
	if (!k) {
		char known[400];
		list_keys(section, known, sizeof(known));
		perr(p, CONFIG_E_KEY, "[%s] %s = %s: unknown key; the keys of [%s] are %s", section,
		     name, value, section, known);
		return 0;
	}
	size_t idx = (size_t)(k - config_key_at(0));
	if (!(k->flags & CONFIG_F_REPEAT) && !first_time(p, idx, section, name, value))
		return 0;
	set_value(p, k, value);
	return !p->err;
}

/* ---- cross-field validation -------------------------------------------------- */

struct blame {
	const char *name;
	const unsigned *key_line; /* NULL: not from a file */
	char *msg;
	size_t msglen;
};

static unsigned key_line(const struct blame *b, const struct config_key *k)
{
	size_t idx = k ? (size_t)(k - config_key_at(0)) : MAX_TRACKED;
	return b->key_line && idx < MAX_TRACKED ? b->key_line[idx] : 0;
}

static int conflict(const struct blame *b, const struct vibro_config *cfg, const char *sec1,
		    const char *key1, const char *sec2, const char *key2, const char *fmt, ...)
    __attribute__((format(printf, 7, 8)));

/* A conflict involves one or two keys; the message starts with the one that
 * is in the file ("NAME:LINE: [section] key = value: reason"), so it always
 * points at a line when the file has anything to do with it.  The reason
 * names the other key.  Without any of them in the file: "NAME: [section]
 * key = value (default): reason". */
static int conflict(const struct blame *b, const struct vibro_config *cfg, const char *sec1,
		    const char *key1, const char *sec2, const char *key2, const char *fmt, ...)
{
	const struct config_key *k = key1 ? config_key_find(sec1, key1) : NULL;
	const struct config_key *k2 = key2 ? config_key_find(sec2, key2) : NULL;
	if (k2 && !key_line(b, k) && key_line(b, k2)) {
		k = k2;
		sec1 = sec2;
	}
	unsigned line = key_line(b, k);
	char val[64] = "?", where[32] = "";
	if (k)
		config_value_str(cfg, k, val, sizeof(val));
	if (line)
		snprintf(where, sizeof(where), ":%u", line);
	int n = k ? snprintf(b->msg, b->msglen, "%s%s: [%s] %s = %s%s: ", b->name, where, sec1,
			     k->key, val, line || !b->key_line ? "" : " (default)")
		  : snprintf(b->msg, b->msglen, "%s: [%s]: ", b->name, sec1);
	if (n >= 0 && (size_t)n < b->msglen) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(b->msg + n, b->msglen - (size_t)n, fmt, ap);
		va_end(ap);
	}
	one_line(b->msg);
	return CONFIG_E_CONFLICT;
}

static const char *const node_key[PROTO_NODE_COUNT] = { "daemon_id", "reg1_id", "reg2_id",
							"adc_id" };

static int check_nodes(const struct vibro_config *c, const struct blame *b)
{
	for (int j = 1; j < PROTO_NODE_COUNT; j++)
		for (int i = 0; i < j; i++)
			if (c->core.proto.node[i] == c->core.proto.node[j])
				return conflict(b, c, "nodes", node_key[j], "nodes", node_key[i],
						"%s and %s are both 0x%02x; give every node its "
						"own ID",
						node_key[i], node_key[j], c->core.proto.node[j]);
	char why[200] = "";
	if (proto_config_check(&c->core.proto, why, sizeof(why)) != 0)
		return conflict(b, c, "nodes", NULL, NULL, NULL,
				"the protocol settings are inconsistent: %s; fix the [nodes] or "
				"[limits] key it names",
				why);
	return CONFIG_OK;
}

static const char *const regime_key[MODE_SUP_COUNT] = { "air_cushion", "autovibration_harmonic",
							"autovibration_non_harmonic", "pulsating",
							"air_cushion_high" };

static int check_supply(const struct vibro_config *c, const struct blame *b, int r, int k)
{
	char key[64], lim[32], pk[32], v_s[32], lkey[32];
	double v = c->core.mode.supply_pa[r][k];
	snprintf(key, sizeof(key), "%s_p%d_pa", regime_key[r], k + 1);
	config_num_str(v, v_s, sizeof(v_s));
	config_num_str(c->core.proto.sp_max[k], lim, sizeof(lim));
	config_num_str(c->core.mode.overpressure_pa[k], pk, sizeof(pk));
	if (v > c->core.proto.sp_max[k]) {
		snprintf(lkey, sizeof(lkey), "reg%d_max_pa", k + 1);
		return conflict(b, c, "modes", key, "limits", lkey,
				"[modes] %s = %s Pa is above [limits] %s = %s Pa; lower the mode "
				"pressure or raise the limit",
				key, v_s, lkey, lim);
	}
	if (v >= c->core.mode.overpressure_pa[k]) {
		snprintf(lkey, sizeof(lkey), "pk%d_max_pa", k + 1);
		return conflict(b, c, "modes", key, "limits", lkey,
				"[modes] %s = %s Pa is not below [limits] %s = %s Pa, so the mode "
				"would fault; lower the mode pressure or raise the limit",
				key, v_s, lkey, pk);
	}
	return CONFIG_OK;
}

static int check_supplies(const struct vibro_config *c, const struct blame *b)
{
	for (int r = 0; r < MODE_SUP_COUNT; r++)
		for (int k = 0; k < 2; k++) {
			int rc = check_supply(c, b, r, k);
			if (rc)
				return rc;
		}
	return CONFIG_OK;
}

static int check_control(const struct vibro_config *c, const struct blame *b)
{
	long long status_ms = llround(c->core.status_period_s * 1e3);
	if ((uint64_t)status_ms * c->control.tick_hz < 1000)
		return conflict(b, c, "control", "status_period_ms", "control", "tick_hz",
				"status_period_ms = %lld is shorter than one tick at tick_hz = %u; "
				"raise it to at least %u ms",
				status_ms, c->control.tick_hz,
				(1000 + c->control.tick_hz - 1) / c->control.tick_hz);
	const int *ch = c->core.est.chan_elem;
	if (ch[0] < 0 && ch[1] < 0)
		return conflict(b, c, "control", "accel2_channel", "control", "accel1_channel",
				"accel1_channel and accel2_channel are both -1: no accelerometer "
				"at all; the observer needs at least the working body's, set "
				"accel2_channel to its ADC channel");
	if (ch[0] == ch[1])
		return conflict(b, c, "control", "accel2_channel", "control", "accel1_channel",
				"accel1_channel and accel2_channel are both %d; give each "
				"accelerometer its own ADC channel, or -1 for none",
				ch[0]);
	if (c->can.data_bitrate && !c->can.fd)
		return conflict(b, c, "can", "data_bitrate", "can", "fd",
				"a data phase bit rate needs fd = true; set fd = true or remove "
				"data_bitrate");
	return CONFIG_OK;
}

static int check_hold(const struct vibro_config *c, const struct blame *b)
{
	/* A zero gain would make the PI's integral gain infinite (hold_tune). */
	if (c->core.hold.freq_gain_hz_pa == 0)
		return conflict(b, c, "hold", "freq_gain_hz_pa", NULL, NULL,
				"freq_gain_hz_pa = 0: the hold loop is tuned as 1/gain; give "
				"df/dp measured on your rig (negative if the frequency falls)");
	if (c->core.hold.amp_gain_m_pa == 0)
		return conflict(b, c, "hold", "amp_gain_m_pa", NULL, NULL,
				"amp_gain_m_pa = 0: the hold loop is tuned as 1/gain; give dA/dp "
				"measured on your rig");
	return CONFIG_OK;
}

/* A directory the ini file can carry: inih strips a value's ends and cuts
 * it at " ;" (an inline comment), with no escape.  Set by hand (a test, a
 * future API) such a path would be written out as another path. */
static int check_paths(const struct vibro_config *c, const struct blame *b)
{
	for (size_t i = 0; i < config_key_count(); i++) {
		const struct config_key *k = config_key_at(i);
		if (k->type != CONFIG_T_PATH)
			continue;
		const char *v = (const char *)c + k->offset;
		size_t n = strlen(v);
		bool cut = false;
		for (size_t j = 1; j < n && !cut; j++)
			cut = v[j] == ';' && isspace((unsigned char)v[j - 1]);
		if (n && (cut || isspace((unsigned char)v[n - 1])))
			return conflict(b, c, k->section, k->key, NULL, NULL,
					"a directory ending in a space or with a space before ';' "
					"cannot be written in the file; rename the directory");
	}
	return CONFIG_OK;
}

/* The model's rule for a law (model/model_rules.h), as one line in why. */
static bool law_reachable(const struct vibro_config *c, uint8_t law, char *why, size_t whylen)
{
	const struct model_params *rig = &c->core.est.rig;
	enum model_verdict v = law == PROTO_LAW_NON_HARMONIC ? model_nonharmonic_reachable(rig)
							     : model_harmonic_reachable(rig);
	if (v != MODEL_REACHABLE)
		model_verdict_explain(v, rig, why, whylen);
	return v == MODEL_REACHABLE;
}

static int check_program(const struct vibro_config *c, const struct blame *b)
{
	char why[240];
	if (c->core.prog.n == 0 && c->core.prog.autostart)
		return conflict(b, c, "program", "autostart", NULL, NULL,
				"there is no step to run; add step lines or set autostart = false");
	if (c->core.prog.n == 0 && c->core.prog.loop)
		return conflict(b, c, "program", "loop", NULL, NULL,
				"there is no step to repeat; add step lines or set loop = false");
	if (!law_reachable(c, c->core.mode.default_law, why, sizeof(why)))
		return conflict(b, c, "modes", "autovibration_law", NULL, NULL, "%s", why);
	for (unsigned i = 0; i < c->core.prog.n; i++) {
		const struct prog_step *s = &c->core.prog.step[i];
		if (s->mode != PROTO_MODE_AUTOVIBRATION || s->law == PROTO_LAW_DEFAULT)
			continue;
		if (law_reachable(c, s->law, why, sizeof(why)))
			continue;
		char txt[CONFIG_STEP_STR_LEN], where[32] = "";
		config_step_str(s, txt, sizeof(txt));
		if (s->line)
			snprintf(where, sizeof(where), ":%u", s->line);
		snprintf(b->msg, b->msglen, "%s%s: [program] step = %s: %s", b->name, where, txt,
			 why);
		return CONFIG_E_CONFLICT;
	}
	return CONFIG_OK;
}

static int validate(const struct vibro_config *c, const struct blame *b)
{
	int rc = check_nodes(c, b);
	if (!rc)
		rc = check_supplies(c, b);
	if (!rc)
		rc = check_control(c, b);
	if (!rc)
		rc = check_hold(c, b);
	if (!rc)
		rc = check_program(c, b);
	if (!rc)
		rc = check_paths(c, b);
	return rc;
}

int config_validate(const struct vibro_config *cfg, char *err, size_t errlen)
{
	char dummy[1];
	if (!err || !errlen) {
		err = dummy;
		errlen = sizeof(dummy);
	}
	if (!cfg) {
		snprintf(err, errlen, "config_validate: no config given");
		return CONFIG_E_ARG;
	}
	struct blame b = { "config", NULL, err, errlen };
	return validate(cfg, &b);
}

/* ---- loaders -------------------------------------------------------------------- */

static int run_parse(struct cfg_parse *p, struct vibro_config *out)
{
	struct vibro_config tmp;
	config_defaults(&tmp);
	p->cfg = &tmp;
	int ret = ini_parse_stream(cfg_reader, p, cfg_handler, p);
	if (ret > 0 && (!p->err || (unsigned)ret < p->err_line)) {
		/* inih found a line that is none of the forms it knows, before any
		 * error of ours: report that one, it is the first in the file. */
		p->err = 0;
		p->line = (unsigned)ret;
		perr(p, CONFIG_E_SYNTAX,
		     "syntax error: expected '[section]', 'key = value' or a comment starting "
		     "with ';' or '#'; fix the line");
	} else if (ret < 0 && !p->err) {
		p->line = 0;
		perr(p, CONFIG_E_IO, "inih could not parse (status %d)", ret);
	}
	if (p->file && ferror(p->file) && !p->err) {
		perr(p, CONFIG_E_IO, "read error: %s; give a readable regular file",
		     strerror(errno));
	}
	if (!p->err && !p->has_text) {
		/* most likely a failed copy or write; an intentional "all defaults"
		 * file has at least a comment saying so */
		p->line = 0;
		perr(p, CONFIG_E_SYNTAX,
		     "the file is empty; write the keys to change (see vibrod.conf(5) and the "
		     "example config), or run without -c for the built-in defaults");
	}
	if (p->err)
		return p->err;
	struct blame b = { p->name, p->key_line, p->msg, p->msglen };
	int rc = validate(&tmp, &b);
	if (rc)
		return rc;
	*out = tmp;
	return CONFIG_OK;
}

int config_load_string(const char *text, const char *name, struct vibro_config *out, char *err,
		       size_t errlen)
{
	char dummy[1];
	if (!err || !errlen) {
		err = dummy;
		errlen = sizeof(dummy);
	}
	err[0] = 0;
	if (!text || !out) {
		snprintf(err, errlen, "config_load_string: no text or no output given");
		return CONFIG_E_ARG;
	}
	struct cfg_parse p = {
		.name = name ? name : "<string>", .text = text, .msg = err, .msglen = errlen
	};
	return run_parse(&p, out);
}

int config_load(const char *path, struct vibro_config *out, char *err, size_t errlen)
{
	char dummy[1];
	if (!err || !errlen) {
		err = dummy;
		errlen = sizeof(dummy);
	}
	err[0] = 0;
	if (!path || !out) {
		snprintf(err, errlen, "config_load: no path or no output given");
		return CONFIG_E_ARG;
	}
	FILE *f = fopen(path, "r");
	if (!f) {
		int e = errno;
		snprintf(err, errlen,
			 "%s: cannot open: %s; give an existing file with -c FILE, or no -c to use "
			 "the built-in defaults",
			 path, strerror(e));
		errno = e;
		return CONFIG_E_IO;
	}
	struct cfg_parse p = { .name = path, .file = f, .msg = err, .msglen = errlen };
	int rc = run_parse(&p, out);
	fclose(f);
	return rc;
}

int config_set(struct vibro_config *cfg, const char *section, const char *key, const char *value,
	       char *err, size_t errlen)
{
	char dummy[1];
	if (!err || !errlen) {
		err = dummy;
		errlen = sizeof(dummy);
	}
	err[0] = 0;
	if (!cfg || !section || !key || !value) {
		snprintf(err, errlen, "config_set: missing argument");
		return CONFIG_E_ARG;
	}
	struct vibro_config tmp = *cfg;
	struct cfg_parse p = { .cfg = &tmp, .name = "command line", .msg = err, .msglen = errlen };
	if (!known_section(section, strlen(section))) {
		char known[160];
		list_sections(known, sizeof(known));
		perr(&p, CONFIG_E_SECTION, "unknown section [%s]; the sections are %s", section,
		     known);
		return p.err;
	}
	cfg_handler(&p, section, key, value);
	if (p.err)
		return p.err;
	struct blame b = { p.name, NULL, err, errlen };
	int rc = validate(&tmp, &b);
	if (rc)
		return rc;
	*cfg = tmp;
	return CONFIG_OK;
}
