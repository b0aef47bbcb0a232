# The recorder (daemon/record.c) against an independent candump in the same
# run: every frame candump saw while vibrod recorded is in the recording,
# received ones with the same kernel timestamp, vibrod's own matched to the
# nearest earlier copy, and the recorder dropped nothing;
# the log replays (vibrod --replay) and decodes (vibroctl decode); the CSV
# has one row per tick; recording goes on through a SIGHUP.
. tests/integration/lib.sh
mkdir -p "$T/rec"
# Big receive queues asked for on both sides (vibrod does not apply [can]
# rcvbuf yet); what the kernel still drops for each of them is counted
# (SO_RXQ_OVFL, candump -d) and is the only difference allowed.
printf '[can]\nrcvbuf = 8388608\n[nodes]\nreg1_timeout_ms = 5000\nreg2_timeout_ms = 5000\nadc_timeout_ms = 5000\n' >"$T/big.conf"
candump -L -d -r 8388608 "$IF" >"$T/bus.log" 2>&1 &
DUMP=$!
PIDS="$PIDS $DUMP"
start_plant
start_daemon -c "$T/big.conf" --record-dir "$T/rec"
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
sleep 3
log=$(ls "$T"/rec/vibrod-"$IF"-*.log 2>/dev/null | head -n 1)
csv=${log%.log}.csv
[ -n "$log" ] && [ -e "$csv" ] || fail "no recording in $T/rec: $(ls "$T/rec")"
case $(basename "$log") in
vibrod-"$IF"-20[0-9][0-9][01][0-9][0-3][0-9]T[0-9][0-9][0-9][0-9][0-9][0-9].[0-9][0-9][0-9]Z.log) ;;
*) fail "recording not named after its start time: $log" ;;
esac
# SIGHUP (reload + write out): recording goes on through it; within 3 s
# (the loop may be seconds behind in a starved VM) the file holds frames
# at most 0.25 s older than the signal.  (The periodic write-out, frames
# held 0.2 s for time order then written every 0.2 s, would meet that
# too: this checks that a reload does not stall the recorder.)
t_hup=$(date +%s.%N)
kill -HUP $DAEMON
_end=$(($(date +%s) + 3))
until tail -n 1 "$log" | awk -v t="$t_hup" '{ s = substr($1, 2, length($1) - 2); exit !(s + 0 > t - 0.25) }'; do
	[ "$(date +%s)" -le "$_end" ] ||
		fail "3 s after SIGHUP the last recorded frame is old: $(tail -n 1 "$log") (signal at $t_hup)"
	sleep 0.05
done
sleep 2
kill -TERM $DAEMON
wait $DAEMON || fail "vibrod exited with $?"
# Every frame vibrod sent is on the bus; candump has logged them once it
# logs a marker sent after them (outside the recording's window).
bus_sync
kill $DUMP
drops=$(sed -n 's/.*stopped (\([0-9]*\) received frames dropped.*/\1/p' "$T/vibrod.err")
[ -n "$drops" ] || fail "vibrod did not say how many frames the kernel dropped"
# The recorder's own losses: none, or the comparison below would have to
# excuse them (a ring of 16384 entries drained every 20 ms has room for
# seconds of this bus).
closed=$(grep 'recording in .* closed' "$T/vibrod.err")
echo "$closed" | grep -q ', 0 entries dropped (ring full), 0 records dropped (disk)' ||
	fail "the recorder lost entries: ${closed:-no closing line}"
/usr/bin/python3 tests/integration/record_check.py frames "$log" "$T/bus.log" "$drops" \
	>"$T/check.log" 2>&1
rc=$?
cat "$T/check.log"
[ $rc -eq 0 ] || fail "recording differs from candump: $(cat "$T/check.log")"
grep -q 'recorder' "$T/vibrod.err" && fail "recorder complained: $(grep recorder "$T/vibrod.err")"
# One CSV row per tick that ran: the rows and the periods vibrod skipped
# (a starved VM skips many) make up the span at the tick rate (1 kHz; the
# harness's TEST_TICK_HZ in a one-CPU guest).
hz=${TEST_TICK_HZ:-1000}
skipped=$(sed -n 's/.*stopped (.*, \([0-9]*\) tick periods skipped).*/\1/p' "$T/vibrod.err")
[ -n "$skipped" ] || fail "vibrod did not say how many tick periods it skipped"
awk -F, -v sk="$skipped" -v hz="$hz" 'NR == 1 { if ($1 != "t_unix") exit 1; next }
	NR == 2 { t0 = $1 } { t1 = $1; n++ }
	END { span = t1 - t0; printf "csv: %d rows + %d skipped periods over %.3f s\n", n, sk, span
	      exit !(span > 3 && n + sk > 0.97 * span * hz && n + sk < 1.03 * span * hz + 50) }' "$csv" ||
	fail "CSV rows + skipped ticks do not make $hz Hz"
"$B/vibroctl" decode "$log" >"$T/decoded.txt" 2>"$T/decode.err" || fail "vibroctl decode failed"
grep -q STATUS_PRESSURE "$T/decoded.txt" || fail "decode shows no STATUS_PRESSURE"
"$B/vibrod" --replay "$log" --out "$T/replay.csv" 2>"$T/replay.err" || fail "replay failed"
grep -q ' 0 bad lines' "$T/replay.err" || fail "replay: $(cat "$T/replay.err")"
exit 0
