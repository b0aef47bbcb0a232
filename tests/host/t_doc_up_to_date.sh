#!/bin/sh
# docs/protocol.md must be exactly what `vibroctl doc --markdown` generates
# from the frame table, so the documented byte layout cannot drift.
set -u
B=${B:-build}
name=t_doc_up_to_date
[ -x "$B/vibroctl" ] || { echo "$name: $B/vibroctl is not built (make B=$B $B/vibroctl)"; exit 1; }
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
"$B/vibroctl" doc --markdown >"$tmp/gen.md" || { echo "$name: '$B/vibroctl doc --markdown' failed"; exit 1; }
if ! diff -u docs/protocol.md "$tmp/gen.md" >"$tmp/diff"; then
	echo "$name: docs/protocol.md differs from '$B/vibroctl doc --markdown' output;" \
		"regenerate it: $B/vibroctl doc --markdown > docs/protocol.md"
	head -n 30 "$tmp/diff"
	exit 1
fi
exit 0
