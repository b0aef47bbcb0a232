/* rig.c — the plant's rig: defaults, --rig and --set parsing, one measured run. */
#include "plant/plant.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "model/model_rigs.h"

/* The preset every subcommand's rig starts from.  main.c selects it (--rig)
 * before the subcommand parses its options, so --set always lands on top
 * of the preset, whatever the order on the command line. */
static const char *plant_preset = "default";

int plant_rig_preset(const char *name)
{
	if (!model_rig_find(name)) {
		fprintf(stderr, "vibro-plant: --rig %s: unknown rig preset; the presets are", name);
		for (size_t i = 0; model_rig_at(i); i++)
			fprintf(stderr, " %s", model_rig_at(i)->name);
		fprintf(stderr, " (vibro-plant rigs)\n");
		return -ENOENT;
	}
	plant_preset = name;
	return 0;
}

void plant_rig_default(struct plant_rig *r)
{
	if (model_rig_preset(plant_preset, &r->p) != 0)
		r->p = model_params_default(); /* not reached: plant_rig_preset checked the name */
	r->p1 = model_cases[0].ch[0].p;
	r->p2 = model_cases[0].ch[1].p;
}

void plant_rig_supply(const struct plant_rig *r, double u[MODEL_NU])
{
	u[0] = fmax(r->p1, 1.0) * MODEL_PA;
	u[1] = fmax(r->p2, 1.0) * MODEL_PA;
}

static int parse_double(const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	return (end == s || *end != '\0' || errno != 0 || !isfinite(*v)) ? -EINVAL : 0;
}

static int set_supply(struct plant_rig *r, const char *key, double v)
{
	if (v < 0.0 || v > PLANT_PMAX) {
		fprintf(
		    stderr,
		    "vibro-plant: --set %s=%g: supply ratio P/Pa out of range, allowed 0 .. %g\n",
		    key, v, PLANT_PMAX);
		return -ERANGE;
	}
	if (strcmp(key, "p1") == 0)
		r->p1 = v;
	else
		r->p2 = v;
	return 0;
}

int plant_rig_variant(struct plant_rig *r, const char *name)
{
	int v = model_variant_find(name);
	if (v < 0) {
		fprintf(stderr, "vibro-plant: variant '%s' unknown; the variants are", name);
		for (int i = 0; model_variant_name(i); i++)
			fprintf(stderr, " %s", model_variant_name(i));
		fprintf(stderr, " (docs/model.md 7.5)\n");
		return -ENOENT;
	}
	r->p.variant = v;
	return 0;
}

int plant_rig_arg(struct plant_rig *r, int argc, char **argv, int *i)
{
	const char *a = argv[*i];
	int is_variant = strcmp(a, "--variant") == 0;
	if ((!is_variant && strcmp(a, "--set") != 0) || *i + 1 >= argc)
		return 0;
	const char *v = argv[++*i];
	return (is_variant ? plant_rig_variant(r, v) : plant_rig_set(r, v)) < 0 ? -1 : 1;
}

int plant_rig_set(struct plant_rig *r, const char *kv)
{
	const char *eq = strchr(kv, '=');
	char key[32];
	double v;
	if (!eq || eq == kv || (size_t)(eq - kv) >= sizeof(key)) {
		fprintf(stderr,
			"vibro-plant: --set '%s': expected KEY=VALUE (see vibro-plant params)\n",
			kv);
		return -EINVAL;
	}
	memcpy(key, kv, (size_t)(eq - kv));
	key[eq - kv] = '\0';
	if (strcmp(key, "variant") == 0)
		return plant_rig_variant(r, eq + 1);
	if (parse_double(eq + 1, &v) < 0) {
		fprintf(stderr, "vibro-plant: --set %s: value '%s' is not a number\n", key, eq + 1);
		return -EINVAL;
	}
	if (strcmp(key, "p1") == 0 || strcmp(key, "p2") == 0)
		return set_supply(r, key, v);
	int rc = model_param_set(&r->p, key, v);
	if (rc == -ENOENT)
		fprintf(stderr, "vibro-plant: --set %s: unknown key (list: vibro-plant params)\n",
			key);
	else if (rc == -ERANGE) {
		const struct model_param_desc *d = model_param_find(key);
		fprintf(stderr, "vibro-plant: --set %s=%g: out of range, allowed %g .. %g %s\n",
			key, v, d->min, d->max, d->unit);
	}
	return rc;
}

int plant_measure(const struct model_params *p, const double u[MODEL_NU], double duration,
		  enum integ_method method, struct wave_result out[2])
{
	size_t cap = (size_t)lround(duration * PLANT_FS) + 2;
	double *buf = malloc(3 * cap * sizeof(*buf));
	if (!buf)
		return -ENOMEM;
	struct integ_run r = {
		.method = method,
		.h = INTEG_RT_STEP,
		.dt = 1.0 / PLANT_FS,
		.duration = duration,
		.rtol = 1e-8,
		.x1 = buf,
		.x2 = buf + cap,
		.cap = cap,
	};
	model_rest_state(r.x);
	int rc = integ_model_run(p, u, &r);
	struct wave_limits lim = wave_limits_default();
	if (rc == 0)
		rc = wave_analyse(r.x1, r.n, PLANT_FS, &lim, buf + 2 * cap, &out[0]);
	if (rc == 0)
		rc = wave_analyse(r.x2, r.n, PLANT_FS, &lim, buf + 2 * cap, &out[1]);
	free(buf);
	return rc;
}

int plant_parse_grid(const char *s, double *a, double *b, int *n)
{
	char tail;
	if (sscanf(s, "%lf:%lf:%d%c", a, b, n, &tail) != 3 || *n < 1 || *n > 1000 ||
	    !isfinite(*a) || !isfinite(*b))
		return -EINVAL;
	return 0;
}

int plant_ncpu(void)
{
	long n = sysconf(_SC_NPROCESSORS_ONLN);
	return n < 1 ? 1 : (int)n;
}
