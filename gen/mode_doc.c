/* mode_doc.c — the transition table of docs/modes.md, generated from
 * mode_table[] (daemon/core/mode.c) so the page cannot drift from the
 * machine; tests/unit/test_mode.c compares the page with it. */
#include "gen/gen.h"

#include <stdint.h>

#include "daemon/core/mode.h"

/* The two masks the table names in words (mode.c's LIVE and LIVE | FAULT):
 * every state but FAULT and STOPPING, and every state but STOPPING. */
#define BIT(s)	 (uint16_t)(1u << (s))
#define ALL	 (uint16_t)(BIT(MODE_S_COUNT) - 1u)
#define NOT_STOP (uint16_t)(ALL & ~BIT(MODE_S_STOPPING))
#define LIVE	 (uint16_t)(NOT_STOP & ~BIT(MODE_S_FAULT))

static void put_states(gen_sink put, void *ctx, uint16_t mask)
{
	if (mask == LIVE) {
		put(ctx, "any live state");
		return;
	}
	if (mask == NOT_STOP) {
		put(ctx, "any but STOPPING");
		return;
	}
	const char *sep = "";
	for (unsigned s = 0; s < MODE_S_COUNT; s++)
		if (mask & BIT(s)) {
			gen_putf(put, ctx, "%s%s", sep, mode_state_name((uint8_t)s));
			sep = ", ";
		}
}

static const char *target_name(int8_t to)
{
	return to == MODE_TO_SAME     ? "(same)"
	       : to == MODE_TO_TARGET ? "(target mode)"
				      : mode_state_name((uint8_t)to);
}

void gen_mode_table(gen_sink put, void *ctx)
{
	put(ctx, "| # | from | event | guard | to | action | meaning |\n");
	put(ctx, "|---|------|-------|-------|----|--------|---------|\n");
	for (unsigned i = 0; i < mode_table_len; i++) {
		const struct mode_row *r = &mode_table[i];
		gen_putf(put, ctx, "| %u | ", i);
		put_states(put, ctx, r->from);
		gen_putf(put, ctx, " | %s | %s | %s | %s | %s |\n", mode_event_name(r->event),
			 r->guard_name, target_name(r->to), r->action_name, r->doc);
	}
	put(ctx, "\nLive states: IDLE, AIR_CUSHION, AUTOVIBRATION, PULSATING, AIR_CUSHION_HIGH, "
		 "RAMPING, CONFIRMING.  Any other (state, event) pair is ignored: the state is "
		 "kept.\n");
}
