/* test_config.c — the configuration module (config/): defaults, every key,
 * every class of error and its message, the [rig] keys through the model
 * table, and the generated example file. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "tests/unit/support.h"
#include "config/config.h"
#include "model/model_rules.h"
#include "config/config_impl.h"
#include "daemon/core/core.h"
#include "gen/gen.h"
#include "model/model_rigs.h"

#define NAME "t.conf"

static char err[512];

static void ini_of(const struct vibro_config *cfg, struct test_text *t)
{
	t->n = 0;
	t->buf[0] = 0;
	config_write_ini(cfg, false, test_put_text, t);
}

/* Equal texts, or a failure naming the first line that differs. */
static void assert_same_text(const char *got, const char *want)
{
	size_t line = 1, start = 0, i = 0;
	for (; got[i] && got[i] == want[i]; i++)
		if (got[i] == '\n') {
			line++;
			start = i + 1;
		}
	if (got[i] == want[i])
		return;
	const char *g = got + start, *w = want + start;
	fail_msg("line %zu differs: got '%.*s', want '%.*s'", line, (int)strcspn(g, "\n"), g,
		 (int)strcspn(w, "\n"), w);
}

static int load(const char *text, struct vibro_config *cfg)
{
	err[0] = 0;
	return config_load_string(text, NAME, cfg, err, sizeof(err));
}

/* The error must be ONE line that names the place and the key. */
static void expect_error(const char *text, int status, const char *where, const char *key)
{
	struct vibro_config cfg;
	int rc = load(text, &cfg);
	if (rc != status || !strstr(err, where) || !strstr(err, key) || strchr(err, '\n'))
		fail_msg("config:\n%s\nwant status %d with '%s' and '%s', got %d: %s", text, status,
			 where, key, rc, err);
}

/* ---- defaults ------------------------------------------------------------------ */

static void test_defaults_valid_and_as_documented(void **state)
{
	(void)state;
	struct vibro_config c;
	config_defaults(&c);
	assert_int_equal(config_validate(&c, err, sizeof(err)), CONFIG_OK);
	struct proto_config pc;
	proto_config_default(&pc);
	assert_string_equal(c.can.interface, "vcan0");
	assert_false(c.can.fd);
	assert_int_equal(c.can.bitrate, 0);
	assert_int_equal(c.can.restart_ms, 0);
	assert_memory_equal(c.core.proto.node, pc.node, sizeof(pc.node));
	assert_int_equal(c.core.proto.node[PROTO_NODE_DAEMON], 1);
	assert_int_equal(c.core.proto.node[PROTO_NODE_REG1], 0x10);
	assert_int_equal(c.core.proto.node[PROTO_NODE_REG2], 0x11);
	assert_int_equal(c.core.proto.node[PROTO_NODE_ADC], 0x20);
	assert_true(c.core.proto.sp_max[0] == pc.sp_max[0] &&
		    c.core.proto.sp_max[1] == pc.sp_max[1]);
	assert_int_equal(llround(c.core.hb_period_s * 1e3), 100);
	for (int n = PROTO_NODE_REG1; n < PROTO_NODE_COUNT; n++) {
		assert_int_equal(llround(c.core.consumer_timeout_s[n - PROTO_NODE_REG1] * 1e3),
				 500);
		assert_true(c.core.required[n - PROTO_NODE_REG1]);
	}
	assert_int_equal(c.control.tick_hz, 1000);
	assert_true(c.core.safe_stop_timeout_s == 2.0);
	assert_true(c.core.est.fs == 2000);
	assert_int_equal(c.core.est.chan_elem[0], 0);
	assert_int_equal(c.core.est.chan_elem[1], 1);
	assert_false(c.realtime.mlock);
	assert_int_equal(c.realtime.priority, 0);
	struct model_params mp = model_params_default();
	assert_memory_equal(&c.core.est.rig, &mp, sizeof(mp));
	assert_true(c.core.mode.supply_pa[MODE_SUP_HARMONIC][0] == 60e3);
	assert_true(c.core.mode.supply_pa[MODE_SUP_HARMONIC][1] == 100e3);
	assert_true(c.core.mode.supply_pa[MODE_SUP_PULSATING][0] == 0);
	assert_int_equal(c.core.mode.default_law, PROTO_LAW_HARMONIC);
	assert_int_equal(c.core.prog.n, 0);
	assert_false(c.core.prog.autostart);
}

/* The table's default of every key is what config_defaults() gives. */
static void test_table_defaults_match_struct(void **state)
{
	(void)state;
	struct vibro_config c;
	config_defaults(&c);
	char v[64], d[64];
	for (size_t i = 0; i < config_key_count(); i++) {
		const struct config_key *k = config_key_at(i);
		if (k->flags & CONFIG_F_PROTO || k->type == CONFIG_T_STEP)
			continue;
		config_value_str(&c, k, v, sizeof(v));
		if (k->type == CONFIG_T_IFNAME || k->type == CONFIG_T_LAW ||
		    k->type == CONFIG_T_PATH)
			snprintf(d, sizeof(d), "%s", k->def_str);
		else if (k->type == CONFIG_T_BOOL)
			snprintf(d, sizeof(d), "%s", k->def ? "true" : "false");
		else
			config_num_str(k->def, d, sizeof(d));
		if (strcmp(v, d) != 0)
			fail_msg("[%s] %s: struct default %s, table default %s", k->section, k->key,
				 v, d);
		if (k->type != CONFIG_T_BOOL && k->type != CONFIG_T_IFNAME &&
		    k->type != CONFIG_T_LAW && k->type != CONFIG_T_PATH &&
		    !(k->def >= k->min && k->def <= k->max))
			fail_msg("[%s] %s: default outside its own range", k->section, k->key);
	}
}

/* A zero gain would make the hold's integral gain infinite (hold_tune). */
static void test_zero_hold_gain_refused(void **state)
{
	(void)state;
	expect_error("[hold]\nfreq_gain_hz_pa = 0\n", CONFIG_E_CONFLICT, NAME ":2",
		     "freq_gain_hz_pa");
}

