#!/bin/sh
# tests/sanitize/coverage.sh — the report of `make coverage`: line and
# branch coverage (gcovr) of the pure parts, protocol/, model/, observer/, config/
# and daemon/core/, from the unit and host tests run in the gcov build
# $COV_B.  Prints the per-file table with the uncovered lines, writes
# $COV_B/coverage.txt (same), coverage-branches.txt (per file, by branch)
# and $COV_B/coverage.html, and checks the goal
# (COV_LINES, COV_BRANCHES: default 90 and 80 percent) unless COV_NOCHECK=1.
set -u
COV_B=${COV_B:-build-cov}
lines=${COV_LINES:-90}
branches=${COV_BRANCHES:-80}
command -v gcovr >/dev/null || { echo "coverage: gcovr is missing (apt-get install gcovr)"; exit 1; }
set -- -r . --object-directory "$COV_B/obj" \
	--filter 'protocol/' --filter 'observer/' --filter 'model/' --filter 'config/' --filter 'gen/' --filter 'daemon/core/' \
	--exclude-unreachable-branches --exclude-throw-branches
gcovr "$@" --txt "$COV_B/coverage.txt" --html-details "$COV_B/coverage.html" \
	--json-summary "$COV_B/coverage.json" >/dev/null || exit 1
gcovr "$@" --branches --txt "$COV_B/coverage-branches.txt" >/dev/null || exit 1
cat "$COV_B/coverage.txt"
echo "branches (missing: the lines with a branch never taken):"
cat "$COV_B/coverage-branches.txt"
/usr/bin/python3 - "$COV_B/coverage.json" "$lines" "$branches" "${COV_NOCHECK:-0}" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
lp, bp = s["line_percent"], s["branch_percent"]
# By folder, and over the four of issue 16's goal (protocol/, observer/,
# config/, the core), for docs/reliability.md's table.
goal = ("protocol/", "observer/", "config/", "daemon/core/")
dirs = {}
for f in s["files"]:
    d = f["filename"].rsplit("/", 1)[0] + "/"
    for k in (d, "goal") if d in goal else (d,):
        a = dirs.setdefault(k, [0, 0, 0, 0])
        for i, key in enumerate(("line_covered", "line_total", "branch_covered", "branch_total")):
            a[i] += f[key]
for k in sorted(dirs, key=lambda k: (k == "goal", k)):
    a = dirs[k]
    print("coverage: %-14s lines %5.1f %% (%d of %d), branches %5.1f %% (%d of %d)"
          % ("protocol/ observer/ config/ daemon/core/" if k == "goal" else k,
             100.0 * a[0] / a[1] if a[1] else 100.0, a[0], a[1],
             100.0 * a[2] / a[3] if a[3] else 100.0, a[2], a[3]))
print("coverage: lines %.1f %% (%d of %d), branches %.1f %% (%d of %d); goal %s / %s %%"
      % (lp, s["line_covered"], s["line_total"], bp, s["branch_covered"], s["branch_total"],
         sys.argv[2], sys.argv[3]))
if sys.argv[4] != "1" and (lp < float(sys.argv[2]) or bp < float(sys.argv[3])):
    print("coverage: below the goal")
    sys.exit(1)
PY
