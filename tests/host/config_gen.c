/* config_gen.c — writes config/vibrod.conf.example or docs/vibrod.conf.5 from
 * the config key table; tests/host/t_config_docs.sh checks the committed copies. */
#include <stdio.h>
#include <string.h>

#include "config/config.h"

static void put_file(void *ctx, const char *text)
{
	fputs(text, ctx);
}

int main(int argc, char **argv)
{
	if (argc == 2 && strcmp(argv[1], "example") == 0) {
		config_write_example(put_file, stdout);
		return 0;
	}
	if (argc == 2 && strcmp(argv[1], "man") == 0) {
		config_write_man(put_file, stdout);
		return 0;
	}
	fprintf(stderr, "usage: config-gen example|man  (writes to standard output)\n");
	return 2;
}
