#!/bin/sh
# tests/bench/footprint.sh — vibrod's steady-state footprint (issue 4 item 8):
# resident memory, and CPU at 1 kHz control ticks with the ADC node at
# 5 kHz per channel, against `vibro-plant bus` on vcan0.  A benchmark, not a
# timed test.  Usage: B=build sh tests/bench/footprint.sh [SECONDS]
#
# On a host without vcan this runs inside the test VM, where code runs
# several times slower.  The slowdown is measured in the same run by timing
# one fixed CPU-bound workload of ours (200 simulated seconds of the model,
# `vibro-plant bench`) on the host and in the VM; the CPU figure is then
# divided by it to give the host-equivalent share.
set -eu
B=${B:-build}
SECS=${1:-10}

now() { date +%s.%N; }
ref_workload() {
	s=$(now)
	"$B/vibro-plant" bench --seconds 200 >/dev/null
	e=$(now)
	echo "$s $e" | awk '{ printf "%.3f", $2 - $1 }'
}

if [ "${FOOTPRINT_INNER:-0}" = 1 ]; then
	out=$2
	T=$(mktemp -d)
	ref=$(ref_workload)
	"$B/vibro-plant" bus -i vcan0 --adc-rate 5000 >"$T/plant.log" 2>&1 &
	plant=$!
	sleep 1
	"$B/vibrod" -i vcan0 >"$T/vibrod.log" 2>&1 &
	d=$!
	i=0
	until grep -q ready "$T/vibrod.log"; do
		i=$((i + 1))
		[ $i -lt 300 ] || { echo "footprint: vibrod not ready" >&2; kill $d $plant; exit 1; }
		sleep 0.1
	done
	sleep 2 # past start-up
	tck=$(getconf CLK_TCK)
	c0=$(awk '{ print $14 + $15 }' /proc/$d/stat)
	w0=$(now)
	sleep "$SECS"
	c1=$(awk '{ print $14 + $15 }' /proc/$d/stat)
	w1=$(now)
	rss=$(awk '/^VmRSS/ { print $2 }' /proc/$d/status)
	hwm=$(awk '/^VmHWM/ { print $2 }' /proc/$d/status)
	kill -TERM $d
	wait $d || true
	kill $plant
	wait $plant 2>/dev/null || true
	overruns=$(grep -o 'overrun: [0-9]*' "$T/vibrod.log" | tail -n 1 | cut -d' ' -f2)
	echo "$ref $c0 $c1 $w0 $w1 $tck $rss $hwm ${overruns:-0}" >"$out"
	rm -rf "$T"
	exit 0
fi

res=$(mktemp -p "$(pwd)/$B" footprint.XXXXXX)
trap 'rm -f "$res"' EXIT
host_ref=$(ref_workload)
FOOTPRINT_INNER=1 tests/vm/run -- sh "$0" "$SECS" "$res"
read -r vm_ref c0 c1 w0 w1 tck rss hwm overruns <"$res"
echo "$host_ref $vm_ref $c0 $c1 $w0 $w1 $tck $rss $hwm $overruns $SECS" | awk '{
	slow = $2 / $1; cpu = ($4 - $3) / $7 / ($6 - $5) * 100
	printf "footprint of vibrod: 1 kHz ticks, ADC 5 kHz x 2 channels, %d s window\n", $11
	printf "  RSS steady %d KiB, peak %d KiB            (target < 4096 KiB)\n", $8, $9
	printf "  CPU %.2f %% of one core where it ran; slowdown there %.2fx\n", cpu, slow
	printf "    (reference workload: host %.3f s, there %.3f s)\n", $1, $2
	printf "  CPU host-equivalent %.2f %% of one core     (target < 5 %%)\n", cpu / slow
	printf "  tick periods skipped (overruns) there: %d\n", $10
}'
