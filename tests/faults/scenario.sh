# tests/faults/scenario.sh NAME — one scenario of the fault suite (see
# tests/faults/suite.sh), on the vcan0 bus it is given.  Sourced helpers
# come from tests/integration/lib.sh (B, T, IF, start_plant, ...).  The
# scenario injects its fault at $t0 (CLOCK_REALTIME, the clock candump
# stamps frames with), lets judge.py measure on the bus, asserts, and writes
# its row "name|detection ms|safe ms|end state|frames refused" to $T/row.
. tests/integration/lib.sh
NAME=$1
# The VM runs code ~8x slower and its timers are late: a detection is
# accepted up to this much after the configured timeout (the figure printed
# is the measured one).  A guest with one CPU is busy all the time (the
# rig at 1 kHz, docs/reliability.md "One virtual CPU"): reg_stuck's
# detection there read 1860 ms for its 1 s track time, the plant and
# vibrod each late to see the injection; it gets twice the slack.
[ "$ONE_CPU" = 1 ] && _slack=1000 || _slack=500
SLACK_MS=${VIBRO_FAULT_SLACK_MS:-$_slack}
# The timeouts a scenario tests are the real ones, given explicitly; every
# other node timeout is the harness's (lib.sh), which a starved VM does not
# trip, so a fault seen is the one injected.
HB_TIMEOUT_MS=$REAL_HB_TIMEOUT_MS                  # [nodes] *_timeout_ms default
MASTER_TIMEOUT_MS=$((REAL_MASTER_TIMEOUT_S * 1000)) # vibro-plant --master-timeout default
TRACK_MS=$((REAL_TRACK_TIME_S * 1000)) # [limits] track_time_s default
: >"$T/inject.log"
printf '[modes]\nconfirm_timeout_s = 120\n' >"$T/vibrod.conf"

# real_timeout NODE: NODE's heartbeat timeout in vibrod.conf is the real
# one; real_track: [limits] track_time_s is.
real_timeout() {
	printf '[nodes]\n%s_timeout_ms = %s\n' "$1" "$HB_TIMEOUT_MS" >>"$T/vibrod.conf"
}

real_track() {
	printf '[limits]\ntrack_time_s = %s\n' "$REAL_TRACK_TIME_S" >>"$T/vibrod.conf"
}

now_s() { date +%s.%N; }

base() {
	start_dump
	start_plant "$@"
	start_daemon -c "$T/vibrod.conf"
	wait_for "$T/vibrod.err" 'ready' 60 || fail "vibrod not ready"
}

ctl() {
	"$B/vibroctl" -i "$IF" --timeout 10 "$@" >"$T/ctl.log" 2>&1 || fail "vibroctl $*: $(cat "$T/ctl.log")"
}

# Both supplies at 400 kPa (air cushion at high pressure): a rig with
# something to vent.  Waits for the plant's true supplies, not for the
# observer's confirmation, which a starved VM can take long to give.
pressurize() {
	ctl mode air_cushion_high
	_end=$(($(date +%s) + 90))
	until tail -n 1 "$T/trace.csv" | awk -F, '{ exit !($9 > 490000 && $10 > 490000) }'; do
		[ "$(date +%s)" -le "$_end" ] || fail "supplies not at 400 kPa 90 s after the mode command"
		sleep "$POLL_S"
	done
}

# Still heading for (or in) AIR_CUSHION_HIGH, no FAULT.
expect_kept() {
	status
	[ "$MODE" != FAULT ] && grep -q '"target_mode":"AIR_CUSHION_HIGH"' "$T/status.log" ||
		fail "not AIR_CUSHION_HIGH any more: $(cat "$T/status.log")"
}

status() {
	"$B/vibroctl" -i "$IF" --timeout 10 status --json >"$T/status.log" 2>&1 || fail "vibroctl status failed"
	MODE=$(sed -n 's/.*"mode":"\([A-Z_]*\)".*/\1/p' "$T/status.log")
	FAULTS=$(sed -n 's/.*"faults":\[\([^]]*\)\].*/\1/p' "$T/status.log" | tr -d '"')
}

