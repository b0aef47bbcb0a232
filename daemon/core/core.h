/* core.h — vibrod's control core: everything the daemon decides, nothing it
 * does.  No I/O, no clock, no allocation, fixed-size state.
 *
 * Data flows one way.  The shell (daemon/vibrod.c, or --replay) decodes
 * nothing itself: it hands the core raw frames with their receive time,
 * control ticks, and interface events; the core decodes them
 * (protocol/proto.h), runs node supervision (supervise.h) and the mode logic,
 * and fills a struct core_out with what the shell must do: frames to send,
 * log lines, and notifications for systemd.  The same core runs live, in
 * --replay, and in the unit tests.
 *
 * Times are seconds on one monotonic clock chosen by the shell.
 */
#ifndef VIBRO_CORE_H
#define VIBRO_CORE_H

#include <stdbool.h>
#include <stdint.h>
#include <syslog.h>

#include "daemon/core/mode.h"
#include "daemon/core/prog.h"
#include "daemon/core/estimate.h"
#include "daemon/core/supervise.h"
#include "daemon/core/target.h"
#include "protocol/proto.h"

/* The most frames one call can put out.  The core coalesces what a call
 * decides: set points and the status burst go out at most once per call
 * (however many faults, replies and mode changes it saw), one EMCY carries
 * every fault bit the call raised, and NMT start at most once per
 * supervised node.  So the worst case is fixed by the frame table, and
 * core.c asserts at compile time that it fits:
 *   2 set points + 3 NMT + 1 heartbeat + 4 status + 1 EMCY = 11. */
#define CORE_MAX_FRAMES 16
#define CORE_MAX_LOGS	8
#define CORE_LOG_LEN	320

struct core_out {
	struct canfd_frame frame[CORE_MAX_FRAMES];
	bool fd[CORE_MAX_FRAMES];
	unsigned n_frames;
	unsigned dropped_frames; /* more than CORE_MAX_FRAMES in one call: a bug */
	unsigned dropped_logs;	 /* log lines that did not fit: the shell says so */
	struct {
		int level; /* syslog's: LOG_ERR .. LOG_INFO (<syslog.h>, constants only) */
		char text[CORE_LOG_LEN];
	} log[CORE_MAX_LOGS];
	unsigned n_logs;
	bool ready;	     /* send READY=1 now (once per start and per reload) */
	bool status_changed; /* the STATUS= line changed */
	bool stopped;	     /* safe stop complete: the shell may exit */
};

/* What the interface said, from error frames or libsocketcan's state. */
enum core_bus_event {
	CORE_BUS_UP,
	CORE_BUS_DOWN,	    /* ENETDOWN / EPOLLERR: interface gone or down */
	CORE_BUS_OFF,	    /* controller bus-off */
	CORE_BUS_PASSIVE,   /* error passive (warning only) */
	CORE_BUS_RESTARTED, /* back to error active after a restart */
	CORE_BUS_RX_OVERFLOW,
};

/* The core's configuration, owned by its parts (struct mode_cfg, prog_cfg,
 * est_cfg, ...).  config/config_table.c's rows point straight into it and
 * hold the only defaults (config_defaults()); the daemon passes
 * &vibro_config.core as it is.  Units SI, pressures gauge Pa. */
struct core_cfg {
	struct proto_config proto;
	double consumer_timeout_s[3]; /* per REG1, REG2, ADC */
	bool required[3];
	double hb_period_s;	    /* the daemon's own heartbeat */
	double setpoint_period_s;   /* RPDO refresh: regulators see a live master */
	double status_period_s;	    /* status frames */
	double safe_stop_timeout_s; /* how long to wait for the regulators to vent */
	double vent_tol_pa;	    /* actual pressure counted as vented */
	double restart_hold_s;	    /* NMT start at most this often per node */
	/* The mode machine: supplies, laws, ramp, confirmation, safety limits.
	 * Its sp_max_pa[], vent_tol_pa, law_ok[] and law_why[] are derived by
	 * core_init from proto.sp_max[], vent_tol_pa and the model's rules for
	 * est.rig (one source each). */
	struct mode_cfg mode;
	struct prog_cfg prog;	/* [program] */
	struct target_cfg hold; /* [hold] */
	double reg_fresh_s;	/* a regulator value older than this is not used */
	/* Measures that stop for this long (once they came) outside IDLE:
	 * PROTO_FAULT_OBSERVER.  Before the first measure nothing is judged:
	 * the confirmation timeout covers a missing observer. */
	double meas_timeout_s;
	/* More than this fraction of the ADC samples lost (frame counter
	 * gaps, est.loss over EST_LOSS_TAU_S) outside IDLE:
	 * PROTO_FAULT_ADC_SEQ; the observer would run on its model alone. */
	double adc_loss_max;
	/* The observer (estimate.h): rig, ADC rate and channels. */
	struct est_cfg est;
	/* Refused commands answered with the full status burst and logged, per
	 * second (a bucket of this many, refilled at this rate); above it only
	 * STATUS_TRACK answers and the log counts what it did not print
	 * ([limits] reject_rate_hz).  A hostile or broken sender cannot make
	 * the daemon flood the bus or the journal. */
	double reject_rate_hz;
};

