#!/bin/sh
# tests/fuzz/make-seeds.sh — (re)writes the named seeds of tests/fuzz/corpus/*
# from a short simulated run (vibro-plant run --candump) and the example
# configs; the core's seeds are operation lists (tests/fuzz/fuzz_core.c).
# The files named by a SHA-1 beside them are inputs libFuzzer found new
# coverage with, kept by 'fuzz_X -merge=1' (docs/reliability.md).
# Usage: B=build sh tests/fuzz/make-seeds.sh   (after make)
set -eu
B=${B:-build}
C=tests/fuzz/corpus
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
mkdir -p $C/decode $C/candump $C/config $C/core $C/replay
"$B/vibro-plant" run --duration 0.5 --candump "$T/r.log" --trace "$T/t.csv" >/dev/null
# replay: the first 0.1 s (nodes booting, the first ADC frames), the whole
# 0.5 s, and one with bad lines in it.
head -n 160 "$T/r.log" >$C/replay/plant-0.1s.log
cp "$T/r.log" $C/replay/plant-0.5s.log
{ echo "garbage"; head -n 40 "$T/r.log"; echo "(1735689600.2) vcan0 201#0101020000000000"; } >$C/replay/bad-lines.log
# candump: one line of each kind the parser knows.
i=0
for l in "$(sed -n 1p "$T/r.log")" "$(sed -n 4p "$T/r.log")" "$(grep -m1 ' 190#' "$T/r.log")" \
	"(1735689600.000000) vcan0 12345678#DEADBEEF" "vcan0 1A0##10011223344556677" \
	"1A0#R" "123#R5" "(0.000001) can0 7FF#" "# a comment" "" "201#0101020000000000" \
	"(1735270496.916858) can0 110#00112233_C"; do
	printf '%s\n' "$l" >$C/candump/seed$i
	i=$((i + 1))
done
cp config/vibrod.conf.example $C/config/example.conf
cp tests/demo.conf $C/config/demo.conf
printf '[can]\ninterface = vcan0\n[limits]\nreg1_max_pa = 300000\n' >$C/config/small.conf
# decode: every table frame at every classic length and as FD, zero payload
# (byte 0 = table index, byte 1 = length | 0x80 for FD), and every frame of
# the run by its raw ID (byte 0 = 0xC0, then the ID little-endian).
/usr/bin/python3 - "$T/r.log" $C/decode <<'PY'
import sys, os
log, out = sys.argv[1], sys.argv[2]
for f in range(22):
    for n in list(range(9)) + [0x80 | 64]:
        open(os.path.join(out, "f%02d-len%02x" % (f, n)), "wb").write(bytes([f, n]) + bytes(64))
seen = set()
for line in open(log):
    idd, data = line.split()[2].split("#")
    if idd in seen:
        continue
    seen.add(idd)
    i = int(idd, 16)
    b = bytes.fromhex(data)
    open(os.path.join(out, "id-" + idd), "wb").write(bytes([0xC0, len(b), i & 0xFF, i >> 8]) + b)
PY
# core: operation lists (see step() in fuzz_core.c).
/usr/bin/python3 - $C/core <<'PY'
import sys, os, random
out = sys.argv[1]
random.seed(1)
HB, TICK8, TICK1, ADC, MODE, STOP, LATE = 4, 84, 0, 8, 6, 11, 3
def alive(ms):
    s = b""
    for i in range(ms // 8):
        if i % 12 == 0:
            s += bytes([HB])
        s += bytes([ADC, 0] + [random.randrange(256) for _ in range(3)])
        s += bytes([TICK8])
    return s
def mode(seq, cmd, m, law=0, p=None):
    a = (cmd - 1) | (m << 2) | (law << 5)
    b = 0 if p is None else 3
    p1 = p2 = 0 if p is None else p // 10
    return bytes([MODE, seq, a, b, p1 & 255, p1 >> 8, p2 & 255, p2 >> 8])
seeds = {
    "start": alive(400),
    "autovibration": alive(300) + mode(1, 1, 2) + alive(3000),
    "air-cushion-override": alive(300) + mode(1, 1, 1, p=200000) + alive(1500),
    "over-limit": alive(300) + mode(1, 1, 1, p=500000) + alive(300),
    "fault-reset": alive(300) + mode(1, 1, 4) + alive(500) + bytes([TICK8] * 100) + alive(300) + mode(2, 2, 0) + alive(300),
    "stop": alive(300) + mode(1, 1, 3) + alive(800) + bytes([STOP, 0xFF]) + alive(2500),
    "late-tick": alive(300) + mode(1, 1, 2) + alive(800) + bytes([LATE, 200]) + alive(300),
}
for k, v in seeds.items():
    open(os.path.join(out, k), "wb").write(v)
PY
echo "seeds written under $C"
