/* proto.h — the vibrod CAN protocol: one table of frames, pure encode/decode.
 *
 * Every frame of the rig (CANopen NMT, SYNC, heartbeats, EMCY, the CiA 408-like
 * regulator PDOs, the CiA 401-like ADC PDOs and the daemon's own command and
 * status PDOs) is described once in protocol/proto_table.c.  Encoding,
 * decoding, the DBC file, docs/protocol.md and the text/JSON output of vibroctl
 * are all driven by that table, so they cannot disagree.
 *
 * Conventions: payloads are little-endian (CANopen), 11-bit identifiers,
 * pressures are GAUGE pressures in Pa (0 = vented to atmosphere; absolute =
 * gauge + 1e5 Pa), physical values in SI units.  No function here does I/O,
 * allocates, or keeps state; all configuration comes in a struct proto_config.
 *
 * Adding a frame: append it to enum proto_frame (before PROTO_F_COUNT; callers
 * rely on REG1_x + 1 == REG2_x), give it a message struct and kind, describe
 * its signals in proto_table.c, then regenerate protocol/vibro.dbc and
 * docs/protocol.md (vibroctl dbc / vibroctl doc --markdown); the unit tests
 * cover every table entry automatically.
 */
#ifndef VIBRO_PROTO_H
#define VIBRO_PROTO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <linux/can.h>

#include "protocol/status.h"

/* Result codes (protocol/status.h): 0 = ok, positive = ok with a remark,
 * negative = error class.  Each decoder failure maps to exactly one class
 * so callers can count them: PROTO_E_INDEX(rc) is 1..PROTO_E_COUNT - 1. */
enum proto_err {
	PROTO_OK = 0,
	PROTO_CLAMPED = 1, /* encoded, but a value was limited (set point/saturation) */
	PROTO_SKIP = 2,	   /* candump parser: blank or comment line */
	PROTO_E_BASE = VIBRO_E_PROTO_BASE,
	PROTO_E_ID = PROTO_E_BASE - 1,	  /* identifier is not one of ours */
	PROTO_E_NODE = PROTO_E_BASE - 2,  /* known function code, but a node we do not talk to */
	PROTO_E_LEN = PROTO_E_BASE - 3,	  /* payload length differs from the frame's definition */
	PROTO_E_RANGE = PROTO_E_BASE - 4, /* a signal value outside its valid range or value set */
	PROTO_E_RESERVED = PROTO_E_BASE - 5, /* a reserved bit is set */
	PROTO_E_FORMAT =
	    PROTO_E_BASE - 6, /* RTR, extended ID, error frame, or FD vs classic mismatch */
	PROTO_E_ARG = PROTO_E_BASE - 7, /* bad argument (NULL, unknown frame, buffer too small) */
	PROTO_E_CONFIG = PROTO_E_BASE - 8, /* inconsistent struct proto_config */
	PROTO_E_SYNTAX = PROTO_E_BASE - 9, /* candump line could not be parsed */
	PROTO_E_MAX = PROTO_E_SYNTAX,
};
#define PROTO_E_COUNT	  (PROTO_E_BASE - PROTO_E_MAX + 1)
#define PROTO_E_INDEX(rc) (PROTO_E_BASE - (rc)) /* 1 .. PROTO_E_COUNT - 1 for an error */
#define PROTO_E_IS(rc)	  ((rc) < PROTO_E_BASE && (rc) >= PROTO_E_MAX)

const char *proto_strerror(int err);

/* The nodes on the bus, by role. */
enum proto_node {
	PROTO_NODE_DAEMON = 0,
	PROTO_NODE_REG1,
	PROTO_NODE_REG2,
	PROTO_NODE_ADC,
	PROTO_NODE_COUNT,
	PROTO_NODE_NONE = PROTO_NODE_COUNT, /* frames not owned by a node (NMT, SYNC) */
};

