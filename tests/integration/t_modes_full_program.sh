# The full program of issue 6, item 5, on ONE rig: IDLE -> AIR_CUSHION ->
# AUTOVIBRATION (harmonic) -> AUTOVIBRATION (non-harmonic) -> PULSATING ->
# AIR_CUSHION_HIGH -> IDLE, each step confirmed by vibrod's observer, and
# each regime then checked on the plant's TRUE motion with vibro-plant
# analyse over its trace, not on the daemon's opinion.
#
# Law rig B (docs/modes.md, "Rigs for the laws"; docs/model.md 7.2 (f)):
# the experimental stand's geometry of Section 3 and Table 2 (lk 10 / 30 mm,
# total vibrating mass 1.57 kg) with the calibrated shared constants and a
# chamber-1 build of its own (face 38 mm, displacing face 15 mm, throttle
# 2.7 mm, preloads 37 / 9 mm).  Its pulsating supplies are Table 2's
# Test 14, P1/Pa 2.0 and P2/Pa 3.5, where the stand pulsated.
. tests/integration/lib.sh
{
	rig_conf stand_build
	cat <<'CONF'
[modes]
air_cushion_p1_pa = 10000
air_cushion_p2_pa = 40000
autovibration_harmonic_p1_pa = 40000
autovibration_harmonic_p2_pa = 200000
autovibration_non_harmonic_p1_pa = 170000
autovibration_non_harmonic_p2_pa = 480000
pulsating_p1_pa = 100000
pulsating_p2_pa = 250000
air_cushion_high_p1_pa = 400000
air_cushion_high_p2_pa = 400000
[program]
autostart = true
step = air_cushion 3
step = autovibration:harmonic 3
step = autovibration:non_harmonic 3
step = pulsating 3
step = air_cushion_high 3
step = idle until_confirmed
CONF
} >"$T/vibrod.conf"
run_program 200 "AIR_CUSHION:1 AUTOVIBRATION:2 PULSATING:1 AIR_CUSHION_HIGH:1"
judge_plateaus "10/40:air_cushion:C 40/200:harmonic:H 170/480:non_harmonic:N 100/250:pulsating:P 400/400:air_cushion:U"
[ "$SEQ" = CHNPU ] ||
	fail "true regimes in order: '$SEQ', want CHNPU (cushion, harmonic, non-harmonic, pulsating, high cushion)"
