# The live figure is the one reported (issue 14.4): in harmonic
# autovibration on the default rig, the chamber pressures vibrod estimated
# at its ticks (its recorder's CSV), against the plant's truth aligned on
# bus time (t_unix), within RMSE_MAX % of the gauge supply
# (`vibroctl plot --no-plots`, which the demo's summary uses too).
. tests/integration/lib.sh
RMSE_MAX=${RMSE_MAX:-20}
mkdir -p "$T/rec"
printf '[record]\nenabled = true\ndir = %s\n[nodes]\nreg1_timeout_ms = 5000\nreg2_timeout_ms = 5000\nadc_timeout_ms = 5000\n' \
	"$T/rec" >"$T/vibrod.conf"
start_plant
start_daemon -c "$T/vibrod.conf"
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
"$B/vibroctl" -i "$IF" --timeout 10 mode autovibration --law harmonic >"$T/ctl.log" 2>&1 ||
	fail "mode autovibration refused: $(cat "$T/ctl.log")"
wait_for "$T/vibrod.err" 'mode: AUTOVIBRATION confirmed' 150 || fail "autovibration never confirmed"

sleep 5
kill -TERM $DAEMON
wait $DAEMON || fail "vibrod exited with $?"
log=$(ls "$T"/rec/vibrod-"$IF"-*.log | head -n 1)
"$B/vibroctl" plot --no-plots --trace "$T/trace.csv" "$log" "${log%.log}.csv" >"$T/score.txt" 2>&1 ||
	fail "vibroctl plot failed: $(cat "$T/score.txt")"
cat "$T/score.txt"
awk -v max="$RMSE_MAX" '$1 == "rmse" && $2 == "AUTOVIBRATION:harmonic" { n++; if ($4 > max || $7 > max) bad = 1 }
	END { exit !(n == 1 && !bad) }' "$T/score.txt" ||
	fail "live RMSE in harmonic autovibration above $RMSE_MAX % (or not scored)"
exit 0
