#!/usr/bin/python3
"""tests/integration/detect.py -- a heartbeat timeout judged on the bus.

usage: detect.py BUS.LOG NODE_HB_ID TIMEOUT_MS SLACK_MS [--after T]

BUS.LOG is candump -L.  The detection is vibrod's first fault EMCY (0x081
with a non-zero code) after T; the fault's start is the last heartbeat of
the silenced node (NODE_HB_ID, hex, e.g. 711) before it.  Both are kernel
receive times of frames on the bus, so the delay between them does not
depend on when the test script, the plant or candump got the CPU.

It must never be shorter than the timeout (a node judged lost while its
heartbeat was still due), and not longer than the timeout plus SLACK_MS plus
the time vibrod itself was demonstrably not running: its longest silence
between the node's last heartbeat and the detection (vibrod sends its
heartbeat and status every 100 ms; a loaded machine that does not schedule
it delays the detection, which is the machine's doing).  Prints one line
and exits 1 when a bound is broken, 2 when the bus shows no detection.
"""
import sys

OURS = {0x701, 0x181, 0x281, 0x381, 0x481, 0x210, 0x211}
PERIOD_MS = 100.0


def frames(path):
    with open(path, errors="replace") as f:
        for line in f:
            try:
                ts, _iface, frame = line.split()
                cid, data = frame.split("#", 1)
                yield float(ts.strip("()")), int(cid, 16), data.upper()
            except ValueError:
                continue


def main(argv):
    bus, hb_id, timeout, slack = argv[0], int(argv[1], 16), float(argv[2]), float(argv[3])
    after = float(argv[5]) if len(argv) > 5 and argv[4] == "--after" else 0.0
    last_hb, own, detect = None, [], None
    for t, cid, data in frames(bus):
        if cid == hb_id:
            last_hb = t
        elif cid == 0x081 and t >= after and len(data) >= 4 and data[:4] != "0000":
            detect = t
            break
        elif cid in OURS:
            own.append(t)
    if detect is None or last_hb is None:
        print("detect: no fault EMCY of vibrod after %.6f, or no heartbeat 0x%03X before it" %
              (after, hb_id))
        return 2
    delay = (detect - last_hb) * 1e3
    span = [last_hb] + [t for t in own if t >= last_hb] + [detect]
    silence = max(b - a for a, b in zip(span, span[1:])) * 1e3
    hi = timeout + slack + max(0.0, silence - PERIOD_MS)
    ok = timeout - 2.0 <= delay <= hi
    print("detect: 0x%03X last heard at %.6f, vibrod's fault EMCY %.1f ms later "
          "(timeout %.0f ms; vibrod's longest silence meanwhile %.1f ms; bounds %.0f..%.0f ms): %s" %
          (hb_id, last_hb, delay, timeout, silence, timeout - 2.0, hi, "ok" if ok else "OUT OF BOUNDS"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
