# vibrod against the plant: it starts the nodes that boot (NMT start to each),
# produces its own heartbeat, and tells systemd READY=1 once all required
# nodes are operational (a notify socket of ours stands in for systemd),
# and pets the watchdog at half its interval.
. tests/integration/lib.sh
/usr/bin/python3 tests/integration/notify_listen.py "$T/notify.sock" >"$T/notify.log" 2>&1 &
wait_for "$T/notify.log" listening 20 || fail "notify listener did not start"
start_dump
sleep 1
start_plant
# A 1 s watchdog: vibrod must pet it every 0.5 s from its control loop.
WATCHDOG_USEC=1000000 NOTIFY_SOCKET=$T/notify.sock start_daemon
wait_for "$T/notify.log" '^READY=1' 30 || fail "no READY=1 within 30 s"
wait_for "$T/notify.log" '^STATUS=mode=IDLE' 10 || fail "no STATUS= line"
# Three pets at least; a loaded VM may take longer than 1.5 s to show them.
_end=$(($(date +%s) + 20))
until [ "$(grep -c '^WATCHDOG=1' "$T/notify.log")" -ge 3 ]; do
	[ "$(date +%s)" -le "$_end" ] ||
		fail "only $(grep -c '^WATCHDOG=1' "$T/notify.log") WATCHDOG=1 in 20 s (1 s watchdog)"
	sleep 0.2
done
kill -TERM $DAEMON
wait $DAEMON || fail "vibrod exited with $?"
kill $DUMP $PLANT
for n in 10 11 20; do
	grep -q " 000#01$n\$" "$T/bus.log" || fail "no NMT start for node 0x$n"
done
hb=$(grep -c ' 701#05$' "$T/bus.log")
[ "$hb" -ge 5 ] || fail "only $hb operational heartbeats of vibrod (node 1) on the bus"
grep -q '^STOPPING=1' "$T/notify.log" || fail "no STOPPING=1"
