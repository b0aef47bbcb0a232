# A node falls silent: vibrod's heartbeat consumer fires, the rig goes to
# FAULT within a tick, both regulators are commanded to 0 with the vent bit,
# and the reason is on the bus (status fault bits) and in the log.
. tests/integration/lib.sh
start_dump
start_plant
start_daemon
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
n0=$(bus_lines)
plant_cmd "silent reg2"
wait_for "$T/vibrod.err" 'FAULT: heartbeat of node 0x11 \(REG2\) lost' 20 ||
	fail "no fault logged for the silent regulator"
sleep 1
"$B/vibroctl" -i "$IF" --timeout 10 status --json >"$T/status.log" 2>&1 ||
	fail "vibroctl status failed"
grep -q '"mode":"FAULT"' "$T/status.log" || fail "status is not FAULT: $(cat "$T/status.log")"
grep -q '"faults":\["hb_reg2"\]' "$T/status.log" || fail "fault reason missing: $(cat "$T/status.log")"
# Set points after the fault: 0 Pa, vent bit (0x0002) set, for both.
for id in 210 211; do
	frames_after "$n0" " $id#" | tail -n 3 >"$T/sp.txt"
	[ -s "$T/sp.txt" ] || fail "no set point frames to $id after the fault"
	grep -vq " $id#02000000\$" "$T/sp.txt" && fail "set point $id not 0/vent: $(cat "$T/sp.txt")"
done
frames_after "$n0" ' 081#10FF' >/dev/null || fail "no EMCY DAEMON_FAULT from vibrod"
kill -0 $DAEMON || fail "vibrod died"
