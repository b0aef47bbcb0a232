/* proto_table.c — THE definition of every frame.  Everything else (codec, DBC,
 * docs, vibroctl output) reads these tables; change a frame only here. */
#include <errno.h>
#include <stddef.h>
#include <strings.h>

#include "protocol/proto.h"

#define FLD(type, member) offsetof(struct type, member)

/* Shorthands for the common signal shapes; all fields are spelled out so the
 * table reads as a specification. */
#define SIG(nm, st, ln, sg, sc, of, srf, un, rmin, rmax, msk, lm, ft, fo, cnt, strd, vl, cm)       \
	{                                                                                          \
		.name = nm, .start = st, .len = ln, .is_signed = sg, .scale = sc, .offset = of,    \
		.sref = srf, .unit = un, .raw_min = rmin, .raw_max = rmax, .mask = msk, .lim = lm, \
		.ftype = ft, .foff = fo, .count = cnt, .stride = strd, .vals = vl, .comment = cm   \
	}
#define U8(nm, st, fo, vl, cm)                                                                     \
	SIG(nm, st, 8, false, 1, 0, PROTO_SC_FIXED, "", 0, 255, 0, PROTO_LIM_NONE, PROTO_FT_U8,    \
	    fo, 1, 0, vl, cm)
#define ENUM(nm, st, ln, rmax, fo, vl, cm)                                                         \
	SIG(nm, st, ln, false, 1, 0, PROTO_SC_FIXED, "", 0, rmax, 0, PROTO_LIM_NONE, PROTO_FT_U8,  \
	    fo, 1, 0, vl, cm)
#define BIT(nm, st, fo, cm)                                                                        \
	SIG(nm, st, 1, false, 1, 0, PROTO_SC_FIXED, "", 0, 1, 0, PROTO_LIM_NONE, PROTO_FT_BOOL,    \
	    fo, 1, 0, NULL, cm)
#define PRESS(nm, st, lm, fo, cm)                                                                  \
	SIG(nm, st, 16, true, 100, 0, PROTO_SC_PRESSURE, "Pa", -32768, 32767, 0, lm, PROTO_FT_F64, \
	    fo, 1, 0, NULL, cm)

/* ---- value names ---------------------------------------------------------- */

