/* vibrod.c — the daemon: a thin I/O shell around the control core.
 *
 * One thread, one epoll loop over four descriptors:
 *   the CAN_RAW socket  frames and error frames  -> core_on_frame / core_on_bus
 *   a timerfd           the control tick (1 kHz)  -> core_on_tick
 *   a signalfd          SIGTERM/SIGINT: safe stop; SIGHUP: reload
 *   a timerfd           1 Hz housekeeping: STATUS=, interface state, reopen
 * Whatever the core returns (frames, log lines, READY) is carried out here
 * and nowhere else.  Everything is set up before the loop; the loop itself
 * allocates nothing.
 *
 * Why one thread and a timerfd rather than an RT thread sleeping with
 * clock_nanosleep(TIMER_ABSTIME): the core's work per tick is a few
 * microseconds and every input arrives through the same loop, so a single
 * SCHED_FIFO thread has no lock and no queue between I/O and control.  On
 * PREEMPT_RT a timerfd expiry is delivered through softirq context, which
 * adds latency that clock_nanosleep in hard-irq context avoids; if tick
 * jitter ever matters more than the simplicity, split the tick into its own
 * thread then.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/mman.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>
#include <linux/can/error.h>

#include "config/config.h"
#include "daemon/canbus.h"
#include "daemon/canif.h"
#include "daemon/cansock.h"
#include "daemon/clock.h"
#include "daemon/core/core.h"
#include "daemon/log.h"
#include "daemon/notify.h"
#include "daemon/record.h"
#include "daemon/replay.h"

#define EX_CONFIG 78 /* sysexits.h: configuration error */

enum { EV_CAN = 1, EV_TICK, EV_SIGNAL, EV_HOUSE };

struct daemon {
	struct vibro_config cfg;
	const char *cfg_path; /* NULL: built-in defaults */
	const char *iface_override;
	struct core core;
	struct cansock sock;
	bool sock_open;
	int ep, tick_fd, sig_fd, house_fd;
	struct notify nt;
	double rt_offset; /* CLOCK_REALTIME - CLOCK_MONOTONIC, for kernel timestamps */
	unsigned long overruns, rx_drops, tx_errors, impostors;
	struct log_limit overrun_ll, tx_ll, drop_ll, imp_ll;
	bool stopping;
	bool has_ctrl;		/* a real controller with a state (not vcan) */
	struct recorder *rec;	/* [record] / [metrics]; NULL: neither */
	const char *record_dir; /* --record-dir */
	double tick_due;	/* when the next tick is due (CLOCK_MONOTONIC) */
};

/* ---- configuration ---------------------------------------------------------- */

/* Loads path (or the defaults when path is NULL and the default file does
 * not exist) into *out.  Returns 0 or EX_CONFIG with the reason logged. */
static int load_config(const char *path, const char *iface, struct vibro_config *out)
{
	char err[512];
	if (!path && access(CONFIG_DEFAULT_PATH, F_OK) == 0)
		path = CONFIG_DEFAULT_PATH;
	if (!path) {
		config_defaults(out);
	} else if (config_load(path, out, err, sizeof(err)) != CONFIG_OK) {
		log_msg(LOG_ERR, "%s", err);
		return EX_CONFIG;
	}
	if (iface)
		snprintf(out->can.interface, sizeof(out->can.interface), "%s", iface);
	return 0;
}

/* ---- CAN ------------------------------------------------------------------------ */

/* Kernel filters: every identifier the protocol defines.  Those we send
 * ourselves come back only from another node (a socket does not receive its
 * own frames): an impostor, counted and reported, never fed to the core.
 * Everything else never reaches user space. */
static unsigned build_filters(const struct proto_config *pc, struct can_filter *f)
{
	unsigned n = 0;
	for (int i = 0; i < PROTO_F_COUNT && n < CANSOCK_MAX_FILTERS; i++) {
		f[n].can_id = proto_cob_id(pc, (enum proto_frame)i);
		f[n].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
		n++;
	}
	return n;
}

