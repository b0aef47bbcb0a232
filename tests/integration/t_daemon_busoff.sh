# Bus-off, as the controller reports it: an error frame (CAN_ERR_BUSOFF)
# injected on vcan0 puts the rig into FAULT with the bus_off reason, both
# regulators commanded to 0, and the daemon keeps running.
. tests/integration/lib.sh
start_dump
start_plant
start_daemon
wait_for "$T/vibrod.err" 'ready' 30 || fail "vibrod not ready"
n0=$(bus_lines)
/usr/bin/python3 - "$IF" <<'PY' || fail "could not inject the error frame"
import socket, struct, sys
s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
s.bind((sys.argv[1],))
CAN_ERR_FLAG, CAN_ERR_BUSOFF = 0x20000000, 0x40
s.send(struct.pack("=IB3x8s", CAN_ERR_FLAG | CAN_ERR_BUSOFF, 8, bytes(8)))
PY
wait_for "$T/vibrod.err" 'FAULT: CAN controller bus-off' 20 || fail "bus-off not turned into a fault"
sleep 1
"$B/vibroctl" -i "$IF" --timeout 10 status --json >"$T/status.log" 2>&1 || fail "no status"
grep -q '"mode":"FAULT"' "$T/status.log" || fail "not FAULT: $(cat "$T/status.log")"
grep -q '"bus_off"' "$T/status.log" || fail "reason missing: $(cat "$T/status.log")"
for id in 210 211; do
	frames_after "$n0" " $id#" | tail -n 3 >"$T/sp.txt"
	grep -vq " $id#02000000\$" "$T/sp.txt" && fail "set point $id not 0/vent: $(cat "$T/sp.txt")"
done
kill -0 $DAEMON || fail "vibrod died"
