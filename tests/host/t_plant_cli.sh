# vibro-plant run/map/params from the outside (tests/plant/cli-test.sh).
B=${B:-build} exec sh tests/plant/cli-test.sh