/* The kernel drops what arrives while the queue is full: a daemon delayed
 * for a while (a loaded host, a VM) would lose heartbeats it has in fact
 * received and call a live node dead.  Failing to get the size is a warning,
 * not a reason to stop. */
static void set_rcvbuf(struct daemon *d)
{
	int want = (int)d->cfg.can.rcvbuf;
	if (want == 0)
		return;
	int got = canbus_set_rcvbuf(d->sock.fd, want);
	if (got < want)
		log_msg(LOG_WARNING,
			"[can] rcvbuf %d on %s: the kernel granted %d bytes%s%s; frames may be "
			"dropped under load (run with CAP_NET_ADMIN or raise net.core.rmem_max)",
			want, d->cfg.can.interface, got < 0 ? 0 : got, got < 0 ? ": " : "",
			got < 0 ? strerror(-got) : "");
}

static int open_bus(struct daemon *d)
{
	struct can_filter f[CANSOCK_MAX_FILTERS];
	unsigned n = build_filters(&d->cfg.core.proto, f);
	const can_err_mask_t errs = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_BUSERROR |
				    CAN_ERR_RESTARTED | CAN_ERR_TX_TIMEOUT;
	int rc = cansock_open(&d->sock, d->cfg.can.interface, d->cfg.can.fd, f, n, errs);
	if (rc != 0)
		return rc;
	set_rcvbuf(d);
	struct epoll_event ev = { .events = EPOLLIN, .data.u32 = EV_CAN };
	if (epoll_ctl(d->ep, EPOLL_CTL_ADD, d->sock.fd, &ev) != 0) {
		rc = -errno;
		cansock_close(&d->sock);
		return rc;
	}
	d->sock_open = true;
	return 0;
}

static void close_bus(struct daemon *d)
{
	if (!d->sock_open)
		return;
	epoll_ctl(d->ep, EPOLL_CTL_DEL, d->sock.fd, NULL);
	cansock_close(&d->sock);
	d->sock_open = false;
}

static bool iface_up(const char *iface)
{
	char path[64], buf[32];
	snprintf(path, sizeof(path), "/sys/class/net/%s/flags", iface);
	FILE *fp = fopen(path, "re");
	if (!fp)
		return false;
	bool up = fgets(buf, sizeof(buf), fp) && (strtoul(buf, NULL, 16) & 0x1u);
	fclose(fp);
	return up;
}

static void apply(struct daemon *d, struct core_out *out);

static void bus_lost(struct daemon *d, int err)
{
	struct core_out out = { 0 };
	log_msg(LOG_ERR,
		"CAN interface %s: %s; safe state kept, reopening once it is up again "
		"(check 'ip link show %s')",
		d->cfg.can.interface, strerror(-err), d->cfg.can.interface);
	close_bus(d);
	core_on_bus(&d->core, CORE_BUS_DOWN, clock_mono_s(), &out);
	apply(d, &out);
}

static void try_reopen(struct daemon *d)
{
	if (d->sock_open || !iface_up(d->cfg.can.interface))
		return;
	int rc = open_bus(d);
	if (rc != 0)
		return; /* logged once when it went down; try again next second */
	struct core_out out = { 0 };
	log_msg(LOG_NOTICE, "CAN interface %s is up again: reopened", d->cfg.can.interface);
	core_on_bus(&d->core, CORE_BUS_UP, clock_mono_s(), &out);
	apply(d, &out);
}

/* t: the frame's time on the core's clock (the replay's is the log's). */
static void on_error_frame(struct daemon *d, const struct canfd_frame *f, double t,
			   struct core_out *out)
{
	/* [can] restart_ms > 0: restart after a bus-off (the kernel may already
	 * do it with its own restart-ms; asking again is harmless).  0: stay
	 * off the bus, in FAULT, until someone looks at the wiring. */
	if (core_on_error_frame(&d->core, f, t, out) && d->cfg.can.restart_ms > 0 && d->has_ctrl) {
		int rc = canif_restart(d->cfg.can.interface);
		log_msg(rc ? LOG_ERR : LOG_NOTICE, "CAN %s bus-off: restart %s%s",
			d->cfg.can.interface, rc ? "failed: " : "requested",
			rc ? strerror(-rc) : "");
	}
}

