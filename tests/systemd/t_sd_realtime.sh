# [realtime] priority and mlock under the shipped unit: refused, one warning
# each, and vibrod runs on with normal scheduling.  With the drop-in
# realtime.conf.example: SCHED_FIFO at that priority, memory locked, no
# warning, and only CAP_SYS_NICE and CAP_IPC_LOCK held.
. tests/systemd/lib.sh
mkdir -p /etc/vibrod
{ calm_conf; printf '[realtime]\npriority = 10\nmlock = true\n'; } >/etc/vibrod/$IF.conf
dropin=/etc/systemd/system/vibrod@$IF.service.d
# shellcheck disable=SC2086
start_plant $CALM_PLANT
sd_start "$UNIT"
pid=$(prop "$UNIT" MainPID)
chrt -p "$pid"
chrt -p "$pid" | grep -q 'SCHED_OTHER' || fail "vibrod is not SCHED_OTHER without the drop-in"
# journald files the start-up warnings asynchronously: wait for each, then
# count (a count taken at READY=1 could miss one).
for w in 'SCHED_FIFO refused' 'mlockall failed'; do
	wait_journal "$UNIT" "$w" 20 || fail "no '$w' warning within 20 s"
done
sleep 1
for w in 'SCHED_FIFO refused' 'mlockall failed'; do
	n=$(journal "$UNIT" | grep -c "$w")
	[ "$n" -eq 1 ] || fail "'$w' warned $n times, want once"
done
journal "$UNIT" | grep 'realtime'
mkdir -p "$dropin"
trap '_r=$?; rm -rf "$dropin"; systemctl daemon-reload; (exit $_r); sd_cleanup' EXIT
cp /usr/share/doc/vibrod/realtime.conf.example "$dropin/realtime.conf"
systemctl daemon-reload
timeout 90 systemctl restart "$UNIT" || fail "restart with the drop-in failed"
pid=$(prop "$UNIT" MainPID)
chrt -p "$pid"
chrt -p "$pid" | grep -q 'SCHED_FIFO' || fail "vibrod is not SCHED_FIFO with the drop-in"
chrt -p "$pid" | grep -q 'priority: 10' || fail "vibrod's priority is not 10"
lck=$(awk '/^VmLck:/ { print $2 }' /proc/"$pid"/status)
[ "${lck:-0}" -gt 0 ] || fail "no locked memory (VmLck $lck kB)"
eff=$(awk '/^CapEff:/ { print $2 }' /proc/"$pid"/status)
# CAP_IPC_LOCK = 14, CAP_SYS_NICE = 23: 0x804000.
[ "$eff" = 0000000000804000 ] || fail "CapEff $eff, want CAP_SYS_NICE and CAP_IPC_LOCK only (0000000000804000)"
[ "$(journal "$UNIT" | grep -c 'SCHED_FIFO refused\|mlockall failed')" -eq 2 ] ||
	fail "warnings after the restart with the drop-in"
echo "ok: refused with one warning each, granted by the drop-in (VmLck $lck kB)"
