#!/bin/sh
# gen-model-doc.sh — refresh the generated blocks of docs/model.md from the
# program itself, so the parameter table and the calibration table cannot
# drift.  --check: fail (exit 1) if the file is not up to date.
# Usage: B=build-model sh tests/bench/gen-model-doc.sh [--check]
set -eu
B=${B:-build}
PLANT=$B/vibro-plant
DOC=docs/model.md
[ -x "$PLANT" ] || { echo "gen-model-doc: $PLANT not built" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$PLANT" params --markdown > "$tmp/params"
"$PLANT" calib > "$tmp/calib"
B=$B sh tests/bench/variants.sh > "$tmp/variants"
B=$B sh tests/bench/variants.sh --argue > "$tmp/argue"
B=$B sh tests/bench/variants.sh --stand > "$tmp/stand"
B=$B sh tests/bench/variants.sh --front > "$tmp/front"
B=$B sh tests/bench/variants.sh --pick "$tmp/variants" "$tmp/front" > "$tmp/pick"
B=$B sh tests/bench/variants.sh --fading > "$tmp/fading"
# Replace the lines between "<!-- BEGIN name -->" and "<!-- END name -->".
fill() { # name file
	awk -v name="$1" -v file="$2" '
		$0 == "<!-- BEGIN " name " -->" { print; while ((getline l < file) > 0) print l; skip = 1; next }
		$0 == "<!-- END " name " -->" { skip = 0 }
		!skip { print }' "$3"
}
fill "vibro-plant params --markdown" "$tmp/params" "$DOC" > "$tmp/a"
fill "vibro-plant calib" "$tmp/calib" "$tmp/a" > "$tmp/c"
fill "tests/bench/variants.sh" "$tmp/variants" "$tmp/c" > "$tmp/d"
fill "tests/bench/variants.sh --argue" "$tmp/argue" "$tmp/d" > "$tmp/e"
fill "tests/bench/variants.sh --stand" "$tmp/stand" "$tmp/e" > "$tmp/f"
fill "tests/bench/variants.sh --front" "$tmp/front" "$tmp/f" > "$tmp/g"
fill "tests/bench/variants.sh --pick" "$tmp/pick" "$tmp/g" > "$tmp/h"
fill "tests/bench/variants.sh --fading" "$tmp/fading" "$tmp/h" > "$tmp/b"
if [ "${1:-}" = "--check" ]; then
	cmp -s "$tmp/b" "$DOC" || { echo "gen-model-doc: $DOC is stale; run sh tests/bench/gen-model-doc.sh" >&2; exit 1; }
	echo "gen-model-doc: $DOC up to date"
else
	cp "$tmp/b" "$DOC"
fi
