/* bus_stub.c — placeholder until tests/plant/bus.c (CAN participants) lands. */
#include "tests/plant/plant.h"

int plant_bus_main(int argc, char **argv)
{
	(void)argc;
	(void)argv;
	fprintf(stderr, "vibro-plant bus: not built yet\n");
	return 2;
}