static const struct proto_value_name nmt_cs_vals[] = {
	{ PROTO_NMT_START, "START" },		{ PROTO_NMT_STOP, "STOP" },
	{ PROTO_NMT_PREOP, "PRE_OPERATIONAL" }, { PROTO_NMT_RESET_NODE, "RESET_NODE" },
	{ PROTO_NMT_RESET_COMM, "RESET_COMM" }, { 0, NULL },
};
static const struct proto_value_name hb_vals[] = {
	{ PROTO_HB_BOOTUP, "BOOTUP" },
	{ PROTO_HB_STOPPED, "STOPPED" },
	{ PROTO_HB_OPERATIONAL, "OPERATIONAL" },
	{ PROTO_HB_PREOP, "PRE_OPERATIONAL" },
	{ 0, NULL },
};
static const struct proto_value_name mode_vals[] = {
	{ PROTO_MODE_IDLE, "IDLE" },
	{ PROTO_MODE_AIR_CUSHION, "AIR_CUSHION" },
	{ PROTO_MODE_AUTOVIBRATION, "AUTOVIBRATION" },
	{ PROTO_MODE_PULSATING, "PULSATING" },
	{ PROTO_MODE_AIR_CUSHION_HIGH, "AIR_CUSHION_HIGH" },
	{ PROTO_MODE_RAMPING, "RAMPING" },
	{ PROTO_MODE_FAULT, "FAULT" },
	{ PROTO_MODE_STOPPING, "STOPPING" },
	{ 0, NULL },
};
/* Same names; commands accept only the first five (raw_max limits them). */
#define cmd_mode_vals mode_vals
static const struct proto_value_name law_vals[] = {
	{ PROTO_LAW_DEFAULT, "default" },
	{ PROTO_LAW_HARMONIC, "harmonic" },
	{ PROTO_LAW_NON_HARMONIC, "non_harmonic" },
	{ 0, NULL },
};
static const struct proto_value_name regime_vals[] = {
	{ PROTO_RG_UNKNOWN, "unknown" },
	{ PROTO_RG_REST, "rest" },
	{ PROTO_RG_AIR_CUSHION, "air_cushion" },
	{ PROTO_RG_HARMONIC, "harmonic" },
	{ PROTO_RG_NON_HARMONIC, "non_harmonic" },
	{ PROTO_RG_PULSATING, "pulsating" },
	{ 0, NULL },
};
static const struct proto_value_name cmd_vals[] = {
	{ PROTO_CMD_SET_MODE, "SET_MODE" },
	{ PROTO_CMD_RESET, "RESET" },
	{ PROTO_CMD_PROGRAM, "PROGRAM" },
	{ 0, NULL },
};
static const struct proto_value_name state_vals[] = {
	{ PROTO_STATE_STEADY, "STEADY" },	  { PROTO_STATE_RAMPING, "RAMPING" },
	{ PROTO_STATE_CONFIRMING, "CONFIRMING" }, { PROTO_STATE_CONFIRMED, "CONFIRMED" },
	{ PROTO_STATE_RETRYING, "RETRYING" },	  { 0, NULL },
};
static const struct proto_value_name reply_vals[] = {
	{ PROTO_REPLY_ACCEPTED, "ACCEPTED" },
	{ PROTO_REPLY_BAD_FRAME, "BAD_FRAME" },
	{ PROTO_REPLY_UNKNOWN_CMD, "UNKNOWN_CMD" },
	{ PROTO_REPLY_LAW_UNREACHABLE, "LAW_UNREACHABLE" },
	{ PROTO_REPLY_PRESSURE_LIMIT, "PRESSURE_LIMIT" },
	{ PROTO_REPLY_IN_FAULT, "IN_FAULT" },
	{ PROTO_REPLY_STALE_SEQ, "STALE_SEQ" },
	{ PROTO_REPLY_NOT_IN_FAULT, "NOT_IN_FAULT" },
	{ PROTO_REPLY_BAD_TARGET, "BAD_TARGET" },
	{ PROTO_REPLY_BUSY, "BUSY" },
	{ 0, NULL },
};

/* ---- to and from names ----------------------------------------------------------- */

/* One string table per enum (the value lists above, which the codec, the
 * docs and the DBC use too); every other part of the tree spells the enums
 * through these functions.  After systemd's DEFINE_STRING_TABLE_LOOKUP:
 * the pair is generated, so no table can drift from its lookup. */
static const char *vn_name(const struct proto_value_name *t, int v)
{
	for (; t->name; t++)
		if (t->value == v)
			return t->name;
	return "?";
}

static int vn_from(const struct proto_value_name *t, const char *s)
{
	if (!s)
		return -EINVAL;
	for (; t->name; t++)
		if (strcasecmp(t->name, s) == 0)
			return (int)t->value;
	return -EINVAL;
}

#define PROTO_DEFINE_NAME_LOOKUP(what, table)                                                      \
	const char *proto_##what##_name(int v)                                                     \
	{                                                                                          \
		return vn_name(table, v);                                                          \
	}                                                                                          \
	int proto_##what##_from_name(const char *s)                                                \
	{                                                                                          \
		return vn_from(table, s);                                                          \
	}

PROTO_DEFINE_NAME_LOOKUP(mode, mode_vals)
PROTO_DEFINE_NAME_LOOKUP(law, law_vals)
PROTO_DEFINE_NAME_LOOKUP(regime, regime_vals)
PROTO_DEFINE_NAME_LOOKUP(state, state_vals)
PROTO_DEFINE_NAME_LOOKUP(reply, reply_vals)
PROTO_DEFINE_NAME_LOOKUP(cmd, cmd_vals)

/* ---- layouts --------------------------------------------------------------- */

