/* bus.c — `vibro-plant bus`: the simulated rig as CAN participants in real
 * time.  The nodes and the physics are nodes.c; this file is only the shell
 * around them: a socket, a 1 ms wall-clock tick, a trace file, and a control
 * FIFO for run-time fault switches. */
#include <errno.h>
#include <math.h>
#include <fcntl.h>
#include <getopt.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include "daemon/canbus.h"
#include "daemon/clock.h"
#include "plant/deliver.h"
#include "plant/fmt.h"
#include "plant/nodes.h"
#include "plant/plant.h"

#define BUS_QLEN 4096 /* frames held for --deliver: 4 s of ADC frames */

struct bus {
	struct plant pl;
	const char *iface;
	int sock, tick, ctl;
	FILE *trace;
	double trace_period, next_trace;
	double duration;
	double t0_mono, t0_real;
	unsigned long tx_fail;
	char ctl_buf[256];
	size_t ctl_len;
	/* --deliver: frames held until their receive time */
	bool regroup;
	struct plant_deliver dl;
	struct {
		struct canfd_frame f;
		bool fd;
		double rx;
	} q[BUS_QLEN];
	unsigned qh, qn;
	unsigned long q_full;
};

static volatile sig_atomic_t stop_req;

static void on_stop(int sig)
{
	(void)sig;
	stop_req = 1;
}

static void usage(FILE *to)
{
	fprintf(
	    to,
	    "usage: vibro-plant bus -i IFACE [options]\n"
	    "  the rig on CAN in real time: regulators REG1/REG2 and the ADC node\n"
	    "  -i, --interface IFACE  CAN interface (required)\n"
	    "  --rig NAME             start from a rig preset (vibro-plant rigs lists them)\n"
	    "  --set KEY=VALUE        model parameter on top of it (vibro-plant params)\n"
	    "  --no-link              c3 = k3 = 0 (independent exciters)\n"
	    "  --adc-rate HZ          samples per second and channel, 1000..5000 (2000)\n"
	    "  --fd                   send the CAN FD sample frame (28 samples)\n"
	    "  --channels 12|1|2      accelerometers present: both, element 1, element 2\n"
	    "  --noise SIGMA          accelerometer noise, m/s^2 (0.5)\n"
	    "  --seed N               noise generator seed (1)\n"
	    "  --reg-tau S --reg-rate PA_S --reg-max PA   regulator dynamics\n"
	    "  --master-timeout S     vent when the master's heartbeat stops (1.0; 0 = off)\n"
	    "  --master-back resume|vent  when it returns: resume the last set point\n"
	    "                         (default) or stay vented until a new one\n"
	    "  --autostart            operational without NMT start\n"
	    "  --deliver burst=MS|jitter=MS  hand frames to the bus as a bursty adapter\n"
	    "                         would: on a grid of MS, or up to MS late (repeatable)\n"
	    "  --clock-ppm PPM        the ADC node's clock fast (+) or slow by PPM\n"
	    "  --clock-jitter US      each ADC sample instant off its clock by US (sd)\n"
	    "  --fault 'SPEC'         start with a fault: 'silent adc', 'stuck reg1',\n"
	    "                         'stuck reg1 200000' (Pa), 'late reg2 4' (x slower),\n"
	    "                         'clip adc2 20' (m/s^2), 'corrupt 0.01', 'drop 0.01',\n"
	    "                         'noise 5', 'drift c1 100' (repeatable)\n"
	    "  --control FIFO         read the same fault lines at run time ('clear' ends them)\n"
	    "  --trace FILE.csv       true state every --trace-rate HZ (1000)\n"
	    "  --duration S           stop after S seconds (default: until SIGTERM)\n"
	    "  --period MS            wake every MS to advance the rig and send its\n"
	    "                         frames, 1..20 (1); over 1, its frames leave in\n"
	    "                         bursts of MS, with fewer wake-ups for a slow host\n");
}

