/* config_table.c — the one table of configuration keys.
 *
 * Parsing, validation, defaults, config/vibrod.conf.example and
 * docs/vibrod.conf.5 are all generated from it.  [rig] is not here: those keys
 * are model/model.h's parameter table.  Mode pressures are gauge Pa; the
 * paper gives supply ratios P/Pa (absolute), so a ratio R is (R - 1) * 1e5 Pa.
 */
#include "config/config.h"

#include <string.h>

#define OFF(field) offsetof(struct vibro_config, field)
#define KPA	   1e3

/* Pressures the regulators can reach, gauge: the protocol's 16-bit signal at
 * 100 Pa/LSB tops out near 6.5 MPa; nobody runs this rig above 1 MPa. */
#define P_MAX 1e6

#define NODE(name, idx, what)                                                                      \
	{                                                                                          \
		"nodes", name "_id", CONFIG_T_U8, "", 0, NULL, 1, 127, "CANopen node ID of " what, \
		    OFF(core.proto.node[idx]), CONFIG_F_HEX | CONFIG_F_PROTO                       \
	}
#define TIMEOUT(name, idx, what)                                                                   \
	{                                                                                          \
		"nodes", name "_timeout_ms", CONFIG_T_MS, "ms", 500, NULL, 10, 60000,              \
		    "heartbeat consumer timeout of " what                                          \
		    " (a few of its 100 ms producer periods)",                                     \
		    OFF(core.consumer_timeout_s[idx - PROTO_NODE_REG1]), 0                         \
	}
#define REQUIRED(name, idx, what)                                                                  \
	{                                                                                          \
		"nodes", name "_required", CONFIG_T_BOOL, "", 1, NULL, 0, 1,                       \
		    "READY waits for " what                                                        \
		    " and losing its heartbeat is a fault (false: only logged)",                   \
		    OFF(core.required[idx - PROTO_NODE_REG1]), 0                                   \
	}
#define SUPPLY(name, r, p1, p2, what)                                                              \
	{ "modes",                                                                                 \
	  name "_p1_pa",                                                                           \
	  CONFIG_T_F64,                                                                            \
	  "Pa",                                                                                    \
	  p1,                                                                                      \
	  NULL,                                                                                    \
	  0,                                                                                       \
	  P_MAX,                                                                                   \
	  "supply 1 (gauge) in " what,                                                             \
	  OFF(core.mode.supply_pa[r][0]),                                                          \
	  0 },                                                                                     \
	{                                                                                          \
		"modes", name "_p2_pa", CONFIG_T_F64, "Pa", p2, NULL, 0, P_MAX,                    \
		    "supply 2 (gauge) in " what, OFF(core.mode.supply_pa[r][1]), 0                 \
	}

