/* vibroctl — command-line client of vibrod over CAN, and the protocol's tool
 * box: DBC and documentation generation, candump log decoding. */
#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

#include "daemon/canbus.h"
#include "daemon/clock.h"
#include "daemon/plot.h"
#include "gen/gen.h"
#include "protocol/proto.h"

#ifndef VIBRO_VERSION
#define VIBRO_VERSION "unknown"
#endif

#define CTL_EXIT_FAIL  1
#define CTL_EXIT_USAGE 2
#define CTL_PA	       100000.0 /* atmospheric pressure of the paper's P/Pa ratios */

struct ctl {
	const char *iface;
	struct proto_config cfg;
	bool fd;
	double timeout_s;
};

static const char *ctl_prog = "vibroctl";

__attribute__((format(printf, 1, 2))) static int ctl_usage(const char *fmt, ...)
{
	va_list ap;
	fprintf(stderr, "%s: ", ctl_prog);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fprintf(stderr, " (see '%s --help')\n", ctl_prog);
	return CTL_EXIT_USAGE;
}

__attribute__((format(printf, 1, 2))) static int ctl_fail(const char *fmt, ...)
{
	va_list ap;
	fprintf(stderr, "%s: ", ctl_prog);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
	return CTL_EXIT_FAIL;
}

static void ctl_help(const struct proto_config *cfg)
{
	printf(
	    "usage: vibroctl [GLOBAL OPTIONS] COMMAND [OPTIONS]\n"
	    "\n"
	    "Commands talking to vibrod over CAN (need -i IFACE):\n"
	    "  mode NAME [--law LAW] [--p1 P] [--p2 P] [--freq HZ] [--amp M] [--chamber N]\n"
	    "       NAME: idle, air_cushion, autovibration, pulsating, air_cushion_high\n"
	    "       LAW: harmonic, non_harmonic (AUTOVIBRATION only)\n"
	    "       P: supply pressure as P/Pa ratio like the paper (1.6), or gauge with a unit\n"
	    "          (60kPa, 0.6bar, 60000Pa); 0 = vented\n"
	    "       Numbers are decimal; a value outside what the frame carries (P: the set\n"
	    "       point limits, %g..%g kPa) is refused with exit 2, never clamped\n"
	    "  target [--freq HZ] [--amp M] [--chamber 0|1|2] [--release]\n"
	    "  reset                      leave FAULT\n"
	    "  program                    run the [program] of vibrod's config from its start\n"
	    "       (mode/target/reset wait for vibrod's reply; --no-wait only sends;\n"
	    "        --seq N forces the sequence counter)\n"
	    "  status [--follow] [--json] decoded status, one line per update\n"
	    "Offline commands:\n"
	    "  decode [FILE] [--json]     decode a candump log (default: stdin)\n"
	    "  plot [-o DIR] [--trace TRACE.csv] [--no-plots] FILE...\n"
	    "       PNGs (gnuplot) of a recording (vibrod's .log and .csv files): motion,\n"
	    "       pressures (vs the plant's truth with --trace, RMSE per mode), spectrum,\n"
	    "       modes, tick lateness\n"
	    "  dbc                        print the DBC file of the protocol\n"
	    "  doc [--markdown]           print docs/protocol.md\n"
	    "  samples [--variants N]     print valid sample frames of every kind (candump)\n"
	    "\n"
	    "Global options:\n"
	    "  -i, --interface IFACE      CAN interface (e.g. can0, vcan0)\n"
	    "  --node ROLE=ID             node ID of daemon, reg1, reg2 or adc (default 1, 0x10,\n"
	    "                             0x11, 0x20)\n"
	    "  --cob FRAME=ID             COB-ID override, e.g. --cob STATUS_MODE=0x190\n"
	    "  --pressure-scale PA        Pa per LSB of pressure signals (default 100)\n"
	    "  --accel-scale A            m/s2 per LSB of ADC samples (default 0.02)\n"
	    "  --fd                       open the socket for CAN FD frames\n"
	    "  --timeout S                seconds to wait for vibrod (default 2)\n"
	    "  -h, --help                 this text\n"
	    "  -V, --version              print the version\n"
	    "\n"
	    "Exit status: 0 ok, 1 failure (no reply, rejected, CAN error), 2 usage error.\n",
	    fmin(cfg->sp_min[0], cfg->sp_min[1]) / 1e3, fmax(cfg->sp_max[0], cfg->sp_max[1]) / 1e3);
}

/* ---- small parsers ------------------------------------------------------------ */

/* End of a decimal number at the start of s ([+-]digits[.digits][e[+-]digits]),
 * or NULL.  Written out because strtod() also takes hex ("0x10" was read as
 * the ratio 16 and drove a regulator to its maximum), "inf", "nan" and
 * leading blanks. */
static const char *scan_decimal(const char *s)
{
	const char *p = s + (*s == '+' || *s == '-');
	size_t digits = 0;
	for (; isdigit((unsigned char)*p); p++)
		digits++;
	if (*p == '.')
		for (p++; isdigit((unsigned char)*p); p++)
			digits++;
	if (!digits)
		return NULL;
	if (*p == 'e' || *p == 'E') {
		const char *e = p + 1 + (p[1] == '+' || p[1] == '-');
		if (!isdigit((unsigned char)*e))
			return NULL;
		for (p = e; isdigit((unsigned char)*p); p++)
			;
	}
	return p;
}

/* A decimal number of n characters (the whole string when n is -1), finite
 * and representable (no overflow to infinity, no underflow to 0). */
static bool parse_decimal(const char *s, ptrdiff_t n, double *out)
{
	const char *end = scan_decimal(s);
	if (!end || (n < 0 ? *end != 0 : end - s != n))
		return false;
	char *e;
	errno = 0;
	double v = strtod(s, &e);
	if (errno == ERANGE || e != end || !isfinite(v))
		return false;
	*out = v;
	return true;
}

static bool parse_double(const char *s, double *out)
{
	return parse_decimal(s, -1, out);
}

/* Decimal, or hex with 0x; never octal (strtoul's "010" is 8), no sign, no
 * blanks. */
static bool parse_uint(const char *s, unsigned long max, unsigned long *out)
{
	bool hex = s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
	const char *p = hex ? s + 2 : s;
	if (!(hex ? isxdigit((unsigned char)*p) : isdigit((unsigned char)*p)))
		return false;
	char *end;
	errno = 0;
	unsigned long v = strtoul(p, &end, hex ? 16 : 10);
	if (errno || *end || v > max)
		return false;
	*out = v;
	return true;
}