static const struct proto_signal nmt_sig[] = {
	SIG("cs", 0, 8, false, 1, 0, PROTO_SC_FIXED, "", 0, 255, 0, PROTO_LIM_NONE, PROTO_FT_U8,
	    FLD(proto_nmt, cs), 1, 0, nmt_cs_vals, "NMT command specifier"),
	ENUM("node", 8, 8, 127, FLD(proto_nmt, node), NULL, "addressed node ID, 0 = all nodes"),
};
static const struct proto_signal hb_sig[] = {
	SIG("state", 0, 8, false, 1, 0, PROTO_SC_FIXED, "", 0, 255, 0, PROTO_LIM_NONE, PROTO_FT_U8,
	    FLD(proto_heartbeat, state), 1, 0, hb_vals, "NMT state of the producer"),
};
static const struct proto_signal emcy_sig[] = {
	SIG("code", 0, 16, false, 1, 0, PROTO_SC_FIXED, "", 0, 65535, 0, PROTO_LIM_NONE,
	    PROTO_FT_U16, FLD(proto_emcy, code), 1, 0, NULL,
	    "emergency error code (CiA 301), 0x0000 = error reset"),
	U8("error_register", 16, FLD(proto_emcy, reg), NULL, "error register (object 0x1001)"),
	U8("detail", 24, FLD(proto_emcy, detail), NULL, "manufacturer: reason detail"),
	SIG("data", 32, 32, false, 1, 0, PROTO_SC_FIXED, "", 0, 4294967295LL, 0, PROTO_LIM_NONE,
	    PROTO_FT_U32, FLD(proto_emcy, data), 1, 0, NULL,
	    "manufacturer: data (daemon: fault bits)"),
};
static const struct proto_signal setpoint_sig[] = {
	SIG("control", 0, 16, false, 1, 0, PROTO_SC_FIXED, "", 0, 65535, PROTO_CW_MASK,
	    PROTO_LIM_NONE, PROTO_FT_U16, FLD(proto_reg_setpoint, control), 1, 0, NULL,
	    "control word: bit0 enable, bit1 vent, bit7 fault reset"),
	PRESS("setpoint", 16, PROTO_LIM_SP_FRAME, FLD(proto_reg_setpoint, setpoint_pa),
	      "pressure set point, gauge; clamped to the configured limits"),
};
static const struct proto_signal actual_sig[] = {
	SIG("status", 0, 16, false, 1, 0, PROTO_SC_FIXED, "", 0, 65535, PROTO_SW_MASK,
	    PROTO_LIM_NONE, PROTO_FT_U16, FLD(proto_reg_actual, status), 1, 0, NULL,
	    "status word: bit0 ready, bit1 enabled, bit2 fault, bit3 in tolerance, "
	    "bit4 vented, bit5 limited"),
	PRESS("actual", 16, PROTO_LIM_SATURATE, FLD(proto_reg_actual, actual_pa),
	      "measured outlet pressure, gauge"),
	PRESS("setpoint_echo", 32, PROTO_LIM_SATURATE, FLD(proto_reg_actual, setpoint_pa),
	      "set point in use"),
};
#define ADC_SIGS(n)                                                                                \
	U8("seq", 0, FLD(proto_adc, seq), NULL, "frame counter, wraps at 256"),                    \
	    SIG("ch", 8, 2, false, 1, 0, PROTO_SC_FIXED, "", 0, 3, 0, PROTO_LIM_NONE, PROTO_FT_U8, \
		FLD(proto_adc, chan), n, 2, NULL, "channel of sample i"),                          \
	    SIG("sample", (n) == PROTO_ADC_FD_N ? 64 : 16, 16, true, 0.02, 0, PROTO_SC_ACCEL,      \
		"m/s2", -32768, 32767, 0, PROTO_LIM_SATURATE, PROTO_FT_F64, FLD(proto_adc, accel), \
		n, 16, NULL, "acceleration sample i, oldest first")
static const struct proto_signal adc_sig[] = { ADC_SIGS(PROTO_ADC_CLASSIC_N) };
static const struct proto_signal adc_fd_sig[] = { ADC_SIGS(PROTO_ADC_FD_N) };

