"""Compares what vibrod's recorder wrote with what an independent candump
saw on the same bus in the same run.

  record_check.py frames REC.log DUMP.log VIBROD_DROPS
      Over the recording's span (from its first to its newest received
      frame, 0.2 s trimmed at each end, where one of the two had not
      started or had already stopped), every frame candump
      saw is in the recording and nothing else: received frames with the
      very same kernel timestamp, vibrod's own (stamped after send()
      returns, so a little later than the kernel's loopback stamp; a
      starved VM can be tens of ms late) matched to the nearest earlier
      copy of the same content.  The only differences allowed are frames
      the kernel dropped before either read them: at most VIBROD_DROPS
      (what vibrod counted, SO_RXQ_OVFL) received frames missing from the
      recording, none of vibrod's own, at most candump's own DROPCOUNT
      (candump -d) missing from its log.  Prints the counts; exits 1 on
      any other difference.
  record_check.py last REC.log REC.csv T_KILL
      Prints how far before T_KILL (Unix s) the last frame and the last
      tick row are; exits 1 when either is more than 1 s.
"""
import bisect
import csv
import sys

# How much later than the kernel vibrod may stamp its own frame: a
# starved VM can stall it between send() and clock_gettime().
MAX_DELAY = 0.5


def frames(path):
    out = []
    for line in open(path, errors="replace"):
        p = line.split()
        if len(p) != 3 or not p[0].startswith("("):
            continue
        try:
            out.append((float(p[0][1:-1]), p[2].upper()))
        except ValueError:
            pass
    return out


def dump_drops(path):
    n = 0
    for line in open(path, errors="replace"):
        if line.startswith("DROPCOUNT"):
            n = int(line.split("total drops")[1].strip(" )\n"))
    return n


def cmd_frames(rec_path, dump_path, vibrod_drops):
    rec, dump = frames(rec_path), frames(dump_path)
    vibrod_drops, candump_drops = int(vibrod_drops), dump_drops(dump_path)
    if not rec:
        print("record_check: no frames in", rec_path)
        return 1
    # The window: where vibrod had read the bus.  A loop far behind its
    # queue (a starved VM) stops with seconds of frames unread, which it
    # never received: the window ends at the newest frame it did receive
    # (one candump saw with the same stamp), not at its last own frame.
    stamps = set((round(t * 1e6), c) for t, c in dump)
    rx = [t for t, c in rec if (round(t * 1e6), c) in stamps]
    if not rx:
        print("record_check: no received frame of", rec_path, "is in", dump_path)
        return 1
    t0 = max(rec[0][0], rx[0]) + 0.2
    t1 = min(rec[-1][0], max(rx)) - 0.2
    rec = [f for f in rec if t0 <= f[0] <= t1]
    # candump's copies a little wider than the recording's: vibrod stamps
    # its own frames after the kernel does, so near the window's edges one
    # copy may fall inside and the other outside.  Differences count only
    # EDGE inside the window.
    dump = [f for f in dump if t0 - MAX_DELAY <= f[0] <= t1 + 0.06]
    # Exact stamps first: the frames vibrod received.
    by_stamp = {}
    for t, c in dump:
        by_stamp.setdefault((round(t * 1e6), c), []).append(t)
    exact, rest = 0, []
    for t, c in rec:
        key = (round(t * 1e6), c)
        if by_stamp.get(key):
            by_stamp[key].pop()
            exact += 1
        else:
            rest.append((t, c))
    left = sorted((ts[0], k[1]) for k, ts in by_stamp.items() for _ in ts)
    # Then vibrod's own frames, each to the copy candump saw of it: the
    # nearest one of the same content stamped before it.  vibrod stamps a
    # frame after its send() returned and sends the next one after that,
    # so the kernel stamps k <= recorded k <= kernel k+1 whatever the
    # delay: the nearest earlier copy is its own.  (Matching each to the
    # earliest copy within a window instead chains by one period from a
    # copy at the window's start and leaves one unmatched well inside it:
    # the "missing" set points of issue 17.)
    sent, unmatched, delay = 0, [], 0.0
    by_content = {}
    for j, (t, c) in enumerate(left):
        by_content.setdefault(c, ([], []))
        by_content[c][0].append(t)
        by_content[c][1].append(j)
    used = [False] * len(left)
    for t, c in rest:
        ts, js = by_content.get(c, ([], []))
        k = bisect.bisect_right(ts, t + 0.5e-6) - 1
        if k < 0 or used[js[k]] or t - ts[k] > MAX_DELAY:
            unmatched.append((t, c))
        else:
            used[js[k]] = True
            sent += 1
            delay = max(delay, t - ts[k])
    edge = 0.06
    unmatched = [f for f in unmatched if t0 + edge <= f[0] <= t1 - edge]
    missing = [left[j] for j in range(len(left))
               if not used[j] and t0 + edge <= left[j][0] <= t1 - edge]
    # vibrod's own frames never pass its receive queue: none may be missing.
    ours = set(c for _, c in rest)
    missing_ours = [f for f in missing if f[1] in ours]
    print("record_check: %.1f s compared; recorded %d frames = %d received (same "
          "kernel stamp) + %d sent; candump saw %d; %d recorded not seen (candump's "
          "kernel drops %d), %d seen not recorded (%d of them vibrod's own; vibrod's "
          "kernel drops %d); vibrod stamped its own at most %.1f ms after the kernel" %
          (t1 - t0, len(rec), exact, sent, exact + sent + len(missing), len(unmatched),
           candump_drops, len(missing), len(missing_ours), vibrod_drops, delay * 1e3))
    for f in (unmatched[:5] + missing[:5]):
        print("  differs: %.6f %s (%.3f s into the window, %.3f s before its end)" %
              (f[0], f[1], f[0] - t0, t1 - f[0]))
    ok = (len(unmatched) <= candump_drops and len(missing) <= vibrod_drops
          and not missing_ours)
    return 0 if ok and exact > 0 and sent > 0 else 1


def cmd_last(rec_path, csv_path, t_kill):
    t_kill = float(t_kill)
    fr = frames(rec_path)
    rows = []
    for r in csv.DictReader(open(csv_path, errors="replace")):
        try:
            rows.append(float(r["t_unix"]))
        except (TypeError, ValueError, KeyError):
            pass
    if not fr or not rows:
        print("record_check: nothing recorded")
        return 1
    lf, lt = t_kill - fr[-1][0], t_kill - rows[-1]
    print("record_check: SIGKILL at %.3f; last frame %.3f s before, last tick row "
          "%.3f s before" % (t_kill, lf, lt))
    return 0 if lf <= 1.0 and lt <= 1.0 else 1


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "frames":
        sys.exit(cmd_frames(sys.argv[2], sys.argv[3], sys.argv[4]))
    if len(sys.argv) == 5 and sys.argv[1] == "last":
        sys.exit(cmd_last(sys.argv[2], sys.argv[3], sys.argv[4]))
    sys.exit(__doc__)