/* Ratio P/Pa (absolute, the paper's notation; 0 = vented) or gauge with a
 * unit, as gauge Pa.  Only the syntax is checked here: a ratio below 1 comes
 * out as a negative gauge pressure, which the range check refuses. */
static bool parse_pressure(const char *s, double *gauge_pa)
{
	const char *end = scan_decimal(s);
	double v;
	if (!end || !parse_decimal(s, end - s, &v))
		return false;
	if (!*end) {
		*gauge_pa = v == 0 ? 0 : (v - 1.0) * CTL_PA;
		return true;
	}
	double mul = !strcasecmp(end, "pa")    ? 1.0
		     : !strcasecmp(end, "kpa") ? 1e3
		     : !strcasecmp(end, "bar") ? 1e5
					       : -1;
	if (mul < 0)
		return false;
	*gauge_pa = v * mul; /* may overflow to infinity: the range check says so */
	return true;
}

static int lookup_name(const struct proto_signal *s, const char *name, int64_t max)
{
	for (const struct proto_value_name *v = s->vals; v && v->name; v++) {
		if (v->value > max)
			continue;
		const char *a = v->name, *b = name;
		while (*a && *b &&
		       (tolower((unsigned char)*a) == tolower((unsigned char)*b) ||
			(*a == '_' && *b == '-'))) {
			a++;
			b++;
		}
		if (!*a && !*b)
			return (int)v->value;
	}
	return -1;
}

static const struct proto_signal *find_signal(enum proto_frame f, const char *name)
{
	const struct proto_layout *l = proto_frames[f].layout;
	for (unsigned i = 0; i < l->n_sig; i++)
		if (!strcmp(l->sig[i].name, name))
			return &l->sig[i];
	return NULL;
}

/* v in the signal's unit as text (pressures in kPa, as people write them),
 * with the unit or without. */
static void value_text(double v, const struct proto_signal *s, bool unit, char *buf, size_t len)
{
	bool pa = !strcmp(s->unit, "Pa");
	const char *u = !unit ? "" : pa ? " kPa" : *s->unit ? " " : "";
	if (!isfinite(v))
		snprintf(buf, len, "%s%s", v > 0 ? "infinity" : "-infinity", u);
	else
		snprintf(buf, len, "%.10g%s%s", pa ? v / 1e3 : v, u, unit && !pa ? s->unit : "");
}

/* A value must lie within what signal s of frame f carries under the
 * configuration (the table's raw range, set point limits included), or it
 * is refused: the encoder would clamp it, and a clamped set point is not
 * what the user asked for.  A value within float noise of a limit is put on
 * it, so the encoder's clamp stays a last line of defence that never fires. */
static int check_range(const struct ctl *c, enum proto_frame f, const struct proto_signal *s,
		       const char *what, double *v)
{
	const double eps = 1e-6; /* LSB */
	int64_t lo, hi;
	proto_signal_limits(&c->cfg, f, s, &lo, &hi);
	double sc = proto_signal_scale(&c->cfg, s);
	double raw = (*v - s->offset) / sc;
	double plo = (double)lo * sc + s->offset, phi = (double)hi * sc + s->offset;
	if (raw >= (double)lo - eps && raw <= (double)hi + eps) {
		*v = fmin(fmax(*v, plo), phi);
		return 0;
	}
	char val[40], lim[40], los[40], his[40], src[60] = "the signal's range";
	bool below = !(raw >= (double)lo - eps);
	value_text(*v, s, true, val, sizeof(val));
	value_text(below ? plo : phi, s, true, lim, sizeof(lim));
	value_text(plo, s, false, los, sizeof(los));
	value_text(phi, s, true, his, sizeof(his));
	int reg = s->lim == PROTO_LIM_SP1	 ? 1
		  : s->lim == PROTO_LIM_SP2	 ? 2
		  : s->lim == PROTO_LIM_SP_FRAME ? proto_frames[f].reg + 1
						 : 0;
	if (reg > 0)
		snprintf(src, sizeof(src), "set point limit of regulator %d", reg);
	return ctl_usage("%s: %s is %s the protocol's %s of %s for %s.%s (%s); give %s..%s", what,
			 val, below ? "below" : "above", below ? "minimum" : "maximum", lim,
			 proto_frames[f].name, s->name, src, los, his);
}

static int parse_node_opt(struct ctl *c, const char *arg)
{
	static const char *const roles[PROTO_NODE_COUNT] = { "daemon", "reg1", "reg2", "adc" };
	const char *eq = strchr(arg, '=');
	unsigned long id;
	if (!eq || !parse_uint(eq + 1, 127, &id) || id == 0)
		return ctl_usage("--node %s: expected ROLE=ID with ID 1..127", arg);
	for (unsigned r = 0; r < PROTO_NODE_COUNT; r++)
		if (strlen(roles[r]) == (size_t)(eq - arg) &&
		    !strncasecmp(arg, roles[r], (size_t)(eq - arg))) {
			c->cfg.node[r] = (uint8_t)id;
			return 0;
		}
	return ctl_usage("--node %s: ROLE must be daemon, reg1, reg2 or adc", arg);
}

static int parse_cob_opt(struct ctl *c, const char *arg)
{
	char name[40];
	const char *eq = strchr(arg, '=');
	unsigned long id;
	if (!eq || (size_t)(eq - arg) >= sizeof(name) || !parse_uint(eq + 1, CAN_SFF_MASK, &id))
		return ctl_usage("--cob %s: expected FRAME=ID with ID 0..0x7FF", arg);
	memcpy(name, arg, (size_t)(eq - arg));
	name[eq - arg] = 0;
	enum proto_frame f = proto_frame_by_name(name);
	if (f == PROTO_F_NONE)
		return ctl_usage("--cob %s: unknown frame '%s'", arg, name);
	c->cfg.cob_id[f] = (uint32_t)id;
	return 0;
}

/* ---- global options ----------------------------------------------------------- */

enum { OPT_NODE = 1000, OPT_COB, OPT_PSCALE, OPT_ASCALE, OPT_FD, OPT_TIMEOUT };

