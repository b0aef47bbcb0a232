# A confirmed regime that the plant later loses (issue 6, item 1): in
# AUTOVIBRATION the plant's damping of element 2 drifts up (a fault switch
# of vibro-plant bus, 'drift k2 50': 11.6 -> 100 N s/m in under 2 s, where
# the rig stops self-exciting), the observer's measures show air cushion,
# vibrod notices the loss after [modes] regime_lost_s, re-applies the
# supplies and confirms once more, and when the regime does not come back
# it ends in FAULT with CONFIRM_TIMEOUT: both supplies 0 and the reason on
# the bus.
. tests/integration/lib.sh
printf '[modes]\nconfirm_timeout_s = 4\n' >"$T/vibrod.conf"
start_dump
start_autovibration
sleep 2
grep -q 'lost' "$T/vibrod.err" && fail "regime lost before anything changed"
n0=$(bus_lines)
plant_cmd "drift k2 50"
wait_for "$T/vibrod.err" 'AUTOVIBRATION lost: the measures show air_cushion instead of harmonic' 30 ||
	fail "the loss was not noticed"
wait_for "$T/vibrod.err" 'FAULT: AUTOVIBRATION:harmonic lost and not back' 30 ||
	fail "no FAULT after the loss"
sed -n 's/^<[0-9]>//p' "$T/vibrod.err" | grep -E 'lost|RETRY|not confirmed|FAULT' | head -5
sleep 1.5
expect_safe_fault "$n0" '"confirm_timeout"'
