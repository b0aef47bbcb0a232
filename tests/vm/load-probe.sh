#!/bin/sh
# tests/vm/load-probe.sh [SECONDS] — how well the vcan session keeps time on
# this host right now: the plant and vibrod (defaults, idle) on vcan0 for
# SECONDS (default 20), then vibrod's own counts (frames its socket dropped,
# tick periods skipped) and, from candump, the longest gaps of vibrod's
# heartbeat and of regulator 1's (both nominally 100 ms; the regulators'
# master timeout is 1 s, vibrod's node timeouts 500 ms).  Run it in the VM:
#   flock /tmp/vibro-vm.lock tests/vm/run -- sh tests/vm/load-probe.sh
# docs/reliability.md "Under load" has figures from it.
set -u
B=${B:-build}
S=${1:-20}
T=$(mktemp -d)
"$B/vibro-plant" bus -i vcan0 --duration $((S + 10)) >"$T/plant.log" 2>&1 &
p=$!
sleep 1
candump -L -r 4194304 vcan0 >"$T/bus.log" 2>&1 &
c=$!
"$B/vibrod" -i vcan0 >/dev/null 2>"$T/vibrod.err" &
d=$!
sleep "$S"
kill -TERM $d
wait $d
sleep 1
kill -INT $c
kill $p
wait $c $p 2>/dev/null
grep 'stopped' "$T/vibrod.err" | sed 's/^<[0-9]>/vibrod: /'
/usr/bin/python3 - "$T/bus.log" <<'PY'
import sys
rows = []
for line in open(sys.argv[1], errors="replace"):
    f = line.split()
    if len(f) == 3 and f[0].startswith("("):
        rows.append((float(f[0].strip("()")), f[2]))
print("candump: %d frames over %.1f s" % (len(rows), rows[-1][0] - rows[0][0] if rows else 0))
for name, pre in (("vibrod heartbeat 0x701", "701#"), ("regulator 1 heartbeat 0x710", "710#")):
    ts = [t for t, fr in rows if fr.startswith(pre)]
    g = [b - a for a, b in zip(ts, ts[1:])] or [0.0]
    print("%s: %d frames, longest gap %.0f ms, %d gaps over 300 ms" %
          (name, len(ts), 1e3 * max(g), sum(x > 0.3 for x in g)))
PY
rm -rf "$T"