/* The frame's kernel receive time on the core's monotonic clock: the
 * kernel stamps CLOCK_REALTIME, so shift by the offset measured at start and
 * every second (a clock step moves it; never let a stamp lie in the future). */
static double rx_time(const struct daemon *d, const struct cansock_rx *rx)
{
	double t_now = clock_mono_s();
	if (rx->ts.tv_sec == 0)
		return t_now;
	double t = (double)rx->ts.tv_sec + (double)rx->ts.tv_nsec * 1e-9 - d->rt_offset;
	return t > t_now ? t_now : t;
}

/* A frame on an identifier only vibrod sends, from someone else: a second
 * vibrod or a misconfigured node, which could keep the regulators fed
 * with a heartbeat after we stop.  Counted and logged (once a second). */
static bool impostor(struct daemon *d, const struct canfd_frame *f)
{
	canid_t id = f->can_id & CAN_SFF_MASK;
	if (f->can_id & CAN_EFF_FLAG)
		return false;
	for (int i = 0; i < PROTO_F_COUNT; i++) {
		if (proto_frames[i].sender != PROTO_NODE_DAEMON ||
		    proto_cob_id(&d->cfg.core.proto, (enum proto_frame)i) != id)
			continue;
		d->impostors++;
		log_limited(&d->imp_ll, clock_mono_s(), 1.0, LOG_ERR,
			    "CAN %s: another node sends on 0x%03X (%s), which only this vibrod "
			    "should send (%lu such frames so far): stop the second vibrod or fix "
			    "that node's ID",
			    d->cfg.can.interface, id, proto_frames[i].name, d->impostors);
		return true;
	}
	return false;
}

/* The longest one read of the socket may take (20 ticks at 1 kHz): far
 * below the nodes' timeouts, long enough to catch up. */
#define READ_BUDGET_S 0.02

/* Reads up to max frames, fewer when the socket is empty or, with
 * budget_s > 0, once that much time has gone by.  True when it stopped
 * with frames possibly left in the queue. */
static bool read_frames(struct daemon *d, int max, double budget_s)
{
	struct cansock_rx rx;
	double end = budget_s > 0 ? clock_mono_s() + budget_s : 0;
	for (int i = 0; i < max && d->sock_open; i++) {
		if (end > 0 && i > 0 && clock_mono_s() > end)
			return true;
		int rc = cansock_recv(&d->sock, &rx);
		if (rc == 0)
			return false;
		if (rc < 0) {
			bus_lost(d, rc);
			return false;
		}
		if (!rx.is_error && impostor(d, &rx.frame))
			continue;
		struct core_out out = { 0 };
		double t = rx_time(d, &rx);
		if (rx.new_drops) {
			d->rx_drops += rx.new_drops;
			log_limited(&d->drop_ll, t, 1.0, LOG_WARNING,
				    "CAN %s: kernel dropped %lu received frames so far "
				    "(receive queue full; raise [can] rcvbuf)",
				    d->cfg.can.interface, d->rx_drops);
		}
		record_frame(d->rec, &rx.frame, rx.is_fd, false, &rx.ts);
		if (rx.is_error)
			on_error_frame(d, &rx.frame, t, &out);
		else
			core_on_frame(&d->core, &rx.frame, rx.is_fd, t, &out);
		apply(d, &out);
	}
	return d->sock_open;
}

/* Bounded per event, so one busy bus cannot starve the tick: by frames,
 * and by the tick's own read budget.  A bound in frames alone (256) took
 * over 500 ms in a one-CPU emulated guest (three observer instants per
 * frame), and the tick, late by that much, reported a stall of vibrod's
 * own making.  With a bound of one tick period instead, a run beside two
 * CPU hogs recorded a step back of 0.3 s between a frame vibrod sent and
 * one it read next, more than a replay takes: vibrod behind its bus,
 * likely because it then ticked after every millisecond of reading. */
