# systemctl reload at rest applies a changed [program] (vibroctl program then
# runs the new one: 3 steps from the config line after its two comments),
# and a broken file is refused with file:line, the unit stays active, the
# new-good program stays.
. tests/systemd/lib.sh
# Line numbers after calm_conf's lines (its count depends on the guest:
# a one-CPU guest's tick_hz is one more).
n=$(calm_conf | wc -l)
first=$((n + 4)) bogus=$((n + 3))
mkdir -p /etc/vibrod
conf=/etc/vibrod/$IF.conf
{ calm_conf; printf '[program]\nstep = idle 0.3\n'; } >"$conf"
# shellcheck disable=SC2086
start_plant $CALM_PLANT
sd_start "$UNIT"
{ calm_conf; printf '# the second program,\n# three steps\n[program]\nstep = idle 0.3\nstep = idle 0.3\nstep = idle 0.3\n'; } >"$conf"
systemctl reload "$UNIT" || fail "systemctl reload failed"
wait_journal "$UNIT" 'reload: configuration reloaded' 20 || fail "the changed file was not reloaded"
run_prog() {
	"$B/vibroctl" -i "$IF" --timeout 30 program >"$T/ctl.log" 2>&1 || fail "vibroctl program: $(cat "$T/ctl.log")"
	wait_journal_n "$UNIT" "program done" "$1" 30 || fail "program run $1 did not end"
	[ "$(journal "$UNIT" | grep -c "program done")" -eq "$1" ] || fail "program runs: $(journal "$UNIT" | grep -c 'program done'), want $1"
}
run_prog 1
journal "$UNIT" | grep -q "program step 1 of 3 (config line $first)" || fail "the reloaded program did not run: $(journal "$UNIT" | grep 'program step')"
{ calm_conf; printf '[program]\nstep = idle 0.3\n[bogus]\nx = 1\n'; } >"$conf"
systemctl reload "$UNIT" || fail "systemctl reload of a broken file failed"
wait_journal "$UNIT" 'reload: keeping the running configuration' 20 || fail "the broken file was not refused"
journal "$UNIT" | grep -q "$IF.conf:$bogus: unknown section \[bogus\]" || fail "the refusal does not name file:line"
[ "$(prop "$UNIT" ActiveState)" = active ] || fail "$UNIT is $(prop "$UNIT" ActiveState) after the bad reload"
run_prog 2
[ "$(journal "$UNIT" | grep -c "program step 1 of 3 (config line $first)")" -eq 2 ] || fail "the kept program is not the reloaded one"
echo "ok: reload applied, broken file refused"
