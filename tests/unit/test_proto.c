/* test_proto.c — the codec: COB-IDs, byte layout, round trips at the limits,
 * clamping, every class of bad input, config checks, candump lines, output. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "gen/gen.h"
#include "protocol/proto.h"
#include "tests/unit/proto_test_util.h"

static struct proto_config cfg;

static int setup(void **state)
{
	(void)state;
	proto_config_default(&cfg);
	return 0;
}

static void test_default_cob_ids(void **state)
{
	(void)state;
	static const uint32_t want[PROTO_F_COUNT] = {
		[PROTO_F_NMT] = 0x000,		 [PROTO_F_SYNC] = 0x080,
		[PROTO_F_DAEMON_HB] = 0x701,	 [PROTO_F_REG1_HB] = 0x710,
		[PROTO_F_REG2_HB] = 0x711,	 [PROTO_F_ADC_HB] = 0x720,
		[PROTO_F_DAEMON_EMCY] = 0x081,	 [PROTO_F_REG1_EMCY] = 0x090,
		[PROTO_F_REG2_EMCY] = 0x091,	 [PROTO_F_ADC_EMCY] = 0x0A0,
		[PROTO_F_REG1_SETPOINT] = 0x210, [PROTO_F_REG2_SETPOINT] = 0x211,
		[PROTO_F_REG1_ACTUAL] = 0x190,	 [PROTO_F_REG2_ACTUAL] = 0x191,
		[PROTO_F_ADC_SAMPLES] = 0x1A0,	 [PROTO_F_ADC_SAMPLES_FD] = 0x2A0,
		[PROTO_F_MODE_CMD] = 0x201,	 [PROTO_F_TARGET_CMD] = 0x301,
		[PROTO_F_STATUS_MODE] = 0x181,	 [PROTO_F_STATUS_PRESSURE] = 0x281,
		[PROTO_F_STATUS_MOTION] = 0x381, [PROTO_F_STATUS_TRACK] = 0x481,
		[PROTO_F_STATUS_CLOCK] = 0x681,
	};
	for (unsigned f = 0; f < PROTO_F_COUNT; f++)
		assert_int_equal(proto_cob_id(&cfg, (enum proto_frame)f), want[f]);
	char why[200];
	assert_int_equal(proto_config_check(&cfg, why, sizeof(why)), PROTO_OK);
}

/* Byte-level expectations written by hand from docs/protocol.md, so that a
 * change of the table that is not a change of the documented layout fails. */
static void test_byte_layout(void **state)
{
	(void)state;
	struct canfd_frame f;
	struct proto_reg_setpoint sp = { .control = PROTO_CW_ENABLE, .setpoint_pa = 60000 };
	assert_int_equal(proto_encode(&cfg, PROTO_F_REG1_SETPOINT, &sp, &f), PROTO_OK);
	const uint8_t sp_bytes[] = { 0x01, 0x00, 0x58, 0x02 };
	assert_int_equal(f.can_id, 0x210);
	assert_int_equal(f.len, 4);
	assert_memory_equal(f.data, sp_bytes, 4);

	struct proto_mode_cmd mc = { .seq = 7,
				     .cmd = PROTO_CMD_SET_MODE,
				     .mode = PROTO_MODE_AUTOVIBRATION,
				     .law = PROTO_LAW_NON_HARMONIC,
				     .p1_valid = true,
				     .p1_pa = 60000,
				     .p2_pa = -100 /* clamped to 0 */ };
	assert_int_equal(proto_encode(&cfg, PROTO_F_MODE_CMD, &mc, &f), PROTO_CLAMPED);
	const uint8_t mc_bytes[] = { 0x07, 0x01, 0x02, 0x12, 0x58, 0x02, 0x00, 0x00 };
	assert_memory_equal(f.data, mc_bytes, 8);

	struct proto_adc adc = { .seq = 0xAB,
				 .chan = { 0, 1, 2 },
				 .accel = { 0.02, -0.04, 655.34 } };
	assert_int_equal(proto_encode(&cfg, PROTO_F_ADC_SAMPLES, &adc, &f), PROTO_OK);
	const uint8_t adc_bytes[] = { 0xAB, 0x24, 0x01, 0x00, 0xFE, 0xFF, 0xFF, 0x7F };
	assert_memory_equal(f.data, adc_bytes, 8);

	struct proto_status_mode sm = { .mode = PROTO_MODE_FAULT,
					.target_mode = PROTO_MODE_IDLE,
					.law = PROTO_LAW_HARMONIC,
					.state = PROTO_STATE_CONFIRMED,
					.last_seq = 9,
					.faults = PROTO_FAULT_HB_REG2 | PROTO_FAULT_BUS_OFF };
	assert_int_equal(proto_encode(&cfg, PROTO_F_STATUS_MODE, &sm, &f), PROTO_OK);
	const uint8_t sm_bytes[] = { 0x06, 0x00, 0x31, 0x09, 0x22, 0x00, 0x00, 0x00 };
	assert_int_equal(f.can_id, 0x181);
	assert_memory_equal(f.data, sm_bytes, 8);

	struct proto_heartbeat hb = { PROTO_HB_OPERATIONAL };
	assert_int_equal(proto_encode(&cfg, PROTO_F_DAEMON_HB, &hb, &f), PROTO_OK);
	assert_int_equal(f.can_id, 0x701);
	assert_int_equal(f.len, 1);
	assert_int_equal(f.data[0], 0x05);

	struct proto_nmt nmt = { PROTO_NMT_START, 0x10 };
	assert_int_equal(proto_encode(&cfg, PROTO_F_NMT, &nmt, &f), PROTO_OK);
	assert_int_equal(f.can_id, 0);
	assert_int_equal(f.data[0], 1);
	assert_int_equal(f.data[1], 0x10);
}