static const struct proto_signal mode_cmd_sig[] = {
	U8("seq", 0, FLD(proto_mode_cmd, seq), NULL, "command counter; a repeat is ignored"),
	SIG("cmd", 8, 8, false, 1, 0, PROTO_SC_FIXED, "", 0, 255, 0, PROTO_LIM_NONE, PROTO_FT_U8,
	    FLD(proto_mode_cmd, cmd), 1, 0, cmd_vals, "command"),
	ENUM("mode", 16, 8, PROTO_MODE_LAST_COMMANDABLE, FLD(proto_mode_cmd, mode), cmd_mode_vals,
	     "target mode (RESET: IDLE)"),
	ENUM("law", 24, 4, PROTO_LAW_NON_HARMONIC, FLD(proto_mode_cmd, law), law_vals,
	     "law of motion for AUTOVIBRATION"),
	BIT("p1_valid", 28, FLD(proto_mode_cmd, p1_valid), "p1 overrides the mode's P1"),
	BIT("p2_valid", 29, FLD(proto_mode_cmd, p2_valid), "p2 overrides the mode's P2"),
	PRESS("p1", 32, PROTO_LIM_SP1, FLD(proto_mode_cmd, p1_pa), "supply pressure P1, gauge"),
	PRESS("p2", 48, PROTO_LIM_SP2, FLD(proto_mode_cmd, p2_pa), "supply pressure P2, gauge"),
};
static const struct proto_signal target_cmd_sig[] = {
	U8("seq", 0, FLD(proto_target_cmd, seq), NULL, "command counter; a repeat is ignored"),
	BIT("freq_valid", 8, FLD(proto_target_cmd, freq_valid), "hold freq (0 = release)"),
	BIT("amp_valid", 9, FLD(proto_target_cmd, amp_valid), "hold amp (0 = release)"),
	ENUM("chamber", 12, 2, 2, FLD(proto_target_cmd, chamber), NULL,
	     "element measured: 0 = both, 1, 2"),
	SIG("freq", 16, 16, false, 0.01, 0, PROTO_SC_FIXED, "Hz", 0, 65535, 0, PROTO_LIM_NONE,
	    PROTO_FT_F64, FLD(proto_target_cmd, freq_hz), 1, 0, NULL, "target frequency"),
	SIG("amp", 32, 32, false, 1e-8, 0, PROTO_SC_FIXED, "m", 0, 4294967295LL, 0, PROTO_LIM_NONE,
	    PROTO_FT_F64, FLD(proto_target_cmd, amp_m), 1, 0, NULL,
	    "target amplitude (half peak-to-peak)"),
};
static const struct proto_signal status_mode_sig[] = {
	ENUM("mode", 0, 8, PROTO_MODE_STOPPING, FLD(proto_status_mode, mode), mode_vals,
	     "current mode"),
	ENUM("target_mode", 8, 8, PROTO_MODE_LAST_COMMANDABLE, FLD(proto_status_mode, target_mode),
	     mode_vals, "mode being reached or held"),
	ENUM("law", 16, 4, PROTO_LAW_NON_HARMONIC, FLD(proto_status_mode, law), law_vals,
	     "law in effect"),
	ENUM("state", 20, 4, PROTO_STATE_RETRYING, FLD(proto_status_mode, state), state_vals,
	     "transition progress"),
	U8("last_seq", 24, FLD(proto_status_mode, last_seq), NULL,
	   "seq of the last command counted (decoded, not stale); send last_seq+1"),
	SIG("faults", 32, 24, false, 1, 0, PROTO_SC_FIXED, "", 0, 16777215, 0, PROTO_LIM_NONE,
	    PROTO_FT_U32, FLD(proto_status_mode, faults), 1, 0, NULL,
	    "fault bits (see the fault table)"),
	ENUM("regime", 56, 4, PROTO_RG_PULSATING, FLD(proto_status_mode, regime), regime_vals,
	     "regime the observer sees on the working body (unknown while not valid)"),
};
static const struct proto_signal status_pressure_sig[] = {
	PRESS("pk1", 0, PROTO_LIM_SATURATE, FLD(proto_status_pressure, pk1_pa),
	      "estimated chamber pressure P_k1, gauge"),
	PRESS("pk2", 16, PROTO_LIM_SATURATE, FLD(proto_status_pressure, pk2_pa),
	      "estimated chamber pressure P_k2, gauge"),
	PRESS("p1_set", 32, PROTO_LIM_SATURATE, FLD(proto_status_pressure, p1_set_pa),
	      "supply set point P1 commanded"),
	PRESS("p2_set", 48, PROTO_LIM_SATURATE, FLD(proto_status_pressure, p2_set_pa),
	      "supply set point P2 commanded"),
};
#define FREQ(nm, st, fo, cm)                                                                       \
	SIG(nm, st, 16, false, 0.01, 0, PROTO_SC_FIXED, "Hz", 0, 65535, 0, PROTO_LIM_SATURATE,     \
	    PROTO_FT_F64, fo, 1, 0, NULL, cm)
