# The fuzz harnesses without libFuzzer (tests/fuzz/driver.c): every seed
# input of tests/fuzz/corpus/ and every regression input of
# tests/fuzz/regress/ runs through its harness's invariant checks in this
# build, so a crash found once by `make fuzz` stays fixed.  Under
# `make sanitize` this runs with ASan and UBSan.
set -u
B=${B:-build}
fail() { echo "FAIL: $*"; exit 1; }
n=0
for c in tests/fuzz/corpus/*/; do
	t=$(basename "$c")
	bin=$B/fuzz/replay_$t
	[ -x "$bin" ] || fail "$bin missing (make)"
	set -- "$c"
	[ -d "tests/fuzz/regress/$t" ] && set -- "$@" "tests/fuzz/regress/$t"
	"$bin" "$@" >"$B/fuzz-corpus-$t.out" 2>"$B/fuzz-corpus-$t.err" ||
		fail "$t: $(grep -E 'invariant|ERROR|runtime error' "$B/fuzz-corpus-$t.err" | head -n 3)"
	ran=$(sed -n 's/.*: \([0-9]*\) inputs ran$/\1/p' "$B/fuzz-corpus-$t.out")
	[ "${ran:-0}" -gt 0 ] || fail "$t: no inputs ran"
	echo "$t: $ran inputs"
	n=$((n + 1))
done
[ "$n" -ge 5 ] || fail "only $n fuzz targets have a corpus"