/* An empty file is a failed copy more often than a wish for the defaults:
 * refused, without a line number; a file that only has comments is fine. */
static void test_empty_file_refused_comments_give_defaults(void **state)
{
	(void)state;
	struct vibro_config c, d;
	static struct test_text a, b;
	static const char *const empty[] = { "", "\n", " \t\r\n\n", "\xef\xbb\xbf\r\n" };
	for (size_t i = 0; i < sizeof(empty) / sizeof(empty[0]); i++)
		expect_error(empty[i], CONFIG_E_SYNTAX, NAME ": the file is empty", "-c");
	assert_int_equal(load("; every key at its default\n", &c), CONFIG_OK);
	config_defaults(&d);
	ini_of(&c, &a);
	ini_of(&d, &b);
	assert_same_text(a.buf, b.buf);
	assert_int_equal(load("; only a comment\n# another\n\n[can]\n", &c), CONFIG_OK);
	/* DOS line ends and a UTF-8 byte order mark are fine */
	assert_int_equal(load("\xef\xbb\xbf[control]\r\ntick_hz = 500\r\n", &c), CONFIG_OK);
	assert_int_equal(c.control.tick_hz, 500);
}

/* ---- every key ------------------------------------------------------------------ */

/* A valid value different from the default, or NULL to use the midpoint. */
static const char *special_value(const struct config_key *k, const char **extra)
{
	*extra = "";
	if (strcmp(k->key, "accel1_channel") == 0 || strcmp(k->key, "accel2_channel") == 0)
		return "2";
	if (strcmp(k->key, "data_bitrate") == 0) {
		*extra = "[can]\nfd = true\n";
		return "2000000";
	}
	if (strcmp(k->key, "autovibration_law") == 0) {
		*extra = "[rig]\nlk1 = 0.01\n";
		return "non_harmonic";
	}
	if (strcmp(k->key, "reg1_max_pa") == 0 || strcmp(k->key, "reg2_max_pa") == 0)
		return "600000";
	if (strcmp(k->key, "loop") == 0 || strcmp(k->key, "autostart") == 0) {
		*extra = "[program]\nstep = idle 1s\n";
		return "true";
	}
	if (k->type == CONFIG_T_IFNAME)
		return "can1";
	if (k->type == CONFIG_T_PATH)
		return "/var/tmp/vibro";
	/* Gains may have either sign but not be 0, the middle of their range. */
	if (strcmp(k->key, "freq_gain_hz_pa") == 0 || strcmp(k->key, "amp_gain_m_pa") == 0)
		return "-2.5e-06";
	return NULL;
}

static void test_every_key_parses(void **state)
{
	(void)state;
	char text[512], val[64], got[64], def[64];
	struct vibro_config c, d;
	config_defaults(&d);
	for (size_t i = 0; i < config_key_count(); i++) {
		const struct config_key *k = config_key_at(i);
		if (k->type == CONFIG_T_STEP)
			continue;
		const char *extra;
		const char *sv = special_value(k, &extra);
		if (sv)
			snprintf(val, sizeof(val), "%s", sv);
		else if (k->type == CONFIG_T_BOOL)
			snprintf(val, sizeof(val), "%s", k->def ? "false" : "true");
		else {
			double m = (k->min + k->max) / 2;
			if (k->type != CONFIG_T_F64)
				m = floor(m);
			config_num_str(m, val, sizeof(val));
		}
		snprintf(text, sizeof(text), "%s[%s]\n%s = %s\n", extra, k->section, k->key, val);
		if (load(text, &c) != CONFIG_OK)
			fail_msg("%s-> %s", text, err);
		config_value_str(&c, k, got, sizeof(got));
		config_value_str(&d, k, def, sizeof(def));
		if (strcmp(got, def) == 0)
			fail_msg("%s-> still the default %s", text, def);
		if (strtod(got, NULL) != strtod(val, NULL) && strcmp(got, val) != 0)
			fail_msg("%s-> %s", text, got);
	}
}

/* Direct field checks: the generic test above reads fields through the same
 * offsets it writes, so a wrong offset in the table would pass it. */
static void test_keys_land_in_their_fields(void **state)
{
	(void)state;
	struct vibro_config c;
	const char *text = "[can]\n"
			   "interface = can1\n"
			   "fd = yes\n"
			   "bitrate = 500000\n"
			   "data_bitrate = 2000000\n"
			   "restart_ms = 100\n"
			   "[nodes]\n"
			   "daemon_id = 0x02\n"
			   "reg1_id = 0x12\n"
			   "reg2_id = 19\n"
			   "adc_id = 0x21\n"
			   "heartbeat_ms = 50\n"
			   "reg2_timeout_ms = 300\n"
			   "adc_required = off\n"
			   "[control]\n"
			   "tick_hz = 2000\n"
			   "safe_stop_timeout_s = 1.5\n"
			   "status_period_ms = 20\n"
			   "adc_rate_hz = 5000\n"
			   "accel1_channel = -1\n"
			   "[realtime]\n"
			   "mlock = true\n"
			   "priority = 80\n"
			   "[limits]\n"
			   "reg2_max_pa = 700000\n"
			   "pk1_max_pa = 850000\n"
			   "track_tol_pa = 15000\n"
			   "track_time_s = 0.5\n"
			   "[modes]\n"
			   "pulsating_p2_pa = 300000\n"
			   "air_cushion_p1_pa = 12e3\n"
			   "ramp_pa_s = 1e5\n"
			   "confirm_timeout_s = 4\n";
	assert_int_equal(load(text, &c), CONFIG_OK);
	assert_string_equal(c.can.interface, "can1");
	assert_true(c.can.fd);
	assert_int_equal(c.can.bitrate, 500000);
	assert_int_equal(c.can.data_bitrate, 2000000);
	assert_int_equal(c.can.restart_ms, 100);
	assert_int_equal(c.core.proto.node[PROTO_NODE_DAEMON], 2);
	assert_int_equal(c.core.proto.node[PROTO_NODE_REG1], 0x12);
	assert_int_equal(c.core.proto.node[PROTO_NODE_REG2], 19);
	assert_int_equal(c.core.proto.node[PROTO_NODE_ADC], 0x21);
	assert_int_equal(llround(c.core.hb_period_s * 1e3), 50);
	assert_int_equal(
	    llround(c.core.consumer_timeout_s[PROTO_NODE_REG1 - PROTO_NODE_REG1] * 1e3), 500);
	assert_int_equal(
	    llround(c.core.consumer_timeout_s[PROTO_NODE_REG2 - PROTO_NODE_REG1] * 1e3), 300);
	assert_false(c.core.required[PROTO_NODE_ADC - PROTO_NODE_REG1]);
	assert_true(c.core.required[PROTO_NODE_REG1 - PROTO_NODE_REG1]);
	assert_int_equal(c.control.tick_hz, 2000);
	assert_true(c.core.safe_stop_timeout_s == 1.5);
	assert_int_equal(llround(c.core.status_period_s * 1e3), 20);
	assert_true(c.core.est.fs == 5000);
	assert_int_equal(c.core.est.chan_elem[0], -1);
	assert_true(c.realtime.mlock);
	assert_int_equal(c.realtime.priority, 80);
	assert_true(c.core.proto.sp_max[1] == 700000);
	assert_true(c.core.proto.sp_max[0] == 800000);
	assert_true(c.core.mode.overpressure_pa[0] == 850000);
	assert_true(c.core.mode.track_tol_pa == 15000);
	assert_true(c.core.mode.track_time_s == 0.5);
	assert_true(c.core.mode.supply_pa[MODE_SUP_PULSATING][1] == 300000);
	assert_true(c.core.mode.supply_pa[MODE_SUP_AIR_CUSHION][0] == 12000);
	assert_true(c.core.mode.ramp_pa_s == 1e5);
	assert_true(c.core.mode.confirm_timeout_s == 4);
}