static int64_t pick_limit(const struct proto_config *c, enum proto_frame f,
			  const struct proto_signal *s, unsigned k, void *ctx)
{
	(void)k;
	return tu_limit(c, f, s, *(int *)ctx);
}

/* Every frame with every signal at its lower, then its upper limit: decodes,
 * and encodes back to the same bytes; the struct round trip is exact too. */
static void test_roundtrip_limits(void **state)
{
	(void)state;
	for (int which = 0; which < 2; which++) {
		for (unsigned fi = 0; fi < PROTO_F_COUNT; fi++) {
			enum proto_frame f = (enum proto_frame)fi;
			struct canfd_frame in, out, again;
			tu_build(&cfg, f, pick_limit, &which, &in);
			struct proto_event ev, ev2;
			bool fd = proto_frames[f].layout->fd;
			int rc = proto_decode_as(&cfg, f, &in, fd, &ev.u, &ev);
			if (rc != PROTO_OK)
				fail_msg("%s limit %d: decode %s", proto_frames[f].name, which,
					 proto_strerror(rc));
			assert_int_equal(ev.frame, f);
			assert_int_equal(proto_encode(&cfg, f, &ev.u, &out), PROTO_OK);
			assert_true(tu_same_frame(&in, &out));
			assert_int_equal(proto_decode_as(&cfg, f, &out, fd, &ev2.u, &ev2),
					 PROTO_OK);
			assert_int_equal(proto_encode(&cfg, f, &ev2.u, &again), PROTO_OK);
			assert_true(tu_same_frame(&out, &again));
		}
	}
}

