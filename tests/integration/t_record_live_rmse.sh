# The live figure is the one reported (issue 14.4): in harmonic
# autovibration on the default rig, the chamber pressures vibrod estimated
# at its ticks (its recorder's CSV), against the plant's truth aligned on
# bus time (t_unix): within 2x (+1 point) of the batch replay of the same
# recorded frames at the same ticks (vibrod --replay --ticks: a loaded VM
# skips ticks), and within RMSE_MAX % of the gauge supply (`vibroctl plot
# --no-plots`, as the demo's summary).  Before the clock offset was read in
# a bracket (canbus_rt_offset) the truth was up to 0.75 ms off the frames,
# 3-4 % of gauge here; 30 % was the bound then.
. tests/integration/lib.sh
RMSE_MAX=${RMSE_MAX:-10}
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
"$B/vibrod" --replay "$log" --ticks "${log%.log}.csv" --out "$T/replay.csv" -c "$T/vibrod.conf" \
	2>"$T/replay.err" ||
	fail "replay failed: $(cat "$T/replay.err")"
"$B/vibroctl" plot --no-plots --trace "$T/trace.csv" "$log" "$T/replay.csv" >"$T/score-replay.txt" 2>&1 ||
	fail "vibroctl plot of the replay failed: $(cat "$T/score-replay.txt")"
sed 's/^/replay: /' "$T/score-replay.txt"
awk -v max="$RMSE_MAX" 'FNR == 1 { f++ }
	$1 == "rmse" && $2 == "AUTOVIBRATION:harmonic" { a[f] = $4; b[f] = $7; n[f]++ }
	END {
		if (n[1] != 1 || n[2] != 1) exit 1
		printf "live %.1f / %.1f %%, replay %.1f / %.1f %% of gauge supply\n", a[1], b[1], a[2], b[2]
		exit !(a[1] <= max && b[1] <= max && a[1] <= 2 * a[2] + 1 && b[1] <= 2 * b[2] + 1)
	}' "$T/score.txt" "$T/score-replay.txt" ||
	fail "live RMSE in harmonic autovibration above $RMSE_MAX % or beyond 2x the replay's (or not scored)"
exit 0