static void test_program_steps(void **state)
{
	(void)state;
	struct vibro_config c;
	const char *text = "[program]\n"
			   "step = air_cushion 2s\n"
			   "  step = autovibration:harmonic until_confirmed ; indented, comment\n"
			   "step = autovibration 10 freq=17 amp=0.001\n"
			   "step = idle 0.5s\n"
			   "loop = yes\n"
			   "autostart = on\n";
	assert_int_equal(load(text, &c), CONFIG_OK);
	assert_int_equal(c.core.prog.n, 4);
	assert_true(c.core.prog.loop && c.core.prog.autostart);
	const struct prog_step *s = c.core.prog.step;
	assert_int_equal(s[0].mode, PROTO_MODE_AIR_CUSHION);
	assert_true(s[0].duration_s == 2 && !s[0].until_confirmed);
	assert_int_equal(s[0].line, 2);
	assert_int_equal(s[1].mode, PROTO_MODE_AUTOVIBRATION);
	assert_int_equal(s[1].law, PROTO_LAW_HARMONIC);
	assert_true(s[1].until_confirmed);
	assert_int_equal(s[1].line, 3);
	assert_int_equal(s[2].law, PROTO_LAW_DEFAULT);
	assert_true(s[2].duration_s == 10 && s[2].freq_hz == 17 && s[2].amp_m == 0.001);
	assert_int_equal(s[3].mode, PROTO_MODE_IDLE);
	assert_true(s[3].duration_s == 0.5);
}

/* ---- [rig] through the model table --------------------------------------------- */

static void test_rig_keys_from_model_table(void **state)
{
	(void)state;
	struct vibro_config c;
	assert_int_equal(load("[rig]\nm1 = 2.5\nlk2 = 0.03\n", &c), CONFIG_OK);
	assert_true(c.core.est.rig.ch[0].m == 2.5);
	assert_true(c.core.est.rig.ch[1].lk == 0.03);
	char text[128], num[32];
	for (size_t i = 0; i < model_param_count(); i++) {
		const struct model_param_desc *d = model_param_at(i);
		double want = d->min + (d->max - d->min) / 3;
		if (strcmp(d->key, "variant") == 0)
			want = floor(want); /* an index: only whole numbers */
		config_num_str(want, num, sizeof(num));
		snprintf(text, sizeof(text), "[rig]\n%s = %s\n", d->key, num);
		if (load(text, &c) != CONFIG_OK)
			fail_msg("%s-> %s", text, err);
		double got = -1;
		assert_int_equal(model_param_get(&c.core.est.rig, d->key, &got), 0);
		if (got != want)
			fail_msg("%s-> %g", text, got);
	}
	expect_error("[rig]\nm1 = 1000\n", CONFIG_E_RANGE, NAME ":2:", "m1");
	expect_error("[rig]\nm1 = 1000\n", CONFIG_E_RANGE, "0.01..100 (kg)", "default 1");
	expect_error("[rig]\nmass1 = 1\n", CONFIG_E_KEY, NAME ":2:", "mass1");
	expect_error("[rig]\nm1 = heavy\n", CONFIG_E_VALUE, NAME ":2:", "m1");
	expect_error("[rig]\nm1 = 1\nm1 = 2\n", CONFIG_E_KEY, NAME ":3:", "first on line 2");
	/* The model variant by name or index (docs/model.md 7.5). */
	assert_int_equal(load("[rig]\nvariant = eq9\n", &c), CONFIG_OK);
	assert_int_equal(model_variant_of(&c.core.est.rig), MODEL_V_EQ9);
	assert_int_equal(load("[rig]\nvariant = 1\n", &c), CONFIG_OK);
	assert_int_equal(model_variant_of(&c.core.est.rig), MODEL_V_LAP);
	expect_error("[rig]\nvariant = nosuch\n", CONFIG_E_VALUE, NAME ":2:", "variant");
	expect_error("[rig]\nvariant = 1.5\n", CONFIG_E_RANGE, NAME ":2:", "variant");
}

/* ---- errors ---------------------------------------------------------------------- */

/* [rig] preset = NAME: the preset of model/model_rigs.c, then the file's
 * other [rig] keys on top; a preset after one of them is refused (it would
 * undo that line), and the written file round-trips as expanded keys. */
