#!/bin/sh
# tests/bench/model.sh — speed of the model (issue 7 item 6).  Not a timed
# test: it prints the two figures that docs/model.md quotes.
#   1. batch RK4 at the real-time step, simulated seconds per wall second
#      (target: at least 200x real time);
#   2. a 40 x 40 regime map of 1 s runs on all cores (target: under 30 s).
# Usage: B=build-model sh tests/bench/model.sh   (after building $B/vibro-plant)
set -eu
B=${B:-build}
PLANT=$B/vibro-plant
[ -x "$PLANT" ] || { echo "model.sh: $PLANT not built; run make B=$B $PLANT" >&2; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
echo "== $(nproc) cores, $(uname -m), load average $(cut -d' ' -f1-3 /proc/loadavg)"
"$PLANT" bench --seconds 200
/usr/bin/time -f "map 40x40 x 1 s: %e s wall, %U s CPU, including gnuplot" \
	"$PLANT" map --p1 1:8:40 --p2 1:8:40 --duration 1 --out "$OUT" 2>&1
