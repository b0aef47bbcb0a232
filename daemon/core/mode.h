/* mode.h — the mode machine of vibrod (issue 6): IDLE (P0), AIR_CUSHION (P1),
 * AUTOVIBRATION with a law (P2), PULSATING, AIR_CUSHION_HIGH (P3) of the
 * paper's Figure 15, RAMPING between any two, FAULT and STOPPING.
 *
 * Pure and table-driven: mode_table[] lists every transition as
 *   from-states x event -> guard -> to-state, action
 * and mode_event() only looks rows up; nothing else changes the state.  The
 * same table writes the transition table of docs/modes.md
 * (gen_mode_table, gen/mode_doc.c), and tests/unit/test_mode.c checks that the file
 * matches it.
 *
 * What the machine does NOT do: decide that something is a fault.  Its
 * monitors (mode_tick, mode_on_measures) REPORT fault bits in struct
 * mode_result; the caller (core.c, enter_fault) then sends MODE_EV_FAULT,
 * the only way into FAULT, so node, bus, tracking, over-pressure, observer
 * and confirmation faults all take one path.
 *
 * Set points: on a mode command the machine ramps both set points at
 * ramp_pa_s toward the target's supplies (the configured [modes] values or
 * the command's overrides), then waits for the observer's measures to show
 * the target regime (confirm_n consecutive matching measures) within
 * confirm_timeout_s; if not, it retries once (re-applies the set points and
 * waits again), then reports PROTO_FAULT_CONFIRM_TIMEOUT.  A confirmed mode
 * stays watched: valid measures that show another regime for lost_s (LOST)
 * put it back into confirmation as a retry (configured supplies re-applied,
 * hold offset dropped), so a regime that does not come back within
 * confirm_timeout_s ends in CONFIRM_TIMEOUT as well.  Without measures
 * (observer not running) every transition except to IDLE therefore ends in
 * FAULT after 2 x confirm_timeout_s: that is deliberate, the daemon never
 * claims a regime it has not seen.  IDLE is also confirmed by both
 * regulators reporting at most vent_tol_pa, so the safe state is reachable
 * without the observer.
 */
#ifndef VIBRO_MODE_H
#define VIBRO_MODE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "protocol/proto.h"

#define MODE_WHY_LEN 256

/* Internal states.  The first eight are enum proto_mode's;
 * CONFIRMING is reported as PROTO_MODE_RAMPING with state CONFIRMING or
 * RETRYING. */
enum mode_state {
	MODE_S_IDLE = PROTO_MODE_IDLE,
	MODE_S_AIR_CUSHION = PROTO_MODE_AIR_CUSHION,
	MODE_S_AUTOVIBRATION = PROTO_MODE_AUTOVIBRATION,
	MODE_S_PULSATING = PROTO_MODE_PULSATING,
	MODE_S_AIR_CUSHION_HIGH = PROTO_MODE_AIR_CUSHION_HIGH,
	MODE_S_RAMPING = PROTO_MODE_RAMPING, /* set points moving toward the target */
	MODE_S_FAULT = PROTO_MODE_FAULT,
	MODE_S_STOPPING = PROTO_MODE_STOPPING,
	MODE_S_CONFIRMING, /* set points at the target, waiting for the measures */
	MODE_S_COUNT,
};

enum mode_event {
	MODE_EV_SET = 0,   /* mode command (from CAN, vibroctl or the program) */
	MODE_EV_RESET,	   /* reset command */
	MODE_EV_RAMP_DONE, /* both set points reached the target (mode_tick) */
	MODE_EV_CONFIRMED, /* measures show the target regime (mode_on_measures/tick) */
	MODE_EV_TIMEOUT,   /* confirm_timeout_s passed without confirmation (mode_tick) */
	MODE_EV_FAULT,	   /* any fault: the caller raised it */
	MODE_EV_STOP,	   /* safe stop (SIGTERM) */
	MODE_EV_LOST,	   /* a held mode's regime gone for lost_s (mode_on_measures) */
	MODE_EV_COUNT,
};

