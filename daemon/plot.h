/* plot.h — `vibroctl plot`: PNGs (gnuplot) and scores from recordings.
 *
 *   vibroctl plot [-o DIR] [--trace TRACE.csv] [--no-plots] FILE...
 *
 * FILEs: the recorder's candump logs (*.log, or any candump -l log) and its
 * tick CSVs (*.csv with t_unix), or vibrod --replay --out rows (t_s from
 * the first frame of the logs given).  A plain candump log without a CSV
 * works too: the estimates and modes come from vibrod's status frames in
 * it (10 Hz).  TRACE: vibro-plant bus --trace, the
 * truth, aligned on bus time by its t_unix column.  Writes into DIR
 * (default .): motion.png, pressures.png, spectrum.png, modes.png,
 * lateness.png; prints per mode (with law) the RMSE of the estimated
 * chamber pressures against the truth in % of the gauge supply, and the
 * lag of the estimate behind the truth that fits best. */
#ifndef VIBRO_PLOT_H
#define VIBRO_PLOT_H

#include "protocol/proto.h"

/* argv[0] is "plot".  Returns the exit status. */
int plot_main(const struct proto_config *cfg, int argc, char **argv);

#endif
