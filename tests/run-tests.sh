#!/bin/sh
# tests/run-tests.sh — the runner behind `make check` (and `make unit`,
# `make integration`).  It runs, in order:
#   unit         every cmocka binary $B/tests/test_* (TAP output, each case counted)
#   host         every tests/host/t_*.sh (one case each; exit 0 = pass)
#   integration  every tests/integration/t_*.sh, all inside ONE vcan session
#                of tests/vm/run (natively or one VM boot), one case each
#   systemd      every tests/systemd/t_*.sh, inside ONE boot of
#                tests/vm/run --systemd (systemd as PID 1), one case each
#   faults       tests/faults/suite.sh in a second vcan session, one case per
#                scenario: FAULTS=fast (default), all, or none
# and ends with the summary line "N passed, N failed" alone on its line.
# It exits non-zero when anything failed or could not run: a binary that
# crashes, or an integration run that never reported, counts as a failure.
#
# Environment: B (build dir, default build),
# ONLY (unit|host|integration|systemd|faults|all), FAULTS (fast|all|none).
set -u
B=${B:-build}
ONLY=${ONLY:-all}
res=$B/test-results
rm -rf "$res"
mkdir -p "$res"
pass=0
fail=0

# count FILE: adds the file's TAP "ok" / "not ok" lines to the totals.
# A "not ok ... # TODO" line (a known failure, tests/integration/
# known-failing) is shown and counted apart, not as a failure.
todo=0
count() {
	p=$(grep -c '^ok ' "$1")
	f=$(grep '^not ok ' "$1" | grep -vc ' # TODO ')
	k=$(grep '^not ok ' "$1" | grep -c ' # TODO ')
	pass=$((pass + p))
	fail=$((fail + f))
	todo=$((todo + k))
}

want() { [ "$ONLY" = all ] || [ "$ONLY" = "$1" ]; }

if want unit; then
	for t in "$B"/tests/test_*; do
		[ -x "$t" ] || continue
		name=$(basename "$t")
		out=$res/unit-$name.tap
		CMOCKA_MESSAGE_OUTPUT=TAP timeout 600 "$t" >"$out" 2>&1
		rc=$?
		p=$(grep -c '^ok ' "$out")
		f=$(grep -c '^not ok ' "$out")
		if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
			# Crashed or aborted outside a test case: that is a failure too.
			echo "not ok - $name exited with status $rc outside any test case" >>"$out"
		fi
		count "$out"
		printf 'unit %-28s %3d passed, %d failed\n' "$name" "$p" "$(grep -c '^not ok ' "$out")"
		if [ "$rc" -ne 0 ]; then
			grep -E '^(not ok|#)' "$out" | head -40 | sed 's/^/    /'
		fi
	done
fi

if want host; then
	for t in tests/host/t_*.sh; do
		[ -e "$t" ] || continue
		name=$(basename "$t" .sh)
		log=$res/host-$name.log
		if B=$B timeout 600 sh "$t" >"$log" 2>&1; then
			echo "ok - $name" >>"$res/host.tap"
			echo "host $name: ok"
		else
			echo "not ok - $name" >>"$res/host.tap"
			echo "host $name: FAILED (log: $log)"
			tail -n 20 "$log" | sed 's/^/    /'
		fi
	done
	[ -e "$res/host.tap" ] && count "$res/host.tap"
fi

# vm_tap GROUP TAP RC: counts the TAP file a VM session wrote; a session
# that reported fewer cases than it planned, or none, is a failure too.
vm_tap() {
	if [ -s "$2" ]; then
		count "$2"
		planned=$(sed -n 's/^1\.\.\([0-9]*\)$/\1/p' "$2")
		seen=$(grep -cE '^(ok|not ok) ' "$2")
		if [ -z "$planned" ] || [ "$seen" -lt "$planned" ]; then
			echo "$1: the run stopped early (${seen} of ${planned:-?} cases reported)"
			fail=$((fail + 1))
		fi
	else
		echo "$1: no results came back (tests/vm/run exit $3)"
		fail=$((fail + 1))
	fi
}

if want integration && ls tests/integration/t_*.sh >/dev/null 2>&1; then
	echo "integration: starting the vcan session (tests/vm/run; a VM boot takes ~10 s)"
	tap=$res/integration.tap
	# The guest writes the TAP file into the build tree, which tests/vm/run
	# shares writable with the VM.
	# The VM's own bound covers what run-all may take: every test its
	# VIBRO_TEST_TIMEOUT, plus the boot (a fixed 30 min was shorter than a
	# slow but healthy run with one virtual CPU or a sanitized build).
	n_int=$(ls tests/integration/t_*.sh | wc -l)
	VIBRO_VM_TIMEOUT=${VIBRO_VM_TIMEOUT:-$((n_int * ${VIBRO_TEST_TIMEOUT:-300} + 300))} \
		tests/vm/run -- sh tests/integration/run-all "$B" "$tap"
	vm_tap integration "$tap" $?
fi

if want systemd && ls tests/systemd/t_*.sh >/dev/null 2>&1; then
	echo "systemd: starting the tests under real systemd (tests/vm/run --systemd; a boot takes ~30 s)"
	tap=$res/systemd.tap
	tests/vm/run --systemd -- sh tests/systemd/run-all "$B" "$tap"
	vm_tap systemd "$tap" $?
fi

# The fault suite (tests/faults/suite.sh): its fast half in `make check`,
# all of it in `make faults` (FAULTS=all), in a vcan session of its own.
if want faults && [ "${FAULTS:-fast}" != none ]; then
	echo "faults: starting the vcan session for the fault suite (${FAULTS:-fast})"
	out=$res/faults
	mkdir -p "$out"
	tests/vm/run -- sh tests/faults/suite.sh "$B" "$out" "${FAULTS:-fast}"
	vm_tap faults "$out/faults.tap" $?
fi

[ "$todo" -gt 0 ] && echo "($todo known failing, not counted: tests/integration/known-failing)"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ] && [ "$pass" -gt 0 ]