#define COB(name, frame)                                                                           \
	{                                                                                          \
		"nodes", "cob_" name, CONFIG_T_U32, "", 0, NULL, 0, 0x7FF,                         \
		    "COB-ID of frame " #frame                                                      \
		    " (0: the CANopen default, function base + node ID)",                          \
		    OFF(core.proto.cob_id[PROTO_F_##frame]), CONFIG_F_HEX | CONFIG_F_PROTO         \
	}

static const struct config_key config_key_table[] = {
	/* [can] */
	{ "can", "interface", CONFIG_T_IFNAME, "", 0, "vcan0", 0, 0,
	  "CAN network interface (vibrod -i overrides it)", OFF(can.interface), 0 },
	{ "can", "fd", CONFIG_T_BOOL, "", 0, NULL, 0, 1,
	  "CAN FD frames (ADC sends 28 samples per frame); the interface must have FD on",
	  OFF(can.fd), 0 },
	{ "can", "bitrate", CONFIG_T_U32, "bit/s", 0, NULL, 0, 1000000,
	  "nominal bit rate set at start (needs CAP_NET_ADMIN); 0 = leave the interface as it is",
	  OFF(can.bitrate), 0 },
	{ "can", "data_bitrate", CONFIG_T_U32, "bit/s", 0, NULL, 0, 12000000,
	  "CAN FD data phase bit rate set at start (with fd and bitrate); 0 = leave as it is",
	  OFF(can.data_bitrate), 0 },
	{ "can", "restart_ms", CONFIG_T_U32, "ms", 0, NULL, 0, 60000,
	  "bus-off automatic restart delay set at start (needs CAP_NET_ADMIN); 0 = off",
	  OFF(can.restart_ms), 0 },
	{ "can", "rcvbuf", CONFIG_T_U32, "bytes", 2097152, NULL, 0, 67108864,
	  "socket receive buffer, about 3 s of the rig's frames so a delayed vibrod catches up "
	  "instead of losing them (SO_RCVBUFFORCE, else up to net.core.rmem_max); 0 = system "
	  "default",
	  OFF(can.rcvbuf), 0 },

	/* [nodes] */
	NODE("daemon", PROTO_NODE_DAEMON, "vibrod itself (heartbeat, EMCY, status)"),
	NODE("reg1", PROTO_NODE_REG1, "pressure regulator 1 (supply of chamber 1)"),
	NODE("reg2", PROTO_NODE_REG2, "pressure regulator 2 (supply of chamber 2)"),
	NODE("adc", PROTO_NODE_ADC, "the accelerometer ADC node"),
	{ "nodes", "heartbeat_ms", CONFIG_T_MS, "ms", 100, NULL, 10, 10000,
	  "period of vibrod's own heartbeat (the regulators vent when it stops)",
	  OFF(core.hb_period_s), 0 },
	{ "nodes", "setpoint_period_ms", CONFIG_T_MS, "ms", 20, NULL, 5, 500,
	  "set points are sent again this often, so the regulators see a live master",
	  OFF(core.setpoint_period_s), 0 },
	{ "nodes", "restart_hold_ms", CONFIG_T_MS, "ms", 500, NULL, 10, 60000,
	  "an NMT start goes to one node at most this often", OFF(core.restart_hold_s), 0 },
	{ "nodes", "reg_fresh_ms", CONFIG_T_MS, "ms", 500, NULL, 10, 60000,
	  "a regulator's actual pressure older than this is not used (vent check, tracking)",
	  OFF(core.reg_fresh_s), 0 },
	TIMEOUT("reg1", PROTO_NODE_REG1, "regulator 1"),
	TIMEOUT("reg2", PROTO_NODE_REG2, "regulator 2"),
	TIMEOUT("adc", PROTO_NODE_ADC, "the ADC node"),
	REQUIRED("reg1", PROTO_NODE_REG1, "regulator 1"),
	REQUIRED("reg2", PROTO_NODE_REG2, "regulator 2"),
	REQUIRED("adc", PROTO_NODE_ADC, "the ADC node"),
	{ "nodes", "pressure_scale", CONFIG_T_F64, "Pa/LSB", 0, NULL, 1e-3, 1e5,
	  "scale of every pressure signal on the bus (must match the regulators)",
	  OFF(core.proto.pressure_scale), CONFIG_F_PROTO },
	{ "nodes", "accel_scale", CONFIG_T_F64, "(m/s^2)/LSB", 0, NULL, 1e-6, 100,
	  "scale of the ADC samples (must match the ADC node)", OFF(core.proto.accel_scale),
	  CONFIG_F_PROTO },
	COB("nmt", NMT),
	COB("sync", SYNC),
	COB("daemon_hb", DAEMON_HB),
	COB("reg1_hb", REG1_HB),
	COB("reg2_hb", REG2_HB),
	COB("adc_hb", ADC_HB),
	COB("daemon_emcy", DAEMON_EMCY),
	COB("reg1_emcy", REG1_EMCY),
	COB("reg2_emcy", REG2_EMCY),
	COB("adc_emcy", ADC_EMCY),
	COB("reg1_setpoint", REG1_SETPOINT),
	COB("reg2_setpoint", REG2_SETPOINT),
	COB("reg1_actual", REG1_ACTUAL),
	COB("reg2_actual", REG2_ACTUAL),
	COB("adc_samples", ADC_SAMPLES),
	COB("adc_samples_fd", ADC_SAMPLES_FD),
	COB("mode_cmd", MODE_CMD),
	COB("target_cmd", TARGET_CMD),
	COB("status_mode", STATUS_MODE),
	COB("status_pressure", STATUS_PRESSURE),
	COB("status_motion", STATUS_MOTION),
	COB("status_track", STATUS_TRACK),

	/* [control] */
	{ "control", "tick_hz", CONFIG_T_U32, "Hz", 1000, NULL, 100, 10000,
	  "control tick rate: mode machine, ramps, supervision and status", OFF(control.tick_hz),
	  0 },
	{ "control", "safe_stop_timeout_s", CONFIG_T_F64, "s", 2, NULL, 0.1, 60,
	  "on stop, wait this long for both regulators to report 0 before exiting anyway",
	  OFF(core.safe_stop_timeout_s), 0 },
	{ "control", "status_period_ms", CONFIG_T_MS, "ms", 100, NULL, 1, 10000,
	  "period of the status frames and of the systemd STATUS= line (at least one tick)",
	  OFF(core.status_period_s), 0 },
	{ "control", "adc_rate_hz", CONFIG_T_F64, "Hz", 2000, NULL, 1000, 5000,
	  "expected ADC sample rate per channel (the observer's step)", OFF(core.est.fs), 0 },
	{ "control", "accel1_channel", CONFIG_T_I32, "", 0, NULL, -1, PROTO_ADC_CHANNELS - 1,
	  "ADC channel of the accelerometer on element 1; -1 = none (working body only)",
	  OFF(core.est.chan_elem[0]), 0 },
	{ "control", "accel2_channel", CONFIG_T_I32, "", 1, NULL, -1, PROTO_ADC_CHANNELS - 1,
	  "ADC channel of the accelerometer on element 2, the working body; -1 = none",
	  OFF(core.est.chan_elem[1]), 0 },
	{ "control", "observer", CONFIG_T_BOOL, "", 1, NULL, 0, 1,
	  "run the observer (false: no estimates and no measures, so no transition but the one "
	  "to IDLE can be confirmed)",
	  OFF(core.est.enabled), 0 },
	{ "control", "measures_period_ms", CONFIG_T_MS, "ms", 100, NULL, 10, 10000,
	  "the observer's measures (frequency, amplitude, regime) go to the mode machine this "
	  "often",
	  OFF(core.est.meas_period_s), 0 },
	{ "control", "observer_warmup_ms", CONFIG_T_MS, "ms", 1000, NULL, 0, 60000,
	  "no measures until this long after the first ADC sample (the filter settles)",
	  OFF(core.est.warmup_s), 0 },
	{ "control", "estimate_stale_ms", CONFIG_T_MS, "ms", EST_STALE_S * 1e3, NULL, 1, 1000,
	  "an estimate carried forward further than this from its newest sample is flagged stale",
	  OFF(core.est.stale_s), 0 },

	/* [realtime] */
	{ "realtime", "mlock", CONFIG_T_BOOL, "", 0, NULL, 0, 1,
	  "lock all memory (mlockall); one warning and go on when not permitted",
	  OFF(realtime.mlock), 0 },
	{ "realtime", "priority", CONFIG_T_I32, "", 0, NULL, 0, 99,
	  "SCHED_FIFO priority 1..99; 0 = normal scheduling; one warning when not permitted",
	  OFF(realtime.priority), 0 },

	/* [limits] */
	{ "limits", "reg1_max_pa", CONFIG_T_F64, "Pa", 0, NULL, 1 * KPA, P_MAX,
	  "highest set point sent to regulator 1 (gauge); commands above it are refused",
	  OFF(core.proto.sp_max[0]), CONFIG_F_PROTO },
	{ "limits", "reg2_max_pa", CONFIG_T_F64, "Pa", 0, NULL, 1 * KPA, P_MAX,
	  "highest set point sent to regulator 2 (gauge); commands above it are refused",
	  OFF(core.proto.sp_max[1]), CONFIG_F_PROTO },
	{ "limits", "pk1_max_pa", CONFIG_T_F64, "Pa", 900 * KPA, NULL, 1 * KPA, 2 * P_MAX,
	  "estimated chamber pressure P_k1 (gauge) above this: FAULT",
	  OFF(core.mode.overpressure_pa[0]), 0 },
	{ "limits", "pk2_max_pa", CONFIG_T_F64, "Pa", 900 * KPA, NULL, 1 * KPA, 2 * P_MAX,
	  "estimated chamber pressure P_k2 (gauge) above this: FAULT",
	  OFF(core.mode.overpressure_pa[1]), 0 },
	{ "limits", "track_tol_pa", CONFIG_T_F64, "Pa", 20 * KPA, NULL, 100, P_MAX,
	  "largest difference between a regulator's actual pressure and its set point that counts "
	  "as following",
	  OFF(core.mode.track_tol_pa), 0 },
	{ "limits", "track_time_s", CONFIG_T_F64, "s", 1, NULL, 0.01, 60,
	  "a regulator outside track_tol_pa for longer than this: FAULT",
	  OFF(core.mode.track_time_s), 0 },
	{ "limits", "adc_loss_max", CONFIG_T_F64, "", 0.2, NULL, 0.001, 1,
	  "fraction of the ADC samples lost (frame counter gaps, over the last second) above "
	  "which the observer is blind: FAULT outside IDLE; 1 = never",
	  OFF(core.adc_loss_max), 0 },
	{ "limits", "reject_rate_hz", CONFIG_T_F64, "1/s", 10, NULL, 0.1, 1000,
	  "refused commands per second answered with a status burst and logged; above it: "
	  "STATUS_TRACK alone, counted in the log",
	  OFF(core.reject_rate_hz), 0 },
	{ "limits", "vent_tol_pa", CONFIG_T_F64, "Pa", 5 * KPA, NULL, 100, 100 * KPA,
	  "a regulator whose actual pressure (gauge) is at most this counts as vented (safe stop, "
	  "IDLE); above the regulators' zero offset",
	  OFF(core.vent_tol_pa), 0 },
	{ "limits", "measures_timeout_s", CONFIG_T_F64, "s", 2, NULL, 0.1, 600,
	  "the observer's measures stopping this long outside IDLE (once they came): FAULT",
	  OFF(core.meas_timeout_s), 0 },

	/* [modes]: defaults from the paper's conditions (Section 4.4, Table 1
	 * row 1, Figure 15) as gauge Pa.  Checked with `vibro-plant map` on the
	 * default (calibrated row-1) rig, 2 s runs: 1.1/1.1 is air cushion,
	 * 1.6/2.0 harmonic at 16.3 Hz, 5/5 air cushion.  The non-harmonic and
	 * pulsating values are the paper's for its other geometries; the
	 * default rig cannot show them (lk1 == lk2), and the model as calibrated
	 * today shows air cushion there too, so take them from the map of your
	 * rig.  Idle is always 0/0. */
	SUPPLY("air_cushion", MODE_SUP_AIR_CUSHION, 10 * KPA, 10 * KPA,
	       "air cushion (P1 of Figure 15: lifted, below self-excitation)"),
	SUPPLY("autovibration_harmonic", MODE_SUP_HARMONIC, 60 * KPA, 100 * KPA,
	       "autovibration, harmonic law (paper: P/Pa 1.6 and 2.0)"),
	SUPPLY("autovibration_non_harmonic", MODE_SUP_NON_HARMONIC, 50 * KPA, 60 * KPA,
	       "autovibration, non-harmonic law (paper: P/Pa 1.5 and 1.6, needs lk1 != lk2)"),
	SUPPLY(
	    "pulsating", MODE_SUP_PULSATING, 0, 250 * KPA,
	    "pulsating law (paper: P1/Pa 1.0, P2/Pa above 3.0, rig lk1 10 mm, lk2 30 mm, 1.57 kg)"),
	SUPPLY("air_cushion_high", MODE_SUP_AIR_CUSHION_HIGH, 400 * KPA, 400 * KPA,
	       "air cushion at high pressure (P3 of Figure 15)"),
	{ "modes", "autovibration_law", CONFIG_T_LAW, "", 0, "harmonic", 0, 0,
	  "law of autovibration when a command or step names none: harmonic or non_harmonic",
	  OFF(core.mode.default_law), 0 },
	{ "modes", "ramp_pa_s", CONFIG_T_F64, "Pa/s", 200 * KPA, NULL, 1 * KPA, 10 * P_MAX,
	  "rate at which set points move between modes", OFF(core.mode.ramp_pa_s), 0 },
	{ "modes", "confirm_timeout_s", CONFIG_T_F64, "s", 8, NULL, 0.1, 600,
	  "time after a ramp for the observer to confirm the regime (then retry once, then FAULT)",
	  OFF(core.mode.confirm_timeout_s), 0 },
	{ "modes", "confirm_count", CONFIG_T_U32, "", 2, NULL, 1, 100,
	  "consecutive measures showing the target regime that confirm it",
	  OFF(core.mode.confirm_n), 0 },
	{ "modes", "regime_lost_s", CONFIG_T_F64, "s", 3, NULL, 0.2, 600,
	  "a confirmed regime that the observer contradicts this long is confirmed once more, "
	  "then FAULT",
	  OFF(core.mode.lost_s), 0 },

	/* [hold]: gains of the default (calibrated row-1) rig, measured on the
	 * model by tests/unit/test_hold_model.c (it prints them): dA/dp = 6e-8
	 * m/Pa at the harmonic 60/100 kPa; df/dp = -7e-6 Hz/Pa around 120/160
	 * kPa.  At the paper's 60/100 kPa the frequency sits on a flat top (0.1
	 * Hz over the +-25 % band): a frequency target needs the harmonic
	 * supplies on the slope and a wider band (docs/modes.md). */
	{ "hold", "band_frac", CONFIG_T_F64, "", 0.25, NULL, 0, 0.95,
	  "the hold keeps each supply within its regime value * (1 +- band_frac)",
	  OFF(core.mode.band_frac), 0 },
	{ "hold", "freq_gain_hz_pa", CONFIG_T_F64, "Hz/Pa", -7e-6, NULL, -1e-3, 1e-3,
	  "df/dp of the rig at the autovibration supplies (either sign, not 0; vibro-plant run)",
	  OFF(core.hold.freq_gain_hz_pa), 0 },
	{ "hold", "amp_gain_m_pa", CONFIG_T_F64, "m/Pa", 6e-8, NULL, -1e-3, 1e-3,
	  "dA/dp of the working body at the autovibration supplies (either sign, not 0)",
	  OFF(core.hold.amp_gain_m_pa), 0 },
	{ "hold", "tau_s", CONFIG_T_F64, "s", 3, NULL, 0.5, 600,
	  "closed-loop time constant; keep it many vibration periods and measures long",
	  OFF(core.hold.tau_s), 0 },
	{ "hold", "kp_frac", CONFIG_T_F64, "", 0.3, NULL, 0, 1,
	  "proportional gain as a fraction of 1/gain (below 1: a measure's delay cannot ring)",
	  OFF(core.hold.kp_frac), 0 },
	{ "hold", "rate_pa_s", CONFIG_T_F64, "Pa/s", 20 * KPA, NULL, 100, P_MAX,
	  "largest move of the supplies per second while holding", OFF(core.hold.rate_pa_s), 0 },
	{ "hold", "freq_tol_hz", CONFIG_T_F64, "Hz", 0.05, NULL, 0, 100,
	  "a frequency error below this counts as settled", OFF(core.hold.freq_tol_hz), 0 },
	{ "hold", "amp_tol_m", CONFIG_T_F64, "m", 1e-4, NULL, 0, 0.05,
	  "an amplitude error below this counts as settled", OFF(core.hold.amp_tol_m), 0 },
	{ "hold", "gap_max_s", CONFIG_T_F64, "s", 2, NULL, 0.1, 600,
	  "measures further apart than this (observer paused or starved) restart the loop's "
	  "clock instead of integrating over the gap",
	  OFF(core.hold.gap_max_s), 0 },

	/* [program] */
	{ "program", "step", CONFIG_T_STEP, "", 0, NULL, 0, 0,
	  "MODE[:LAW] DURATION|until_confirmed [freq=HZ] [amp=M]; one line per step, in order",
	  OFF(core.prog.step), CONFIG_F_REPEAT },
	{ "program", "loop", CONFIG_T_BOOL, "", 0, NULL, 0, 1,
	  "start again at the first step after the last one", OFF(core.prog.loop), 0 },
	{ "program", "autostart", CONFIG_T_BOOL, "", 0, NULL, 0, 1,
	  "run the program as soon as vibrod is ready (else on command)", OFF(core.prog.autostart),
	  0 },

	/* [record]: docs/vibrod.md, "Recording". */
	{ "record", "enabled", CONFIG_T_BOOL, "", 0, NULL, 0, 1,
	  "record every frame (candump log) and every tick (CSV) to dir", OFF(record.enabled), 0 },
	{ "record", "dir", CONFIG_T_PATH, "", 0, "", 0, 0,
	  "directory of the recordings; empty = $LOGS_DIRECTORY, else $STATE_DIRECTORY (the "
	  "unit's LogsDirectory=/StateDirectory=); vibrod --record-dir overrides it",
	  OFF(record.dir), 0 },
	{ "record", "rotate_mb", CONFIG_T_U32, "MiB", 64, NULL, 1, 4096,
	  "start new files when one reaches this size", OFF(record.rotate_mb), 0 },
	{ "record", "rotate_s", CONFIG_T_U32, "s", 3600, NULL, 10, 604800,
	  "start new files after this long", OFF(record.rotate_s), 0 },
	{ "record", "max_total_mb", CONFIG_T_U32, "MiB", 1024, NULL, 2, 1048576,
	  "delete the oldest recordings of this interface beyond this total",
	  OFF(record.max_total_mb), 0 },

	/* [metrics] */
	{ "metrics", "textfile_dir", CONFIG_T_PATH, "", 0, "", 0, 0,
	  "write vibrod_IFACE.prom here once a second for node_exporter's textfile collector "
	  "(--collector.textfile.directory); empty = no metrics",
	  OFF(metrics.textfile_dir), 0 },
};

#define NKEYS (sizeof(config_key_table) / sizeof(config_key_table[0]))

const char *const config_sections[] = { "can",	 "nodes", "control", "realtime", "limits",  "rig",
					"modes", "hold",  "program", "record",	 "metrics", NULL };

size_t config_key_count(void)
{
	return NKEYS;
}

const struct config_key *config_key_at(size_t i)
{
	return i < NKEYS ? &config_key_table[i] : NULL;
}

const struct config_key *config_key_find(const char *section, const char *key)
{
	for (size_t i = 0; i < NKEYS; i++)
		if (strcmp(config_key_table[i].section, section) == 0 &&
		    strcmp(config_key_table[i].key, key) == 0)
			return &config_key_table[i];
	return NULL;
}
