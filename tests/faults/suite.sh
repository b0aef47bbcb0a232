#!/bin/sh
# tests/faults/suite.sh BUILD_DIR OUT_DIR [fast|all] — the fault suite
# (`make faults`; its fast half runs in `make check`), on the vcan0 bus that
# tests/vm/run gives it: one VM boot for every scenario.  Each scenario
# (tests/faults/scenario.sh NAME) runs the plant and vibrod afresh, injects
# one fault, measures on the bus (candump) the time to detection and to the
# safe state, checks every frame vibrod sent against the decoder and
# [limits], and asserts its expected end state and recovery.  Writes
# OUT_DIR/faults.tap and OUT_DIR/table.md (the table of docs/reliability.md)
# and prints the table.
set -u
B=$1
OUT=$2
SET=${3:-all}
FAST="adc_silent reg1_silent reg_stuck dlc_random impostor stale_seq busoff garbage_config"
SLOW="reg_late noise_x10 clip_adc2 flood ifdown sigkill sigstop disk_full"
if [ -n "${VIBRO_FAULTS:-}" ]; then
	list=$VIBRO_FAULTS
elif [ "$SET" = fast ]; then
	list=$FAST
else
	list="$FAST $SLOW"
fi
mkdir -p "$OUT/logs"
tap=$OUT/faults.tap
table=$OUT/table.md
echo "1..$(echo $list | wc -w)" >"$tap"
{
	echo "| scenario | detection ms | safe ms | end state | frames refused |"
	echo "|---|---|---|---|---|"
} >"$table"
i=0
for name in $list; do
	i=$((i + 1))
	T=$(mktemp -d)
	log=$OUT/logs/$name.log
	start=$(date +%s)
	B=$B T=$T timeout -k 5 "${VIBRO_TEST_TIMEOUT:-300}" sh tests/faults/scenario.sh "$name" >"$log" 2>&1
	rc=$?
	secs=$(($(date +%s) - start))
	if [ "$rc" -eq 0 ] && [ -s "$T/row" ]; then
		echo "ok $i - $name (${secs}s)" | tee -a "$tap"
		awk -F'|' '{ printf "| %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, $5 }' "$T/row" >>"$table"
	else
		echo "not ok $i - $name (exit $rc, ${secs}s; log: $log)" | tee -a "$tap"
		echo "| $name | FAILED | | see $log | |" >>"$table"
		cp "$T/bus.log" "$OUT/logs/$name.bus.log" 2>/dev/null
		tail -n 25 "$log" | sed 's/^/    /'
	fi
	pkill -f "$T" 2>/dev/null
	mountpoint -q "$T/full" 2>/dev/null && umount "$T/full"
	rm -rf "$T"
	ip link set "${VIBRO_TEST_IFACE:-vcan0}" up # whatever a scenario left behind
done
echo
cat "$table"
sync
