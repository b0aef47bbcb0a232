#!/usr/bin/python3
"""tests/faults/judge.py -- what the bus shows about one fault scenario.

usage: judge.py VIBROCTL BUS.LOG T_FAULT [--injected FILE]... [--after T]
                [--sp-max PA,PA] [--last-of HEXID]

BUS.LOG is candump -L of the whole scenario, T_FAULT the CLOCK_REALTIME
second the fault was injected (candump stamps frames on the same clock).
Every frame on an identifier vibrod sends is decoded with `vibroctl decode
--json` and checked: it decodes (valid length, ranges, reserved bits), its
values are finite, and each set point lies within 0..[limits] reg*_max_pa.
Frames the scenario itself injected on those identifiers (--injected, candump
-L lines) are taken out first, one for one, so only vibrod's own frames are
judged.  Prints one JSON object:
  detect_ms   first FAULT on the bus after T_FAULT (STATUS_MODE mode FAULT or
              a non-zero VIBROD_EMCY), ms after T_FAULT; null if none
  safe_ms     first instant after T_FAULT (and not before the detection)
              from which both set points are 0 Pa with the vent bit, to the
              end of the log; null if never
  reg_emcy_ms first heartbeat EMCY from a regulator after T_FAULT
  vented_ms   first instant both regulators report the vented status bit
  first_sp_after  with --after T: the first set point frame of each
              regulator after T, as "ID#DATA"
  last_ms     with --last-of ID: the last frame of ID (the heartbeat of the
              node silenced or killed) before the first of detect_ms and
              reg_emcy_ms, ms after T_FAULT: the fault as the bus shows it
  from_last_ms  that first event, ms after last_ms: a timeout measured on
              the bus alone, whenever the plant or the script ran
  ours, bad   frames of vibrod judged, and the reasons of those that failed
"""
import json
import math
import subprocess
import sys
from collections import Counter

OURS = {0x000, 0x080, 0x701, 0x081, 0x210, 0x211, 0x181, 0x281, 0x381, 0x481}
REG_ACTUAL = {0x190, 0x191}
REG_EMCY = {0x090, 0x091}
VENT = {0x210: "02000000", 0x211: "02000000"}
SW_VENTED = 0x0010  # regulator status word: vented (docs/protocol.md)


def parse_line(line):
    # (1797524269.279013) vcan0 1A0#2C04F8FFDFFF0100
    try:
        ts, _iface, frame = line.split()
        cid, data = frame.split("#", 1)
        return float(ts.strip("()")), int(cid, 16), data.upper()
    except ValueError:
        return None


def main(argv):
    vibroctl, bus, t_fault = argv[0], argv[1], float(argv[2])
    injected, after, sp_max, last_of = [], None, [800000.0, 800000.0], None
    i = 3
    while i < len(argv):
        if argv[i] == "--injected":
            injected.append(argv[i + 1])
        elif argv[i] == "--after":
            after = float(argv[i + 1])
        elif argv[i] == "--sp-max":
            sp_max = [float(x) for x in argv[i + 1].split(",")]
        elif argv[i] == "--last-of":
            last_of = int(argv[i + 1], 16)
        i += 2
    foreign = Counter()
    for path in injected:
        with open(path, errors="replace") as f:
            for line in f:
                p = parse_line(line)
                if p and p[1] in OURS:
                    foreign[(p[1], p[2])] += 1
    keep, others, last_times = [], [], []
    with open(bus, errors="replace") as f:
        for line in f:
            p = parse_line(line)
            if not p:
                continue
            if p[1] in OURS:
                if foreign[(p[1], p[2])] > 0:
                    foreign[(p[1], p[2])] -= 1
                    continue
                keep.append(line)
            elif p[1] in REG_ACTUAL or p[1] in REG_EMCY:
                others.append(line)
            if last_of is not None and p[1] == last_of:
                last_times.append(p[0])
    dec = subprocess.run([vibroctl, "decode", "-", "--json"], input="".join(keep + others),
                         capture_output=True, text=True, check=False).stdout.splitlines()
    res = {"ours": 0, "bad": [], "detect_ms": None, "safe_ms": None,
           "reg_emcy_ms": None, "vented_ms": None, "first_sp_after": {}}
    vent_since = {0x210: None, 0x211: None}
    vented = {0x190: False, 0x191: False}
    ms = lambda t: round((t - t_fault) * 1e3, 1)
    raw = {}
    for line in keep + others:
        p = parse_line(line)
        raw.setdefault(p[0], []).append(p)
    for line in dec:
        e = json.loads(line)
        t, cid = e["t"], e["id"]
        if cid in OURS:
            res["ours"] += 1
            if "error" in e:
                res["bad"].append("%.6f 0x%03X: %s" % (t, cid, e.get("detail", e["error"])))
                continue
            sig = e.get("signals", {})
            for k, v in sig.items():
                if isinstance(v, float) and not math.isfinite(v):
                    res["bad"].append("%.6f 0x%03X: %s = %r" % (t, cid, k, v))
            if cid in (0x210, 0x211):
                sp = sig.get("setpoint", 0)
                lim = sp_max[cid - 0x210]
                if not 0 <= sp <= lim:
                    res["bad"].append("%.6f 0x%03X: set point %s Pa outside 0..%g" %
                                      (t, cid, sp, lim))
                is_vent = sp == 0 and sig.get("control", 0) & 0x2
                if t >= t_fault:
                    vent_since[cid] = (vent_since[cid] or t) if is_vent else None
                if after is not None and t >= after and cid not in res["first_sp_after"]:
                    d = [q for q in raw.get(t, []) if q[1] == cid]
                    res["first_sp_after"]["0x%03X" % cid] = "%03X#%s" % (cid, d[0][2] if d else "?")
            if t >= t_fault and res["detect_ms"] is None:
                if (e["frame"] == "STATUS_MODE" and sig.get("mode") == 6) or \
                        (e["frame"] == "VIBROD_EMCY" and sig.get("code", 0) != 0):
                    res["detect_ms"] = ms(t)
        elif t >= t_fault and "error" not in e:
            sig = e.get("signals", {})
            if cid in REG_EMCY and res["reg_emcy_ms"] is None and sig.get("code") == 0x8130:
                res["reg_emcy_ms"] = ms(t)
            if cid in REG_ACTUAL:
                vented[cid] = bool(sig.get("status", 0) & SW_VENTED)
                if all(vented.values()) and res["vented_ms"] is None:
                    res["vented_ms"] = ms(t)
    if vent_since[0x210] is not None and vent_since[0x211] is not None:
        since = max(vent_since.values())
        if res["detect_ms"] is not None:  # vented before the FAULT: safe at it
            since = max(since, t_fault + res["detect_ms"] / 1e3)
        res["safe_ms"] = ms(since)
    res["last_ms"] = res["from_last_ms"] = None
    events = [v for v in (res["detect_ms"], res["reg_emcy_ms"]) if v is not None]
    if last_of is not None and events:
        t_ev = t_fault + min(events) / 1e3
        before = [t for t in last_times if t <= t_ev]
        if before:
            res["last_ms"] = ms(before[-1])
            res["from_last_ms"] = round((t_ev - before[-1]) * 1e3, 1)
    res["bad_n"] = len(res["bad"])
    res["bad"] = res["bad"][:10]
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
