# The harness itself: two processes of the project exchange a frame on vcan0
# and the receiver decodes what the sender meant.  vibroctl monitor listens,
# vibroctl send transmits an EMCY of regulator 1 built from signal values.
. tests/integration/lib.sh
"$B/vibroctl" -i "$IF" --timeout 20 monitor --count 1 --json >"$T/mon.log" 2>"$T/mon.err" &
MON=$!
sleep 2 # let the monitor bind before the frame goes out
"$B/vibroctl" -i "$IF" send REG1_EMCY code=0xFF01 detail=7 2>"$T/send.err" ||
	fail "vibroctl send failed"
wait $MON || fail "the monitor received nothing"
grep -q '"frame":"REG1_EMCY"' "$T/mon.log" || fail "wrong frame received: $(cat "$T/mon.log")"
grep -q '"code":65281,"error_register":0,"detail":7' "$T/mon.log" ||
	fail "wrong signal values: $(cat "$T/mon.log")"
