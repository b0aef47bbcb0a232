#!/bin/sh
# Independent check of the DBC: python3-canmatrix (Debian's, via /usr/bin/python3)
# decodes frames made by our encoder and must get the same signal values as
# our own decoder.  Once with the committed protocol/vibro.dbc (defaults), once
# with a DBC generated for a rig with other node IDs, a COB-ID override and
# other scalings.
set -u
B=${B:-build}
name=t_dbc_canmatrix
[ -x "$B/vibroctl" ] || { echo "$name: $B/vibroctl is not built (make B=$B $B/vibroctl)"; exit 1; }
/usr/bin/python3 -c 'import canmatrix.formats' 2>/dev/null ||
	{ echo "$name: python3-canmatrix missing for /usr/bin/python3 (apt-get install python3-canmatrix)"; exit 1; }
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
check() { # DBC, then vibroctl global options
	dbc=$1
	shift
	"$B/vibroctl" "$@" samples --variants 12 >"$tmp/samples.log" || { echo "$name: vibroctl $* samples failed"; exit 1; }
	"$B/vibroctl" "$@" decode --json "$tmp/samples.log" >"$tmp/ours.jsonl" || { echo "$name: vibroctl $* decode failed"; exit 1; }
	/usr/bin/python3 "$(dirname "$0")/canmatrix_check.py" "$dbc" "$tmp/samples.log" "$tmp/ours.jsonl" ||
		{ echo "$name: canmatrix and our decoder disagree on $dbc (vibroctl $*)"; exit 1; }
}
check protocol/vibro.dbc
set -- --node reg1=0x12 --node daemon=5 --cob STATUS_MODE=0x190 --pressure-scale 50 --accel-scale 0.005
"$B/vibroctl" "$@" dbc >"$tmp/other.dbc" || { echo "$name: vibroctl $* dbc failed"; exit 1; }
check "$tmp/other.dbc" "$@"
exit 0
