/* params.c — vibro-plant params: print the one parameter table. */
#include <string.h>

#include "plant/plant.h"

int plant_params_main(int argc, char **argv)
{
	int md = argc > 1 && strcmp(argv[1], "--markdown") == 0;
	if (argc > 1 && !md) {
		fprintf(stderr, "usage: vibro-plant params [--markdown]\n");
		return 2;
	}
	if (md) {
		printf(
		    "| key | unit | default | min | max | meaning |\n|---|---|---|---|---|---|\n");
		printf("| p1, p2 | 1 (P/Pa) | %g, %g | 0 | %g | supply pressure ratio (CLI only; "
		       "below 1 = shut) |\n",
		       model_cases[0].ch[0].p, model_cases[0].ch[1].p, PLANT_PMAX);
	}
	for (size_t i = 0; i < model_param_count(); i++) {
		const struct model_param_desc *d = model_param_at(i);
		if (md)
			printf("| %s | %s | %.6g | %g | %g | %s |\n", d->key, d->unit, d->def,
			       d->min, d->max, d->doc);
		else
			printf("%-5s %-9s %-12.6g [%g .. %g]  %s\n", d->key, d->unit, d->def,
			       d->min, d->max, d->doc);
	}
	return 0;
}