# judge [ARGS]: judge.py over the bus so far; sets J (its JSON), DET, SAFE,
# REG_EMCY, VENTED (ms or null) and fails on any bad frame of ours.
judge() {
	bus_sync "${BUS:-$T/bus.log}"
	/usr/bin/python3 tests/faults/judge.py "$B/vibroctl" "${BUS:-$T/bus.log}" "$t0" \
		--injected "$T/inject.log" "$@" >"$T/judge.json" || fail "judge.py failed"
	J=$(cat "$T/judge.json")
	echo "judge: $J"
	DET=$(jval detect_ms)
	SAFE=$(jval safe_ms)
	FROM_LAST=$(jval from_last_ms)
	LAST=$(jval last_ms)
	# The safe state, ms after the node's last heartbeat (the table's figure
	# for the timeout scenarios).
	SAFE_FROM_LAST=$(since_last "$SAFE")
	REG_EMCY=$(jval reg_emcy_ms)
	VENTED=$(jval vented_ms)
	[ "$(jval bad_n)" = 0 ] || fail "frames of ours that fail the decoder or [limits]: $J"
	[ "$(jval ours)" -gt 0 ] || fail "no frame of ours on the bus"
}

jval() {
	/usr/bin/python3 -c 'import json,sys; v=json.load(open(sys.argv[1]))[sys.argv[2]]; print("null" if v is None else v)' \
		"$T/judge.json" "$1"
}

# le A B: A (ms, not null) <= B.
le() {
	[ "$1" != null ] && awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'
}

# A FAULT detected within LIMIT ms of the fault and the safe state (both
# set points 0 with vent) on the bus within one control tick of it (1 ms;
# same burst of frames).
expect_detect_safe() {
	le "$DET" "$1" || fail "detection $DET ms, want <= $1 ms"
	expect_safe_at_detect
}

expect_safe_at_detect() {
	le "$SAFE" "$(awk -v d="$DET" 'BEGIN { print d + 1.5 }')" ||
		fail "safe state at $SAFE ms, detection at $DET ms: want within a tick"
}

expect_fault() {
	status
	[ "$MODE" = FAULT ] || fail "mode $MODE, want FAULT: $(cat "$T/status.log")"
	for _f in "$@"; do
		echo ",$FAULTS," | grep -q ",$_f," || fail "fault $_f missing from [$FAULTS]"
	done
	FLIST=$FAULTS # for the row: the recovery's status overwrites FAULTS
}

# The fault has cleared: a reset brings the rig back to IDLE.  vibrod
# refuses it (IN_FAULT) while a node it lost has not been heard again,
# which a starved vibrod may not have read yet: asked again until the
# refusal ends (20 s), every refusal logged.
expect_recovery() {
	sleep 1
	_end=$(($(date +%s) + 20))
	until "$B/vibroctl" -i "$IF" --timeout 10 reset >"$T/ctl.log" 2>&1; do
		echo "reset refused: $(tail -n 1 "$T/ctl.log")"
		[ "$(date +%s)" -le "$_end" ] || fail "reset refused for 20 s: $(cat "$T/ctl.log")"
		sleep 0.5
	done
	_end=$(($(date +%s) + 20))
	while status && [ "$MODE" != IDLE ]; do
		[ "$(date +%s)" -le "$_end" ] || fail "mode $MODE 20 s after the reset, want IDLE"
		# vibrod itself not scheduled for longer than its shortest node
		# timeout is a FAULT of its own, "stall" alone, which a starved
		# one-CPU guest gave right after adc_silent's reset (562 ms,
		# 2026-12-21): nothing of the scenario's fault, so reset again.
		if [ "$MODE" = FAULT ] && grep -q '"faults":\["stall"\]' "$T/status.log"; then
			echo "vibrod stalled after the recovery (FAULT stall): reset again"
			"$B/vibroctl" -i "$IF" --timeout 10 reset >"$T/ctl.log" 2>&1 ||
				echo "reset refused: $(tail -n 1 "$T/ctl.log")"
		fi
		sleep 0.5
	done
}

