#!/usr/bin/python3
"""tests/sanitize/mutate.py - the mutation check of `make mutate`.

Each comparison, logical operator, numeric constant and fmin/fmax of the
functions listed in TARGETS (the mode machine's transition guards and
monitors, the limit clamps, the safe-stop path) is changed once, in a
scratch copy of the tree; the unit tests of the core are rebuilt and run
against that one mutant.  A mutant that makes some test fail is killed;
one that passes every test survived and is listed: kill it with a test, or,
when it cannot change behaviour, explain it in EXPLAINED below (printed
beside it; docs/reliability.md lists them).

Mutations: < <-> <=, > <-> >= (the boundary), == <-> !=, && <-> ||,
fmin <-> fmax, an integer n -> n + 1, a float 0.0 -> 1.0 and x -> 2x.

Usage: tests/sanitize/mutate.py [--list] [--only ID,...]
Exit status 1 when a mutant survived that is not explained.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

TARGETS = {
    "daemon/core/mode.c": [
        "g_bad_cmd", "g_law_unreachable", "g_over_limit", "g_first_attempt", "g_reset_ok",
        "toward", "track_monitor", "mode_tick", "watch_held", "mode_on_measures",
        "band_of", "mode_offset_band", "mode_set_offset", "mode_control_word",
    ],
    "daemon/core/core.c": [
        "clamp0", "vented", "progress_stop", "core_request_stop", "enter_fault",
    ],
}
TESTS = ["test_mode", "test_mode_edges", "test_core", "test_core_edges", "test_core_model", "test_hold", "test_hold_model",
         "test_estimate", "test_config"]

# Survivors that no test can kill because they do not change behaviour
# (equivalent mutants), with the reason.  Keyed by function, line text and
# the change, so that edits elsewhere do not shift them.
EXPLAINED = {
    ("g_law_unreachable", "law > 2", "3"):
        "law is at most 2 here: g_bad_cmd, the row before, refuses laws above NON_HARMONIC",
    ("toward", "x < goal", "<="):
        "at x == goal both branches return goal",
    ("mode_tick", "t > m->t_ramp ? t - m->t_ramp", ">="):
        "at t == m->t_ramp both give dt = 0",
    ("mode_tick", "t > m->t_ramp ? t : m->t_ramp", ">="):
        "at t == m->t_ramp both keep m->t_ramp",
    ("mode_tick", "t > m->t ? t : m->t", ">="):
        "at t == m->t both keep m->t",
    ("mode_on_measures", "t > m->t", ">="):
        "at t == m->t the assignment changes nothing",
    ("watch_held", "MODE_S_AIR_CUSHION_HIGH ||", "&&"):
        "outside the held states LOST has no row (ignored) and a_settle clears the watch "
        "before a mode is held",
    ("watch_held", "MODE_S_IDLE ||", "&&"):
        "IDLE has no LOST row: the event is ignored there",
    ("band_of", "fmax(0.0", "1.0"):
        "differs only for a goal below 1.3 Pa, and hi = goal * (1 + band) caps it at 0 for "
        "goal 0; below the 100 Pa resolution of the set point frame",
    ("mode_offset_band", "*lo > 0", ">="):
        "lo = max(0, g(1-b)) - g <= 0 always: at lo == 0 the assignment changes nothing",
    ("mode_offset_band", "*lo > 0", "1"):
        "lo <= 0 always (defensive line, never taken)",
    ("mode_offset_band", "*lo = 0", "1"):
        "never executed: lo <= 0 always",
    ("mode_offset_band", "*hi < 0", "<="):
        "hi = min(max, g(1+b)) - g >= 0 (g <= max by g_over_limit): at hi == 0 nothing changes",
    ("mode_offset_band", "*hi < 0", "1"):
        "hi >= 0 always (defensive line, never taken)",
    ("mode_offset_band", "*hi = 0", "1"):
        "never executed: hi >= 0 always",
    ("mode_control_word", "MODE_S_FAULT && m->st", "||"):
        "not live = FAULT or STOPPING, where both set points are 0: VENT either way "
        "(fuzz_core checks 0/vent there)",
    ("clamp0", "x < 0 ?", "<="):
        "at x == 0 both return 0",
    ("clamp0", "? 0 :", "1"):
        "the measures are never negative (frequency from periods, amplitude from "
        "peak-to-peak), so the branch returning 0 is never taken",
    ("clamp0", "x > hi", ">="):
        "at x == hi both return hi",
}

OPS = {"<": "<=", "<=": "<", ">": ">=", ">=": ">", "==": "!=", "!=": "==",
       "&&": "||", "||": "&&"}


def code_mask(src):
    """True for characters that are code (not in a comment or a string)."""
    mask = [True] * len(src)
    i, n = 0, len(src)
    while i < n:
        if src.startswith("/*", i):
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
        elif src.startswith("//", i):
            j = src.find("\n", i)
            j = n if j < 0 else j
        elif src[i] in "\"'":
            q, j = src[i], i + 1
            while j < n and src[j] != q:
                j += 2 if src[j] == "\\" else 1
            j += 1
        else:
            i += 1
            continue
        for k in range(i, min(j, n)):
            mask[k] = False
        i = j
    return mask


def function_spans(src, names):
    """(name, start, end) of each named function's body."""
    spans = []
    for name in names:
        m = re.search(r"^[a-z][^;\n]*\b%s\([^;]*?\)\s*\{" % re.escape(name), src, re.M)
        if not m:
            sys.exit("mutate: function %s not found" % name)
        end = src.find("\n}", m.end())
        spans.append((name, m.end(), end))
    return spans


