#!/bin/sh
# vibroctl against a scripted "daemon" on vcan0 (cansend plays vibrod's
# status frames and replies): status, status --json/--follow, mode with an
# accepted and a rejected reply, reset without a reply, and the exact bytes
# of a mode command on the bus.  Needs vcan0 up (tests/vm/run provides it).
set -u
B=${B:-build}
T=${T:-$(mktemp -d)}
name=t_vibroctl_vcan
ctl=$B/vibroctl
fail() { echo "$name: $*"; exit 1; }
# leave no candump/vibroctl of ours behind when a check fails half-way
trap 'kill $(jobs -p) 2>/dev/null' EXIT
[ -x "$ctl" ] || fail "$ctl is not built"

# One status burst of a daemon in AUTOVIBRATION/harmonic, P1 60 kPa, sent in
# one go by canplayer as a real daemon would (cansend per frame is too slow
# in the VM to look like one burst).
cat >"$T/burst.log" <<'LOG'
(0.000000) vcan0 181#0202310700000000
(0.000000) vcan0 281#5802640058026400
(0.000000) vcan0 381#89071706805712AC
(0.000000) vcan0 481#0000000001070000
LOG
burst() { canplayer -t -I "$T/burst.log"; }
# while_running PID CMD...: repeat CMD every 0.5 s while PID runs (at most
# 30 times), so the checks do not depend on how fast vibroctl starts
# listening (the VM, or a sanitizer build, can be slow).
while_running() {
	p=$1
	shift
	i=0
	while kill -0 "$p" 2>/dev/null && [ $i -lt 30 ]; do
		"$@"
		sleep 0.5
		i=$((i + 1))
	done
}

# 1. one decoded status line, JSON.  Each round sends a burst's tail first
# (no STATUS_MODE: what a reader that starts listening mid-burst sees) and
# the whole burst 0.3 s later: the line must be the whole burst's (a line
# without the mode was printed once in a one-CPU guest, 2026-12-21).
sed 1d "$T/burst.log" >"$T/tail.log"
tail_then_burst() {
	canplayer -t -I "$T/tail.log"
	sleep 0.3
	burst
}
"$ctl" -i vcan0 --timeout 15 status --json >"$T/st.json" 2>"$T/st.err" &
pid=$!
while_running $pid tail_then_burst
wait $pid || fail "status --json failed: $(cat "$T/st.err")"
grep -q '"mode":"AUTOVIBRATION".*"law":"harmonic".*"state":"CONFIRMED"' "$T/st.json" || fail "status --json: $(cat "$T/st.json")"
grep -q '"pk1_pa":60000,"pk2_pa":10000' "$T/st.json" || fail "status --json pressures: $(cat "$T/st.json")"
grep -q '"f1_hz":19.29' "$T/st.json" || fail "status --json frequency: $(cat "$T/st.json")"

# 2. --follow: one line per burst (counting from the first one it saw)
"$ctl" -i vcan0 status --follow >"$T/follow" 2>&1 &
pid=$!
i=0
until [ -s "$T/follow" ] || [ $i -ge 30 ]; do
	burst
	sleep 0.5
	i=$((i + 1))
done
# The lines of the bursts sent so far may still be on their way (a loaded
# VM delays vibroctl): count from a file that stopped growing for 1 s, and
# wait for each new line instead of sleeping and counting.
n_follow() { grep -c '^mode=AUTOVIBRATION' "$T/follow"; }
before=-1
i=0
while [ "$(n_follow)" != "$before" ]; do
	before=$(n_follow)
	i=$((i + 1))
	[ $i -le 30 ] || fail "status --follow never settled: $(cat "$T/follow")"
	sleep 1
done
for k in 1 2; do
	burst
	wait_n=$((before + k))
	i=0
	until [ "$(n_follow)" -ge $wait_n ]; do
		i=$((i + 1))
		[ $i -le 100 ] || fail "status --follow: no line for burst $k within 20 s: $(cat "$T/follow")"
		sleep 0.2
	done
done
# And no extra line for them.
sleep 1
kill $pid
after=$(n_follow)
[ $((after - before)) -eq 2 ] || fail "status --follow: expected 2 more lines for 2 bursts: $(cat "$T/follow")"
# Every line after the first is a whole burst; the first may begin mid-burst
# (vibroctl started listening while canplayer was sending: "mode=? ...").
tail -n +2 "$T/follow" | grep -v '^mode=AUTOVIBRATION .* pk1=60.0kPa .* f1=19.29Hz .* reply=7:ACCEPTED' | grep -q . &&
	fail "status --follow: incomplete line: $(cat "$T/follow")"

# 3. no daemon: clear failure
"$ctl" -i vcan0 --timeout 0.5 status >/dev/null 2>"$T/err"
[ $? -eq 1 ] || fail "status without a daemon must exit 1"
grep -q 'no status from vibrod on vcan0' "$T/err" || fail "no-daemon message: $(cat "$T/err")"