static void test_roundtrip_values(void **state)
{
	(void)state;
	struct canfd_frame f;
	struct proto_event ev;
	struct proto_status_pressure sp = { 12300, -3200, 800000, 0 };
	assert_int_equal(proto_encode(&cfg, PROTO_F_STATUS_PRESSURE, &sp, &f), PROTO_OK);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_int_equal(ev.kind, PROTO_K_STATUS_PRESSURE);
	assert_true(ev.u.status_pressure.pk1_pa == 12300 && ev.u.status_pressure.pk2_pa == -3200);
	assert_true(ev.u.status_pressure.p1_set_pa == 800000);

	struct proto_status_motion mo = { 19.29, 15.59, 4.48e-3, 8.81e-3 };
	assert_int_equal(proto_encode(&cfg, PROTO_F_STATUS_MOTION, &mo, &f), PROTO_OK);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_true(fabs(ev.u.status_motion.f1_hz - 19.29) < 0.006);
	assert_true(fabs(ev.u.status_motion.a2_m - 8.81e-3) < 1.1e-7);

	struct proto_target_cmd tc = {
		.seq = 3, .freq_valid = true, .chamber = 2, .freq_hz = 16.74, .amp_m = 3.03e-5
	};
	assert_int_equal(proto_encode(&cfg, PROTO_F_TARGET_CMD, &tc, &f), PROTO_OK);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_int_equal(ev.kind, PROTO_K_TARGET_CMD);
	assert_true(ev.u.target_cmd.freq_valid && !ev.u.target_cmd.amp_valid);
	assert_int_equal(ev.u.target_cmd.chamber, 2);
	assert_true(fabs(ev.u.target_cmd.amp_m - 3.03e-5) < 1e-8);

	struct proto_adc a;
	memset(&a, 0, sizeof(a));
	for (unsigned i = 0; i < PROTO_ADC_FD_N; i++) {
		a.chan[i] = (uint8_t)(i & 1);
		a.accel[i] = (double)i * 1.5 - 20;
	}
	assert_int_equal(proto_encode(&cfg, PROTO_F_ADC_SAMPLES_FD, &a, &f), PROTO_OK);
	assert_int_equal(f.len, 64);
	assert_int_equal(proto_decode(&cfg, &f, true, &ev), PROTO_OK);
	assert_int_equal(ev.u.adc.n, PROTO_ADC_FD_N);
	assert_int_equal(ev.u.adc.chan[27], 1);
	assert_true(fabs(ev.u.adc.accel[27] - (27 * 1.5 - 20)) < 0.011);
	assert_int_equal(ev.node, PROTO_NODE_ADC);
}

static void test_clamp(void **state)
{
	(void)state;
	struct canfd_frame f;
	struct proto_event ev;
	struct proto_reg_setpoint sp = { PROTO_CW_ENABLE, 900000 };
	assert_int_equal(proto_encode(&cfg, PROTO_F_REG2_SETPOINT, &sp, &f), PROTO_CLAMPED);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_true(ev.u.setpoint.setpoint_pa == 800000);
	sp.setpoint_pa = -1;
	assert_int_equal(proto_encode(&cfg, PROTO_F_REG2_SETPOINT, &sp, &f), PROTO_CLAMPED);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_true(ev.u.setpoint.setpoint_pa == 0);

	/* per-regulator limits come from the config */
	cfg.sp_max[1] = 300000;
	sp.setpoint_pa = 350000;
	assert_int_equal(proto_encode(&cfg, PROTO_F_REG1_SETPOINT, &sp, &f), PROTO_OK);
	assert_int_equal(proto_encode(&cfg, PROTO_F_REG2_SETPOINT, &sp, &f), PROTO_CLAMPED);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_true(ev.u.setpoint.setpoint_pa == 300000);

	sp.setpoint_pa = NAN;
	assert_int_equal(proto_encode(&cfg, PROTO_F_REG1_SETPOINT, &sp, &f), PROTO_E_RANGE);

	/* measured values saturate at INT16 */
	struct proto_status_pressure pr = { 5e6, -5e6, 0, 0 };
	assert_int_equal(proto_encode(&cfg, PROTO_F_STATUS_PRESSURE, &pr, &f), PROTO_CLAMPED);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_true(ev.u.status_pressure.pk1_pa == 3276700 &&
		    ev.u.status_pressure.pk2_pa == -3276800);

	/* strict signals refuse instead of clamping */
	struct proto_mode_cmd mc = { .seq = 1, .cmd = PROTO_CMD_SET_MODE, .mode = 5 };
	assert_int_equal(proto_encode(&cfg, PROTO_F_MODE_CMD, &mc, &f), PROTO_E_RANGE);
	mc.mode = 0;
	mc.cmd = 4; /* not SET_MODE, RESET or PROGRAM */
	assert_int_equal(proto_encode(&cfg, PROTO_F_MODE_CMD, &mc, &f), PROTO_E_RANGE);
	struct proto_reg_setpoint bad_cw = { 0x0004, 0 };
	assert_int_equal(proto_encode(&cfg, PROTO_F_REG1_SETPOINT, &bad_cw, &f), PROTO_E_RANGE);
	assert_int_equal(proto_encode(&cfg, PROTO_F_COUNT, &sp, &f), PROTO_E_ARG);
}