static int parse_num(const char *opt, const char *s, double lo, double hi, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	if (end == s || *end || errno || !(*v >= lo && *v <= hi)) {
		fprintf(stderr, "vibro-plant bus: %s '%s': expected a number in %g..%g\n", opt, s,
			lo, hi);
		return -EINVAL;
	}
	return 0;
}

static int parse_channels(const char *s, unsigned *mask)
{
	if (!strcmp(s, "12") || !strcmp(s, "both"))
		*mask = 3u;
	else if (!strcmp(s, "1"))
		*mask = 1u;
	else if (!strcmp(s, "2"))
		*mask = 2u;
	else {
		fprintf(stderr, "vibro-plant bus: --channels '%s': expected 12, 1 or 2\n", s);
		return -EINVAL;
	}
	return 0;
}

enum {
	O_SET = 1000,
	O_NOLINK,
	O_RATE,
	O_FD,
	O_CHAN,
	O_NOISE,
	O_SEED,
	O_TAU,
	O_SLEW,
	O_MAX,
	O_MTO,
	O_AUTO,
	O_FAULT,
	O_CTL,
	O_TRACE,
	O_TRATE,
	O_DUR,
	O_MBACK,
	O_DELIVER,
	O_CPPM,
	O_CJIT,
	O_PERIOD
};

static const struct option bus_opts[] = {
	{ "interface", required_argument, NULL, 'i' },
	{ "set", required_argument, NULL, O_SET },
	{ "no-link", no_argument, NULL, O_NOLINK },
	{ "adc-rate", required_argument, NULL, O_RATE },
	{ "fd", no_argument, NULL, O_FD },
	{ "channels", required_argument, NULL, O_CHAN },
	{ "noise", required_argument, NULL, O_NOISE },
	{ "seed", required_argument, NULL, O_SEED },
	{ "reg-tau", required_argument, NULL, O_TAU },
	{ "reg-rate", required_argument, NULL, O_SLEW },
	{ "reg-max", required_argument, NULL, O_MAX },
	{ "master-timeout", required_argument, NULL, O_MTO },
	{ "master-back", required_argument, NULL, O_MBACK },
	{ "autostart", no_argument, NULL, O_AUTO },
	{ "fault", required_argument, NULL, O_FAULT },
	{ "control", required_argument, NULL, O_CTL },
	{ "trace", required_argument, NULL, O_TRACE },
	{ "trace-rate", required_argument, NULL, O_TRATE },
	{ "duration", required_argument, NULL, O_DUR },
	{ "deliver", required_argument, NULL, O_DELIVER },
	{ "clock-ppm", required_argument, NULL, O_CPPM },
	{ "clock-jitter", required_argument, NULL, O_CJIT },
	{ "period", required_argument, NULL, O_PERIOD },
	{ "help", no_argument, NULL, 'h' },
	{ NULL, 0, NULL, 0 },
};

struct bus_args {
	struct plant_cfg cfg;
	const char *faults[16];
	unsigned n_faults;
	const char *ctl_path, *trace_path;
	double trace_rate, period_ms;
	struct plant_deliver_cfg deliver;
};

