# A hung daemon: SIGSTOP to vibrod under pressure.  The regulators vent on
# their own when its heartbeat stops (EMCY heartbeat from both, supplies at
# atmosphere in the plant's true trace), then systemd's watchdog
# (WatchdogSec=2) kills vibrod and restarts it, and the new one is READY.
. tests/systemd/lib.sh
mkdir -p /etc/vibrod
calm_conf >/etc/vibrod/$IF.conf
# The regulators' real master timeout (tests/integration/lib.sh gives the
# plant a starvation-proof 10 s unless told): their vent is what is tested.
# shellcheck disable=SC2086
start_plant $CALM_ADC --master-timeout "$REAL_MASTER_TIMEOUT_S"
start_dump
sd_start "$UNIT"
pressurise
pid=$(prop "$UNIT" MainPID)
t0=$(date +%s.%N)
kill -STOP "$pid"
_end=$(($(date +%s) + 60))
until [ "$(prop "$UNIT" NRestarts)" -ge 1 ] && [ "$(prop "$UNIT" ActiveState)" = active ] &&
	[ "$(prop "$UNIT" MainPID)" != "$pid" ]; do
	[ "$(date +%s)" -le "$_end" ] || fail "no watchdog restart within 60 s: $(systemctl status "$UNIT" --no-pager 2>&1 | tail -n 12)"
	sleep 0.3
done
t1=$(date +%s.%N)
echo "restarted: pid $pid -> $(prop "$UNIT" MainPID), $(echo "$t0 $t1" | awk '{ printf "%.1f", $2 - $1 }') s after SIGSTOP"
wait_journal "$UNIT" '[Ww]atchdog timeout' 20 || fail "systemd did not log a watchdog timeout"
bus_sync
# The plant's view between the SIGSTOP and the restart.
for id in 090 091; do
	awk -v a="$t0" -v b="$t1" -v id="$id" '{ t = substr($1, 2, length($1) - 2) + 0 }
		t >= a && t <= b && $3 ~ "^" id "#3081" { n++ } END { exit !n }' "$T/bus.log" ||
		fail "no heartbeat-lost EMCY from $id between SIGSTOP and the restart"
done
trace_past "$t1" # the trace is written in blocks
awk -F, -v a="$t0" -v b="$t1" 'NR > 1 && NF >= 12 && $2 >= a && $2 <= b && $9 < 100500 && $10 < 100500 { n++ }
	END { exit !n }' "$T/trace.csv" || fail "the plant's supplies were never vented between SIGSTOP and the restart"
echo "ok: vented on the heartbeat timeout, restarted by the watchdog"
