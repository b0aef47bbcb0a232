#!/bin/sh
# cli-test.sh — black-box checks of vibro-plant run/map/params/analyse (issue 7 item 5).
# Usage: B=build-model sh tests/host/plant-cli.sh    (exit 0 = all passed)
set -u
B=${B:-build}
P=$B/vibro-plant
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok - $1"; }
bad() { echo "not ok - $1"; fails=$((fails + 1)); }
expect_rc() { # want description cmd...
	want=$1 desc=$2
	shift 2
	"$@" >"$T/out" 2>"$T/err"
	rc=$?
	if [ "$rc" -eq "$want" ]; then ok "$desc (exit $rc)"; else bad "$desc: exit $rc, want $want"; fi
}
[ -x "$P" ] || { echo "cli-test: $P not built" >&2; exit 1; }

expect_rc 0 "run --json" "$P" run --json --duration 1
if python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); c=d["chamber1"]; assert set(d)=={"chamber1","chamber2"}; assert isinstance(c["sustained"],bool) and c["law"] and c["A_m"]>0 and c["f_hz"]>0' "$T/out"; then
	ok "run --json prints one object with A_m, f_hz, sustained, law"
else
	bad "run --json output: $(cat "$T/out")"
fi
expect_rc 2 "unknown key" "$P" run --set nosuch=1
grep -q "nosuch" "$T/err" && [ "$(wc -l <"$T/err")" -eq 1 ] && ok "unknown key: one line naming it" || bad "unknown key message: $(cat "$T/err")"
expect_rc 2 "value out of range" "$P" run --set m1=-1
grep -q "m1.*0.01 .. 100" "$T/err" && ok "out of range names the range" || bad "range message: $(cat "$T/err")"
expect_rc 2 "not a number" "$P" run --set c1=abc
expect_rc 0 "--candump records the nodes' frames" "$P" run --duration 0.5 --candump "$T/c.log"
if grep -q '^(1735689600.000000) vcan0 710#00$' "$T/c.log"; then ok "--candump log starts with REG1's boot-up"; else bad "--candump log: $(head -n 1 "$T/c.log")"; fi
printf 't_s,p1,p2\n0,1.0,1.0\n0.2,1.6,2.0\n' >"$T/s.csv"
expect_rc 0 "run --schedule --trace" "$P" run --schedule "$T/s.csv" --duration 0.5 --trace "$T/t.csv"
head -1 "$T/t.csv" | grep -q '^t_s,x1_m,v1_mps,x2_m,v2_mps,pk1_pa,pk2_pa,p1_pa,p2_pa' && ok "trace header" || bad "trace header: $(head -1 "$T/t.csv")"
tail -1 "$T/t.csv" | grep -q ',160000,200000$' && ok "trace follows the schedule" || bad "trace end: $(tail -1 "$T/t.csv")"
printf 't_s,p1,p2\n0,1.0\n' >"$T/bad.csv"
expect_rc 2 "malformed schedule" "$P" run --schedule "$T/bad.csv"
grep -q "bad.csv:2" "$T/err" && ok "schedule error names file:line" || bad "schedule message: $(cat "$T/err")"
expect_rc 0 "map 3x3" "$P" map --p1 1:2:3 --p2 1:2:3 --duration 0.3 --out "$T/map"
[ "$(wc -l <"$T/map/map.csv")" -eq 10 ] && ok "map csv has 9 points" || bad "map csv lines: $(wc -l <"$T/map/map.csv")"
[ -s "$T/map/map.png" ] && head -c 8 "$T/map/map.png" | grep -q PNG && ok "map png written" || bad "map png missing"
expect_rc 2 "map bad grid" "$P" map --p1 1:2 --p2 1:2:3
expect_rc 0 "params --markdown" "$P" params --markdown
grep -q '^| c3 | N/m |' "$T/out" && ok "params table has c3" || bad "params table"
# analyse judges a trace window with the classifier run uses: on the last
# 2 s of a 4 s run it must give run's own verdict (law and frequency); without
# the link the two elements differ (18.5 and 15.1 Hz), so a mixed-up column shows.
expect_rc 0 "run --trace 4 s" "$P" run --duration 4 --no-link --json --trace "$T/a.csv"
cp "$T/out" "$T/run.json"
expect_rc 0 "analyse --json" "$P" analyse "$T/a.csv" --from 2 --to 4 --json
if python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); a=json.load(open(sys.argv[2]))
for c in ("chamber1","chamber2"):
    assert a[c]["law"]==r[c]["law"], (c, a[c]["law"], r[c]["law"])
    assert abs(a[c]["f_hz"]-r[c]["f_hz"]) < 0.01*r[c]["f_hz"], (c, a[c]["f_hz"], r[c]["f_hz"])
    assert "thd" in a[c] and "am" in a[c]' "$T/run.json" "$T/out"; then
	ok "analyse agrees with run on the same motion"
else
	bad "analyse vs run: $(cat "$T/out") / $(cat "$T/run.json")"
