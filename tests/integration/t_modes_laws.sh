# The P0 -> P3 program through BOTH autovibration laws on law rig A, a rig
# whose map shows them (issue 6, item 5): IDLE -> AIR_CUSHION ->
# AUTOVIBRATION (harmonic) -> AUTOVIBRATION (non-harmonic) ->
# AIR_CUSHION_HIGH -> IDLE, each step confirmed by vibrod's observer, and
# each regime then checked on the plant's TRUE motion with vibro-plant
# analyse (the plant's classifier over its trace), not on the daemon's
# opinion.
#
# Law rig A (docs/modes.md, "Rigs for the laws"): the calibrated constants
# of Table 1, chambers of different length (48.5 / 32.5 mm) and masses
# 2.15 / 0.5 kg.  Alone its exciters run at 11.8 and 29.6 Hz (ratio 2.5);
# linked, the working body carries both: the non-harmonic law of Section 4.4.
. tests/integration/lib.sh
{
	rig_conf two_exciters
	cat <<'CONF'
[modes]
air_cushion_p1_pa = 40000
air_cushion_p2_pa = 100000
autovibration_harmonic_p1_pa = 160000
autovibration_harmonic_p2_pa = 100000
autovibration_non_harmonic_p1_pa = 320000
autovibration_non_harmonic_p2_pa = 280000
air_cushion_high_p1_pa = 700000
air_cushion_high_p2_pa = 700000
[program]
autostart = true
step = air_cushion 3
step = autovibration:harmonic 3
step = autovibration:non_harmonic 3
step = air_cushion_high 3
step = idle until_confirmed
CONF
} >"$T/vibrod.conf"
run_program 180 "AIR_CUSHION:1 AUTOVIBRATION:2 AIR_CUSHION_HIGH:1"
judge_plateaus "40/100:air_cushion:C 160/100:harmonic:H 320/280:non_harmonic:N 700/700:air_cushion:U"
[ "$SEQ" = CHNU ] || fail "true regimes in order: '$SEQ', want CHNU (cushion, harmonic, non-harmonic, high cushion)"
