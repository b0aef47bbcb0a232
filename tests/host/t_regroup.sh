# vibro-plant regroup: a recorded log's receive times regrouped into 10 ms
# bursts keep every frame, its order and data, put every time stamp on the
# 10 ms grid from the first frame, and replay through vibrod with the
# estimate at the tick still within 3 % of gauge supply (docs/observer.md
# Section 10); a bad --deliver is a usage error naming what is expected.
set -u
B=${B:-build}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$B/vibro-plant" run --duration 3 --candump "$T/r.log" --trace "$T/t.csv" >/dev/null ||
	fail "vibro-plant run --candump failed"
"$B/vibro-plant" regroup --deliver burst=10 "$T/r.log" >"$T/g.log" 2>"$T/err" ||
	fail "regroup failed: $(cat "$T/err")"
grep -q 'frames of .* lines regrouped (10 ms bursts)' "$T/err" || fail "summary: $(cat "$T/err")"
cut -d' ' -f2- "$T/r.log" >"$T/a"
cut -d' ' -f2- "$T/g.log" >"$T/b"
cmp -s "$T/a" "$T/b" || fail "frames or their order changed"
bad=$(sed 's/^(\([0-9]*\)\.\([0-9]*\)).*/\2/' "$T/g.log" | grep -vc '0000$')
[ "$bad" -eq 0 ] || fail "$bad time stamps off the 10 ms grid"
n=$(awk '{print $1}' "$T/g.log" | uniq | wc -l)
[ "$n" -ge 295 ] && [ "$n" -le 301 ] || fail "$n distinct receive times in 3 s of 10 ms bursts"
"$B/vibrod" --replay "$T/g.log" --out "$T/e.csv" 2>/dev/null || fail "replay of the regrouped log"
/usr/bin/python3 tests/bench/replay_rmse.py "$T/t.csv" "$T/e.csv" >"$T/rmse" || fail "replay_rmse"
awk '{ for (i = 1; i <= NF; i++) if ($i == "%") { if ($(i - 1) + 0 > 3.0) bad = 1 } } END { exit bad }' \
	"$T/rmse" || fail "estimate at the tick under 10 ms bursts: $(cat "$T/rmse")"
"$B/vibro-plant" regroup --deliver burst "$T/r.log" >/dev/null 2>"$T/err2"
[ $? -eq 2 ] || fail "a bad --deliver is not a usage error"
grep -q 'expected burst=MS, jitter=MS or none' "$T/err2" || fail "bad --deliver: $(cat "$T/err2")"
echo "ok: $(tr '\n' ' ' <"$T/rmse")"
