# Frames lost on the way (vibro-plant's 'drop' fault): with 5 % of every
# node's frames lost, vibrod predicts the lost ADC samples through, confirms
# harmonic autovibration and measures the working body's frequency as the
# plant TRULY moves, within 1 % (a measure that skipped the lost instants read
# it 3.6 % high); with 90 % lost the observer is blind and vibrod goes to FAULT with
# adc_seq, both regulators commanded to 0 with the vent bit.
. tests/integration/lib.sh
echo "; every key at its default (an empty file is refused)" >"$T/vibrod.conf"
start_dump
start_autovibration --fault 'drop 0.05'
sleep 2
a=$(date +%s.%N)
sleep 3
b=$(date +%s.%N)
"$B/vibroctl" -i "$IF" --timeout 10 status --json >"$T/status.log" 2>&1 || fail "vibroctl status failed"
grep -q '"mode":"AUTOVIBRATION"' "$T/status.log" || fail "not in autovibration: $(cat "$T/status.log")"
grep -q 'FAULT' "$T/vibrod.err" && fail "a fault with 5 % of the frames lost"
/usr/bin/python3 tests/integration/trace_window.py "$T/trace.csv" "$a" "$b" >"$T/w.txt" ||
	fail "trace analysis failed"
f_true=$(cut -d' ' -f1 "$T/w.txt")
f_est=$(sed -n 's/.*"f2_hz":\([0-9.]*\).*/\1/p' "$T/status.log")
echo "5 % frames lost: working body true $f_true Hz, vibrod $f_est Hz"
awk -v t="$f_true" -v e="$f_est" 'BEGIN { d = (e - t) / t; if (d < 0) d = -d; exit !(t > 5 && d < 0.01) }' ||
	fail "frequency $f_est Hz against the true $f_true Hz"
n0=$(bus_lines)
plant_cmd "drop 0.9"
wait_for "$T/vibrod.err" 'FAULT: .*ADC samples lost' 20 || fail "no adc_seq fault with 90 % lost"
grep 'FAULT' "$T/vibrod.err" | head -n 1 | sed 's/^<[0-9]>//'
plant_cmd "clear"
sleep 1
"$B/vibroctl" -i "$IF" --timeout 10 status --json >"$T/status.log" 2>&1 || fail "vibroctl status failed"
grep -q '"mode":"FAULT"' "$T/status.log" || fail "status is not FAULT: $(cat "$T/status.log")"
grep -q '"adc_seq"' "$T/status.log" || fail "adc_seq not among the faults: $(cat "$T/status.log")"
for id in 210 211; do
	frames_after "$n0" " $id#" | tail -n 3 >"$T/sp.txt"
	[ -s "$T/sp.txt" ] || fail "no set point frames to $id after the fault"
	grep -vq " $id#02000000\$" "$T/sp.txt" && fail "set point $id not 0/vent: $(cat "$T/sp.txt")"
done
kill -0 $DAEMON || fail "vibrod died"