/* Every frame instance in the table (a per-node frame appears once per node). */
enum proto_frame {
	PROTO_F_NMT = 0,
	PROTO_F_SYNC,
	PROTO_F_DAEMON_HB,
	PROTO_F_REG1_HB,
	PROTO_F_REG2_HB,
	PROTO_F_ADC_HB,
	PROTO_F_DAEMON_EMCY,
	PROTO_F_REG1_EMCY,
	PROTO_F_REG2_EMCY,
	PROTO_F_ADC_EMCY,
	PROTO_F_REG1_SETPOINT,
	PROTO_F_REG2_SETPOINT,
	PROTO_F_REG1_ACTUAL,
	PROTO_F_REG2_ACTUAL,
	PROTO_F_ADC_SAMPLES,
	PROTO_F_ADC_SAMPLES_FD,
	PROTO_F_MODE_CMD,
	PROTO_F_TARGET_CMD,
	PROTO_F_STATUS_MODE,
	PROTO_F_STATUS_PRESSURE,
	PROTO_F_STATUS_MOTION,
	PROTO_F_STATUS_TRACK,
	PROTO_F_STATUS_CLOCK,
	PROTO_F_COUNT,
	PROTO_F_NONE = -1,
};

/* Which member of the event union a frame decodes into. */
enum proto_kind {
	PROTO_K_NMT = 0,
	PROTO_K_SYNC,
	PROTO_K_HEARTBEAT,
	PROTO_K_EMCY,
	PROTO_K_REG_SETPOINT,
	PROTO_K_REG_ACTUAL,
	PROTO_K_ADC,
	PROTO_K_MODE_CMD,
	PROTO_K_TARGET_CMD,
	PROTO_K_STATUS_MODE,
	PROTO_K_STATUS_PRESSURE,
	PROTO_K_STATUS_MOTION,
	PROTO_K_STATUS_TRACK,
	PROTO_K_STATUS_CLOCK,
	PROTO_K_COUNT,
};

/* ---- value sets ---------------------------------------------------------- */

enum proto_nmt_cs { /* CiA 301 NMT command specifiers */
		    PROTO_NMT_START = 0x01,
		    PROTO_NMT_STOP = 0x02,
		    PROTO_NMT_PREOP = 0x80,
		    PROTO_NMT_RESET_NODE = 0x81,
		    PROTO_NMT_RESET_COMM = 0x82,
};

enum proto_hb_state { /* CiA 301 heartbeat states */
		      PROTO_HB_BOOTUP = 0x00,
		      PROTO_HB_STOPPED = 0x04,
		      PROTO_HB_OPERATIONAL = 0x05,
		      PROTO_HB_PREOP = 0x7F,
};

enum proto_mode {
	PROTO_MODE_IDLE = 0,
	PROTO_MODE_AIR_CUSHION = 1,
	PROTO_MODE_AUTOVIBRATION = 2,
	PROTO_MODE_PULSATING = 3,
	PROTO_MODE_AIR_CUSHION_HIGH = 4,
	/* only reported in status, never commanded: */
	PROTO_MODE_RAMPING = 5,
	PROTO_MODE_FAULT = 6,
	PROTO_MODE_STOPPING = 7,
};
#define PROTO_MODE_LAST_COMMANDABLE PROTO_MODE_AIR_CUSHION_HIGH

enum proto_law {
	PROTO_LAW_DEFAULT = 0, /* command: the mode's default; status: not applicable */
	PROTO_LAW_HARMONIC = 1,
	PROTO_LAW_NON_HARMONIC = 2,
};

enum proto_cmd {
	PROTO_CMD_SET_MODE = 1,
	PROTO_CMD_RESET = 2,   /* leave FAULT; the mode field must be IDLE */
	PROTO_CMD_PROGRAM = 3, /* run the configured [program] from its first step */
};

/* The regime the observer sees on the working body, in STATUS_MODE: what
 * the plant does, beside the mode the daemon holds (observer/waveform.h's
 * law + 1; 0 while its measures are not valid). */
enum proto_regime {
	PROTO_RG_UNKNOWN = 0,
	PROTO_RG_REST = 1,
	PROTO_RG_AIR_CUSHION = 2,
	PROTO_RG_HARMONIC = 3,
	PROTO_RG_NON_HARMONIC = 4,
	PROTO_RG_PULSATING = 5,
	PROTO_RG_COUNT,
};

enum proto_state { /* progress of the mode machine, in STATUS_MODE */
		   PROTO_STATE_STEADY = 0,
		   PROTO_STATE_RAMPING = 1,
		   PROTO_STATE_CONFIRMING = 2,
		   PROTO_STATE_CONFIRMED = 3,
		   PROTO_STATE_RETRYING = 4,
};

