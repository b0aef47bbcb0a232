# A frequency target held in AUTOVIBRATION (issue 6, item 4), judged on the
# plant's TRUE motion: the hold loop (daemon/core/hold.c) moves both supplies
# by one offset until the observer's frequency of the working body equals
# the target.  The harmonic supplies sit on the slope of the default rig's
# frequency (120/160 kPa, -7e-6 Hz/Pa; at the paper's 60/100 kPa the
# frequency is flat, docs/modes.md) with a +-80 % band.  Two targets 4 %
# apart, one above and one below the natural frequency: each must be held
# within 2 % (the issue) over a 4 s window after it settled, and the true
# frequency must have moved between them, so a loop that does nothing fails.
. tests/integration/lib.sh
F1=15.5
F2=16.15
cat >"$T/vibrod.conf" <<'CONF'
[modes]
autovibration_harmonic_p1_pa = 120000
autovibration_harmonic_p2_pa = 160000
[hold]
band_frac = 0.8
CONF
start_autovibration
sleep 3
n0=$(date +%s.%N)
sleep 3
n1=$(date +%s.%N)
# hold F1, then F2; each gets 25 s to settle, then a 4 s window is judged
for f in $F1 $F2; do
	"$B/vibroctl" -i "$IF" --timeout 10 target --freq "$f" >>"$T/ctl.log" 2>&1 ||
		fail "target --freq $f refused: $(tail -n 2 "$T/ctl.log")"
	sleep 25
	a=$(date +%s.%N)
	sleep 4
	b=$(date +%s.%N)
	echo "$f $a $b" >>"$T/windows"
done
"$B/vibroctl" -i "$IF" --timeout 5 status --json >"$T/status.log" 2>&1
grep -q 'FAULT' "$T/vibrod.err" && fail "a fault while holding"
kill -TERM $DAEMON
wait $DAEMON || fail "vibrod exited with $?"
kill $PLANT
wait $PLANT 2>/dev/null
/usr/bin/python3 tests/integration/trace_window.py "$T/trace.csv" "$n0" "$n1" >"$T/free.txt" ||
	fail "trace analysis failed"
echo "natural (no target): $(cat "$T/free.txt")  [f2_hz amp2_mm p1_kpa p2_kpa s]"
while read -r f a b; do
	/usr/bin/python3 tests/integration/trace_window.py "$T/trace.csv" "$a" "$b" >"$T/w.txt" ||
		fail "trace analysis failed"
	echo "target $f Hz: true $(cat "$T/w.txt")"
	echo "$f $(cat "$T/w.txt")" >>"$T/held"
done <"$T/windows"
cat "$T/status.log"
awk '{ e = ($2 - $1) / $1; if (e < 0) e = -e; printf "target %s Hz: error %.2f %%\n", $1, 100 * e
	if (e > 0.02) bad = 1; f[NR] = $2 }
	END { d = (f[2] - f[1]) / f[1]; if (d < 0.03) { print "true frequency moved only", 100 * d, "%"; bad = 1 }
	exit bad }' "$T/held" || fail "frequency target not held within 2 %"
