# No pressure pulse when vibrod starts (issue 12, 3).  SIGKILL at pressure:
# the regulators vent on the lost heartbeat; when vibrod comes back, its
# 0/vent set points must be on the bus before its first heartbeat and any
# NMT start, or a regulator that resumes its last set point on the
# master's return pressurises the rig.  Both regulator behaviours.  The
# regulators' master timeout is 3 s, not 1 s: what is tested is the restart,
# and a starved VM must not vent the rig before the SIGKILL.
. tests/integration/lib.sh
last_row() { tail -n 2 "$T/trace.csv" | head -n 1; }
for back in resume vent; do
	start_plant --master-back "$back" --master-timeout 3
	start_daemon
	wait_for "$T/vibrod.err" 'ready' 30 || fail "$back: vibrod not ready"
	echo "$back: $(date +%T) ready, commanding 250 kPa"
	"$B/vibroctl" -i "$IF" --timeout 10 mode air_cushion --p1 250kPa --p2 250kPa \
		>"$T/cmd.out" 2>&1 || fail "$back: mode command: $(cat "$T/cmd.out")"
	# Until the plant's supplies (absolute, trace columns 9 and 10) near 250 kPa
	# gauge.  The trace's last line may be half written: judge the one before.
	up=0
	for i in $(seq 1 60); do
		last_row | awk -F, '{ exit !(NF >= 12 && $9 > 340000 && $10 > 340000) }' && { up=1; break; }
		sleep 0.5
	done
	[ "$up" -eq 1 ] || fail "$back: supplies never reached 240 kPa: $(tail -n 1 "$T/trace.csv")"
	echo "$back: $(date +%T) at pressure: SIGKILL"
	kill -KILL $DAEMON
	wait $DAEMON 2>/dev/null
	# The regulators vent themselves after their master timeout.
	down=0
	for i in $(seq 1 60); do
		last_row | awk -F, '{ exit !(NF >= 12 && $9 < 101000 && $10 < 101000) }' && { down=1; break; }
		sleep 0.5
	done
	[ "$down" -eq 1 ] || fail "$back: regulators did not vent after SIGKILL: $(tail -n 1 "$T/trace.csv")"
	n0=$(wc -l <"$T/trace.csv")
	echo "$back: $(date +%T) vented: restarting vibrod"
	start_daemon
	wait_for "$T/vibrod.err" 'ready' 30 || fail "$back: restarted vibrod not ready"
	sleep 1
	peak=$(tail -n +"$((n0 + 1))" "$T/trace.csv" |
		awk -F, 'BEGIN { m = 0 } NF >= 12 { if ($9 > m) m = $9; if ($10 > m) m = $10 } END { printf "%.0f", m }')
	echo "$back: peak supply after the restart $peak Pa absolute"
	# A few kPa at most above atmospheric (1e5 Pa in the model).
	[ "$peak" -le 103000 ] || fail "$back: pressure pulse on restart: $peak Pa absolute"
	kill $DAEMON $PLANT
	wait $DAEMON $PLANT 2>/dev/null
	mv "$T/trace.csv" "$T/trace-$back.csv"
	mv "$T/vibrod.err" "$T/vibrod-$back.err"
done
