"""Scrapes node_exporter's /metrics and checks vibrod's series with an
independent parser (python3-prometheus-client), against vibrod's own status
frames.  Usage: metrics_check.py URL IFACE STATUS.json
  - every vibrod_ family: a valid Prometheus name, HELP and TYPE present,
    counters end in _total, base units only (_pascals _hertz _meters
    _seconds _ratio), every sample labelled iface=IFACE;
  - node_exporter read the file without error (node_textfile_scrape_error 0);
  - mode, faults, supply set points and chamber pressure estimates agree
    with the STATUS_* frames (vibroctl status --json) taken beside them;
  - frames received by ADC_SAMPLES grow between two scrapes 2 s apart, the
    tick lateness histogram is cumulative and counts every tick."""
import json
import re
import sys
import time
import urllib.request

from prometheus_client.parser import text_string_to_metric_families

url, iface, status_path = sys.argv[1:4]
NAME = re.compile(r"^[a-zA-Z_:][a-zA-Z0-9_:]*$")
UNITS = ("_pascals", "_hertz", "_meters", "_seconds", "_ratio")
BAD_UNITS = ("_kpa", "_pa", "_mm", "_ms", "_khz", "_percent", "_bar")
errors = []


def scrape():
    text = urllib.request.urlopen(url, timeout=10).read().decode()
    fams = {}
    for f in text_string_to_metric_families(text):
        fams[f.name] = f
    return text, fams


def value(fams, name, **labels):
    # A counter's family drops _total, a histogram's keeps its base name:
    # look at every sample.
    for fam in fams.values():
        for s in fam.samples:
            if s.name == name and all(s.labels.get(k) == v for k, v in labels.items()):
                return s.value
    errors.append("no sample %s %s" % (name, labels))
    return float("nan")


text, fams = scrape()
ours = {n: f for n, f in fams.items() if n.startswith("vibrod_")}
if len(ours) < 20:
    errors.append("only %d vibrod_ families" % len(ours))
for n, f in ours.items():
    if not NAME.match(n):
        errors.append("bad name " + n)
    if not f.documentation:
        errors.append("no HELP for " + n)
    if f.type == "unknown":
        errors.append("no TYPE for " + n)
    if any(n.endswith(u) for u in BAD_UNITS):
        errors.append("not a base unit: " + n)
    for s in f.samples:
        if s.labels.get("iface") != iface:
            errors.append("%s without iface=%s" % (s.name, iface))
# The parser appends _total to counters itself: judge the names as served.
for line in text.splitlines():
    p = line.split()
    if len(p) == 4 and p[:2] == ["#", "TYPE"] and p[2].startswith("vibrod_"):
        if p[3] == "counter" and not p[2].endswith("_total"):
            errors.append("counter %s does not end in _total" % p[2])
        if p[3] != "counter" and p[2].endswith("_total"):
            errors.append("%s %s named like a counter" % (p[3], p[2]))
if value(fams, "node_textfile_scrape_error") != 0:
    errors.append("node_exporter could not read the textfile")
for u in UNITS:
    if not any(n.endswith(u) or n.endswith(u + "_total") for n in ours):
        if u != "_ratio":
            errors.append("no series in %s" % u)

st = json.loads(open(status_path).read().splitlines()[-1])
mode_info = [s for s in ours["vibrod_mode_info"].samples]
if not mode_info or mode_info[0].labels.get("mode") != st["mode"]:
    errors.append("mode: metrics %s, status %s" % (mode_info and mode_info[0].labels, st["mode"]))
if value(fams, "vibrod_faults", iface=iface) != st["fault_bits"]:
    errors.append("faults differ")
for k in (1, 2):
    m = value(fams, "vibrod_supply_setpoint_pascals", iface=iface, regulator=str(k))
    if abs(m - st["p%d_set_pa" % k]) > 100:
        errors.append("p%d set: metrics %.0f, status %.0f" % (k, m, st["p%d_set_pa" % k]))
    m = value(fams, "vibrod_chamber_pressure_pascals", iface=iface, chamber=str(k))
    if abs(m - st["pk%d_pa" % k]) > 5000:
        errors.append("pk%d: metrics %.0f, status %.0f" % (k, m, st["pk%d_pa" % k]))
    print("P%d set %.0f Pa (status %.0f), P_k%d %.0f Pa (status %.0f)" %
          (k, value(fams, "vibrod_supply_setpoint_pascals", iface=iface, regulator=str(k)),
           st["p%d_set_pa" % k], k, m, st["pk%d_pa" % k]))

adc0 = value(fams, "vibrod_frames_received_total", iface=iface, frame="ADC_SAMPLES")
t0 = value(fams, "vibrod_last_update_seconds", iface=iface)
time.sleep(2.5)
text, fams = scrape()
adc1 = value(fams, "vibrod_frames_received_total", iface=iface, frame="ADC_SAMPLES")
t1 = value(fams, "vibrod_last_update_seconds", iface=iface)
if not adc1 > adc0 > 0:
    errors.append("ADC frames received do not grow: %s -> %s" % (adc0, adc1))
if not t1 > t0:
    errors.append("the textfile is not updated")
h = ours["vibrod_tick_lateness_seconds"]
b = [s.value for s in fams["vibrod_tick_lateness_seconds"].samples if s.name.endswith("_bucket")]
cnt = value(fams, "vibrod_tick_lateness_seconds_count", iface=iface)
if h.type != "histogram" or b != sorted(b) or b[-1] != cnt or cnt <= 0:
    errors.append("tick lateness histogram is not cumulative or does not count every tick")
print("%d vibrod_ families; ADC frames %d -> %d; %d ticks" % (len(ours), adc0, adc1, cnt))
for e in errors:
    print("metrics_check:", e)
sys.exit(1 if errors else 0)