/* Supplies per regime: [modes] NAME_p1_pa / NAME_p2_pa. */
enum mode_supply {
	MODE_SUP_AIR_CUSHION = 0,
	MODE_SUP_HARMONIC,
	MODE_SUP_NON_HARMONIC,
	MODE_SUP_PULSATING,
	MODE_SUP_AIR_CUSHION_HIGH,
	MODE_SUP_COUNT,
};

/* What the observer measured, handed in by the core (core_on_measures). */
struct mode_measures {
	bool valid;		/* the observer is converged and its window is full */
	bool observer_fault;	/* diverged or starved: PROTO_FAULT_OBSERVER */
	uint8_t regime;		/* enum proto_regime of the working body (overall) */
	uint8_t regime_el[2];	/* per element; UNKNOWN when not classified */
	double f_hz[2], a_m[2]; /* fundamental and amplitude (half p-p) per element */
	bool pk_valid;		/* pk_pa[] hold estimates */
	double pk_pa[2];	/* estimated chamber pressures P_k1, P_k2, gauge */
	char why[MODE_WHY_LEN]; /* observer_fault: what went wrong (may be empty) */
};

struct mode_cfg {
	double supply_pa[MODE_SUP_COUNT][2]; /* [modes] supplies, gauge */
	uint8_t default_law;		     /* PROTO_LAW_HARMONIC or NON_HARMONIC */
	bool law_ok[3];			     /* per enum proto_law: reachable on this rig */
	char law_why[3][MODE_WHY_LEN];	     /* ... and why not */
	double ramp_pa_s;		     /* set point ramp rate */
	double confirm_timeout_s;	     /* per attempt */
	unsigned confirm_n;		     /* consecutive matching measures that confirm */
	double sp_max_pa[2];		     /* per regulator; above: PRESSURE_LIMIT */
	double vent_tol_pa;		     /* actual at most this: vented */
	double overpressure_pa[2];	     /* estimated P_k above: OVERPRESSURE */
	double track_tol_pa, track_time_s;   /* regulator not following: TRACK_REG */
	double band_frac;		     /* hold band: supply * (1 +- band_frac) */
	double lost_s; /* a held regime the measures contradict this long: LOST */
};

/* A command as the table sees it. */
struct mode_cmd {
	uint8_t mode; /* enum proto_mode, must be <= PROTO_MODE_LAST_COMMANDABLE */
	uint8_t law;  /* enum proto_law; DEFAULT = default_law for autovibration */
	bool p_valid[2];
	double p_pa[2]; /* overrides, gauge */
};

/* What the regulators report, for the tracking monitor and IDLE's vent check. */
struct mode_regs {
	bool fresh[2]; /* a value arrived since the last set point change */
	double actual_pa[2];
};

/* What one call decided. */
struct mode_result {
	int row;		/* table row taken, -1: none (event ignored) */
	uint8_t reply;		/* enum proto_reply for commands */
	bool changed;		/* the reported mode, target, law or state changed */
	bool sp_changed;	/* set points moved: send them now */
	uint32_t fault;		/* fault bits the caller must raise (MODE_EV_FAULT) */
	char why[MODE_WHY_LEN]; /* reason of a reject or fault, or a notice */
};

struct mode {
	struct mode_cfg cfg;
	uint8_t st;		    /* enum mode_state */
	uint8_t from;		    /* proto_mode left by the last transition */
	uint8_t target;		    /* proto_mode being reached or held */
	uint8_t law;		    /* law of the target (never DEFAULT for autovibration) */
	uint8_t pstate;		    /* enum proto_state */
	double goal_pa[2];	    /* supplies of the target */
	double sp_pa[2];	    /* set points commanded now */
	double offset_pa;	    /* hold loop offset added to goal in AUTOVIBRATION */
	double t;		    /* time of the last call */
	double t_ramp;		    /* time the set points were last ramped to */
	double t_confirm;	    /* start of the current confirmation attempt */
	unsigned attempt;	    /* 1 = first, 2 = retry */
	unsigned match_n;	    /* consecutive measures showing the target */
	bool track_out[2];	    /* regulator outside track_tol_pa ... */
	double track_t0[2];	    /* ... since */
	unsigned seen_n;	    /* measures received so far */
	bool seen_valid;	    /* ... the last one was valid */
	uint8_t seen_rg;	    /* ... and showed this regime */
	bool lost;		    /* a held mode's regime is contradicted ... */
	double lost_t0;		    /* ... since */
	bool relost;		    /* confirming again after a loss (row LOST) */
	const struct mode_cmd *cmd; /* the command during mode_event(SET) only */
	bool reset_ok;		    /* for RESET: the caller says the nodes are back */
};

