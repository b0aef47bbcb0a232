#!/bin/sh
# variants.sh — the candidate x target table of docs/model.md 7.5: every
# model variant, with the shared constants its fit found, against every
# target of vibro-plant targets, and the linearised onset test of its
# 10 mm chamber (vibro-plant onset).
#
#   B=build sh tests/bench/variants.sh          # the table from the fitted sets below
#   B=build sh tests/bench/variants.sh --fit [NAME...]       (protocol A)
#   B=build sh tests/bench/variants.sh --fit-hold [NAME...]  (protocol B, Table 1 held)
#                 # rerun the fits (the protocol), all or the named ones (seat,
#                 # lap, ..., eq9cover-start2), print each best set as --set args
#   B=build sh tests/bench/variants.sh --argue   # the linearised argument of
#                 # docs/model.md 7.6: the 10 mm chamber's R and Routh-Hurwitz
#                 # margin per variant and own constant, on the eq9 fit's constants
#   B=build sh tests/bench/variants.sh --front       # docs/model.md 7.7: lap and eq9
#                 # refitted (protocol B) with their own lever held at a ladder of
#                 # values; per rung Table 1, R and margin at 10 mm, every target
#   B=build sh tests/bench/variants.sh --front-fit [NAME...]   # rerun those fits
#                 # (lap2 .. lap6, eq9k0 .. eq9k8), print each set as --set args
#   B=build sh tests/bench/variants.sh --stand [--set ...]    # issue 18 item 5: the
#                 # default model's prediction for the stand at Tests 3-4, both
#                 # readings of P/Pa, with and without the link (vibro-plant run --json)
#
# The protocol is the same for every variant: vibro-plant fit --targets with
# $FIT (start = the table defaults, --local samples around it, then
# Nelder-Mead, one seed), on the 8 shared constants plus the variant's own
# (lap, lcov).  Each fit takes minutes on a loaded 2-core machine; run
# them under nice.
set -eu
B=${B:-build}
P=$B/vibro-plant
FIT="--targets --local 0.1 --samples 40 --iter 100 --seed 7"
# Protocol B (--fit-hold): the same, with Table 1's cost counted 4 times,
# so that one lost Table 1 entry (>= 100) outweighs any three other
# targets (<= 30 each): what can a variant add while it keeps Table 1?
HOLD="--hold 4"
[ -x "$P" ] || { echo "variants.sh: $P not built (make B=$B)" >&2; exit 1; }

# "best cost ... : c=V k=V ..." -> --set arguments (c, k, rs, rx are per chamber).
to_sets() {
	sed 's/.*: //' | tr ' ' '\n' | awk -F= 'NF == 2 {
		if ($1 == "c" || $1 == "k" || $1 == "rs" || $1 == "rx")
			printf "--set %s1=%s --set %s2=%s ", $1, $2, $1, $2
		else
			printf "--set %s=%s ", $1, $2 }'
}

if [ "${1:-}" = "--stand" ]; then
	shift
	# Table 2: m = 1.03 kg (element 1 83 g, Section 3), lk 10/30 mm, the rest
	# of the build Table 1 row 1's; P1/Pa 2.2 with P2/Pa 6.0 (Test 3) and
	# 3.0 (Test 4); gauge = the ratio + 1 as the model's absolute ratio.
	ST="--set lk1=0.010 --set lk2=0.030 --set m1=0.083 --set m2=0.947"
	for case in "T3 abs 2.2 6.0" "T4 abs 2.2 3.0" "T3 gauge 3.2 7.0" "T4 gauge 3.2 4.0"; do
		# shellcheck disable=SC2086 # word lists on purpose
		set -- $case "$@"
		t=$1 r=$2 p1=$3 p2=$4
		shift 4
		for link in "" --no-link; do
			# shellcheck disable=SC2086
			printf '%s %s P/Pa %s/%s%s: %s\n' "$t" "$r" "$p1" "$p2" "${link:+ (no link)}" \
				"$("$P" run --duration 2 --json $ST --set p1="$p1" --set p2="$p2" $link "$@")"
		done
	done
	exit 0
fi