#define AMP(nm, st, fo, cm)                                                                        \
	SIG(nm, st, 16, false, 2e-7, 0, PROTO_SC_FIXED, "m", 0, 65535, 0, PROTO_LIM_SATURATE,      \
	    PROTO_FT_F64, fo, 1, 0, NULL, cm)
static const struct proto_signal status_motion_sig[] = {
	FREQ("f1", 0, FLD(proto_status_motion, f1_hz), "frequency of element 1 (0 = at rest)"),
	FREQ("f2", 16, FLD(proto_status_motion, f2_hz), "frequency of element 2 (0 = at rest)"),
	AMP("a1", 32, FLD(proto_status_motion, a1_m), "amplitude of element 1"),
	AMP("a2", 48, FLD(proto_status_motion, a2_m), "amplitude of element 2"),
};
static const struct proto_signal status_track_sig[] = {
	SIG("freq_err", 0, 16, true, 0.01, 0, PROTO_SC_FIXED, "Hz", -32768, 32767, 0,
	    PROTO_LIM_SATURATE, PROTO_FT_F64, FLD(proto_status_track, freq_err_hz), 1, 0, NULL,
	    "tracking error measured - target"),
	SIG("amp_err", 16, 16, true, 2e-7, 0, PROTO_SC_FIXED, "m", -32768, 32767, 0,
	    PROTO_LIM_SATURATE, PROTO_FT_F64, FLD(proto_status_track, amp_err_m), 1, 0, NULL,
	    "tracking error measured - target"),
	SIG("track_flags", 32, 8, false, 1, 0, PROTO_SC_FIXED, "", 0, 255, PROTO_TRACK_MASK,
	    PROTO_LIM_NONE, PROTO_FT_U8, FLD(proto_status_track, track_flags), 1, 0, NULL,
	    "bit0 freq target, bit1 amp target, bit2 saturated, bit3 settled"),
	U8("reply_seq", 40, FLD(proto_status_track, reply_seq), NULL,
	   "seq of the command answered (echoed)"),
	SIG("reply_result", 48, 8, false, 1, 0, PROTO_SC_FIXED, "", 0, 255, 0, PROTO_LIM_NONE,
	    PROTO_FT_U8, FLD(proto_status_track, reply_result), 1, 0, reply_vals,
	    "result of that command"),
	U8("reject_count", 56, FLD(proto_status_track, reject_count), NULL,
	   "commands rejected or ignored, wraps"),
};