static struct canfd_frame classic(uint32_t id, uint8_t len, const uint8_t *data)
{
	struct canfd_frame f;
	memset(&f, 0, sizeof(f));
	f.can_id = id;
	f.len = len;
	if (data)
		memcpy(f.data, data, len > 64 ? 64 : len);
	return f;
}

static void test_bad_id_and_node(void **state)
{
	(void)state;
	struct proto_event ev;
	struct canfd_frame f = classic(0x123, 2, NULL);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_ID);
	assert_int_equal(ev.frame, PROTO_F_NONE);
	/* TPDO3 of a node we know is not part of the protocol: unknown ID */
	f = classic(0x390, 8, NULL);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_ID);
	/* TPDO1 / heartbeat of a node we do not know: wrong node */
	f = classic(0x195, 6, NULL);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_NODE);
	f = classic(0x77F, 1, NULL);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_NODE);
	/* decoding as a given frame: same function, another node */
	uint8_t act[6] = { 0 };
	f = classic(0x191, 6, act);
	assert_int_equal(proto_decode_as(&cfg, PROTO_F_REG1_ACTUAL, &f, false, NULL, &ev),
			 PROTO_E_NODE);
	assert_int_equal(proto_decode_as(&cfg, PROTO_F_STATUS_MODE, &f, false, NULL, &ev),
			 PROTO_E_NODE);
	assert_int_equal(proto_decode_as(&cfg, PROTO_F_MODE_CMD, &f, false, NULL, &ev), PROTO_E_ID);
	assert_int_equal(proto_decode_as(&cfg, PROTO_F_REG2_ACTUAL, &f, false, NULL, &ev),
			 PROTO_OK);
	/* NMT addressed to a node that is not ours */
	uint8_t nmt[2] = { PROTO_NMT_START, 0x05 };
	f = classic(0x000, 2, nmt);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_NODE);
	nmt[1] = 0;
	f = classic(0x000, 2, nmt);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_int_equal(ev.u.nmt.cs, PROTO_NMT_START);
	/* a changed node ID moves the frame */
	cfg.node[PROTO_NODE_REG1] = 0x15;
	f = classic(0x195, 6, act);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_int_equal(ev.frame, PROTO_F_REG1_ACTUAL);
	f = classic(0x190, 6, act);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_NODE);
	/* and a COB-ID override moves it again */
	cfg.cob_id[PROTO_F_REG1_ACTUAL] = 0x3F0;
	f = classic(0x3F0, 6, act);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	assert_int_equal(ev.frame, PROTO_F_REG1_ACTUAL);
}

static void test_bad_length(void **state)
{
	(void)state;
	for (unsigned fi = 0; fi < PROTO_F_COUNT; fi++) {
		enum proto_frame f = (enum proto_frame)fi;
		const struct proto_layout *l = proto_frames[f].layout;
		int which = 0;
		struct canfd_frame fr;
		struct proto_event ev;
		tu_build(&cfg, f, pick_limit, &which, &fr);
		if (l->len > 0) {
			fr.len = (uint8_t)(l->len - 1);
			assert_int_equal(proto_decode(&cfg, &fr, l->fd, &ev), PROTO_E_LEN);
			assert_int_equal(ev.frame, f);
			assert_int_equal(ev.bad_raw, l->len);
		}
		fr.len = (uint8_t)(l->len + 1);
		assert_int_equal(proto_decode(&cfg, &fr, l->fd, &ev), PROTO_E_LEN);
		fr.len = 255; /* garbage length is not trusted either */
		assert_int_equal(proto_decode(&cfg, &fr, l->fd, &ev), PROTO_E_LEN);
	}
	/* a classic frame whose DLC claims more than 8 bytes */
	struct can_frame c;
	memset(&c, 0, sizeof(c));
	c.can_id = 0x181;
	c.len = 15;
	struct proto_event ev;
	assert_int_equal(proto_decode_can(&cfg, &c, &ev), PROTO_E_LEN);
	c.len = 8;
	assert_int_equal(proto_decode_can(&cfg, &c, &ev), PROTO_OK);
}