static int parse_global(struct ctl *c, int argc, char **argv)
{
	static const struct option opts[] = {
		{ "interface", required_argument, NULL, 'i' },
		{ "node", required_argument, NULL, OPT_NODE },
		{ "cob", required_argument, NULL, OPT_COB },
		{ "pressure-scale", required_argument, NULL, OPT_PSCALE },
		{ "accel-scale", required_argument, NULL, OPT_ASCALE },
		{ "fd", no_argument, NULL, OPT_FD },
		{ "timeout", required_argument, NULL, OPT_TIMEOUT },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 },
	};
	int o, rc = 0;
	opterr = 0;
	while (rc == 0 && (o = getopt_long(argc, argv, "+:i:hV", opts, NULL)) != -1) {
		switch (o) {
		case 'i':
			c->iface = optarg;
			break;
		case OPT_NODE:
			rc = parse_node_opt(c, optarg);
			break;
		case OPT_COB:
			rc = parse_cob_opt(c, optarg);
			break;
		case OPT_PSCALE:
			if (!parse_double(optarg, &c->cfg.pressure_scale))
				rc = ctl_usage("--pressure-scale %s: not a number", optarg);
			break;
		case OPT_ASCALE:
			if (!parse_double(optarg, &c->cfg.accel_scale))
				rc = ctl_usage("--accel-scale %s: not a number", optarg);
			break;
		case OPT_FD:
			c->fd = true;
			break;
		case OPT_TIMEOUT:
			/* bounded: the wait is handed to poll() in int milliseconds */
			if (!parse_double(optarg, &c->timeout_s) ||
			    !(c->timeout_s > 0 && c->timeout_s <= 86400))
				rc =
				    ctl_usage("--timeout %s: need seconds, 0 < S <= 86400", optarg);
			break;
		case 'h':
			ctl_help(&c->cfg);
			return -1;
		case 'V':
			printf("vibroctl %s\n", VIBRO_VERSION);
			return -1;
		case ':':
			rc = ctl_usage("option %s needs an argument", argv[optind - 1]);
			break;
		default:
			rc = ctl_usage("unknown option '%s'", argv[optind - 1]);
			break;
		}
	}
	if (rc)
		return rc;
	char why[200];
	if (proto_config_check(&c->cfg, why, sizeof(why)) != PROTO_OK)
		return ctl_usage("%s", why);
	return 0;
}

/* ---- bus helpers -------------------------------------------------------------- */

