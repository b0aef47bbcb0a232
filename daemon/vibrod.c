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
#include "daemon/core/core.h"
#include "daemon/log.h"
#include "daemon/notify.h"
#include "daemon/record.h"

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

static double clock_s(clockid_t id)
{
	struct timespec ts;
	clock_gettime(id, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static double now(void)
{
	return clock_s(CLOCK_MONOTONIC);
}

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
		log_msg(LOG_L_ERR, "%s", err);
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
		log_msg(LOG_L_WARNING,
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
	log_msg(LOG_L_ERR,
		"CAN interface %s: %s; safe state kept, reopening once it is up again "
		"(check 'ip link show %s')",
		d->cfg.can.interface, strerror(-err), d->cfg.can.interface);
	close_bus(d);
	core_on_bus(&d->core, CORE_BUS_DOWN, now(), &out);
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
	log_msg(LOG_L_NOTICE, "CAN interface %s is up again: reopened", d->cfg.can.interface);
	core_on_bus(&d->core, CORE_BUS_UP, now(), &out);
	apply(d, &out);
}

/* t: the frame's time on the core's clock (the replay's is the log's). */
static void on_error_frame(struct daemon *d, const struct canfd_frame *f, double t,
			   struct core_out *out)
{
	if (f->can_id & CAN_ERR_BUSOFF) {
		core_on_bus(&d->core, CORE_BUS_OFF, t, out);
		/* [can] restart_ms > 0: restart (the kernel may already do it with
		 * its own restart-ms; asking again is harmless).  0: stay off the
		 * bus, in FAULT, until someone looks at the wiring. */
		if (d->cfg.can.restart_ms > 0 && d->has_ctrl) {
			int rc = canif_restart(d->cfg.can.interface);
			log_msg(rc ? LOG_L_ERR : LOG_L_NOTICE, "CAN %s bus-off: restart %s%s",
				d->cfg.can.interface, rc ? "failed: " : "requested",
				rc ? strerror(-rc) : "");
		}
	}
	if (f->can_id & CAN_ERR_RESTARTED)
		core_on_bus(&d->core, CORE_BUS_RESTARTED, t, out);
	if ((f->can_id & CAN_ERR_CRTL) &&
	    (f->data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)))
		core_on_bus(&d->core, CORE_BUS_PASSIVE, t, out);
	if ((f->can_id & CAN_ERR_CRTL) &&
	    (f->data[1] & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)))
		core_on_bus(&d->core, CORE_BUS_RX_OVERFLOW, t, out);
}

/* The frame's kernel receive time on the core's monotonic clock: the
 * kernel stamps CLOCK_REALTIME, so shift by the offset measured at start and
 * every second (a clock step moves it; never let a stamp lie in the future). */
static double rx_time(const struct daemon *d, const struct cansock_rx *rx)
{
	double t_now = now();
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
		log_limited(&d->imp_ll, now(), 1.0, LOG_L_ERR,
			    "CAN %s: another node sends on 0x%03X (%s), which only this vibrod "
			    "should send (%lu such frames so far): stop the second vibrod or fix "
			    "that node's ID",
			    d->cfg.can.interface, id, proto_frames[i].name, d->impostors);
		return true;
	}
	return false;
}

/* Reads up to max frames, fewer when the socket is empty or, with
 * budget_s > 0, once that much time has gone by.  True when it stopped
 * with frames possibly left in the queue. */
