#!/bin/sh
# t_record_cli.sh — where vibrod records, without a bus (the recorder
# starts before the CAN socket opens): [record] on with no directory and a
# missing --record-dir are configuration errors (78) that say what to set;
# $LOGS_DIRECTORY (systemd's LogsDirectory=) is used before $STATE_DIRECTORY
# and gets a .log and a .csv named vibrod-IFACE-<start time>.
set -u
B=${B:-build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() {
	echo "t_record_cli: $*"
	exit 1
}
printf '[record]\nenabled = true\n' >"$tmp/rec.conf"
env -u LOGS_DIRECTORY -u STATE_DIRECTORY "$B/vibrod" -c "$tmp/rec.conf" -i vcan0 2>"$tmp/err"
[ $? -eq 78 ] || fail "no directory: exit status not 78"
grep -q 'set \[record\] dir, use --record-dir' "$tmp/err" || fail "no directory: $(cat "$tmp/err")"
"$B/vibrod" --record-dir "$tmp/missing" -i vcan0 2>"$tmp/err"
[ $? -eq 78 ] || fail "missing --record-dir: exit status not 78"
grep -q "$tmp/missing: No such file" "$tmp/err" || fail "missing dir: $(cat "$tmp/err")"
mkdir "$tmp/logs" "$tmp/state"
LOGS_DIRECTORY=$tmp/logs STATE_DIRECTORY=$tmp/state "$B/vibrod" -c "$tmp/rec.conf" -i vcan0 2>/dev/null
ls "$tmp/logs" | grep -Eq '^vibrod-vcan0-20[0-9]{6}T[0-9]{6}\.[0-9]{3}Z\.log$' || fail "no log in \$LOGS_DIRECTORY: $(ls "$tmp/logs")"
ls "$tmp/logs" | grep -Eq '^vibrod-vcan0-.*Z\.csv$' || fail "no csv in \$LOGS_DIRECTORY"
[ -z "$(ls "$tmp/state")" ] || fail "recorded into \$STATE_DIRECTORY although \$LOGS_DIRECTORY is set"
head -n 1 "$tmp"/logs/*.csv | grep -q "^t_unix,mode," || fail "csv has no header"
echo "t_record_cli: ok"