static void on_can(struct daemon *d, uint32_t events)
{
	if (events & EPOLLERR) {
		int err = 0;
		socklen_t len = sizeof(err);
		getsockopt(d->sock.fd, SOL_SOCKET, SO_ERROR, &err, &len);
		bus_lost(d, err ? -err : -EIO);
		return;
	}
	read_frames(d, 256, READ_BUDGET_S);
}

/* ---- carrying out the core's decisions ---------------------------------------- */

static void send_frames(struct daemon *d, const struct core_out *out)
{
	for (unsigned i = 0; i < out->n_frames && d->sock_open; i++) {
		int rc = cansock_send(&d->sock, &out->frame[i], out->fd[i]);
		if (rc == 0) {
			record_frame(d->rec, &out->frame[i], out->fd[i], true, NULL);
			continue;
		}
		if (rc == -ENETDOWN || rc == -ENODEV || rc == -ENXIO) {
			bus_lost(d, rc);
			return;
		}
		d->tx_errors++;
		log_limited(&d->tx_ll, clock_mono_s(), 1.0, LOG_WARNING,
			    "CAN %s: sending frame 0x%03X failed: %s (%lu send errors so far)",
			    d->cfg.can.interface, out->frame[i].can_id & CAN_SFF_MASK,
			    strerror(-rc), d->tx_errors);
	}
}

/* systemd's STATUS=: the core's line, and what the recorder lost. */
static void status_line(const struct daemon *d, char *line, size_t len)
{
	core_status_line(&d->core, line, len);
	if (d->rec) {
		size_t n = strlen(line);
		snprintf(line + n, len - n, " rec_drops=%lu+%lu", record_ring_drops(d->rec),
			 record_disk_drops(d->rec));
	}
}

static void apply(struct daemon *d, struct core_out *out)
{
	send_frames(d, out);
	for (unsigned i = 0; i < out->n_logs; i++)
		log_msg((int)out->log[i].level, "%s", out->log[i].text);
	if (out->dropped_frames)
		log_msg(LOG_ERR, "internal: %u frames did not fit one core output (please report)",
			out->dropped_frames);
	if (out->dropped_logs)
		log_msg(LOG_ERR,
			"internal: %u log lines did not fit one core output (please report)",
			out->dropped_logs);
	if (out->ready)
		notify_ready(&d->nt);
	if (out->status_changed) {
		char line[320];
		status_line(d, line, sizeof(line));
		notify_status(&d->nt, line);
	}
	if (out->stopped)
		d->stopping = true;
}

/* ---- timers and signals ------------------------------------------------------- */

static int make_timer(double period_s)
{
	int fd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
	if (fd < 0)
		return -errno;
	long ns = (long)(period_s * 1e9);
	struct itimerspec its = { .it_interval = { ns / 1000000000L, ns % 1000000000L },
				  .it_value = { ns / 1000000000L, ns % 1000000000L } };
	if (timerfd_settime(fd, 0, &its, NULL) != 0) {
		int e = -errno;
		close(fd);
		return e;
	}
	return fd;
}