static void test_rig_preset(void **state)
{
	(void)state;
	struct vibro_config c, back;
	struct model_params want;
	static struct test_text a, b;
	assert_true(config_key_count() + model_param_count() < 160); /* lines tracked */
	assert_int_equal(model_rig_preset("stand_build", &want), 0);
	assert_int_equal(load("[rig]\npreset = stand_build\n", &c), CONFIG_OK);
	assert_memory_equal(&c.core.est.rig, &want, sizeof(want));
	/* the law the default rig cannot show is fine on the preset */
	assert_int_equal(load("[rig]\npreset = stand_build\n[modes]\nautovibration_law = "
			      "non_harmonic\n",
			      &c),
			 CONFIG_OK);
	assert_int_equal(load("[modes]\nramp_pa_s = 100000\n[rig]\n; the stand\npreset = "
			      "stand_build\nlk1 = 0.02\nc3 = 0\n",
			      &c),
			 CONFIG_OK);
	assert_true(c.core.est.rig.ch[0].lk == 0.02 && c.core.est.rig.c3 == 0.0);
	assert_true(c.core.est.rig.ch[1].lk == want.ch[1].lk &&
		    c.core.est.rig.ch[0].r == want.ch[0].r);
	ini_of(&c, &a);
	if (load(a.buf, &back) != CONFIG_OK)
		fail_msg("%s\n-> %s", a.buf, err);
	assert_memory_equal(&back.core.est.rig, &c.core.est.rig, sizeof(want));
	ini_of(&back, &b);
	assert_same_text(a.buf, b.buf);
	assert_int_equal(load("[rig]\npreset = default\n", &c), CONFIG_OK);
	want = model_params_default();
	assert_memory_equal(&c.core.est.rig, &want, sizeof(want));
	expect_error("[rig]\nm1 = 2\nlk1 = 0.02\npreset = stand_build\n", CONFIG_E_KEY,
		     NAME ":4:", "after [rig] m1 on line 2");
	expect_error("[rig]\nlk1 = 0.02\n[modes]\nramp_pa_s = 1e5\n[rig]\npreset = default\n",
		     CONFIG_E_KEY, NAME ":6:", "lk1 on line 2");
	expect_error("[rig]\npreset = law_c\n", CONFIG_E_VALUE,
		     NAME ":2:", "write one of default, two_exciters, stand_build");
	expect_error("[rig]\npreset = default\npreset = stand_build\n", CONFIG_E_KEY,
		     NAME ":3:", "first on line 2");
	/* one setting on its own (config_set) replaces the whole rig */
	config_defaults(&c);
	c.core.est.rig.c3 = 0.0;
	assert_int_equal(config_set(&c, "rig", "preset", "stand_build", err, sizeof(err)),
			 CONFIG_OK);
	assert_int_equal(model_rig_preset("stand_build", &want), 0);
	assert_memory_equal(&c.core.est.rig, &want, sizeof(want));
}

static void test_error_message_format(void **state)
{
	(void)state;
	struct vibro_config c;
	assert_int_equal(load("[control]\ntick_hz = 50\n", &c), CONFIG_E_RANGE);
	assert_string_equal(err, "t.conf:2: [control] tick_hz = 50: out of range 100..10000 (Hz); "
				 "set a value in range or remove the key for the default 1000");
}

static void test_unknown_section_and_key(void **state)
{
	(void)state;
	expect_error("[can]\ninterface = can0\n[contorl]\ntick_hz = 500\n", CONFIG_E_SECTION,
		     NAME ":3:", "[contorl]");
	/* a misspelt section with no keys in it is still an error */
	expect_error("[can]\n\n[realtme]\n", CONFIG_E_SECTION, NAME ":3:", "realtme");
	expect_error("[Can]\n", CONFIG_E_SECTION, NAME ":1:", "[Can]");
	expect_error("[control]\ntick_hz = 500\ntikc_hz = 5\n", CONFIG_E_KEY,
		     NAME ":3:", "tikc_hz");
	expect_error("[control]\ntikc_hz = 5\n", CONFIG_E_KEY, "tick_hz", "known" /* list */);
	expect_error("tick_hz = 500\n", CONFIG_E_KEY, NAME ":1:", "tick_hz");
	expect_error("[control]\ntick_hz = 500\ntick_hz = 600\n", CONFIG_E_KEY,
		     NAME ":3:", "first on line 2");
}

static void test_bad_values(void **state)
{
	(void)state;
	expect_error("[control]\ntick_hz = 1k\n", CONFIG_E_VALUE, NAME ":2:", "tick_hz");
	expect_error("[control]\ntick_hz = -5\n", CONFIG_E_RANGE, NAME ":2:", "tick_hz");
	expect_error("[control]\ntick_hz = 1000.5\n", CONFIG_E_VALUE, NAME ":2:", "tick_hz");
	expect_error("[control]\ntick_hz = 010\n", CONFIG_E_RANGE, NAME ":2:", "tick_hz");
	expect_error("[control]\nsafe_stop_timeout_s = nan\n", CONFIG_E_VALUE,
		     NAME ":2:", "safe_stop_timeout_s");
	expect_error("[control]\nsafe_stop_timeout_s = 2 s\n", CONFIG_E_VALUE,
		     NAME ":2:", "safe_stop_timeout_s");
	expect_error("[control]\nsafe_stop_timeout_s =\n", CONFIG_E_VALUE,
		     NAME ":2:", "safe_stop_timeout_s");
	expect_error("[nodes]\nreg1_id = 0x80\n", CONFIG_E_RANGE, NAME ":2:", "reg1_id");
	expect_error("[nodes]\nreg1_id = 0xZZ\n", CONFIG_E_VALUE, NAME ":2:", "reg1_id");
	expect_error("[realtime]\nmlock = maybe\n", CONFIG_E_VALUE, NAME ":2:", "mlock");
	expect_error("[realtime]\npriority = 100\n", CONFIG_E_RANGE, NAME ":2:", "priority");
	expect_error("[can]\ninterface = a/b\n", CONFIG_E_VALUE, NAME ":2:", "interface");
	expect_error("[can]\ninterface = averyveryverylongname\n", CONFIG_E_VALUE,
		     NAME ":2:", "interface");
	expect_error("[modes]\nautovibration_law = chaotic\n", CONFIG_E_VALUE,
		     NAME ":2:", "autovibration_law");
	expect_error("[modes]\npulsating_p2_pa = -1\n", CONFIG_E_RANGE,
		     NAME ":2:", "pulsating_p2_pa");
}