/* Fault bits in STATUS_MODE.faults: one bit per reason. */
enum proto_fault {
	PROTO_FAULT_HB_REG1 = 1u << 0,		/* heartbeat of regulator 1 lost */
	PROTO_FAULT_HB_REG2 = 1u << 1,		/* heartbeat of regulator 2 lost */
	PROTO_FAULT_HB_ADC = 1u << 2,		/* heartbeat of the ADC node lost */
	PROTO_FAULT_TRACK_REG1 = 1u << 3,	/* regulator 1 does not follow its set point */
	PROTO_FAULT_TRACK_REG2 = 1u << 4,	/* regulator 2 does not follow its set point */
	PROTO_FAULT_BUS_OFF = 1u << 5,		/* CAN controller bus-off */
	PROTO_FAULT_OBSERVER = 1u << 6,		/* observer diverged or got no data */
	PROTO_FAULT_OVERPRESSURE1 = 1u << 7,	/* estimated P_k1 above limit */
	PROTO_FAULT_OVERPRESSURE2 = 1u << 8,	/* estimated P_k2 above limit */
	PROTO_FAULT_EMCY_REG1 = 1u << 9,	/* EMCY from regulator 1 */
	PROTO_FAULT_EMCY_REG2 = 1u << 10,	/* EMCY from regulator 2 */
	PROTO_FAULT_EMCY_ADC = 1u << 11,	/* EMCY from the ADC node */
	PROTO_FAULT_CONFIRM_TIMEOUT = 1u << 12, /* target regime not confirmed after retry */
	PROTO_FAULT_CAN_ERROR = 1u << 13,	/* error passive, RX overflow */
	PROTO_FAULT_ADC_SEQ = 1u << 14,		/* ADC sequence counter gaps */
	PROTO_FAULT_INTERNAL = 1u << 15,	/* control loop overrun or internal error */
	PROTO_FAULT_STALL = 1u << 16,		/* the daemon was not scheduled for longer
						 * than its heartbeat timeouts */
};
#define PROTO_FAULT_NBITS 17
/* Name of one fault bit (index 0..31), or NULL when not defined. */
const char *proto_fault_name(unsigned bit);

/* Result of a command, in STATUS_TRACK.reply_result. */
enum proto_reply {
	PROTO_REPLY_ACCEPTED = 0,
	PROTO_REPLY_BAD_FRAME = 1,	 /* the command frame did not decode (length, range) */
	PROTO_REPLY_UNKNOWN_CMD = 2,	 /* command or mode not known */
	PROTO_REPLY_LAW_UNREACHABLE = 3, /* law not reachable on the configured rig */
	PROTO_REPLY_PRESSURE_LIMIT = 4,	 /* override outside the configured limits */
	PROTO_REPLY_IN_FAULT = 5,	 /* in FAULT: only RESET is accepted */
	PROTO_REPLY_STALE_SEQ = 6,	 /* repeated or old sequence counter: ignored */
	PROTO_REPLY_NOT_IN_FAULT = 7,	 /* RESET while not in FAULT */
	PROTO_REPLY_BAD_TARGET = 8,	 /* target not valid in the current mode */
	PROTO_REPLY_BUSY = 9,		 /* stopping: no commands accepted */
};

/* EMCY error codes we send and recognise (CiA 301 classes). */
enum proto_emcy_code {
	PROTO_EMCY_NONE = 0x0000, /* error reset / no error */
	PROTO_EMCY_GENERIC = 0x1000,
	PROTO_EMCY_HARDWARE = 0x5000,
	PROTO_EMCY_SOFTWARE = 0x6100, /* internal software */
	PROTO_EMCY_CAN_OVERRUN = 0x8110,
	PROTO_EMCY_CAN_PASSIVE = 0x8120,
	PROTO_EMCY_HEARTBEAT = 0x8130, /* heartbeat consumer timeout */
	PROTO_EMCY_BUS_OFF_RECOVERED = 0x8140,
	PROTO_EMCY_PDO_LENGTH = 0x8210,
	PROTO_EMCY_OVERPRESSURE = 0xFF01, /* device specific: pressure above limit */
	PROTO_EMCY_SETPOINT_DEV = 0xFF02, /* device specific: set point not reached */
	PROTO_EMCY_DAEMON_FAULT = 0xFF10, /* daemon entered FAULT; data = fault bits */
};
/* Name of an EMCY code, or NULL for codes not in the list above. */
const char *proto_emcy_name(uint16_t code);

