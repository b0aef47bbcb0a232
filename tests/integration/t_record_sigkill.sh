# SIGKILL of a recording vibrod loses at most the last second: the last
# frame and the last tick row on disk are at most 1 s older than the kill.
. tests/integration/lib.sh
mkdir -p "$T/rec"
start_plant
start_daemon --record-dir "$T/rec"
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
sleep 3
t_kill=$(date +%s.%N)
kill -KILL $DAEMON
wait $DAEMON 2>/dev/null
log=$(ls "$T"/rec/vibrod-"$IF"-*.log | tail -n 1)
/usr/bin/python3 tests/integration/record_check.py last "$log" "${log%.log}.csv" "$t_kill" \
	>"$T/check.log" 2>&1
rc=$?
cat "$T/check.log"
[ $rc -eq 0 ] || fail "more than the last second lost: $(cat "$T/check.log")"
exit 0