if [ "${1:-}" = "--fit" ] || [ "${1:-}" = "--fit-hold" ]; then
	[ "$1" = "--fit-hold" ] && FIT="$FIT $HOLD"
	# Two rounds of the same fit, the second from the first's best.
	fit2() { # name variant [start --set args]
		name=$1 v=$2
		shift 2
		s1=$(nice -n 10 "$P" fit --variant "$v" "$@" $FIT </dev/null | grep '^best' | to_sets)
		# shellcheck disable=SC2086 # s1 is a word list on purpose
		best=$(nice -n 10 "$P" fit --variant "$v" $s1 $FIT </dev/null | grep '^best')
		echo "$name: $best"
		echo "  $(echo "$best" | to_sets)"
	}
	shift
	want() { [ $# -eq 0 ] && return 0; for w; do [ "$w" = "$name" ] && return 0; done; return 1; }
	# name variant [start]; second starts: the values the linearised
	# argument of docs/model.md 7.5 and 7.6 asks of the variant's own
	# constant (the smallest that puts the 10 mm chamber past the
	# Routh-Hurwitz margin with the eq9 fit's constants).
	while read -r name v start; do
		# shellcheck disable=SC2086 # start is a word list on purpose
		want "$@" && fit2 "$name" "$v" $start
	done <<-EOF
		seat seat
		lap lap
		cover cover
		eq9 eq9
		series series
		lap-start2 lap --set lap=0.014
		cover-start2 cover --set lcov=0.005
		eq9lap eq9lap
		eq9cover eq9cover
		eq9lap-start2 eq9lap --set lap=0.003
		eq9cover-start2 eq9cover --set lcov=0.007
	EOF
	exit 0
fi

# The fitted sets (output of --fit, budget $FIT, two rounds).
SEAT_FIT="--set c1=4445.71 --set c2=4445.71 --set k1=11.5593 --set k2=11.5593 --set rs1=0.00279395 --set rs2=0.00279395 --set rx1=0.00750405 --set rx2=0.00750405 --set mu=0.992538 --set mue=0.321825 --set beta=1.24227 --set cc=1660.58"
LAP_FIT="--set c1=5317.38 --set c2=5317.38 --set k1=14.8908 --set k2=14.8908 --set rs1=0.00282026 --set rs2=0.00282026 --set rx1=0.00701792 --set rx2=0.00701792 --set mu=1 --set mue=0.353789 --set beta=1.32442 --set cc=1394.33 --set lap=0.00626381"
COVER_FIT="--set c1=4029.55 --set c2=4029.55 --set k1=3.01736 --set k2=3.01736 --set rs1=0.00274417 --set rs2=0.00274417 --set rx1=0.00920731 --set rx2=0.00920731 --set mu=0.911159 --set mue=0.371694 --set beta=1.20208 --set cc=2169.2 --set lcov=0.0134191"
EQ9_FIT="--set c1=4606.48 --set c2=4606.48 --set k1=14.8446 --set k2=14.8446 --set rs1=0.00296845 --set rs2=0.00296845 --set rx1=0.00742884 --set rx2=0.00742884 --set mu=0.902214 --set mue=0.335208 --set beta=1.238 --set cc=1623.17"
SERIES_FIT="--set c1=5883.74 --set c2=5883.74 --set k1=0.414446 --set k2=0.414446 --set rs1=0.00161509 --set rs2=0.00161509 --set rx1=0.00607083 --set rx2=0.00607083 --set mu=0.92275 --set mue=0.3 --set beta=1.14028 --set cc=1830.56"
LAP2_FIT="--set c1=4549.47 --set c2=4549.47 --set k1=18.2272 --set k2=18.2272 --set rs1=0.00325792 --set rs2=0.00325792 --set rx1=0.00670623 --set rx2=0.00670623 --set mu=0.863745 --set mue=0.403925 --set beta=1.39347 --set cc=1887.71 --set lap=0.00523004"
COVER2_FIT="--set c1=3947.31 --set c2=3947.31 --set k1=14.5176 --set k2=14.5176 --set rs1=0.00163146 --set rs2=0.00163146 --set rx1=0.00947783 --set rx2=0.00947783 --set mu=0.916373 --set mue=0.310464 --set beta=1.17064 --set cc=1564.5 --set lcov=0.00441471"
EQ9LAP_FIT="--set c1=4380.07 --set c2=4380.07 --set k1=14.9764 --set k2=14.9764 --set rs1=0.005383 --set rs2=0.005383 --set rx1=0.00769806 --set rx2=0.00769806 --set mu=0.848978 --set mue=0.305356 --set beta=1.23629 --set cc=2280.42 --set lap=0.00105068"
EQ9COVER_FIT="--set c1=4011.14 --set c2=4011.14 --set k1=14.8283 --set k2=14.8283 --set rs1=0.00340266 --set rs2=0.00340266 --set rx1=0.00819309 --set rx2=0.00819309 --set mu=0.990051 --set mue=0.323023 --set beta=1.28098 --set cc=1679.06 --set lcov=0.0130308"
EQ9COVER2_FIT="--set c1=3972.19 --set c2=3972.19 --set k1=17.369 --set k2=17.369 --set rs1=0.00334201 --set rs2=0.00334201 --set rx1=0.0077161 --set rx2=0.0077161 --set mu=0.978844 --set mue=0.304821 --set beta=1.29951 --set cc=1203.51 --set lcov=0.00886981"
EQ9LAP2_FIT="--set c1=4666.19 --set c2=4666.19 --set k1=15.9268 --set k2=15.9268 --set rs1=0.00322257 --set rs2=0.00322257 --set rx1=0.00776102 --set rx2=0.00776102 --set mu=0.946445 --set mue=0.312045 --set beta=1.20068 --set cc=2984.74 --set lap=0"
# Protocol B (--fit-hold, two rounds from the table defaults).
SEAT_HOLD="--set c1=4460.88 --set c2=4460.88 --set k1=11.631 --set k2=11.631 --set rs1=0.00280085 --set rs2=0.00280085 --set rx1=0.00744594 --set rx2=0.00744594 --set mu=0.992688 --set mue=0.322429 --set beta=1.24231 --set cc=1640.17"
LAP_HOLD="--set c1=4452.8 --set c2=4452.8 --set k1=14.4104 --set k2=14.4104 --set rs1=0.00242713 --set rs2=0.00242713 --set rx1=0.00720241 --set rx2=0.00720241 --set mu=0.998887 --set mue=0.3006 --set beta=1.28366 --set cc=1277.28 --set lap=0.00174699"
COVER_HOLD="--set c1=4556.94 --set c2=4556.94 --set k1=23.8539 --set k2=23.8539 --set rs1=0.001 --set rs2=0.001 --set rx1=0.00400045 --set rx2=0.00400045 --set mu=0.989782 --set mue=0.3 --set beta=1.24416 --set cc=2308.4 --set lcov=0.0108743"
EQ9_HOLD="--set c1=4609.89 --set c2=4609.89 --set k1=15.2402 --set k2=15.2402 --set rs1=0.00314792 --set rs2=0.00314792 --set rx1=0.0079332 --set rx2=0.0079332 --set mu=0.91221 --set mue=0.300286 --set beta=1.21202 --set cc=2593.51"
SERIES_HOLD="--set c1=5792.31 --set c2=5792.31 --set k1=0.357176 --set k2=0.357176 --set rs1=0.00130233 --set rs2=0.00130233 --set rx1=0.00603779 --set rx2=0.00603779 --set mu=0.885643 --set mue=0.30812 --set beta=1.14335 --set cc=1891.44"
EQ9LAP_HOLD="--set c1=4217.02 --set c2=4217.02 --set k1=13.2427 --set k2=13.2427 --set rs1=0.00358311 --set rs2=0.00358311 --set rx1=0.0129625 --set rx2=0.0129625 --set mu=0.922498 --set mue=0.334997 --set beta=1.24347 --set cc=1714.05 --set lap=0"
EQ9COVER_HOLD="--set c1=4228.24 --set c2=4228.24 --set k1=18.1005 --set k2=18.1005 --set rs1=0.00281631 --set rs2=0.00281631 --set rx1=0.010081 --set rx2=0.010081 --set mu=0.944297 --set mue=0.316181 --set beta=1.23745 --set cc=2997.17 --set lcov=0.016656"

# The front (docs/model.md 7.7): protocol B from the variant's protocol-B
# set, with the lever that moves the 10 mm chamber's Routh-Hurwitz margin
# held at each rung (--freeze: not searched) -- lap's overlap, eq9's
# viscous damping K -- and the other shared constants refitted, two
# rounds, the same budget and seed for every rung.
FRONT_RUNGS="lap2 lap --set lap=0.002 --freeze lap
lap3 lap --set lap=0.003 --freeze lap
lap4 lap --set lap=0.004 --freeze lap
lap5 lap --set lap=0.005 --freeze lap
lap6 lap --set lap=0.006 --freeze lap
eq9k0 eq9 --set k1=0 --set k2=0 --freeze k
eq9k1 eq9 --set k1=1 --set k2=1 --freeze k
eq9k2 eq9 --set k1=2 --set k2=2 --freeze k
eq9k4 eq9 --set k1=4 --set k2=4 --freeze k
eq9k8 eq9 --set k1=8 --set k2=8 --freeze k"

if [ "${1:-}" = "--front-fit" ]; then
	shift
	want() { [ $# -eq 0 ] && return 0; for w; do [ "$w" = "$name" ] && return 0; done; return 1; }
	echo "$FRONT_RUNGS" | while read -r name v rung; do
		want "$@" || continue
		case $v in lap) start=$LAP_HOLD ;; *) start=$EQ9_HOLD ;; esac
		held=$(echo "$rung" | sed 's/ --freeze.*//')
		# shellcheck disable=SC2086 # word lists on purpose
		s1=$(nice -n 19 "$P" fit --variant "$v" $start $rung $FIT $HOLD </dev/null | grep '^best' | to_sets)
		# shellcheck disable=SC2086
		best=$(nice -n 19 "$P" fit --variant "$v" $s1 $rung $FIT $HOLD </dev/null | grep '^best')
		echo "$name: $best"
		echo "  $(echo "$best" | to_sets)$held"
	done
	exit 0
fi

if [ "${1:-}" = "--argue" ]; then
	# One row per variant and own constant: chamber 1 alone, lk1 10 mm,
	# P1/Pa 1.5 (vibro-plant onset's first row), then the same with K = 0,
	# where the small-damping criterion R > 1 is exact.
	echo "| variant | own constant | x0 mm | R | RH margin | verdict | RH margin, K = 0 |"
	echo "|---|---|---|---|---|---|---|"
	while read -r v own; do
		# shellcheck disable=SC2086 # word lists on purpose
		row=$("$P" onset --variant "$v" $EQ9_FIT $own | awk -F'|' '$2 + 0 == 10')
		# shellcheck disable=SC2086
		k0=$("$P" onset --variant "$v" $EQ9_FIT $own --set k1=0 | awk -F'|' '$2 + 0 == 10 { print $6 }')
		echo "$row" | awk -F'|' -v v="$v" -v o="${own:--}" -v k0="$k0" \
			'{ sub(/^--set /, "", o); printf "| %s | %s |%s|%s|%s|%s| %s |\n", v, o, $3, $5, $6, $7, k0 }'
	done <<-EOF
		seat
		eq9
		lap --set lap=0.003
		lap --set lap=0.006
		eq9lap --set lap=0.001
		eq9lap --set lap=0.002
		eq9lap --set lap=0.003
		cover --set lcov=0.007
		cover --set lcov=0.0044
		eq9cover --set lcov=0.01
		eq9cover --set lcov=0.007
		eq9cover --set lcov=0.005
		series
	EOF
	exit 0
fi

"$P" targets --header
"$P" targets --variant seat --row "seat, defaults (today)"
# shellcheck disable=SC2086 # the sets are word lists on purpose
{
	"$P" targets --variant seat $SEAT_FIT --row "seat, fitted"
	"$P" targets --variant lap $LAP_FIT --row "lap, fitted"
	"$P" targets --variant cover $COVER_FIT --row "cover, fitted"
	"$P" targets --variant eq9 $EQ9_FIT --row "eq9, fitted"
	"$P" targets --variant series $SERIES_FIT --row "series, fitted"
	"$P" targets --variant lap $LAP2_FIT --row "lap, fitted from lap 14 mm"
	"$P" targets --variant cover $COVER2_FIT --row "cover, fitted from lcov 5 mm"
	"$P" targets --variant eq9lap $EQ9LAP_FIT --row "eq9lap, fitted"
	"$P" targets --variant eq9cover $EQ9COVER_FIT --row "eq9cover, fitted"
	"$P" targets --variant eq9lap $EQ9LAP2_FIT --row "eq9lap, fitted from lap 3 mm"
	"$P" targets --variant eq9cover $EQ9COVER2_FIT --row "eq9cover, fitted from lcov 7 mm"
	"$P" targets --variant seat $SEAT_HOLD --row "seat, Table 1 held (B)"
	"$P" targets --variant lap $LAP_HOLD --row "lap, Table 1 held (B)"
	"$P" targets --variant cover $COVER_HOLD --row "cover, Table 1 held (B)"
	"$P" targets --variant eq9 $EQ9_HOLD --row "eq9, Table 1 held (B)"
	"$P" targets --variant series $SERIES_HOLD --row "series, Table 1 held (B)"
	"$P" targets --variant eq9lap $EQ9LAP_HOLD --row "eq9lap, Table 1 held (B)"
	"$P" targets --variant eq9cover $EQ9COVER_HOLD --row "eq9cover, Table 1 held (B)"
}
echo
echo "Linearised onset of chamber 1 alone (vibro-plant onset; defaults, then the fitted sets):"
# shellcheck disable=SC2086
for v in "seat" "seat $SEAT_FIT" "lap $LAP_FIT" "cover $COVER_FIT" "eq9 $EQ9_FIT" \
	"series $SERIES_FIT" "lap $LAP2_FIT" "cover $COVER2_FIT" "eq9lap $EQ9LAP_FIT" \
	"eq9cover $EQ9COVER_FIT" "eq9lap $EQ9LAP2_FIT" "eq9cover $EQ9COVER2_FIT"; do
	echo
	"$P" onset --variant $v
done