static int open_bus(const struct ctl *c, const enum proto_frame *rx, size_t n, int *sock)
{
	if (!c->iface)
		return ctl_usage("this command needs the CAN interface: -i IFACE");
	char msg[300];
	int s = canbus_open(c->iface, c->fd ? CANBUS_FD : 0);
	if (s < 0)
		return ctl_fail("%s", canbus_strerror(s, c->iface, msg, sizeof(msg)));
	struct can_filter flt[8];
	for (size_t i = 0; i < n && i < 8; i++) {
		flt[i].can_id = proto_cob_id(&c->cfg, rx[i]);
		flt[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
	}
	int rc = canbus_set_filters(s, flt, n < 8 ? n : 8);
	if (rc < 0) {
		canbus_close(s);
		return ctl_fail("%s", canbus_strerror(rc, c->iface, msg, sizeof(msg)));
	}
	*sock = s;
	return 0;
}

/* Next decoded frame of the protocol before the deadline: 1, 0 on timeout, <0 error. */
static int next_event(const struct ctl *c, int s, double deadline, struct proto_event *ev)
{
	for (;;) {
		double left = deadline - clock_mono_s();
		if (left <= 0)
			return 0;
		struct canfd_frame f;
		bool fd;
		int rc = canbus_recv(s, &f, &fd, NULL, (int)ceil(left * 1000));
		if (rc <= 0)
			return rc;
		if (proto_decode(&c->cfg, &f, fd, ev) == PROTO_OK)
			return 1;
	}
}

/* ---- commands to vibrod -------------------------------------------------------- */

struct cmd_opts {
	int mode, law;
	bool p1_set, p2_set, freq_set, amp_set, release, no_wait, seq_set;
	double p1, p2, freq, amp;
	unsigned chamber;
	unsigned long seq;
};

/* The daemon ignores a counter at or behind its reference, which
 * STATUS_MODE.last_seq carries (docs/protocol.md, "Sequence counter"), so
 * continue from there.  Not from STATUS_TRACK.reply_seq: that echoes
 * whatever frame was answered last, a malformed one included, and would
 * let one bad frame put us behind.  Without any status, the clock. */
static uint8_t learn_seq(const struct ctl *c, int s)
{
	struct proto_event ev;
	double deadline = clock_mono_s() + fmin(c->timeout_s, 1.5);
	while (next_event(c, s, deadline, &ev) == 1)
		if (ev.frame == PROTO_F_STATUS_MODE)
			return (uint8_t)(ev.u.status_mode.last_seq + 1);
	return (uint8_t)time(NULL);
}

static int send_frame(const struct ctl *c, int s, enum proto_frame f, const void *msg)
{
	struct canfd_frame fr;
	char why[300];
	int rc = proto_encode(&c->cfg, f, msg, &fr);
	if (rc < 0)
		return ctl_fail("cannot encode %s: %s", proto_frames[f].name, proto_strerror(rc));
	if (rc == PROTO_CLAMPED)
		fprintf(stderr,
			"%s: warning: %s: a pressure was clamped to the set point limits "
			"%.0f..%.0f Pa\n",
			ctl_prog, proto_frames[f].name, c->cfg.sp_min[0], c->cfg.sp_max[0]);
	rc = canbus_send(s, &fr, false);
	if (rc < 0)
		return ctl_fail("sending %s: %s", proto_frames[f].name,
				canbus_strerror(rc, c->iface, why, sizeof(why)));
	return 0;
}

/* CTL_STALE: the daemon answered STALE_SEQ (another sender moved its
 * counter between our learning it and sending); the caller learns again. */
#define CTL_STALE (-1)

static int wait_reply(const struct ctl *c, int s, enum proto_frame f, uint8_t seq, bool last_try)
{
	struct proto_event ev;
	double deadline = clock_mono_s() + c->timeout_s;
	int rc;
	while ((rc = next_event(c, s, deadline, &ev)) == 1) {
		if (ev.frame != PROTO_F_STATUS_TRACK || ev.u.status_track.reply_seq != seq)
			continue;
		const struct proto_status_track *t = &ev.u.status_track;
		const char *res = proto_value_name(
		    find_signal(PROTO_F_STATUS_TRACK, "reply_result"), t->reply_result);
		if (t->reply_result == PROTO_REPLY_ACCEPTED) {
			printf("%s seq %u: ACCEPTED\n", proto_frames[f].name, seq);
			return 0;
		}
		if (t->reply_result == PROTO_REPLY_STALE_SEQ && !last_try)
			return CTL_STALE;
		return ctl_fail("vibrod rejected %s seq %u: %s (rejected so far: %u)",
				proto_frames[f].name, seq, res ? res : "unknown reason",
				t->reject_count);
	}
	if (rc < 0) {
		char why[300];
		return ctl_fail("%s", canbus_strerror(rc, c->iface, why, sizeof(why)));
	}
	return ctl_fail("no reply from vibrod to %s seq %u on %s within %.1f s (expected "
			"STATUS_TRACK 0x%03X): is vibrod running with daemon node %u? "
			"(--no-wait only sends)",
			proto_frames[f].name, seq, c->iface, c->timeout_s,
			proto_cob_id(&c->cfg, PROTO_F_STATUS_TRACK),
			c->cfg.node[PROTO_NODE_DAEMON]);
}

static int run_commands(const struct ctl *c, const struct cmd_opts *o, bool send_mode,
			bool send_target)
{
	static const enum proto_frame rx[] = { PROTO_F_STATUS_MODE, PROTO_F_STATUS_TRACK };
	int s, rc = open_bus(c, rx, 2, &s);
	if (rc)
		return rc;
	uint8_t seq = o->seq_set ? (uint8_t)o->seq : learn_seq(c, s);
	/* --seq is the caller's: no second guess.  Otherwise a STALE_SEQ means
	 * the counter moved under us: learn it again, up to three sends. */
	int tries = o->seq_set ? 1 : 3;
	for (int k = 1; send_mode; k++) {
		struct proto_mode_cmd m = { .seq = seq,
					    .cmd = o->mode == -2 ? PROTO_CMD_PROGRAM
						   : o->mode < 0 ? PROTO_CMD_RESET
								 : PROTO_CMD_SET_MODE,
					    .mode = (uint8_t)(o->mode < 0 ? 0 : o->mode),
					    .law = (uint8_t)o->law,
					    .p1_valid = o->p1_set,
					    .p2_valid = o->p2_set,
					    .p1_pa = o->p1,
					    .p2_pa = o->p2 };
		rc = send_frame(c, s, PROTO_F_MODE_CMD, &m);
		if (!rc && !o->no_wait)
			rc = wait_reply(c, s, PROTO_F_MODE_CMD, seq, k >= tries);
		if (rc != CTL_STALE) {
			seq++;
			break;
		}
		seq = learn_seq(c, s);
	}
	if (!rc && send_target) {
		struct proto_target_cmd t = { .seq = seq,
					      .freq_valid = o->freq_set && !o->release,
					      .amp_valid = o->amp_set && !o->release,
					      .chamber = (uint8_t)o->chamber,
					      .freq_hz = o->freq_set ? o->freq : 0,
					      .amp_m = o->amp_set ? o->amp : 0 };
		rc = send_frame(c, s, PROTO_F_TARGET_CMD, &t);
		if (!rc && !o->no_wait)
			rc = wait_reply(c, s, PROTO_F_TARGET_CMD, seq, true);
	}
	canbus_close(s);
	return rc;
}

enum {
	OPT_LAW = 2000,
	OPT_P1,
	OPT_P2,
	OPT_FREQ,
	OPT_AMP,
	OPT_CHAMBER,
	OPT_RELEASE,
	OPT_NOWAIT,
	OPT_SEQ
};

/* --p1/--p2: the syntax, then the range of MODE_CMD's p1/p2. */
static int opt_pressure(const struct ctl *c, struct cmd_opts *o, int k, const char *arg,
			const char *cmd)
{
	char what[96];
	double *p = k == 1 ? &o->p1 : &o->p2;
	snprintf(what, sizeof(what), "%s --p%d %s", cmd, k, arg);
	if (!parse_pressure(arg, p))
		return ctl_usage("%s: expected a P/Pa ratio >= 1 (e.g. 1.6), 0, or a gauge "
				 "pressure with unit (60kPa, 0.6bar, 60000Pa)",
				 what);
	int rc = check_range(c, PROTO_F_MODE_CMD,
			     find_signal(PROTO_F_MODE_CMD, k == 1 ? "p1" : "p2"), what, p);
	if (!rc)
		*(k == 1 ? &o->p1_set : &o->p2_set) = true;
	return rc;
}

/* --freq/--amp: a decimal number within TARGET_CMD's signal. */
static int opt_target(const struct ctl *c, const char *sig, const char *arg, const char *cmd,
		      double *v, bool *set)
{
	char what[96];
	const struct proto_signal *s = find_signal(PROTO_F_TARGET_CMD, sig);
	snprintf(what, sizeof(what), "%s --%s %s", cmd, sig, arg);
	if (!parse_double(arg, v))
		return ctl_usage("%s: not a decimal number of %s", what, s->unit);
	int rc = check_range(c, PROTO_F_TARGET_CMD, s, what, v);
	*set = rc == 0;
	return rc;
}

/* An integer option within the raw range of a signal of the table. */
static int opt_uint(enum proto_frame f, const char *sig, const char *opt, const char *arg,
		    const char *cmd, unsigned long *v)
{
	const struct proto_signal *s = find_signal(f, sig);
	if (!parse_uint(arg, (unsigned long)s->raw_max, v) || *v < (unsigned long)s->raw_min)
		return ctl_usage("%s --%s %s: need an integer %lld..%lld (%s.%s)", cmd, opt, arg,
				 (long long)s->raw_min, (long long)s->raw_max, proto_frames[f].name,
				 s->name);
	return 0;
}

static int cmd_option(const struct ctl *c, struct cmd_opts *o, int opt, const char *arg,
		      const char *cmd)
{
	unsigned long v;
	int rc;
	switch (opt) {
	case OPT_LAW:
		o->law = lookup_name(find_signal(PROTO_F_MODE_CMD, "law"), arg, 2);
		if (o->law < 0)
			return ctl_usage("%s --law %s: LAW must be harmonic or non_harmonic", cmd,
					 arg);
		return 0;
	case OPT_P1:
	case OPT_P2:
		return opt_pressure(c, o, opt == OPT_P1 ? 1 : 2, arg, cmd);
	case OPT_FREQ:
		return opt_target(c, "freq", arg, cmd, &o->freq, &o->freq_set);
	case OPT_AMP:
		return opt_target(c, "amp", arg, cmd, &o->amp, &o->amp_set);
	case OPT_CHAMBER:
		rc = opt_uint(PROTO_F_TARGET_CMD, "chamber", "chamber", arg, cmd, &v);
		o->chamber = (unsigned)v;
		return rc;
	case OPT_RELEASE:
		o->release = true;
		return 0;
	case OPT_NOWAIT:
		o->no_wait = true;
		return 0;
	case OPT_SEQ:
		rc = opt_uint(PROTO_F_MODE_CMD, "seq", "seq", arg, cmd, &o->seq);
		o->seq_set = rc == 0;
		return rc;
	default:
		return ctl_usage("%s: unknown option", cmd);
	}
}

static int parse_cmd_opts(const struct ctl *c, int argc, char **argv, const char *cmd,
			  struct cmd_opts *o, const char *allowed)
{
	static const struct option opts[] = {
		{ "law", required_argument, NULL, OPT_LAW },
		{ "p1", required_argument, NULL, OPT_P1 },
		{ "p2", required_argument, NULL, OPT_P2 },
		{ "freq", required_argument, NULL, OPT_FREQ },
		{ "amp", required_argument, NULL, OPT_AMP },
		{ "chamber", required_argument, NULL, OPT_CHAMBER },
		{ "release", no_argument, NULL, OPT_RELEASE },
		{ "no-wait", no_argument, NULL, OPT_NOWAIT },
		{ "seq", required_argument, NULL, OPT_SEQ },
		{ NULL, 0, NULL, 0 },
	};
	int opt, idx = 0;
	optind = 1;
	while ((opt = getopt_long(argc, argv, "+:", opts, &idx)) != -1) {
		if (opt == ':')
			return ctl_usage("%s: option %s needs an argument", cmd, argv[optind - 1]);
		if (opt == '?' || !strstr(allowed, opts[idx].name))
			return ctl_usage("%s: option '%s' not valid here", cmd, argv[optind - 1]);
		int rc = cmd_option(c, o, opt, optarg, cmd);
		if (rc)
			return rc;
		idx = 0;
	}
	return 0;
}

static int cmd_mode(const struct ctl *c, int argc, char **argv)
{
	struct cmd_opts o = { .mode = -1 };
	if (argc < 2 || argv[1][0] == '-')
		return ctl_usage("mode: which mode? idle, air_cushion, autovibration, pulsating, "
				 "air_cushion_high");
	o.mode = lookup_name(find_signal(PROTO_F_MODE_CMD, "mode"), argv[1],
			     PROTO_MODE_LAST_COMMANDABLE);
	if (o.mode < 0)
		return ctl_usage("mode '%s' is not one of idle, air_cushion, autovibration, "
				 "pulsating, air_cushion_high",
				 argv[1]);
	int rc = parse_cmd_opts(c, argc - 1, argv + 1, "mode", &o,
				"law p1 p2 freq amp chamber no-wait seq");
	if (rc)
		return rc;
	if (optind < argc - 1)
		return ctl_usage("mode: unexpected argument '%s'", argv[optind + 1]);
	if (o.law && o.mode != PROTO_MODE_AUTOVIBRATION)
		return ctl_usage("mode %s: --law applies only to autovibration", argv[1]);
	return run_commands(c, &o, true, o.freq_set || o.amp_set);
}

static int cmd_target(const struct ctl *c, int argc, char **argv)
{
	struct cmd_opts o = { .mode = -1 };
	int rc =
	    parse_cmd_opts(c, argc, argv, "target", &o, "freq amp chamber release no-wait seq");
	if (rc)
		return rc;
	if (optind < argc)
		return ctl_usage("target: unexpected argument '%s'", argv[optind]);
	if (!o.freq_set && !o.amp_set && !o.release)
		return ctl_usage("target: give --freq HZ, --amp M, or --release");
	return run_commands(c, &o, false, true);
}

static int cmd_program(const struct ctl *c, int argc, char **argv)
{
	struct cmd_opts o = { .mode = -2 };
	int rc = parse_cmd_opts(c, argc, argv, "program", &o, "no-wait seq");
	if (rc)
		return rc;
	if (optind < argc)
		return ctl_usage("program: unexpected argument '%s'", argv[optind]);
	return run_commands(c, &o, true, false);
}

static int cmd_reset(const struct ctl *c, int argc, char **argv)
{
	struct cmd_opts o = { .mode = -1 };
	int rc = parse_cmd_opts(c, argc, argv, "reset", &o, "no-wait seq");
	if (rc)
		return rc;
	if (optind < argc)
		return ctl_usage("reset: unexpected argument '%s'", argv[optind]);
	return run_commands(c, &o, true, false);
}

/* ---- status ---------------------------------------------------------------------- */

struct status_view {
	unsigned have; /* bit per status frame kind */
	double first_t;
	struct proto_status_mode m;
	struct proto_status_pressure p;
	struct proto_status_motion mo;
	struct proto_status_track t;
	struct proto_status_clock k;
};

static const char *vname(enum proto_frame f, const char *sig, int64_t v)
{
	const char *n = proto_value_name(find_signal(f, sig), v);
	return n ? n : "?";
}

static void print_faults(uint32_t bits, bool json)
{
	bool first = true;
	for (unsigned b = 0; b < 32; b++)
		if (bits & (1u << b)) {
			const char *n = proto_fault_name(b);
			printf(json ? "%s\"%s\"" : "%s%s", first ? "" : ",", n ? n : "unknown");
			first = false;
		}
	if (first && !json)
		printf("none");
}

static void print_status_text(const struct status_view *v)
{
	if (v->have & 1) {
		printf("mode=%s target=%s law=%s state=%s regime=%s faults=",
		       vname(PROTO_F_STATUS_MODE, "mode", v->m.mode),
		       vname(PROTO_F_STATUS_MODE, "target_mode", v->m.target_mode),
		       vname(PROTO_F_STATUS_MODE, "law", v->m.law),
		       vname(PROTO_F_STATUS_MODE, "state", v->m.state),
		       vname(PROTO_F_STATUS_MODE, "regime", v->m.regime));
		print_faults(v->m.faults, false);
	} else {
		printf("mode=?");
	}
	if (v->have & 2)
		printf(" pk1=%.1fkPa pk2=%.1fkPa p1_set=%.1fkPa p2_set=%.1fkPa", v->p.pk1_pa / 1e3,
		       v->p.pk2_pa / 1e3, v->p.p1_set_pa / 1e3, v->p.p2_set_pa / 1e3);
	if (v->have & 4)
		printf(" f1=%.2fHz f2=%.2fHz a1=%.3gmm a2=%.3gmm", v->mo.f1_hz, v->mo.f2_hz,
		       v->mo.a1_m * 1e3, v->mo.a2_m * 1e3);
	if (v->have & 8)
		printf(" freq_err=%.2fHz amp_err=%.3gmm reply=%u:%s rejected=%u", v->t.freq_err_hz,
		       v->t.amp_err_m * 1e3, v->t.reply_seq,
		       vname(PROTO_F_STATUS_TRACK, "reply_result", v->t.reply_result),
		       v->t.reject_count);
	if (v->have & 16)
		printf(" adc_clock=%s%s offset=%.3fms drift=%.1fppm late=%.2fms steps=%u",
		       v->k.clock_flags & PROTO_CLOCK_LOCKED ? "locked" : "locking",
		       v->k.clock_flags & PROTO_CLOCK_STALE ? " estimate=stale" : "",
		       v->k.offset_s * 1e3, v->k.drift_ppm, v->k.late_s * 1e3, v->k.steps);
	printf("\n");
}

static void print_status_json(const struct status_view *v)
{
	printf("{");
	if (v->have & 1) {
		printf("\"mode\":\"%s\",\"target_mode\":\"%s\",\"law\":\"%s\",\"state\":\"%s\","
		       "\"regime\":\"%s\",\"last_seq\":%u,\"fault_bits\":%u,\"faults\":[",
		       vname(PROTO_F_STATUS_MODE, "mode", v->m.mode),
		       vname(PROTO_F_STATUS_MODE, "target_mode", v->m.target_mode),
		       vname(PROTO_F_STATUS_MODE, "law", v->m.law),
		       vname(PROTO_F_STATUS_MODE, "state", v->m.state),
		       vname(PROTO_F_STATUS_MODE, "regime", v->m.regime), v->m.last_seq,
		       v->m.faults);
		print_faults(v->m.faults, true);
		printf("]");
	}
	if (v->have & 2)
		printf("%s\"pk1_pa\":%.0f,\"pk2_pa\":%.0f,\"p1_set_pa\":%.0f,\"p2_set_pa\":%.0f",
		       v->have & 1 ? "," : "", v->p.pk1_pa, v->p.pk2_pa, v->p.p1_set_pa,
		       v->p.p2_set_pa);
	if (v->have & 4)
		printf("%s\"f1_hz\":%.2f,\"f2_hz\":%.2f,\"a1_m\":%.7g,\"a2_m\":%.7g",
		       v->have & 3 ? "," : "", v->mo.f1_hz, v->mo.f2_hz, v->mo.a1_m, v->mo.a2_m);
	if (v->have & 8)
		printf("%s\"freq_err_hz\":%.2f,\"amp_err_m\":%.7g,\"track_flags\":%u,"
		       "\"reply_seq\":%u,\"reply_result\":\"%s\",\"reject_count\":%u",
		       v->have & 7 ? "," : "", v->t.freq_err_hz, v->t.amp_err_m, v->t.track_flags,
		       v->t.reply_seq,
		       vname(PROTO_F_STATUS_TRACK, "reply_result", v->t.reply_result),
		       v->t.reject_count);
	if (v->have & 16)
		printf("%s\"clock_locked\":%s,\"estimate_stale\":%s,\"clock_offset_s\":%.5f,"
		       "\"clock_drift_ppm\":%.2f,\"clock_late_s\":%.5f,\"clock_steps\":%u",
		       v->have & 15 ? "," : "",
		       v->k.clock_flags & PROTO_CLOCK_LOCKED ? "true" : "false",
		       v->k.clock_flags & PROTO_CLOCK_STALE ? "true" : "false", v->k.offset_s,
		       v->k.drift_ppm, v->k.late_s, v->k.steps);
	printf("}\n");
}

static void status_take(struct status_view *v, const struct proto_event *ev)
{
	unsigned bit = 1u << (ev->frame - PROTO_F_STATUS_MODE);
	if (!v->have)
		v->first_t = clock_mono_s();
	v->have |= bit;
	switch (ev->frame) {
	case PROTO_F_STATUS_MODE:
		v->m = ev->u.status_mode;
		break;
	case PROTO_F_STATUS_PRESSURE:
		v->p = ev->u.status_pressure;
		break;
	case PROTO_F_STATUS_MOTION:
		v->mo = ev->u.status_motion;
		break;
	case PROTO_F_STATUS_CLOCK:
		v->k = ev->u.status_clock;
		break;
	default:
		v->t = ev->u.status_track;
		break;
	}
}

/* One line per update: when all five status frames arrived, or 200 ms after
 * the first of a burst (a daemon may send some less often). */
static int status_loop(const struct ctl *c, int s, bool follow, bool json)
{
	struct status_view v = { 0 };
	double deadline = clock_mono_s() + c->timeout_s;
	bool printed = false;
	for (;;) {
		/* a burst that started may complete even past the deadline; with
		 * --follow there is no deadline at all */
		double until = v.have ? v.first_t + 0.2 : follow ? clock_mono_s() + 3600 : deadline;
		struct proto_event ev;
		int rc = next_event(c, s, until, &ev);
		if (rc < 0) {
			char why[300];
			return ctl_fail("%s", canbus_strerror(rc, c->iface, why, sizeof(why)));
		}
		/* A burst starts at STATUS_MODE, which vibrod sends first: a
		 * reader that began listening mid-burst waits for the next one
		 * instead of printing a line without the mode (t_vibroctl_vcan
		 * did, once, in a one-CPU guest). */
		if (rc == 1 && ev.frame >= PROTO_F_STATUS_MODE &&
		    ev.frame <= PROTO_F_STATUS_CLOCK && (v.have || ev.frame == PROTO_F_STATUS_MODE))
			status_take(&v, &ev);
		bool burst_over = v.have && (v.have == 0x1F || clock_mono_s() >= v.first_t + 0.2);
		if (burst_over) {
			json ? print_status_json(&v) : print_status_text(&v);
			fflush(stdout);
			printed = true;
			if (!follow)
				return 0;
			v.have = 0;
		} else if (rc == 0 && !v.have && !follow) {
			break;
		}
	}
	if (printed)
		return 0;
	return ctl_fail("no status from vibrod on %s within %.1f s (expected STATUS_MODE 0x%03X "
			"from daemon node %u): is vibrod running? check -i, --node daemon=ID and "
			"--timeout",
			c->iface, c->timeout_s, proto_cob_id(&c->cfg, PROTO_F_STATUS_MODE),
			c->cfg.node[PROTO_NODE_DAEMON]);
}

static int cmd_status(const struct ctl *c, int argc, char **argv)
{
	bool follow = false, json = false;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--follow") || !strcmp(argv[i], "-f"))
			follow = true;
		else if (!strcmp(argv[i], "--json"))
			json = true;
		else
			return ctl_usage("status: unknown argument '%s' (use --follow, --json)",
					 argv[i]);
	}
	static const enum proto_frame rx[] = { PROTO_F_STATUS_MODE, PROTO_F_STATUS_PRESSURE,
					       PROTO_F_STATUS_MOTION, PROTO_F_STATUS_TRACK,
					       PROTO_F_STATUS_CLOCK };
	int s, rc = open_bus(c, rx, 5, &s);
	if (rc)
		return rc;
	rc = status_loop(c, s, follow, json);
	canbus_close(s);
	return rc;
}