static void test_bad_range(void **state)
{
	(void)state;
	struct proto_event ev;
	uint8_t sm[8] = { 8, 0, 0, 0, 0, 0, 0, 0 }; /* mode 8 does not exist */
	struct canfd_frame f = classic(0x181, 8, sm);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_RANGE);
	assert_int_equal(ev.frame, PROTO_F_STATUS_MODE);
	assert_int_equal(ev.bad_signal, 0);
	assert_int_equal(ev.bad_raw, 8);
	uint8_t mc[8] = {
		1, PROTO_CMD_SET_MODE, 5, 0, 0, 0, 0, 0
	}; /* RAMPING is not commandable */
	f = classic(0x201, 8, mc);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_RANGE);
	assert_int_equal(ev.kind, PROTO_K_MODE_CMD); /* the daemon can still reply */
	mc[2] = 2;
	mc[3] = 3; /* law 3 */
	f = classic(0x201, 8, mc);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_RANGE);
	uint8_t hb[1] = { 0x03 };
	f = classic(0x710, 1, hb);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_RANGE);
	uint8_t sp[4] = { 0x01, 0x00, 0x41, 0x1F }; /* 8001 * 100 Pa > 800 kPa */
	f = classic(0x210, 4, sp);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_RANGE);
	sp[2] = 0x40; /* 8000: exactly the limit */
	f = classic(0x210, 4, sp);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	uint8_t neg[4] = { 0x01, 0x00, 0xFF, 0xFF }; /* -100 Pa */
	f = classic(0x210, 4, neg);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_RANGE);
	char why[200];
	proto_describe_error(&cfg, &ev, PROTO_E_RANGE, why, sizeof(why));
	assert_non_null(strstr(why, "REG1_SETPOINT"));
	assert_non_null(strstr(why, "setpoint"));
}

static void test_bad_reserved_and_format(void **state)
{
	(void)state;
	struct proto_event ev;
	uint8_t adc[8] = { 0, 0xC0, 0, 0, 0, 0, 0, 0 }; /* bits 14-15 reserved */
	struct canfd_frame f = classic(0x1A0, 8, adc);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_RESERVED);
	uint8_t sp[4] = { 0x08, 0x00, 0x00, 0x00 }; /* control word bit 3 undefined */
	f = classic(0x210, 4, sp);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_RESERVED);
	uint8_t mc[8] = { 1, 1, 0, 0x40, 0, 0, 0, 0 }; /* MODE_CMD bit 30 */
	f = classic(0x201, 8, mc);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_RESERVED);

	uint8_t hb[1] = { 5 };
	f = classic(0x710, 1, hb);
	f.can_id |= CAN_RTR_FLAG;
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_FORMAT);
	f.can_id = 0x710 | CAN_EFF_FLAG;
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_FORMAT);
	f.can_id = CAN_ERR_FLAG | 0x40;
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_FORMAT);
	f.can_id = 0x710;
	assert_int_equal(proto_decode(&cfg, &f, true, &ev), PROTO_E_FORMAT); /* classic as FD */
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_OK);
	f = classic(0x2A0, 64, NULL);
	assert_int_equal(proto_decode(&cfg, &f, false, &ev), PROTO_E_FORMAT); /* FD as classic */
	assert_int_equal(proto_decode(&cfg, &f, true, &ev), PROTO_OK);
	assert_int_equal(proto_decode(&cfg, NULL, true, &ev), PROTO_E_ARG);
}

