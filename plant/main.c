/* main.c — vibro-plant: the simulated vibroactuator (batch and on CAN). */
#include <stdio.h>
#include <string.h>

#include "plant/plant.h"

#ifndef VIBRO_VERSION
#define VIBRO_VERSION "0.1"
#endif

static void plant_usage(FILE *out)
{
	fprintf(out, "usage: vibro-plant COMMAND [OPTIONS]\n"
		     "  run     batch simulation of the rig (--help for options)\n"
		     "  map     regime map over a grid of supply pressures\n"
		     "  bus     the plant as CAN participants in real time\n"
		     "  params  the parameter table (--markdown for docs/model.md)\n"
		     "  calib   the model against Table 1 rows 1-4 of the paper\n"
		     "  fit     reproducible calibration search\n"
		     "  targets a model variant against every target of issue 18\n"
		     "  onset   linearised self-excitation test of one chamber\n"
		     "  bench   speed of the real-time integrator\n"
		     "  analyse law of each element over a window of a --trace file\n"
		     "  regroup a candump log's receive times as a bursty adapter's\n"
		     "  --help, --version\n");
}

int main(int argc, char **argv)
{
	if (argc < 2) {
		plant_usage(stderr);
		return 2;
	}
	const char *cmd = argv[1];
	if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
		plant_usage(stdout);
		return 0;
	}
	if (strcmp(cmd, "--version") == 0) {
		printf("vibro-plant %s\n", VIBRO_VERSION);
		return 0;
	}
	if (strcmp(cmd, "run") == 0)
		return plant_run_main(argc - 1, argv + 1);
	if (strcmp(cmd, "map") == 0)
		return plant_map_main(argc - 1, argv + 1);
	if (strcmp(cmd, "bus") == 0)
		return plant_bus_main(argc - 1, argv + 1);
	if (strcmp(cmd, "params") == 0)
		return plant_params_main(argc - 1, argv + 1);
	if (strcmp(cmd, "calib") == 0)
		return plant_calib_main(argc - 1, argv + 1);
	if (strcmp(cmd, "fit") == 0)
		return plant_fit_main(argc - 1, argv + 1);
	if (strcmp(cmd, "onset") == 0)
		return plant_onset_main(argc - 1, argv + 1);
	if (strcmp(cmd, "targets") == 0)
		return plant_targets_main(argc - 1, argv + 1);
	if (strcmp(cmd, "analyse") == 0)
		return plant_analyse_main(argc - 1, argv + 1);
	if (strcmp(cmd, "regroup") == 0)
		return plant_regroup_main(argc - 1, argv + 1);
	if (strcmp(cmd, "bench") == 0)
		return plant_bench_main(argc - 1, argv + 1);
	fprintf(stderr, "vibro-plant: unknown command '%s'; try vibro-plant --help\n", cmd);
	return 2;
}