static void on_tick(struct daemon *d)
{
	uint64_t exp = 0;
	if (read(d->tick_fd, &exp, sizeof(exp)) != (ssize_t)sizeof(exp))
		return;
	double t = clock_mono_s(), period = 1.0 / d->cfg.control.tick_hz;
	double due = d->tick_due + (double)(exp - 1) * period;
	d->tick_due = due + period;
	if (exp > 1) {
		/* Missed periods are skipped, not replayed in a burst: the core
		 * works from the time it is given, not from a tick count. */
		d->overruns += exp - 1;
		log_limited(&d->overrun_ll, t, 1.0, LOG_WARNING,
			    "control loop overrun: %lu tick periods skipped so far", d->overruns);
	}
	/* Frames the kernel already stamped go to the core before the tick
	 * judges the nodes' timeouts: after a stall of this process (a loaded
	 * host), a heartbeat waiting in the queue proves its node alive.  The
	 * time budget (20 ticks) keeps a daemon that is behind from holding
	 * back its own heartbeat, which the regulators time out after 1 s. */
	core_rx_behind(&d->core, d->sock_open && read_frames(d, 8192, READ_BUDGET_S));
	/* The tick runs at the time after that drain: frames stamped while it
	 * ran are in the core, and a tick at the earlier time would carry the
	 * estimate to an instant before the newest sample (in a busy VM the
	 * live estimate read up to a drain's length ahead of the truth). */
	t = clock_mono_s();
	struct core_out out = { 0 };
	core_on_tick(&d->core, t, &out);
	apply(d, &out);
	record_tick(d->rec, &d->core, t, t > due ? t - due : 0, d->rt_offset);
	if (core_healthy(&d->core))
		notify_watchdog(&d->nt, t);
}

static void reload(struct daemon *d)
{
	struct vibro_config fresh;
	notify_reloading(&d->nt);
	if (load_config(d->cfg_path, d->iface_override, &fresh) != 0) {
		log_msg(LOG_ERR, "reload: keeping the running configuration");
	} else if (strcmp(fresh.can.interface, d->cfg.can.interface) != 0 ||
		   memcmp(&fresh.core.proto, &d->cfg.core.proto, sizeof(fresh.core.proto)) != 0) {
		log_msg(LOG_WARNING, "reload: [can] and [nodes] changes need a restart; "
				     "keeping the running configuration");
	} else {
		int rc = core_reconfigure(&d->core, &fresh.core);
		if (rc == -EBUSY) {
			log_msg(LOG_WARNING,
				"reload: the rig is in mode %s or running its program; keeping "
				"the running configuration (reload again in IDLE)",
				proto_mode_name(core_mode(&d->core)));
		} else if (rc != 0) {
			log_msg(LOG_ERR, "reload: [modes]/[program] refused by the mode machine; "
					 "keeping the running configuration");
		} else {
			d->cfg = fresh;
			log_msg(LOG_INFO, "reload: configuration reloaded");
		}
	}
	notify_ready(&d->nt);
}

static void on_signal(struct daemon *d)
{
	struct signalfd_siginfo si;
	if (read(d->sig_fd, &si, sizeof(si)) != (ssize_t)sizeof(si))
		return;
	if (si.ssi_signo == SIGHUP) {
		record_flush(d->rec);
		reload(d);
		return;
	}
	struct core_out out = { 0 };
	log_msg(LOG_INFO, "signal %s: safe stop", strsignal((int)si.ssi_signo));
	notify_stopping(&d->nt);
	core_request_stop(&d->core, clock_mono_s(), &out);
	apply(d, &out);
}

static void on_house(struct daemon *d)
{
	uint64_t exp;
	char line[320];
	if (read(d->house_fd, &exp, sizeof(exp)) != (ssize_t)sizeof(exp))
		return;
	d->rt_offset = clock_rt_offset(NULL);
	try_reopen(d);
	struct record_shell sh = { d->overruns, d->rx_drops, d->tx_errors };
	record_second(d->rec, &d->core, &sh);
	status_line(d, line, sizeof(line));
	notify_status(&d->nt, line);
	if (d->sock_open && d->has_ctrl && canif_state(d->cfg.can.interface) == CANIF_BUS_OFF) {
		struct core_out out = { 0 };
		core_on_bus(&d->core, CORE_BUS_OFF, clock_mono_s(), &out);
		apply(d, &out);
	}
}

/* ---- start-up ------------------------------------------------------------------- */

