#!/bin/sh
# docs/man-from-help.sh PROGRAM SECTION PAGE.h2m VERSION [SUBCOMMAND...] —
# a man page made of the sections of PAGE.h2m ([NAME], [DESCRIPTION], ... in
# roff, the include format of help2man) and, as OPTIONS, the program's own
# --help output kept verbatim (then `PROGRAM SUBCOMMAND --help` of each
# SUBCOMMAND), so the page cannot disagree with --help.  help2man itself
# re-flows these hand-aligned help texts into one paragraph.
set -eu
prog=$1
sec=$2
inc=$3
ver=$4
shift 4
name=$(basename "$prog")
help=$("$prog" --help) || { echo "man-from-help: '$prog --help' failed" >&2; exit 1; }
for sub in "$@"; do
	h=$("$prog" "$sub" --help) || { echo "man-from-help: '$prog $sub --help' failed" >&2; exit 1; }
	help=$(printf '%s\n\n$ %s %s --help\n%s' "$help" "$name" "$sub" "$h")
done
upper=$(echo "$name" | tr 'a-z' 'A-Z')
case "$sec" in
1) title="User Commands" ;;
8) title="System Administration" ;;
*) title="" ;;
esac
printf '.TH %s %s "" "vibrod %s" "%s"\n' "$upper" "$sec" "$ver" "$title"
# Sections of the include file, [NAME] first, OPTIONS after DESCRIPTION.
awk -v help_file=/dev/stdin '
	/^\[[A-Z ]+\]$/ { sec = substr($0, 2, length($0) - 2); order[++n] = sec; next }
	{ body[sec] = body[sec] $0 "\n" }
	END {
		for (i = 1; i <= n; i++) {
			s = order[i]
			printf ".SH %s\n%s", s, body[s]
			if (s == "DESCRIPTION") {
				print ".SH OPTIONS"
				print "This is the output of \\fB" prog " \\-\\-help\\fR:"
				print ".PP\n.nf"
				while ((getline l < help_file) > 0) {
					gsub(/\\/, "\\e", l)
					gsub(/-/, "\\-", l)
					if (l ~ /^[.\047]/) l = "\\&" l
					print l
				}
				print ".fi"
			}
		}
	}' prog="$name" "$inc" <<EOH
$help
EOH
