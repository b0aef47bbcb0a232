# tests/integration/lib.sh — shared helpers of the vcan integration tests.
# Sourced by each t_*.sh; run-all gives them B (build dir) and T (scratch
# dir, removed afterwards, and every process whose command line names it is
# killed).  Bounds are generous: in the VM code runs ~8x slower and timers
# are late by milliseconds.
set -u
B=${B:-build}
T=${T:-$(mktemp -d)}
IF=${VIBRO_TEST_IFACE:-vcan0}
PIDS=""
# Harness timeouts.  On a loaded host the emulated VM can get no CPU for a
# second or more: the plant's heartbeats and vibrod's own then really are
# late, and the real timeouts (vibrod's [nodes] *_timeout_ms 500 ms, the
# regulators' 1 s master timeout) fault the rig, which fails a test about
# something else.  So the plant and vibrod of a test get these, unless the
# test gives its own: a test OF a timeout passes the real one for what it
# tests (REAL_HB_TIMEOUT_MS, REAL_MASTER_TIMEOUT_S) and judges detection
# on the bus (detect_check), from the last frame of the silenced node.
# The same for [limits] track_time_s: a starved plant's regulators lag the
# set point ramp for over the real 1 s (FAULT track_reg1,track_reg2 seen).
TEST_HB_TIMEOUT_MS=${VIBRO_TEST_HB_TIMEOUT_MS:-5000}
TEST_MASTER_TIMEOUT_S=${VIBRO_TEST_MASTER_TIMEOUT_S:-10}
TEST_TRACK_TIME_S=${VIBRO_TEST_TRACK_TIME_S:-10}
# And [modes] confirm_timeout_s (8 s): the observer confirms a regime from
# the samples' own clock, but a starved vibrod reads them late.
TEST_CONFIRM_TIMEOUT_S=${VIBRO_TEST_CONFIRM_TIMEOUT_S:-30}
# The ADC node's sample rate (plant --adc-rate, [control] adc_rate_hz).  At
# the default 2 kHz the plant and vibrod together need more than one CPU of
# the emulated guest (docs/reliability.md "One virtual CPU": ~100 % busy,
# vibrod's tick late in most periods, the observer fed late), so a guest
# with one CPU runs the rig at 1 kHz, as the tests under systemd do.
# Wake-ups cost the emulated guest most: the plant's 1 ms loop alone took
# about half of one CPU (tests/vm/cpu-probe.sh, "left over" 56 % with the
# plant alone), at 4 ms a fifth.  So with one CPU the plant also wakes every
# 4 ms (--period 4: its frames leave in 4 ms bursts, as a USB adapter hands
# them over) and vibrod ticks at 250 Hz ([control] tick_hz), unless
# VIBRO_TEST_PLANT_PERIOD_MS / VIBRO_TEST_TICK_HZ say otherwise
# (docs/reliability.md "One virtual CPU").
# ONE_CPU=1 in such a guest: every one-CPU adaptation of the tests reads it.
# The wait loops below poll every POLL_S: each poll is a fork and exec (grep,
# tail), which the emulated guest pays for dearly, ten of them a second
# beside a rig that already fills its one CPU.
ONE_CPU=0
POLL_S=0.2
if [ "$(nproc 2>/dev/null || echo 2)" -lt 2 ]; then
	ONE_CPU=1
	POLL_S=0.5
	: "${VIBRO_TEST_ADC_RATE_HZ:=1000}" "${VIBRO_TEST_PLANT_PERIOD_MS:=4}" "${VIBRO_TEST_TICK_HZ:=250}"
fi
TEST_ADC_RATE_HZ=${VIBRO_TEST_ADC_RATE_HZ:-}
TEST_PLANT_PERIOD_MS=${VIBRO_TEST_PLANT_PERIOD_MS:-}
TEST_TICK_HZ=${VIBRO_TEST_TICK_HZ:-}
REAL_HB_TIMEOUT_MS=500   # [nodes] *_timeout_ms default
REAL_MASTER_TIMEOUT_S=1  # vibro-plant --master-timeout default
REAL_TRACK_TIME_S=1      # [limits] track_time_s default
# Whatever a test started dies with it, pass or fail, and is gone before
# the next test starts: a vibrod told to stop keeps sending status frames
# for up to its safe-stop timeout, which the next test would read.
# Only PIDS are waited for: a test may leave a helper of its own running
# (t_daemon_ready's notify listener), which run-all kills after it.
trap 'kill $PIDS 2>/dev/null; for _p in $PIDS; do wait $_p 2>/dev/null; done' EXIT

