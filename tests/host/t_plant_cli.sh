# vibro-plant run/map/params from the outside (tests/host/plant-cli.sh).
B=${B:-build} exec sh tests/host/plant-cli.sh
