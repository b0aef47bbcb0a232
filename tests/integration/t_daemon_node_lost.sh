# A node falls silent: vibrod's heartbeat consumer fires, the rig goes to
# FAULT within a tick, both regulators are commanded to 0 with the vent bit,
# and the reason is on the bus (status fault bits) and in the log.  REG2's
# timeout is the real one (500 ms), judged on the bus from its last
# heartbeat; the other nodes have the harness's, so a starved VM cannot add
# faults of nodes that are alive.
. tests/integration/lib.sh
printf '[nodes]\nreg2_timeout_ms = %s\n' "$REAL_HB_TIMEOUT_MS" >"$T/vibrod.conf"
start_dump
start_plant
start_daemon -c "$T/vibrod.conf"
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
n0=$(bus_lines)
plant_cmd "silent reg2"
wait_for "$T/vibrod.err" 'FAULT: heartbeat of node 0x11 \(REG2\) lost' 20 ||
	fail "no fault logged for the silent regulator"
detect_check 711 "$REAL_HB_TIMEOUT_MS" "$n0"
expect_safe_fault "$n0" '"hb_reg2"'
frames_after "$n0" ' 081#10FF' >/dev/null || fail "no EMCY DAEMON_FAULT from vibrod"
kill -0 $DAEMON || fail "vibrod died"
