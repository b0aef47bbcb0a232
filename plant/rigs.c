/* rigs.c — vibro-plant rigs: print the named rig presets (model/model_rigs.c). */
#include <stdlib.h>
#include <string.h>

#include "model/model_rigs.h"
#include "plant/plant.h"

/* The shortest %g text that reads back as exactly v. */
static const char *num(double v, char *buf, size_t len)
{
	for (int prec = 6; prec <= 17; prec++) {
		snprintf(buf, len, "%.*g", prec, v);
		if (strtod(buf, NULL) == v)
			break;
	}
	return buf;
}

static int rigs_usage(FILE *out, int rc)
{
	fprintf(out, "usage: vibro-plant rigs [--markdown]\n"
		     "  the named rig presets of --rig NAME and of [rig] preset = NAME in\n"
		     "  vibrod.conf: name, what the rig is for, where its numbers come from,\n"
		     "  and the model keys it sets on top of the default rig\n");
	return rc;
}

int plant_rigs_main(int argc, char **argv)
{
	int md = argc == 2 && strcmp(argv[1], "--markdown") == 0;
	if (argc == 2 && strcmp(argv[1], "--help") == 0)
		return rigs_usage(stdout, 0);
	if (argc > 1 && !md)
		return rigs_usage(stderr, 2);
	char v[32];
	if (md)
		printf(
		    "| preset | rig | source | keys on top of the default |\n|---|---|---|---|\n");
	for (size_t i = 0; model_rig_at(i); i++) {
		const struct model_rig *r = model_rig_at(i);
		if (md)
			printf("| `%s` | %s | %s | ", r->name, r->doc, r->source);
		else
			printf("%s\n  %s\n  from %s\n  ", r->name, r->doc, r->source);
		for (size_t k = 0; k < MODEL_RIG_MAXKEYS && r->set[k].key; k++)
			printf(md ? "%s%s = %s" : "%s--set %s=%s", k ? (md ? ", " : " ") : "",
			       r->set[k].key, num(r->set[k].value, v, sizeof(v)));
		printf("%s\n", r->set[0].key ? (md ? " |" : "") : (md ? "none |" : "(no keys)"));
	}
	return 0;
}
