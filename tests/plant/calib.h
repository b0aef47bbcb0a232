/* calib.h — scoring the model against Table 1 rows 1-4. */
#ifndef VIBRO_PLANT_CALIB_H
#define VIBRO_PLANT_CALIB_H

#include <stdio.h>

#include "observer/model.h"
#include "observer/waveform.h"

#define CALIB_DURATION 2.0  /* simulated seconds per case [s] */
#define CALIB_FTOL     0.10 /* frequency tolerance of issue item 3 */
#define CALIB_ATOL     0.30 /* amplitude tolerance of issue item 3 */

struct calib_result {
	struct wave_result w[MODEL_NCASES][2][2]; /* [case][link][chamber] */
};

/* Run all 8 cases (4 rows, link off/on) on two threads. */
int plant_calib_eval(const struct model_params *base, double duration, struct calib_result *res);
/* Sum of scaled squared errors; *nok = entries within tolerance (of 16). */
double plant_calib_cost(const struct calib_result *res, int *nok);
void plant_calib_print(FILE *out, const struct calib_result *res);

#endif
