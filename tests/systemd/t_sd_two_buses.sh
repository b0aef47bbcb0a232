# Two instances side by side, vibrod@vcan0 and vibrod@vcan1, each with its
# own rig (a plant per bus) and config (/etc/vibrod/vcan1.conf for vcan1,
# the fallback /etc/vibrod/vibrod.conf for vcan0): both active, and a mode request on vcan1 moves
# that rig only.
. tests/systemd/lib.sh
ip link show vcan1 >/dev/null 2>&1 || fail "no vcan1 in the VM (tests/vm/stage2 makes it with --systemd)"
mkdir -p /etc/vibrod
# vcan0's rig only has to stay at rest (IDLE needs no observer to be
# confirmed), so its vibrod runs without one: two observers and two
# plants need more than one emulated CPU (a one-CPU guest starved
# vibrod@vcan1 past its 2 s watchdog, 2026-12-21).
# With one CPU, two rigs and two daemons starve vibrod@vcan1 past its 2 s
# watchdog even so (systemd killed it twice, 2026-12-21, one-CPU fc5):
# this test is about two instances side by side, not about the watchdog
# (t_sd_watchdog is), so a one-CPU guest gives both units 30 s.
if [ "$ONE_CPU" = 1 ]; then
	for i in 0 1; do
		mkdir -p "/etc/systemd/system/vibrod@vcan$i.service.d"
		printf '[Service]\nWatchdogSec=30\n' >"/etc/systemd/system/vibrod@vcan$i.service.d/one-cpu.conf"
	done
	trap '_r=$?; rm -rf /etc/systemd/system/vibrod@vcan[01].service.d/one-cpu.conf; systemctl daemon-reload; (exit $_r); sd_cleanup' EXIT
	systemctl daemon-reload
fi
{ calm_conf; printf 'observer = false\n'; } >/etc/vibrod/vibrod.conf
{ calm_conf; printf 'status_period_ms = 200\n'; } >/etc/vibrod/vcan1.conf
# shellcheck disable=SC2086
start_plant $CALM_PLANT
# shellcheck disable=SC2086
"$B/vibro-plant" bus -i vcan1 $CALM_PLANT ${TEST_PLANT_PERIOD_MS:+--period $TEST_PLANT_PERIOD_MS} --trace "$T/trace1.csv" >"$T/plant1.log" 2>&1 &
PIDS="$PIDS $!"
wait_for "$T/plant1.log" 'vibro-plant bus: on' 20 || fail "the plant on vcan1 did not start"
sd_start vibrod@vcan0.service
sd_start vibrod@vcan1.service
p0=$(prop vibrod@vcan0.service MainPID)
p1=$(prop vibrod@vcan1.service MainPID)
[ "$p0" -gt 0 ] && [ "$p1" -gt 0 ] && [ "$p0" != "$p1" ] || fail "main PIDs $p0 and $p1"
tr '\0' ' ' </proc/"$p0"/cmdline | grep -q -- '-i vcan0 -c /etc/vibrod/vibrod.conf' || fail "vcan0's vibrod: $(tr '\0' ' ' </proc/"$p0"/cmdline)"
tr '\0' ' ' </proc/"$p1"/cmdline | grep -q -- '-i vcan1 -c /etc/vibrod/vcan1.conf' ||
	fail "vcan1's vibrod does not read vcan1.conf: $(tr '\0' ' ' </proc/"$p1"/cmdline)"
# Asked again once if the command went unanswered: two rigs and two
# daemons on one virtual CPU starve vibrod past its receive queue (under
# the unit it gets 416 KiB, not the 2 MiB it asks for), and the kernel
# dropped the command once (no "mode:" line in 30 s, 2026-12-18).
ask() { "$B/vibroctl" -i vcan1 --timeout 30 mode air_cushion >"$T/ctl.log" 2>&1; }
ask || { grep -q 'no reply' "$T/ctl.log" && ask; } || fail "mode on vcan1: $(cat "$T/ctl.log")"
wait_journal vibrod@vcan1.service 'mode: AIR_CUSHION confirmed' 60 || fail "vcan1's rig not in AIR_CUSHION"
for i in 0 1; do
	"$B/vibroctl" -i vcan$i --timeout 30 status --json >"$T/st$i.log" 2>&1 || fail "status on vcan$i: $(cat "$T/st$i.log")"
	head -n 1 "$T/st$i.log"
done
grep -q '"mode":"AIR_CUSHION"' "$T/st1.log" || fail "vcan1 is not in AIR_CUSHION"
grep -q '"mode":"IDLE"' "$T/st0.log" || fail "vcan0 left IDLE"
[ "$(prop vibrod@vcan0.service ActiveState)/$(prop vibrod@vcan1.service ActiveState)" = active/active ] ||
	fail "not both active"
echo "ok: two instances, two rigs"