static void setup_realtime(const struct vibro_config *c)
{
	if (c->realtime.mlock && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
		log_msg(LOG_WARNING,
			"[realtime] mlock: mlockall failed (%s); running without locked memory "
			"(needs CAP_IPC_LOCK or LimitMEMLOCK=infinity: the realtime.conf drop-in)",
			strerror(errno));
	if (c->realtime.priority > 0) {
		struct sched_param sp = { .sched_priority = c->realtime.priority };
		if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
			log_msg(LOG_WARNING,
				"[realtime] priority %d: SCHED_FIFO refused (%s); running with "
				"normal scheduling (needs CAP_SYS_NICE or LimitRTPRIO: the "
				"realtime.conf drop-in)",
				(int)c->realtime.priority, strerror(errno));
	}
}

/* Nothing vibrod does on a plain CAN_RAW socket needs root; say so once, with
 * the way out, rather than refuse (the tests and a bench may run it so). */
static void warn_if_root(void)
{
	if (geteuid() != 0)
		return;
	log_msg(LOG_WARNING,
		"running as root, which vibrod does not need: run it as an unprivileged "
		"user, e.g. 'systemctl start vibrod@IFACE' (DynamicUser=, no capabilities; "
		"see vibrod(8))");
}

static void configure_iface(const struct vibro_config *c)
{
	if (!c->can.bitrate && !c->can.restart_ms)
		return;
	int rc = canif_configure(c->can.interface, c->can.bitrate, c->can.restart_ms);
	if (rc != 0)
		log_msg(LOG_WARNING,
			"[can] bitrate %u / restart_ms %u on %s not set: %s; using the interface "
			"as it is (set them outside vibrod with ip link or systemd-networkd and "
			"leave them 0, see vibrod(8))",
			c->can.bitrate, c->can.restart_ms, c->can.interface, strerror(-rc));
}

static int add_fd(int ep, int fd, uint32_t tag)
{
	struct epoll_event ev = { .events = EPOLLIN, .data.u32 = tag };
	return epoll_ctl(ep, EPOLL_CTL_ADD, fd, &ev) == 0 ? 0 : -errno;
}

static int setup_loop(struct daemon *d)
{
	sigset_t set;
	sigemptyset(&set);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGINT);
	sigaddset(&set, SIGHUP);
	if (sigprocmask(SIG_BLOCK, &set, NULL) != 0)
		return -errno;
	d->ep = epoll_create1(EPOLL_CLOEXEC);
	d->sig_fd = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
	d->tick_fd = make_timer(1.0 / d->cfg.control.tick_hz);
	d->tick_due = clock_mono_s() + 1.0 / d->cfg.control.tick_hz;
	d->house_fd = make_timer(1.0);
	if (d->ep < 0 || d->sig_fd < 0)
		return -errno;
	if (d->tick_fd < 0 || d->house_fd < 0)
		return d->tick_fd < 0 ? d->tick_fd : d->house_fd;
	int rc = add_fd(d->ep, d->sig_fd, EV_SIGNAL);
	if (rc == 0)
		rc = add_fd(d->ep, d->tick_fd, EV_TICK);
	if (rc == 0)
		rc = add_fd(d->ep, d->house_fd, EV_HOUSE);
	return rc;
}

/* What came in and what was refused or lost, once at the end: the fault
 * suite (tests/faults) accounts for every frame it injected with this. */
static void log_counters(const struct daemon *d)
{
	const struct core *c = &d->core;
	unsigned long bad = 0;
	for (unsigned k = 0; k < PROTO_E_COUNT; k++)
		bad += c->rx_bad[k];
	log_msg(
	    LOG_INFO,
	    "counters: %lu frames accepted, %lu refused (length %lu, range %lu, reserved "
	    "bits %lu, format %lu, node %lu), %lu not for us, %u commands rejected (mod 256), %lu "
	    "dropped by the kernel, %lu on our own IDs from another node, %lu send errors, %lu "
	    "tick periods skipped",
	    c->rx_frames, bad, c->rx_bad[PROTO_E_INDEX(PROTO_E_LEN)],
	    c->rx_bad[PROTO_E_INDEX(PROTO_E_RANGE)], c->rx_bad[PROTO_E_INDEX(PROTO_E_RESERVED)],
	    c->rx_bad[PROTO_E_INDEX(PROTO_E_FORMAT)], c->rx_bad[PROTO_E_INDEX(PROTO_E_NODE)],
	    c->rx_foreign, c->reject_count, d->rx_drops, d->impostors, d->tx_errors, d->overruns);
}