static void test_config_check(void **state)
{
	(void)state;
	char why[200];
	struct proto_config c;
	proto_config_default(&c);
	c.node[PROTO_NODE_REG2] = c.node[PROTO_NODE_REG1];
	assert_int_equal(proto_config_check(&c, why, sizeof(why)), PROTO_E_CONFIG);
	assert_non_null(strstr(why, "REG1"));
	proto_config_default(&c);
	c.node[PROTO_NODE_ADC] = 0;
	assert_int_equal(proto_config_check(&c, why, sizeof(why)), PROTO_E_CONFIG);
	c.node[PROTO_NODE_ADC] = 128;
	assert_int_equal(proto_config_check(&c, why, sizeof(why)), PROTO_E_CONFIG);
	proto_config_default(&c);
	c.cob_id[PROTO_F_STATUS_TRACK] = 0x181;
	assert_int_equal(proto_config_check(&c, why, sizeof(why)), PROTO_E_CONFIG);
	assert_non_null(strstr(why, "STATUS_MODE"));
	c.cob_id[PROTO_F_STATUS_TRACK] = 0x800;
	assert_int_equal(proto_config_check(&c, why, sizeof(why)), PROTO_E_CONFIG);
	proto_config_default(&c);
	c.pressure_scale = 0;
	assert_int_equal(proto_config_check(&c, why, sizeof(why)), PROTO_E_CONFIG);
	proto_config_default(&c);
	c.sp_max[0] = 4e6; /* does not fit INT16 at 100 Pa/LSB */
	assert_int_equal(proto_config_check(&c, why, sizeof(why)), PROTO_E_CONFIG);
	proto_config_default(&c);
	c.sp_min[1] = 1000;
	c.sp_max[1] = 500;
	assert_int_equal(proto_config_check(&c, why, sizeof(why)), PROTO_E_CONFIG);
	proto_config_default(&c);
	c.pressure_scale = 50;
	assert_int_equal(proto_config_check(&c, why, sizeof(why)), PROTO_OK);
	/* a different scaling changes the encoding */
	struct canfd_frame f;
	struct proto_reg_setpoint sp = { 0, 60000 };
	assert_int_equal(proto_encode(&c, PROTO_F_REG1_SETPOINT, &sp, &f), PROTO_OK);
	assert_int_equal(f.data[2] | f.data[3] << 8, 1200);
}

static void test_candump_parse(void **state)
{
	(void)state;
	struct proto_candump r;
	const char *why = NULL;
	assert_int_equal(proto_candump_parse("(1735270496.916858) can0 110#00112233\n", &r, &why),
			 PROTO_OK);
	assert_true(r.has_time);
	assert_true(r.sec == 1735270496 && r.usec == 916858);
	assert_string_equal(r.iface, "can0");
	assert_int_equal(r.frame.can_id, 0x110);
	assert_int_equal(r.frame.len, 4);
	assert_int_equal(r.frame.data[3], 0x33);
	assert_false(r.fd);

	assert_int_equal(proto_candump_parse("(0000000001.000001) vcan0 2A0##1DEADBEEF", &r, &why),
			 PROTO_OK);
	assert_true(r.fd);
	assert_int_equal(r.frame.flags, 1);
	assert_int_equal(r.frame.len, 4);

	assert_int_equal(proto_candump_parse("181#R", &r, &why), PROTO_OK);
	assert_true(r.frame.can_id & CAN_RTR_FLAG);
	assert_int_equal(proto_candump_parse("12345678#11.22", &r, &why), PROTO_OK);
	assert_int_equal(r.frame.can_id, 0x12345678 | CAN_EFF_FLAG);
	assert_int_equal(r.frame.len, 2);
	/* parse_canframe()'s rules: an error frame is 8 digits with bit 29, no
	 * EFF flag; "R8_X" is a remote frame with a raw DLC; one '.' may
	 * precede each byte */
	assert_int_equal(proto_candump_parse("20000004#0000080000000000", &r, &why), PROTO_OK);
	assert_int_equal(r.frame.can_id, CAN_ERR_FLAG | 4);
	assert_int_equal(r.frame.len, 8);
	assert_int_equal(proto_candump_parse("7A1#r8_E", &r, &why), PROTO_OK);
	assert_int_equal(r.frame.can_id, 0x7A1 | CAN_RTR_FLAG);
	assert_int_equal(r.frame.len, 8);
	assert_int_equal(r.len8_dlc, 14);
	assert_int_equal(proto_candump_parse("1FFFFFFF#.11.22.", &r, &why), PROTO_OK);
	assert_int_equal(r.frame.can_id, CAN_EFF_MASK | CAN_EFF_FLAG);
	assert_int_equal(r.frame.len, 2);
	assert_int_equal(proto_candump_parse("7FF##F", &r, &why), PROTO_OK);
	assert_int_equal(r.frame.flags, 0xF);
	assert_int_equal(proto_candump_parse("   ", &r, &why), PROTO_SKIP);
	assert_int_equal(proto_candump_parse("# comment", &r, &why), PROTO_SKIP);

	const char *bad[] = { "(12.5 can0 123#00", "can0 1234#00", "can0 123#0",
			      "can0 123#001122334455667788", "can0 123##",
			      "can0 123##1001122334455667788", "can0 123#00 trailing",
			      "averyveryverylongifname 123#00", "(x) c 1#",
			      /* what candump never writes, or parse_canframe() refuses */
			      "800#00", "FFF#", "720002A0##03FE105EB14", "71114C14#.10",
			      "C0000123#", "80000123#11", "40000123#R", "20000004#R", "20000004##1",
			      "12345#00", "123#11..22", "123#..11", "123#R9", "123#R8_3",
			      "123#R7_9", "123#11_9", "123#0011223344556677_8", "123##G00" };
	for (unsigned i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		why = NULL;
		if (proto_candump_parse(bad[i], &r, &why) != PROTO_E_SYNTAX)
			fail_msg("accepted bad candump line '%s'", bad[i]);
		assert_non_null(why);
	}
}

