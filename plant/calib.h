/* calib.h — scoring the model against Table 1 rows 1-4. */
#ifndef VIBRO_PLANT_CALIB_H
#define VIBRO_PLANT_CALIB_H

#include <stdio.h>

#include "model/integrate.h"
#include "model/model.h"
#include "observer/waveform.h"

#define CALIB_DURATION 2.0  /* simulated seconds per case [s] */
#define CALIB_FTOL     0.10 /* frequency tolerance of issue item 3 */
#define CALIB_ATOL     0.30 /* amplitude tolerance of issue item 3 */

/* Extra regime runs on the row-1 rig that keep the calibration physical
 * (Section 4.4 and Figure 15): autovibration at the low end of the harmonic
 * law (P1/Pa = 1.2, P2/Pa = 2.0, with the link), air cushion again at high
 * supply. */
#define CALIB_P1_LOW 1.2
#define CALIB_P2_LOW 2.0
#define CALIB_P_HIGH 8.0

struct calib_result {
	struct wave_result w[MODEL_NCASES][2][2]; /* [case][link][chamber] */
	struct wave_result low[2];		  /* row-1 rig, link, CALIB_P1_LOW, CALIB_P2_LOW */
	struct wave_result high[2];		  /* row-1 rig, no link, P/Pa = CALIB_P_HIGH */
};

/* Read the paper's supply ratios as gauge (P - Pa)/Pa instead of absolute
 * P/Pa (vibro-plant calib/fit --gauge).  Call before any run. */
void plant_calib_set_gauge(int on);

/* Run all 8 cases (4 rows, link off/on) on two threads. */
int plant_calib_eval(const struct model_params *base, enum integ_method method, double duration,
		     struct calib_result *res);
/* Sum of scaled squared errors; *nok = entries within tolerance (of 16). */
double plant_calib_cost(const struct calib_result *res, int *nok);
/* The non-harmonic and pulsating laws of Section 4.4 (with the link), as
 * graded costs (0 when element 2 follows the law, up to 25 each); *nok =
 * laws reproduced (0..2); w gets element 2 of each run. */
double plant_calib_law_cost(const struct model_params *base, double duration, int *nok,
			    struct wave_result w[2]);

/* One run of a law rig of Section 4.4 (which: 0 non-harmonic, 1 pulsating),
 * link on or off, preloads lt1, lt2 [m] (negative: the row-1 rig's 2 mm;
 * Section 4.4 does not give them), both elements analysed into w. */
int plant_calib_law_run(const struct model_params *base, int which, int link, double lt1,
			double lt2, double duration, struct wave_result w[2]);

/* Regime checks (4 of them): cost 25 per miss, *nok = checks passed. */
double plant_calib_regime_cost(const struct calib_result *res, int *nok);
void plant_calib_print(FILE *out, const struct calib_result *res);

#endif