static int run(struct daemon *d)
{
	struct epoll_event evs[8];
	while (!d->stopping) {
		int n = epoll_wait(d->ep, evs, 8, -1);
		if (n < 0 && errno != EINTR) {
			log_msg(LOG_ERR, "epoll_wait: %s", strerror(errno));
			return 1;
		}
		/* The tick first: after a stall (SIGSTOP, a starved machine) both
		 * are ready at once, and the tick is what notices the clock jump
		 * and says so before the frames queued meanwhile are judged. */
		for (int i = 0; i < n; i++)
			if (evs[i].data.u32 == EV_TICK)
				on_tick(d);
		for (int i = 0; i < n; i++) {
			switch (evs[i].data.u32) {
			case EV_CAN:
				if (d->sock_open)
					on_can(d, evs[i].events);
				break;
			case EV_SIGNAL:
				on_signal(d);
				break;
			case EV_HOUSE:
				on_house(d);
				break;
			}
		}
	}
	log_counters(d);
	/* The recording's completeness at a glance (t_record_frames reads it). */
	log_msg(LOG_INFO,
		"stopped (%lu received frames dropped by the kernel, %lu sample instants "
		"not carried to the ticks while behind, %lu tick periods skipped)",
		d->rx_drops, d->core.est.shed_instants, d->overruns);
	return 0;
}

static int start(struct daemon *d)
{
	if (core_init(&d->core, &d->cfg.core, clock_mono_s()) != 0) {
		log_msg(LOG_ERR,
			"configuration refused by the control core: [nodes] IDs 1..127 and "
			"distinct with timeouts > 0, and [modes]/[program] consistent "
			"(vibrod --check-config names the key)");
		return EX_CONFIG;
	}
	warn_if_root();
	setup_realtime(&d->cfg);
	configure_iface(&d->cfg);
	int rc = setup_loop(d);
	if (rc != 0) {
		log_msg(LOG_ERR, "event loop setup failed: %s", strerror(-rc));
		return 1;
	}
	/* After setup_loop: the writer thread inherits the blocked signals. */
	rc = record_start(&d->rec, &d->cfg, d->record_dir);
	if (rc != 0)
		return rc == -ENOMEM ? 1 : EX_CONFIG;
	core_estimate_every_tick(&d->core, record_ticks(d->rec));
	rc = open_bus(d);
	if (rc != 0) {
		char why[256];
		log_msg(LOG_ERR, "%s (set [can] interface or -i)",
			canbus_strerror(rc, d->cfg.can.interface, why, sizeof(why)));
		record_close(d->rec);
		return 1;
	}
	d->has_ctrl = canif_has_controller(d->cfg.can.interface);
	d->rt_offset = clock_rt_offset(NULL);
	notify_init(&d->nt, clock_mono_s());
	log_msg(LOG_INFO, "vibrod %s on %s: waiting for nodes 0x%02X, 0x%02X, 0x%02X",
		VIBRO_VERSION, d->cfg.can.interface, d->cfg.core.proto.node[PROTO_NODE_REG1],
		d->cfg.core.proto.node[PROTO_NODE_REG2], d->cfg.core.proto.node[PROTO_NODE_ADC]);
	rc = run(d);
	record_close(d->rec); /* everything recorded is written and synced */
	return rc;
}

/* ---- command line --------------------------------------------------------------- */