# The tails of the test's logs; vibrod's overrun reports (one a second in
# a starved guest) are counted, not shown, so that its mode and fault
# lines fit in the tail.
fail() {
	echo "FAIL: $*"
	for f in "$T"/*.log "$T"/*.err; do
		[ -s "$f" ] || continue
		_ov=$(grep -c 'control loop overrun' "$f")
		[ "$_ov" -gt 0 ] && _ov=", $_ov overrun reports left out" || _ov=""
		echo "--- $f (tail$_ov)"
		grep -v 'control loop overrun' "$f" | tail -n 30
	done
	exit 1
}

# wait_for FILE PATTERN SECONDS: until grep -E finds PATTERN in FILE.
wait_for() {
	_end=$(($(date +%s) + $3))
	while [ "$(date +%s)" -le "$_end" ]; do
		grep -Eq "$2" "$1" 2>/dev/null && return 0
		sleep "$POLL_S"
	done
	return 1
}

# wait_after FILE N PATTERN SECONDS: until grep -E finds PATTERN in FILE
# after its line N (N from `wc -l <FILE`, taken before the step that makes
# the line happen): a message an earlier step may already have logged must
# not satisfy the wait before this step's own copy is there.
wait_after() {
	_end=$(($(date +%s) + $4))
	while [ "$(date +%s)" -le "$_end" ]; do
		tail -n +"$(($2 + 1))" "$1" 2>/dev/null | grep -Eq "$3" && return 0
		sleep "$POLL_S"
	done
	return 1
}

# wait_at_least N SECONDS CMD [ARGS...]: until CMD prints a count of at
# least N (no number yet, e.g. no file: not yet); 1 when SECONDS pass
# first.  The one loop of every count wait, over a file (wait_count) or
# the journal (tests/systemd/lib.sh, wait_journal_n).
wait_at_least() {
	_n=$1
	_end=$(($(date +%s) + $2))
	shift 2
	while [ "$(date +%s)" -le "$_end" ]; do
		[ "$("$@")" -ge "$_n" ] 2>/dev/null && return 0
		sleep "$POLL_S"
	done
	return 1
}

# wait_count FILE PATTERN N SECONDS: until PATTERN (grep -E) is in FILE on
# at least N lines; a count taken right after an asynchronous step would
# depend on how fast its writer got the CPU.  (-s: a FILE not there yet
# is no error, only not yet.)
wait_count() {
	wait_at_least "$3" "$4" grep -Ecs "$2" "$1"
}

# The plant with a control FIFO and a trace; extra arguments go to it
# (--master-timeout: TEST_MASTER_TIMEOUT_S unless given).
start_plant() {
	case " $* " in
	*" --master-timeout "*) set -- "$@" ;;
	*) set -- --master-timeout "$TEST_MASTER_TIMEOUT_S" "$@" ;;
	esac
	case " $* " in
	*" --adc-rate "*) ;;
	*) [ -n "$TEST_ADC_RATE_HZ" ] && set -- --adc-rate "$TEST_ADC_RATE_HZ" "$@" ;;
	esac
	case " $* " in
	*" --period "*) ;;
	*) [ -n "$TEST_PLANT_PERIOD_MS" ] && set -- --period "$TEST_PLANT_PERIOD_MS" "$@" ;;
	esac
	"$B/vibro-plant" bus -i "$IF" --control "$T/plant.fifo" --trace "$T/trace.csv" "$@" \
		>"$T/plant.log" 2>&1 &
	PLANT=$!
	PIDS="$PIDS $PLANT"
	wait_for "$T/plant.log" 'vibro-plant bus: on' 20 || fail "the plant did not start"
}

# A large receive buffer (-r), as vibrod has: a candump the loaded host
# delays must not lose the frames the test then judges.  The ADC's sample
# frames (0x1A0, 0x2A0: two thirds of the bus at 1 kHz) stay out, by the
# kernel's filter (two inverse filters, joined: every identifier but
# those), because no test judges them from bus.log and a candump woken for
# each of them took a sixth of a one-CPU guest (top, reg_stuck, session
# 10).  A test that needs them runs its own candump (t_record_frames).
DUMP_FILTER="$IF,1A0~7FF,2A0~7FF,j"
start_dump() {
	candump -L -r 4194304 "$DUMP_FILTER" >"$T/bus.log" 2>&1 &
	DUMP=$!
	PIDS="$PIDS $DUMP"
}

# harness_conf FILE: appends to FILE the harness's value of each node
# timeout (TEST_HB_TIMEOUT_MS), of track_time_s (TEST_TRACK_TIME_S) and of
# confirm_timeout_s (TEST_CONFIRM_TIMEOUT_S) and, when set, of adc_rate_hz
# (TEST_ADC_RATE_HZ) and tick_hz (TEST_TICK_HZ) that FILE does not set itself.  A test that rewrites its configuration (and
# sends SIGHUP) calls it again.
harness_conf() {
	_nodes=""
	for _n in reg1 reg2 adc; do
		_has_key "$1" "${_n}_timeout_ms" || _nodes="$_nodes${_n}_timeout_ms = $TEST_HB_TIMEOUT_MS\n"
	done
	_limits=""
	_has_key "$1" track_time_s || _limits="track_time_s = $TEST_TRACK_TIME_S\n"
	_modes=""
	_has_key "$1" confirm_timeout_s || _modes="confirm_timeout_s = $TEST_CONFIRM_TIMEOUT_S\n"
	_control=""
	[ -n "$TEST_ADC_RATE_HZ" ] && ! _has_key "$1" adc_rate_hz && _control="adc_rate_hz = $TEST_ADC_RATE_HZ\n"
	[ -n "$TEST_TICK_HZ" ] && ! _has_key "$1" tick_hz && _control="${_control}tick_hz = $TEST_TICK_HZ\n"
	[ -z "$_nodes$_limits$_modes$_control" ] && return 0
	{
		printf '\n; test harness (tests/integration/lib.sh): timeouts a starved VM cannot trip\n'
		# shellcheck disable=SC2059
		[ -n "$_nodes" ] && printf "[nodes]\n$_nodes"
		# shellcheck disable=SC2059
		[ -n "$_limits" ] && printf "[limits]\n$_limits"
		# shellcheck disable=SC2059
		[ -n "$_modes" ] && printf "[modes]\n$_modes"
		# shellcheck disable=SC2059
		[ -n "$_control" ] && printf "[control]\n$_control"
	} >>"$1"
	return 0
}

_has_key() {
	grep -Eq "^[[:space:]]*$2[[:space:]]*=" "$1" 2>/dev/null
}

# The daemon, logging to $T/vibrod.err; extra arguments go to it.  Its
# configuration (-c FILE, or $T/harness.conf when none is given, so that
# no /etc/vibrod/vibrod.conf of the host is read) gets harness_conf.
start_daemon() {
	_conf=""
	_prev=""
	for _a in "$@"; do
		case "$_prev" in -c | --config) _conf=$_a ;; esac
		_prev=$_a
	done
	if [ -z "$_conf" ]; then
		_conf=$T/harness.conf
		[ -e "$_conf" ] || echo "; built-in defaults but for the harness timeouts" >"$_conf"
		set -- -c "$_conf" "$@"
	fi
	harness_conf "$_conf"
	"$B/vibrod" -i "$IF" "$@" >"$T/vibrod.out" 2>"$T/vibrod.err" &
	DAEMON=$!
	PIDS="$PIDS $DAEMON"
}

plant_cmd() {
	echo "$*" >"$T/plant.fifo"
}

# Frames on the bus since line N of bus.log matching a candump -L pattern.
frames_after() {
	tail -n +"$1" "$T/bus.log" | grep -E "$2"
}

bus_lines() {
	wc -l <"$T/bus.log"
}

# bus_sync [LOG]: until candump has logged everything sent so far: a marker
# frame (0x5A5, an identifier no node of the rig uses) and its own line in
# LOG (default bus.log; the fault suite's ifdown judges a second candump's,
# the first one ends with the interface).  A loaded machine delays candump
# by seconds; judging its log right after an event must not depend on luck.
BUS_SYNC_N=0
bus_sync() {
	BUS_SYNC_N=$((BUS_SYNC_N + 1))
	_m=$(printf '5A5#%08X' "$BUS_SYNC_N")
	cansend "$IF" "$_m" || fail "cansend $_m failed"
	wait_for "${1:-$T/bus.log}" " $_m\$" 60 || fail "candump did not log the marker $_m in ${1:-$T/bus.log} within 60 s"
}

# detect_check HB_ID TIMEOUT_MS [N0]: the heartbeat timeout of node HB_ID
# (e.g. 711) judged on the bus (detect.py): vibrod's first fault EMCY after
# line N0 of bus.log not before TIMEOUT_MS after that node's last heartbeat
# (which may come before line N0), and not later than 500 ms past it but for
# the time vibrod itself was silent.
detect_check() {
	bus_sync
	_after=$(sed -n "${3:-1}s/^(\([0-9.]*\)).*/\1/p" "$T/bus.log")
	/usr/bin/python3 tests/integration/detect.py "$T/bus.log" "$1" "$2" 500 --after "${_after:-0}" ||
		fail "heartbeat timeout of 0x$1 judged on the bus: see the line above"
}

