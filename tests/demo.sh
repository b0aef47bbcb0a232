#!/bin/sh
# make demo — the simulated rig end to end.  On vcan0 (natively, or in the
# test VM when this kernel has no CAN), `vibro-plant bus` plays the rig and
# vibrod runs the P0 -> P3 program of tests/demo.conf: rest, air cushion,
# autovibration (harmonic, then non-harmonic), pulsating, air cushion at
# high pressure, rest, on the law rig of that file.  While it
# runs, one status line a second: mode, law (of the mode), the regime the
# observer sees, frequencies, amplitudes, and the estimated against the true
# chamber pressures.  Afterwards, in one folder
# (VIBRO_DEMO_OUT, default demo-out/): what vibrod's own recorder wrote
# (frames.log, every frame in candump format; ticks.csv, its estimates and
# mode at every tick), its metrics textfile, the plant's true state, the
# batch replay of the same frames, vibrod's log, and the PNGs of
# `vibroctl plot`.  The summary scores the estimates vibrod computed live
# against the truth aligned on bus time, per mode, beside the replay's.
set -eu
OUT=${VIBRO_DEMO_OUT:-demo-out}
B=${B:-build}

if [ "${1:-}" = --inner ]; then
	# ---- inside the vcan session ------------------------------------------
	T=$(mktemp -d)
	# The recording goes to the guest's RAM and is copied out at the end:
	# the shared folder is 9p, and writing it in the VM costs the guest.
	mkdir -p "$T/rec"
	# The plant plays the rig the daemon is configured for: [rig] as --rig
	# (preset = NAME) and --set (the other keys).
	rig=$(awk '/^\[/ { s = $0 } s == "[rig]" && /=/ { gsub(/ /, "");
		if (sub(/^preset=/, "")) printf " --rig %s", $0; else printf " --set %s", $0 }' \
		tests/demo.conf)
	# shellcheck disable=SC2086
	"$B/vibro-plant" bus -i vcan0 --trace "$OUT/trace.csv" --trace-rate 1000 $rig \
		>"$OUT/plant.log" 2>&1 &
	plant=$!
	sleep 1
	printf '[metrics]\ntextfile_dir = %s\n' "$OUT" >"$T/metrics.conf"
	cat tests/demo.conf "$T/metrics.conf" >"$T/demo.conf"
	"$B/vibrod" -c "$T/demo.conf" -i vcan0 --record-dir "$T/rec" >"$OUT/vibrod.log" 2>&1 &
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
	cat "$T"/rec/vibrod-vcan0-*.log >"$OUT/frames.log"
	cat "$T"/rec/vibrod-vcan0-*.csv | awk 'NR == 1 || !/^t_unix/' >"$OUT/ticks.csv"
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
echo "demo: scoring and plotting (vibroctl plot)"
# The batch replay of the very frames vibrod recorded: the figure the live
# estimate is held against (issue 14: within 2x per mode).  It ticks at the
# live run's own tick times (--ticks): a starved VM skips ticks, and on
# ideal ticks the replay was also scored where vibrod never ran (the ticks
# a delivery stall makes long forecasts of), so the two were not compared
# at the same instants.
"$B/vibrod" --replay "$OUT/frames.log" --ticks "$OUT/ticks.csv" --out "$OUT/replay.csv" \
	-c tests/demo.conf 2>"$OUT/replay.log"
"$B/vibroctl" plot -o "$OUT" --trace "$OUT/trace.csv" "$OUT/frames.log" "$OUT/ticks.csv" \
	>"$OUT/score-live.txt"
# The replay's own program may part from the live one (its tracking check
# can FAULT where the live one, a tick later, did not), but its estimates
# come from the frames alone: score them over the live run's modes
# (ticks.csv, by time), and not at the ticks where vibrod's own estimate
# was stale (its frames not read yet after a stall: held, flagged, and
# not scored in the live figure either).  The recorder's columns are found
# by name, as vibroctl plot finds them.
awk -F, -v OFS=, 'NR == FNR { if (FNR == 1) { t0 = substr($1, 2, length($1) - 2) + 0 }; next }
	FILENAME ~ /ticks.csv$/ { if (FNR == 1) { for (i = 1; i <= NF; i++) c[$i] = i; next }
	  n++; T[n] = $c["t_unix"] + 0; M[n] = $c["mode"]; L[n] = $c["law"]; S[n] = $c["stale"] + 0; next }
	FNR == 1 { print; next }
	{ t = $1 + t0; while (j < n && T[j + 1] <= t + 1e-6) j++
	  if (j && S[j]) next
	  $2 = j ? M[j] : "IDLE"; $3 = j ? L[j] : "default"; print }' \
	"$OUT/frames.log" "$OUT/ticks.csv" "$OUT/replay.csv" >"$OUT/replay-live-modes.csv"
"$B/vibroctl" plot --no-plots --trace "$OUT/trace.csv" "$OUT/frames.log" "$OUT/replay-live-modes.csv" \
	>"$OUT/score-replay.txt"
echo
echo "demo: chamber pressure estimates against the plant's truth, aligned on bus time"
echo "      (RMSE in % of the gauge supply, each mode from 1 s after it began):"
awk 'FNR == 1 { f++ } /^rmse/ { m[$2] = 1; v[f, $2] = $4 " " $7
	if (f == 1 && match($0, /; [0-9]+ stale/)) stale += substr($0, RSTART + 2, RLENGTH - 8) }
     /^lag/ { lag[f] = $0 }
     END {
	printf "  %-28s %-22s %-22s %s\n", "mode", "live P_k1 / P_k2", "replay P_k1 / P_k2", "live within 2x"
	for (k in m) {
		split(v[1, k], a, " "); split(v[2, k], b, " ")
		# Within 2x, or within 0.1 points of gauge supply: the replay
		# reads the status frames, whose 100 Pa steps are up to 1 % of
		# a supply (10 kPa) and 0.03 % rms of the 400 kPa ones.
		ok = (a[1] <= 2 * b[1] + 0.1 && a[2] <= 2 * b[2] + 0.1) ? "yes" : "NO"
		printf "  %-28s %5.2f %% / %5.2f %%    %5.2f %% / %5.2f %%    %s\n", k, a[1], a[2], b[1], b[2], ok
	}
	print "  live:   " lag[1] lagok(lag[1]); print "  replay: " lag[2]
	if (stale) print "  live:   " stale " ticks scored out as stale (estimate held after a stall; the replay skips them too)"
     }
     # The live estimate against the truth on bus time: goal |lag| <= 1 ms.
     function lagok(l,   w, x, y) {
	if (!match(l, /P_k1 [-+0-9.]+ ms, P_k2 [-+0-9.]+/)) return ""
	split(substr(l, RSTART, RLENGTH), w, " "); x = w[2] + 0; y = w[5] + 0
	return (x <= 1 && x >= -1 && y <= 1 && y >= -1) ? " (goal |lag| <= 1 ms: met)" : " (goal |lag| <= 1 ms: MISSED)"
     }' "$OUT/score-live.txt" "$OUT/score-replay.txt" | tee "$OUT/summary.txt"
echo
echo "demo: done.  In $OUT:"
for f in frames.log ticks.csv vibrod_vcan0.prom trace.csv replay.csv vibrod.log summary.txt \
	motion.png pressures.png spectrum.png modes.png lateness.png; do
	[ -e "$OUT/$f" ] && echo "  $OUT/$f"
done