TOKEN = re.compile(r"(?P<op><=|>=|==|!=|&&|\|\||->|<<|>>|<|>)|(?P<fn>\bfmin\b|\bfmax\b)|"
                   r"(?P<num>\b\d+\.\d*(?:e[-+]?\d+)?|\b\d+e[-+]?\d+|\b\d+\b)")


def skip_spans(src, mask):
    """Text no behaviour depends on beyond wording, or that only indexes:
    the arguments of log/reason calls (why, logf_), for-loop headers over
    the two regulators, array subscripts and "= { 0 }" initialisers."""
    spans = []
    for m in re.finditer(r"\b(why|logf_|snprintf)\(", src):
        if not mask[m.start()]:
            continue
        depth, i = 0, m.end() - 1
        while i < len(src):
            if mask[i] and src[i] == "(":
                depth += 1
            elif mask[i] and src[i] == ")":
                depth -= 1
                if depth == 0:
                    break
            i += 1
        spans.append((m.start(), i))
    for m in re.finditer(r"\bfor \([^;]*;[^;]*;[^)]*\)", src):
        spans.append((m.start(), m.end()))
    for m in re.finditer(r"=\s*\{[^}]*\}", src):
        spans.append((m.start(), m.end()))
    for m in re.finditer(r"\[[^\]\[]*\]", src):
        spans.append((m.start(), m.end()))
    return spans


def mutants():
    out = []
    for path, names in TARGETS.items():
        src = open(path).read()
        mask = code_mask(src)
        for a0, b0 in skip_spans(src, mask):
            for k in range(a0, b0):
                mask[k] = False
        for name, a, b in function_spans(src, names):
            for m in TOKEN.finditer(src, a, b):
                if not mask[m.start()]:
                    continue
                tok = m.group(0)
                if m.group("op"):
                    if tok not in OPS:
                        continue
                    new = OPS[tok]
                elif m.group("fn"):
                    new = "fmax" if tok == "fmin" else "fmin"
                else:
                    if src[m.start() - 1: m.start()] in "xX_" or src[m.end(): m.end() + 1] in "xX_":
                        continue
                    if re.fullmatch(r"\d+", tok):
                        new = str(int(tok) + 1)
                    else:
                        v = float(tok)
                        new = "1.0" if v == 0 else repr(2 * v)
                line = src.count("\n", 0, m.start()) + 1
                bol = src.rfind("\n", 0, m.start()) + 1
                eol = src.find("\n", m.end())
                out.append({"path": path, "func": name, "line": line, "start": m.start(),
                            "end": m.end(), "old": tok, "new": new,
                            "text": src[bol:eol], "col": m.start() - bol})
    for i, mu in enumerate(out):
        mu["id"] = "M%03d" % (i + 1)
        mu["why"] = explained(mu)
    return out


