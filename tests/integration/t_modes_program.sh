# The [program] of the config, run at start: IDLE -> AIR_CUSHION ->
# AUTOVIBRATION(harmonic) -> AIR_CUSHION_HIGH -> IDLE on the default rig,
# each step confirmed by vibrod's observer, and each regime checked against
# the plant's TRUE motion (its trace), not the daemon's opinion.  (The
# non-harmonic and pulsating laws are not reachable with the calibrated
# model yet: docs/model.md.)
. tests/integration/lib.sh
cat >"$T/vibrod.conf" <<'CONF'
[program]
autostart = true
step = air_cushion 2
step = autovibration:harmonic 2
step = air_cushion_high 2
step = idle until_confirmed
CONF
start_plant
start_daemon -c "$T/vibrod.conf"
wait_for "$T/vibrod.err" 'program autostart' 30 || fail "program did not start"
wait_for "$T/vibrod.err" 'mode: IDLE confirmed' 120 || fail "program did not come back to IDLE"
for m in AIR_CUSHION AUTOVIBRATION AIR_CUSHION_HIGH; do
	grep -q "mode: $m confirmed" "$T/vibrod.err" || fail "$m never confirmed"
done
grep -q 'FAULT' "$T/vibrod.err" && fail "a fault during the program"
sleep 1
kill -TERM $DAEMON
wait $DAEMON || fail "vibrod exited with $?"
kill $PLANT
wait $PLANT 2>/dev/null
/usr/bin/python3 tests/integration/regimes.py "$T/trace.csv" 1.5 >"$T/regimes.log" ||
	fail "trace analysis failed"
cat "$T/regimes.log"
# p1 p2 (kPa gauge) seconds mean_mm amp_mm f_hz, in program order:
awk '
	$1 == 10 && $2 == 10 && $5 < 0.5 && $4 > 0.05 { s = s "C" }
	$1 == 60 && $2 == 100 && $5 > 3 && $6 > 12 && $6 < 22 { s = s "H" }
	$1 == 400 && $2 == 400 && $5 < 0.5 && $4 > 0.5 { s = s "U" }
	END { print s }' "$T/regimes.log" >"$T/seq"
grep -q '^CHU$' "$T/seq" || fail "true regimes in order: '$(cat "$T/seq")', want CHU (cushion, harmonic, high cushion)"
tail -n 1 "$T/trace.csv" | awk -F, '{ exit !($9 < 100500 && $10 < 100500) }' ||
	fail "supplies not vented at the end"