static const struct proto_signal status_clock_sig[] = {
	SIG("offset", 0, 24, true, 1e-5, 0, PROTO_SC_FIXED, "s", -8388608, 8388607, 0,
	    PROTO_LIM_SATURATE, PROTO_FT_F64, FLD(proto_status_clock, offset_s), 1, 0, NULL,
	    "ADC node clock minus a nominal clock started at its first frame"),
	SIG("drift", 24, 16, true, 0.01, 0, PROTO_SC_FIXED, "ppm", -32768, 32767, 0,
	    PROTO_LIM_SATURATE, PROTO_FT_F64, FLD(proto_status_clock, drift_ppm), 1, 0, NULL,
	    "ADC node clock rate against the host's (+: node fast)"),
	SIG("late", 40, 16, false, 1e-5, 0, PROTO_SC_FIXED, "s", 0, 65535, 0, PROTO_LIM_SATURATE,
	    PROTO_FT_F64, FLD(proto_status_clock, late_s), 1, 0, NULL,
	    "newest ADC frame received after its sample instant (delivery delay)"),
	SIG("clock_flags", 56, 2, false, 1, 0, PROTO_SC_FIXED, "", 0, 3, PROTO_CLOCK_MASK,
	    PROTO_LIM_NONE, PROTO_FT_U8, FLD(proto_status_clock, clock_flags), 1, 0, NULL,
	    "bit0 drift locked, bit1 estimate stale (carried past its bound)"),
	SIG("steps", 58, 6, false, 1, 0, PROTO_SC_FIXED, "", 0, 63, 0, PROTO_LIM_NONE, PROTO_FT_U8,
	    FLD(proto_status_clock, steps), 1, 0, NULL,
	    "steps of the ADC node's clock detected (restarts), wraps"),
};

#define LAYOUT(nm, k, ln, isfd, sigs, cm)                                                          \
	static const struct proto_layout nm = { #nm,  k,    ln,                                    \
						isfd, sigs, sizeof(sigs) / sizeof(sigs[0]),        \
						cm }
LAYOUT(nmt, PROTO_K_NMT, 2, false, nmt_sig, "CiA 301 network management");
static const struct proto_layout sync_frame = {
	"sync", PROTO_K_SYNC, 0, false, NULL, 0, "CiA 301 SYNC, no payload"
};
LAYOUT(heartbeat, PROTO_K_HEARTBEAT, 1, false, hb_sig, "CiA 301 heartbeat");
LAYOUT(emcy, PROTO_K_EMCY, 8, false, emcy_sig, "CiA 301 emergency");
LAYOUT(reg_setpoint, PROTO_K_REG_SETPOINT, 4, false, setpoint_sig,
       "CiA 408-like regulator RPDO1: control word and pressure set point");
LAYOUT(reg_actual, PROTO_K_REG_ACTUAL, 6, false, actual_sig,
       "CiA 408-like regulator TPDO1: status word, actual pressure, set point echo");
LAYOUT(adc, PROTO_K_ADC, 8, false, adc_sig,
       "CiA 401-like ADC TPDO1: 3 INT16 samples, 2-bit channel map, counter");
LAYOUT(adc_fd, PROTO_K_ADC, 64, true, adc_fd_sig,
       "CiA 401-like ADC TPDO2, CAN FD: 28 INT16 samples, 2-bit channel map, counter");
LAYOUT(mode_cmd, PROTO_K_MODE_CMD, 8, false, mode_cmd_sig,
       "daemon RPDO1: mode command (target mode, law, optional pressure overrides)");
LAYOUT(target_cmd, PROTO_K_TARGET_CMD, 8, false, target_cmd_sig,
       "daemon RPDO2: frequency/amplitude target for AUTOVIBRATION");
LAYOUT(status_mode, PROTO_K_STATUS_MODE, 8, false, status_mode_sig,
       "daemon TPDO1: mode, state, fault bits");
LAYOUT(status_pressure, PROTO_K_STATUS_PRESSURE, 8, false, status_pressure_sig,
       "daemon TPDO2: estimated chamber pressures and supply set points");
LAYOUT(status_motion, PROTO_K_STATUS_MOTION, 8, false, status_motion_sig,
       "daemon TPDO3: measured frequency and amplitude per element");
LAYOUT(status_track, PROTO_K_STATUS_TRACK, 8, false, status_track_sig,
       "daemon TPDO4: tracking error and the reply to the last command");
LAYOUT(status_clock, PROTO_K_STATUS_CLOCK, 8, false, status_clock_sig,
       "daemon TPDO5: the ADC node's sample clock on the host's, and the estimate's staleness");

/* ---- frames ------------------------------------------------------------------ */

