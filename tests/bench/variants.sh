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
#   B=build sh tests/bench/variants.sh --fading    # docs/model.md 7.7: the 10 mm
#                 # chamber against Table 1's fading row 2 ch 2, linearised, every set
#   B=build sh tests/bench/variants.sh --pick [TABLE.md...]  # docs/model.md 7.7:
#                 # the rule of issue 18 item 3 applied to every row of the
#                 # table and the front (or of the given outputs of both)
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

if [ "${1:-}" = "--pick" ]; then
	shift
	if [ $# -eq 0 ]; then
		t=$(mktemp -d)
		trap 'rm -rf "$t"' EXIT
		sh "$0" >"$t/table" && sh "$0" --front >"$t/front"
		set -- "$t/table" "$t/front"
	fi
	# Every candidate row (variant and fit) of the target tables: item 4's
	# first condition (vibro-plant calib 16/16, the Table 1 target) before
	# anything else, then the count of targets met; a tie goes to the
	# default in use, the only candidate that keeps the rest of item 4
	# (law rigs, demo, obs-score, speed) without a change.
	awk -F'|' 'NF == 19 && $2 !~ /^ *variant *$/ && $2 !~ /^-+$/ {
		name = $2; gsub(/^ +| +$/, "", name)
		if (seen[name]++) next
		met = $18; gsub(/[^0-9\/]/, "", met); split(met, m, "/")
		keeps = $3 ~ /ok/
		t1 = $3; gsub(/^ +| +$/, "", t1)
		n++; nm[n] = name; mt[n] = m[1] + 0; of = m[2]; kp[n] = keeps; tt[n] = t1
	}
	END {
		# insertion sort (stable): kept Table 1 first, then more targets
		# met, then table order
		for (i = 1; i <= n; i++) {
			k = i
			for (j = i - 1; j >= 1 && (kp[ord[j]] < kp[k] || (kp[ord[j]] == kp[k] && mt[ord[j]] < mt[k])); j--)
				ord[j + 1] = ord[j]
			ord[j + 1] = k
		}
		print "| rank | candidate (variant, fit) | Table 1 rows 1-4 (item 4: calib 16/16) | targets met |"
		print "|---|---|---|---|"
		for (i = 1; i <= n; i++) {
			k = ord[i]
			printf "| %d | %s | %s | %d/%d |\n", i, nm[k], tt[k], mt[k], of
		}
		top = ord[1]; ties = ""; win = ""
		for (i = 1; i <= n; i++) {
			k = ord[i]
			if (kp[k] != kp[top] || mt[k] != mt[top]) break
			ties = ties (ties == "" ? "" : "; ") nm[k]
			if (nm[k] ~ /defaults \(today\)/) win = nm[k]
		}
		if (win == "") win = nm[top]
		printf "\n%s candidates; %s keep Table 1; best by the rule: %s (%d/%d); the pick: %s\n",
			n, kept(), ties, mt[top], of, win
	}
	function kept(   i, c) { for (i = 1; i <= n; i++) c += kp[i]; return c }' "$@"
	exit 0
fi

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
	done | tee "${TMPDIR:-/tmp}/stand.$$"
	# The same lines as a table: law, amplitude and frequency per element.
	echo
	echo "| test | reading | P1/Pa / P2/Pa (model) | link | element 2 (working body) | element 1 |"
	echo "|---|---|---|---|---|---|"
	awk '{
		split($0, h, ": ")
		n = split(h[1], w, " ")
		el(2, e2); el(1, e1)
		printf "| %s | %s | %s | %s | %s | %s |\n", w[1], w[2] == "abs" ? "absolute" : "gauge",
			w[4], $0 ~ /no link/ ? "off" : "on", e2, e1
	}
	function el(j, out,   s, a, f, l) {
		s = $0; sub(".*\"chamber" j "\": \\{", "", s); sub("\\}.*", "", s)
		a = s; sub(".*\"A_m\": ", "", a); sub(",.*", "", a)
		f = s; sub(".*\"f_hz\": ", "", f); sub(",.*", "", f)
		l = s; sub(".*\"law\": \"", "", l); sub("\".*", "", l)
		a += 0; f += 0
		out = sprintf("%s, A %s", l, a < 1e-9 ? "< 0.001 um" : a < 1e-4 ? sprintf("%.3g um", a * 1e6) : sprintf("%.3g mm", a * 1e3))
		out = out (f > 0 ? sprintf(", %.1f Hz", f) : ", not sustained")
		if (j == 2) e2 = out; else e1 = out
	}' "${TMPDIR:-/tmp}/stand.$$"
	rm -f "${TMPDIR:-/tmp}/stand.$$"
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