# 4. the bytes of a mode command
candump -n 1 -L vcan0,201:7FF >"$T/cmd.log" &
cpid=$!
sleep 1
"$ctl" -i vcan0 mode autovibration --law non_harmonic --p1 1.6 --p2 60kPa --seq 7 --no-wait || fail "mode --no-wait failed"
wait $cpid
grep -q ' 201#0701023258025802$' "$T/cmd.log" || fail "MODE_CMD bytes on the bus: $(cat "$T/cmd.log")"

# 4a. without --seq, continue after the daemon's counter reference
# (STATUS_MODE.last_seq 9 here), not after STATUS_TRACK.reply_seq, which
# echoes whatever was answered last (0x40 here, a BAD_FRAME): one malformed
# frame must not put the operator's tool behind (docs/protocol.md)
sed -e 's/181#0202310700000000/181#0202310900000000/' \
	-e 's/481#0000000001070000/481#0000000001400101/' "$T/burst.log" >"$T/burst9.log"
candump -n 1 -L vcan0,201:7FF >"$T/seq.log" &
cpid=$!
sleep 1
(for i in 1 2 3 4 5 6; do canplayer -t -I "$T/burst9.log"; sleep 0.3; done) &
bpid=$!
"$ctl" -i vcan0 --timeout 5 mode idle --no-wait || fail "mode idle --no-wait failed"
wait $cpid
wait $bpid
grep -q ' 201#0A01000000000000$' "$T/seq.log" || fail "expected seq 10 after last_seq 9: $(cat "$T/seq.log")"

# 4b. send: any frame from signal values
candump -n 1 -L vcan0,090:7FF >"$T/emcy.log" &
cpid=$!
sleep 1
"$ctl" -i vcan0 send REG1_EMCY code=0xFF01 detail=1 || fail "send REG1_EMCY failed"
wait $cpid
grep -q ' 090#01FF000100000000$' "$T/emcy.log" || fail "send REG1_EMCY bytes: $(cat "$T/emcy.log")"

# 5. accepted and rejected replies
"$ctl" -i vcan0 --timeout 15 mode pulsating --seq 8 >"$T/out" 2>&1 &
pid=$!
while_running $pid cansend vcan0 481#0000000000080000
wait $pid || fail "accepted mode command failed: $(cat "$T/out")"
grep -q 'MODE_CMD seq 8: ACCEPTED' "$T/out" || fail "accepted reply not shown: $(cat "$T/out")"
"$ctl" -i vcan0 --timeout 15 mode autovibration --law non_harmonic --seq 9 >"$T/out" 2>&1 &
pid=$!
while_running $pid cansend vcan0 481#0000000000090301
wait $pid
rc=$?
[ $rc -eq 1 ] || fail "rejected mode command exited $rc, expected 1"
grep -q 'rejected MODE_CMD seq 9: LAW_UNREACHABLE' "$T/out" || fail "reject reason not shown: $(cat "$T/out")"

# 6. reset with nobody answering
"$ctl" -i vcan0 --timeout 0.5 reset --seq 10 >/dev/null 2>"$T/err"
[ $? -eq 1 ] || fail "reset without a reply must exit 1"
grep -q 'no reply from vibrod to MODE_CMD seq 10 on vcan0' "$T/err" || fail "no-reply message: $(cat "$T/err")"

# 7. monitor: live decode, classic and CAN FD (vcan0 needs MTU 72 for FD)
mtu=$(cat /sys/class/net/vcan0/mtu)
if [ "$mtu" != 72 ]; then
	ip link set vcan0 down && ip link set vcan0 mtu 72 && ip link set vcan0 up ||
		fail "cannot set vcan0 MTU 72 for CAN FD"
fi
fdframe="2A0##1$(printf '01%0126d' 0)"
pair() { cansend vcan0 710#05 && cansend vcan0 "$fdframe"; }
"$ctl" -i vcan0 --fd --timeout 15 monitor --count 2 --json >"$T/mon" 2>&1 &
pid=$!
while_running $pid pair
wait $pid || fail "monitor --count 2 failed: $(cat "$T/mon")"
if [ "$mtu" != 72 ]; then
	ip link set vcan0 down && ip link set vcan0 mtu "$mtu" && ip link set vcan0 up
fi
grep -q '"iface":"vcan0","frame":"REG1_HB".*"state":"OPERATIONAL"' "$T/mon" || fail "monitor: heartbeat: $(cat "$T/mon")"
grep -q '"frame":"ADC_SAMPLES_FD".*"seq":1,' "$T/mon" || fail "monitor: CAN FD samples: $(cat "$T/mon")"
exit 0
