# tests/systemd/lib.sh — helpers of the tests under real systemd (PID 1 in
# the VM, tests/vm/run --systemd).  run-all installed vibrod into the VM's
# RAM overlay (make install PREFIX=/usr), so these tests run the shipped,
# hardened vibrod@.service, not a copy.  On top of tests/integration/lib.sh
# (plant, candump, wait_for, fail).
# They stop every vibrod unit and delete /etc/vibrod/*.conf: never on a
# real host, only in the VM of tests/vm/run --systemd.
if [ ! -e /vmrun/cmd.sh ] || [ "$(cat /proc/1/comm)" != systemd ]; then
	echo "tests/systemd: refusing to run outside the VM of tests/vm/run --systemd"
	exit 1
fi
. tests/integration/lib.sh
UNIT=vibrod@$IF.service
# The journal from here on only: earlier tests ran the same units.
SD_CURSOR=$(journalctl -q -n 1 --show-cursor 2>/dev/null | sed -n 's/^-- cursor: //p')

journal() { # UNIT: its journal since this test began, messages only
	if [ -n "$SD_CURSOR" ]; then
		journalctl -q -o cat --no-pager -u "$1" --after-cursor "$SD_CURSOR"
	else
		journalctl -q -o cat --no-pager -u "$1"
	fi
}

# The tests run a lighter rig (1 kHz ADC, nodes given 3 s, lost ADC frames
# not judged), so that a VM starved by a busy host does not turn a stall into
# a FAULT they are not about; those that do not need the plant's own
# heartbeat supervision also switch it off (CALM_PLANT).
CALM_ADC="--adc-rate 1000"
CALM_PLANT="$CALM_ADC --master-timeout 0"
calm_conf() {
	printf '[nodes]\nreg1_timeout_ms = 3000\nreg2_timeout_ms = 3000\nadc_timeout_ms = 3000\n'
	printf '[limits]\nadc_loss_max = 1\n'
	printf '[control]\nadc_rate_hz = 1000\n'
	[ -z "$TEST_TICK_HZ" ] || printf 'tick_hz = %s\n' "$TEST_TICK_HZ"
}

prop() { # UNIT PROPERTY
	systemctl show -p "$2" --value "$1"
}

# wait_journal UNIT PATTERN SECONDS: until the unit's journal matches.
wait_journal() {
	_end=$(($(date +%s) + $3))
	while [ "$(date +%s)" -le "$_end" ]; do
		journal "$1" | grep -Eq "$2" && return 0
		sleep 0.3
	done
	return 1
}

# wait_journal_n UNIT ERE N SECONDS: until the pattern has been logged N
# times, for a message a test makes happen more than once (the first copy
# would satisfy wait_journal at once).
wait_journal_n() {
	wait_at_least "$3" "$4" journal_count "$1" "$2"
}

journal_count() { # UNIT ERE: how many of the unit's messages match
	journal "$1" | grep -Ec "$2"
}

# trace_past T: until the plant's trace has a complete row stamped after T
# (date +%s.%N; trace column 2): it is written in blocks, and a loaded VM
# delays them, so a fixed sleep before judging it is luck.
trace_past() {
	_end=$(($(date +%s) + 30))
	until tail -n 50 "$T/trace.csv" | awk -F, -v t="$1" 'NF >= 12 && $2 > t { ok = 1 } END { exit !ok }'; do
		[ "$(date +%s)" -le "$_end" ] || fail "the plant's trace has no row after $1 within 30 s"
		sleep 0.2
	done
}

# wait_prop UNIT PROPERTY VALUE SECONDS
wait_prop() {
	_end=$(($(date +%s) + $4))
	while [ "$(date +%s)" -le "$_end" ]; do
		[ "$(prop "$1" "$2")" = "$3" ] && return 0
		sleep 0.3
	done
	return 1
}

# sd_start UNIT: systemctl start, which returns once vibrod said READY=1
# (every node operational), so the plant must be on the bus first.
sd_start() {
	timeout 90 systemctl start "$1" ||
		fail "systemctl start $1 failed: $(systemctl status "$1" --no-pager 2>&1 | tail -n 15)"
}

# pressurise: AIR_CUSHION (10/10 kPa) until the plant's true supplies are up
# (trace columns 9, 10: absolute Pa), so that a vent is visible.
pressurise() {
	"$B/vibroctl" -i "$IF" --timeout 10 mode air_cushion >"$T/ctl.log" 2>&1 ||
		fail "mode air_cushion refused: $(cat "$T/ctl.log")"
	_end=$(($(date +%s) + 30))
	while [ "$(date +%s)" -le "$_end" ]; do
		# Complete rows only: the trace is written in blocks.
		tail -n 50 "$T/trace.csv" | awk -F, 'NF >= 12 && $9 > 105000 && $10 > 105000 { ok = 1 }
			END { exit !ok }' && return 0
		sleep 0.3
	done
	fail "the plant's supplies never rose: $(tail -n 1 "$T/trace.csv")"
}

# Every test leaves no unit running or failed and no config behind; a
# failing one shows the units' journal.
sd_cleanup() {
	_rc=$?
	if [ "$_rc" -ne 0 ]; then
		echo "--- journal of vibrod@*, vibrod since the test began (tail)"
		journalctl -q -o short-monotonic --no-pager -u 'vibrod@*' -u vibrod \
			${SD_CURSOR:+--after-cursor "$SD_CURSOR"} | grep -v 'overrun\|kernel dropped' | tail -n 40
	fi
	systemctl stop 'vibrod@*.service' vibrod.service 2>/dev/null
	systemctl reset-failed 'vibrod@*.service' vibrod.service 2>/dev/null
	rm -f /etc/vibrod/*.conf
	kill $PIDS 2>/dev/null
	for _p in $PIDS; do wait $_p 2>/dev/null; done
	exit "$_rc"
}
trap sd_cleanup EXIT
