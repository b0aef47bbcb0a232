#!/bin/sh
# t_vibrod_root.sh — run as root, vibrod warns exactly once that it does not
# need root and how to run it unprivileged; run as another user it does not.
# (The interface does not exist, so vibrod stops right after start-up.)
set -u
B=${B:-build}
name=t_vibrod_root
[ -x "$B/vibrod" ] || { echo "$name: $B/vibrod is not built"; exit 1; }
if [ "$(id -u)" -ne 0 ]; then
	echo "$name: skipped: needs root to run vibrod as root and as nobody"
	exit 0
fi
out=$("$B/vibrod" -i nosuchcan0 2>&1)
n=$(echo "$out" | grep -c 'running as root')
if [ "$n" -ne 1 ] || ! echo "$out" | grep -q "^<4>running as root.*systemctl start vibrod@IFACE"; then
	echo "$name: as root, want one warning with the way out, got $n:"
	echo "$out"
	exit 1
fi
out=$(setpriv --reuid=65534 --regid=65534 --clear-groups "$B/vibrod" -i nosuchcan0 2>&1)
if echo "$out" | grep -q 'running as root'; then
	echo "$name: the warning also comes as uid 65534:"
	echo "$out"
	exit 1
fi
echo "$name: one warning as root, none as uid 65534"
