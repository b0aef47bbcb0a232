"""make demo's plots, with gnuplot (pngcairo): from OUT/trace.csv (the
plant's true state) and OUT/frames.log (what vibrod put on the bus, decoded
with vibroctl), write displacement.png, pressures.png, spectrum.png and
modes.png into OUT.  Usage: demo_plots.py OUT BUILD_DIR"""
import csv
import json
import math
import subprocess
import sys

out, build = sys.argv[1], sys.argv[2]

# The truth, decimated to 500 Hz for plotting.
t, x1, x2, pk1, pk2 = [], [], [], [], []
for i, r in enumerate(csv.DictReader(open(out + "/trace.csv"))):
    if i % 2:
        continue
    t.append(float(r["t_s"]))
    x1.append(float(r["x1_m"]) * 1e3)
    x2.append(float(r["x2_m"]) * 1e3)
    pk1.append((float(r["pk1_pa"]) - 1e5) / 1e3)
    pk2.append((float(r["pk2_pa"]) - 1e5) / 1e3)
t_unix0 = float(next(csv.DictReader(open(out + "/trace.csv")))["t_unix"])

# vibrod's estimates and modes, from its own status frames on the bus.
dec = subprocess.run([build + "/vibroctl", "decode", "--json", out + "/frames.log"],
                     capture_output=True, text=True).stdout.splitlines()
est, modes = [], []
names = ["IDLE", "AIR_CUSHION", "AUTOVIBRATION", "PULSATING", "AIR_CUSHION_HIGH",
         "RAMPING", "FAULT", "STOPPING"]
for line in dec:
    try:
        j = json.loads(line)
    except ValueError:
        continue
    ts = j["t"] - t_unix0
    if j.get("frame") == "STATUS_PRESSURE":
        est.append((ts, j["signals"]["pk1"] / 1e3, j["signals"]["pk2"] / 1e3))
    elif j.get("frame") == "STATUS_MODE":
        modes.append((ts, j["signals"]["mode"], j["signals"]["law"]))

def write(name, rows):
    with open(out + "/" + name, "w") as f:
        for r in rows:
            f.write(" ".join("%.6g" % v for v in r) + "\n")

# The estimates at every control tick: the recorded frames through the
# same control core again (vibrod --replay), which is what vibrod computed
# live; its status frames above carry them only at 10 Hz.
subprocess.run([build + "/vibrod", "--replay", out + "/frames.log", "--out",
                out + "/estimates.csv", "-c", "tests/demo.conf"], check=True,
               stderr=subprocess.DEVNULL)
first = open(out + "/frames.log").readline()
t_first = float(first[1:first.index(")")]) - t_unix0
rep = []
for r in csv.DictReader(open(out + "/estimates.csv")):
    rep.append((float(r["t_s"]) + t_first, (float(r["pk1_pa"]) - 1e5) / 1e3,
                (float(r["pk2_pa"]) - 1e5) / 1e3))

write("plot-truth.dat", zip(t, x1, x2, pk1, pk2))
write("plot-est.dat", rep)
write("plot-modes.dat", [(a, b) for (a, b, _) in modes])


def spectrum(mode, law):
    """Amplitude spectrum of x2 while vibrod reported this mode (2 =
    AUTOVIBRATION, 3 = PULSATING) and law (1 = harmonic, 2 = non-harmonic,
    0 = none), from 1 s after it was reached (a plain DFT: a few thousand
    points, no numpy needed)."""
    av = [a for (a, b, l) in modes if b == mode and l == law]
    if not av:
        return [], None
    t0, t1 = av[0] + 1.0, av[-1]
    seg = [v for (ti, v) in zip(t, x2) if t0 <= ti <= t1]
    if len(seg) < 64:
        return [], None
    mean = sum(seg) / len(seg)
    seg = [v - mean for v in seg]
    n, fs, spec = len(seg), 500.0, []
    for k in range(1, int(120 * n / fs)):
        re = sum(v * math.cos(2 * math.pi * k * i / n) for i, v in enumerate(seg))
        im = sum(v * math.sin(2 * math.pi * k * i / n) for i, v in enumerate(seg))
        spec.append((k * fs / n, 2 * math.hypot(re, im) / n))
    return spec, t1


spec_h, end_h = spectrum(2, 1)
spec_n, end_n = spectrum(2, 2)
spec_p, end_p = spectrum(3, 0)
write("plot-spectrum-h.dat", spec_h or [(1, 0)])
write("plot-spectrum-n.dat", spec_n or [(1, 0)])
write("plot-spectrum-p.dat", spec_p or [(1, 0)])

zoom = (end_h or 2.0) - 2.0
ytics = ", ".join('"%s" %d' % (n, i) for i, n in enumerate(names))
gp = """
set terminal pngcairo size 1100,550 font ",10" noenhanced
set grid
set xlabel "t [s]"
set output "{o}/displacement.png"
set title "Actuating elements, true motion (vibro-plant)"
set ylabel "lift [mm]"
plot "{o}/plot-truth.dat" u 1:2 w l lw 1 t "x1", "" u 1:3 w l lw 1 t "x2 (working body)"
set output "{o}/pressures.png"
set terminal pngcairo size 1100,850 font ",10" noenhanced
set multiplot layout 2,1
set title "Chamber pressures: vibrod's estimate (every tick) vs the plant's truth"
set ylabel "gauge pressure [kPa]"
plot "{o}/plot-truth.dat" u 1:4 w l lc rgb "#9ecae1" t "Pk1 true", \\
     "{o}/plot-est.dat" u 1:2 w l lc rgb "#08519c" t "Pk1 estimated", \\
     "{o}/plot-truth.dat" u 1:5 w l lc rgb "#fdae6b" t "Pk2 true", \\
     "{o}/plot-est.dat" u 1:3 w l lc rgb "#a63603" t "Pk2 estimated"
set title "... zoomed on 0.4 s of autovibration"
set xrange [{z0}:{z1}]
replot
unset multiplot
set xrange [*:*]
set terminal pngcairo size 1100,550 font ",10" noenhanced
set output "{o}/spectrum.png"
set title "Spectrum of x2 (working body) in each law of motion"
set xlabel "f [Hz]"
set ylabel "amplitude [mm]"
set logscale y
plot "{o}/plot-spectrum-h.dat" u 1:($2>1e-6?$2:1e-6) w l lw 1.5 t "harmonic", \
     "{o}/plot-spectrum-n.dat" u 1:($2>1e-6?$2:1e-6) w l lw 1.5 t "non-harmonic", \\
     "{o}/plot-spectrum-p.dat" u 1:($2>1e-6?$2:1e-6) w l lw 1.5 t "pulsating"
unset logscale y
set output "{o}/modes.png"
set title "Mode reported by vibrod (STATUS_MODE)"
set xlabel "t [s]"
set ylabel ""
set ytics ({ytics})
set yrange [-0.5:7.5]
plot "{o}/plot-modes.dat" u 1:2 w steps lw 2 t "mode"
""".format(o=out, ytics=ytics, z0=zoom, z1=zoom + 0.4)
subprocess.run(["gnuplot"], input=gp, text=True, check=True)
