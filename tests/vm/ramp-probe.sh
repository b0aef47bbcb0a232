#!/bin/sh
# tests/vm/ramp-probe.sh [RAMP_PA_S] — does vibrod ramp at [modes] ramp_pa_s
# in this guest?  The rig of the vcan tests (tests/integration/lib.sh: with
# one CPU the 4 ms plant and 250 Hz tick), vibrod recording its ticks
# ([record]), one AIR_CUSHION_HIGH command, 45 s; then the set point's
# rate over the ramp from the tick CSV, and vibrod's exit line (tick
# periods skipped).  Default 10 kPa/s: 40 s to 400 kPa, so the ramp spans
# many late ticks.  Run it in the VM, e.g. with one CPU:
#   flock /tmp/vibro-vm.lock env VIBRO_VM_CPUS=1 tests/vm/run -- sh tests/vm/ramp-probe.sh
# docs/reliability.md "One virtual CPU" (session 10) has its figures.
set -u
B=${B:-build}
T=$(mktemp -d)
export B T
. tests/integration/lib.sh
R=$T/rec
mkdir -p "$R"
printf '[modes]\nramp_pa_s = %s\nconfirm_timeout_s = 120\n[record]\nenabled = true\ndir = %s\n' \
	"${1:-10000}" "$R" >"$T/vibrod.conf"
start_plant
start_daemon -c "$T/vibrod.conf"
wait_for "$T/vibrod.err" 'ready' 60 || fail "vibrod not ready"
"$B/vibroctl" -i "$IF" --timeout 10 mode air_cushion_high >/dev/null || fail "mode command failed"
sleep 45
kill -TERM "$DAEMON"
wait "$DAEMON" || fail "vibrod exited with $? on SIGTERM"
# Over the RAMPING rows: the first and last set point of P1 and their times.
awk -F, 'NR > 1 && $2 == "RAMPING" { if (!n++) { t0 = $1; s0 = $7 } t1 = $1; s1 = $7 }
	END { if (n < 2) { print "ramp-probe: no ramp in the tick CSV"; exit 1 }
	      printf "ramp: %.1f kPa in %.2f s = %.0f Pa/s over %d ticks (asked %s Pa/s)\n",
		     (s1 - s0) / 1e3, t1 - t0, (s1 - s0) / (t1 - t0), n, want }' \
	want="${1:-10000}" "$R"/vibrod-*.csv
grep 'stopped (' "$T/vibrod.err"
