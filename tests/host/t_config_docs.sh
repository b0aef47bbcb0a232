#!/bin/sh
# t_config_docs.sh — config/vibrod.conf.example and docs/vibrod.conf.5 are
# generated from the config key table (and the model's tables) by
# gen/config_doc.c; this
# fails, with a diff, when the committed copies differ from what the table
# gives now.  Fix: regenerate them with the commands printed below.
set -u
B=${B:-build}
gen=$B/vibro-gen
if [ ! -x "$gen" ]; then
	echo "t_config_docs: $gen not built; run 'make B=$B $gen'"
	exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rc=0
check() { # what committed-file
	if ! "$gen" "$1" >"$tmp/$1"; then
		echo "t_config_docs: '$gen $1' failed"
		rc=1
		return
	fi
	if ! diff -u "$2" "$tmp/$1"; then
		echo "t_config_docs: $2 differs from the key table; regenerate it:"
		echo "    $gen $1 > $2"
		rc=1
	fi
}
check config-example config/vibrod.conf.example
check config-man docs/vibrod.conf.5
# The man page must be valid roff for man(1): no warnings from groff.
if command -v groff >/dev/null 2>&1; then
	warn=$(groff -man -Tutf8 -ww -z docs/vibrod.conf.5 2>&1)
	if [ -n "$warn" ]; then
		echo "t_config_docs: groff warns about docs/vibrod.conf.5:"
		echo "$warn"
		rc=1
	fi
fi
[ "$rc" -eq 0 ] && echo "t_config_docs: example and man page match the key table"
exit "$rc"
