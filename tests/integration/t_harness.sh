# The harness itself: two processes of the project exchange a frame on vcan0
# and the receiver decodes what the sender meant.  vibroctl monitor listens,
# vibroctl send transmits an EMCY of regulator 1 built from signal values.
. tests/integration/lib.sh
"$B/vibroctl" -i "$IF" --timeout 20 monitor --count 1 --json >"$T/mon.log" 2>"$T/mon.err" &
MON=$!
# Until the monitor has it: sent before the monitor bound, a frame is not
# seen, and a loaded VM starts it late.  It stops after the first one.
_end=$(($(date +%s) + 20))
while kill -0 $MON 2>/dev/null; do
	[ "$(date +%s)" -le "$_end" ] || fail "the monitor received nothing in 20 s"
	"$B/vibroctl" -i "$IF" send REG1_EMCY code=0xFF01 detail=7 2>"$T/send.err" ||
		fail "vibroctl send failed"
	sleep 0.5
done
wait $MON || fail "the monitor received nothing"
grep -q '"frame":"REG1_EMCY"' "$T/mon.log" || fail "wrong frame received: $(cat "$T/mon.log")"
grep -q '"code":65281,"error_register":0,"detail":7' "$T/mon.log" ||
	fail "wrong signal values: $(cat "$T/mon.log")"
