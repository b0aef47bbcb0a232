"""Supply plateaus of a vibro-plant trace: where both supplies held still
(to 5 kPa) for at least MIN_SECONDS, one line per plateau in time order:
  p1_kpa p2_kpa t_start_s t_end_s       (gauge kPa, the trace's t_s)
Usage: plateaus.py TRACE.csv [MIN_SECONDS]"""
import csv
import sys

min_s = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
segs, cur = [], None
for r in csv.DictReader(open(sys.argv[1])):
    t = float(r["t_s"])
    p = (round((float(r["p1_pa"]) - 1e5) / 5e3) * 5, round((float(r["p2_pa"]) - 1e5) / 5e3) * 5)
    if cur is None or p != cur[0]:
        cur = [p, t, t]
        segs.append(cur)
    cur[2] = t
for p, t0, t1 in segs:
    if t1 - t0 >= min_s:
        print("%g %g %.3f %.3f" % (p[0], p[1], t0, t1))
