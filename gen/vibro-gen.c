/* vibro-gen.c — prints one generated file to standard output: the program
 * behind every committed file that a table defines (gen/gen.h lists them).
 * Not installed; the drift tests and `make docs` run it. */
#include <stdio.h>
#include <string.h>

#include "gen/gen.h"

static void put_file(void *ctx, const char *text)
{
	fputs(text, ctx);
}

static void dbc(void)
{
	struct proto_config cfg;
	proto_config_default(&cfg);
	gen_dbc(&cfg, put_file, stdout);
}

static void protocol_md(void)
{
	struct proto_config cfg;
	proto_config_default(&cfg);
	gen_protocol_md(&cfg, put_file, stdout);
}

static void config_example(void)
{
	gen_config_example(put_file, stdout);
}

static void config_man(void)
{
	gen_config_man(put_file, stdout);
}

static void modes_table(void)
{
	gen_mode_table(put_file, stdout);
}

static const struct {
	const char *name, *file;
	void (*write)(void);
} outputs[] = {
	{ "dbc", "protocol/vibro.dbc", dbc },
	{ "protocol", "docs/protocol.md", protocol_md },
	{ "config-example", "config/vibrod.conf.example", config_example },
	{ "config-man", "docs/vibrod.conf.5", config_man },
	{ "modes-table", "docs/modes.md, between <!-- mode table begin/end -->", modes_table },
};
#define NOUT (sizeof(outputs) / sizeof(outputs[0]))

static int usage(FILE *out, int rc)
{
	fprintf(out, "usage: vibro-gen OUTPUT  (writes it to standard output)\n");
	for (size_t i = 0; i < NOUT; i++)
		fprintf(out, "  %-15s %s\n", outputs[i].name, outputs[i].file);
	return rc;
}

int main(int argc, char **argv)
{
	if (argc == 2 && strcmp(argv[1], "--help") == 0)
		return usage(stdout, 0);
	for (size_t i = 0; argc == 2 && i < NOUT; i++)
		if (strcmp(argv[1], outputs[i].name) == 0) {
			outputs[i].write();
			return fflush(stdout) == 0 ? 0 : 1;
		}
	return usage(stderr, 2);
}