# Stops vibrod (SIGTERM, must exit 0) and sets REFUSED from its counters.
stop_daemon() {
	kill -TERM "$DAEMON"
	wait "$DAEMON" || fail "vibrod exited with $? on SIGTERM"
	C=$(sed -n 's/^<[0-9]>counters: //p' "$T/vibrod.err")
	echo "vibrod counters: $C"
	REFUSED=$(echo "$C" | sed -n 's/.* accepted, \([0-9]*\) refused.*/\1/p')
	DROPS=$(echo "$C" | sed -n 's/.*rejected (mod 256), \([0-9]*\) dropped.*/\1/p')
	IMPOST=$(echo "$C" | sed -n 's/.* \([0-9]*\) on our own IDs.*/\1/p')
	[ -n "$REFUSED" ] || fail "no counters line from vibrod"
}

row() { # detect safe endstate ("null": none on the bus)
	echo "$NAME|$1|$2|$3|$REFUSED" | sed 's/null/-/g' >"$T/row"
}

# ---- scenarios -------------------------------------------------------------

# A heartbeat timeout of TIMEOUT ms judged on the bus alone (judge
# --last-of): the event (vibrod's FAULT, or the regulators' EMCY) not before
# the timeout after the node's last heartbeat, nor later than SLACK_MS past
# it; whenever the plant read its FIFO or the script ran.
expect_timeout_on_bus() { # TIMEOUT_MS
	[ "$FROM_LAST" != null ] || fail "no last heartbeat before the event on the bus: $J"
	le "$(($1 - 2))" "$FROM_LAST" || fail "event $FROM_LAST ms after the last heartbeat: before the $1 ms timeout"
	le "$FROM_LAST" $(($1 + SLACK_MS)) || fail "event $FROM_LAST ms after the last heartbeat, want <= $1 + $SLACK_MS ms"
}

# Both regulators report vented, within SLACK_MS of their EMCY.
expect_vented() {
	[ "$VENTED" != null ] && le "$VENTED" "$(awk -v e="$REG_EMCY" -v s="$SLACK_MS" 'BEGIN { print e + s }')" ||
		fail "regulators vented at $VENTED ms, their EMCY at $REG_EMCY ms"
}

# since_last MS: MS (after t0) as ms after the last heartbeat judged.
since_last() {
	awk -v s="$1" -v l="$LAST" 'BEGIN { if (s == "null" || l == "null") print "-"; else printf "%.1f", s - l }'
}

node_silent() { # NODE HEXID FAULT
	real_timeout "$1"
	base
	pressurize
	t0=$(now_s)
	plant_cmd "silent $1"
	wait_for "$T/vibrod.err" "FAULT: heartbeat of node $2" 20 || fail "no fault for the silent $1"
	judge --last-of "7${2#0x}"
	expect_timeout_on_bus "$HB_TIMEOUT_MS"
	expect_safe_at_detect
	expect_fault "$3"
	plant_cmd "talk $1"
	expect_recovery
	stop_daemon
	row "$FROM_LAST" "$SAFE_FROM_LAST" "FAULT [$FLIST]"
}

sc_adc_silent() { node_silent adc 0x20 hb_adc; }
sc_reg1_silent() { node_silent reg1 0x10 hb_reg1; }

sc_reg_stuck() {
	real_track
	# Pressurised at a quarter of the ramp rate: with the real 1 s track
	# time a starved plant lagged the 200 kPa/s ramp by over 20 kPa for
	# 1 s (one virtual CPU: FAULT track_reg1,track_reg2 before the fault
	# was injected).  The scenario's fault comes at steady state.  With
	# one CPU the regulators lagged even the 50 kPa/s ramp by 49 kPa for
	# 1 s (2026-12-21, 73a8f1a): there 10 kPa/s, 40 s to 400 kPa.
	_ramp=50000
	[ "$ONE_CPU" = 1 ] && _ramp=10000
	printf '[modes]\nramp_pa_s = %s\n' "$_ramp" >>"$T/vibrod.conf"
	base
	pressurize
	t0=$(now_s)
	plant_cmd "stuck reg2 150000"
	wait_for "$T/vibrod.err" 'FAULT: ' 20 || fail "no fault for the stuck regulator"
	sleep 1
	judge
	expect_detect_safe $((TRACK_MS + SLACK_MS))
	expect_fault track_reg2
	plant_cmd clear
	expect_recovery
	stop_daemon
	row "$DET" "$SAFE" "FAULT [$FLIST]"
}