static bool read_frames(struct daemon *d, int max, double budget_s)
{
	struct cansock_rx rx;
	double end = budget_s > 0 ? now() + budget_s : 0;
	for (int i = 0; i < max && d->sock_open; i++) {
		if (end > 0 && (i & 31) == 31 && now() > end)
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
			log_limited(&d->drop_ll, t, 1.0, LOG_L_WARNING,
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

/* Bounded per event, so one busy bus cannot starve the tick. */
static void on_can(struct daemon *d, uint32_t events)
{
	if (events & EPOLLERR) {
		int err = 0;
		socklen_t len = sizeof(err);
		getsockopt(d->sock.fd, SOL_SOCKET, SO_ERROR, &err, &len);
		bus_lost(d, err ? -err : -EIO);
		return;
	}
	read_frames(d, 256, 0);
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
		log_limited(&d->tx_ll, now(), 1.0, LOG_L_WARNING,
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
		log_msg((enum log_level)out->log[i].level, "%s", out->log[i].text);
	if (out->dropped_frames)
		log_msg(LOG_L_ERR,
			"internal: %u frames did not fit one core output (please report)",
			out->dropped_frames);
	if (out->dropped_logs)
		log_msg(LOG_L_ERR,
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
	double t = now(), period = 1.0 / d->cfg.control.tick_hz;
	double due = d->tick_due + (double)(exp - 1) * period;
	d->tick_due = due + period;
	if (exp > 1) {
		/* Missed periods are skipped, not replayed in a burst: the core
		 * works from the time it is given, not from a tick count. */
		d->overruns += exp - 1;
		log_limited(&d->overrun_ll, t, 1.0, LOG_L_WARNING,
			    "control loop overrun: %lu tick periods skipped so far", d->overruns);
	}
	/* Frames the kernel already stamped go to the core before the tick
	 * judges the nodes' timeouts: after a stall of this process (a loaded
	 * host), a heartbeat waiting in the queue proves its node alive.  The
	 * time budget (20 ticks) keeps a daemon that is behind from holding
	 * back its own heartbeat, which the regulators time out after 1 s. */
	core_rx_behind(&d->core, d->sock_open && read_frames(d, 8192, 0.02));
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
		log_msg(LOG_L_ERR, "reload: keeping the running configuration");
	} else if (strcmp(fresh.can.interface, d->cfg.can.interface) != 0 ||
		   memcmp(&fresh.core.proto, &d->cfg.core.proto, sizeof(fresh.core.proto)) != 0) {
		log_msg(LOG_L_WARNING, "reload: [can] and [nodes] changes need a restart; "
				       "keeping the running configuration");
	} else {
		int rc = core_reconfigure(&d->core, &fresh.core);
		if (rc == -EBUSY) {
			log_msg(LOG_L_WARNING,
				"reload: the rig is in mode %s or running its program; keeping "
				"the running configuration (reload again in IDLE)",
				core_mode_name(d->core.mode));
		} else if (rc != 0) {
			log_msg(LOG_L_ERR, "reload: [modes]/[program] refused by the mode machine; "
					   "keeping the running configuration");
		} else {
			d->cfg = fresh;
			log_msg(LOG_L_INFO, "reload: configuration reloaded");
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
	log_msg(LOG_L_INFO, "signal %s: safe stop", strsignal((int)si.ssi_signo));
	notify_stopping(&d->nt);
	core_request_stop(&d->core, now(), &out);
	apply(d, &out);
}

static void on_house(struct daemon *d)
{
	uint64_t exp;
	char line[320];
	if (read(d->house_fd, &exp, sizeof(exp)) != (ssize_t)sizeof(exp))
		return;
	d->rt_offset = clock_s(CLOCK_REALTIME) - now();
	try_reopen(d);
	struct record_shell sh = { d->overruns, d->rx_drops, d->tx_errors };
	record_second(d->rec, &d->core, &sh);
	status_line(d, line, sizeof(line));
	notify_status(&d->nt, line);
	if (d->sock_open && d->has_ctrl && canif_state(d->cfg.can.interface) == CANIF_BUS_OFF) {
		struct core_out out = { 0 };
		core_on_bus(&d->core, CORE_BUS_OFF, now(), &out);
		apply(d, &out);
	}
}

/* ---- start-up ------------------------------------------------------------------- */

static void setup_realtime(const struct vibro_config *c)
{
	if (c->realtime.mlock && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
		log_msg(LOG_L_WARNING,
			"[realtime] mlock: mlockall failed (%s); running without locked memory "
			"(needs CAP_IPC_LOCK or LimitMEMLOCK=infinity: the realtime.conf drop-in)",
			strerror(errno));
	if (c->realtime.priority > 0) {
		struct sched_param sp = { .sched_priority = c->realtime.priority };
		if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
			log_msg(LOG_L_WARNING,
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
	log_msg(LOG_L_WARNING,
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
		log_msg(LOG_L_WARNING,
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
	d->tick_due = now() + 1.0 / d->cfg.control.tick_hz;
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
	for (unsigned k = 0; k < 10; k++)
		bad += c->rx_bad[k];
	log_msg(
	    LOG_L_INFO,
	    "counters: %lu frames accepted, %lu refused (length %lu, range %lu, reserved "
	    "bits %lu, format %lu, node %lu), %lu not for us, %u commands rejected (mod 256), %lu "
	    "dropped by the kernel, %lu on our own IDs from another node, %lu send errors, %lu "
	    "tick periods skipped",
	    c->rx_frames, bad, c->rx_bad[-PROTO_E_LEN], c->rx_bad[-PROTO_E_RANGE],
	    c->rx_bad[-PROTO_E_RESERVED], c->rx_bad[-PROTO_E_FORMAT], c->rx_bad[-PROTO_E_NODE],
	    c->rx_foreign, c->reject_count, d->rx_drops, d->impostors, d->tx_errors, d->overruns);
}

static int run(struct daemon *d)
{
	struct epoll_event evs[8];
	while (!d->stopping) {
		int n = epoll_wait(d->ep, evs, 8, -1);
		if (n < 0 && errno != EINTR) {
			log_msg(LOG_L_ERR, "epoll_wait: %s", strerror(errno));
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
	log_msg(LOG_L_INFO,
		"stopped (%lu received frames dropped by the kernel, %lu tick periods skipped)",
		d->rx_drops, d->overruns);
	return 0;
}

static int start(struct daemon *d)
{
	if (core_init(&d->core, &d->cfg.core, now()) != 0) {
		log_msg(LOG_L_ERR,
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
		log_msg(LOG_L_ERR, "event loop setup failed: %s", strerror(-rc));
		return 1;
	}
	/* After setup_loop: the writer thread inherits the blocked signals. */
	rc = record_start(&d->rec, &d->cfg, d->record_dir);
	if (rc != 0)
		return rc == -ENOMEM ? 1 : EX_CONFIG;
	rc = open_bus(d);
	if (rc != 0) {
		char why[256];
		log_msg(LOG_L_ERR, "%s (set [can] interface or -i)",
			canbus_strerror(rc, d->cfg.can.interface, why, sizeof(why)));
		record_close(d->rec);
		return 1;
	}
	d->has_ctrl = canif_has_controller(d->cfg.can.interface);
	d->rt_offset = clock_s(CLOCK_REALTIME) - now();
	notify_init(&d->nt, now());
	log_msg(LOG_L_INFO, "vibrod %s on %s: waiting for nodes 0x%02X, 0x%02X, 0x%02X",
		VIBRO_VERSION, d->cfg.can.interface, d->cfg.core.proto.node[PROTO_NODE_REG1],
		d->cfg.core.proto.node[PROTO_NODE_REG2], d->cfg.core.proto.node[PROTO_NODE_ADC]);
	rc = run(d);
	record_close(d->rec); /* everything recorded is written and synced */
	return rc;
}

/* ---- --replay: the same core fed from a candump log ------------------------------ */

/* Timestamps are integer nanoseconds: a double of epoch seconds cannot
 * tell 1 ms apart at large magnitudes, so ticks stopped advancing (issue
 * 12, 6).  The core runs on the log's own time from its first frame, shifted
 * back over gaps longer than --max-gap. */
#define REPLAY_NS	     1000000000LL
#define REPLAY_MAX_SEC	     10000000000LL /* year 2286: beyond is no kernel timestamp */
#define REPLAY_MAX_GAP_S_DEF 5.0
#define REPLAY_REORDER_NS    100000000LL /* a step back up to 0.1 s is handling order */

/* What the core put on the bus, kept per status frame for the CSV row. */
struct replay {
	FILE *in, *out;
	const char *path;
	struct proto_status_mode sm;
	struct proto_status_pressure sp;
	struct proto_status_motion mo;
	int64_t t0_ns, last_ns, shift_ns, next_tick_ns, period_ns, max_gap_ns;
	unsigned long lines, frames, bad, rows, sent, gaps, reordered;
	struct log_limit bad_ll;
};

/* The regime the observer classified (not on the bus: the status frames
 * carry the mode, not the measured law), "unknown" while its measures are
 * not valid. */
static const char *replay_regime(const struct mode_measures *ms, int el)
{
	if (!ms->valid)
		return mode_regime_name(MODE_RG_UNKNOWN);
	return mode_regime_name(el < 0 ? ms->regime : ms->regime_el[el]);
}

static double replay_s(int64_t ns)
{
	return (double)(ns / REPLAY_NS) + (double)(ns % REPLAY_NS) * 1e-9;
}

static void replay_row(const struct core *c, struct replay *r, int64_t t_ns)
{
	if (!r->out)
		return;
	/* Absolute pressures, as in vibro-plant's --trace, so the two files
	 * compare column by column. */
	fprintf(r->out, "%.6f,%s,%u,%u,0x%08X,%.1f,%.1f,%.1f,%.1f,%.3f,%.3f,%.6g,%.6g,%s,%s,%s\n",
		replay_s(t_ns), core_mode_name(r->sm.mode), r->sm.law, r->sm.state, r->sm.faults,
		r->sp.pk1_pa + 1e5, r->sp.pk2_pa + 1e5, r->sp.p1_set_pa, r->sp.p2_set_pa,
		r->mo.f1_hz, r->mo.f2_hz, r->mo.a1_m, r->mo.a2_m, replay_regime(&c->meas, -1),
		replay_regime(&c->meas, 0), replay_regime(&c->meas, 1));
	r->rows++;
}

static void replay_apply(struct daemon *d, struct replay *r, struct core_out *out, int64_t t_ns)
{
	bool burst = false;
	for (unsigned i = 0; i < out->n_frames; i++) {
		struct proto_event ev;
		r->sent++;
		if (proto_decode(&d->cfg.core.proto, &out->frame[i], out->fd[i], &ev) < 0)
			continue;
		if (ev.kind == PROTO_K_STATUS_MODE) {
			r->sm = ev.u.status_mode;
			burst = true;
		} else if (ev.kind == PROTO_K_STATUS_PRESSURE) {
			r->sp = ev.u.status_pressure;
		} else if (ev.kind == PROTO_K_STATUS_MOTION) {
			r->mo = ev.u.status_motion;
		} else if (ev.kind == PROTO_K_STATUS_TRACK && burst) {
			replay_row(&d->core, r, t_ns); /* the last frame of a status burst */
		}
	}
	double t = replay_s(t_ns);
	for (unsigned i = 0; i < out->n_logs; i++)
		log_msg((enum log_level)out->log[i].level, "replay t=%.4f s: %s", t,
			out->log[i].text);
	if (out->dropped_frames || out->dropped_logs)
		log_msg(
		    LOG_L_ERR,
		    "replay t=%.4f s: internal: %u frames and %u log lines did not fit one core "
		    "output (please report)",
		    t, out->dropped_frames, out->dropped_logs);
}

/* Ticks up to time t (ns since the log's start), exactly as the live loop
 * would have had them. */
static void replay_ticks(struct daemon *d, struct replay *r, int64_t t_ns)
{
	while (r->next_tick_ns <= t_ns) {
		struct core_out out = { 0 };
		core_on_tick(&d->core, replay_s(r->next_tick_ns), &out);
		replay_apply(d, r, &out, r->next_tick_ns);
		r->next_tick_ns += r->period_ns;
	}
}

/* The line's time in ns since the log's start, on the replay's time base;
 * <0 with the reason logged (file:line) when it cannot be replayed. */
static int replay_time(struct replay *r, const struct proto_candump *rec, int64_t *t_ns)
{
	if (rec->sec < 0 || rec->sec > REPLAY_MAX_SEC || rec->usec < 0 || rec->usec > 999999) {
		log_msg(
		    LOG_L_ERR,
		    "%s:%lu: timestamp (%lld.%06d) is no kernel time (0..%lld s); fix or remove "
		    "the line",
		    r->path, r->lines, (long long)rec->sec, (int)rec->usec,
		    (long long)REPLAY_MAX_SEC);
		return -EINVAL;
	}
	int64_t abs_ns = rec->sec * REPLAY_NS + rec->usec * 1000LL;
	if (r->frames == 0) {
		r->t0_ns = r->last_ns = abs_ns;
		r->shift_ns = 0;
	}
	if (abs_ns < r->last_ns && r->last_ns - abs_ns <= REPLAY_REORDER_NS) {
		/* vibrod's own recorder writes frames in the order it handled
		 * them: one it received (kernel stamp) may follow one it sent
		 * a moment later.  That order is what the core saw: replay the
		 * frame then, at the previous frame's time. */
		abs_ns = r->last_ns;
		r->reordered++;
	}
	if (abs_ns < r->last_ns) {
		log_msg(LOG_L_ERR,
			"%s:%lu: timestamp %lld.%06d is %.6f s before the previous frame's; a "
			"replay needs the log in time order (one candump -l recording)",
			r->path, r->lines, (long long)rec->sec, (int)rec->usec,
			replay_s(r->last_ns - abs_ns));
		return -EINVAL;
	}
	int64_t gap = abs_ns - r->last_ns;
	if (gap > r->max_gap_ns) {
		/* A recording paused or stitched together: the daemon would not
		 * have seen that silence.  Restart the time base so the frame
		 * lands one tick after the previous one. */
		int64_t before = r->last_ns - r->t0_ns - r->shift_ns;
		r->shift_ns += gap - r->period_ns;
		r->gaps++;
		log_msg(
		    LOG_L_WARNING,
		    "%s:%lu: %.3f s without frames after t=%.3f s (more than --max-gap %.3f s): "
		    "the time base restarts here, the gap counts as one tick",
		    r->path, r->lines, replay_s(gap), replay_s(before), replay_s(r->max_gap_ns));
	}
	r->last_ns = abs_ns;
	*t_ns = abs_ns - r->t0_ns - r->shift_ns;
	return 0;
}

static int replay_line(struct daemon *d, struct replay *r, const char *line)
{
	struct proto_candump rec;
	const char *why = NULL;
	int rc = proto_candump_parse(line, &rec, &why);
	if (rc == PROTO_SKIP)
		return 0;
	if (rc < 0 || !rec.has_time) {
		r->bad++;
		log_limited(&r->bad_ll, (double)r->lines, 1e9, LOG_L_WARNING,
			    "%s:%lu: not a timestamped candump line (%s); skipped", r->path,
			    r->lines, why ? why : "no timestamp");
		return 0;
	}
	int64_t t_ns;
	if (replay_time(r, &rec, &t_ns) != 0)
		return 1;
	if (r->frames++ == 0) {
		r->next_tick_ns = 0;
		if (core_init(&d->core, &d->cfg.core, 0.0) != 0) {
			log_msg(LOG_L_ERR,
				"--replay: the [nodes] configuration cannot be supervised");
			return EX_CONFIG;
		}
	}
	replay_ticks(d, r, t_ns);
	struct core_out out = { 0 };
	if (rec.frame.can_id & CAN_ERR_FLAG)
		on_error_frame(d, &rec.frame, replay_s(t_ns), &out);
	else
		core_on_frame(&d->core, &rec.frame, rec.fd, replay_s(t_ns), &out);
	replay_apply(d, r, &out, t_ns);
	return 0;
}

static int replay(struct daemon *d, const char *in_path, const char *out_path, double max_gap_s)
{
	static struct replay r;
	char line[512];
	double w0 = now();
	r.path = in_path;
	r.bad_ll = (struct log_limit)LOG_LIMIT_INIT;
	r.period_ns = (int64_t)llround(1e9 / d->cfg.control.tick_hz);
	r.max_gap_ns = (int64_t)llround(max_gap_s * 1e9);
	if (r.period_ns < 1)
		r.period_ns = 1;
	/* One status row per tick: the estimates at full rate for scoring. */
	d->cfg.core.status_period_s = 1.0 / d->cfg.control.tick_hz;
	r.in = strcmp(in_path, "-") ? fopen(in_path, "re") : stdin;
	if (!r.in) {
		log_msg(LOG_L_ERR, "--replay %s: %s", in_path, strerror(errno));
		return 1;
	}
	if (out_path && !(r.out = fopen(out_path, "we"))) {
		log_msg(LOG_L_ERR, "--out %s: %s", out_path, strerror(errno));
		return 1;
	}
	if (r.out)
		fprintf(r.out, "t_s,mode,law,state,faults,pk1_pa,pk2_pa,p1_set_pa,p2_set_pa,"
			       "f1_hz,f2_hz,a1_m,a2_m,regime,regime1,regime2\n");
	int rc = 0;
	while (rc == 0 && fgets(line, sizeof(line), r.in)) {
		r.lines++;
		line[strcspn(line, "\r\n")] = '\0';
		rc = replay_line(d, &r, line);
	}
	if (r.in != stdin)
		fclose(r.in);
	if (r.out && fclose(r.out) != 0) {
		log_msg(LOG_L_ERR, "--out %s: %s", out_path, strerror(errno));
		return 1;
	}
	if (rc != 0)
		return rc;
	double span = r.frames ? replay_s(r.next_tick_ns) : 0;
	log_msg(LOG_L_INFO,
		"replay: %lu frames over %.3f s in %.3f s wall, %lu bad lines, %lu gaps, %lu "
		"in handling order (up to 0.1 s back), %lu rows%s%s",
		r.frames, span, now() - w0, r.bad, r.gaps, r.reordered, r.rows,
		out_path ? " to " : "", out_path ? out_path : "");
	return r.frames ? 0 : 1;
}

/* ---- command line --------------------------------------------------------------- */

static void usage(FILE *to)
{
	fprintf(to,
		"usage: vibrod [-c FILE] [-i IFACE]\n"
		"       vibrod --check-config FILE\n"
		"       vibrod --help | --version\n"
		"  -c, --config FILE     configuration (default %s if it exists,\n"
		"                        else built-in defaults; see vibrod.conf(5))\n"
		"  -i, --interface IFACE CAN interface, overrides [can] interface\n"
		"  --record-dir DIR      record frames and ticks into DIR (turns [record] on)\n"
		"  --check-config FILE   validate FILE, exit 0 or 78\n"
		"  --replay LOG [--out CSV] [--max-gap S]\n"
		"                        run the core over a candump -l log (- = stdin);\n"
		"                        a gap over S seconds (default %.0f) restarts the\n"
		"                        time base; out-of-order or absurd timestamps: exit 1\n",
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
					      { "record-dir", required_argument, NULL, 'D' },
					      { "help", no_argument, NULL, 'h' },
					      { "version", no_argument, NULL, 'V' },
					      { NULL, 0, NULL, 0 } };
	const char *check = NULL, *replay_in = NULL, *replay_out = NULL;
	double max_gap_s = REPLAY_MAX_GAP_S_DEF;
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
			replay_in = optarg;
			break;
		case 'O':
			replay_out = optarg;
			break;
		case 'G':
			errno = 0;
			max_gap_s = strtod(optarg, &end);
			if (errno || end == optarg || *end || !(max_gap_s >= 0.001) ||
			    !(max_gap_s <= 86400)) {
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
	if ((replay_out || max_gap_s != REPLAY_MAX_GAP_S_DEF) && !replay_in) {
		fprintf(stderr,
			"vibrod: --out and --max-gap go with --replay; try 'vibrod --help'\n");
		return 2;
	}
	int rc = load_config(d.cfg_path, d.iface_override, &d.cfg);
	if (rc == 0 && replay_in)
		return replay(&d, replay_in, replay_out, max_gap_s);
	return rc ? rc : start(&d);
}
