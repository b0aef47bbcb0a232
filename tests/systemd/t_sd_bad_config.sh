# A broken /etc/vibrod/vcan0.conf: the unit fails with status 78
# (EX_CONFIG), the journal names file:line, and RestartPreventExitStatus=78
# keeps systemd from a restart loop (one start, no restart, in 5 s).
. tests/systemd/lib.sh
mkdir -p /etc/vibrod
printf '[control]\nstatus_period_ms = 100\n[bogus]\nx = 1\n' >/etc/vibrod/$IF.conf
timeout 60 systemctl start "$UNIT" && fail "$UNIT started with a broken config"
sleep 5 # RestartSec=1: a loop would have restarted several times by now
systemctl status "$UNIT" --no-pager >"$T/status.log" 2>&1
cat "$T/status.log"
[ "$(prop "$UNIT" ActiveState)" = failed ] || fail "$UNIT is $(prop "$UNIT" ActiveState), not failed"
[ "$(prop "$UNIT" ExecMainStatus)" = 78 ] || fail "exit status $(prop "$UNIT" ExecMainStatus), want 78"
[ "$(prop "$UNIT" NRestarts)" = 0 ] || fail "$(prop "$UNIT" NRestarts) restarts, want none"
# Each start of vibrod reports the broken line once: count them.
journal "$UNIT" >"$T/journal.log"
n=$(grep -c "$IF.conf:3: unknown section \[bogus\]" "$T/journal.log")
[ "$n" -eq 1 ] || fail "vibrod started $n times (file:line reports in the journal), want 1: $(cat "$T/journal.log")"
echo "ok: failed with 78, started once"