/* ---- offline commands --------------------------------------------------------------- */

static void put_stdout(void *ctx, const char *text)
{
	(void)ctx;
	fputs(text, stdout);
}

static int cmd_dbc(const struct ctl *c, int argc, char **argv)
{
	(void)argv;
	if (argc > 1)
		return ctl_usage("dbc: takes no arguments (IDs come from --node/--cob)");
	gen_dbc(&c->cfg, put_stdout, NULL);
	return 0;
}

static int cmd_doc(const struct ctl *c, int argc, char **argv)
{
	if (argc > 2 || (argc == 2 && strcmp(argv[1], "--markdown")))
		return ctl_usage("doc: only --markdown is supported");
	gen_protocol_md(&c->cfg, put_stdout, NULL);
	return 0;
}

static void print_decoded(const struct ctl *c, const struct proto_candump *r, bool json)
{
	char out[4096];
	proto_format_frame(&c->cfg, &r->frame, r->fd, json, out, sizeof(out));
	if (json) {
		printf("{");
		if (r->has_time)
			printf("\"t\":%lld.%06d,", (long long)r->sec, (int)r->usec);
		if (r->iface[0])
			printf("\"iface\":\"%s\",", r->iface);
		printf("%s\n", out + 1);
	} else {
		if (r->has_time)
			printf("(%lld.%06d) ", (long long)r->sec, (int)r->usec);
		if (r->iface[0])
			printf("%s ", r->iface);
		printf("%s\n", out);
	}
}

