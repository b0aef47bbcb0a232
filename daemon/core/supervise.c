/* supervise.c — CANopen node supervision (see supervise.h). */
#include "daemon/core/supervise.h"

#include <errno.h>
#include <string.h>

/* CiA 301 heartbeat state bytes. */
enum { HB_BOOTUP = 0x00, HB_STOPPED = 0x04, HB_OPERATIONAL = 0x05, HB_PREOP = 0x7F };

static struct sup_action no_action(void)
{
	struct sup_action a = {
		.nmt_start = 0, .fault_node = -1, .lost_node = -1, .booted_node = -1
	};
	return a;
}

int sup_init(struct sup *s, const struct sup_node_cfg *nodes, unsigned n, double restart_hold_s)
{
	memset(s, 0, sizeof(*s));
	if (n > SUP_MAX_NODES || !(restart_hold_s >= 0))
		return -EINVAL;
	for (unsigned i = 0; i < n; i++) {
		if (nodes[i].id == 0 || nodes[i].id > 127 || !(nodes[i].timeout_s > 0))
			return -EINVAL;
		for (unsigned j = 0; j < i; j++)
			if (nodes[j].id == nodes[i].id)
				return -EINVAL;
		s->node[i].cfg = nodes[i];
		s->node[i].last_start = -1.0;
	}
	s->n = n;
	s->restart_hold_s = restart_hold_s;
	return 0;
}

int sup_find(const struct sup *s, uint8_t id)
{
	for (unsigned i = 0; i < s->n; i++)
		if (s->node[i].cfg.id == id)
			return (int)i;
	return -1;
}

static void want_start(struct sup *s, struct sup_node *nd, double t, struct sup_action *a)
{
	if (nd->last_start >= 0 && t - nd->last_start < s->restart_hold_s)
		return;
	nd->last_start = t;
	nd->state = SUP_STARTING;
	a->nmt_start = nd->cfg.id;
}

struct sup_action sup_heartbeat(struct sup *s, int i, uint8_t state, double t)
{
	struct sup_action a = no_action();
	if (i < 0 || (unsigned)i >= s->n)
		return a;
	struct sup_node *nd = &s->node[i];
	/* Never backwards: after a stall (sup_rebase) the frames queued during
	 * it arrive with their old receive times. */
	if (t > nd->last_seen)
		nd->last_seen = t;
	nd->last_hb = state;
	switch (state) {
	case HB_BOOTUP:
		/* A boot-up always earns a start, whatever we sent before: the
		 * node has forgotten it. */
		nd->boot_count++;
		nd->last_start = -1.0;
		a.booted_node = i;
		want_start(s, nd, t, &a);
		break;
	case HB_OPERATIONAL:
		nd->state = SUP_RUNNING;
		break;
	case HB_PREOP:
	case HB_STOPPED:
	default:
		want_start(s, nd, t, &a);
		break;
	}
	return a;
}

struct sup_action sup_emcy(struct sup *s, int i, uint16_t code, double t)
{
	struct sup_action a = no_action();
	(void)t;
	if (i < 0 || (unsigned)i >= s->n)
		return a;
	struct sup_node *nd = &s->node[i];
	nd->emcy = code;
	if (code == 0)
		return a;
	nd->emcy_count++;
	if (!nd->fault) {
		nd->fault = true;
		a.fault_node = i;
	}
	return a;
}

struct sup_action sup_tick(struct sup *s, double t)
{
	struct sup_action a = no_action();
	for (unsigned i = 0; i < s->n; i++) {
		struct sup_node *nd = &s->node[i];
		/* The consumer only watches a node once it has been heard: a node
		 * that never came up keeps READY from being sent instead. */
		if (nd->state == SUP_UNKNOWN || nd->state == SUP_LOST)
			continue;
		if (t - nd->last_seen <= nd->cfg.timeout_s)
			continue;
		nd->state = SUP_LOST;
		nd->lost_count++;
		a.lost_node = (int)i;
		if (!nd->fault) {
			nd->fault = nd->cfg.required;
			if (nd->fault)
				a.fault_node = (int)i;
		}
		return a;
	}
	return a;
}

void sup_rebase(struct sup *s, double t)
{
	for (unsigned i = 0; i < s->n; i++)
		if (s->node[i].last_seen < t)
			s->node[i].last_seen = t;
}

bool sup_all_running(const struct sup *s)
{
	for (unsigned i = 0; i < s->n; i++)
		if (s->node[i].cfg.required && s->node[i].state != SUP_RUNNING)
			return false;
	return true;
}

bool sup_any_fault(const struct sup *s)
{
	for (unsigned i = 0; i < s->n; i++)
		if (s->node[i].fault)
			return true;
	return false;
}

unsigned sup_clear(struct sup *s)
{
	unsigned left = 0;
	for (unsigned i = 0; i < s->n; i++) {
		struct sup_node *nd = &s->node[i];
		if (nd->fault && nd->state == SUP_RUNNING)
			nd->fault = false;
		left += nd->fault;
	}
	return left;
}

const char *sup_state_name(enum sup_state st)
{
	switch (st) {
	case SUP_UNKNOWN:
		return "unknown";
	case SUP_STARTING:
		return "starting";
	case SUP_RUNNING:
		return "running";
	case SUP_LOST:
		return "lost";
	}
	return "?";
}