# The rungs' fitted sets (output of --front-fit; the held lever last).
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_LAP2="--set c1=4553.52 --set c2=4553.52 --set k1=20.0235 --set k2=20.0235 --set rs1=0.00267132 --set rs2=0.00267132 --set rx1=0.00734094 --set rx2=0.00734094 --set mu=0.934593 --set mue=0.325324 --set beta=1.28354 --set cc=1378.78 --set lap=0.002"
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_LAP3="--set c1=4418.12 --set c2=4418.12 --set k1=18.7041 --set k2=18.7041 --set rs1=0.00274501 --set rs2=0.00274501 --set rx1=0.00660402 --set rx2=0.00660402 --set mu=0.994146 --set mue=0.330604 --set beta=1.3728 --set cc=1112.7 --set lap=0.003"
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_LAP4="--set c1=4990.42 --set c2=4990.42 --set k1=18.0624 --set k2=18.0624 --set rs1=0.00503685 --set rs2=0.00503685 --set rx1=0.00579296 --set rx2=0.00579296 --set mu=0.946685 --set mue=0.300046 --set beta=1.1835 --set cc=860.822 --set lap=0.004"
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_LAP5="--set c1=4988.14 --set c2=4988.14 --set k1=20.3176 --set k2=20.3176 --set rs1=0.00273624 --set rs2=0.00273624 --set rx1=0.0070452 --set rx2=0.0070452 --set mu=0.840717 --set mue=0.3 --set beta=1.29254 --set cc=643.91 --set lap=0.005"
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_LAP6="--set c1=4203.64 --set c2=4203.64 --set k1=20.4691 --set k2=20.4691 --set rs1=0.00160601 --set rs2=0.00160601 --set rx1=0.00725167 --set rx2=0.00725167 --set mu=0.980668 --set mue=0.330897 --set beta=1.33332 --set cc=1167.58 --set lap=0.006"
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_EQ9K0="--set c1=4407.65 --set c2=4407.65 --set rs1=0.00440591 --set rs2=0.00440591 --set rx1=0.00718389 --set rx2=0.00718389 --set mu=0.888208 --set mue=0.321524 --set beta=1.21218 --set cc=2450.02 --set k1=0 --set k2=0"
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_EQ9K1="--set c1=4393.55 --set c2=4393.55 --set rs1=0.00506989 --set rs2=0.00506989 --set rx1=0.00754174 --set rx2=0.00754174 --set mu=0.869027 --set mue=0.3 --set beta=1.16192 --set cc=2369.57 --set k1=1 --set k2=1"
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_EQ9K2="--set c1=4504 --set c2=4504 --set rs1=0.00397244 --set rs2=0.00397244 --set rx1=0.00743422 --set rx2=0.00743422 --set mu=0.896679 --set mue=0.307825 --set beta=1.16588 --set cc=2330.25 --set k1=2 --set k2=2"
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_EQ9K4="--set c1=4473.4 --set c2=4473.4 --set rs1=0.00422583 --set rs2=0.00422583 --set rx1=0.00751268 --set rx2=0.00751268 --set mu=0.888057 --set mue=0.306116 --set beta=1.18447 --set cc=2438.49 --set k1=4 --set k2=4"
# shellcheck disable=SC2034 # read through eval (FRONT_SETS)
FRONT_EQ9K8="--set c1=4627.24 --set c2=4627.24 --set rs1=0.00280298 --set rs2=0.00280298 --set rx1=0.00671294 --set rx2=0.00671294 --set mu=0.847716 --set mue=0.377891 --set beta=1.14825 --set cc=2567.12 --set k1=8 --set k2=8"
FRONT_SETS="lap2 lap 2 mm|FRONT_LAP2
lap3 lap 3 mm|FRONT_LAP3
lap4 lap 4 mm|FRONT_LAP4
lap5 lap 5 mm|FRONT_LAP5
lap6 lap 6 mm|FRONT_LAP6
eq9k0 eq9 K 0|FRONT_EQ9K0
eq9k1 eq9 K 1|FRONT_EQ9K1
eq9k2 eq9 K 2|FRONT_EQ9K2
eq9k4 eq9 K 4|FRONT_EQ9K4
eq9k8 eq9 K 8|FRONT_EQ9K8"