# A regulator 20 times slower reaches 400 kPa after about 4 s, twice the
# 2 s ramp: it does not follow its set point, FAULT.
sc_reg_late() {
	real_track
	base --fault 'late reg1 20'
	t0=$(now_s)
	ctl mode air_cushion_high
	wait_for "$T/vibrod.err" 'FAULT: ' 30 || fail "no fault for the late regulator"
	sleep 1
	judge
	expect_detect_safe $((2000 + TRACK_MS + SLACK_MS))
	expect_fault track_reg1
	plant_cmd clear
	expect_recovery
	stop_daemon
	row "$DET" "$SAFE" "FAULT [$FLIST]"
}

# Accelerometer noise x10 (0.5 -> 5 m/s^2) or a clipped channel while
# vibrating: whatever the observer makes of it, nothing we send leaves the
# limits, and the rig either holds its regime or is safe.
degraded_signal() { # FAULT-SWITCH
	start_dump
	start_autovibration
	t0=$(now_s)
	plant_cmd "$1"
	sleep 8
	judge
	status
	case "$MODE" in
	AUTOVIBRATION) end="AUTOVIBRATION kept" ;;
	FAULT)
		le "$SAFE" "$(awk -v d="$DET" 'BEGIN { print d + 1.5 }')" || fail "FAULT but not safe: $J"
		end="FAULT [$FAULTS]"
		;;
	*) fail "mode $MODE after '$1'" ;;
	esac
	plant_cmd clear
	[ "$MODE" = FAULT ] && expect_recovery
	stop_daemon
	row "$DET" "$SAFE" "$end"
}

sc_noise_x10() { degraded_signal 'noise 5'; }
sc_clip_adc2() { degraded_signal 'clip adc2 5'; }

# Every identifier of the protocol, every DLC 0..8, random payloads: every
# frame the decoder refuses is counted, vibrod survives, and nothing it
# sends leaves the limits.
sc_dlc_random() {
	base
	t0=$(now_s)
	/usr/bin/python3 tests/faults/inject.py "$IF" "$T/inject.log" dlc 10 || fail "injector failed"
	t0_injected
	sleep 2
	judge
	kill -0 "$DAEMON" || fail "vibrod died"
	status
	end="$MODE${FAULTS:+ [$FAULTS]}"
	# What vibrod should have refused: the injected frames on identifiers it
	# receives that the decoder rejects (the plant sends only valid ones).
	bad_in=$("$B/vibroctl" decode "$T/inject.log" --json |
		grep -vE '"id":(0|128|1793|129|528|529|385|641|897|1153),' | grep -c '"error"')
	ours_in=$(grep -cE ' (000|080|701|081|210|211|181|281|381|481)#' "$T/inject.log")
	stop_daemon
	echo "injected: $(wc -l <"$T/inject.log") frames, $bad_in invalid on our receive IDs, $ours_in on our own IDs"
	[ "$DROPS" = 0 ] || fail "the kernel dropped $DROPS frames: the accounting below would not be exact"
	[ "$REFUSED" = "$bad_in" ] || fail "vibrod refused $REFUSED frames, $bad_in were invalid"
	[ "$IMPOST" = "$ours_in" ] || fail "vibrod counted $IMPOST frames on its own IDs, $ours_in were sent"
	row "${DET}" "${SAFE}" "$end" # no recovery step: see the table note
}

# Random identifiers, lengths and payloads as fast as vcan takes them, 10 s.
sc_flood() {
	base
	pressurize
	t0=$(now_s)
	timeout 10 cangen "$IF" -g 0 -I r -L r -D r -v >"$T/cangen.out" 2>&1
	# cangen -v prints "  vcan0  5A1#11.22.33": as candump -L lines for the judge.
	sed -n 's/^ *\([a-z0-9]*\)  *\([0-9A-F]*#[0-9A-FR.]*\) *$/(0.0) \1 \2/p' "$T/cangen.out" |
		tr -d . | sed 's/^(00) /(0.0) /' >"$T/inject.log"
	echo "cangen sent $(wc -l <"$T/inject.log") frames in 10 s"
	sleep 2
	kill -0 "$DAEMON" || fail "vibrod died in the flood"
	judge
	status
	end="$MODE${FAULTS:+ [$FAULTS]}"
	if [ "$MODE" = FAULT ]; then
		le "$SAFE" "$(awk -v d="$DET" 'BEGIN { print d + 1.5 }')" || fail "FAULT but not safe: $J"
		expect_recovery
	fi
	stop_daemon
	row "$DET" "$SAFE" "$end"
}

