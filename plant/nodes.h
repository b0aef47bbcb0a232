/* nodes.h — the simulated rig as CAN participants, without any I/O.
 *
 * The plant is the model (model/model.h) driven by two proportional
 * pressure regulators and watched by one accelerometer ADC node, each a
 * CANopen node speaking the project's protocol (protocol/proto.h).  Frames
 * come in through plant_rx(); plant_advance() moves simulated time forward
 * and hands every frame the nodes send to a callback.  The same core serves
 * `vibro-plant bus` (a socket and a wall clock around it) and the batch
 * `vibro-plant run --candump` (a file and simulated time).
 *
 * Node behaviour (CiA 301): at start every node sends its boot-up message and
 * is pre-operational, with a heartbeat every hb_period_s; NMT start makes it
 * operational, and only then does it send PDOs.  A regulator follows its set
 * point only while operational, enabled by its control word, and while the
 * master's heartbeat is alive (consumer timeout master_timeout_s); otherwise
 * it vents to 0 gauge, as real devices do.  When the master's heartbeat
 * returns it resumes its last set point, or (resume_on_master false) stays
 * vented until the master sends a new one.  Pressures on the bus are gauge.
 */
#ifndef VIBRO_PLANT_NODES_H
#define VIBRO_PLANT_NODES_H

#include <stdbool.h>
#include <stdint.h>

#include "model/model.h"
#include "protocol/proto.h"

enum plant_node_id { PLANT_REG1 = 0, PLANT_REG2 = 1, PLANT_ADC = 2, PLANT_NNODES = 3 };

/* Fault switches, settable at start and at run time (plant_fault()). */
struct plant_faults {
	bool silent[PLANT_NNODES]; /* node sends nothing (heartbeat included) */
	bool stuck[2];		   /* regulator output frozen where it is */
	double corrupt_rate;	   /* probability that a sent frame is corrupted */
	double drop_rate;	   /* probability that a sent frame never arrives */
	double noise;		   /* accelerometer noise, standard deviation [m/s^2] */
	char drift_key[16];	   /* model parameter drifting ("" : none) */
	double drift_rate;	   /* its rate of change [unit/s] */
	/* The fault suite's switches (tests/faults): */
	double late[2];	    /* regulator slowed by this factor (tau x, slew /); <= 1: off */
	double stuck_pa[2]; /* with stuck: output forced to this gauge pressure; < 0: where it is */
	double clip[2];	    /* accelerometer channel saturates at +-clip m/s^2; 0: off */
};

struct plant_cfg {
	struct proto_config proto;
	struct model_params model;
	double adc_rate_hz;	   /* sample rate per channel */
	double adc_clock_ppm;	   /* the ADC node's oscillator: fast by this much (+) */
	double adc_clock_jitter_s; /* sd of each sample instant about its clock (0: none) */
	bool adc_fd;		   /* send the CAN FD sample frame */
	unsigned adc_chan_mask;	   /* bit 0: element 1, bit 1: element 2 */
	double hb_period_s;	   /* heartbeat producer period of every node */
	double actual_period_s;	   /* regulator actual-value PDO period */
	double master_timeout_s;   /* heartbeat consumer timeout on the master (0: off) */
	/* After a master timeout, when its heartbeat returns: resume the last
	 * set point (true; the simulated default, and CiA 408 devices may), or
	 * stay vented until a new set point arrives. */
	bool resume_on_master;
	double reg_tau_s;     /* regulator first-order time constant */
	double reg_rate_pa_s; /* regulator slew-rate limit */
	double reg_max_pa;    /* regulator output maximum, gauge */
	double reg_tol_pa;    /* in-tolerance band of the status word */
	bool autostart;	      /* operational without waiting for NMT start */
	uint64_t seed;	      /* noise and corruption generator */
	struct plant_faults faults;
};

struct plant_reg {
	double out_pa; /* outlet pressure, gauge */
	double sp_pa;  /* last set point received, gauge */
	uint16_t control;
	bool vented;
	bool await_sp; /* master lost, !resume_on_master: vented until a set point */
};

struct plant {
	struct plant_cfg cfg;
	double t;	    /* simulated time [s] */
	double x[MODEL_NX]; /* true state */
	double acc[2];	    /* true accelerations at the last step [m/s^2] */
	struct plant_reg reg[2];
	uint8_t nmt[PLANT_NNODES]; /* heartbeat state of each node */
	bool booted;
	double next_hb, next_actual, next_sample, next_drift;
	double master_seen;   /* time of the last master heartbeat, <0: never */
	bool master_lost;     /* consumer timeout fired (EMCY sent) */
	struct proto_adc adc; /* samples being collected into the next frame */
	double adc_jit;	      /* the next instant's offset from its clock (--clock-jitter) */
	uint8_t adc_seq;
	uint64_t rng;
	unsigned long sent, corrupted, dropped, rx_bad;
	int model_err; /* non-zero once the model failed (state frozen) */
};

typedef void (*plant_emit_fn)(void *ctx, double t, const struct canfd_frame *f, bool fd);

/* Defaults: the model's default rig, 2 kHz ADC on both channels, 100 ms
 * heartbeats, 10 ms actual values, 1 s master timeout, 50 ms regulators. */
void plant_cfg_default(struct plant_cfg *cfg);
void plant_init(struct plant *pl, const struct plant_cfg *cfg);
/* A frame from the bus at time t (the plant's clock).  Returns the decode
 * result (frames of other nodes are PROTO_OK and ignored). */
int plant_rx(struct plant *pl, const struct canfd_frame *f, bool fd);
/* Simulate up to time t, emitting every frame due on the way. */
int plant_advance(struct plant *pl, double t, plant_emit_fn emit, void *ctx);
/* Supply pressures [Pa absolute] the regulators apply now. */
void plant_supply(const struct plant *pl, double u[MODEL_NU]);
/* Run-time fault switch, one line of text, e.g. "silent adc", "stuck reg1",
 * "stuck reg1 200000" (at that gauge pressure), "late reg2 4" (4 times
 * slower), "clip adc2 20" (channel 2 saturates at +-20 m/s^2), "corrupt
 * 0.01", "noise 2.5", "drift c1 100", "clear".  0 or -EINVAL, with
 * a reason in *why. */
int plant_fault(struct plant *pl, const char *line, const char **why);

#endif
