# A full disk (a 256 KiB tmpfs) degrades the recorder to counting drops,
# with one log line, and leaves the control loop alone: no ring drops (the
# writer kept draining: the loop never waited for it) and no more ticks
# late by over 5 ms (a stalled loop, not the emulator's usual lateness)
# than in the runs that record to a disk with room just before and just
# after it (a loose bound: the VM's load varies from run to run; judged
# on ticks over 1 ms and one run with room, it failed with one CPU, 0.36
# against 0.07 of the ticks).
. tests/integration/lib.sh
mkdir -p "$T/full" "$T/ok" "$T/prom1" "$T/prom2"
mount -t tmpfs -o size=256k tmpfs "$T/full" || fail "cannot mount a tmpfs (needs root)"
trap 'kill $PIDS 2>/dev/null; for _p in $PIDS; do wait $_p 2>/dev/null; done; umount "$T/full"' EXIT
start_plant
late() { # PROM-FILE: fraction of ticks later than 5 ms, and the drops
	awk '/^vibrod_tick_lateness_seconds_bucket.*le="0.005"/ { b = $2 }
	     /^vibrod_tick_lateness_seconds_count/ { n = $2 }
	     /^vibrod_record_dropped_total.*ring/ { r = $2 }
	     /^vibrod_record_dropped_total.*disk/ { d = $2 }
	     END { printf "%.4f %d %d %d\n", n ? 1 - b / n : 1, n, r, d }' "$1"
}
run() { # DIR PROM
	printf '[metrics]\ntextfile_dir = %s\n[nodes]\nreg1_timeout_ms = 5000\nreg2_timeout_ms = 5000\nadc_timeout_ms = 5000\n' "$2" >"$T/m.conf"
	start_daemon -c "$T/m.conf" --record-dir "$1"
	wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
	sleep 6
	cp "$2/vibrod_$IF.prom" "$2/snap"
	kill -TERM $DAEMON
	wait $DAEMON || fail "vibrod exited with $?"
	mv "$T/vibrod.err" "$2/vibrod.err"
}
mkdir -p "$T/ok2" "$T/prom3"
run "$T/ok" "$T/prom1"
run "$T/full" "$T/prom2"
run "$T/ok2" "$T/prom3"
set -- $(late "$T/prom1/snap")
ok_late=$1 ok_ticks=$2
set -- $(late "$T/prom3/snap")
ok2_late=$1 ok2_ticks=$2
set -- $(late "$T/prom2/snap")
full_late=$1 ticks=$2 ring=$3 disk=$4
echo "ticks later than 5 ms: $ok_late of $ok_ticks and $ok2_late of $ok2_ticks with room," \
	"$full_late of $ticks on the full disk; full disk: $ring ring drops, $disk disk drops"
n=$(grep -c 'recorder: writing .* failed' "$T/prom2/vibrod.err")
[ "$n" -eq 1 ] || fail "expected one log line about the full disk, got $n: $(grep recorder "$T/prom2/vibrod.err")"
grep 'recorder: writing' "$T/prom2/vibrod.err"
[ "$disk" -gt 1000 ] || fail "disk drops not counted ($disk)"
[ "$ring" -eq 0 ] || fail "the ring dropped $ring entries: the writer blocked"
grep -q 'recorder' "$T/prom1/vibrod.err" && fail "recorder complained with room: $(grep recorder "$T/prom1/vibrod.err")"
awk -v a="$ok_late" -v c="$ok2_late" -v b="$full_late" 'BEGIN { if (c > a) a = c; exit !(b <= 2 * a + 0.1) }' ||
	fail "the loop got later on the full disk: $full_late vs $ok_late and $ok2_late of ticks > 5 ms"
exit 0
