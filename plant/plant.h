/* plant.h — the simulated vibroactuator plant (vibro-plant). */
#ifndef VIBRO_PLANT_H
#define VIBRO_PLANT_H

#include <stdio.h>

#include "model/integrate.h"
#include "model/model.h"
#include "observer/waveform.h"

/* Subcommands: each returns the process exit status (0 ok, 1 failure, 2 usage). */
int plant_bus_main(int argc, char **argv);
int plant_run_main(int argc, char **argv);
int plant_map_main(int argc, char **argv);
int plant_fit_main(int argc, char **argv);
int plant_calib_main(int argc, char **argv);
int plant_params_main(int argc, char **argv);
int plant_bench_main(int argc, char **argv);
int plant_analyse_main(int argc, char **argv);
int plant_targets_main(int argc, char **argv);
int plant_onset_main(int argc, char **argv);
int plant_regroup_main(int argc, char **argv);
int plant_rigs_main(int argc, char **argv);

/* A rig: model parameters plus the supply pressures as ratios P/Pa. */
struct plant_rig {
	struct model_params p;
	double p1, p2;
};

#define PLANT_FS   2000.0 /* sample rate of the analysed record [Hz] */
#define PLANT_PMAX 10.0	  /* largest supply ratio accepted on the command line */

/* Default rig: the selected preset (plant_rig_preset), without one Table 1
 * row 1 with the synchronising link (docs/model.md); supplies of row 1. */
void plant_rig_default(struct plant_rig *r);

/* Select the rig preset (model/model_rigs.c) that plant_rig_default starts
 * from, for the whole process: 0, or -ENOENT after one line listing the
 * presets on stderr.  main.c calls it for --rig NAME. */
int plant_rig_preset(const char *name);

/* Absolute supply pressures of the rig [Pa]; ratios below 1 mean the supply
 * is shut and the chamber sees the atmosphere. */
void plant_rig_supply(const struct plant_rig *r, double u[MODEL_NU]);

/* Apply "KEY=VALUE".  On error prints one line naming the key and its range
 * to stderr and returns -EINVAL (syntax), -ENOENT (key) or -ERANGE (value). */
int plant_rig_set(struct plant_rig *r, const char *kv);

/* Select the model variant by name or number ("lap", "1"): 0, or -ENOENT
 * after one line listing the variants on stderr.  "--set variant=NAME" and
 * "--variant NAME" both end here. */
int plant_rig_variant(struct plant_rig *r, const char *name);

/* The rig's options every analysis subcommand takes, --variant NAME and
 * --set KEY=VALUE, at argv[*i]: 1 with *i on its value, -1 after the line
 * plant_rig_variant/plant_rig_set printed (exit 2), 0 when argv[*i] is
 * another option (or one of these without its value). */
int plant_rig_arg(struct plant_rig *r, int argc, char **argv, int *i);

/* Simulate from rest at constant supply u for duration and analyse both
 * chambers.  0 or a negative errno (integration failure, no memory). */
int plant_measure(const struct model_params *p, const double u[MODEL_NU], double duration,
		  enum integ_method method, struct wave_result out[2]);

/* Linearised self-excitation test of chamber j alone at supply ps [Pa]
 * (vibro-plant onset, docs/model.md 7.1): *r = b/(a e) (> 1: self-excites
 * for small damping), *margin the Routh-Hurwitz margin (< 0: self-excites).
 * -ERANGE if the supply cannot lift the element off its seat. */
int plant_onset_r(const struct model_params *p, int j, double ps, double *r, double *margin);

/* Parse "A:B:N" into a grid; 0 or -EINVAL. */
int plant_parse_grid(const char *s, double *a, double *b, int *n);

/* Number of online CPUs, at least 1. */
int plant_ncpu(void);

#endif
