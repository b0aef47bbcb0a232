/* supervise.h — CANopen master duties over the rig's nodes, as a pure state
 * machine: no I/O, no clock of its own, fixed-size state.
 *
 * The caller feeds it what the bus said (heartbeats, EMCY) and the time, and
 * gets back what the master must do: NMT start a node that has just booted,
 * and raise or clear a fault.  It keeps one record per supervised node:
 *
 *   UNKNOWN --boot-up/heartbeat--> (NMT start sent) --operational--> RUNNING
 *   any state with a heartbeat seen --no heartbeat for timeout_s--> LOST
 *   LOST --heartbeat again--> as above (the fault stays latched until the
 *   mode machine's reset clears it, see sup_clear())
 *
 * A node that reports pre-operational or stopped while we expect it running
 * is started again, at most once per restart_hold_s, so a node that keeps
 * rebooting does not flood the bus with NMT frames.
 */
#ifndef VIBRO_SUPERVISE_H
#define VIBRO_SUPERVISE_H

#include <stdbool.h>
#include <stdint.h>

#define SUP_MAX_NODES 8

enum sup_state {
	SUP_UNKNOWN = 0, /* nothing heard yet */
	SUP_STARTING,	 /* boot-up or pre-op seen, NMT start sent */
	SUP_RUNNING,	 /* operational heartbeats arriving */
	SUP_LOST,	 /* heartbeat consumer timeout */
};

struct sup_node_cfg {
	uint8_t id;	  /* CANopen node ID 1..127 */
	double timeout_s; /* heartbeat consumer time (CiA 301 0x1016) */
	bool required;	  /* READY waits for it; losing it is a fault */
};

struct sup_node {
	struct sup_node_cfg cfg;
	enum sup_state state;
	uint8_t last_hb;   /* last heartbeat state byte */
	double last_seen;  /* time of the last heartbeat */
	double last_start; /* time of the last NMT start we sent, <0: never */
	bool fault;	   /* latched: lost, or an EMCY with a non-zero code */
	uint16_t emcy;	   /* last EMCY code (0: none) */
	unsigned long lost_count, emcy_count, boot_count;
};

struct sup {
	unsigned n;
	double restart_hold_s;
	struct sup_node node[SUP_MAX_NODES];
};

/* What the master must do after an input; all zero when nothing. */
struct sup_action {
	uint8_t nmt_start; /* node ID to send NMT start to, 0: none */
	int fault_node;	   /* index of a node that newly faulted, -1: none */
	int lost_node;	   /* index of a node whose heartbeat just timed out, -1 */
	int booted_node;   /* index of a node that just sent its boot-up, -1 */
};

/* 0, or -EINVAL for a bad node list (ID 0 or >127, duplicate, too many,
 * timeout not positive). */
int sup_init(struct sup *s, const struct sup_node_cfg *nodes, unsigned n, double restart_hold_s);
/* Index of the node with this CANopen ID, or -1. */
int sup_find(const struct sup *s, uint8_t id);
/* A heartbeat (state byte, CiA 301) from node index i at time t. */
struct sup_action sup_heartbeat(struct sup *s, int i, uint8_t state, double t);
/* An EMCY from node index i; code 0 is "error reset" and raises nothing. */
struct sup_action sup_emcy(struct sup *s, int i, uint16_t code, double t);
/* Time passes: reports at most one node that timed out per call (call again
 * while lost_node >= 0 to collect them all). */
struct sup_action sup_tick(struct sup *s, double t);
/* The master itself was not running until t (it noticed its own clock
 * jump): every node's silence so far is ours, so its consumer timeout
 * counts from t.  A node that is really gone is still lost one timeout
 * later. */
void sup_rebase(struct sup *s, double t);
/* True when every required node is RUNNING. */
bool sup_all_running(const struct sup *s);
/* True when any node has a latched fault. */
bool sup_any_fault(const struct sup *s);
/* Clear latched faults of nodes that are RUNNING again; returns how many
 * faults stay latched. */
unsigned sup_clear(struct sup *s);
const char *sup_state_name(enum sup_state st);

#endif