static void test_candump_format(void **state)
{
	(void)state;
	const char *lines[] = { "(1735270496.916858) can0 110#00112233",
				"(0000000001.000001) vcan0 2A0##1DEADBEEF",
				"vcan0 181#R",
				"123#",
				"12345678#AA",
				"201#0102030405060708_C",
				"20000004#0000080000000000",
				"7A1#R8_E",
				"7FF##F" };
	for (unsigned i = 0; i < sizeof(lines) / sizeof(lines[0]); i++) {
		struct proto_candump r;
		char buf[256];
		assert_int_equal(proto_candump_parse(lines[i], &r, NULL), PROTO_OK);
		assert_true(proto_candump_format(&r, buf, sizeof(buf)) > 0);
		assert_string_equal(buf, lines[i]);
	}
	struct proto_candump r;
	char tiny[8];
	assert_int_equal(proto_candump_parse(lines[0], &r, NULL), PROTO_OK);
	assert_true(proto_candump_format(&r, tiny, sizeof(tiny)) < 0);
	/* records no line can carry are refused, not written as another frame */
	struct proto_candump bad[10];
	memset(bad, 0, sizeof(bad));
	bad[0].frame.can_id = 0x800;				      /* SFF above 7FF */
	bad[1].frame.can_id = CAN_ERR_FLAG | CAN_RTR_FLAG | 4;	      /* RTR error frame */
	bad[2].frame.can_id = CAN_ERR_FLAG | 4, bad[2].fd = true;     /* FD error frame */
	bad[3].frame.can_id = CAN_ERR_FLAG | CAN_EFF_FLAG | 4;	      /* both */
	bad[4].frame.can_id = 0x123 | CAN_RTR_FLAG, bad[4].fd = true; /* FD remote */
	bad[5].frame.can_id = 0x123, bad[5].fd = true, bad[5].frame.flags = 0x10;
	bad[6].frame.can_id = 0x123, bad[6].frame.len = 9;     /* classic 9 bytes */
	bad[7].frame.can_id = 0x123, bad[7].len8_dlc = 9;      /* DLC 9 with 0 bytes */
	bad[8].has_time = true, bad[8].usec = 1000000;	       /* not a fraction */
	snprintf(bad[9].iface, sizeof(bad[9].iface), "can 0"); /* two words */
	for (unsigned i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		char buf[256];
		if (proto_candump_format(&bad[i], buf, sizeof(buf)) >= 0)
			fail_msg("record %u was written as '%s'", i, buf);
	}
}

