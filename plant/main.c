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
		     "  rigs    the named rig presets (--markdown for docs)\n"
		     "  --help, --version\n"
		     "run, map, bus, calib, fit, targets, onset and bench also take\n"
		     "  --rig NAME  start from the rig preset NAME (vibro-plant rigs lists\n"
		     "              them); every --set applies on top of it, in any order\n");
}

/* The subcommands whose rig comes from plant_rig_default (they take --set). */
static int takes_rig(const char *cmd)
{
	static const char *const with_rig[] = { "run", "map",	  "bus",   "calib",
						"fit", "targets", "onset", "bench" };
	for (size_t i = 0; i < sizeof(with_rig) / sizeof(*with_rig); i++)
		if (strcmp(cmd, with_rig[i]) == 0)
			return 1;
	return 0;
}

/* Takes "--rig NAME" / "--rig=NAME" out of argv and selects the preset
 * before the subcommand parses the rest, so the preset is the base that
 * every --set changes, wherever --rig stands.  0, or 2 (usage) after a
 * message. */
static int take_rig(int *argc, char **argv)
{
	const char *name = NULL;
	int n = 1;
	for (int i = 1; i < *argc; i++) {
		const char *a = argv[i], *v = NULL;
		if (strcmp(a, "--rig") == 0 && i + 1 < *argc)
			v = argv[++i];
		else if (strncmp(a, "--rig=", 6) == 0)
			v = a + 6;
		else if (strcmp(a, "--rig") == 0) {
			fprintf(stderr,
				"vibro-plant %s: --rig needs a preset name (vibro-plant rigs)\n",
				argv[0]);
			return 2;
		}
		if (!v) {
			argv[n++] = argv[i];
			continue;
		}
		if (name) {
			fprintf(stderr, "vibro-plant %s: --rig given twice (%s, %s); keep one\n",
				argv[0], name, v);
			return 2;
		}
		name = v;
	}
	argv[n] = NULL;
	*argc = n;
	return name && plant_rig_preset(name) < 0 ? 2 : 0;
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
	int sub_argc = argc - 1;
	if (takes_rig(cmd) && take_rig(&sub_argc, argv + 1) != 0)
		return 2;
	argc = sub_argc + 1;
	if (strcmp(cmd, "rigs") == 0)
		return plant_rigs_main(argc - 1, argv + 1);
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
