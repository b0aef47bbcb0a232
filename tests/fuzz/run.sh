#!/bin/sh
# tests/fuzz/run.sh TARGET... — runs each libFuzzer binary $B/fuzz/fuzz_TARGET
# for FUZZ_SECONDS (default 10) on a working copy of its seed corpus
# (tests/fuzz/corpus/TARGET) plus its regression inputs (tests/fuzz/regress/
# TARGET), then prints one table row per target: executions, coverage
# (libFuzzer's cov: edges and ft: features) and the corpus size.  A crash,
# leak, timeout or broken invariant keeps its input under $B/fuzz-artifacts/
# and fails the run; turn such an input into a regression input and a unit
# test (docs/reliability.md).
set -u
B=${B:-build-fuzz}
secs=${FUZZ_SECONDS:-10}
art=$B/fuzz-artifacts
mkdir -p "$art"
fail=0
rows=""
for t in "$@"; do
	bin=$B/fuzz/fuzz_$t
	work=$B/fuzz-corpus/$t
	mkdir -p "$work"
	reg=tests/fuzz/regress/$t
	[ -d "$reg" ] || reg=""
	log=$B/fuzz-$t.log
	# -timeout: one input taking longer is a hang; stderr of the daemon's
	# logger goes to the log file, libFuzzer's report too.
	"$bin" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
		-print_final_stats=1 -artifact_prefix="$art/$t-" \
		"$work" "tests/fuzz/corpus/$t" $reg >"$log" 2>&1
	rc=$?
	execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
	last=$(grep -E '^#[0-9]+' "$log" | tail -n 1)
	cov=$(echo "$last" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
	ft=$(echo "$last" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
	corp=$(echo "$last" | sed -n 's/.* corp: \([0-9]*\).*/\1/p')
	if [ "$rc" -eq 0 ]; then
		res=ok
	else
		res="FAILED (exit $rc, log $log)"
		fail=$((fail + 1))
	fi
	rows="$rows$(printf '%-8s %10s %6s %7s %6s  %s' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$res")
"
	if [ "$rc" -ne 0 ]; then
		grep -E 'ERROR|invariant|SUMMARY|Test unit written|^    #[0-9]' "$log" | head -n 20 | sed 's/^/    /'
	fi
done
echo "fuzz: ${secs} s per target"
printf '%-8s %10s %6s %7s %6s  %s\n' target execs cov ft corpus result
printf '%s' "$rows"
[ "$fail" -eq 0 ]