fi
expect_rc 2 "analyse a window the trace does not cover" "$P" analyse "$T/a.csv" --from 3 --to 8
grep -q "must cover" "$T/err" && ok "uncovered window explained" || bad "window message: $(cat "$T/err")"
expect_rc 2 "analyse without a window" "$P" analyse "$T/a.csv"
# Model variants (docs/model.md 7.5): selectable by name, the same as by index,
# each with its own code path; the onset test and the targets from outside.
expect_rc 2 "unknown variant" "$P" run --variant nosuch
grep -q "seat lap cover eq9 series" "$T/err" && [ "$(wc -l <"$T/err")" -eq 1 ] && ok "unknown variant: one line listing them" || bad "variant message: $(cat "$T/err")"
"$P" run --json --duration 1 --variant eq9 >"$T/v1" && "$P" run --json --duration 1 --set variant=3 >"$T/v2" && cmp -s "$T/v1" "$T/v2" && ok "--variant eq9 = --set variant=3" || bad "variant by name and index differ"
"$P" run --json --duration 1 >"$T/v0"
cmp -s "$T/v0" "$T/v1" && bad "eq9 runs exactly as seat" || ok "eq9 and seat differ"
# The combinations (7.6): eq9lap without an overlap is eq9, with one it is not.
"$P" run --json --duration 1 --variant eq9lap --set lap=0 >"$T/v3" && cmp -s "$T/v1" "$T/v3" && ok "eq9lap with lap 0 runs as eq9" || bad "eq9lap lap=0: $(cat "$T/v3") vs eq9 $(cat "$T/v1")"
"$P" run --json --duration 1 --variant eq9lap --set lap=0.003 >"$T/v4" && ! cmp -s "$T/v1" "$T/v4" && ok "eq9lap with lap 3 mm differs from eq9" || bad "eq9lap lap=3 mm runs as eq9"
expect_rc 0 "onset" "$P" onset
grep -q '^| 10 | 3.777 | .* air cushion (stable) |$' "$T/out" && grep -q '^| 60 | .* self-excites |$' "$T/out" && ok "onset: seat's 10 mm chamber stable, 60 mm self-excites (7.1)" || bad "onset output: $(cat "$T/out")"
expect_rc 0 "targets" "$P" targets
grep -q '^Table 1 rows 1-4 *ok *16/16' "$T/out" && ok "targets: default keeps Table 1 16/16" || bad "targets output: $(head -n 3 "$T/out")"
# fit --freeze (the rungs of docs/model.md 7.7): the frozen dimension is not
# searched, so it is neither printed nor moved; the others still are.
expect_rc 0 "fit --freeze lap" "$P" fit --variant lap --targets --samples 0 --iter 0 --freeze lap --set lap=0.004
grep '^best' "$T/out" | grep -q ' k=' && ! grep -q 'lap=' "$T/out" && ok "fit --freeze lap: lap not a dimension, k still one" || bad "fit --freeze output: $(cat "$T/out")"
expect_rc 2 "fit --freeze of no dimension" "$P" fit --freeze c1
grep -q -- "--freeze c1: not a fit dimension" "$T/err" && [ "$(wc -l <"$T/err")" -eq 1 ] && ok "fit --freeze c1: one line naming the dimensions" || bad "freeze message: $(cat "$T/err")"
# Rig presets (model/model_rigs.c): --rig is the same rig as its --set
# options (as vibro-plant rigs prints them), --set lands on top of it
# wherever it stands, and an unknown name is one line listing the presets.
sets=$("$P" rigs | sed -n '/^stand_build$/,/^[a-z]/{/--set/p}')
[ -n "$sets" ] && ok "rigs lists stand_build's keys" || bad "rigs output: $("$P" rigs)"
# shellcheck disable=SC2086
"$P" run --json --duration 1 $sets --set p1=2 >"$T/r1"
"$P" run --json --duration 1 --rig stand_build --set p1=2 >"$T/r2"
"$P" run --json --duration 1 --set p1=2 --rig=stand_build >"$T/r3"
cmp -s "$T/r1" "$T/r2" && cmp -s "$T/r1" "$T/r3" && ok "--rig stand_build = its --set options, in any order" || bad "--rig differs from its --set options: $(cat "$T/r1" "$T/r2" "$T/r3")"
cmp -s "$T/r1" "$T/v0" && bad "stand_build runs exactly as the default" || ok "stand_build and the default rig differ"
"$P" run --json --duration 1 --rig stand_build --set lk1=0.04 >"$T/r4"
cmp -s "$T/r4" "$T/r2" && bad "--set lk1 on top of --rig changed nothing" || ok "--set on top of --rig applies"
expect_rc 2 "unknown rig preset" "$P" run --rig nosuch
grep -q "default two_exciters stand_build" "$T/err" && [ "$(wc -l <"$T/err")" -eq 1 ] && ok "unknown preset: one line listing them" || bad "preset message: $(cat "$T/err")"
expect_rc 2 "--rig given twice" "$P" map --rig default --rig stand_build --p1 1:2:2 --p2 1:2:2
expect_rc 2 "params takes no --rig" "$P" params --rig default
# docs/modes.md carries the presets as vibro-plant rigs --markdown prints them.
"$P" rigs --markdown >"$T/rigs.md"
sed -n '/^<!-- rigs begin -->$/,/^<!-- rigs end -->$/{/^<!--/d;p}' docs/modes.md >"$T/rigs.doc"
cmp -s "$T/rigs.md" "$T/rigs.doc" && ok "docs/modes.md preset table is vibro-plant rigs --markdown" || bad "docs/modes.md preset table differs from '$P rigs --markdown': $(diff "$T/rigs.doc" "$T/rigs.md" | head -n 5)"
# docs/model.md's generated blocks (calib, the variant table, the front,
# the pick, the stand) are what the model prints now.
if B=$B sh tests/bench/gen-model-doc.sh --check >"$T/out" 2>&1; then ok "docs/model.md up to date"; else bad "$(cat "$T/out")"; fi
echo "cli-test: $fails failed"
[ "$fails" -eq 0 ]
