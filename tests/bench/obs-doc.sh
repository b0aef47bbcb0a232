#!/bin/sh
# Regenerate the three obs-score tables of docs/observer.md from the build in
# $B (default build): the scenario set (`obs-score`, between the obs-score
# markers), the floor (`obs-score --bound`, between the obs-bound
# markers), the estimate at the tick under regrouped delivery
# (`obs-score --deliver`, between the obs-deliver markers) and the
# forecasts by horizon (`obs-score --horizon`, obs-horizon markers).  With --check, change nothing and fail if either differs.
set -u
B=${B:-build}
doc=docs/observer.md
check=0
[ "${1:-}" = --check ] && check=1
[ -x "$B/obs-score" ] || { echo "obs-doc: $B/obs-score is not built (make B=$B $B/obs-score)"; exit 1; }
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
"$B/obs-score" >"$tmp/score" || { echo "obs-doc: '$B/obs-score' failed"; exit 1; }
"$B/obs-score" --bound >"$tmp/bound" || { echo "obs-doc: '$B/obs-score --bound' failed"; exit 1; }
"$B/obs-score" --deliver >"$tmp/deliver" || { echo "obs-doc: '$B/obs-score --deliver' failed"; exit 1; }
"$B/obs-score" --horizon >"$tmp/horizon" || { echo "obs-doc: '$B/obs-score --horizon' failed"; exit 1; }
# Replace what lies between <!-- BEGIN name --> and <!-- END name --> by a file.
splice() {
	awk -v name="$1" -v file="$2" '
		$0 == "<!-- BEGIN " name " -->" { print; while ((getline l < file) > 0) print l; skip = 1; found = 1; next }
		$0 == "<!-- END " name " -->" { skip = 0 }
		!skip { print }
		END { if (!found) exit 3 }'
}
splice obs-score "$tmp/score" <"$doc" >"$tmp/a" || { echo "obs-doc: $doc has no obs-score markers"; exit 1; }
splice obs-bound "$tmp/bound" <"$tmp/a" >"$tmp/c" || { echo "obs-doc: $doc has no obs-bound markers"; exit 1; }
splice obs-deliver "$tmp/deliver" <"$tmp/c" >"$tmp/d" || { echo "obs-doc: $doc has no obs-deliver markers"; exit 1; }
splice obs-horizon "$tmp/horizon" <"$tmp/d" >"$tmp/b" || { echo "obs-doc: $doc has no obs-horizon markers"; exit 1; }
if [ $check = 1 ]; then
	if ! diff -u "$doc" "$tmp/b" >"$tmp/diff"; then
		echo "obs-doc: the tables in $doc differ from $B/obs-score's output;" \
			"regenerate them: B=$B sh tests/bench/obs-doc.sh"
		head -n 40 "$tmp/diff"
		exit 1
	fi
	exit 0
fi
cp "$tmp/b" "$doc"