static void test_bad_program_steps(void **state)
{
	(void)state;
	const char *bad[] = {
		"step = chaos 2s",		     /* unknown mode */
		"step = pulsating:harmonic 2s",	     /* law on a mode without laws */
		"step = autovibration:chaotic 2s",   /* unknown law */
		"step = air_cushion",		     /* no duration */
		"step = air_cushion two",	     /* bad duration */
		"step = air_cushion 0s",	     /* not positive */
		"step = air_cushion -3",	     /* not positive */
		"step = air_cushion 2s freq=10",     /* target outside autovibration */
		"step = autovibration 2s freq=abc",  /* bad number */
		"step = autovibration 2s freq=5000", /* out of range */
		"step = autovibration 2s speed=3",   /* unknown token */
		"step = AIR_CUSHION 2s",	     /* names are case-sensitive */
	};
	char text[128];
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		snprintf(text, sizeof(text), "[program]\nstep = idle 1s\n%s\n", bad[i]);
		expect_error(text, CONFIG_E_VALUE, NAME ":3:", "[program] step");
	}
	/* the law is fine alone, but the default rig has lk1 == lk2 */
	expect_error("[program]\nstep = idle 1s\nstep = autovibration:non_harmonic 5s\n",
		     CONFIG_E_CONFLICT, NAME ":3:", "lk1");
	struct vibro_config c;
	assert_int_equal(
	    load("[rig]\nlk1 = 0.01\n[program]\nstep = autovibration:non_harmonic 5s\n", &c),
	    CONFIG_OK);
	static char many[4096];
	size_t n = (size_t)snprintf(many, sizeof(many), "[program]\n");
	for (int i = 0; i < CONFIG_MAX_STEPS + 1; i++)
		n += (size_t)snprintf(many + n, sizeof(many) - n, "step = idle 1s\n");
	expect_error(many, CONFIG_E_RANGE, NAME ":34:", "step");
	expect_error("[program]\nautostart = true\n", CONFIG_E_CONFLICT, NAME ":2:", "autostart");
	expect_error("[program]\nloop = true\n", CONFIG_E_CONFLICT, NAME ":2:", "loop");
}

static void test_conflicts_name_the_key(void **state)
{
	(void)state;
	/* reg1 takes regulator 2's default ID: the line is the one in the file */
	expect_error("[nodes]\nreg1_id = 0x11\n", CONFIG_E_CONFLICT, NAME ":2: [nodes] reg1_id",
		     "reg2_id");
	expect_error("[nodes]\nadc_id = 0x10\n", CONFIG_E_CONFLICT, NAME ":2:", "reg1_id");
	expect_error("[nodes]\nadc_id = 1\n", CONFIG_E_CONFLICT, NAME ":2:", "daemon_id");
	/* a mode pressure above the regulator limit: either key may be in the file */
	expect_error("[limits]\n\nreg2_max_pa = 200000\n", CONFIG_E_CONFLICT,
		     NAME ":3: [limits] reg2_max_pa", "pulsating_p2_pa");
	expect_error("[modes]\npulsating_p2_pa = 850000\n", CONFIG_E_CONFLICT,
		     NAME ":2: [modes] pulsating_p2_pa", "reg2_max_pa");
	expect_error("[limits]\npk1_max_pa = 400000\n", CONFIG_E_CONFLICT,
		     NAME ":2:", "air_cushion_high_p1_pa");
	expect_error("[control]\nstatus_period_ms = 1\ntick_hz = 500\n", CONFIG_E_CONFLICT,
		     NAME ":2:", "status_period_ms");
	expect_error("[control]\naccel2_channel = 0\n", CONFIG_E_CONFLICT,
		     NAME ":2:", "accel1_channel");
	expect_error("[control]\naccel1_channel = -1\naccel2_channel = -1\n", CONFIG_E_CONFLICT,
		     NAME ":3:", "accel2_channel");
	expect_error("[can]\ndata_bitrate = 2000000\n", CONFIG_E_CONFLICT, NAME ":2:", "fd");
	expect_error("[modes]\nautovibration_law = non_harmonic\n", CONFIG_E_CONFLICT,
		     NAME ":2:", "lk1");
}

static void test_syntax_and_io_errors(void **state)
{
	(void)state;
	expect_error("[can]\nthis line has no equals sign\n", CONFIG_E_SYNTAX,
		     NAME ":2:", "syntax");
	expect_error("[can\ninterface = can0\n", CONFIG_E_SYNTAX, NAME ":1:", "syntax");
	/* a syntax error before a bad key is the one reported */
	expect_error("[can]\nnonsense\ntikc = 1\n", CONFIG_E_SYNTAX, NAME ":2:", "syntax");
	static char longline[400];
	memset(longline, 0, sizeof(longline));
	snprintf(longline, sizeof(longline), "[can]\n; ");
	memset(longline + strlen(longline), 'x', 300);
	strcat(longline, "\ninterface = can0\n");
	expect_error(longline, CONFIG_E_SYNTAX, NAME ":2:", "longer than");
	struct vibro_config c;
	err[0] = 0;
	assert_int_equal(config_load("/nonexistent/vibrod.conf", &c, err, sizeof(err)),
			 CONFIG_E_IO);
	assert_non_null(strstr(err, "/nonexistent/vibrod.conf"));
	assert_int_equal(errno, ENOENT);
}

/* A NUL cut a value short where inih read it ("can0\\0evil" loaded as
 * "can0"); control characters are refused too, with file:line:column.
 * Tabs and a CR at the line end are text. */
