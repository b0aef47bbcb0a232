# SIGTERM: both regulators commanded to 0 before vibrod exits 0, and the
# plant's true supply pressures are back at atmospheric.
. tests/integration/lib.sh
start_plant
start_dump
start_daemon
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
n0=$(bus_lines)
kill -TERM $DAEMON
wait $DAEMON
rc=$?
[ $rc -eq 0 ] || fail "vibrod exited with $rc after SIGTERM"
grep -q 'safe stop: both regulators vented' "$T/vibrod.err" || fail "no vent confirmation"
for id in 210 211; do
	frames_after "$n0" " $id#02000000\$" >/dev/null || fail "no 0/vent set point to $id"
done
sleep 0.5
tail -n 1 "$T/trace.csv" | awk -F, '{ if ($9 > 100500 || $10 > 100500) exit 1 }' ||
	fail "plant supply not at atmosphere: $(tail -n 1 "$T/trace.csv")"