/* Regulator control word (RPDO1) and status word (TPDO1), CiA 408-like. */
#define PROTO_CW_ENABLE	     0x0001u /* follow the set point */
#define PROTO_CW_VENT	     0x0002u /* vent to atmosphere regardless of the set point */
#define PROTO_CW_FAULT_RESET 0x0080u /* rising edge clears a latched fault */
#define PROTO_CW_MASK	     0x0083u
#define PROTO_SW_READY	     0x0001u
#define PROTO_SW_ENABLED     0x0002u
#define PROTO_SW_FAULT	     0x0004u
#define PROTO_SW_IN_TOL	     0x0008u /* actual within tolerance of the set point */
#define PROTO_SW_VENTED	     0x0010u /* vented (commanded, or master heartbeat lost) */
#define PROTO_SW_LIMIT	     0x0020u /* set point limited by the device maximum */
#define PROTO_SW_MASK	     0x003Fu

/* STATUS_TRACK.track_flags */
#define PROTO_TRACK_FREQ      0x01u /* a frequency target is active */
#define PROTO_TRACK_AMP	      0x02u /* an amplitude target is active */
#define PROTO_TRACK_SATURATED 0x04u /* outer loop at the edge of the regime's band */
#define PROTO_TRACK_SETTLED   0x08u /* error within tolerance */
#define PROTO_TRACK_MASK      0x0Fu

/* STATUS_CLOCK.clock_flags */
#define PROTO_CLOCK_LOCKED 0x01u /* the sample clock's drift is estimated */
#define PROTO_CLOCK_STALE  0x02u /* the estimate at this tick reached past its bound */
#define PROTO_CLOCK_MASK   0x03u

#define PROTO_ADC_CLASSIC_N 3  /* samples per classic frame */
#define PROTO_ADC_FD_N	    28 /* samples per CAN FD frame */
#define PROTO_ADC_MAX_N	    PROTO_ADC_FD_N
#define PROTO_ADC_CHANNELS  4 /* channel index is 2 bits */

/* ---- typed messages ------------------------------------------------------ */

struct proto_nmt {
	uint8_t cs;   /* enum proto_nmt_cs */
	uint8_t node; /* 0 = all nodes */
};
struct proto_heartbeat {
	uint8_t state; /* enum proto_hb_state */
};
struct proto_emcy {
	uint16_t code;	/* enum proto_emcy_code (or any CiA 301 code) */
	uint8_t reg;	/* error register (CiA 301 object 0x1001) */
	uint8_t detail; /* manufacturer byte 1: reason, e.g. which node timed out */
	uint32_t data;	/* manufacturer bytes 2..5, e.g. fault bits */
};
struct proto_reg_setpoint {
	uint16_t control;   /* PROTO_CW_* */
	double setpoint_pa; /* gauge; clamped to proto_config.sp_min/sp_max on encode */
};
struct proto_reg_actual {
	uint16_t status;    /* PROTO_SW_* */
	double actual_pa;   /* measured outlet pressure, gauge */
	double setpoint_pa; /* set point in use (echo) */
};
struct proto_adc {
	uint8_t seq;		       /* frame counter, wraps at 256 */
	uint8_t n;		       /* samples in this frame (3 classic, 28 FD); set by decode */
	uint8_t chan[PROTO_ADC_MAX_N]; /* channel of each sample: 0..3 */
	double accel[PROTO_ADC_MAX_N]; /* m/s^2 */
};
struct proto_mode_cmd {
	uint8_t seq;  /* incremented per command; repeats are ignored by the daemon */
	uint8_t cmd;  /* enum proto_cmd */
	uint8_t mode; /* enum proto_mode, 0..PROTO_MODE_LAST_COMMANDABLE */
	uint8_t law;  /* enum proto_law */
	bool p1_valid, p2_valid;
	double p1_pa, p2_pa; /* supply pressure overrides, gauge; clamped on encode */
};
struct proto_target_cmd {
	uint8_t seq;
	bool freq_valid, amp_valid;
	uint8_t chamber; /* 0 = both/mean, 1 or 2 */
	double freq_hz;
	double amp_m; /* amplitude = half peak-to-peak displacement */
};
struct proto_status_mode {
	uint8_t mode;	     /* enum proto_mode, 0..7 */
	uint8_t target_mode; /* enum proto_mode, 0..4 */
	uint8_t law;	     /* enum proto_law in effect */
	uint8_t state;	     /* enum proto_state */
	uint8_t last_seq;    /* the counter's reference: last command that decoded and was not
			      * stale, accepted or refused; send last_seq + 1 next */
	uint32_t faults;     /* enum proto_fault bits */
	uint8_t regime;	     /* enum proto_regime the observer sees */
};
struct proto_status_pressure {
	double pk1_pa, pk2_pa;	     /* estimated chamber pressures, gauge */
	double p1_set_pa, p2_set_pa; /* supply set points currently commanded */
};
struct proto_status_motion {
	double f1_hz, f2_hz; /* measured fundamental of each element (0 = at rest) */
	double a1_m, a2_m;   /* measured amplitudes */
};
struct proto_status_track {
	double freq_err_hz; /* measured - target */
	double amp_err_m;
	uint8_t track_flags;  /* PROTO_TRACK_* */
	uint8_t reply_seq;    /* seq of the command this answers (echoed, even from a frame
			       * that did not decode: never a basis for the next seq) */
	uint8_t reply_result; /* enum proto_reply */
	uint8_t reject_count; /* commands rejected or ignored since start, wraps */
};

