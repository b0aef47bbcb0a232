#!/usr/bin/python3
"""tests/faults/inject.py -- the fault suite's frame injector (SocketCAN raw).

usage: inject.py IFACE LOG WHAT [ARGS]
  dlc N          every identifier of the protocol, every DLC 0..8, N random
                 payloads each (seeded: the same frames every run)
  impostor S     a foreign "vibrod" for S seconds: VIBROD_HB operational and
                 a STATUS_MODE every 100 ms
  seq            MODE_CMD with counters: a fresh one (AIR_CUSHION), then the
                 same counter again and an older one, both asking for
                 AIR_CUSHION_HIGH: both must be ignored (a plain IDLE is never
                 stale, docs/protocol.md, so it would be obeyed)
  busoff         one error frame with CAN_ERR_BUSOFF
Every frame sent is written to LOG in candump -L format, with the time just before it
was sent, so the judge (judge.py --injected) can tell it from vibrod's and
a scenario can take its fault time from the first one (python starts
slowly in the VM).
"""
import random
import socket
import struct
import sys
import time

IDS = [0x000, 0x080, 0x701, 0x710, 0x711, 0x720, 0x081, 0x090, 0x091, 0x0A0, 0x210, 0x211,
       0x190, 0x191, 0x1A0, 0x201, 0x301, 0x181, 0x281, 0x381, 0x481]


class Bus:
    def __init__(self, iface, log):
        self.s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        self.s.bind((iface,))
        self.iface = iface
        self.log = open(log, "a")
        self.n = 0

    def send(self, cid, data, flags=0):
        frame = struct.pack("=IB3x8s", cid | flags, len(data), bytes(data).ljust(8, b"\0"))
        # Stamped before the send: no reaction can precede it.  Stamped
        # after, a one-CPU guest ran vibrod's whole reaction (a set point
        # 2.3 ms before the stamp) before this process read the clock, and
        # the judge, which counts from the stamp, took the next one.
        t = time.time()
        while True:
            try:
                self.s.send(frame)
                break
            except OSError:  # ENOBUFS: the queue is full, wait a little
                time.sleep(0.001)
        self.n += 1
        self.log.write("(%.6f) %s %03X#%s\n" % (t, self.iface, cid | flags,
                                                 bytes(data).hex().upper()))
        self.log.flush()


def dlc(bus, n):
    rnd = random.Random(16)
    for cid in IDS:
        for length in range(9):
            for _ in range(n):
                bus.send(cid, [rnd.randrange(256) for _ in range(length)])
                # paced: the point is what the decoder does, not a flood
                if bus.n % 20 == 0:
                    time.sleep(0.002)


def impostor(bus, secs):
    end = time.time() + secs
    while time.time() < end:
        bus.send(0x701, [0x05])
        bus.send(0x181, [0, 0, 0, 0, 0, 0, 0, 0])
        time.sleep(0.1)


def seq(bus):
    # seq 200 SET_MODE AIR_CUSHION, then 200 again and 199, both SET_MODE
    # AIR_CUSHION_HIGH (4): more pressure, what a replayed frame must not get
    for s, mode in ((200, 1), (200, 4), (199, 4)):
        bus.send(0x201, [s, 1, mode, 0, 0, 0, 0, 0])
        time.sleep(1.0)


def busoff(bus):
    CAN_ERR_FLAG, CAN_ERR_BUSOFF = 0x20000000, 0x40
    bus.send(CAN_ERR_BUSOFF, bytes(8), CAN_ERR_FLAG)


def main(argv):
    bus = Bus(argv[0], argv[1])
    what = argv[2]
    if what == "dlc":
        dlc(bus, int(argv[3]))
    elif what == "impostor":
        impostor(bus, float(argv[3]))
    elif what == "seq":
        seq(bus)
    elif what == "busoff":
        busoff(bus)
    else:
        print("inject.py: unknown WHAT %r" % what, file=sys.stderr)
        return 2
    print("inject.py: %s: %d frames sent" % (what, bus.n))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
