#!/bin/sh
# protocol/vibro.dbc must be exactly what `vibroctl dbc` generates from the
# frame table (protocol/proto_table.c), so the committed file cannot drift.
set -u
B=${B:-build}
name=t_dbc_up_to_date
[ -x "$B/vibroctl" ] || { echo "$name: $B/vibroctl is not built (make B=$B $B/vibroctl)"; exit 1; }
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
"$B/vibroctl" dbc >"$tmp/gen.dbc" || { echo "$name: '$B/vibroctl dbc' failed"; exit 1; }
if ! diff -u protocol/vibro.dbc "$tmp/gen.dbc" >"$tmp/diff"; then
	echo "$name: protocol/vibro.dbc differs from '$B/vibroctl dbc' output;" \
		"regenerate it: $B/vibroctl dbc > protocol/vibro.dbc"
	head -n 30 "$tmp/diff"
	exit 1
fi
exit 0
