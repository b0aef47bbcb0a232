/* targets.h — the targets of issue 18 that every model variant is judged
 * on (docs/model.md 7.5): Table 1 rows 1-4, Figure 15's regime sequence,
 * the three laws of Section 4.4 on the builds it states, the stand
 * geometry at Table 2's Tests 3-4 and Table 2's qualitative trends, the
 * stand's cases in both readings of P/Pa (absolute and gauge). */
#ifndef VIBRO_PLANT_TARGETS_H
#define VIBRO_PLANT_TARGETS_H

#include "model/model.h"

enum {
	TGT_TABLE1 = 0, /* Table 1 rows 1-4: 16/16 (f 10 %, A 30 %, character) */
	TGT_FIG15,	/* row-1 rig, P1 = P2: rest, cushion, autovibration, cushion */
	TGT_HARMONIC,	/* Section 4.4 harmonic law over its square (9 points) */
	TGT_NH_ALONE,	/* lk 10/40 mm without link: chamber 1 self-excites, f1/f2 >= 1.5 */
	TGT_NH_LAW,	/* lk 10/40 mm, P/Pa 1.5/1.6, link: element 2 non-harmonic */
	TGT_PULS_ABS,	/* lk 10/30 mm, m 1.57 kg, P/Pa 1.0/3.5 absolute: pulsating */
	TGT_PULS_GAU,	/* the same read as gauge (2.0/4.5 absolute) */
	TGT_STAND_ABS,	/* stand, Tests 3-4 (2.2/6.0, 2.2/3.0): vibrates, A and f fall */
	TGT_STAND_GAU,
	TGT_T12_ABS, /* Tests 1-2: P1 2.2 -> 2.0 (P2 shut): amplitude falls */
	TGT_T12_GAU,
	TGT_T57_ABS, /* Tests 5-7: P2 5.0 -> 4.0 -> 2.5 (P1 shut): amplitude falls */
	TGT_T57_GAU,
	TGT_T610_ABS, /* Tests 6 vs 10: m 1.03 -> 1.57 kg at P2 4.0: frequency rises */
	TGT_T610_GAU,
	TGT_N,
};

struct tgt_row {
	int ok;		/* the target is met */
	double cost;	/* 0 when met; graded up to about 25 otherwise */
	char cell[200]; /* what the model does, for the table */
};

/* Name and the paper's statement of target i (NULL beyond TGT_N). */
const char *plant_target_name(int i);
const char *plant_target_paper(int i);

/* Every target on p (its variant and shared constants; the builds are set
 * per target) on two threads.  *nok = targets met; returns the summed cost,
 * or a negative errno if a run failed to start. */
double plant_targets_eval(const struct model_params *p, struct tgt_row rows[TGT_N], int *nok);

/* The stand geometry of Table 2 (lk 10/30 mm, element 1 83 g, total mass m)
 * on the row-1 build, with the link. */
void plant_target_stand(struct model_params *p, double m);

#endif