static int cmd_decode(const struct ctl *c, int argc, char **argv)
{
	bool json = false;
	const char *path = NULL;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--json"))
			json = true;
		else if (argv[i][0] == '-' && argv[i][1])
			return ctl_usage("decode: unknown option '%s'", argv[i]);
		else if (path)
			return ctl_usage("decode: only one FILE, got '%s' and '%s'", path, argv[i]);
		else
			path = argv[i];
	}
	FILE *in = stdin;
	if (path && strcmp(path, "-") && !(in = fopen(path, "r")))
		return ctl_fail("cannot open candump log %s: %s", path, strerror(errno));
	const char *name = in == stdin ? "<stdin>" : path;
	char *line = NULL;
	size_t cap = 0;
	unsigned long lineno = 0, bad = 0;
	while (getline(&line, &cap, in) != -1) {
		struct proto_candump r;
		const char *why = "";
		lineno++;
		int rc = proto_candump_parse(line, &r, &why);
		if (rc == PROTO_SKIP)
			continue;
		if (rc < 0) {
			fprintf(stderr, "%s:%lu: not a candump line: %s\n", name, lineno, why);
			bad++;
			continue;
		}
		print_decoded(c, &r, json);
	}
	free(line);
	if (in != stdin)
		fclose(in);
	if (bad)
		return ctl_fail("%s: %lu line(s) could not be parsed", name, bad);
	return 0;
}

