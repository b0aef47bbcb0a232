#!/bin/sh
# vibroctl's command line: usage errors exit 2 with one line saying what is
# wrong (a number out of the protocol's range too, never clamped); decode turns a candump log into one line per frame; a CAN command on
# a missing interface fails with exit 1 and names the interface.
set -u
B=${B:-build}
name=t_vibroctl_cli
ctl=$B/vibroctl
[ -x "$ctl" ] || { echo "$name: $ctl is not built (make B=$B $ctl)"; exit 1; }
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail() { echo "$name: $*"; exit 1; }

# usage errors: exit 2, exactly one line on stderr, nothing on stdout
for args in "" "bogus" "-i vcan0 mode" "-i vcan0 mode warp" "-i vcan0 mode autovibration --law cubic" \
	"-i vcan0 mode idle --law harmonic" "-i vcan0 mode pulsating --p1 0.5" "-i vcan0 mode idle --p2 3psi" \
	"--node reg1=0 dbc" "--node reg1=0x01 dbc" "--cob NOPE=0x100 dbc" "--timeout -1 status" "status" \
	"-i vcan0 status --bogus" "-i vcan0 target" "decode a b" "--frobnicate" "-i" \
	"encode" "encode NOPE" "encode REG1_SETPOINT bogus=1" "encode MODE_CMD mode=9" \
	"encode ADC_SAMPLES sample3=1" "encode MODE_CMD law=cubic" "send REG1_HB state=5"; do
	# shellcheck disable=SC2086
	"$ctl" $args >"$tmp/out" 2>"$tmp/err"
	rc=$?
	[ $rc -eq 2 ] || fail "'vibroctl $args' exited $rc, expected 2 (usage error)"
	[ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "'vibroctl $args' printed $(wc -l <"$tmp/err") lines on stderr, expected 1: $(cat "$tmp/err")"
	[ ! -s "$tmp/out" ] || fail "'vibroctl $args' printed on stdout: $(cat "$tmp/out")"
done

# out-of-range and malformed numbers are refused (exit 2, one line naming
# the option and the protocol's limit), never clamped and sent
while IFS='|' read -r args want; do
	# shellcheck disable=SC2086
	"$ctl" $args >"$tmp/out" 2>"$tmp/err"
	rc=$?
	[ $rc -eq 2 ] || fail "'vibroctl $args' exited $rc, expected 2: $(cat "$tmp/err")"
	[ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "'vibroctl $args': $(wc -l <"$tmp/err") lines on stderr: $(cat "$tmp/err")"
	grep -qF -- "$want" "$tmp/err" || fail "'vibroctl $args' does not say '$want': $(cat "$tmp/err")"
	[ ! -s "$tmp/out" ] || fail "'vibroctl $args' printed on stdout: $(cat "$tmp/out")"
done <<'CASES'
-i vcan0 mode air_cushion --p1 9bar|--p1 9bar: 900 kPa is above the protocol's maximum of 800 kPa for MODE_CMD.p1
-i vcan0 mode air_cushion --p2 1e308|--p2 1e308: infinity kPa is above the protocol's maximum of 800 kPa for MODE_CMD.p2
-i vcan0 mode air_cushion --p1 0x10|--p1 0x10: expected a P/Pa ratio
-i vcan0 mode air_cushion --p1 -50kPa|--p1 -50kPa: -50 kPa is below the protocol's minimum of 0 kPa for MODE_CMD.p1
-i vcan0 mode air_cushion --p1 800000.5Pa|above the protocol's maximum of 800 kPa
-i vcan0 mode air_cushion --p1 inf|--p1 inf: expected
-i vcan0 mode air_cushion --p1 nan|--p1 nan: expected
-i vcan0 mode air_cushion --p1 1.6e|--p1 1.6e: expected
-i vcan0 mode air_cushion --p1 1.6kPa.|--p1 1.6kPa.: expected
-i vcan0 mode autovibration --freq 655.36|above the protocol's maximum of 655.35 Hz for TARGET_CMD.freq
-i vcan0 mode autovibration --freq 0x20|--freq 0x20: not a decimal number
-i vcan0 target --amp 43|above the protocol's maximum of 42.94967295 m for TARGET_CMD.amp
-i vcan0 target --amp -1e-3|below the protocol's minimum of 0 m for TARGET_CMD.amp
-i vcan0 target --freq 10 --chamber 3|--chamber 3: need an integer 0..2 (TARGET_CMD.chamber)
-i vcan0 reset --seq 256|--seq 256: need an integer 0..255 (MODE_CMD.seq)
-i vcan0 reset --seq -1|--seq -1: need an integer 0..255
-i vcan0 --timeout 1e308 status|--timeout 1e308: need seconds
-i vcan0 --timeout 0x1p3 status|--timeout 0x1p3: need seconds
--pressure-scale 0x64 dbc|--pressure-scale 0x64: not a number
encode REG1_SETPOINT setpoint=9e6|9000 kPa is above the protocol's maximum of 800 kPa for REG1_SETPOINT.setpoint
encode MODE_CMD p1=-1|below the protocol's minimum of 0 kPa for MODE_CMD.p1
send REG2_SETPOINT setpoint=800001|above the protocol's maximum of 800 kPa for REG2_SETPOINT.setpoint
CASES

"$ctl" --version | grep -q '^vibroctl ' || fail "--version does not print 'vibroctl VERSION'"
"$ctl" --help | grep -q 'usage: vibroctl' || fail "--help does not print the usage"
"$ctl" --help | grep -q 'point limits, 0\.\.800 kPa) is refused' || fail "--help does not give the set point limits"

# decode: known frames, an unknown one, a bad length, a comment; stdin and file
cat >"$tmp/log" <<'LOG'
# a comment line
(1735270496.916858) can0 181#0202113400000000
(1735270496.917000) can0 210#01005802
(1735270496.918000) can0 123#00
(1735270496.919000) can0 190#0B00
LOG
echo "(1735270496.920000) can0 2A0##1$(printf '%0128d' 0)" >>"$tmp/log"
"$ctl" decode "$tmp/log" >"$tmp/dec" 2>"$tmp/err" || fail "decode of a valid log failed: $(cat "$tmp/err")"
[ "$(wc -l <"$tmp/dec")" -eq 5 ] || fail "decode printed $(wc -l <"$tmp/dec") lines for 5 frames"
grep -q 'STATUS_MODE .*mode=AUTOVIBRATION .*law=harmonic state=RAMPING last_seq=52' "$tmp/dec" || fail "STATUS_MODE decoded wrongly: $(sed -n 1p "$tmp/dec")"
grep -q 'REG1_SETPOINT .*control=0x0001 setpoint=60000Pa' "$tmp/dec" || fail "REG1_SETPOINT decoded wrongly: $(sed -n 2p "$tmp/dec")"
grep -q '0x123: identifier not in the protocol' "$tmp/dec" || fail "unknown ID not reported: $(sed -n 3p "$tmp/dec")"
grep -q 'REG1_ACTUAL 0x190: payload length 2, expected 6' "$tmp/dec" || fail "short frame not reported: $(sed -n 4p "$tmp/dec")"
grep -q 'ADC_SAMPLES_FD' "$tmp/dec" || fail "CAN FD frame not decoded: $(sed -n 5p "$tmp/dec")"
"$ctl" decode --json <"$tmp/log" | sed -n 2p | grep -q '"frame":"REG1_SETPOINT".*"setpoint":60000' || fail "decode --json from stdin is wrong"

printf '181#00\nnot a frame\n' >"$tmp/bad"
"$ctl" decode "$tmp/bad" >/dev/null 2>"$tmp/err"
[ $? -eq 1 ] || fail "decode of a log with a bad line must exit 1"
grep -q "$tmp/bad:2:" "$tmp/err" || fail "bad line not reported as FILE:LINE: $(cat "$tmp/err")"
"$ctl" decode "$tmp/none" 2>"$tmp/err"
[ $? -eq 1 ] && grep -q "$tmp/none" "$tmp/err" || fail "missing file not reported: $(cat "$tmp/err")"

# encode: any frame from signal values, named values accepted
[ "$("$ctl" encode REG1_SETPOINT control=1 setpoint=60000)" = "210#01005802" ] || fail "encode REG1_SETPOINT"
[ "$("$ctl" encode MODE_CMD seq=3 cmd=SET_MODE mode=autovibration law=harmonic p1_valid=1 p1=60000)" = "201#0301021158020000" ] ||
	fail "encode MODE_CMD: $("$ctl" encode MODE_CMD seq=3 cmd=SET_MODE mode=autovibration law=harmonic p1_valid=1 p1=60000)"
[ "$("$ctl" encode REG1_SETPOINT setpoint=800000 2>&1)" = "210#0000401F" ] || fail "encode of the 800 kPa limit itself"
[ "$("$ctl" encode MODE_CMD cmd=SET_MODE mode=air_cushion p1_valid=1 p1=1e-300 2>&1)" = "201#0001011000000000" ] || fail "encode of a value within the range"
"$ctl" encode STATUS_MODE mode=FAULT faults=0x21 | "$ctl" decode | grep -q 'mode=FAULT .*faults=0x00000021(hb_reg1,bus_off)' ||
	fail "encode | decode of STATUS_MODE"

# a live command on an interface that does not exist (or a kernel without CAN)
"$ctl" -i nosuchcan0 --timeout 0.2 status >/dev/null 2>"$tmp/err"
rc=$?
[ $rc -eq 1 ] || fail "status on a missing interface exited $rc, expected 1"
grep -q 'nosuchcan0' "$tmp/err" || fail "error does not name the interface: $(cat "$tmp/err")"
exit 0