#define D    PROTO_NODE_DAEMON
#define R1   PROTO_NODE_REG1
#define R2   PROTO_NODE_REG2
#define A    PROTO_NODE_ADC
#define NONE PROTO_NODE_NONE

const struct proto_frame_def proto_frames[PROTO_F_COUNT] = {
	[PROTO_F_NMT] = { "NMT", 0x000, NONE, D, -1, &nmt, "daemon starts/stops nodes" },
	[PROTO_F_SYNC] = { "SYNC", 0x080, NONE, D, -1, &sync_frame, "optional; unused by default" },
	[PROTO_F_DAEMON_HB] = { "VIBROD_HB", 0x700, D, D, -1, &heartbeat, "daemon heartbeat" },
	[PROTO_F_REG1_HB] = { "REG1_HB", 0x700, R1, R1, 0, &heartbeat, "regulator 1 heartbeat" },
	[PROTO_F_REG2_HB] = { "REG2_HB", 0x700, R2, R2, 1, &heartbeat, "regulator 2 heartbeat" },
	[PROTO_F_ADC_HB] = { "ADC_HB", 0x700, A, A, -1, &heartbeat, "ADC node heartbeat" },
	[PROTO_F_DAEMON_EMCY] = { "VIBROD_EMCY", 0x080, D, D, -1, &emcy, "daemon emergency" },
	[PROTO_F_REG1_EMCY] = { "REG1_EMCY", 0x080, R1, R1, 0, &emcy, "regulator 1 emergency" },
	[PROTO_F_REG2_EMCY] = { "REG2_EMCY", 0x080, R2, R2, 1, &emcy, "regulator 2 emergency" },
	[PROTO_F_ADC_EMCY] = { "ADC_EMCY", 0x080, A, A, -1, &emcy, "ADC node emergency" },
	[PROTO_F_REG1_SETPOINT] = { "REG1_SETPOINT", 0x200, R1, D, 0, &reg_setpoint,
				    "set point for supply P1" },
	[PROTO_F_REG2_SETPOINT] = { "REG2_SETPOINT", 0x200, R2, D, 1, &reg_setpoint,
				    "set point for supply P2" },
	[PROTO_F_REG1_ACTUAL] = { "REG1_ACTUAL", 0x180, R1, R1, 0, &reg_actual,
				  "actual supply P1" },
	[PROTO_F_REG2_ACTUAL] = { "REG2_ACTUAL", 0x180, R2, R2, 1, &reg_actual,
				  "actual supply P2" },
	[PROTO_F_ADC_SAMPLES] = { "ADC_SAMPLES", 0x180, A, A, -1, &adc,
				  "accelerometer samples, classic CAN" },
	[PROTO_F_ADC_SAMPLES_FD] = { "ADC_SAMPLES_FD", 0x280, A, A, -1, &adc_fd,
				     "accelerometer samples, CAN FD" },
	[PROTO_F_MODE_CMD] = { "MODE_CMD", 0x200, D, PROTO_NODE_NONE, -1, &mode_cmd,
			       "from vibroctl or a host" },
	[PROTO_F_TARGET_CMD] = { "TARGET_CMD", 0x300, D, PROTO_NODE_NONE, -1, &target_cmd,
				 "from vibroctl or a host" },
	[PROTO_F_STATUS_MODE] = { "STATUS_MODE", 0x180, D, D, -1, &status_mode, "" },
	[PROTO_F_STATUS_PRESSURE] = { "STATUS_PRESSURE", 0x280, D, D, -1, &status_pressure, "" },
	[PROTO_F_STATUS_MOTION] = { "STATUS_MOTION", 0x380, D, D, -1, &status_motion, "" },
	[PROTO_F_STATUS_TRACK] = { "STATUS_TRACK", 0x480, D, D, -1, &status_track, "" },
	/* A fifth TPDO has no slot in CiA 301's predefined set: 0x680 + node
	 * lies between the SDO and heartbeat ranges, unused by them. */
	[PROTO_F_STATUS_CLOCK] = { "STATUS_CLOCK", 0x680, D, D, -1, &status_clock, "" },
};