# expect_safe_fault N0 NAMES: vibrod reports FAULT with exactly the fault
# names NAMES (as in its JSON status, e.g. '"hb_reg2"'), and the last set
# points to both regulators since line N0 of bus.log are 0 Pa with the vent
# bit (0x0002).
expect_safe_fault() {
	bus_sync
	"$B/vibroctl" -i "$IF" --timeout 10 status --json >"$T/status.log" 2>&1 ||
		fail "vibroctl status failed"
	grep -q '"mode":"FAULT"' "$T/status.log" || fail "status is not FAULT: $(cat "$T/status.log")"
	grep -q "\"faults\":\[$2\]" "$T/status.log" ||
		fail "fault reason is not [$2]: $(cat "$T/status.log")"
	for _id in 210 211; do
		frames_after "$1" " $_id#" | tail -n 3 >"$T/sp.txt"
		[ -s "$T/sp.txt" ] || fail "no set point frames to $_id after the fault"
		grep -vq " $_id#02000000\$" "$T/sp.txt" && fail "set point $_id not 0/vent: $(cat "$T/sp.txt")"
	done
	return 0
}

# rig_conf PRESET ["KEY=VALUE ..."]: prints the [rig] section of that rig
# preset (vibro-plant rigs) and those model keys on top, and sets RIG_SETS to
# the same as vibro-plant --rig/--set options, so the plant plays the rig the
# daemon is configured for.
rig_conf() {
	RIG_SETS="--rig $1"
	printf '[rig]\npreset = %s\n' "$1"
	for _kv in ${2:-}; do
		echo "${_kv%%=*} = ${_kv#*=}"
		RIG_SETS="$RIG_SETS --set $_kv"
	done
}