/* The ADC node's sample clock as the daemon maps it (issue 14). */
struct proto_status_clock {
	double offset_s;     /* node clock against a nominal one from its first frame */
	double drift_ppm;    /* node clock rate against the host's, +: node fast */
	double late_s;	     /* newest ADC frame's arrival after its sample instant */
	uint8_t clock_flags; /* PROTO_CLOCK_* */
	uint8_t steps;	     /* clock steps (node restarts) detected, wraps at 64 */
};

/* A decoded frame: the tagged union the daemon's core consumes. */
struct proto_event {
	enum proto_frame frame; /* table entry matched, PROTO_F_NONE if the ID is unknown */
	enum proto_kind kind;	/* valid when frame != PROTO_F_NONE */
	enum proto_node node;	/* owner/transmitter role of the frame */
	uint32_t can_id;	/* identifier as received (flags stripped) */
	uint8_t len;		/* payload length as received */
	/* on PROTO_E_RANGE / PROTO_E_RESERVED: which signal and raw value; on
	 * PROTO_E_LEN: expected length in bad_raw */
	int bad_signal;
	int64_t bad_raw;
	union {
		struct proto_nmt nmt;
		struct proto_heartbeat hb;
		struct proto_emcy emcy;
		struct proto_reg_setpoint setpoint;
		struct proto_reg_actual actual;
		struct proto_adc adc;
		struct proto_mode_cmd mode_cmd;
		struct proto_target_cmd target_cmd;
		struct proto_status_mode status_mode;
		struct proto_status_pressure status_pressure;
		struct proto_status_motion status_motion;
		struct proto_status_track status_track;
		struct proto_status_clock status_clock;
	} u;
};

/* ---- configuration ------------------------------------------------------- */

struct proto_config {
	uint8_t node[PROTO_NODE_COUNT]; /* CANopen node IDs 1..127 */
	uint32_t cob_id[PROTO_F_COUNT]; /* 0 = default (function base + node ID) */
	double pressure_scale;		/* Pa per LSB of every pressure signal */
	double accel_scale;		/* m/s^2 per LSB of ADC samples */
	double sp_min[2], sp_max[2];	/* set point limits per regulator, Pa gauge */
};

/* Documented defaults: daemon node 1, regulators 0x10 and 0x11, ADC 0x20,
 * 100 Pa/LSB, 0.02 m/s^2/LSB, set points 0..800 kPa gauge. */
void proto_config_default(struct proto_config *cfg);
/* Checks node IDs, duplicate/invalid COB-IDs, scalings and limits.  On error
 * writes one line saying what is wrong into why (may be NULL). */
int proto_config_check(const struct proto_config *cfg, char *why, size_t why_len);
/* COB-ID of a frame under cfg (override or base + node). */
uint32_t proto_cob_id(const struct proto_config *cfg, enum proto_frame f);

