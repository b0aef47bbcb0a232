# The [program] of the config, run at start: IDLE -> AIR_CUSHION ->
# AUTOVIBRATION(harmonic) -> AIR_CUSHION_HIGH -> IDLE on the default rig
# (Table 1 row 1: both chambers 40 mm, so only the harmonic law), each step
# confirmed by vibrod's observer, and each regime checked against the
# plant's TRUE motion (vibro-plant analyse over its trace), not the daemon's
# opinion.  The other laws run on their own rigs: t_modes_laws,
# t_modes_full_program.
. tests/integration/lib.sh
cat >"$T/vibrod.conf" <<'CONF'
[program]
autostart = true
step = air_cushion 3
step = autovibration:harmonic 5
step = air_cushion_high 3
step = idle until_confirmed
CONF
RIG_SETS=""
# The harmonic step is 5 s: the regime is confirmed while the
# self-excitation still builds up, and the judged window should see it
# settled.
run_program 120 "AIR_CUSHION:1 AUTOVIBRATION:1 AIR_CUSHION_HIGH:1"
judge_plateaus "10/10:air_cushion:C 60/100:harmonic:H 400/400:air_cushion:U"
[ "$SEQ" = CHU ] || fail "true regimes in order: '$SEQ', want CHU (cushion, harmonic, high cushion)"