# A foreign node sends our heartbeat and status: counted and logged, and it
# changes nothing in vibrod.
sc_impostor() {
	base
	pressurize
	t0=$(now_s)
	/usr/bin/python3 tests/faults/inject.py "$IF" "$T/inject.log" impostor 3 || fail "injector failed"
	t0_injected
	judge
	grep -q 'another node sends on 0x701' "$T/vibrod.err" || fail "impostor not reported"
	expect_kept
	n_in=$(wc -l <"$T/inject.log")
	stop_daemon
	[ "$IMPOST" = "$n_in" ] || fail "vibrod counted $IMPOST impostor frames, $n_in were sent"
	row "log" "-" "AIR_CUSHION_HIGH kept, $IMPOST counted"
}

# MODE_CMD seq 200 accepted; seq 200 again and seq 199 (to IDLE) ignored.
sc_stale_seq() {
	base
	t0=$(now_s)
	/usr/bin/python3 tests/faults/inject.py "$IF" "$T/inject.log" seq || fail "injector failed"
	status
	grep -q '"last_seq":200' "$T/status.log" || fail "seq 200 not the last accepted: $(cat "$T/status.log")"
	grep -q '"target_mode":"AIR_CUSHION"' "$T/status.log" || fail "a stale command was obeyed: $(cat "$T/status.log")"
	rej=$(sed -n 's/.*"reject_count":\([0-9]*\).*/\1/p' "$T/status.log")
	[ "$rej" -ge 2 ] || fail "stale and duplicate commands not counted: reject_count $rej"
	judge
	stop_daemon
	row "-" "-" "AIR_CUSHION, $rej ignored"
}

sc_ifdown() {
	base
	pressurize
	t0=$(now_s)
	ip link set "$IF" down
	wait_for "$T/vibrod.err" "CAN interface $IF: .*reopening" 20 || fail "loss of $IF not noticed"
	sleep 1
	# candump ends with the interface: a second one watches it come back
	# (vibrod reopens on its 1 Hz housekeeping, after this candump starts).
	t_up=$(now_s)
	ip link set "$IF" up
	candump -L -r 4194304 "$DUMP_FILTER" >"$T/bus2.log" 2>&1 &
	PIDS="$PIDS $!"
	wait_for "$T/vibrod.err" "CAN interface $IF is up again: reopened" 20 || fail "no reopen"
	sleep 2
	BUS=$T/bus2.log judge --after "$t_up"
	for id in 0x210 0x211; do
		jval first_sp_after | grep -q "'$id': '${id#0x}#02000000'" ||
			fail "first set point $id after the interface came back is not 0/vent: $J"
	done
	expect_fault can_error
	expect_recovery
	stop_daemon
	row "log" "$SAFE" "FAULT [$FLIST], 0/vent first"
}

# The fault time of an injection: when inject.py sent its first frame.
t0_injected() {
	t0=$(sed -n '1s/^(\([0-9.]*\)).*/\1/p' "$T/inject.log")
	[ -n "$t0" ] || fail "nothing injected"
}

sc_busoff() {
	base
	pressurize
	t0=$(now_s)
	/usr/bin/python3 tests/faults/inject.py "$IF" "$T/inject.log" busoff || fail "injector failed"
	t0_injected
	wait_for "$T/vibrod.err" 'FAULT: CAN controller bus-off' 20 || fail "bus-off not turned into a fault"
	sleep 1
	judge
	expect_detect_safe $((SLACK_MS))
	expect_fault bus_off
	expect_recovery
	stop_daemon
	row "$DET" "$SAFE" "FAULT [$FLIST]"
}

# vibrod killed: the regulators vent on their own heartbeat consumer.
sc_sigkill() {
	base --master-timeout "$REAL_MASTER_TIMEOUT_S"
	pressurize
	bus_sync
	n0=$(bus_lines)
	t0=$(now_s)
	kill -KILL "$DAEMON"
	wait "$DAEMON" 2>/dev/null
	# After the kill: an EMCY of a starved moment before it must not do.
	wait_after "$T/bus.log" "$n0" ' 09[01]#3081' 30 || fail "no regulator EMCY 0x8130 within 30 s of the SIGKILL"
	sleep 1
	judge --last-of 701
	expect_timeout_on_bus "$MASTER_TIMEOUT_MS"
	expect_vented
	start_daemon -c "$T/vibrod.conf"
	wait_for "$T/vibrod.err" 'ready' 60 || fail "a new vibrod not ready"
	status
	stop_daemon
	row "$FROM_LAST (regulators)" "$(since_last "$VENTED") (vented)" "vented; restart: $MODE"
}