/* ---- table access -------------------------------------------------------- */

struct proto_value_name {
	int64_t value;
	const char *name;
};

enum proto_ftype { PROTO_FT_U8, PROTO_FT_U16, PROTO_FT_U32, PROTO_FT_BOOL, PROTO_FT_F64 };
enum proto_scale_ref { PROTO_SC_FIXED, PROTO_SC_PRESSURE, PROTO_SC_ACCEL };
enum proto_limit {
	PROTO_LIM_NONE,	    /* strict: out of range is an error on encode and decode */
	PROTO_LIM_SATURATE, /* encode saturates to the raw range and reports PROTO_CLAMPED */
	PROTO_LIM_SP_FRAME, /* set point of the frame's own regulator: clamp to cfg limits */
	PROTO_LIM_SP1,	    /* set point for regulator 1 */
	PROTO_LIM_SP2,	    /* set point for regulator 2 */
};

struct proto_signal {
	const char *name; /* arrays: name followed by the index, e.g. sample0 */
	uint16_t start;	  /* bit position of the LSB, little-endian (DBC @1) */
	uint8_t len;	  /* bits, 1..32 */
	bool is_signed;
	double scale, offset; /* phys = raw * scale + offset (scale from cfg if sref) */
	enum proto_scale_ref sref;
	const char *unit;
	int64_t raw_min, raw_max; /* valid raw range */
	uint32_t mask;		  /* bit fields: defined bits (others reserved); 0 = all */
	enum proto_limit lim;
	enum proto_ftype ftype;
	uint16_t foff;			     /* offset of the field in the message struct */
	uint8_t count;			     /* array length (1 = scalar) */
	uint16_t stride;		     /* bits between array elements */
	const struct proto_value_name *vals; /* value names (valid set if set), NULL-terminated */
	const char *comment;
};

struct proto_layout {
	const char *name;
	enum proto_kind kind;
	uint8_t len; /* payload bytes */
	bool fd;     /* CAN FD frame */
	const struct proto_signal *sig;
	unsigned n_sig;
	const char *comment;
};

struct proto_frame_def {
	const char *name;
	uint32_t base;		/* COB-ID base; the node ID is added unless node == NONE */
	enum proto_node node;	/* node whose ID is added (NONE: fixed COB-ID) */
	enum proto_node sender; /* transmitter (DBC node) */
	int reg;		/* regulator index 0/1 for per-regulator frames, else -1 */
	const struct proto_layout *layout;
	const char *comment;
};

extern const struct proto_frame_def proto_frames[PROTO_F_COUNT];
const char *proto_node_name(enum proto_node n); /* "VIBROD", "REG1", ... */
/* The enums' names, one table each (proto_table.c), the spelling used
 * everywhere (logs, config, CLI, docs): X_name gives the table's name
 * ("AIR_CUSHION", "harmonic") or "?" outside it; X_from_name takes any
 * case and gives the value, or -EINVAL. */
const char *proto_mode_name(int v);
int proto_mode_from_name(const char *s);
const char *proto_law_name(int v);
int proto_law_from_name(const char *s);
const char *proto_regime_name(int v);
int proto_regime_from_name(const char *s);
const char *proto_state_name(int v);
int proto_state_from_name(const char *s);
const char *proto_reply_name(int v);
int proto_reply_from_name(const char *s);
const char *proto_cmd_name(int v);
int proto_cmd_from_name(const char *s);
const char *proto_value_name(const struct proto_signal *s, int64_t v);
/* Store v into the field of signal s (array element idx) of a message
 * struct: integer fields take v as an integer, F64 fields as it is. */
void proto_field_store(const struct proto_signal *s, void *msg, unsigned idx, double v);
/* Physical scale of a signal under cfg. */
double proto_signal_scale(const struct proto_config *cfg, const struct proto_signal *s);

/* ---- codec --------------------------------------------------------------- */

/* Encode msg (the struct matching the frame's kind) into out.  out->len is set;
 * for classic frames the first sizeof(struct can_frame) bytes are a valid
 * struct can_frame.  Returns PROTO_OK, PROTO_CLAMPED, or a negative error. */
