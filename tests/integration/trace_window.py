"""What the plant TRULY did between two wall-clock instants: reads a
vibro-plant bus trace (its t_unix column) and prints, for element 2 (the
working body) over [T0, T1], its frequency from upward zero crossings of the
de-meaned lift (linearly interpolated), its half peak-to-peak and the mean
supplies, one line:
  f2_hz amp2_mm p1_kpa p2_kpa seconds
Usage: trace_window.py TRACE.csv T0 T1   (T0, T1: Unix seconds)"""
import csv
import sys

path, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
t, x, p1, p2 = [], [], [], []
for r in csv.DictReader(open(path)):
    # The plant writes its trace in blocks while this reads it: the last
    # row may be cut short (a missing field reads as None).
    try:
        tu = float(r["t_unix"])
        row = (float(r["x2_m"]), float(r["p1_pa"]) - 1e5, float(r["p2_pa"]) - 1e5)
    except (TypeError, ValueError):
        continue
    if t0 <= tu <= t1:
        t.append(tu)
        x.append(row[0])
        p1.append(row[1])
        p2.append(row[2])
if len(t) < 100:
    sys.exit("trace_window: only %d samples between %.3f and %.3f" % (len(t), t0, t1))
mean = sum(x) / len(x)
ups = []
for i in range(1, len(t)):
    a, b = x[i - 1] - mean, x[i] - mean
    if a < 0 <= b:
        ups.append(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a))
f = (len(ups) - 1) / (ups[-1] - ups[0]) if len(ups) > 2 else 0.0
print("%.3f %.3f %.1f %.1f %.2f" % (f, (max(x) - min(x)) / 2 * 1e3, sum(p1) / len(p1) / 1e3,
                                    sum(p2) / len(p2) / 1e3, t[-1] - t[0]))
