#!/bin/sh
# tests/vm/cpu-probe.sh [ADC_HZ] — how much of the guest's CPU the rig of the
# vcan tests takes: the plant alone (nodes not started: no ADC stream), then
# the plant and vibrod at rest, then in harmonic autovibration, 10 s each,
# with the ADC at ADC_HZ (default 2000, the rig's default), the plant
# writing its trace as in the tests.  PROBE_FD=1: the ADC's samples in CAN
# FD frames (28 a frame, not 3; vcan0's MTU set to 72 for the probe);
# PROBE_TICK_HZ: vibrod's [control] tick_hz (default 1000); PROBE_PLANT:
# more arguments for the plant (e.g. '--period 4').  Prints each
# process's CPU time (tick-sampled, so rough in an emulated guest) and
# vibrod's skipped tick periods (its 1 kHz tick late by a period or more).  Run it in the VM, e.g. with one CPU:
#   flock /tmp/vibro-vm.lock env VIBRO_VM_CPUS=1 tests/vm/run -- sh tests/vm/cpu-probe.sh 1000
# docs/reliability.md "One virtual CPU" has figures from it.
set -u
B=${B:-build}
HZ=${1:-2000}
T=$(mktemp -d)
hz=$(getconf CLK_TCK)
cpu_s() { awk -v hz="$hz" '{ printf "%.2f", ($14 + $15) / hz }' "/proc/$1/stat"; }
# span PID... : CPU seconds of each PID over 10 s.
span() {
	_a=""
	for _p in "$@"; do _a="$_a $(cpu_s "$_p")"; done
	spin 10 >"$T/spin" &
	_s=$!
	sleep 10
	wait $_s
	_i=0
	for _p in "$@"; do
		_i=$((_i + 1))
		printf ' %s %.2f s' "$(cat "/proc/$_p/comm")" \
			"$(echo "$_a" | awk -v i="$_i" -v n="$(cpu_s "$_p")" '{ print n - $i }')"
	done
	awk -v r="$ref" '{ printf "; left over %.0f %%\n", 100 * $1 / (2 * r) }' "$T/spin"
}
# The guest's spare CPU: a nice-19 loop's iterations over the 10 s of a
# phase, against the same loop with the guest otherwise idle (a share the
# scheduler leaves over, not tick-sampled accounting).
spin() {
	nice -n 19 /usr/bin/python3 -c 'import time
e = time.monotonic() + float(__import__("sys").argv[1]); n = 0
while time.monotonic() < e: n += 1
print(n)' "$1"
}
ref=$(spin 5)
echo "guest: $(nproc) CPU(s), ADC at $HZ Hz; CPU time over 10 s, and the CPU left over:"
# With its trace, as every vcan test runs it (PROBE_TRACE=0: without).
_tr="--trace $T/trace.csv"
[ "${PROBE_TRACE:-1}" = 0 ] && _tr=""
_fd="" _can=""
if [ "${PROBE_FD:-0}" = 1 ]; then
	ip link set vcan0 down && ip link set vcan0 mtu 72 && ip link set vcan0 up
	_fd="--fd" _can='[can]\nfd = true\n'
fi
echo "ADC frames: $([ -n "$_fd" ] && echo "CAN FD" || echo classic), vibrod tick ${PROBE_TICK_HZ:-1000} Hz, plant: ${PROBE_PLANT:-defaults}"
# shellcheck disable=SC2086
"$B/vibro-plant" bus -i vcan0 --adc-rate "$HZ" --duration 80 $_fd $_tr ${PROBE_PLANT:-} >"$T/plant.log" 2>&1 &
p=$!
sleep 2
printf 'plant alone:'
span $p
printf "${_can}[control]\nadc_rate_hz = %s\ntick_hz = %s\n" "$HZ" "${PROBE_TICK_HZ:-1000}" >"$T/vibrod.conf"
"$B/vibrod" -i vcan0 -c "$T/vibrod.conf" >/dev/null 2>"$T/vibrod.err" &
d=$!
sleep 5
printf 'at rest:'
span $p $d
"$B/vibroctl" -i vcan0 --timeout 10 mode autovibration --law harmonic >/dev/null ||
	echo "cpu-probe: the mode command was not accepted"
sleep 8
printf 'autovibration:'
span $p $d
kill -TERM $d
wait $d
kill $p
wait $p 2>/dev/null
sed -n 's/^<[0-9]>\(mode: AUTOVIBRATION confirmed.*\)/vibrod: \1/p; s/^<[0-9]>\(FAULT.*\)/vibrod: \1/p; s/^<[0-9]>stopped/vibrod: stopped/p' "$T/vibrod.err"
[ -n "$_fd" ] && ip link set vcan0 down && ip link set vcan0 mtu 16 && ip link set vcan0 up
rm -rf "$T"
