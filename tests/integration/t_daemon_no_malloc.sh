# No heap allocation after start-up: vibrod runs under a malloc-counting
# shim (LD_PRELOAD) that arms at READY=1; through steady running, a node
# fault, status updates to systemd and the safe stop, it must count zero.
. tests/integration/lib.sh
/usr/bin/python3 tests/integration/notify_listen.py "$T/notify.sock" >"$T/notify.log" 2>&1 &
PIDS="$PIDS $!"
wait_for "$T/notify.log" listening 20 || fail "notify listener did not start"
start_plant
LD_PRELOAD=$B/tests/malloc_count.so VIBRO_MALLOC_REPORT=$T/malloc.txt \
	NOTIFY_SOCKET=$T/notify.sock start_daemon
wait_for "$T/notify.log" '^READY=1' 30 || fail "no READY=1"
sleep 1.5
plant_cmd "silent adc"
wait_for "$T/vibrod.err" 'FAULT: heartbeat of node 0x20' 20 || fail "no fault"
sleep 1
kill -TERM $DAEMON
wait $DAEMON || fail "vibrod exited with $?"
[ -s "$T/malloc.txt" ] || fail "the shim wrote no report (not preloaded?)"
cat "$T/malloc.txt"
grep -q 'before_ready=[1-9]' "$T/malloc.txt" || fail "shim counted nothing at start-up: not active"
grep -q 'after_ready=0$' "$T/malloc.txt" || fail "allocations after READY: $(cat "$T/malloc.txt")"