static void test_nul_and_control_characters_refused(void **state)
{
	(void)state;
	expect_error("[can]\ninterface = can\x01x\n", CONFIG_E_SYNTAX,
		     NAME ":2:", "control character 0x01 at column 16");
	expect_error("[can]\n; a comment \x1b[31m red\n", CONFIG_E_SYNTAX,
		     NAME ":2:", "control character 0x1B at column 13");
	expect_error("[can]\r\ninterface = a\rb\r\n", CONFIG_E_SYNTAX,
		     NAME ":2:", "control character 0x0D at column 14");
	expect_error("[control]\n  tick_hz = 500\x7f\n", CONFIG_E_SYNTAX,
		     NAME ":2:", "control character 0x7F at column 16");
	struct vibro_config c;
	assert_int_equal(load("[can]\r\n\tinterface\t=\tcan1\t\r\n", &c), CONFIG_OK);
	assert_string_equal(c.can.interface, "can1");

	/* a NUL can only come from a file */
	char path[] = "/tmp/test_config_XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	static const char nul[] = "[can]\ninterface = can0\0evil\n";
	assert_int_equal(write(fd, nul, sizeof(nul) - 1), (ssize_t)(sizeof(nul) - 1));
	close(fd);
	err[0] = 0;
	int rc = config_load(path, &c, err, sizeof(err));
	unlink(path);
	char want[64];
	snprintf(want, sizeof(want), "%s:2: NUL byte at column 17", path);
	if (rc != CONFIG_E_SYNTAX || strncmp(err, want, strlen(want)) != 0)
		fail_msg("want status %d and '%s...', got %d: %s", CONFIG_E_SYNTAX, want, rc, err);
}

/* A failed load leaves the running config alone (SIGHUP keeps it). */
static void test_failed_load_keeps_config(void **state)
{
	(void)state;
	struct vibro_config c;
	assert_int_equal(load("[control]\ntick_hz = 777\n", &c), CONFIG_OK);
	assert_int_equal(load("[control]\ntick_hz = 500\nbogus = 1\n", &c), CONFIG_E_KEY);
	assert_int_equal(c.control.tick_hz, 777);
}

static void test_config_set(void **state)
{
	(void)state;
	struct vibro_config c;
	config_defaults(&c);
	assert_int_equal(config_set(&c, "can", "interface", "vcan1", err, sizeof(err)), CONFIG_OK);
	assert_string_equal(c.can.interface, "vcan1");
	assert_int_equal(config_set(&c, "rig", "lk1", "0.01", err, sizeof(err)), CONFIG_OK);
	assert_true(c.core.est.rig.ch[0].lk == 0.01);
	assert_int_equal(config_set(&c, "can", "interface", "a/b", err, sizeof(err)),
			 CONFIG_E_VALUE);
	assert_non_null(strstr(err, "command line: [can] interface = a/b"));
	assert_string_equal(c.can.interface, "vcan1");
	assert_int_equal(config_set(&c, "nodes", "reg1_id", "0x11", err, sizeof(err)),
			 CONFIG_E_CONFLICT);
	assert_int_equal(c.core.proto.node[PROTO_NODE_REG1], 0x10);
	assert_int_equal(config_set(&c, "canbus", "x", "1", err, sizeof(err)), CONFIG_E_SECTION);
	assert_non_null(strstr(err, "[canbus]"));
}

/* ---- queries --------------------------------------------------------------------- */

/* The laws a rig can show are the model's rules (model/model_rules.h);
 * config reports them and refuses a default law the rig cannot show. */
static void test_laws_are_the_models_rules(void **state)
{
	(void)state;
	struct vibro_config c;
	char why[256];
	config_defaults(&c);
	assert_int_equal(model_harmonic_reachable(&c.core.est.rig), MODEL_REACHABLE);
	assert_int_equal(model_nonharmonic_reachable(&c.core.est.rig),
			 MODEL_NEEDS_UNEQUAL_CHAMBERS);
	model_verdict_explain(MODEL_NEEDS_UNEQUAL_CHAMBERS, &c.core.est.rig, why, sizeof(why));
	assert_non_null(strstr(why, "lk1"));
	expect_error("[modes]\nautovibration_law = non_harmonic\n", CONFIG_E_CONFLICT, NAME ":2",
		     "lk1");
	c.core.est.rig.ch[0].lk = 0.01;
	assert_int_equal(model_nonharmonic_reachable(&c.core.est.rig), MODEL_REACHABLE);
	expect_error("[program]\nstep = autovibration:non_harmonic 1s\n", CONFIG_E_CONFLICT,
		     NAME ":2", "lk1");
}

/* ---- generated text ------------------------------------------------------------ */

static void test_write_ini_round_trip(void **state)
{
	(void)state;
	struct vibro_config c, back;
	static struct test_text a, b;
	const char *text = "[can]\ninterface = can7\n[rig]\nlk1 = 0.012\nc3 = 0\n"
			   "[modes]\nramp_pa_s = 123456.5\n[program]\n"
			   "step = autovibration:non_harmonic 2.25s freq=17.5 amp=2e-05\n"
			   "step = idle until_confirmed\nloop = true\n";
	assert_int_equal(load(text, &c), CONFIG_OK);
	ini_of(&c, &a);
	if (load(a.buf, &back) != CONFIG_OK)
		fail_msg("%s\n-> %s", a.buf, err);
	ini_of(&back, &b);
	assert_same_text(a.buf, b.buf);
	assert_int_equal(back.core.prog.n, 2);
	assert_true(back.core.prog.step[0].amp_m == 2e-05);
	assert_true(back.core.est.rig.ch[0].lk == 0.012);
}

/* ---- write -> load is the identity: a property over random configs ---------- */

static uint64_t prop_rng;

static uint64_t prop_next(void)
{
	prop_rng ^= prop_rng << 13;
	prop_rng ^= prop_rng >> 7;
	prop_rng ^= prop_rng << 17;
	return prop_rng;
}

static double prop_unit(void)
{
	return (double)(prop_next() >> 11) * 0x1p-53;
}

