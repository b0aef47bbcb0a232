# A fault injected mid-program: regulator 1 falls silent while the rig
# vibrates.  vibrod goes to FAULT, both regulators are commanded to 0 with
# the vent bit, the reason is on the bus, the plant's supplies really vent,
# and only a reset (with the node back) leaves FAULT.  REG1's timeout is
# the real one, judged on the bus from its last heartbeat.
. tests/integration/lib.sh
printf '[program]\nautostart = true\nstep = autovibration:harmonic 60\n[nodes]\nreg1_timeout_ms = %s\n' \
	"$REAL_HB_TIMEOUT_MS" >"$T/vibrod.conf"
start_dump
start_plant
start_daemon -c "$T/vibrod.conf"
wait_for "$T/vibrod.err" 'mode: AUTOVIBRATION confirmed' 60 || fail "autovibration not confirmed"
n0=$(bus_lines)
plant_cmd "silent reg1"
wait_for "$T/vibrod.err" 'FAULT: heartbeat of node 0x10' 20 || fail "no fault for the silent regulator"
detect_check 710 "$REAL_HB_TIMEOUT_MS" "$n0"
expect_safe_fault "$n0" '"hb_reg1"'
# The plant's supplies vent (trace columns 9, 10: absolute Pa); the last
# trace line may be half written, so the one before is judged.
_end=$(($(date +%s) + 20))
until tail -n 2 "$T/trace.csv" | head -n 1 | awk -F, '{ exit !(NF >= 12 && $9 < 101000 && $10 < 101000) }'; do
	[ "$(date +%s)" -le "$_end" ] || fail "plant supplies did not vent: $(tail -n 2 "$T/trace.csv" | head -n 1)"
	sleep 0.2
done
"$B/vibroctl" -i "$IF" --timeout 5 reset >"$T/reset1.log" 2>&1 && fail "reset accepted with the node still silent"
grep -q 'IN_FAULT' "$T/reset1.log" || fail "reset refusal: $(cat "$T/reset1.log")"
plant_cmd "talk reg1"
l0=$(wc -l <"$T/vibrod.err")
# Accepted once vibrod has the node's heartbeat again: on a loaded host that
# can take a while, so ask until it is (bounded), instead of once after a sleep.
_end=$(($(date +%s) + 20))
until "$B/vibroctl" -i "$IF" --timeout 5 reset >"$T/reset2.log" 2>&1; do
	[ "$(date +%s)" -le "$_end" ] || fail "reset refused 20 s after the node came back: $(cat "$T/reset2.log")"
	sleep 0.5
done
# Its own line, after the reset: 'IDLE' alone is in the log since the start.
wait_after "$T/vibrod.err" "$l0" 'fault reset by command .*: IDLE' 10 || fail "not back in IDLE after the reset"
