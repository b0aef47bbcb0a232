"""RMSE of vibrod's replayed chamber pressure estimates against the plant's
truth: vibro-plant run --candump R.log --trace T.csv, then
vibrod --replay R.log --out E.csv, then
  /usr/bin/python3 tests/bench/replay_rmse.py T.csv E.csv [FROM_S]
Each estimate row (one per control tick) is compared with the trace row at
the same time (nearest integration step); rows before FROM_S (default 1.5 s,
past the observer's convergence and the regime's build-up) are skipped.
Prints the RMSE of P_k1 and P_k2 in kPa and as % of each gauge supply."""
import bisect
import csv
import math
import sys

trace = list(csv.DictReader(open(sys.argv[1])))
est = list(csv.DictReader(open(sys.argv[2])))
t0 = float(sys.argv[3]) if len(sys.argv) > 3 else 1.5
tt = [float(r["t_s"]) for r in trace]
for k in (1, 2):
    se, n, sup = 0.0, 0, 0.0
    for r in est:
        t = float(r["t_s"])
        i = bisect.bisect_left(tt, t)
        if t < t0 or i >= len(tt):
            continue
        if i > 0 and t - tt[i - 1] < tt[i] - t:
            i -= 1
        d = float(r["pk%d_pa" % k]) - float(trace[i]["pk%d_pa" % k])
        se += d * d
        sup += float(trace[i]["p%d_pa" % k]) - 1e5
        n += 1
    rmse = math.sqrt(se / n)
    gauge = sup / n
    pct = 100 * rmse / gauge if gauge > 0 else float("nan")
    print("P_k%d: RMSE %.2f kPa = %.1f %% of the %.0f kPa gauge supply (%d rows)" %
          (k, rmse / 1e3, pct, gauge / 1e3, n))
