"""Cross-check protocol/vibro.dbc with an independent DBC client.

Usage: /usr/bin/python3 canmatrix_check.py DBC SAMPLES.log OURS.jsonl

SAMPLES.log holds candump lines produced by our encoder (vibroctl samples);
OURS.jsonl is our decoder's output for them (vibroctl decode --json).  Every
frame is decoded again with python3-canmatrix from the DBC alone and every
signal value (and value name) must agree.  Prints one line per mismatch.
"""
import json
import logging
import sys

logging.disable(logging.WARNING)  # canmatrix warns about optional formats
import canmatrix  # noqa: E402
import canmatrix.formats  # noqa: E402


def parse_candump(line):
    tok = line.split()[-1]
    ident, _, rest = tok.partition("#")
    if rest.startswith("#"):
        rest = rest[2:]  # CAN FD: flags nibble
    return int(ident, 16), bytes.fromhex(rest)


def close(a, b):
    return abs(a - b) <= 1e-9 * max(1.0, abs(a), abs(b))


def main(dbc, samples, ours):
    db = canmatrix.formats.loadp_flat(dbc)
    lines = [l for l in open(samples) if l.strip()]
    decoded = [json.loads(l) for l in open(ours) if l.strip()]
    if len(lines) != len(decoded):
        print(f"{samples}: {len(lines)} frames but {ours}: {len(decoded)} decoded lines")
        return 1
    bad = checked = 0
    for n, (line, mine) in enumerate(zip(lines, decoded), 1):
        can_id, data = parse_candump(line)
        frame = db.frame_by_id(canmatrix.ArbitrationId(can_id))
        where = f"{samples}:{n} ({line.strip()})"
        if frame is None:
            print(f"{where}: ID 0x{can_id:03X} not in {dbc}")
            bad += 1
            continue
        if "error" in mine:
            print(f"{where}: our decoder rejected a sample frame: {mine['detail']}")
            bad += 1
            continue
        if frame.name != mine["frame"] or frame.size != len(data):
            print(f"{where}: DBC says {frame.name}/{frame.size} bytes, we say {mine['frame']}/{len(data)}")
            bad += 1
            continue
        theirs = frame.decode(data)
        if set(theirs) != set(mine["signals"]):
            print(f"{where}: signal sets differ: DBC {sorted(theirs)} vs ours {sorted(mine['signals'])}")
            bad += 1
            continue
        for name, sig in theirs.items():
            checked += 1
            if not close(float(sig.phys_value), float(mine["signals"][name])):
                print(f"{where}: {frame.name}.{name}: canmatrix {sig.phys_value} vs ours {mine['signals'][name]}")
                bad += 1
            named = mine.get("names", {}).get(name)
            if named and sig.named_value != sig.phys_value and str(sig.named_value) != named:
                print(f"{where}: {frame.name}.{name}: canmatrix name {sig.named_value} vs ours {named}")
                bad += 1
    if checked < 500:
        print(f"only {checked} signal values compared: the sample set is too small to mean much")
        return 1
    if bad:
        print(f"{bad} mismatch(es) in {checked} signal values")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
