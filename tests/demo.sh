#!/bin/sh
# make demo — the simulated rig end to end.  Not built yet: the demo needs
# the daemon (vibrod), the observer and the mode machine, which are still
# open work.  Say so plainly instead of pretending.
echo "make demo: the demo is not built yet." >&2
echo "  It will run vibro-plant and vibrod on vcan0 through the P0->P3 program;" >&2
echo "  until then, 'make check' builds and tests what exists (see README.md)." >&2
exit 2
