# SIGHUP: a valid file is reloaded (RELOADING=1 ... READY=1), a broken one is
# refused with its file:line and the running configuration is kept; the
# daemon keeps running either way.
. tests/integration/lib.sh
/usr/bin/python3 tests/integration/notify_listen.py "$T/notify.sock" >"$T/notify.log" 2>&1 &
PIDS="$PIDS $!"
wait_for "$T/notify.log" listening 20 || fail "notify listener did not start"
printf '[control]\nstatus_period_ms = 100\n' >"$T/vibrod.conf"
start_plant
NOTIFY_SOCKET=$T/notify.sock start_daemon -c "$T/vibrod.conf"
wait_for "$T/notify.log" '^READY=1' 30 || fail "no READY=1"
printf '[control]\nstatus_period_ms = 200\n' >"$T/vibrod.conf"
harness_conf "$T/vibrod.conf"
kill -HUP $DAEMON
wait_for "$T/vibrod.err" 'reload: configuration reloaded' 20 || fail "valid reload not done"
# READY=1 follows the log line; the listener may write it a moment later.
n=0
until [ "$(grep -c '^READY=1' "$T/notify.log")" -ge 2 ]; do
	n=$((n + 1))
	[ $n -le 100 ] || fail "no READY=1 within 20 s of the reload"
	sleep 0.2
done
# The listener writes in arrival order, so RELOADING=1 is in by now.
grep -q '^RELOADING=1' "$T/notify.log" || fail "no RELOADING=1"
printf '[control]\nstatus_period_ms = 200\n\n[bogus]\nx = 1\n' >"$T/vibrod.conf"
harness_conf "$T/vibrod.conf"
kill -HUP $DAEMON
wait_for "$T/vibrod.err" 'reload: keeping the running configuration' 20 || fail "bad reload not refused"
grep -q 'vibrod.conf:4: unknown section \[bogus\]' "$T/vibrod.err" || fail "bad reload message lacks file:line"
sleep 1
kill -0 $DAEMON || fail "vibrod died on a bad reload"
kill -TERM $DAEMON
wait $DAEMON || fail "vibrod exited with $? after the reloads"
