#!/bin/sh
# The count wait of the vcan tests' lib.sh (wait_at_least, under wait_count
# and tests/systemd/lib.sh's wait_journal_n): it returns once the count is
# reached, not before, gives up after its bound, and takes a file that is
# not there yet for "not yet".  Plain files here, no bus.
set -u
name=t_wait_helpers
T=$(mktemp -d) || exit 1
trap 'rm -rf "$T"' EXIT
. tests/integration/lib.sh
trap 'rm -rf "$T"' EXIT
f=$T/log
bad() {
	echo "$name: $*"
	exit 1
}
wait_count "$f" 'x' 1 1 && bad "wait_count on a missing file returned 0"
printf 'x\ny\nx\n' >"$f"
wait_count "$f" 'x' 2 1 || bad "wait_count missed 2 of 2 lines"
wait_count "$f" 'x' 3 1 && bad "wait_count took 2 lines for 3"
(
	sleep 1
	echo x >>"$f"
) &
wait_count "$f" 'x' 3 20 || bad "wait_count missed the third line written after 1 s"
wait
# Any command printing a count: the journal's count in tests/systemd.
wait_at_least 5 1 echo 4 && bad "wait_at_least took 4 for 5"
wait_at_least 4 1 echo 4 || bad "wait_at_least missed 4 of 4"
exit 0