# judge_plateaus "P1/P2:LAW:L ...": the plant's TRUE regime on every supply
# plateau of at least 3 s of $T/trace.csv (vibro-plant analyse over 2 s that
# end 0.2 s before the plateau does: the plateau is found to 5 kPa, so its
# last samples already belong to the next ramp; working body); prints one
# line per plateau and sets SEQ to the
# letters L of the plateaus matching a P1/P2:LAW entry in time order ('?'
# for a plateau with a law that is not the one listed for its supplies; the
# rest at 0/0 and supplies no entry lists are skipped).
judge_plateaus() {
	/usr/bin/python3 tests/integration/plateaus.py "$T/trace.csv" 3 >"$T/plateaus" ||
		fail "trace analysis failed"
	SEQ=""
	while read -r _p1 _p2 _t0 _t1; do
		# At rest there is no regime to judge, and the rest before the
		# program can be too short for analyse's window (how soon the
		# program starts after the trace does depends on the CPU).
		if [ "$_p1/$_p2" = 0/0 ]; then
			echo "supplies 0/0 kPa, $_t0..$_t1 s: at rest, not judged"
			continue
		fi
		# Supplies no step asked for: a ramp between two steps held
		# still, which only a stalled guest does (the plant's time runs
		# on while neither it nor vibrod is scheduled: a one-CPU guest
		# held 245/245 kPa for 3.3 s between 400/400 kPa and rest,
		# 2026-12-21).  Not a regime of the program's: not judged.
		_step=false
		for _e in $1; do
			[ "${_e%%:*}" = "$_p1/$_p2" ] && _step=true
		done
		if [ $_step = false ]; then
			echo "supplies $_p1/$_p2 kPa, $_t0..$_t1 s: no step's supplies (a ramp held still), not judged"
			continue
		fi
		_a=$(echo "$_t1" | awk '{ printf "%.3f", $1 - 2.2 }')
		_b=$(echo "$_t1" | awk '{ printf "%.3f", $1 - 0.2 }')
		"$B/vibro-plant" analyse "$T/trace.csv" --from "$_a" --to "$_b" >"$T/an" ||
			fail "vibro-plant analyse failed: $(cat "$T/an")"
		_law=$(sed -n 's/^chamber2: law \([a-z_]*\),.*/\1/p' "$T/an")
		echo "supplies $_p1/$_p2 kPa, $_t0..$_t1 s: working body $(sed -n 's/^chamber2: law //p' "$T/an")"
		_l="?"
		for _e in $1; do
			[ "${_e%:*}" = "$_p1/$_p2:$_law" ] && _l=${_e##*:}
		done
		SEQ="$SEQ$_l"
	done <"$T/plateaus"
}

# run_program SECONDS "MODE:N ...": the plant (with $RIG_SETS) and vibrod
# with $T/vibrod.conf, whose [program] autostarts and ends in idle; waits
# up to SECONDS for IDLE to be confirmed, fails on any FAULT or when MODE
# was not confirmed exactly N times, prints the confirmations, and stops
# both (vibrod must exit 0 on SIGTERM).
run_program() {
	# shellcheck disable=SC2086
	start_plant $RIG_SETS
	start_daemon -c "$T/vibrod.conf"
	wait_for "$T/vibrod.err" 'program autostart' 30 || fail "program did not start"
	wait_for "$T/vibrod.err" 'mode: IDLE confirmed' "$1" || fail "program did not come back to IDLE"
	grep -q 'FAULT' "$T/vibrod.err" && fail "a fault during the program"
	grep 'confirmed' "$T/vibrod.err" | sed 's/^<[0-9]>//'
	for _mn in $2; do
		_n=$(grep -c "mode: ${_mn%:*} confirmed" "$T/vibrod.err")
		[ "$_n" -eq "${_mn#*:}" ] || fail "${_mn%:*} confirmed $_n times, want ${_mn#*:}"
	done
	sleep 1
	kill -TERM $DAEMON
	wait $DAEMON || fail "vibrod exited with $?"
	kill $PLANT
	wait $PLANT 2>/dev/null
	tail -n 1 "$T/trace.csv" | awk -F, '{ exit !($9 < 100500 && $10 < 100500) }' ||
		fail "supplies not vented at the end"
}

# start_autovibration [PLANT ARGS]: the plant (default rig) and vibrod with
# $T/vibrod.conf; once vibrod is ready, `vibroctl mode autovibration
# --law harmonic` and wait until the observer confirmed it.
start_autovibration() {
	start_plant "$@"
	start_daemon -c "$T/vibrod.conf"
	wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
	"$B/vibroctl" -i "$IF" --timeout 10 mode autovibration --law harmonic >"$T/ctl.log" 2>&1 ||
		fail "mode autovibration refused: $(cat "$T/ctl.log")"
	wait_for "$T/vibrod.err" 'mode: AUTOVIBRATION confirmed' 60 || fail "autovibration never confirmed"
}
