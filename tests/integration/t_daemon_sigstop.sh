# Say the right cause (issue 12, 7): after SIGSTOP longer than its
# heartbeat timeouts vibrod reports its own stall first, not the nodes,
# which were alive all along (the regulators' EMCY "master heartbeat lost"
# is the stall's effect).  With the harness's timeouts (a starved VM trips
# neither): the stop outlasts vibrod's node timeouts by 2 s, and the
# regulators' master timeout (3 s) fires during it, so their EMCYs are there.
. tests/integration/lib.sh
start_plant --master-timeout 3
start_dump
start_daemon
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
stop_s=$((TEST_HB_TIMEOUT_MS / 1000 + 2))
kill -STOP $DAEMON
sleep "$stop_s"
kill -CONT $DAEMON
wait_for "$T/vibrod.err" 'FAULT' 20 || fail "no FAULT after a $stop_s s stop"
grep 'FAULT' "$T/vibrod.err" | head -n 1 >"$T/first"
grep -q 'vibrod was not scheduled for [0-9]* ms' "$T/first" ||
	fail "the first FAULT is not the stall: $(cat "$T/first")"
bus_sync
grep -Eq ' 09[01]#3081' "$T/bus.log" || fail "no regulator EMCY 0x8130 (master heartbeat lost) during the stop"
sleep 2
"$B/vibroctl" -i "$IF" --timeout 10 status --json >"$T/status.log" 2>&1 || fail "vibroctl status failed"
grep -q '"stall"' "$T/status.log" || fail "stall not in the status: $(cat "$T/status.log")"
grep -Eq '"hb_(reg1|reg2|adc)"' "$T/status.log" &&
	fail "live nodes reported lost: $(cat "$T/status.log")"
kill -0 $DAEMON || fail "vibrod died"