int proto_encode(const struct proto_config *cfg, enum proto_frame f, const void *msg,
		 struct canfd_frame *out);
/* Decode f as frame `want` into msg (the struct of its kind; may be NULL to
 * only validate): PROTO_E_ID if the ID is another function, PROTO_E_NODE if it
 * is the same function for another node.  ev may be NULL. */
int proto_decode_as(const struct proto_config *cfg, enum proto_frame want,
		    const struct canfd_frame *f, bool fd, void *msg, struct proto_event *ev);
/* Decode any frame of the protocol into ev.  fd: the frame was read as CAN FD
 * (read() returned CANFD_MTU).  ev->frame is set as soon as the ID matched,
 * even when the payload is then rejected, so a bad MODE_CMD can still be
 * answered.  Order of checks: format (RTR/EFF/error flag), ID (PROTO_E_ID, or
 * PROTO_E_NODE for a CANopen function code of an unknown node), classic vs
 * FD, exact length, reserved bits, ranges; an NMT command addressed to a node
 * not in cfg is PROTO_E_NODE too.  Error frames are the caller's business:
 * check CAN_ERR_FLAG before calling. */
int proto_decode(const struct proto_config *cfg, const struct canfd_frame *f, bool fd,
		 struct proto_event *ev);
/* Classic-frame conveniences. */
int proto_decode_can(const struct proto_config *cfg, const struct can_frame *f,
		     struct proto_event *ev);
int proto_encode_can(const struct proto_config *cfg, enum proto_frame f, const void *msg,
		     struct can_frame *out);
/* Find the frame for a COB-ID (PROTO_F_NONE if none). */
enum proto_frame proto_frame_by_id(const struct proto_config *cfg, uint32_t can_id);
enum proto_frame proto_frame_by_name(const char *name);
/* A valid frame with every signal at its minimum (variant 0), maximum (1), or
 * pseudo-random valid values (2, 3, ...: deterministic per variant). */
int proto_sample_frame(const struct proto_config *cfg, enum proto_frame f, unsigned variant,
		       struct canfd_frame *out);

/* ---- text output (for vibroctl, logs and the daemon's --replay) ----------- */

/* One line: "STATUS_MODE mode=AUTOVIBRATION ..." or a JSON object
 * {"frame":"STATUS_MODE","id":385,...,"signals":{...}}; on a decode error a line
 * naming the frame, the error and what was wrong.  Returns the decode result. */
int proto_format_frame(const struct proto_config *cfg, const struct canfd_frame *f, bool fd,
		       bool json, char *buf, size_t len);
/* Describe the error of a failed decode in one line (no newline). */
void proto_describe_error(const struct proto_config *cfg, const struct proto_event *ev, int err,
			  char *buf, size_t len);
/* Raw range of a signal within a frame under cfg (set point limits applied). */
void proto_signal_limits(const struct proto_config *cfg, enum proto_frame f,
			 const struct proto_signal *s, int64_t *lo, int64_t *hi);

/* The DBC and docs/protocol.md are generated from these tables by gen/. */

/* ---- candump log lines --------------------------------------------------- */

struct proto_candump {
	bool has_time;
	int64_t sec;
	int32_t usec;
	char iface[16];	  /* empty when the line has no interface */
	bool fd;	  /* "##" frame */
	uint8_t len8_dlc; /* classic: DLC 9..15 given as "_X", else 0 */
	struct canfd_frame frame;
};
/* Parse "(1735270496.916858) can0 110#00112233", "can0 110##1<data>",
 * "110#R", or a bare "110#0011" (cansend syntax), by the rules of can-utils'
 * parse_canframe(), refusing what candump never writes: a 3-digit ID above
 * 7FF, an 8-digit ID with bit 31 or 30 set, a remote or CAN FD error frame,
 * more than 8 (64) bytes, CAN XL.  Blank lines and lines starting with '#'
 * give PROTO_SKIP.  On PROTO_E_SYNTAX, *why says what. */
int proto_candump_parse(const char *line, struct proto_candump *rec, const char **why);
/* Format as candump -l does (without newline).  Returns chars written or <0;
 * PROTO_E_ARG also for a record no line can carry (see candump.c), so that
 * parsing the line always gives rec back. */
int proto_candump_format(const struct proto_candump *rec, char *buf, size_t len);

#endif
