# The interface goes down and comes back: vibrod keeps the safe state, says
# so once, reopens by itself and resumes its heartbeat, without a restart.
. tests/integration/lib.sh
start_plant
start_daemon
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
ip link set "$IF" down
wait_for "$T/vibrod.err" "CAN interface $IF: .*reopening" 20 || fail "loss of $IF not noticed"
sleep 1
ip link set "$IF" up
wait_for "$T/vibrod.err" "CAN interface $IF is up again: reopened" 20 || fail "no reopen"
start_dump
sleep 2
kill -0 $DAEMON || fail "vibrod exited instead of recovering"
hb=$(grep -c ' 701#05$' "$T/bus.log")
[ "$hb" -ge 3 ] || fail "vibrod heartbeat did not resume ($hb in 2 s)"
[ "$(grep -c 'reopening' "$T/vibrod.err")" -eq 1 ] || fail "loss logged more than once"
