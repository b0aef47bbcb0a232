# systemctl start vibrod@vcan0 with the rig on the bus: active, its STATUS=
# line in systemctl status, and the daemon runs as the transient service
# user with no capability at all (effective, permitted, bounding, ambient:
# /proc/PID/status), no new privileges, a seccomp filter, and its folders.
. tests/systemd/lib.sh
start_plant
sd_start "$UNIT"
[ "$(prop "$UNIT" ActiveState)" = active ] || fail "$UNIT is $(prop "$UNIT" ActiveState), not active"
# STATUS= comes at READY and every second after.
_end=$(($(date +%s) + 20))
until systemctl status "$UNIT" --no-pager >"$T/status.log" 2>&1 &&
	grep -q 'Status: "mode=IDLE .*fault=' "$T/status.log"; do
	[ "$(date +%s)" -le "$_end" ] || fail "no STATUS line in systemctl status: $(cat "$T/status.log")"
	sleep 0.5
done
grep 'Status:' "$T/status.log"
pid=$(prop "$UNIT" MainPID)
[ "$pid" -gt 0 ] || fail "no main PID"
st=/proc/$pid/status
grep -E '^(Name|Uid|Gid|Cap[A-Za-z]*|NoNewPrivs|Seccomp):' "$st"
grep -q '^Name:[[:space:]]*vibrod$' "$st" || fail "main PID $pid is not vibrod: $(grep Name: "$st")"
uid=$(awk '/^Uid:/ { print $3 }' "$st")
[ "$uid" -ne 0 ] || fail "vibrod runs with effective uid 0"
user=$(ps -o user= -p "$pid")
[ "$user" = vibrod ] || fail "vibrod runs as '$user' (uid $uid), not the dynamic user vibrod"
for c in CapEff CapPrm CapBnd CapAmb CapInh; do
	v=$(awk -v c="$c:" '$1 == c { print $2 }' "$st")
	[ "$v" = 0000000000000000 ] || fail "$c of vibrod is $v, want none"
done
grep -q '^NoNewPrivs:[[:space:]]*1' "$st" || fail "NoNewPrivs is not set"
grep -q '^Seccomp:[[:space:]]*2' "$st" || fail "no seccomp filter"
for d in /run/vibrod/$IF /var/lib/vibrod/$IF /var/log/vibrod/$IF; do
	[ -d "$d" ] || fail "$d (RuntimeDirectory/StateDirectory/LogsDirectory) is missing"
done
journal "$UNIT" | grep -q 'running as root' && fail "vibrod warned that it runs as root"
wait_journal "$UNIT" "on $IF: waiting for nodes" 20 || fail "no start line of vibrod in the journal"
# The service user can do all it needs: a status request is answered.
"$B/vibroctl" -i "$IF" --timeout 10 status >"$T/ctl.log" 2>&1 || fail "vibroctl status: $(cat "$T/ctl.log")"
echo "ok: $UNIT active as $user (uid $uid), no capabilities"