static int parse_opt(int o, struct bus *b, struct bus_args *a, struct plant_rig *rig)
{
	double v = 0;
	struct plant_cfg *c = &a->cfg;
	switch (o) {
	case 'i':
		b->iface = optarg;
		return 0;
	case O_SET:
		if (!strncmp(optarg, "p1=", 3) || !strncmp(optarg, "p2=", 3)) {
			fprintf(stderr,
				"vibro-plant bus: --set %s: on the bus the supply pressures "
				"come from the regulators' set points\n",
				optarg);
			return -EINVAL;
		}
		return plant_rig_set(rig, optarg);
	case O_NOLINK:
		rig->p.c3 = rig->p.k3 = 0;
		return 0;
	case O_RATE:
		return parse_num("--adc-rate", optarg, 1000, 5000, &c->adc_rate_hz);
	case O_FD:
		c->adc_fd = true;
		return 0;
	case O_CHAN:
		return parse_channels(optarg, &c->adc_chan_mask);
	case O_NOISE:
		return parse_num("--noise", optarg, 0, 1000, &c->faults.noise);
	case O_SEED:
		if (parse_num("--seed", optarg, 1, 1e15, &v) != 0)
			return -EINVAL;
		c->seed = (uint64_t)v;
		return 0;
	case O_TAU:
		return parse_num("--reg-tau", optarg, 1e-4, 10, &c->reg_tau_s);
	case O_SLEW:
		return parse_num("--reg-rate", optarg, 1e3, 1e9, &c->reg_rate_pa_s);
	case O_MAX:
		return parse_num("--reg-max", optarg, 1e3, 1e7, &c->reg_max_pa);
	case O_MTO:
		return parse_num("--master-timeout", optarg, 0, 60, &c->master_timeout_s);
	case O_MBACK:
		if (strcmp(optarg, "resume") && strcmp(optarg, "vent")) {
			fprintf(stderr,
				"vibro-plant bus: --master-back '%s': expected resume or vent\n",
				optarg);
			return -EINVAL;
		}
		c->resume_on_master = !strcmp(optarg, "resume");
		return 0;
	case O_AUTO:
		c->autostart = true;
		return 0;
	case O_FAULT:
		if (a->n_faults >= 16)
			return -E2BIG;
		a->faults[a->n_faults++] = optarg;
		return 0;
	case O_CTL:
		a->ctl_path = optarg;
		return 0;
	case O_TRACE:
		a->trace_path = optarg;
		return 0;
	case O_TRATE:
		return parse_num("--trace-rate", optarg, 1, 10000, &a->trace_rate);
	case O_PERIOD:
		return parse_num("--period", optarg, 1, 20, &a->period_ms);
	case O_DUR:
		return parse_num("--duration", optarg, 0.001, 1e7, &b->duration);
	case O_DELIVER: {
		const char *why;
		if (plant_deliver_parse(optarg, &a->deliver, &why) != 0) {
			fprintf(stderr, "vibro-plant bus: --deliver '%s': %s\n", optarg, why);
			return -EINVAL;
		}
		return 0;
	}
	case O_CPPM:
		return parse_num("--clock-ppm", optarg, -1e4, 1e4, &c->adc_clock_ppm);
	case O_CJIT:
		if (parse_num("--clock-jitter", optarg, 0, 1e5, &v) != 0)
			return -EINVAL;
		c->adc_clock_jitter_s = v * 1e-6;
		return 0;
	default:
		return -EINVAL;
	}
}

