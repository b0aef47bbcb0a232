#!/bin/sh
# gen/splice.sh NAME FILE: replaces the lines between "<!-- NAME begin -->"
# and "<!-- NAME end -->" of FILE with standard input (the markers stay), so
# a generated table can live inside a hand-written page.  Fails, and leaves
# FILE as it was, when either marker is missing.
set -eu
name=$1
file=$2
tmp=$(mktemp)
trap 'rm -f "$tmp" "$tmp.in"' EXIT
cat >"$tmp.in"
awk -v b="<!-- $name begin -->" -v e="<!-- $name end -->" -v src="$tmp.in" '
	$0 == e { skip = 0; ends++ }
	!skip { print }
	$0 == b { while ((getline l < src) > 0) print l; skip = 1; begins++ }
	END { exit !(begins == 1 && ends == 1) }' "$file" >"$tmp" ||
	{ echo "splice: $file lacks one '<!-- $name begin/end -->' pair" >&2; exit 1; }
cat "$tmp" >"$file"
