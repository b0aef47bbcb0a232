#!/bin/sh
# t_vibroctl_plot.sh — vibroctl plot on a batch run: the plant's frames
# (vibro-plant run --candump) through vibrod --replay, scored against the
# same run's truth aligned on bus time.  The replay commands nothing, so it
# stays IDLE: its rows are labelled harmonic autovibration here to be
# scored.  Checks: five PNGs, the RMSE of the harmonic rows (the replay is
# within 4 % of gauge supply), the best-fitting lag within 1 ms, and the
# same truth shifted by 11.4 ms (the old demo's misalignment) found at
# -12..-10 ms: the lag check can fail.
set -u
B=${B:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() {
	echo "t_vibroctl_plot: $*"
	exit 1
}
"$B/vibro-plant" run --duration 4 --candump "$tmp/r.log" --trace "$tmp/t.csv" >/dev/null 2>&1 ||
	fail "vibro-plant run failed"
t0=$(head -n 1 "$tmp/r.log" | sed 's/^(\([0-9.]*\)).*/\1/')
# The batch run's bus clock: the first frame at t0 is plant time 0.
for shift in 0 0.0114; do
	awk -F, -v t0="$t0" -v d="$shift" 'NR == 1 { print "t_s,t_unix," substr($0, index($0, ",") + 1); next }
		{ printf "%s,%.6f,%s\n", $1, $1 + t0 + d, substr($0, index($0, ",") + 1) }' "$tmp/t.csv" \
		>"$tmp/trace-$shift.csv"
done
"$B/vibrod" --replay "$tmp/r.log" --out "$tmp/e0.csv" 2>/dev/null || fail "replay failed"
awk -F, 'BEGIN { OFS = "," } NR > 1 { $2 = "AUTOVIBRATION"; $3 = 1; $14 = "harmonic" } { print }' \
	"$tmp/e0.csv" >"$tmp/e.csv"
"$B/vibroctl" plot -o "$tmp/png" --trace "$tmp/trace-0.csv" "$tmp/r.log" "$tmp/e.csv" >"$tmp/out" 2>&1 ||
	fail "vibroctl plot failed: $(cat "$tmp/out")"
cat "$tmp/out"
for f in motion pressures spectrum modes lateness; do
	head -c 4 "$tmp/png/$f.png" 2>/dev/null | grep -q PNG || fail "$f.png missing or not a PNG"
done
awk '$1 == "rmse" && $2 == "AUTOVIBRATION:harmonic" { ok = $4 < 4 && $7 < 4 }
	/^lag/ { l1 = $(NF - 4) + 0; l2 = $(NF - 1) + 0; lag = l1 <= 1 && l1 >= -1 && l2 <= 1 && l2 >= -1 }
	END { exit !(ok && lag) }' "$tmp/out" || fail "RMSE above 4 % or lag beyond 1 ms"
"$B/vibroctl" plot --no-plots --trace "$tmp/trace-0.0114.csv" "$tmp/r.log" "$tmp/e.csv" >"$tmp/out2" 2>&1
grep '^lag' "$tmp/out2"
awk '/^lag/ { l1 = $(NF - 4) + 0; l2 = $(NF - 1) + 0; exit !(l1 <= -10 && l1 >= -12 && l2 <= -10 && l2 >= -12) }' \
	"$tmp/out2" || fail "an 11.4 ms misalignment not found by the lag"
echo "t_vibroctl_plot: ok"
