/* prog.h — the [program] runner: a list of steps the daemon walks through
 * by itself (issue 6, item 2).  Pure, fixed size.
 *
 * A step is MODE[:LAW] with either until_confirmed (the step ends as soon as
 * the mode machine confirms the regime) or a duration (time spent in the
 * regime AFTER its confirmation), and optionally a frequency or amplitude
 * target for the hold loop (AUTOVIBRATION).  With loop, the first step
 * follows the last.  The runner never drives the set points itself: it
 * issues ordinary mode commands through the mode machine's table, so a
 * program step is refused, ramped, confirmed and faulted exactly like a
 * command from the bus.  It stops on FAULT, on STOPPING, on a refused step,
 * and when any mode command comes from outside (the operator wins).
 */
#ifndef VIBRO_PROG_H
#define VIBRO_PROG_H

#include <stdbool.h>
#include <stdint.h>

#include "daemon/core/mode.h"

#define PROG_MAX_STEPS 32 /* [program] step lines (config's CONFIG_MAX_STEPS is this) */

struct prog_step {
	uint8_t mode; /* enum proto_mode, commandable */
	uint8_t law;  /* enum proto_law */
	bool until_confirmed;
	double duration_s; /* in the regime after confirmation */
	double freq_hz;	   /* target to hold, 0 = none (wins over amp_m) */
	double amp_m;	   /* target to hold, 0 = none */
	unsigned line;	   /* config line, for messages */
};

struct prog_cfg {
	struct prog_step step[PROG_MAX_STEPS];
	unsigned n;
	bool loop;
	bool autostart; /* start when the daemon gets ready */
};

enum prog_run { PROG_OFF = 0, PROG_RUNNING, PROG_DONE, PROG_ABORTED };

struct prog {
	struct prog_cfg cfg;
	uint8_t run; /* enum prog_run */
	unsigned i;  /* step now */
	bool issued; /* the step's command went out */
	bool confirmed;
	double t_confirmed;
	unsigned loops; /* completed passes */
};

/* What the runner wants done now. */
struct prog_action {
	bool cmd; /* send this mode command */
	struct mode_cmd mode;
	bool target; /* and then this target (freq_hz or amp_m > 0) */
	double freq_hz, amp_m;
	bool ended; /* the program ended or was aborted in this call */
	char why[MODE_WHY_LEN];
};

/* 0, or -EINVAL for too many steps or a step that is not commandable. */
int prog_init(struct prog *p, const struct prog_cfg *cfg);
/* Start at step 0 (again).  0, or -ENOENT when there are no steps. */
int prog_start(struct prog *p);
/* Stop (an outside command, a refused step, a fault); why goes to a. */
void prog_stop(struct prog *p, const char *reason, struct prog_action *a);
/* One tick, given the mode machine as it is now. */
void prog_tick(struct prog *p, const struct mode *m, double t, struct prog_action *a);
bool prog_running(const struct prog *p);

#endif
