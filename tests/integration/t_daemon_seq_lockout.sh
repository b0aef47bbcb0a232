# One malformed frame must not lock out the operator (issue 12, 2), and a
# flood of refused commands is answered without flooding (issue 12, 5).
# Reproducer: `cansend 201#6401000000000000; cansend 201#0A` (idle with seq
# 0x64, then a 1-byte MODE_CMD) used to leave STATUS_TRACK.reply_seq at
# 0x0A, which vibroctl continued from: STALE_SEQ on every try.
. tests/integration/lib.sh
ctl="$B/vibroctl"
start_plant
start_dump
start_daemon
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
cansend "$IF" 201#6401000000000000
cansend "$IF" 201#0A
sleep 0.3
"$ctl" -i "$IF" --timeout 5 mode idle >"$T/idle.out" 2>"$T/idle.err" ||
	fail "mode idle after one malformed frame: $(cat "$T/idle.err")"
grep -q 'ACCEPTED' "$T/idle.out" || fail "mode idle not accepted: $(cat "$T/idle.out")"
"$ctl" -i "$IF" --timeout 5 reset >"$T/reset.out" 2>"$T/reset.err"
grep -q 'NOT_IN_FAULT' "$T/reset.err" ||
	fail "reset was not judged on its merits (expected NOT_IN_FAULT): $(cat "$T/reset.err")"
# A flood: 400 malformed commands, each with another counter in byte 0,
# within a second or so (canplayer, one burst).
/usr/bin/python3 -c '
for i in range(400):
    print("(%d.%06d) %s 201#%02X" % (i // 1000, (i % 1000) * 1000, "'"$IF"'", i % 256))
' >"$T/flood.log"
n0=$(bus_lines)
l0=$(wc -l <"$T/vibrod.err")
canplayer -I "$T/flood.log"
sleep 0.5
"$ctl" -i "$IF" --timeout 5 mode idle >"$T/idle2.out" 2>"$T/idle2.err" ||
	fail "mode idle after a flood: $(cat "$T/idle2.err")"
grep -q 'ACCEPTED' "$T/idle2.out" || fail "mode idle not accepted after a flood"
# Refusals beyond [limits] reject_rate_hz (10/s) are answered by
# STATUS_TRACK alone and not logged one by one; a count follows.
wait_for "$T/vibrod.err" 'refused commands not logged' 10 ||
	fail "no count of the refusals not logged"
logged=$(tail -n +"$((l0 + 1))" "$T/vibrod.err" | grep -c 'command frame rejected')
[ "$logged" -le 40 ] || fail "$logged refusals logged one by one for a flood of 400"
# Every refusal is answered: STATUS_TRACK with reply_result BAD_FRAME (byte
# 6 = 01) and the frame's byte 0 as reply_seq (byte 5), 256 values here.
bus_sync
tail -n +"$n0" "$T/bus.log" >"$T/flood-bus.log"
answered=$(grep ' 481#' "$T/flood-bus.log" | sed -n 's/.* 481#\(..........\)\(..\)01..$/\2/p' | sort -u | wc -l)
modes=$(grep -c ' 181#' "$T/flood-bus.log")
echo "flood of 400: $logged log lines, $answered of 256 counters answered, $modes STATUS_MODE"
[ "$answered" -ge 200 ] || fail "only $answered of 256 counters answered (candump may lose some, not this many)"
# The periodic status (10/s) plus the refusal bursts the rate limit lets
# through (10/s after a bucket of 10), over the bus time this took (a
# loaded VM takes longer): not one burst per refusal.
span=$(sed -n 's/^(\([0-9.]*\)).*/\1/p' "$T/flood-bus.log" | sed -n '1p;$p' | tr '\n' ' ')
max_modes=$(echo "$span" | awk '{ printf "%d", 20 * ($2 - $1) + 12 }')
echo "over $(echo "$span" | awk '{ printf "%.1f", $2 - $1 }') s of bus time: at most $max_modes STATUS_MODE"
[ "$max_modes" -lt 400 ] || fail "the flood took so long ($span) that the burst bound says nothing"
[ "$modes" -le "$max_modes" ] || fail "$modes status bursts for 400 refusals (at most $max_modes)"
kill -0 $DAEMON || fail "vibrod died"