static int cmd_samples(const struct ctl *c, int argc, char **argv)
{
	unsigned long variants = 4;
	if (argc == 3 && !strcmp(argv[1], "--variants")) {
		if (!parse_uint(argv[2], 1000, &variants) || variants == 0)
			return ctl_usage("samples --variants %s: need 1..1000", argv[2]);
	} else if (argc != 1) {
		return ctl_usage("samples: only --variants N is accepted");
	}
	for (unsigned f = 0; f < PROTO_F_COUNT; f++)
		for (unsigned v = 0; v < variants; v++) {
			struct proto_candump r = { 0 };
			char buf[256];
			proto_sample_frame(&c->cfg, (enum proto_frame)f, v, &r.frame);
			r.fd = proto_frames[f].layout->fd;
			if (proto_candump_format(&r, buf, sizeof(buf)) > 0)
				printf("%s\n", buf);
		}
	return 0;
}

/* Live decode of everything on the bus, one line per frame. */
static int monitor_loop(const struct ctl *c, int s, bool json, unsigned long count)
{
	double deadline = count ? clock_mono_s() + c->timeout_s : 0;
	unsigned long seen = 0;
	while (!count || seen < count) {
		int wait_ms = count ? (int)ceil(fmax(deadline - clock_mono_s(), 0) * 1000) : -1;
		struct proto_candump r;
		memset(&r, 0, sizeof(r));
		struct timespec ts;
		int rc = canbus_recv(s, &r.frame, &r.fd, &ts, wait_ms);
		if (rc < 0) {
			char why[300];
			return ctl_fail("%s", canbus_strerror(rc, c->iface, why, sizeof(why)));
		}
		if (rc == 0)
			return ctl_fail("monitor: %lu of %lu frames seen on %s within %.1f s", seen,
					count, c->iface, c->timeout_s);
		r.has_time = true;
		r.sec = ts.tv_sec;
		r.usec = (int32_t)(ts.tv_nsec / 1000);
		snprintf(r.iface, sizeof(r.iface), "%s", c->iface);
		print_decoded(c, &r, json);
		fflush(stdout);
		seen++;
	}
	return 0;
}

static int cmd_monitor(const struct ctl *c, int argc, char **argv)
{
	bool json = false;
	unsigned long count = 0;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--json")) {
			json = true;
		} else if (!strcmp(argv[i], "--count")) {
			if (i + 1 >= argc || !parse_uint(argv[i + 1], 1000000000UL, &count) ||
			    !count)
				return ctl_usage(
				    "monitor --count: need a positive number of frames");
			i++;
		} else {
			return ctl_usage("monitor: unknown argument '%s' (use --json, --count N)",
					 argv[i]);
		}
	}
	if (!c->iface)
		return ctl_usage("this command needs the CAN interface: -i IFACE");
	char why[300];
	int s = canbus_open(c->iface, (c->fd ? CANBUS_FD : 0) | CANBUS_TIMESTAMPS);
	if (s < 0)
		return ctl_fail("%s", canbus_strerror(s, c->iface, why, sizeof(why)));
	int rc = monitor_loop(c, s, json, count);
	canbus_close(s);
	return rc;
}

/* ---- encode / send: any frame from signal values ----------------------------------- */

