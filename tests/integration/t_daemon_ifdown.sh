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
_end=$(($(date +%s) + 20))
until [ "$(grep -c ' 701#05$' "$T/bus.log")" -ge 3 ]; do
	[ "$(date +%s)" -le "$_end" ] ||
		fail "vibrod heartbeat did not resume ($(grep -c ' 701#05$' "$T/bus.log") in 20 s)"
	sleep 0.2
done
kill -0 $DAEMON || fail "vibrod exited instead of recovering"
[ "$(grep -c 'reopening' "$T/vibrod.err")" -eq 1 ] || fail "loss logged more than once"
