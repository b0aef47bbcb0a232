#!/bin/sh
# make demo — the simulated rig end to end.  On vcan0 (natively, or in the
# test VM when this kernel has no CAN), `vibro-plant bus` plays the rig and
# vibrod runs the P0 -> P3 program of tests/demo.conf: rest, air cushion,
# autovibration (harmonic, then non-harmonic), pulsating, air cushion at
# high pressure, rest, on the law rig of that file.  While it
# runs, one status line a second: mode, law (of the mode), the regime the
# observer sees, frequencies, amplitudes, and the estimated against the true
# chamber pressures.  Afterwards, in one folder
# (VIBRO_DEMO_OUT, default demo-out/): the recorded frames (candump format),
# the plant's true state, vibrod's log, and PNG plots made with gnuplot.
set -eu
OUT=${VIBRO_DEMO_OUT:-demo-out}
B=${B:-build}

if [ "${1:-}" = --inner ]; then
	# ---- inside the vcan session ------------------------------------------
	T=$(mktemp -d)
	candump -L -r 8388608 vcan0 >"$T/frames.log" 2>/dev/null &
	dump=$!
	# The plant plays the rig the daemon is configured for: [rig] as --set.
	rig=$(awk '/^\[/ { s = $0 } s == "[rig]" && /=/ { gsub(/ /, ""); printf " --set %s", $0 }' \
		tests/demo.conf)
	# shellcheck disable=SC2086
	"$B/vibro-plant" bus -i vcan0 --trace "$OUT/trace.csv" --trace-rate 1000 $rig \
		>"$OUT/plant.log" 2>&1 &
	plant=$!
	sleep 1
	"$B/vibrod" -c tests/demo.conf -i vcan0 >"$OUT/vibrod.log" 2>&1 &
	d=$!
	"$B/vibroctl" -i vcan0 --timeout 60 status --follow >"$T/status.log" 2>&1 &
	st=$!
	start=$(date +%s)
	echo "demo: the program runs (about a minute); one line a second:"
	while :; do
		sleep 1
		now=$(($(date +%s) - start))
		# The pressures swing at the vibration frequency, so compare means
		# over the last second: 10 status frames, 1000 trace rows (the last
		# trace row may be half written: skipped).
		est=$(tail -n 10 "$T/status.log" 2>/dev/null | awk '{
			for (i = 1; i <= NF; i++) { split($i, p, "="); v[p[1]] = p[2] }
			s1 += v["pk1"] + 0; s2 += v["pk2"] + 0; n++
			last = $0 }
			END { if (n) printf "%.1f %.1f %s", s1 / n, s2 / n, last }')
		true_pk=$(tail -n 1001 "$OUT/trace.csv" 2>/dev/null | head -n 1000 | awk -F, '
			NF >= 10 && $1 != "t_s" { s1 += $7; s2 += $8; n++ }
			END { if (n) printf "%.1f %.1f", s1 / n / 1e3 - 100, s2 / n / 1e3 - 100 }')
		echo "$true_pk $est" | awk -v t="$now" '
			NF < 5 { printf "  t=%3ds  waiting for vibrod ...\n", t; next }
			{
				for (i = 5; i <= NF; i++) { split($i, p, "="); v[p[1]] = p[2] }
				printf "  t=%3ds  %-16s law=%-12s seen=%-12s f1=%-8s f2=%-8s A1=%-8s A2=%-8s mean P_k1 est %5.1f / true %5.1f kPa, P_k2 est %5.1f / true %5.1f kPa\n",
					t, v["mode"], v["law"], v["regime"], v["f1"], v["f2"], v["a1"], v["a2"], $3, $1, $4, $2
			}'
		if grep -q 'mode: IDLE confirmed' "$OUT/vibrod.log" && grep -q 'program done' "$OUT/vibrod.log"; then
			break
		fi
		if grep -q 'FAULT' "$OUT/vibrod.log" || [ "$now" -gt 150 ]; then
			echo "demo: the program did not finish cleanly; see $OUT/vibrod.log" >&2
			break
		fi
	done
	kill -TERM $d
	wait $d || true
	kill $st $plant 2>/dev/null || true
	wait $plant 2>/dev/null || true
	sleep 0.5
	kill $dump 2>/dev/null || true
	wait $dump 2>/dev/null || true
	cp "$T/frames.log" "$OUT/frames.log"
	rm -rf "$T"
	grep -q 'mode: AUTOVIBRATION confirmed' "$OUT/vibrod.log"
	exit $?
fi

# ---- on the host ------------------------------------------------------------
case "$OUT" in /*) ;; *) OUT=$(pwd)/$OUT ;; esac
rm -rf "$OUT"
mkdir -p "$OUT"
echo "demo: starting vcan0 and the rig (tests/vm/run: a VM boot takes about 10 s)"
VIBRO_DEMO_OUT=$OUT tests/vm/run -- sh tests/demo.sh --inner || {
	echo "demo: the run failed; logs in $OUT" >&2
	exit 1
}
echo "demo: plotting"
/usr/bin/python3 tests/demo_plots.py "$OUT" "$B"
echo
echo "demo: done.  In $OUT:"
for f in frames.log trace.csv estimates.csv vibrod.log displacement.png pressures.png spectrum.png modes.png; do
	[ -e "$OUT/$f" ] && echo "  $OUT/$f"
done