/* Signal and array index named by "name" or "nameI" (e.g. sample2). */
static const struct proto_signal *signal_by_key(enum proto_frame f, const char *key, size_t n,
						unsigned *idx)
{
	const struct proto_layout *l = proto_frames[f].layout;
	for (unsigned i = 0; i < l->n_sig; i++) {
		const struct proto_signal *s = &l->sig[i];
		size_t sl = strlen(s->name);
		if (sl > n || strncmp(key, s->name, sl))
			continue;
		if (s->count == 1 && sl == n) {
			*idx = 0;
			return s;
		}
		unsigned long k;
		char num[8];
		if (s->count > 1 && n - sl > 0 && n - sl < sizeof(num)) {
			memcpy(num, key + sl, n - sl);
			num[n - sl] = 0;
			if (parse_uint(num, s->count - 1, &k) && isdigit((unsigned char)num[0])) {
				*idx = (unsigned)k;
				return s;
			}
		}
	}
	return NULL;
}

/* One "signal=value" argument; integers accept 0x..., named values their name. */
static int set_signal(const struct ctl *c, enum proto_frame f, void *msg, const char *arg)
{
	const char *eq = strchr(arg, '=');
	unsigned idx;
	const struct proto_signal *s = eq ? signal_by_key(f, arg, (size_t)(eq - arg), &idx) : NULL;
	if (!s)
		return ctl_usage("%s: '%s' is not SIGNAL=VALUE with a signal of %s",
				 proto_frames[f].name, arg, proto_frames[f].name);
	const char *val = eq + 1;
	int named = s->vals ? lookup_name(s, val, s->raw_max) : -1;
	unsigned long u;
	double v;
	if (named >= 0)
		v = named;
	else if (s->ftype != PROTO_FT_F64 && parse_uint(val, 0xFFFFFFFFUL, &u))
		v = (double)u;
	else if (s->ftype != PROTO_FT_F64 || !parse_double(val, &v))
		return ctl_usage("%s: value '%s' of %s is not a %s", proto_frames[f].name, val,
				 s->name, s->vals ? "known name or number" : "number");
	if (s->ftype != PROTO_FT_F64 && (v < (double)s->raw_min || v > (double)s->raw_max))
		return ctl_usage("%s: %s=%s is outside %lld..%lld", proto_frames[f].name, s->name,
				 val, (long long)s->raw_min, (long long)s->raw_max);
	if (s->ftype == PROTO_FT_F64 && named < 0) {
		char what[96];
		snprintf(what, sizeof(what), "%s %s", proto_frames[f].name, arg);
		int rc = check_range(c, f, s, what, &v);
		if (rc)
			return rc;
	}
	proto_field_store(s, msg, idx, v);
	return 0;
}

static int build_frame(const struct ctl *c, int argc, char **argv, struct canfd_frame *out,
		       enum proto_frame *fr)
{
	if (argc < 2)
		return ctl_usage("%s: which frame? e.g. REG1_SETPOINT", argv[0]);
	enum proto_frame f = proto_frame_by_name(argv[1]);
	if (f == PROTO_F_NONE)
		return ctl_usage("%s: unknown frame '%s'", argv[0], argv[1]);
	struct proto_event msg;
	memset(&msg, 0, sizeof(msg));
	for (int i = 2; i < argc; i++) {
		int rc = set_signal(c, f, &msg.u, argv[i]);
		if (rc)
			return rc;
	}
	int rc = proto_encode(&c->cfg, f, &msg.u, out);
	if (rc < 0)
		return ctl_usage("%s %s: cannot encode: %s", argv[0], argv[1], proto_strerror(rc));
	if (rc == PROTO_CLAMPED)
		fprintf(stderr, "%s: warning: %s: a value was clamped to its limits\n", ctl_prog,
			proto_frames[f].name);
	*fr = f;
	return 0;
}

static int cmd_encode(const struct ctl *c, int argc, char **argv)
{
	struct proto_candump r;
	enum proto_frame f;
	memset(&r, 0, sizeof(r));
	int rc = build_frame(c, argc, argv, &r.frame, &f);
	if (rc)
		return rc;
	r.fd = proto_frames[f].layout->fd;
	char line[300];
	if (proto_candump_format(&r, line, sizeof(line)) < 0)
		return ctl_fail("encode: cannot format the frame");
	printf("%s\n", line);
	return 0;
}

static int cmd_send(const struct ctl *c, int argc, char **argv)
{
	struct canfd_frame fr;
	enum proto_frame f;
	int rc = build_frame(c, argc, argv, &fr, &f);
	if (rc)
		return rc;
	if (!c->iface)
		return ctl_usage("this command needs the CAN interface: -i IFACE");
	bool fd = proto_frames[f].layout->fd;
	char why[300];
	int s = canbus_open(c->iface, fd ? CANBUS_FD : 0);
	if (s < 0)
		return ctl_fail("%s", canbus_strerror(s, c->iface, why, sizeof(why)));
	canbus_set_filters(s, NULL, 0); /* send only */
	rc = canbus_send(s, &fr, fd);
	canbus_close(s);
	if (rc < 0)
		return ctl_fail("sending %s: %s", proto_frames[f].name,
				canbus_strerror(rc, c->iface, why, sizeof(why)));
	return 0;
}

/* ---- main ------------------------------------------------------------------------- */

static int cmd_plot(const struct ctl *c, int argc, char **argv)
{
	return plot_main(&c->cfg, argc, argv);
}

struct ctl_command {
	const char *name;
	int (*run)(const struct ctl *c, int argc, char **argv);
};

static const struct ctl_command commands[] = {
	{ "mode", cmd_mode },	    { "target", cmd_target }, { "reset", cmd_reset },
	{ "program", cmd_program }, { "status", cmd_status }, { "decode", cmd_decode },
	{ "dbc", cmd_dbc },	    { "doc", cmd_doc },	      { "samples", cmd_samples },
	{ "monitor", cmd_monitor }, { "encode", cmd_encode }, { "send", cmd_send },
	{ "plot", cmd_plot },
};

int main(int argc, char **argv)
{
	struct ctl c = { .timeout_s = 2.0 };
	proto_config_default(&c.cfg);
	int rc = parse_global(&c, argc, argv);
	if (rc)
		return rc < 0 ? 0 : rc;
	if (optind >= argc)
		return ctl_usage(
		    "no command given (mode, target, reset, status, monitor, decode, dbc, "
		    "doc, samples)");
	const char *name = argv[optind];
	for (size_t i = 0; i < sizeof(commands) / sizeof(commands[0]); i++)
		if (!strcmp(name, commands[i].name))
			return commands[i].run(&c, argc - optind, argv + optind);
	return ctl_usage("unknown command '%s'", name);
}
