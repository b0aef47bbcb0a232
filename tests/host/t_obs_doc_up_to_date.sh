#!/bin/sh
# The scenario table and the floor in docs/observer.md must be what
# obs-score prints now (both are deterministic), so no figure there is
# older than the observer it describes.
set -u
B=${B:-build}
B=$B sh tests/bench/obs-doc.sh --check