/* A number in [lo, hi]: the ends, a short decimal, or any double between. */
static double prop_number(double lo, double hi, bool integer)
{
	double v;
	switch (prop_next() % 5) {
	case 0:
		v = lo;
		break;
	case 1:
		v = hi;
		break;
	case 2:
		v = lo + round(prop_unit() * 100) / 100 * (hi - lo);
		break;
	default:
		v = lo + prop_unit() * (hi - lo);
	}
	v = integer ? round(v) : v;
	return v < lo ? lo : v > hi ? hi : v;
}

/* An interface name the kernel takes, rich in what a config file treats
 * specially: ';' and '#' (comments), '=', quotes, brackets, backslash,
 * bytes above 0x7f. */
static void prop_ifname(char *buf)
{
	static const char special[] = ";#=\"'[]\\\\$%&*~{}";
	size_t n = 1 + prop_next() % (CONFIG_IFNAME_LEN - 1);
	for (size_t i = 0; i < n; i++) {
		unsigned r = (unsigned)(prop_next() % 4);
		char c = r == 0	  ? special[prop_next() % (sizeof(special) - 1)]
			 : r == 1 ? (char)(0x80 + prop_next() % 0x80)
				  : (char)(0x21 + prop_next() % 0x5e);
		buf[i] = c == '/' || c == ':' ? 'x' : c;
	}
	buf[n] = 0;
	if (prop_next() % 4 == 0)
		buf[0] = ';'; /* "interface = ;x" read back empty */
	if (!strcmp(buf, ".") || !strcmp(buf, ".."))
		buf[0] = 'x';
}

/* A directory: empty (the default) or absolute, with the characters inih
 * and the writer must carry (spaces inside, ';', '#', quotes). */
static void prop_path(char *buf)
{
	static const char chars[] = "abz09_-. ;#=\"'$%&~/";
	if (prop_next() % 3 == 0) {
		buf[0] = 0;
		return;
	}
	size_t n = 2 + prop_next() % (CONFIG_PATH_LEN - 3);
	buf[0] = '/';
	for (size_t i = 1; i < n; i++)
		buf[i] = chars[prop_next() % (sizeof(chars) - 1)];
	/* inih strips the value's ends: no space there. */
	if (buf[n - 1] == ' ')
		buf[n - 1] = 'x';
	buf[n] = 0;
}

static void prop_steps(struct vibro_config *c)
{
	c->core.prog.n = (unsigned)(prop_next() % (CONFIG_MAX_STEPS + 1));
	for (unsigned i = 0; i < c->core.prog.n; i++) {
		struct prog_step *st = &c->core.prog.step[i];
		memset(st, 0, sizeof(*st));
		st->mode = (uint8_t)(prop_next() % (PROTO_MODE_LAST_COMMANDABLE + 1));
		bool av = st->mode == PROTO_MODE_AUTOVIBRATION;
		st->law = av ? (uint8_t)(prop_next() % 3) : PROTO_LAW_DEFAULT;
		st->until_confirmed = prop_next() % 3 == 0;
		st->duration_s = st->until_confirmed ? 0 : prop_number(1e-3, 86400, false);
		if (av && prop_next() % 2)
			st->freq_hz = prop_number(0.1, 1000, false);
		if (av && prop_next() % 2)
			st->amp_m = prop_number(1e-7, 0.05, false);
	}
}

static void prop_key(struct vibro_config *c, const struct config_key *k)
{
	void *f = (char *)c + k->offset;
	switch (k->type) {
	case CONFIG_T_IFNAME:
		prop_ifname(f);
		break;
	case CONFIG_T_PATH:
		prop_path(f);
		break;
	case CONFIG_T_LAW:
		*(uint8_t *)f = prop_next() % 2 ? PROTO_LAW_HARMONIC : PROTO_LAW_NON_HARMONIC;
		break;
	case CONFIG_T_STEP:
		prop_steps(c);
		break;
	default: {
		bool whole = k->type != CONFIG_T_F64;
		double v = k->type == CONFIG_T_BOOL ? (double)(prop_next() % 2)
						    : prop_number(k->min, k->max, whole);
		assert_int_equal(config_set_number(c, k, v), 0);
		break;
	}
	}
}

/* Defaults with a random part of the keys changed, until config_validate()
 * takes it: the configs the daemon may run with. */
static void prop_config(struct vibro_config *c, double share)
{
	for (;;) {
		config_defaults(c);
		for (size_t i = 0; i < config_key_count(); i++)
			if (prop_unit() < share)
				prop_key(c, config_key_at(i));
		for (size_t i = 0; i < model_param_count(); i++) {
			const struct model_param_desc *d = model_param_at(i);
			if (prop_unit() < share)
				/* The variant is an index: whole numbers only. */
				assert_int_equal(
				    model_param_set(&c->core.est.rig, d->key,
						    prop_number(d->min, d->max,
								strcmp(d->key, "variant") == 0)),
				    0);
		}
		if (config_validate(c, NULL, 0) == CONFIG_OK)
			return;
	}
}

/* The first key whose text differs, for the failure message. */
static void prop_explain(const struct vibro_config *a, const struct vibro_config *b,
			 const char *text)
{
	static struct test_text ta, tb;
	ini_of(a, &ta);
	ini_of(b, &tb);
	if (strcmp(ta.buf, tb.buf))
		assert_same_text(tb.buf, ta.buf);
	if (strcmp(a->can.interface, b->can.interface))
		fail_msg("interface '%s' read back as '%s'", a->can.interface, b->can.interface);
	fail_msg("same text but different configs; text:\n%s", text);
}

static void test_write_load_is_identity(void **state)
{
	(void)state;
	static struct test_text t;
	static struct vibro_config c, back;
	unsigned semicolon = 0, steps = 0;
	prop_rng = 0x243F6A8885A308D3ull; /* fixed seed: a failure reproduces */
	for (int iter = 0; iter < 3000; iter++) {
		prop_config(&c, iter % 2 ? 0.1 : 0.4);
		ini_of(&c, &t);
		if (load(t.buf, &back) != CONFIG_OK)
			fail_msg("iteration %d: written config does not load: %s\n%s", iter, err,
				 t.buf);
		/* where a step was read is not part of the config */
		for (unsigned i = 0; i < back.core.prog.n; i++)
			back.core.prog.step[i].line = 0;
		if (memcmp(&c, &back, sizeof(c)) != 0)
			prop_explain(&c, &back, t.buf);
		semicolon += c.can.interface[0] == ';';
		steps += c.core.prog.n > 0;
	}
	/* the generator reached the cases that matter */
	assert_true(semicolon > 20);
	assert_true(steps > 300);
}