/* The frames a plant node listens to: NMT, the master's heartbeat, set points. */
static int set_filters(struct bus *b)
{
	const struct proto_config *pc = &b->pl.cfg.proto;
	const enum proto_frame want[] = { PROTO_F_NMT, PROTO_F_DAEMON_HB, PROTO_F_REG1_SETPOINT,
					  PROTO_F_REG2_SETPOINT };
	struct can_filter f[4];
	for (unsigned i = 0; i < 4; i++) {
		f[i].can_id = proto_cob_id(pc, want[i]);
		f[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
	}
	return canbus_set_filters(b->sock, f, 4);
}

static int open_control(struct bus *b, const char *path)
{
	struct stat st;
	if (stat(path, &st) != 0 && mkfifo(path, 0600) != 0) {
		fprintf(stderr, "vibro-plant bus: --control %s: cannot create the FIFO: %s\n", path,
			strerror(errno));
		return -errno;
	}
	/* O_RDWR keeps a writer open ourselves, so the FIFO never reads EOF when
	 * the last `echo ... > FIFO` closes it. */
	b->ctl = open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
	if (b->ctl < 0) {
		fprintf(stderr, "vibro-plant bus: --control %s: %s\n", path, strerror(errno));
		return -errno;
	}
	return 0;
}

static void control_line(struct bus *b, const char *line)
{
	const char *why;
	if (plant_fault(&b->pl, line, &why) == 0)
		fprintf(stderr, "vibro-plant bus: t=%.3f s: fault switch '%s'\n", b->pl.t, line);
	else
		fprintf(stderr, "vibro-plant bus: control '%s' ignored: %s\n", line, why);
}

static void read_control(struct bus *b)
{
	ssize_t n = read(b->ctl, b->ctl_buf + b->ctl_len, sizeof(b->ctl_buf) - 1 - b->ctl_len);
	if (n <= 0)
		return;
	b->ctl_len += (size_t)n;
	b->ctl_buf[b->ctl_len] = '\0';
	char *nl;
	while ((nl = strchr(b->ctl_buf, '\n'))) {
		*nl = '\0';
		if (b->ctl_buf[0])
			control_line(b, b->ctl_buf);
		size_t used = (size_t)(nl - b->ctl_buf) + 1;
		memmove(b->ctl_buf, nl + 1, b->ctl_len - used + 1);
		b->ctl_len -= used;
	}
	if (b->ctl_len == sizeof(b->ctl_buf) - 1)
		b->ctl_len = 0; /* an endless line: drop it */
}

static void emit(void *ctx, double t, const struct canfd_frame *f, bool fd)
{
	struct bus *b = ctx;
	if (!b->regroup) {
		if (canbus_send(b->sock, f, fd) < 0)
			b->tx_fail++;
		return;
	}
	if (b->qn == BUS_QLEN) {
		b->q_full++;
		return;
	}
	unsigned i = (b->qh + b->qn++) % BUS_QLEN;
	b->q[i].f = *f;
	b->q[i].fd = fd;
	b->q[i].rx = plant_deliver_rx(&b->dl, t);
}

/* --deliver: the frames whose receive time has come, in order. */
static void release(struct bus *b, double t)
{
	while (b->qn && b->q[b->qh].rx <= t + 1e-9) {
		if (canbus_send(b->sock, &b->q[b->qh].f, b->q[b->qh].fd) < 0)
			b->tx_fail++;
		b->qh = (b->qh + 1) % BUS_QLEN;
		b->qn--;
	}
}

static void write_trace(struct bus *b)
{
	const double *x = b->pl.x;
	double u[MODEL_NU];
	if (!b->trace || b->pl.t + 1e-9 < b->next_trace)
		return;
	plant_supply(&b->pl, u);
	/* "%.4f,%.6f,%.9e,%.6e,%.9e,%.6e,%.2f,%.2f,%.2f,%.2f,%.4f,%.4f\n", at a
	 * tenth of fprintf's cost (plant/fmt.h: the row was as dear as the
	 * physics, and the one-CPU test guest is full). */
	const struct {
		double v;
		char sci;
		unsigned char dec;
	} col[] = {
		{ b->pl.t, 0, 4 },	{ b->t0_real + b->pl.t, 0, 6 }, { x[MODEL_X1], 1, 9 },
		{ x[MODEL_V1], 1, 6 },	{ x[MODEL_X2], 1, 9 },		{ x[MODEL_V2], 1, 6 },
		{ x[MODEL_PK1], 0, 2 }, { x[MODEL_PK2], 0, 2 },		{ u[0], 0, 2 },
		{ u[1], 0, 2 },		{ b->pl.acc[0], 0, 4 },		{ b->pl.acc[1], 0, 4 }
	};
	char row[12 * 400];
	size_t n = 0;
	for (size_t i = 0; i < sizeof(col) / sizeof(col[0]); i++) {
		if (i)
			row[n++] = ',';
		n += col[i].sci ? fmt_sci(row + n, sizeof(row) - n, col[i].v, col[i].dec)
				: fmt_fixed(row + n, sizeof(row) - n, col[i].v, col[i].dec);
	}
	row[n++] = '\n';
	fwrite(row, 1, n, b->trace);
	b->next_trace += b->trace_period;
}

/* Advance in 1 ms slices so the trace keeps its rate when a late tick
 * makes us catch up several milliseconds at once.  The plant moves in
 * whole integration steps: stop when less than half a step is left, or
 * this loop would wait for a step that never comes. */
static int advance_to(struct bus *b, double t)
{
	while (t - b->pl.t >= 0.5 * INTEG_RT_STEP) {
		double step_to = b->pl.t + 0.001 < t ? b->pl.t + 0.001 : t;
		int rc = plant_advance(&b->pl, step_to, emit, b);
		write_trace(b);
		if (rc != 0) {
			fprintf(stderr,
				"vibro-plant bus: model failed at t=%.4f s (%s); state frozen\n",
				b->pl.t, strerror(-rc));
			return rc;
		}
	}
	return 0;
}

/* Each frame reaches the nodes at the time the kernel received it: after
 * a stall of this process (a loaded host), the catch-up replays the
 * master's heartbeats where they came, instead of all at the start, which
 * made the regulators time the master out on a heartbeat they had. */
static int read_bus(struct bus *b, double until)
{
	struct canfd_frame f;
	struct timespec ts;
	bool fd;
	for (int i = 0; i < 4096; i++) {
		int rc = canbus_recv(b->sock, &f, &fd, &ts, 0);
		if (rc <= 0)
			return 0;
		double at = (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9 - b->t0_real;
		if (at > until)
			at = until;
		if (until >= 0 && (rc = advance_to(b, at)) != 0)
			return rc;
		plant_rx(&b->pl, &f, fd);
	}
	return 0;
}

static int tick(struct bus *b)
{
	uint64_t exp;
	if (read(b->tick, &exp, sizeof(exp)) != (ssize_t)sizeof(exp))
		return 0;
	double t = clock_s(CLOCK_MONOTONIC) - b->t0_mono;
	if (b->duration > 0 && t > b->duration)
		t = b->duration;
	int rc = read_bus(b, t);
	if (rc == 0)
		rc = advance_to(b, t);
	if (rc != 0)
		return rc;
	release(b, t);
	return b->duration > 0 && t >= b->duration ? 1 : 0;
}

static int loop(struct bus *b)
{
	struct pollfd p[3] = { { .fd = b->tick, .events = POLLIN },
			       { .fd = b->sock, .events = POLLIN },
			       { .fd = b->ctl, .events = POLLIN } };
	while (!stop_req) {
		int n = poll(p, b->ctl >= 0 ? 3 : 2, 100);
		if (n < 0 && errno != EINTR)
			return -errno;
		if (b->ctl >= 0 && (p[2].revents & POLLIN))
			read_control(b);
		/* The tick first: it feeds the frames waiting at their times. */
		if (p[0].revents & POLLIN) {
			int rc = tick(b);
			if (rc != 0)
				return rc > 0 ? 0 : rc;
		}
		if ((p[1].revents & POLLIN) && read_bus(b, -1.0) != 0)
			return -EIO;
	}
	return 0;
}

static int setup(struct bus *b, struct bus_args *a)
{
	char why[256];
	b->sock = canbus_open(b->iface, CANBUS_NONBLOCK | CANBUS_TIMESTAMPS |
					    (a->cfg.adc_fd ? CANBUS_FD : 0));
	if (b->sock < 0) {
		fprintf(stderr, "vibro-plant bus: %s\n",
			canbus_strerror(b->sock, b->iface, why, sizeof(why)));
		return b->sock;
	}
	int rc = set_filters(b);
	if (rc < 0)
		return rc;
	b->tick = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
	long ns = lround(a->period_ms * 1e6);
	struct itimerspec its = { .it_interval = { ns / 1000000000L, ns % 1000000000L },
				  .it_value = { ns / 1000000000L, ns % 1000000000L } };
	if (b->tick < 0 || timerfd_settime(b->tick, 0, &its, NULL) != 0)
		return -errno;
	if (a->ctl_path && (rc = open_control(b, a->ctl_path)) != 0)
		return rc;
	if (a->trace_path) {
		b->trace = fopen(a->trace_path, "we");
		if (!b->trace) {
			fprintf(stderr, "vibro-plant bus: --trace %s: %s\n", a->trace_path,
				strerror(errno));
			return -errno;
		}
		fprintf(b->trace, "t_s,t_unix,x1_m,v1_mps,x2_m,v2_mps,pk1_pa,pk2_pa,p1_pa,p2_pa,"
				  "a1_mps2,a2_mps2\n");
		b->trace_period = 1.0 / a->trace_rate;
	}
	return 0;
}

int plant_bus_main(int argc, char **argv)
{
	static struct bus b;
	struct bus_args a = { .trace_rate = 1000.0, .period_ms = 1.0 };
	struct plant_rig rig;
	int o;
	plant_rig_default(&rig);
	plant_cfg_default(&a.cfg);
	b.ctl = -1;
	optind = 1;
	while ((o = getopt_long(argc, argv, "i:h", bus_opts, NULL)) != -1) {
		if (o == 'h') {
			usage(stdout);
			return 0;
		}
		if (o == '?' || parse_opt(o, &b, &a, &rig) != 0)
			return 2;
	}
	if (!b.iface || optind < argc) {
		fprintf(stderr, "vibro-plant bus: %s; try 'vibro-plant bus --help'\n",
			b.iface ? "unexpected argument" : "-i IFACE is required");
		return 2;
	}
	a.cfg.model = rig.p;
	plant_init(&b.pl, &a.cfg);
	b.regroup = a.deliver.burst_s > 0 || a.deliver.jitter_s > 0;
	plant_deliver_init(&b.dl, &a.deliver, a.cfg.seed + 2);
	for (unsigned i = 0; i < a.n_faults; i++) {
		const char *why;
		if (plant_fault(&b.pl, a.faults[i], &why) != 0) {
			fprintf(stderr, "vibro-plant bus: --fault '%s': %s\n", a.faults[i], why);
			return 2;
		}
	}
	if (setup(&b, &a) != 0)
		return 1;
	signal(SIGTERM, on_stop);
	signal(SIGINT, on_stop);
	/* The trace's t_unix and the frames' kernel stamps must share one
	 * origin: a preemption between two plain reads put the demo's truth
	 * up to 0.75 ms off the frames (docs/observer.md 10). */
	b.t0_mono = clock_s(CLOCK_MONOTONIC);
	b.t0_real = b.t0_mono + clock_rt_offset(NULL);
	const uint8_t *id = a.cfg.proto.node;
	fprintf(stderr,
		"vibro-plant bus: on %s: REG1 0x%02X, REG2 0x%02X, ADC 0x%02X "
		"(%.0f Hz, channels %s%s)\n",
		b.iface, id[PROTO_NODE_REG1], id[PROTO_NODE_REG2], id[PROTO_NODE_ADC],
		a.cfg.adc_rate_hz,
		a.cfg.adc_chan_mask == 3   ? "1+2"
		: a.cfg.adc_chan_mask == 1 ? "1"
					   : "2",
		a.cfg.adc_fd ? ", CAN FD" : "");
	int rc = loop(&b);
	if (b.trace)
		fclose(b.trace);
	fprintf(stderr,
		"vibro-plant bus: stopped at t=%.3f s: %lu frames sent (%lu corrupted on purpose, "
		"%lu failed), %lu dropped on purpose, %lu bad frames received%s\n",
		b.pl.t, b.pl.sent, b.pl.corrupted, b.tx_fail, b.pl.dropped, b.pl.rx_bad,
		b.q_full ? ", frames lost: the --deliver queue was full" : "");
	canbus_close(b.sock);
	return rc == 0 ? 0 : 1;
}