static void test_format(void **state)
{
	(void)state;
	struct canfd_frame f;
	char buf[2048];
	struct proto_status_mode sm = { .mode = PROTO_MODE_AUTOVIBRATION,
					.target_mode = PROTO_MODE_AUTOVIBRATION,
					.law = PROTO_LAW_HARMONIC,
					.faults = PROTO_FAULT_OBSERVER };
	assert_int_equal(proto_encode(&cfg, PROTO_F_STATUS_MODE, &sm, &f), PROTO_OK);
	assert_int_equal(proto_format_frame(&cfg, &f, false, false, buf, sizeof(buf)), PROTO_OK);
	assert_non_null(strstr(buf, "STATUS_MODE"));
	assert_non_null(strstr(buf, "mode=AUTOVIBRATION"));
	assert_non_null(strstr(buf, "law=harmonic"));
	assert_non_null(strstr(buf, "observer"));
	assert_int_equal(proto_format_frame(&cfg, &f, false, true, buf, sizeof(buf)), PROTO_OK);
	assert_non_null(strstr(buf, "\"mode\":2"));
	assert_non_null(strstr(buf, "\"faults\":\"observer\""));
	f.len = 3;
	assert_int_equal(proto_format_frame(&cfg, &f, false, false, buf, sizeof(buf)), PROTO_E_LEN);
	assert_non_null(strstr(buf, "length 3, expected 8"));
	/* truncation keeps the string terminated */
	char small[10];
	f.len = 8;
	assert_int_equal(proto_format_frame(&cfg, &f, false, false, small, sizeof(small)),
			 PROTO_OK);
	assert_int_equal(strlen(small), sizeof(small) - 1);
}

struct textbuf {
	char *p;
	size_t n, off;
};
static void sink(void *ctx, const char *t)
{
	struct textbuf *b = ctx;
	size_t l = strlen(t);
	if (b->off + l < b->n) {
		memcpy(b->p + b->off, t, l + 1);
		b->off += l;
	}
}

static void test_generators(void **state)
{
	(void)state;
	static char big[200000];
	struct textbuf b = { big, sizeof(big), 0 };
	big[0] = 0;
	gen_dbc(&cfg, sink, &b);
	assert_non_null(strstr(big, "BO_ 400 REG1_ACTUAL: 6 REG1"));
	assert_non_null(strstr(big, " SG_ setpoint : 16|16@1- (100,0) [0|800000] \"Pa\" REG1"));
	assert_non_null(strstr(big, "BO_ 672 ADC_SAMPLES_FD: 64 ADC"));
	assert_non_null(strstr(big, "BA_ \"VFrameFormat\" BO_ 672 14;"));
	assert_non_null(strstr(big, "VAL_ 513 mode 0 \"IDLE\""));
	b.off = 0;
	gen_protocol_md(&cfg, sink, &b);
	assert_non_null(strstr(big, "| REG1_SETPOINT | 0x210 |"));
	assert_non_null(strstr(big, "### STATUS_TRACK (0x481, 8 bytes)"));
}

/* Sample frames (used by docs and the canmatrix cross-check) are all valid. */
static void test_sample_frames(void **state)
{
	(void)state;
	for (unsigned fi = 0; fi < PROTO_F_COUNT; fi++)
		for (unsigned v = 0; v < 50; v++) {
			struct canfd_frame f, back;
			struct proto_event ev;
			assert_int_equal(proto_sample_frame(&cfg, (enum proto_frame)fi, v, &f),
					 PROTO_OK);
			int rc = proto_decode(&cfg, &f, proto_frames[fi].layout->fd, &ev);
			if (rc != PROTO_OK)
				fail_msg("sample %u of %s does not decode: %s", v,
					 proto_frames[fi].name, proto_strerror(rc));
			assert_int_equal(ev.frame, (enum proto_frame)fi);
			assert_int_equal(proto_encode(&cfg, ev.frame, &ev.u, &back), PROTO_OK);
			assert_true(tu_same_frame(&f, &back));
		}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_default_cob_ids, setup),
		cmocka_unit_test_setup(test_byte_layout, setup),
		cmocka_unit_test_setup(test_roundtrip_limits, setup),
		cmocka_unit_test_setup(test_roundtrip_values, setup),
		cmocka_unit_test_setup(test_clamp, setup),
		cmocka_unit_test_setup(test_bad_id_and_node, setup),
		cmocka_unit_test_setup(test_bad_length, setup),
		cmocka_unit_test_setup(test_bad_range, setup),
		cmocka_unit_test_setup(test_bad_reserved_and_format, setup),
		cmocka_unit_test_setup(test_config_check, setup),
		cmocka_unit_test_setup(test_candump_parse, setup),
		cmocka_unit_test_setup(test_candump_format, setup),
		cmocka_unit_test_setup(test_format, setup),
		cmocka_unit_test_setup(test_generators, setup),
		cmocka_unit_test_setup(test_sample_frames, setup),
	};
	return cmocka_run_group_tests_name("proto", tests, NULL, NULL);
}
