# The [program] of the config, run at start: IDLE -> AIR_CUSHION ->
# AUTOVIBRATION(harmonic) -> AIR_CUSHION_HIGH -> IDLE on the default rig
# (Table 1 row 1: both chambers 40 mm, so only the harmonic law), each step
# confirmed by vibrod's observer, and each regime checked against the
# plant's TRUE motion (vibro-plant analyse over its trace), not the daemon's
# opinion.  The other laws run on their own rigs: t_modes_laws,
# t_modes_full_program.
. tests/integration/lib.sh
cat >"$T/vibrod.conf" <<'CONF'
[program]
autostart = true
step = air_cushion 3
step = autovibration:harmonic 5
step = air_cushion_high 3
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
# The harmonic step is 5 s: the regime is confirmed while the
# self-excitation still builds up, and the judged window should see it
# settled.
judge_plateaus "10/10:air_cushion:C 60/100:harmonic:H 400/400:air_cushion:U"
[ "$SEQ" = CHU ] || fail "true regimes in order: '$SEQ', want CHU (cushion, harmonic, high cushion)"
tail -n 1 "$T/trace.csv" | awk -F, '{ exit !($9 < 100500 && $10 < 100500) }' ||
	fail "supplies not vented at the end"