# SIGSTOP for 3 s: the regulators vent on their own; on SIGCONT vibrod's
# first set points are 0/vent and it is in FAULT.
sc_sigstop() {
	# vibrod's real node timeouts too: its stall detection is relative to
	# the shortest, and a 3 s stop must be a stall (0/vent first).
	real_timeout reg1
	real_timeout reg2
	real_timeout adc
	base --master-timeout "$REAL_MASTER_TIMEOUT_S"
	pressurize
	t0=$(now_s)
	kill -STOP "$DAEMON"
	sleep 3
	t_cont=$(now_s)
	kill -CONT "$DAEMON"
	sleep 2
	judge --after "$t_cont" --last-of 701
	expect_timeout_on_bus "$MASTER_TIMEOUT_MS"
	expect_vented
	for id in 0x210 0x211; do
		jval first_sp_after | grep -q "'$id': '${id#0x}#02000000'" ||
			fail "first set point $id after SIGCONT is not 0/vent: $J"
	done
	expect_fault
	expect_recovery
	stop_daemon
	row "$FROM_LAST (regulators)" "$(since_last "$VENTED") (vented)" "FAULT [$FLIST], 0/vent first"
}

# The configuration replaced by garbage, then SIGHUP: refused, the running
# configuration kept, nothing else changes.
sc_garbage_config() {
	base
	pressurize
	t0=$(now_s)
	head -c 4096 /dev/urandom >"$T/vibrod.conf"
	kill -HUP "$DAEMON"
	wait_for "$T/vibrod.err" 'reload: keeping the running configuration' 20 || fail "garbage not refused"
	sleep 1
	judge
	expect_kept
	stop_daemon
	row "log" "-" "AIR_CUSHION_HIGH kept"
}

# No space left where vibrod's log goes: it keeps controlling (a node
# silenced on top of that still gives FAULT and the safe state on the bus).
sc_disk_full() {
	real_timeout reg1
	mkdir -p "$T/full"
	mount -t tmpfs -o size=16k tmpfs "$T/full" || fail "cannot mount a small tmpfs"
	dd if=/dev/zero of="$T/full/fill" bs=1k count=64 2>/dev/null
	start_dump
	start_plant
	harness_conf "$T/vibrod.conf"
	"$B/vibrod" -i "$IF" -c "$T/vibrod.conf" >"$T/full/vibrod.out" 2>"$T/full/vibrod.err" &
	DAEMON=$!
	PIDS="$PIDS $DAEMON"
	_i=0
	until "$B/vibroctl" -i "$IF" --timeout 2 status --json >"$T/status.log" 2>&1 && grep -q '"mode":"IDLE"' "$T/status.log"; do
		_i=$((_i + 1))
		[ "$_i" -lt 30 ] || fail "vibrod with a full disk never reached IDLE"
		sleep 1
	done
	t0=$(now_s)
	plant_cmd "silent reg1"
	# Its log is what is full: the status says when the fault is there.
	_end=$(($(date +%s) + 20))
	until status && [ "$MODE" = FAULT ]; do
		[ "$(date +%s)" -le "$_end" ] || fail "no FAULT 20 s after 'silent reg1': $(cat "$T/status.log")"
		sleep 0.5
	done
	judge --last-of 710
	expect_timeout_on_bus "$HB_TIMEOUT_MS"
	expect_safe_at_detect
	expect_fault hb_reg1
	plant_cmd "talk reg1"
	sleep 1
	expect_recovery
	kill -TERM "$DAEMON"
	wait "$DAEMON" || fail "vibrod exited with $? on SIGTERM"
	umount "$T/full"
	REFUSED="-"
	row "$FROM_LAST" "$SAFE_FROM_LAST" "FAULT [hb_reg1], reset: IDLE"
}

"sc_$NAME"
