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
expect_safe_fault "$n0" '"bus_off"'
kill -0 $DAEMON || fail "vibrod died"