static void usage(FILE *to)
{
	fprintf(
	    to,
	    "usage: vibrod [-c FILE] [-i IFACE]\n"
	    "       vibrod --check-config FILE\n"
	    "       vibrod --help | --version\n"
	    "  -c, --config FILE     configuration (default %s if it exists,\n"
	    "                        else built-in defaults; see vibrod.conf(5))\n"
	    "  -i, --interface IFACE CAN interface, overrides [can] interface\n"
	    "  --record-dir DIR      record frames and ticks into DIR (turns [record] on)\n"
	    "  --check-config FILE   validate FILE, exit 0 or 78\n"
	    "  --replay LOG [--out CSV] [--max-gap S] [--ticks TICKS.csv]\n"
	    "                        run the core over a candump -l log (- = stdin);\n"
	    "                        a gap over S seconds (default %.0f) restarts the\n"
	    "                        time base; out-of-order or absurd timestamps: exit 1;\n"
	    "                        --ticks: tick at the t_unix times of a recorder's\n"
	    "                        ticks.csv (the live run's ticks) instead of every period\n",
	    CONFIG_DEFAULT_PATH, REPLAY_MAX_GAP_S_DEF);
}

int main(int argc, char **argv)
{
	static struct daemon d; /* static: large, and zero-initialised */
	static const struct option opts[] = { { "config", required_argument, NULL, 'c' },
					      { "interface", required_argument, NULL, 'i' },
					      { "check-config", required_argument, NULL, 'C' },
					      { "replay", required_argument, NULL, 'R' },
					      { "out", required_argument, NULL, 'O' },
					      { "max-gap", required_argument, NULL, 'G' },
					      { "ticks", required_argument, NULL, 'T' },
					      { "record-dir", required_argument, NULL, 'D' },
					      { "help", no_argument, NULL, 'h' },
					      { "version", no_argument, NULL, 'V' },
					      { NULL, 0, NULL, 0 } };
	const char *check = NULL;
	struct replay_opts ro = { .max_gap_s = REPLAY_MAX_GAP_S_DEF };
	char *end;
	int o;
	d.overrun_ll = d.tx_ll = d.drop_ll = d.imp_ll = (struct log_limit)LOG_LIMIT_INIT;
	while ((o = getopt_long(argc, argv, "c:i:hV", opts, NULL)) != -1) {
		switch (o) {
		case 'c':
			d.cfg_path = optarg;
			break;
		case 'i':
			d.iface_override = optarg;
			break;
		case 'C':
			check = optarg;
			break;
		case 'R':
			ro.in = optarg;
			break;
		case 'O':
			ro.out = optarg;
			break;
		case 'T':
			ro.ticks = optarg;
			break;
		case 'G':
			errno = 0;
			ro.max_gap_s = strtod(optarg, &end);
			if (errno || end == optarg || *end || !(ro.max_gap_s >= 0.001) ||
			    !(ro.max_gap_s <= 86400)) {
				fprintf(stderr,
					"vibrod: --max-gap %s: need seconds, 0.001..86400; try "
					"'vibrod --help'\n",
					optarg);
				return 2;
			}
			break;
		case 'D':
			d.record_dir = optarg;
			break;
		case 'h':
			usage(stdout);
			return 0;
		case 'V':
			printf("vibrod %s\n", VIBRO_VERSION);
			return 0;
		default:
			fprintf(stderr, "vibrod: bad usage; try 'vibrod --help'\n");
			return 2;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "vibrod: unexpected argument '%s'; try 'vibrod --help'\n",
			argv[optind]);
		return 2;
	}
	if (check) {
		int rc = load_config(check, NULL, &d.cfg);
		if (rc == 0)
			printf("%s: ok\n", check);
		return rc;
	}
	if ((ro.out || ro.ticks || ro.max_gap_s != REPLAY_MAX_GAP_S_DEF) && !ro.in) {
		fprintf(stderr, "vibrod: --out, --max-gap and --ticks go with --replay; try "
				"'vibrod --help'\n");
		return 2;
	}
	int rc = load_config(d.cfg_path, d.iface_override, &d.cfg);
	if (rc == 0 && ro.in)
		return replay_run(&d.cfg, &ro);
	return rc ? rc : start(&d);
}
