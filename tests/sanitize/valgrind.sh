#!/bin/sh
# tests/sanitize/valgrind.sh — valgrind memcheck of vibrod, the second half
# of `make sanitize` (the first is the ASan+UBSan test run):
#   1. vibrod --replay of a 2 s simulated log (and vibroctl decode of it),
#   2. vibrod live through the vcan scenario tests/integration/
#      t_daemon_sigterm.sh (start, nodes, ready, SIGTERM, safe stop, exit),
#      in tests/vm/run: the test's own B points at a copy of the build tree
#      whose vibrod runs under valgrind (with a lighter load, see below).
# Each must end with 0 errors and nothing definitely lost; the summaries are
# printed.  VG_SKIP_VCAN=1 skips part 2 (no vcan and no VM).  The scenario's
# own checks count only with VG_STRICT_SCENARIO=1 (see below).
set -u
B=${B:-build}
T=$(mktemp -d "${TMPDIR:-/tmp}/vibro-vg.XXXXXX")
trap 'rm -rf "$T"' EXIT
VG="valgrind --tool=memcheck --leak-check=full --errors-for-leak-kinds=definite --error-exitcode=99 --track-origins=yes"
fail=0

# judge NAME LOG...: one summary line; 0 errors and 0 bytes definitely lost.
judge() {
	_name=$1
	shift
	for _l in "$@"; do
		_err=$(sed -n 's/.*ERROR SUMMARY: \([0-9]*\) errors.*/\1/p' "$_l" | tail -n 1)
		_def=$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes.*/\1/p' "$_l" | tail -n 1 | tr -d ,)
		grep -q 'All heap blocks were freed' "$_l" && _def=0
		echo "valgrind $_name: ${_err:-?} errors, ${_def:-?} bytes definitely lost ($(basename "$_l"))"
		if [ "${_err:-1}" != 0 ] || [ "${_def:-1}" != 0 ]; then
			fail=$((fail + 1))
			grep -E '^==[0-9]+== (Invalid|Conditional|Use of|  at|  by|[0-9,]+ bytes in)' "$_l" | head -n 30
		fi
	done
}

"$B/vibro-plant" run --duration 2 --candump "$T/r.log" --trace "$T/t.csv" >/dev/null ||
	{ echo "valgrind: vibro-plant run failed"; exit 1; }
$VG --log-file="$T/replay.vg" "$B/vibrod" --replay "$T/r.log" --out "$T/e.csv" 2>"$T/replay.err"
rc=$?
[ "$rc" -eq 0 ] || { echo "valgrind: vibrod --replay exited $rc: $(tail -n 3 "$T/replay.err")"; fail=$((fail + 1)); }
judge "vibrod --replay" "$T/replay.vg"
$VG --log-file="$T/decode.vg" "$B/vibroctl" decode "$T/r.log" >/dev/null 2>&1
judge "vibroctl decode" "$T/decode.vg"

if [ "${VG_SKIP_VCAN:-0}" != 1 ]; then
	# A build tree whose vibrod is valgrind running the real one; the rest
	# are links.  Under memcheck in the VM vibrod runs a few hundred times
	# slower than native, so the scenario gets a lighter load (a small
	# config): a 100 Hz tick, 1 kHz ADC rate, 5 s heartbeat timeouts, a
	# larger receive buffer, and the plant's regulators wait 10 s for the
	# master's heartbeat.
	W=$B/valgrind-tree
	rm -rf "$W"
	mkdir -p "$W/vg"
	for f in "$B"/*; do
		case $(basename "$f") in
		vibrod | vibro-plant | valgrind-tree) ;;
		*) ln -s "$(cd "$(dirname "$f")" && pwd)/$(basename "$f")" "$W/" ;;
		esac
	done
	w=$(cd "$W" && pwd)
	cat >"$W/valgrind.conf" <<EOC
[can]
rcvbuf = 4194304
[nodes]
reg1_timeout_ms = 5000
reg2_timeout_ms = 5000
adc_timeout_ms = 5000
[control]
tick_hz = 100
adc_rate_hz = 1000
safe_stop_timeout_s = 20
EOC
	cat >"$W/vibrod" <<EOW
#!/bin/sh
exec $VG --log-file=$w/vg/vibrod.%p.vg $(cd "$B" && pwd)/vibrod -c $w/valgrind.conf "\$@"
EOW
	cat >"$W/vibro-plant" <<EOW
#!/bin/sh
[ "\$1" = bus ] && { shift; exec $(cd "$B" && pwd)/vibro-plant bus --adc-rate 1000 --master-timeout 10 "\$@"; }
exec $(cd "$B" && pwd)/vibro-plant "\$@"
EOW
	chmod +x "$W/vibrod" "$W/vibro-plant"
	"$B/vibrod" --check-config "$W/valgrind.conf" >"$T/check.out" 2>&1 ||
		{ echo "valgrind: $W/valgrind.conf refused: $(cat "$T/check.out")"; exit 1; }
	tests/vm/run -- sh -c "T=\$(mktemp -d) B=$W sh tests/integration/t_daemon_sigterm.sh" >"$W/vcan.log" 2>&1
	rc=$?
	if [ "$rc" -eq 0 ]; then
		echo "valgrind: t_daemon_sigterm.sh passed with vibrod under valgrind"
	elif [ "${VG_STRICT_SCENARIO:-0}" = 1 ]; then
		echo "valgrind: t_daemon_sigterm.sh under valgrind failed (exit $rc; $W/vcan.log)"
		fail=$((fail + 1))
	else
		# Under memcheck in the emulated VM vibrod falls behind the ADC
		# frames even with the light config (the kernel drops most of
		# them): the scenario's timing checks are not what this run
		# judges.  VG_STRICT_SCENARIO=1 makes them count (natively).
		echo "valgrind: t_daemon_sigterm.sh's own checks failed under valgrind (exit $rc," \
			"$W/vcan.log: $(grep -m1 '^FAIL' "$W/vcan.log")); memcheck judged alone"
	fi
	set -- "$W"/vg/vibrod.*.vg
	if [ -e "$1" ]; then
		judge "vibrod on vcan" "$@"
	else
		echo "valgrind: no valgrind log from the vcan run"
		fail=$((fail + 1))
	fi
fi
[ "$fail" -eq 0 ]