/* One row of the transition table. */
struct mode_row {
	uint16_t from;			     /* bit mask of enum mode_state */
	uint8_t event;			     /* enum mode_event */
	bool (*guard)(const struct mode *m); /* NULL: always */
	const char *guard_name;
	int8_t to; /* enum mode_state, or MODE_TO_SAME / MODE_TO_TARGET */
	void (*action)(struct mode *m, struct mode_result *r); /* NULL: none */
	const char *action_name;
	const char *doc;
};
#define MODE_TO_SAME   (-1)
#define MODE_TO_TARGET (-2)

extern const struct mode_row mode_table[];
extern const unsigned mode_table_len;

/* 0, or -EINVAL for an inconsistent configuration. */
int mode_init(struct mode *m, const struct mode_cfg *cfg, double t);
/* A new configuration for a machine at rest (the caller checks): 0, or
 * -EINVAL (nothing changed) for one mode_init would refuse. */
int mode_reconfigure(struct mode *m, const struct mode_cfg *cfg);
/* Look the event up in the table and take the first row whose guard holds.
 * cmd: for MODE_EV_SET (else NULL); reset_ok: for MODE_EV_RESET.  Returns
 * the row index, or -1 when no row matches (the event is ignored, state
 * kept; commands get a reply in r anyway). */
int mode_event(struct mode *m, enum mode_event ev, const struct mode_cmd *cmd, bool reset_ok,
	       double t, struct mode_result *r);
/* Time passes: ramps the set points, raises RAMP_DONE/TIMEOUT (and
 * CONFIRMED for IDLE from the regulators), and runs the tracking monitor.
 * regs may be NULL (no regulator values). */
void mode_tick(struct mode *m, const struct mode_regs *regs, double t, struct mode_result *r);
/* New measures: confirmation, over-pressure and observer monitors. */
void mode_on_measures(struct mode *m, const struct mode_measures *ms, double t,
		      struct mode_result *r);
/* The hold loop's offset (AUTOVIBRATION, held): set points = goal + offset,
 * clamped to the band.  Returns 0, or -EINVAL when not holding. */
int mode_set_offset(struct mode *m, double offset_pa, struct mode_result *r);
/* The offset band allowed by the regime's band for both regulators. */
int mode_offset_band(const struct mode *m, double *lo, double *hi);

uint8_t mode_reported(const struct mode *m); /* enum proto_mode for STATUS_MODE */
uint16_t mode_control_word(const struct mode *m);
double mode_setpoint(const struct mode *m, int k); /* regulator k (0, 1), gauge Pa */
/* What the bus is told of the machine, read at once: the frames of one
 * core call are built from one view. */
struct mode_view {
	uint8_t mode, target, law, pstate; /* enum proto_mode, proto_mode, proto_law, proto_state */
	double sp_pa[2];		   /* set points commanded now, gauge */
	uint16_t control;		   /* PROTO_CW_* of the set point frames */
};
struct mode_view mode_view(const struct mode *m);
bool mode_holding(const struct mode *m);
/* State predicates, so callers never list states themselves. */
bool mode_resting(const struct mode *m); /* IDLE, FAULT or STOPPING */
bool mode_in_fault(const struct mode *m);
bool mode_stopping(const struct mode *m);
bool mode_ramping(const struct mode *m); /* in AUTOVIBRATION, confirmed */
/* The regime that confirms a mode/law (UNKNOWN for modes that have none). */
uint8_t mode_regime_of(uint8_t mode, uint8_t law);
const char *mode_state_name(uint8_t st);
const char *mode_event_name(uint8_t ev);

#endif
