# vibrod's configuration at start: a bad file exits 78 (EX_CONFIG) with
# file:line, key and reason; --check-config says the same; the shipped
# example passes; a missing -c file is an error, not silently the defaults;
# a NUL byte or an empty file is refused.
set -u
B=${B:-build}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
printf '[can]\ninterface = vcan0\n\n[control]\ntick_hz = 50\n' >"$T/bad.conf"
"$B/vibrod" -c "$T/bad.conf" -i vcan0 2>"$T/err"
rc=$?
[ $rc -eq 78 ] || fail "bad config at start: exit $rc, expected 78"
grep -q "bad.conf:5: \[control\] tick_hz = 50: out of range" "$T/err" ||
	fail "message lacks file:line/key/reason: $(cat "$T/err")"
"$B/vibrod" --check-config "$T/bad.conf" 2>"$T/err2"
[ $? -eq 78 ] || fail "--check-config of a bad file did not exit 78"
grep -q "bad.conf:5:" "$T/err2" || fail "--check-config message: $(cat "$T/err2")"
"$B/vibrod" --check-config config/vibrod.conf.example >/dev/null ||
	fail "the shipped example does not validate"
# a NUL cut "can0\0evil" to "can0"; an empty file was taken as the defaults
printf '[can]\ninterface = can0\000evil\n' >"$T/nul.conf"
"$B/vibrod" --check-config "$T/nul.conf" 2>"$T/err4"
[ $? -eq 78 ] || fail "a config with a NUL byte did not exit 78"
grep -q "nul.conf:2: NUL byte at column 17" "$T/err4" || fail "NUL not reported with file:line: $(cat "$T/err4")"
: >"$T/empty.conf"
"$B/vibrod" --check-config "$T/empty.conf" 2>"$T/err5"
[ $? -eq 78 ] || fail "an empty config did not exit 78"
grep -q "empty.conf: the file is empty" "$T/err5" || fail "empty file not reported: $(cat "$T/err5")"
"$B/vibrod" -c "$T/missing.conf" 2>"$T/err3"
[ $? -eq 78 ] || fail "missing -c file did not exit 78"
grep -q "missing.conf" "$T/err3" || fail "missing file not named: $(cat "$T/err3")"
"$B/vibrod" --bogus 2>/dev/null
[ $? -eq 2 ] || fail "usage error did not exit 2"