def explained(mu):
    """The reason an equivalent mutant survives, or "": the EXPLAINED entry
    of its function whose text contains the mutated token and whose change
    is this one."""
    for (func, text, new), why in EXPLAINED.items():
        if func != mu["func"] or new != mu["new"]:
            continue
        k = mu["text"].find(text)
        while k >= 0:
            if k <= mu["col"] < k + len(text):
                return why
            k = mu["text"].find(text, k + 1)
    return ""


def run(cmd, cwd):
    return subprocess.run(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def first_failing(tmp):
    """The first of TESTS that fails (a hang of 120 s counts) in tmp, or None."""
    return next((t for t in TESTS if run(["timeout", "120", "build/tests/" + t], tmp).returncode),
                None)


def main():
    args = sys.argv[1:]
    only = None
    if "--only" in args:
        only = set(args[args.index("--only") + 1].split(","))
    ms = mutants()
    if "--list" in args:
        for mu in ms:
            print("%s %s:%d %s: %s -> %s" % (mu["id"], mu["path"], mu["line"], mu["func"],
                                             mu["old"], mu["new"]))
        return 0
    tmp = tempfile.mkdtemp(prefix="vibro-mutate.")
    try:
        files = subprocess.run(["git", "ls-files"], capture_output=True, text=True,
                               check=True).stdout.split()
        for f in files:
            if os.path.isfile(f):
                os.makedirs(os.path.join(tmp, os.path.dirname(f)), exist_ok=True)
                shutil.copy2(f, os.path.join(tmp, f))
        bins = ["build/tests/" + t for t in TESTS]
        # Mutants are built without warnings: a flipped && inside || would
        # stop -Werror (-Wparentheses) and the mutant would never be judged.
        make = ["make", "-s", "B=build", "OPT=-O1 -g", "WARN=-w"] + bins
        if run(make, tmp).returncode != 0:
            sys.exit("mutate: the unmutated tree does not build")
        by = first_failing(tmp)
        if by:
            sys.exit("mutate: %s fails on the unmutated tree" % by)
        killed = survived = broken = 0
        bad = []
        for mu in ms:
            if only and mu["id"] not in only:
                continue
            path = os.path.join(tmp, mu["path"])
            orig = open(path).read()
            open(path, "w").write(orig[:mu["start"]] + mu["new"] + orig[mu["end"]:])
            try:
                if run(make, tmp).returncode != 0:
                    res = "does not build"
                    broken += 1
                else:
                    by = first_failing(tmp)
                    if by:
                        res = "killed by " + by
                        killed += 1
                    else:
                        res = "SURVIVED"
                        survived += 1
                        if not mu["why"]:
                            bad.append(mu)
            finally:
                open(path, "w").write(orig)
                os.utime(path, None)
            why = mu["why"]
            print("%s %s:%d %s: %s -> %s: %s%s" % (mu["id"], mu["path"], mu["line"], mu["func"],
                                                  mu["old"], mu["new"], res,
                                                  " (explained: %s)" % why if why else ""),
                  flush=True)
        total = killed + survived
        print("mutate: %d mutants, %d killed, %d survived (%d explained), %d did not build; "
              "score %.1f %%" % (total + broken, killed, survived, survived - len(bad), broken,
                                 100.0 * killed / total if total else 0.0))
        return 1 if bad else 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
