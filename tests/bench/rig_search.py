"""rig_search.py — look for rig GEOMETRIES (chamber lengths, preloads, masses,
face radii) on which the calibrated model shows the laws of Section 4.4,
with the model's shared constants (springs, dampers, exhaust, discharge)
left as calibrated.  This is how the law rigs of docs/modes.md were found.

  python3 tests/bench/rig_search.py random SEED N
      N random rigs, each run at one random supply pair for 3 s; prints the
      rigs whose working body is non-harmonic or pulsating there and still
      is over 6 s (one JSON line each).
  python3 tests/bench/rig_search.py local SEED N 'JSON'
      hill-climb from rig JSON (as printed above): moves 3 geometry keys at a
      time and keeps a move when the 11 x 11 regime map (P/Pa 1..5, 4 s runs)
      scores at least as well.  Score: cells of the wanted law with 2 or
      more like neighbours (robust), a high air cushion at P/Pa 8/8, and
      some harmonic and air-cushion area.  --law pulsating to aim at that.

Deterministic for a given SEED and vibro-plant build.  Needs B (build dir,
default build) with vibro-plant built; plain python3, no packages.
"""
import collections
import csv
import json
import os
import random
import subprocess
import sys
import tempfile

VP = os.path.join(os.environ.get("B", "build"), "vibro-plant")
LIMITS = {"lk1": (0.008, 0.06), "lk2": (0.01, 0.06), "lt1": (0, 0.03), "lt2": (0, 0.012),
          "m1": (0.3, 2.5), "m2": (0.5, 2.5), "rk1": (0.015, 0.035), "rk2": (0.015, 0.035)}


def sets(rig):
    a = []
    for k, v in rig.items():
        a += ["--set", "%s=%.6g" % (k, v)]
    # the volume-displacing face is at least the paper's 30 mm
    for j in "12":
        if "ra" + j not in rig:
            a += ["--set", "ra%s=%.6g" % (j, max(rig["rk" + j], 0.03))]
    return a


def run(rig, p1, p2, dur):
    p = subprocess.run([VP, "run", "--duration", str(dur), "--json", "--set", "p1=%g" % p1,
                        "--set", "p2=%g" % p2] + sets(rig), capture_output=True, text=True)
    return json.loads(p.stdout) if p.returncode == 0 else None


def random_rigs(seed, n):
    rnd = random.Random(seed)
    for _ in range(n):
        rig = {k: rnd.uniform(*lim) for k, lim in LIMITS.items()}
        p1, p2 = rnd.uniform(1.1, 4.0), rnd.uniform(1.1, 4.0)
        d = run(rig, p1, p2, 3)
        if not d or d["chamber2"]["law"] not in ("non_harmonic", "pulsating"):
            continue
        d6 = run(rig, p1, p2, 6)
        if d6 and d6["chamber2"]["law"] == d["chamber2"]["law"]:
            print(json.dumps({"law": d["chamber2"]["law"], "p1": p1, "p2": p2, "rig": rig}),
                  flush=True)


def score(rig, law, tmp):
    out = os.path.join(tmp, "m.csv")
    subprocess.run([VP, "map", "--p1", "1.0:5.0:11", "--p2", "1.0:5.0:11", "--duration", "4",
                    "--csv", out, "--png", os.path.join(tmp, "m.png")] + sets(rig),
                   capture_output=True, check=True)
    grid = {}
    for r in csv.DictReader(open(out)):
        grid[(round((float(r["p1"]) - 1) / 0.4), round((float(r["p2"]) - 1) / 0.4))] = r["law2"]
    robust = collections.Counter()
    for (i, j), l in grid.items():
        like = sum(grid.get((i + di, j + dj)) == l for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)))
        if like >= 2:
            robust[l] += 1
    hi = run(rig, 8, 8, 4)
    high_cushion = bool(hi) and hi["chamber2"]["law"] == "air_cushion"
    s = 2 * min(robust[law], 10) + (12 if high_cushion else 0)
    s += (2 if robust["harmonic"] > 5 else 0) + (2 if robust["air_cushion"] >= 1 else 0)
    return s, dict(robust), high_cushion


def local(seed, n, start, law):
    rnd = random.Random(seed)
    with tempfile.TemporaryDirectory() as tmp:
        best = dict(start)
        bs, rob, hc = score(best, law, tmp)
        print("start", bs, rob, hc, json.dumps(best), flush=True)
        for it in range(n):
            rig = dict(best)
            for k in rnd.sample(sorted(LIMITS), 3):
                lo, hi = LIMITS[k]
                rig[k] = min(hi, max(lo, rig[k] + rnd.gauss(0, 0.15 * (hi - lo))))
            s, rob, hc = score(rig, law, tmp)
            if s >= bs:
                best, bs = rig, s
                print(it, s, rob, hc, json.dumps(best), flush=True)


def main(argv):
    if len(argv) >= 3 and argv[0] == "random":
        random_rigs(int(argv[1]), int(argv[2]))
    elif len(argv) >= 4 and argv[0] == "local":
        law = argv[argv.index("--law") + 1] if "--law" in argv else "non_harmonic"
        local(int(argv[1]), int(argv[2]), json.loads(argv[3]), law)
    else:
        sys.stderr.write(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
