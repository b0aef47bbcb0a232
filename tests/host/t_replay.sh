# vibrod --replay: a log recorded by `vibro-plant run --candump` goes through
# the same control core as live frames; the output has one row per tick,
# starts the nodes and reaches ready, is deterministic, and bad lines are
# counted, not fatal.
set -u
B=${B:-build}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$B/vibro-plant" run --duration 2 --candump "$T/r.log" --trace "$T/t.csv" >/dev/null ||
	fail "vibro-plant run --candump failed"
head -n 1 "$T/t.csv" | grep -q '^t_s,x1_m,v1_mps,x2_m,v2_mps,pk1_pa,pk2_pa,p1_pa,p2_pa' ||
	fail "trace header: $(head -n 1 "$T/t.csv")"
n=$(wc -l <"$T/r.log")
[ "$n" -gt 2500 ] || fail "only $n frames recorded in 2 s"
"$B/vibrod" --replay "$T/r.log" --out "$T/e1.csv" 2>"$T/err" || fail "replay failed: $(cat "$T/err")"
grep -q "replay: $n frames over 2.0" "$T/err" || fail "not every frame replayed: $(tail -n 1 "$T/err")"
grep -q 'all required nodes operational: ready' "$T/err" || fail "core never ready in replay"
head -n 1 "$T/e1.csv" | grep -q '^t_s,mode,law,state,faults,pk1_pa,pk2_pa' || fail "csv header"
head -n 1 "$T/e1.csv" | grep -q ',regime,regime1,regime2$' || fail "no observer regime columns"
# The default rig at its default supplies self-excites (harmonic): once the
# observer's measures are valid (after its warm-up) it must say so.
tail -n 500 "$T/e1.csv" | cut -d, -f14 | sort | uniq -c >"$T/rg"
grep -q ' harmonic$' "$T/rg" && ! grep -Evq ' (harmonic|unknown)$' "$T/rg" ||
	fail "observer regime over the last 0.5 s: $(tr '\n' ' ' <"$T/rg")"
rows=$(($(wc -l <"$T/e1.csv") - 1))
[ "$rows" -ge 1995 ] && [ "$rows" -le 2005 ] || fail "$rows rows for 2 s at 1 kHz"
"$B/vibrod" --replay - --out "$T/e2.csv" <"$T/r.log" 2>/dev/null || fail "replay from stdin"
cmp -s "$T/e1.csv" "$T/e2.csv" || fail "two replays of one log differ"
{ echo "garbage line"; cat "$T/r.log"; } >"$T/bad.log"
"$B/vibrod" --replay "$T/bad.log" 2>"$T/err3" || fail "a bad line made the replay fail"
grep -q 'bad.log:1: not a timestamped candump line' "$T/err3" || fail "bad line not named"
grep -q ', 1 bad lines' "$T/err3" || fail "bad line not counted"
"$B/vibrod" --out x.csv 2>/dev/null
[ $? -eq 2 ] || fail "--out without --replay is a usage error"
