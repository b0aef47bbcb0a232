# systemctl stop under pressure: before the unit is inactive, the last set
# points on the bus to both regulators are 0 with the vent bit, and the
# plant's true supplies are at atmosphere.
. tests/systemd/lib.sh
mkdir -p /etc/vibrod
calm_conf >/etc/vibrod/$IF.conf
# shellcheck disable=SC2086
start_plant $CALM_ADC
start_dump
sd_start "$UNIT"
pressurise
timeout 60 systemctl stop "$UNIT" || fail "systemctl stop failed"
t1=$(date +%s.%N)
[ "$(prop "$UNIT" ActiveState)" = inactive ] || fail "$UNIT is $(prop "$UNIT" ActiveState) after stop"
[ "$(prop "$UNIT" Result)" = success ] || fail "stop result $(prop "$UNIT" Result), exit $(prop "$UNIT" ExecMainStatus)"
# candump and the trace write in blocks: until both are past t1.
bus_sync
trace_past "$t1"
for id in 210 211; do
	last=$(awk -v b="$t1" -v id="$id" '{ t = substr($1, 2, length($1) - 2) + 0 }
		t <= b && $3 ~ "^" id "#" { l = $3 } END { print l }' "$T/bus.log")
	echo "last set point to $id before inactive: $last"
	[ "$last" = "$id#02000000" ] || fail "last set point to $id before the unit was inactive: '$last', want 0/vent"
done
awk -F, -v b="$t1" 'NR > 1 && NF >= 12 && $2 <= b { p1 = $9; p2 = $10 } END { print "plant supplies before inactive:", p1, p2;
	exit !(p1 < 100500 && p2 < 100500) }' "$T/trace.csv" || fail "the plant's supplies were not vented before the unit was inactive"
wait_journal "$UNIT" 'safe stop: both regulators vented' 20 || fail "no vent confirmation in the journal"
echo "ok: vented before inactive"