static void test_example_text_loads_as_defaults(void **state)
{
	(void)state;
	static struct test_text ex, a, b;
	struct vibro_config c, d;
	gen_config_example(test_put_text, &ex);
	if (load(ex.buf, &c) != CONFIG_OK)
		fail_msg("example -> %s", err);
	config_defaults(&d);
	ini_of(&c, &a);
	ini_of(&d, &b);
	assert_same_text(a.buf, b.buf);
	char want[128];
	for (size_t i = 0; i < config_key_count(); i++) {
		snprintf(want, sizeof(want), "\n%s%s = ",
			 config_key_at(i)->type == CONFIG_T_STEP ||
				 config_key_at(i)->type == CONFIG_T_PATH
			     ? ";"
			     : "",
			 config_key_at(i)->key);
		if (!strstr(ex.buf, want))
			fail_msg("example lacks %s", want);
	}
	for (size_t i = 0; i < model_param_count(); i++) {
		snprintf(want, sizeof(want), "\n%s = ", model_param_at(i)->key);
		if (!strstr(ex.buf, want))
			fail_msg("example lacks %s", want);
	}
}

/* The committed example file (tests run from the repository root). */
static void test_example_file_loads_as_defaults(void **state)
{
	(void)state;
	struct vibro_config c, d;
	static struct test_text a, b;
	if (config_load("config/vibrod.conf.example", &c, err, sizeof(err)) != CONFIG_OK)
		fail_msg("%s", err);
	config_defaults(&d);
	ini_of(&c, &a);
	ini_of(&d, &b);
	assert_same_text(a.buf, b.buf);
}

static void test_man_page_has_every_key(void **state)
{
	(void)state;
	static struct test_text man;
	gen_config_man(test_put_text, &man);
	assert_non_null(strstr(man.buf, ".TH VIBROD.CONF 5"));
	char want[128];
	for (size_t i = 0; i < config_key_count(); i++) {
		snprintf(want, sizeof(want), "\n.B %s\n", config_key_at(i)->key);
		if (!strstr(man.buf, want))
			fail_msg("man page lacks %s", want);
	}
	for (size_t i = 0; i < model_param_count(); i++) {
		snprintf(want, sizeof(want), "\n.B %s\n", model_param_at(i)->key);
		if (!strstr(man.buf, want))
			fail_msg("man page lacks %s", want);
	}
	for (size_t i = 0; config_sections[i]; i++) {
		snprintf(want, sizeof(want), "\n.SS [%s]\n", config_sections[i]);
		assert_non_null(strstr(man.buf, want));
	}
}

/* Garbage built from config-like pieces never crashes the loader, and every
 * rejection is one non-empty line naming the file. */
static void test_garbage_is_rejected_cleanly(void **state)
{
	(void)state;
	static const char *const piece[] = {
		"[can]",
		"[rig]",
		"[program]",
		"[",
		"]",
		"=",
		" = ",
		";",
		"#",
		"\n",
		"\r\n",
		"  ",
		"tick_hz",
		"step",
		"m1",
		"0x",
		"1e309",
		"-",
		"autovibration:",
		"until_confirmed",
		"interface",
		"vcan0",
		"\xff",
		"\r",
		"\t",
		"\x1b",
		"freq=",
		"true",
		"[control]",
		"12345678901234567890",
	};
	const size_t np = sizeof(piece) / sizeof(piece[0]);
	static char text[2048];
	uint32_t seed = 12345;
	struct vibro_config c;
	for (int iter = 0; iter < 3000; iter++) {
		size_t n = 0;
		int len = 1 + (int)(seed % 40);
		for (int j = 0; j < len; j++) {
			seed = seed * 1103515245u + 12345u;
			const char *pc = piece[(seed >> 8) % np];
			size_t l = strlen(pc);
			if (n + l + 1 >= sizeof(text))
				break;
			memcpy(text + n, pc, l);
			n += l;
		}
		text[n] = 0;
		int rc = load(text, &c);
		assert_true(rc <= CONFIG_OK && rc >= CONFIG_E_ARG);
		if (rc != CONFIG_OK) {
			assert_true(strncmp(err, NAME, strlen(NAME)) == 0);
			for (const char *e = err; *e; e++)
				assert_true((unsigned char)*e >= 0x20);
		}
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults_valid_and_as_documented),
		cmocka_unit_test(test_table_defaults_match_struct),
		cmocka_unit_test(test_zero_hold_gain_refused),
		cmocka_unit_test(test_empty_file_refused_comments_give_defaults),
		cmocka_unit_test(test_every_key_parses),
		cmocka_unit_test(test_keys_land_in_their_fields),
		cmocka_unit_test(test_program_steps),
		cmocka_unit_test(test_rig_keys_from_model_table),
		cmocka_unit_test(test_rig_preset),
		cmocka_unit_test(test_error_message_format),
		cmocka_unit_test(test_unknown_section_and_key),
		cmocka_unit_test(test_bad_values),
		cmocka_unit_test(test_bad_program_steps),
		cmocka_unit_test(test_conflicts_name_the_key),
		cmocka_unit_test(test_syntax_and_io_errors),
		cmocka_unit_test(test_nul_and_control_characters_refused),
		cmocka_unit_test(test_failed_load_keeps_config),
		cmocka_unit_test(test_config_set),
		cmocka_unit_test(test_laws_are_the_models_rules),
		cmocka_unit_test(test_write_ini_round_trip),
		cmocka_unit_test(test_write_load_is_identity),
		cmocka_unit_test(test_example_text_loads_as_defaults),
		cmocka_unit_test(test_example_file_loads_as_defaults),
		cmocka_unit_test(test_man_page_has_every_key),
		cmocka_unit_test(test_garbage_is_rejected_cleanly),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
