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
# Bounded time (issue 12, 6).  Timestamps are integer nanoseconds: at
# 2e13 s a double cannot add 1 ms, and the tick loop never ended; such a
# time is no kernel timestamp and is refused with file:line.
printf '(20000000000000.000000) vcan0 710#05\n(20000000000001.000000) vcan0 710#05\n' >"$T/huge.log"
timeout 20 "$B/vibrod" --replay "$T/huge.log" --out "$T/huge.csv" 2>"$T/err4"
rc=$?
[ "$rc" -eq 1 ] || fail "an absurd timestamp: exit $rc, not 1: $(cat "$T/err4")"
grep -q 'huge.log:1: timestamp (20000000000000.000000) is no kernel time' "$T/err4" ||
	fail "absurd timestamp not named: $(cat "$T/err4")"
# A gap longer than --max-gap (default 5 s) restarts the time base with one
# message, instead of ticking through it (a +3600 s jump wrote 3.6 M rows).
head -n 1000 "$T/r.log" >"$T/gap.log"
tail -n +1001 "$T/r.log" | awk '{ t = substr($1, 2, length($1) - 2) + 3600;
	printf "(%.6f) %s %s\n", t, $2, $3 }' >>"$T/gap.log"
timeout 60 "$B/vibrod" --replay "$T/gap.log" --out "$T/gap.csv" 2>"$T/err5" ||
	fail "replay over a gap failed: $(tail -n 3 "$T/err5")"
[ "$(grep -c 'the time base restarts here' "$T/err5")" -eq 1 ] ||
	fail "not one gap message: $(grep -c 'time base' "$T/err5")"
grep -q 'gap.log:1001: 3600.0[0-9]* s without frames after t=' "$T/err5" ||
	fail "gap message without file:line: $(grep 'time base' "$T/err5")"
grep -q ', 1 gaps, ' "$T/err5" || fail "gap not counted: $(tail -n 1 "$T/err5")"
grows=$(($(wc -l <"$T/gap.csv") - 1))
[ "$grows" -ge 1990 ] && [ "$grows" -le 2010 ] || fail "$grows rows over a 3600 s gap (2 s of frames)"
# The gap limit is the caller's: 1 s of silence under --max-gap 0.5.
{ head -n 1000 "$T/r.log"; tail -n +1001 "$T/r.log" | awk '{ t = substr($1, 2, length($1) - 2) + 1;
	printf "(%.6f) %s %s\n", t, $2, $3 }'; } >"$T/gap1.log"
"$B/vibrod" --replay "$T/gap1.log" 2>"$T/err6" || fail "replay of a 1 s gap failed"
! grep -q 'time base restarts' "$T/err6" || fail "a 1 s gap restarted the default (5 s) time base"
"$B/vibrod" --replay "$T/gap1.log" --max-gap 0.5 2>"$T/err7" || fail "--max-gap 0.5 failed"
grep -q 'gap1.log:1001: 1.0[0-9]* s without frames .*more than --max-gap 0.500 s' "$T/err7" ||
	fail "--max-gap 0.5 did not restart the time base: $(grep -c . "$T/err7") lines"
# A timestamp before the previous line's is refused with file:line.
{ head -n 1000 "$T/r.log"; sed -n 2p "$T/r.log"; } >"$T/back.log"
"$B/vibrod" --replay "$T/back.log" 2>"$T/err8"
[ $? -eq 1 ] || fail "a timestamp going back was not refused"
grep -q 'back.log:1001: timestamp .* before the previous frame' "$T/err8" ||
	fail "non-monotonic timestamp not named: $(tail -n 2 "$T/err8")"
"$B/vibrod" --replay "$T/r.log" --max-gap x 2>/dev/null
[ $? -eq 2 ] || fail "--max-gap x is a usage error"
# --ticks: the core ticks at a recorder's t_unix times instead of every
# 1 ms (the live run's own ticks).  A tick every 2.5 ms from 0.5 s: one row
# at each, at its time (t_s from the first frame), none in between.
t0=$(head -n 1 "$T/r.log" | sed 's/^(\([0-9.]*\)).*/\1/')
awk -v t0="$t0" 'BEGIN { print "t_unix,mode"; for (i = 0; i < 600; i++)
	printf "%.6f,IDLE\n", t0 + 0.5 + 0.0025 * i }' >"$T/ticks.csv"
"$B/vibrod" --replay "$T/r.log" --ticks "$T/ticks.csv" --out "$T/et.csv" 2>"$T/err9" ||
	fail "--ticks replay failed: $(tail -n 2 "$T/err9")"
[ "$(($(wc -l <"$T/et.csv") - 1))" -eq 600 ] || fail "--ticks: $(($(wc -l <"$T/et.csv") - 1)) rows for 600 ticks"
awk -F, 'NR > 1 { want = 0.5 + 0.0025 * (NR - 2); d = $1 - want; if (d < 0) d = -d
	if (d > 2e-6) { print "row " NR ": t_s " $1 ", tick at " want; exit 1 } }' "$T/et.csv" ||
	fail "--ticks: a row not at its tick's time"
# The same estimates as the ideal ticks where the two tick at one time,
# to a few of the status frames' 100 Pa steps (the tick's forecast and its
# blend's scores depend on which ticks came before).
awk -F, 'NR == FNR { if (FNR > 1) { k = sprintf("%.4f", $1); p1[k] = $6; p2[k] = $7 }; next }
	FNR > 1 { k = sprintf("%.4f", $1); if (!(k in p1)) next; n++
		d1 = p1[k] - $6; d2 = p2[k] - $7; if (d1 < 0) d1 = -d1; if (d2 < 0) d2 = -d2
		if (d1 > 300 || d2 > 300) bad++ }
	END { exit !(n >= 100 && bad <= n / 20) }' "$T/et.csv" "$T/e1.csv" ||
	fail "--ticks: estimates unlike the ideal ticks' at the same times"
printf 't_s,mode\n1.0,IDLE\n' >"$T/notticks.csv"
"$B/vibrod" --replay "$T/r.log" --ticks "$T/notticks.csv" 2>"$T/err10"
[ $? -eq 1 ] || fail "--ticks of a file without t_unix was not refused"
grep -q 'notticks.csv:1: not a recorder ticks.csv' "$T/err10" || fail "bad --ticks not named: $(cat "$T/err10")"
"$B/vibrod" --ticks "$T/ticks.csv" 2>/dev/null
[ $? -eq 2 ] || fail "--ticks without --replay is a usage error"
echo "t_replay: ok"
