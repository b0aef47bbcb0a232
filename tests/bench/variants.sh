#!/bin/sh
# variants.sh — the candidate x target table of docs/model.md 7.5: every
# model variant, with the shared constants its fit found, against every
# target of vibro-plant targets, and the linearised onset test of its
# 10 mm chamber (vibro-plant onset).
#
#   B=build sh tests/bench/variants.sh          # the table from the fitted sets below
#   B=build sh tests/bench/variants.sh --fit    # rerun the fits (the protocol), print
#                                               # each variant's best set as --set args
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
[ -x "$P" ] || { echo "variants.sh: $P not built (make B=$B)" >&2; exit 1; }

# "best cost ... : c=V k=V ..." -> --set arguments (c, k, rs, rx are per chamber).
to_sets() {
	sed 's/.*: //' | tr ' ' '\n' | awk -F= 'NF == 2 {
		if ($1 == "c" || $1 == "k" || $1 == "rs" || $1 == "rx")
			printf "--set %s1=%s --set %s2=%s ", $1, $2, $1, $2
		else
			printf "--set %s=%s ", $1, $2 }'
}

if [ "${1:-}" = "--fit" ]; then
	for v in seat lap cover eq9 series; do
		best=$(nice -n 10 "$P" fit --variant "$v" $FIT | grep '^best')
		echo "$v: $best"
		echo "  $(echo "$best" | to_sets)"
	done
	exit 0
fi

# The fitted sets (output of --fit, budget $FIT).
SEAT_FIT="--set c1=4440.16 --set c2=4440.16 --set k1=11.5692 --set k2=11.5692 --set rs1=0.00279632 --set rs2=0.00279632 --set rx1=0.00749539 --set rx2=0.00749539 --set mu=0.995066 --set mue=0.323885 --set beta=1.24226 --set cc=1665.79"
LAP_FIT="--set c1=5397.63 --set c2=5397.63 --set k1=13.3717 --set k2=13.3717 --set rs1=0.00220593 --set rs2=0.00220593 --set rx1=0.00680638 --set rx2=0.00680638 --set mu=0.996626 --set mue=0.379372 --set beta=1.30399 --set cc=1259.08 --set lap=0.00527428"
COVER_FIT="--set c1=4002.72 --set c2=4002.72 --set k1=5.68029 --set k2=5.68029 --set rs1=0.002618 --set rs2=0.002618 --set rx1=0.00870675 --set rx2=0.00870675 --set mu=0.927331 --set mue=0.358233 --set beta=1.21288 --set cc=2186.13 --set lcov=0.0128216"
EQ9_FIT="--set c1=4606.48 --set c2=4606.48 --set k1=14.8437 --set k2=14.8437 --set rs1=0.00296958 --set rs2=0.00296958 --set rx1=0.00742905 --set rx2=0.00742905 --set mu=0.902265 --set mue=0.335203 --set beta=1.25398 --set cc=1507.19"
SERIES_FIT="--set c1=5899.5 --set c2=5899.5 --set k1=0.427602 --set k2=0.427602 --set rs1=0.00161558 --set rs2=0.00161558 --set rx1=0.00606568 --set rx2=0.00606568 --set mu=0.924909 --set mue=0.3 --set beta=1.13922 --set cc=1846.19"

"$P" targets --header
"$P" targets --variant seat --row "seat, defaults (today)"
# shellcheck disable=SC2086 # the sets are word lists on purpose
{
	"$P" targets --variant seat $SEAT_FIT --row "seat, fitted"
	"$P" targets --variant lap $LAP_FIT --row "lap, fitted"
	"$P" targets --variant cover $COVER_FIT --row "cover, fitted"
	"$P" targets --variant eq9 $EQ9_FIT --row "eq9, fitted"
	"$P" targets --variant series $SERIES_FIT --row "series, fitted"
}
echo
echo "Linearised onset of chamber 1 alone (vibro-plant onset; defaults, then the fitted sets):"
# shellcheck disable=SC2086
for v in "seat" "seat $SEAT_FIT" "lap $LAP_FIT" "cover $COVER_FIT" "eq9 $EQ9_FIT" \
	"series $SERIES_FIT"; do
	echo
	"$P" onset --variant $v
done