if [ "${1:-}" = "--front" ]; then
	# One line per rung: the lever, the fitted spring rate, Table 1, the
	# linearised test of the 10 mm chamber alone at P1/Pa 1.5 (vibro-plant
	# onset's 10 mm row) beside the run of the same chamber from rest
	# (targets' "10 mm chamber alone"), and the count of targets met; then
	# every target per rung (vibro-plant targets --row).
	t=$(mktemp -d)
	trap 'rm -rf "$t"' EXIT
	echo "| rung (protocol B, lever held) | C N/m | K N s/m | Table 1 rows 1-4 | x0 mm | R at 10 mm | RH margin at 10 mm | linearised | 10 mm chamber alone, run from rest | row 2 ch 2 alone (fading): R, margin | row 3 ch 2 alone (fading): R, margin | met |"
	echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
	echo "$FRONT_SETS" | while IFS='|' read -r rung var; do
		# shellcheck disable=SC2086 # word lists on purpose
		set -- $rung
		v=$2 label="$2, $3 $4 held (B)"
		sets=
		eval "sets=\$$var"
		# shellcheck disable=SC2086
		row=$("$P" targets --variant "$v" $sets --row "$label")
		echo "$row" >>"$t/rows"
		# shellcheck disable=SC2086
		on=$("$P" onset --variant "$v" $sets | awk -F'|' '$2 + 0 == 10')
		# Table 1's two fading entries without the link, each chamber alone
		# as the linearised test sees it: row 2 ch 2 (lk 40 mm, lt 1 mm,
		# P/Pa 1.8, 1 kg), row 3 ch 2 (lk 20 mm, lt 1 mm, P/Pa 2.5, 2 kg).
		# shellcheck disable=SC2086
		f2=$("$P" onset --variant "$v" $sets --set p1=1.8 --set lt1=0.001 |
			awk -F'|' '$2 + 0 == 40 { gsub(/ /, "", $6); printf "%.2f, %s", $5, $6 }')
		# shellcheck disable=SC2086
		f3=$("$P" onset --variant "$v" $sets --set p1=2.5 --set lt1=0.001 --set m1=2 |
			awk -F'|' '$2 + 0 == 20 { gsub(/ /, "", $6); printf "%.2f, %s", $5, $6 }')
		c=$(echo "$sets" | sed 's/.*--set c1=\([^ ]*\).*/\1/')
		k=$(echo "$sets" | sed 's/.*--set k1=\([^ ]*\).*/\1/')
		printf '%s\n' "$row" | awk -F'|' -v on="$on" -v c="$c" -v k="$k" -v f2="$f2" -v f3="$f3" '{
			split(on, o, "|")
			printf "|%s| %s | %s |%s|%s|%s|%s|%s|%s| %s | %s |%s|\n", $2, c, k, $3, o[3], o[5], o[6], o[7], $6, f2, f3, $18 }'
	done
	echo
	"$P" targets --header
	cat "$t/rows"
	exit 0
fi

if [ "${1:-}" = "--fading" ]; then
	# Every fitted set of the table and the front: the 10 mm chamber that
	# must self-excite (lk 10 mm, lt 2 mm, P/Pa 1.5) against Table 1's
	# fading chamber of the same build family (row 2 ch 2: lk 40 mm, lt 1
	# mm, P/Pa 1.8), each alone, linearised (vibro-plant onset).
	# shellcheck disable=SC2034 # read through eval, the defaults
	NONE=
	echo "| set | R, 10 mm chamber | margin | R, row 2 ch 2 (paper: fading) | margin | ratio of the R | row 2 ch 2 in vibro-plant calib |"
	echo "|---|---|---|---|---|---|---|"
	while read -r name v var; do
		sets=
		eval "sets=\$$var"
		# shellcheck disable=SC2086 # word lists on purpose
		a=$("$P" onset --variant "$v" $sets | awk -F'|' '$2 + 0 == 10 { print $5, $6 }')
		# shellcheck disable=SC2086
		b=$("$P" onset --variant "$v" $sets --set p1=1.8 --set lt1=0.001 | awk -F'|' '$2 + 0 == 40 { print $5, $6 }')
		# shellcheck disable=SC2086
		c=$("$P" calib --variant "$v" $sets | awk -F'|' '$2 + 0 == 2 && $3 + 0 == 2 && $4 ~ /off/ {
			gsub(/ /, "", $6); gsub(/ /, "", $10)
			print $10 == "ok" ? "fades (ok)" : "sustained, " $6 " mm (miss)" }')
		echo "$a $b" | awk -v n="$name" -v c="$c" '{ gsub(/,/, ", ", n); gsub(/-/, " ", n)
			printf "| %s | %.2f | %s | %.2f | %s | %.2f | %s |\n", n, $1, $2, $3, $4, $1 / $3, c }'
	done <<-EOF
		seat,defaults seat NONE
		seat,fitted seat SEAT_FIT
		lap,fitted lap LAP_FIT
		cover,fitted cover COVER_FIT
		eq9,fitted eq9 EQ9_FIT
		series,fitted series SERIES_FIT
		lap,from-lap-14-mm lap LAP2_FIT
		cover,from-lcov-5-mm cover COVER2_FIT
		eq9lap,fitted eq9lap EQ9LAP_FIT
		eq9cover,fitted eq9cover EQ9COVER_FIT
		eq9lap,from-lap-3-mm eq9lap EQ9LAP2_FIT
		eq9cover,from-lcov-7-mm eq9cover EQ9COVER2_FIT
		seat,B seat SEAT_HOLD
		lap,B lap LAP_HOLD
		cover,B cover COVER_HOLD
		eq9,B eq9 EQ9_HOLD
		series,B series SERIES_HOLD
		eq9lap,B eq9lap EQ9LAP_HOLD
		eq9cover,B eq9cover EQ9COVER_HOLD
		lap,2-mm-held lap FRONT_LAP2
		lap,3-mm-held lap FRONT_LAP3
		lap,4-mm-held lap FRONT_LAP4
		lap,5-mm-held lap FRONT_LAP5
		lap,6-mm-held lap FRONT_LAP6
		eq9,K-0-held eq9 FRONT_EQ9K0
		eq9,K-1-held eq9 FRONT_EQ9K1
		eq9,K-2-held eq9 FRONT_EQ9K2
		eq9,K-4-held eq9 FRONT_EQ9K4
		eq9,K-8-held eq9 FRONT_EQ9K8
	EOF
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
