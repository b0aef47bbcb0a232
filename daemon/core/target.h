/* target.h — a frequency or amplitude to hold in autovibration.
 *
 * The part of the core that owns the outer loop: what the operator (a
 * TARGET_CMD, vibroctl target, a program step) asked to hold, and the PI
 * (hold.h) that turns the observer's measures into one offset on both
 * supplies.  The mode machine owns the offset and its band (mode.h:
 * mode_offset_band, mode_set_offset); this part only proposes the next
 * offset.  Pure: no I/O, fixed-size state.
 */
#ifndef VIBRO_TARGET_H
#define VIBRO_TARGET_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "daemon/core/hold.h"
#include "daemon/core/mode.h"

enum target_kind { TARGET_NONE = 0, TARGET_FREQ, TARGET_AMP };

/* [hold]: static plant gains the PI is tuned for (hold_tune) and its pace. */
struct target_cfg {
	/* dy/dp of the common supply offset, from `vibro-plant map` of the rig. */
	double freq_gain_hz_pa, amp_gain_m_pa;
	double tau_s;		       /* closed-loop time constant */
	double kp_frac;		       /* proportional part, fraction of 1/gain */
	double rate_pa_s;	       /* largest move of the supplies per second */
	double freq_tol_hz, amp_tol_m; /* |error| below: settled */
	double gap_max_s;	       /* measures further apart: the PI's clock restarts */
};

struct target {
	struct target_cfg cfg;
	struct hold hold;
	uint8_t kind;	 /* enum target_kind */
	uint8_t chamber; /* 0: the mean of both elements, 1 or 2: that element */
	double value;	 /* Hz or m */
};

/* What the status frame shows of the loop. */
struct target_view {
	uint8_t kind;
	bool running; /* the loop has had a measure since the target was set */
	double err;   /* measured - target (Hz or m) */
	double u;     /* the loop's output: the offset it proposes (Pa) */
	bool saturated, settled;
};

/* 0, or -EINVAL when the gains cannot be tuned (a zero gain, tau <= 0). */
int target_init(struct target *t, const struct target_cfg *cfg);
/* No target: the loop forgets its integral; the offset stays where it is. */
void target_release(struct target *t);
/* Hold kind (FREQ or AMP, NONE releases) at value for chamber while m's
 * target mode is AUTOVIBRATION; it applies once the regime is confirmed.
 * Returns PROTO_REPLY_ACCEPTED, or the refusal with the reason in why. */
uint8_t target_set(struct target *t, const struct mode *m, uint8_t kind, uint8_t chamber,
		   double value, char *why, size_t len);
/* The held regime was lost and its offset dropped: restart from offset_pa. */
void target_restart(struct target *t, double offset_pa);
/* One measure while m holds: true with the next offset in *offset_pa. */
bool target_update(struct target *t, const struct mode *m, const struct mode_measures *ms,
		   double now, double *offset_pa);
bool target_active(const struct target *t);
struct target_view target_view(const struct target *t);

#endif
