"""Segments a vibro-plant trace by supply pressure plateaus and prints, per
plateau, what the plant TRULY did: the supplies (gauge kPa), how long they
held, and over the last second of the plateau the mean lift and half
peak-to-peak of element 2 (the working body) in mm and its frequency from
upward zero crossings of the de-meaned lift.  One line per plateau:
  p1_kpa p2_kpa seconds mean2_mm amp2_mm f2_hz
Usage: regimes.py TRACE.csv [MIN_SECONDS]"""
import csv
import sys

rows = csv.DictReader(open(sys.argv[1]))
min_s = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
segs, cur = [], None
for r in rows:
    t = float(r["t_s"])
    p = (round((float(r["p1_pa"]) - 1e5) / 5e3) * 5, round((float(r["p2_pa"]) - 1e5) / 5e3) * 5)
    if cur is None or p != cur["p"]:
        cur = {"p": p, "t": [], "x": []}
        segs.append(cur)
    cur["t"].append(t)
    cur["x"].append(float(r["x2_m"]))
for s in segs:
    t, x = s["t"], s["x"]
    if t[-1] - t[0] < min_s:
        continue
    tail = [(ti, xi) for ti, xi in zip(t, x) if ti >= t[-1] - 1.0]
    xs = [xi for _, xi in tail]
    mean = sum(xs) / len(xs)
    amp = (max(xs) - min(xs)) / 2
    ups = [ti for (t0, a), (ti, b) in zip(tail, tail[1:]) if a - mean < 0 <= b - mean]
    f = (len(ups) - 1) / (ups[-1] - ups[0]) if amp > 2e-4 and len(ups) > 2 else 0.0
    print("%g %g %.2f %.3f %.3f %.2f" % (s["p"][0], s["p"][1], t[-1] - t[0], mean * 1e3, amp * 1e3, f))