/* Starting the [program]: MODE_CMD cmd=PROGRAM (`vibroctl program`).  The
 * older convention, cmd=SET_MODE mode=IDLE with a law other than default
 * (idle has no law), does the same. */
#define CORE_CMD_PROGRAM PROTO_CMD_PROGRAM

enum core_phase {
	CORE_PH_STARTING, /* waiting for the required nodes */
	CORE_PH_RUNNING,
	CORE_PH_STOPPING, /* safe stop: set points 0, waiting for the vent */
	CORE_PH_STOPPED,
};

struct core_reg_view {
	bool seen;
	double actual_pa, setpoint_echo_pa;
	uint16_t status;
	double t;
};

struct core {
	struct core_cfg cfg;
	struct sup sup;
	enum core_phase phase;
	struct mode mm; /* the mode machine (mode.h) */
	struct prog prog;
	struct target tgt; /* the frequency or amplitude to hold (target.h) */
	struct est est;	   /* the observer and its measures */
	struct mode_measures meas;
	bool meas_seen;
	double t_meas;
	uint32_t faults; /* enum proto_fault bits, latched until reset */
	int cause;	 /* bit index of the fault that came first, -1: none */
	struct core_reg_view reg[2];
	double t, t_stop;
	double next_hb, next_sp, next_status;
	bool ready_sent, bus_up;
	/* The command counter (docs/protocol.md, "Sequence counter"): rx_seq
	 * is the last command that decoded and was not stale, accepted or
	 * refused; STATUS_MODE.last_seq carries it, and the next command must
	 * be ahead of it.  Frames that do not decode never move it. */
	uint8_t rx_seq;
	bool rx_seq_valid;
	uint8_t reply_seq, reply_result, reject_count;
	unsigned long rx_frames, rx_bad[PROTO_E_COUNT], rx_foreign; /* rx_bad[PROTO_E_INDEX(rc)] */
	/* What this call must still put on the bus (coalesced, see
	 * CORE_MAX_FRAMES); flushed in a fixed order, set points first. */
	bool due_sp, due_status, due_track, due_emcy, due_hb;
	uint8_t due_nmt; /* bit per supervised node */
	bool sp_sent;	 /* a set point went out since start: heartbeats may follow */
	/* Refusal rate limit (cfg.reject_rate_hz). */
	double rej_tokens, t_rej;
	unsigned long rej_quiet; /* refusals not logged since the last summary */
	/* The tick clock: a gap longer than the shortest heartbeat timeout
	 * means the daemon itself was not scheduled (SIGSTOP, a stalled VM):
	 * PROTO_FAULT_STALL, and node timeouts are judged afresh. */
	double t_tick;
	bool ticked;
	unsigned long stalls;
	/* After a stall the frames queued meanwhile (stamped before t_resume)
	 * are read first; node timeouts wait until a frame from after it
	 * arrives (the backlog is drained), at most until t_drain_max. */
	bool draining;
	double t_resume, t_drain_max;
	/* The shell is behind its receive queue (core_rx_behind): node
	 * timeouts are judged at t_rx, the newest frame read, not at the
	 * tick, since their heartbeats may be waiting in the queue. */
	bool rx_behind;
	double t_rx;
	/* The estimate of the chamber pressures at t_pk, the one status
	 * frames carry: computed for a status frame, and at every tick while
	 * a reader asked for it (core_estimate_every_tick), so that what is
	 * recorded is what was sent.  pk_have: t_pk is the core's t and no
	 * frame came since. */
	bool est_every_tick, pk_have, pk_ok, pk_stale;
	double pk[2], t_pk;
};

/* The mode machine's configuration as core_init derives it from cfg: its
 * [modes]/[limits] part with the set point maxima of proto, the vent
 * tolerance and the laws the model says the rig can show. */
void core_mode_cfg(const struct core_cfg *cfg, const struct proto_config *proto,
		   struct mode_cfg *mc);
/* 0, or -EINVAL when the configuration cannot be supervised. */
int core_init(struct core *c, const struct core_cfg *cfg, double t);
/* SIGHUP: a new [modes], [limits], [program] and hold configuration takes
 * effect while the rig rests (IDLE with no program running, or FAULT);
 * node IDs, heartbeat timeouts and scalings stay as they started.  0,
 * -EBUSY while a mode or the program runs (nothing changed), -EINVAL for a
 * configuration the mode machine refuses. */
int core_reconfigure(struct core *c, const struct core_cfg *cfg);
void core_on_frame(struct core *c, const struct canfd_frame *f, bool fd, double t,
		   struct core_out *out);
void core_on_tick(struct core *c, double t, struct core_out *out);
/* Before a tick: whether the shell left frames in its receive queue (it
 * read what its time budget allowed).  Until it catches up, a node's
 * silence is judged up to the newest frame read, so a heartbeat still
 * queued is not taken for a lost node; a node really gone is found as
 * soon as the frames after its timeout are read.  The observer sheds its
 * tick forecast meanwhile (est_shed). */
void core_rx_behind(struct core *c, bool behind);
void core_on_bus(struct core *c, enum core_bus_event ev, double t, struct core_out *out);
/* An error frame (CAN_ERR_FLAG) as the bus events it reports, live and in
 * --replay alike.  Returns true for a bus-off, which the live shell may
 * answer with a controller restart ([can] restart_ms). */
bool core_on_error_frame(struct core *c, const struct canfd_frame *f, double t,
			 struct core_out *out);
/* The observer's measures (about every analysis window, a few per second):
 * confirmation of transitions, over-pressure and observer faults, the hold
 * loop.  Without them every transition but the one to IDLE ends in FAULT
 * (CONFIRM_TIMEOUT, "no measures from the observer"): deliberate. */
void core_on_measures(struct core *c, const struct mode_measures *ms, double t,
		      struct core_out *out);
/* SIGTERM: command both regulators to 0 and wait for them to vent. */
void core_request_stop(struct core *c, double t, struct core_out *out);
/* One line for systemd's STATUS= (mode, frequency, amplitude, pressures, fault). */
void core_status_line(const struct core *c, char *buf, size_t len);
/* True while nothing is wrong: the shell only pets the watchdog then. */
bool core_healthy(const struct core *c);
/* The mode as the bus sees it (enum proto_mode) and the set point of
 * regulator k (0, 1) commanded now, gauge Pa: the mode machine's. */
uint8_t core_mode(const struct core *c);
double core_setpoint(const struct core *c, int k);

/* What the shell's recorder and metrics read of the core, as a copy: they
 * depend on this, not on the core's fields. */
struct core_tick_view {
	uint8_t mode, target, law; /* enum proto_mode, proto_mode, proto_law */
	uint8_t regime;		   /* the observer's, PROTO_RG_UNKNOWN without measures */
	uint8_t phase;		   /* enum core_phase */
	bool meas_valid;	   /* f_hz, a_m and regime come from measures */
	bool rx_behind;		   /* the shell left frames queued before this tick */
	uint32_t faults;	   /* enum proto_fault bits */
	double t;		   /* the core's time: its last tick or frame [s] */
	double sp_pa[2];	   /* set points commanded, gauge */
	double actual_pa[2];	   /* the regulators' reports, 0 before the first */
	double f_hz[2], a_m[2];	   /* per element, 0 without measures */
	double hold_pa;		   /* the hold loop's offset to both supplies */
	bool pk_valid;		   /* pk_pa holds an estimate */
	double pk_pa[2];	   /* the chamber pressures at pk_t, gauge: the latest status
				    * frame's, or this tick's (core_estimate_every_tick) */
	double pk_t;		   /* the instant pk_pa is for [s] */
	bool pk_stale;		   /* pk_pa was carried beyond the estimator's stale_s
				    * and held: no estimate of the chamber at pk_t */
	unsigned long rx_bad;	   /* frames refused, every reason */
	unsigned long rx_foreign;  /* frames not for us */
};
void core_tick_view(const struct core *c, struct core_tick_view *v);
/* Carry the estimate to every tick (it costs about a tick period of model
 * prediction, docs/observer.md 10), for a reader of core_tick_view's pk_pa
 * (the recorder); off, only status frames carry it. */
void core_estimate_every_tick(struct core *c, bool on);
/* The observer, read-only (its counters). */
const struct est *core_est(const struct core *c);

#endif
